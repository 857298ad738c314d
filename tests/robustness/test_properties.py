"""Properties that must hold on random simple polygons (hypothesis).

Two generators of simple polygons, 3 to 500 vertices, under random
similarities (scales from 1e-3 to 1e3, offsets, rotations):

- star-shaped: random angles and radii around a centre;
- random-walk: an x-monotone polygon whose upper and lower chains are two
  random walks (not star-shaped in general; jagged), turned at random.

Both are asymmetric almost surely, so the correspondence has no legitimate
ambiguity and must be invariant.  The default profile (``tests/conftest.py``)
is short and derandomised; ``HYPOTHESIS_PROFILE=long`` runs many more.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
import shapely
from hypothesis import given
from hypothesis import strategies as st

import shapemorph
from shapemorph.geometry.contour import as_contour
from shapemorph.geometry.normalise import normalise_for_matching

MAX_N = 500


# --------------------------------------------------------------------------- generators
def _rng(seed: int) -> np.random.Generator:
    return np.random.default_rng(seed)


def star_polygon(n: int, seed: int) -> np.ndarray:
    rng = _rng(seed)
    gaps = rng.uniform(0.3, 1.0, n)
    angles = 2 * np.pi * np.cumsum(gaps) / gaps.sum()
    # Rough (independent radii) or smooth (a few harmonics), so both spiky and round outlines occur.
    if rng.random() < 0.5:
        radii = rng.uniform(0.3, 1.0, n)
    else:
        k = np.arange(1, 6)
        radii = 1.0 + (rng.normal(0, 0.12, 5)[:, None] * np.cos(k[:, None] * angles + rng.uniform(0, 6.3, 5)[:, None])).sum(0)
    return np.column_stack([radii * np.cos(angles), radii * np.sin(angles)])


def walk_polygon(n: int, seed: int) -> np.ndarray:
    rng = _rng(seed)
    m = max(2, n // 2)
    x = np.cumsum(rng.uniform(0.2, 1.0, m))
    upper = np.cumsum(rng.normal(0, 1, m))
    lower = np.cumsum(rng.normal(0, 1, m))
    lower = np.minimum(lower, upper - rng.uniform(0.3, 2.0, m))  # strictly below at every x: simple
    poly = np.vstack([np.column_stack([x, lower]), np.column_stack([x, upper])[::-1]])
    if n % 2 and n > 3:  # odd counts: one more vertex, on the left end's vertical edge
        poly = np.vstack([poly, [[x[0], 0.5 * (lower[0] + upper[0])]]])
    return poly[:n] if n == 3 else poly


def similarity(points: np.ndarray, seed: int) -> np.ndarray:
    rng = _rng(seed)
    scale = 10.0 ** rng.uniform(-3, 3)
    a = rng.uniform(0, 2 * np.pi)
    rot = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
    return scale * points @ rot.T + rng.uniform(-1e3, 1e3, 2) * scale


@st.composite
def polygons(draw, min_n: int = 3, max_n: int = MAX_N) -> np.ndarray:
    kind = draw(st.sampled_from(["star", "walk"]))
    n = draw(st.integers(min_n, max_n))
    seed = draw(st.integers(0, 2**32 - 1))
    poly = (star_polygon if kind == "star" else walk_polygon)(n, seed)
    poly = similarity(poly, draw(st.integers(0, 2**32 - 1)))
    assert shapely.LinearRing(poly).is_simple  # the generators' promise
    return poly


def _diagonal(points: np.ndarray) -> float:
    return float(np.hypot(*np.ptp(points, axis=0)))


# --------------------------------------------------------------------------- the morph
@given(polygons(), polygons(), st.sampled_from(shapemorph.METHODS))
def test_endpoints_exact_and_no_nan(P, Q, method):
    m = shapemorph.morph(P, Q, method=method)
    F = m.frames(np.linspace(0.0, 1.0, 9))
    assert np.isfinite(F).all()
    assert np.array_equal(F[0], m.source) and np.array_equal(F[-1], m.target)
    assert np.array_equal(m(0.0), m.source) and np.array_equal(m(1.0), m.target)
    # Frame 0 holds every vertex of the source exactly (aligning only inserts vertices).
    src = as_contour(P).points
    assert set(map(tuple, src.tolist())) <= set(map(tuple, F[0].tolist()))


@given(polygons(), polygons(), st.sampled_from(shapemorph.METHODS))
def test_frames_are_continuous_in_t(P, Q, method):
    m = shapemorph.morph(P, Q, method=method)
    # The size of the scene: a linear blend moves a vertex up to this far in t = 1.
    size = _diagonal(np.vstack([P, Q]))
    ts = np.linspace(0.0, 1.0 - 1e-3, 41)
    for h in (1e-3, 1e-6):  # a jump would not shrink with h
        F = m.frames(np.concatenate([ts, ts + h]))
        speed = np.abs(F[41:] - F[:41]).max() / (h * size)
        assert speed <= 10, (h, speed)  # seen: at most 3


@given(polygons(min_n=8), polygons(min_n=8), st.sampled_from([1e-300, 2.0**-40, 3e5, 1e300]))
def test_the_morph_scales_with_its_inputs(P, Q, s):
    unit = normalise_for_matching(np.vstack([P, Q]))
    P1, Q1 = unit[: len(P)], unit[len(P):]
    F1 = shapemorph.morph(P1, Q1).frames(np.linspace(0, 1, 5))
    Fs = shapemorph.morph(P1 * s, Q1 * s).frames(np.linspace(0, 1, 5))
    assert np.isfinite(Fs).all()
    np.testing.assert_allclose(Fs / s, F1, rtol=0, atol=1e-9)


# --------------------------------------------------------------------------- the correspondence
@given(
    polygons(min_n=8),
    polygons(min_n=8),
    st.integers(0, 2**32 - 1),
    st.integers(0, 2**32 - 1),
    st.integers(0, MAX_N),
    st.integers(0, MAX_N),
    st.sampled_from(["default", "paper"]),
)
def test_correspondence_invariant_to_similarity_and_start(P, Q, sim1, sim2, k, j, matcher):
    k, j = k % len(P), j % len(Q)
    ref = shapemorph.match_features(P, Q, matcher=matcher, weights=(1.0, 0.0, 0.0))
    P2 = similarity(np.roll(P, -k, axis=0), sim1)
    Q2 = similarity(np.roll(Q, -j, axis=0), sim2)
    got = shapemorph.match_features(P2, Q2, matcher=matcher, weights=(1.0, 0.0, 0.0))
    want = {tuple(p) for p in ref.input_pairs().tolist()}
    mapped = {((a + k) % len(P), (b + j) % len(Q)) for a, b in got.input_pairs().tolist()}
    assert mapped == want


# --------------------------------------------------------------------------- writers and readers
def _frames(P, Q, n=5):
    m = shapemorph.morph(P, Q)
    ts = np.linspace(0, 1, n)
    return m, ts, m.frames(ts)


def _same_shape(a: np.ndarray, b: np.ndarray, tol: float) -> None:
    """Hausdorff distance of the two outlines, at unit size, below ``tol``."""
    both = normalise_for_matching(np.vstack([a, b]))
    ra, rb = shapely.LinearRing(both[: len(a)]), shapely.LinearRing(both[len(a):])
    assert shapely.hausdorff_distance(ra, rb) < tol


@given(polygons(), polygons())
def test_json_output_reads_back_exactly(P, Q, tmp_path_factory):
    from shapemorph.io.json_writer import morph_document, write_json
    from shapemorph.io.readers import read_shape

    tmp = tmp_path_factory.mktemp("json")
    m, ts, F = _frames(P, Q)
    write_json(tmp / "m.json", morph_document(ts, [[f] for f in F], m.source_features, m.target_features, m.pairs))
    doc = json.loads((tmp / "m.json").read_text())
    assert [f["t"] for f in doc["frames"]] == ts.tolist()
    for k, frame in enumerate(doc["frames"]):
        assert np.array_equal(np.array(frame["contours"][0]), F[k])
    for k in (0, len(ts) - 1):  # the ends are simple and counter-clockwise, so nothing is reoriented
        (tmp / "frame.json").write_text(json.dumps({"contours": doc["frames"][k]["contours"]}))
        shape = read_shape(tmp / "frame.json")
        assert len(shape.contours) == 1 and np.array_equal(shape.contours[0], F[k])


@given(polygons(max_n=200), polygons(max_n=200), st.booleans())
def test_svg_output_reads_back(P, Q, animate, tmp_path_factory):
    import xml.etree.ElementTree as ET

    from shapemorph.io.readers import read_shape
    from shapemorph.io.svg_writer import write_animated_svg, write_svg_filmstrip

    tmp = tmp_path_factory.mktemp("svg")
    _, ts, F = _frames(P, Q)
    out = tmp / "m.svg"
    (write_animated_svg if animate else write_svg_filmstrip)(out, [[f] for f in F], [False], ts)
    root = ET.parse(out).getroot()
    paths = [e for e in root.iter() if e.tag.endswith("path")]
    if animate:
        (anim,) = [e for e in root.iter() if e.tag.endswith("animate")]
        assert len(paths) == 1 and len(anim.get("values").split(";")) == len(ts)
    else:
        assert len(paths) == len(ts)
    shape = read_shape(out, element="shape" if animate else "frame-0000")
    _same_shape(shape.contours[0], F[0], 1e-3)


@pytest.mark.parametrize("ext", ["png", "gif"])
@given(P=polygons(max_n=200), Q=polygons(max_n=200))
def test_raster_output_traces_back(ext, P, Q, tmp_path_factory):
    from shapemorph.io.readers import read_shape
    from shapemorph.io.render import RenderOptions
    from shapemorph.io.writers import write_frames

    tmp = tmp_path_factory.mktemp("raster")
    _, ts, F = _frames(P, Q, n=2)
    out = tmp / f"m.{ext}"
    write_frames(out, [[f] for f in F[:1]] * 2, [False], np.array([0.0, 1.0]),
                 options=RenderOptions(size=(256, 256)))
    traced = read_shape(out).contours
    got = shapely.unary_union([shapely.Polygon(c) for c in traced])
    # Up to the view transform (a similarity): compare at unit size, by overlap.
    a = shapely.Polygon(normalise_for_matching(max(traced, key=lambda c: abs(shapely.Polygon(c).area))))
    b = shapely.Polygon(normalise_for_matching(F[0]))
    assert got.area > 0
    assert a.intersection(b).area / a.union(b).area > 0.9
