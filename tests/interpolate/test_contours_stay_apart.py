"""Multi-contour frames: no two contours of a frame meet, every hole stays inside its parent.

Checked with shapely, independently of the package's own crossing tests, on
every multi-contour pair of the bundled real set and on random nested shapes.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from shapely.geometry import LinearRing, Polygon

import shapemorph
from shapemorph.interpolate.appear import mean_value_coordinates, placed_groups, GroupRows
from shapemorph.shape import as_shape

DATA = Path(__file__).resolve().parents[2] / "benchmarks" / "data" / "real"


def _contours(path: Path) -> list[np.ndarray]:
    return [np.asarray(c, float) for c in json.loads(path.read_text())["contours"]]


MULTI = sorted(p.name for p in DATA.iterdir() if (p / "source.json").exists()
               and max(len(_contours(p / "source.json")), len(_contours(p / "target.json"))) > 1)


def _bad_frames(m, ts) -> list[float]:
    """Times of in-between frames where two contours meet or a hole is outside its parent."""
    sp, parents, bad = m.layout.splits, m.layout.parents, []
    for t, f in zip(ts[1:-1], m.frames(ts)[1:-1]):
        parts = [f[sp[k]:sp[k + 1]] for k in range(m.n_contours)]
        rings = [LinearRing(c) for c in parts]
        meet = any(rings[i].intersects(rings[j]) for i in range(len(parts)) for j in range(i + 1, len(parts)))
        out = any(p >= 0 and not Polygon(parts[p]).contains(Polygon(parts[k])) for k, p in enumerate(parents))
        if meet or out:
            bad.append(float(t))
    return bad


def test_the_bundled_set_has_multi_contour_pairs():
    assert len(MULTI) >= 12


@pytest.mark.parametrize("name", MULTI)
def test_no_contours_meet_on_the_real_multi_contour_pairs(name):
    m = shapemorph.morph(as_shape(_contours(DATA / name / "source.json")), as_shape(_contours(DATA / name / "target.json")))
    assert _bad_frames(m, np.linspace(0.0, 1.0, 41)) == []


def _blob(rng, centre, radius, n=60, wobble=0.25):
    ang = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    k = rng.integers(2, 6)
    r = radius * (1.0 + wobble * np.sin(k * ang + rng.uniform(0, 2 * np.pi)))
    return np.column_stack([centre[0] + r * np.cos(ang), centre[1] + r * np.sin(ang)])


def _nested(rng, n_holes):
    """An outer blob with ``n_holes`` small round holes well inside it."""
    outer = _blob(rng, (0.0, 0.0), 1.0, n=120, wobble=rng.uniform(0.05, 0.2))
    holes, spots = [], [(-0.35, -0.35), (0.35, -0.35), (0.35, 0.35), (-0.35, 0.35)]
    for x, y in spots[:n_holes]:
        c = np.array([x, y]) + rng.uniform(-0.1, 0.1, 2)
        holes.append(_blob(rng, c, rng.uniform(0.08, 0.16), n=24, wobble=0.1)[::-1])
    return as_shape([outer, *holes])


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**31 - 1), a=st.integers(0, 4), b=st.integers(0, 4))
def test_random_nested_shapes_keep_their_holes_inside(seed, a, b):
    rng = np.random.default_rng(seed)
    m = shapemorph.morph(_nested(rng, a), _nested(rng, b))
    assert _bad_frames(m, np.linspace(0.0, 1.0, 21)) == []


def test_mean_value_coordinates_reproduce_the_point_and_follow_an_affine_map():
    rng = np.random.default_rng(3)
    poly = _blob(rng, (0.0, 0.0), 1.0, n=40)
    x = np.array([0.1, -0.2])
    w = mean_value_coordinates(poly, x)
    assert w.sum() == pytest.approx(1.0)
    np.testing.assert_allclose(w @ poly, x, atol=1e-12)
    A, b = np.array([[1.3, 0.4], [-0.2, 0.8]]), np.array([5.0, -2.0])
    np.testing.assert_allclose(w @ (poly @ A.T + b), A @ x + b, atol=1e-12)  # affine invariance
    np.testing.assert_allclose(mean_value_coordinates(poly, poly[7]) @ poly, poly[7])  # on a vertex


def test_placed_groups_carries_a_hole_with_its_parent_and_keeps_the_ends():
    square = np.array([[0.0, 0.0], [4.0, 0.0], [4.0, 4.0], [0.0, 4.0]])
    hole = np.array([[1.0, 1.0], [1.0, 1.5], [1.5, 1.5], [1.5, 1.0]])
    ts = np.linspace(0.0, 1.0, 5)
    # The parent slides right by 10; the hole (vanishing into the parent's centre) is left behind in the input.
    parent = square[None] + np.array([10.0, 0.0]) * ts[:, None, None]
    centre = hole.mean(axis=0)
    shrink = centre + (hole - centre) * (1.0 - ts)[:, None, None]
    frames = np.concatenate([parent, shrink], axis=1)
    end = np.concatenate([square + [10.0, 0.0], np.full((4, 2), [12.0, 2.0])])
    start = np.concatenate([square, hole])
    lam = np.stack([mean_value_coordinates(start[:4], start[4:].mean(axis=0)),
                    mean_value_coordinates(end[:4], end[4:].mean(axis=0))])
    g = GroupRows(np.arange(4, 8), True, np.arange(4), lam)
    out = placed_groups(frames, ts, [g], power=2)
    np.testing.assert_allclose(out[0], start, atol=1e-12)
    np.testing.assert_allclose(out[-1], end, atol=1e-12)
    for f in out[1:-1]:  # carried along: inside the moved square all the way
        assert Polygon(f[:4]).contains(Polygon(f[4:]))
    size = np.ptp(out[:, 4:, 0], axis=1)
    np.testing.assert_allclose(size, 0.5 * (1.0 - ts) ** 2, atol=1e-12)  # closes as (1 - t) ** 2


def _square(x, y, s):
    return np.array([[x, y], [x + s, y], [x + s, y + s], [x, y + s]], float)


def test_frame_checks_see_crossings_and_holes_out_of_their_parents():
    from shapemorph.interpolate.apart import frame_tangles, members_meet

    bow_tie = np.array([[0.0, 0.0], [4.0, 4.0], [4.0, 0.0], [0.0, 4.0]])
    lay = dict(closed=[True, True], parents=[-1, 0])

    def frame(*parts):
        return np.concatenate(parts), [0, len(parts[0]), len(parts[0]) + len(parts[1])]

    inside, sp = frame(_square(0, 0, 4), _square(1, 1, 1))
    assert not frame_tangles(inside, sp, **lay)
    outside, sp = frame(_square(0, 0, 4), _square(6, 1, 1))
    assert frame_tangles(outside, sp, **lay) and members_meet(outside, sp, **lay, members=[1])
    across, sp = frame(_square(0, 0, 4), _square(3, 1, 2))
    assert frame_tangles(across, sp, **lay) and members_meet(across, sp, **lay, members=[1])
    # A parent crossing itself tangles the frame, but a hole clear of it does not "meet" it.
    tied, sp = frame(bow_tie, _square(3.5, 1.6, 0.2))
    assert frame_tangles(tied, sp, **lay)
    assert not members_meet(tied, sp, closed=[True, True], parents=[-1, -1], members=[1])


def _pairs(m):
    return [None if c is None else c.pairs.tolist() for c in m.correspondences]


def test_a_widened_prior_that_lets_parts_meet_gives_way_to_the_tight_one():
    # The butterfly's outlines fit poorly, so the prior widens (misfit_sigma); with the uniform
    # prediction, the pairs it adds carry a wing spot out of the outline on the way, and the tight
    # matching is taken instead.
    from shapemorph.morph import Morph

    uniform = dict(tangent_warp=False)
    name = "icon_butterfly_mdi__icon_butterfly_ph"
    S, T = (as_shape(_contours(DATA / name / f"{end}.json")) for end in ("source", "target"))
    widened = Morph(S, T, params=shapemorph.MatchParams(**uniform))
    ts = np.linspace(0.0, 1.0, 41)
    assert _bad_frames(widened, ts) != []
    m, tight = shapemorph.morph(S, T, **uniform), shapemorph.morph(S, T, misfit_sigma=0.0, **uniform)
    assert _pairs(m) == _pairs(tight) != _pairs(widened)
    assert _bad_frames(m, ts) == []
    assert _bad_frames(shapemorph.morph(S, T), ts) == []  # the default (tangent warp) too
    # Where the widened pairs keep the parts apart (the cat's face), they are kept.
    name = "icon_cat_face_mdi__icon_cat_face_ph"
    S, T = (as_shape(_contours(DATA / name / f"{end}.json")) for end in ("source", "target"))
    m = shapemorph.morph(S, T, **uniform)
    assert _pairs(m) == _pairs(Morph(S, T, params=shapemorph.MatchParams(**uniform))) != _pairs(
        shapemorph.morph(S, T, misfit_sigma=0.0, **uniform))


def test_a_tangent_warp_that_lets_parts_meet_gives_way_to_the_tight_uniform_one():
    # The leaf's vein is a hole: the warped pairs carry it out of the blade on the way, and the
    # matching at prior_sigma with the uniform prediction is taken instead.
    from shapemorph.morph import Morph

    name = "icon_leaf_mdi__icon_leaf_tabler"
    S, T = (as_shape(_contours(DATA / name / f"{end}.json")) for end in ("source", "target"))
    warped = Morph(S, T, params=shapemorph.MatchParams())
    assert any(c is not None and c.prior.warp is not None for c in warped.correspondences)
    ts = np.linspace(0.0, 1.0, 41)
    assert _bad_frames(warped, ts) != []
    m = shapemorph.morph(S, T)
    assert _pairs(m) == _pairs(shapemorph.morph(S, T, misfit_sigma=0.0, tangent_warp=False)) != _pairs(warped)
    assert _bad_frames(m, ts) == []
