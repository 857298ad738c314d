"""Detection on dense noisy outlines (a traced map or scan) finds what the smooth outline has.

The IPAN window is a fraction of a perimeter; noise lengthens the polyline
with every vertex added, so the window must come from a length noise does
not inflate (:mod:`shapemorph.features.window`).
"""

import json
from pathlib import Path

import numpy as np
import pytest

from shapemorph.features.decimate import edges
from shapemorph.features.detect import detect_features
from shapemorph.features.window import coarse_length, window_perimeter
from shapemorph.geometry import as_contour

DATA = Path(__file__).resolve().parents[2] / "benchmarks" / "data"
SIZES = (1_000, 5_000, 20_000, 100_000)


def blobby_star(n, seed=1):
    """The speed benchmark's five-lobed blob, sampled unevenly with ``n`` vertices."""
    rng = np.random.default_rng(seed)
    t = 2 * np.pi * np.sort(rng.random(n))
    r = 1 + 0.35 * np.cos(5 * t) + 0.08 * np.sin(3 * t + seed) + 0.25 * np.maximum(0, np.cos(5 * t)) ** 8
    return np.c_[r * np.cos(t), r * np.sin(t)]


def bench_outline(folder, n, seed=1):
    """The outer contour of a shipped real shape, resampled at ``n`` uneven arc-length positions."""
    P = np.asarray(json.loads((DATA / "real" / folder / "source.json").read_text())["contours"][0], float)
    ring = np.vstack([P, P[:1]])
    s = np.r_[0.0, np.cumsum(np.hypot(*np.diff(ring, axis=0).T))]
    u = np.sort(np.random.default_rng(seed).random(n)) * s[-1]
    return np.c_[np.interp(u, s, ring[:, 0]), np.interp(u, s, ring[:, 1])]


def radial_noise(P, amount=0.01, seed=2):
    """``P`` moved along the rays from its centroid by Gaussian noise of ``amount`` of the radius."""
    c = P.mean(axis=0)
    return c + (P - c) * (1 + amount * np.random.default_rng(seed).standard_normal(len(P)))[:, None]


OUTLINES = {
    "blobby star": blobby_star,
    "cat face": lambda n: bench_outline("icon_cat_face_mdi__icon_cat_face_ph", n),
    "California": lambda n: bench_outline("state_california__state_colorado", n),
}


@pytest.mark.parametrize("n", SIZES)
@pytest.mark.parametrize("name", OUTLINES)
def test_noisy_outline_finds_about_the_smooth_outlines_features(name, n):
    smooth = OUTLINES[name](n)
    want = detect_features(smooth).size
    got = detect_features(radial_noise(smooth)).size
    assert want >= 4
    assert want / 2 <= got <= 2 * want, (want, got)


def test_noisy_features_sit_near_the_smooth_ones():
    smooth = blobby_star(20_000)
    noisy = radial_noise(smooth)
    want, got = smooth[detect_features(smooth)], noisy[detect_features(noisy)]
    # Each lobe tip and waist of the smooth outline has a noisy detection within 5 % of the size.
    d = np.hypot(*(want[:, None] - got[None]).transpose(2, 0, 1)).min(axis=1)
    assert np.all(d < 0.05 * np.ptp(smooth, axis=0).max())


def _window_parts(P, closed=True):
    pts = as_contour(P, closed=closed).points
    return pts, edges(pts, closed)[1]


def test_every_shipped_contour_keeps_the_papers_window():
    """On every contour of the public bench sets the window is 0.015 times the plain perimeter."""
    count = 0
    for path in sorted(DATA.glob("*/*/*.json")):
        doc = json.loads(path.read_text())
        if not isinstance(doc, dict) or "contours" not in doc:
            continue
        for contour in doc["contours"]:
            pts, lengths = _window_parts(np.asarray(contour, float))
            assert window_perimeter(pts, True, lengths, 0.015) == float(lengths.sum()), path
            count += 1
    assert count > 200


def test_coarse_length_ignores_sampling_and_noise():
    """In 134 chords a circle is as long at 500 vertices as at 100,000, and 1 % noise adds at most 5 %."""
    ref = 134 * 2 * np.sin(np.pi / 134)
    for n in (500, 100_000):
        t = 2 * np.pi * np.sort(np.random.default_rng(3).random(n))
        circle = np.c_[np.cos(t), np.sin(t)]
        for P in (circle, radial_noise(circle)):
            pts, lengths = _window_parts(P)
            assert abs(coarse_length(pts, True, lengths, 134) / ref - 1) < (0.05 if P is not circle else 1e-3)
    pts, lengths = _window_parts(radial_noise(circle))
    assert lengths.sum() > 50 * ref  # the vertex-to-vertex length is the noise's
    assert window_perimeter(pts, True, lengths, 0.015) == pytest.approx(1.25 * coarse_length(pts, True, lengths, 134))


def test_coarse_length_of_an_open_curve_runs_end_to_end():
    x = np.linspace(0, 3, 1000)
    pts, lengths = _window_parts(np.c_[x, 0.2 * np.sin(x)], closed=False)
    assert coarse_length(pts, False, lengths, 134) == pytest.approx(lengths.sum(), rel=1e-4)
    line = np.c_[np.linspace(0, 1, 10), np.zeros(10)]
    pts, lengths = _window_parts(line, closed=False)
    assert coarse_length(pts, False, lengths, 5) == pytest.approx(1.0, abs=1e-15)


def test_window_does_not_depend_on_the_first_vertex():
    P = radial_noise(blobby_star(5_000))
    pts, lengths = _window_parts(P)
    want = window_perimeter(pts, True, lengths, 0.015)
    assert want < 0.5 * lengths.sum()  # the cap is what sets it
    for k in (1, 37, 2_500):
        rolled = np.roll(pts, -k, axis=0)
        got = window_perimeter(rolled, True, edges(rolled, True)[1], 0.015)
        assert got == pytest.approx(want, rel=1e-12)
