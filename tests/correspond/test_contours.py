"""Contour correspondence: assignment of outer contours and holes, unmatched contours."""

import numpy as np
import pytest

from shapemorph.correspond.contours import (
    ContourMatchParams,
    contour_cost,
    match_contours,
    point_inside_body,
)
from shapemorph.errors import InvalidShapeError
from shapemorph.shape import as_shape


def circle(r=1.0, c=(0.0, 0.0), n=48, start=0.0):
    t = start + np.linspace(0, 2 * np.pi, n, endpoint=False)
    return np.column_stack([c[0] + r * np.cos(t), c[1] + r * np.sin(t)])


def rect(x0, y0, x1, y1, n_side=4):
    u = np.linspace(0, 1, n_side, endpoint=False)
    return np.vstack([
        np.column_stack([x0 + u * (x1 - x0), np.full_like(u, y0)]),
        np.column_stack([np.full_like(u, x1), y0 + u * (y1 - y0)]),
        np.column_stack([x1 - u * (x1 - x0), np.full_like(u, y1)]),
        np.column_stack([np.full_like(u, x0), y1 - u * (y1 - y0)]),
    ])


# A "B"-like block: small upper counter, big lower one; and an "8"-like shape with round counters.
B_LIKE = [rect(0, 0, 1, 2), rect(0.25, 1.2, 0.7, 1.75), rect(0.25, 0.25, 0.75, 1.0)]
EIGHT_LIKE = [
    np.column_stack([0.5 + 0.55 * np.cos(np.linspace(0, 2 * np.pi, 80, endpoint=False)),
                     1.0 + 1.05 * np.sin(np.linspace(0, 2 * np.pi, 80, endpoint=False))]),
    circle(0.22, (0.5, 1.5), 32),
    circle(0.3, (0.5, 0.55), 32),
]


def test_pairs_outer_with_outer_and_holes_by_position():
    cc = match_contours(as_shape(B_LIKE), as_shape(EIGHT_LIKE))
    assert cc.index_pairs == [(0, 0), (1, 1), (2, 2)]
    assert all(p.point is None for p in cc.pairs)


def _permuted(contours, order, shifts, flips):
    out = []
    for k in order:
        c = np.roll(contours[k], shifts[k], axis=0)
        out.append(c[::-1] if flips[k] else c)
    return out


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_pairing_invariant_to_subpath_order_start_and_orientation(seed):
    rng = np.random.default_rng(seed)
    base = match_contours(as_shape(B_LIKE), as_shape(EIGHT_LIKE)).index_pairs
    o_s, o_t = rng.permutation(3), rng.permutation(3)
    src = _permuted(B_LIKE, o_s, rng.integers(0, 12, 3), rng.integers(0, 2, 3))
    tgt = _permuted(EIGHT_LIKE, o_t, rng.integers(0, 30, 3), rng.integers(0, 2, 3))
    got = match_contours(as_shape(src), as_shape(tgt)).index_pairs
    # Map back to the original numbering.
    back = {(int(o_s[i]), int(o_t[j])) for i, j in got}
    assert back == set(base)


def test_cost_prefers_similar_position_and_size():
    src = as_shape([circle(1.0), circle(0.3, (3, 0))])
    tgt = as_shape([circle(0.3, (3.1, 0.1)), circle(1.1)])
    cost = contour_cost(src, tgt, [0, 1], [0, 1])
    assert cost[0, 1] < cost[0, 0] and cost[1, 0] < cost[1, 1]
    assert match_contours(src, tgt).index_pairs == [(0, 1), (1, 0)]


def test_hole_vanishes_into_a_point_inside_the_matched_body():
    ring = as_shape([circle(1.0), circle(0.5)])
    disc = as_shape([circle(1.0)])
    cc = match_contours(ring, disc)
    assert cc.index_pairs == [(0, 0), (1, -1)]
    point = np.array(cc.pairs[1].point)
    assert np.linalg.norm(point) < 0.5  # inside the disc, well clear of its edge


def test_hole_appears_from_a_point_inside_the_source_body():
    cc = match_contours(as_shape([circle(1.0)]), as_shape([circle(1.0), circle(0.5)]))
    assert cc.index_pairs == [(0, 0), (-1, 1)]
    assert np.linalg.norm(cc.pairs[1].point) < 0.5


def test_appearing_hole_avoids_existing_holes_and_the_stroke_edge():
    # The source has one hole where the target's lower one is; the target's upper
    # hole must grow from a point in the source's body, not inside its hole.
    src = as_shape([rect(0, 0, 1, 2), rect(0.25, 0.25, 0.75, 1.6)])
    tgt = as_shape(B_LIKE)
    cc = match_contours(src, tgt)
    new = [p for p in cc.pairs if p.source == -1]
    assert len(new) == 1 and tgt.holes[new[0].target]
    x, y = new[0].point
    inside_outer = 0 < x < 1 and 0 < y < 2
    inside_hole = 0.25 <= x <= 0.75 and 0.25 <= y <= 1.6
    assert inside_outer and not inside_hole
    # At least half the largest clearance of the body (stroke half-width 0.2 here).
    clearance = min(x, 1 - x, y, 2 - y, *(() if not (0.25 <= x <= 0.75) else (y - 1.6,)))
    assert clearance >= 0.09


def test_point_inside_body_keeps_a_good_point():
    disc = as_shape([circle(1.0)])
    np.testing.assert_allclose(point_inside_body(disc, 0, np.array([0.1, 0.2])), [0.1, 0.2])
    far = point_inside_body(disc, 0, np.array([5.0, 0.0]))
    assert 0.0 < far[0] < 0.6 and abs(far[1]) < 0.2


def test_unmatched_outer_vanishes_where_the_whole_motion_takes_it():
    src = as_shape([circle(1.0), circle(0.4, (2.0, 0.0), 32)])
    tgt = as_shape([circle(1.2, (0.2, 0.0))])
    cc = match_contours(src, tgt)
    assert cc.index_pairs == [(0, 0), (1, -1)]
    # The similarity is the big disc's: scale 1.2, shift 0.2.
    assert cc.similarity.scale == pytest.approx(1.2, rel=1e-3)
    np.testing.assert_allclose(cc.pairs[1].point, [2.6, 0.0], atol=1e-2)


def test_holes_of_a_vanishing_outer_vanish_with_it():
    src = as_shape([circle(1.0), circle(0.5, (3, 0), 32), circle(0.2, (3, 0), 24)])
    tgt = as_shape([circle(1.0)])
    cc = match_contours(src, tgt)
    assert cc.index_pairs == [(0, 0), (1, -1), (2, -1)]
    np.testing.assert_allclose(cc.pairs[1].point, cc.pairs[2].point)


def test_user_pairs_override_and_the_rest_is_automatic():
    src, tgt = as_shape(B_LIKE), as_shape(EIGHT_LIKE)
    cc = match_contours(src, tgt, contour_pairs=[(1, 2)])
    assert set(cc.index_pairs) == {(0, 0), (1, 2), (2, 1)}
    cc = match_contours(src, tgt, contour_pairs=[(1, -1)])
    assert (1, -1) in cc.index_pairs and (2, 2) in cc.index_pairs and (-1, 1) in cc.index_pairs


@pytest.mark.parametrize(
    "pairs",
    [[(0, 1)], [(3, 0)], [(0, 5)], [(1, 1), (1, 2)], [(-1, -1)], [("a", 0)]],
)
def test_bad_user_pairs_are_rejected(pairs):
    with pytest.raises(ValueError):
        match_contours(as_shape(B_LIKE), as_shape(EIGHT_LIKE), contour_pairs=pairs)


def test_holes_of_unpaired_outers_cannot_be_paired():
    src = as_shape([circle(1.0), circle(0.5), circle(1.0, (5, 0)), circle(0.5, (5, 0))])
    tgt = as_shape([circle(1.0), circle(0.5), circle(1.0, (5, 0)), circle(0.5, (5, 0))])
    with pytest.raises(ValueError, match="not paired"):
        match_contours(src, tgt, contour_pairs=[(0, 0), (1, 3)])


def test_params_are_validated():
    with pytest.raises(InvalidShapeError):
        ContourMatchParams(unmatched_cost=0.0)
    with pytest.raises(InvalidShapeError):
        ContourMatchParams(position_weight=-1.0)
    with pytest.raises(InvalidShapeError, match="rotation"):
        ContourMatchParams(rotation="upright")


def test_high_unmatched_cost_never_leaves_equal_counts_unmatched():
    src = as_shape([circle(1.0), circle(0.3, (0, 0.2), 24)])
    tgt = as_shape([rect(-1, -1, 1, 1), rect(0.5, -0.9, 0.9, -0.5)])
    cc = match_contours(src, tgt, params=ContourMatchParams(unmatched_cost=10.0))
    assert cc.index_pairs == [(0, 0), (1, 1)]
    cc = match_contours(src, tgt, params=ContourMatchParams(unmatched_cost=0.01))
    assert (1, -1) in cc.index_pairs and (-1, 1) in cc.index_pairs


def test_similarity_round_trip():
    src = as_shape(B_LIKE)
    ang, s, shift = 0.3, 1.7, np.array([2.0, -1.0])
    R = np.array([[np.cos(ang), -np.sin(ang)], [np.sin(ang), np.cos(ang)]])
    tgt = as_shape([s * c @ R.T + shift for c in B_LIKE])
    cc = match_contours(src, tgt)
    assert cc.index_pairs == [(0, 0), (1, 1), (2, 2)]
    sim = cc.similarity
    assert sim.scale == pytest.approx(s, rel=1e-2)
    assert sim.rotation_rad == pytest.approx(ang, abs=1e-2)
    p = np.array([[0.3, 0.4], [1.0, 2.0]])
    np.testing.assert_allclose(sim.inverse(sim.apply(p)), p, atol=1e-12)


# --------------------------------------------------------------------------- many contours
def _blob(rng, centre, radius, n):
    t = np.sort(rng.uniform(0, 2 * np.pi, n))
    r = radius * (1 + 0.25 * np.sin(3 * t + rng.uniform(0, 6)))
    return np.column_stack([centre[0] + r * np.cos(t), centre[1] + r * np.sin(t)])


@pytest.mark.parametrize("rotation", ["auto", "none", "free"])
def test_shape_term_is_global_alignment_residual_bit_for_bit(rotation):
    from shapemorph.correspond.contour_cost import N_SAMPLES as _N_SAMPLES, ccw as _ccw
    from shapemorph.correspond.prior import global_alignment

    rng = np.random.default_rng(3)
    src = [_blob(rng, (3 * k, 0), 1.0, int(rng.integers(5, 90))) for k in range(6)]
    tgt = [_blob(rng, (3 * k, 1), 1.2, int(rng.integers(5, 90))) for k in range(7)]
    # Turned copies too, so that every branch of the reading rule is taken.
    turn = lambda c, deg: (c - c.mean(0)) @ np.array([[np.cos(np.deg2rad(deg)), -np.sin(np.deg2rad(deg))],
                                                      [np.sin(np.deg2rad(deg)), np.cos(np.deg2rad(deg))]]).T
    tgt += [turn(c, deg) + [30, 0] for c, deg in zip(src, (100, -60, 30, 170))]
    src, tgt = as_shape(src), as_shape(tgt)
    params = ContourMatchParams(position_weight=0.0, size_weight=0.0, shape_weight=1.0, rotation=rotation)
    got = contour_cost(src, tgt, range(src.n_contours), range(tgt.n_contours), params)
    want = np.array([[global_alignment(_ccw(p), _ccw(q), n_samples=_N_SAMPLES, rotation=rotation).residual
                      for q in tgt.contours] for p in src.contours])
    assert np.array_equal(got, want)


@pytest.mark.parametrize("rotation", ["auto", "free", "none"])
def test_whole_shape_similarity_follows_the_rotation_setting(rotation):
    from shapemorph.correspond.prior import UPRIGHT_CONE_DEG
    from shapemorph.examples import example_shape

    heart = example_shape("heart")
    lo, hi = heart.min(0), heart.max(0)
    size = float(np.max(hi - lo))
    small = (heart - heart.mean(0))[::-1]  # asymmetric holes: a turn cannot hide in them
    holes = [0.2 * small + lo + [0.32 * size, 0.55 * size], 0.12 * small + lo + [0.66 * size, 0.6 * size]]
    ang = np.deg2rad(100.0)
    R = np.array([[np.cos(ang), -np.sin(ang)], [np.sin(ang), np.cos(ang)]])
    src = as_shape([heart] + holes)
    tgt = as_shape([1.3 * c @ R.T + [2.0, 1.0] for c in [heart] + holes])
    sim = match_contours(src, tgt, params=ContourMatchParams(rotation=rotation)).similarity
    if rotation == "none":
        assert abs(np.rad2deg(sim.rotation_rad)) <= UPRIGHT_CONE_DEG + 1e-9
    else:  # a turned copy: the turn is kept
        assert np.rad2deg(sim.rotation_rad) == pytest.approx(100.0, abs=2.0)
        assert sim.scale == pytest.approx(1.3, rel=1e-2)


def _all_edges_distance(points, rings):
    """Reference: the distance to every edge of every ring, the minimum taken."""
    a = np.vstack(rings)
    d = np.vstack([np.roll(r, -1, axis=0) for r in rings]) - a
    dd = np.maximum((d * d).sum(axis=1), 1e-300)
    p = points[:, None, :]
    u = np.clip(((p - a) * d).sum(axis=-1) / dd, 0.0, 1.0)
    return np.linalg.norm(p - (a + u[..., None] * d), axis=-1).min(axis=1)


@pytest.mark.parametrize("seed,tree,nearest", [(0, False, 16), (1, True, 16), (2, True, 2), (3, True, 1)])
def test_distance_to_boundary_equals_the_all_edges_minimum(seed, tree, nearest, monkeypatch):
    from shapemorph.correspond.body_point import _distance_to_boundary, _inside_body
    from shapemorph.geometry.nesting import points_in_polygon

    if tree:  # the k-d tree path, with few nearest points so that ball queries are needed too
        monkeypatch.setattr("shapemorph.correspond.body_point._DISTANCE_CHUNK", 0)
        monkeypatch.setattr("shapemorph.correspond.body_point._NEAREST", nearest)

    rng = np.random.default_rng(seed)
    # Very uneven edges: a long straight side next to finely sampled curves.
    arc = np.linspace(0, np.pi, 300)
    outer = np.vstack([[[-5.0, -5.0], [5.0, -5.0]], np.column_stack([5 * np.cos(arc), 5 * np.sin(arc)])])
    holes = [_blob(rng, c, 0.6, int(rng.integers(3, 60)))[::-1] for c in ([-2, 1], [2, 2], [0, -3])]
    rings = [outer] + holes
    points = rng.uniform(-6, 6, (2000, 2))
    assert np.array_equal(_distance_to_boundary(points, rings), _all_edges_distance(points, rings))
    inside = points_in_polygon(points, outer)
    for h in holes:
        inside &= ~points_in_polygon(points, h)
    assert np.array_equal(_inside_body(points, rings), inside)


def _grid_shape(rng, n_side, holes_kept):
    """Small rings on a jittered grid; ring k has a hole if holes_kept[k]."""
    contours = []
    for k in range(n_side * n_side):
        c = np.array([k % n_side, k // n_side], dtype=float) * 3.0 + rng.uniform(-0.2, 0.2, 2)
        contours.append(circle(1.0, c, 24, start=rng.uniform(0, 1)))
        if holes_kept[k]:
            contours.append(circle(0.35, c + rng.uniform(-0.1, 0.1, 2), 12, start=rng.uniform(0, 1))[::-1])
    return contours


def test_a_thousand_contours_match_quickly_and_as_built():
    import time

    from shapemorph.geometry.nesting import points_in_polygon

    rng = np.random.default_rng(7)
    n_side = 16  # 256 rings per shape, over 900 contours in all
    keep_s = np.ones(n_side * n_side, bool)
    keep_t = rng.uniform(size=n_side * n_side) < 0.6
    src = as_shape(_grid_shape(rng, n_side, keep_s))
    tgt = as_shape(_grid_shape(rng, n_side, keep_t))
    assert src.n_contours + tgt.n_contours > 900
    started = time.perf_counter()
    cc = match_contours(src, tgt)
    assert time.perf_counter() - started < 60.0  # all-pairs Python loops took minutes (a guard, not a timing)
    # Ring k of one grid becomes ring k of the other; its hole too, or shrinks into the ring.
    outer_s, outer_t = list(src.outers), list(tgt.outers)
    pairs = {p.source: p for p in cc.pairs if p.source >= 0}
    assert all(pairs[outer_s[k]].target == outer_t[k] for k in range(len(outer_s)))
    for k, i in enumerate(outer_s):
        (hole,) = src.holes_of(i)
        p = pairs[hole]
        if keep_t[k]:
            assert p.target == tgt.holes_of(outer_t[k])[0]
        else:
            assert p.target == -1
            point = np.array([p.point])
            assert points_in_polygon(point, tgt.contours[outer_t[k]])[0]
    assert all(p.source >= 0 for p in cc.pairs)


def _point_inside_body_reference(shape, outer, near):
    """The grid search written out over every grid point and every edge."""
    from shapemorph.correspond.body_point import _GRID
    from shapemorph.geometry.nesting import points_in_polygon

    rings = [shape.contours[outer]] + [shape.contours[h] for h in shape.holes_of(outer)]
    lo, hi = rings[0].min(axis=0), rings[0].max(axis=0)
    u = (np.arange(_GRID) + 0.5) / _GRID
    gx, gy = np.meshgrid(lo[0] + u * (hi[0] - lo[0]), lo[1] + u * (hi[1] - lo[1]))
    cand = np.vstack([np.column_stack([gx.ravel(), gy.ravel()]), near[None]])
    inside = points_in_polygon(cand, rings[0])
    for r in rings[1:]:
        inside &= ~points_in_polygon(cand, r)
    cand = cand[inside]
    clearance = _all_edges_distance(cand, rings)
    ok = clearance >= 0.5 * clearance.max()
    if ok[-1] and np.allclose(cand[-1], near):
        return cand[-1]
    good = cand[ok]
    return good[np.argmin(np.linalg.norm(good - near, axis=1))]


def test_point_inside_a_body_of_many_holes_equals_the_exhaustive_search():
    rng = np.random.default_rng(5)
    holes = [circle(0.3, (x, y), 16, start=rng.uniform(0, 1))[::-1]
             for x in np.arange(-3.0, 3.1, 1.5) for y in np.arange(-3.0, 3.1, 1.5) if (x, y) != (0.0, 0.0)]
    body = as_shape([rect(-4, -4, 4, 4, n_side=50)] + holes)
    assert len(body.holes_of(0)) == 24  # enough edges for the k-d tree path
    for near in ([0.0, 0.0], [1.5, 0.7], [9.0, 9.0]):
        near = np.array(near)
        assert np.array_equal(point_inside_body(body, 0, near), _point_inside_body_reference(body, 0, near))
