"""Where outlines cross themselves (find_crossings, self_crossing) and their repair (split_self_crossing).

Checked against shapely: the crossing points against the rings' segments,
the repaired region against the region the fill rule gives the
self-crossing ring (the faces of the noded ring whose winding number the
rule fills).
"""

import numpy as np
import pytest
import shapely

from shapemorph.geometry.contour import signed_area
from shapemorph.geometry.intersect import crosses_itself, find_crossings, self_crossing
from shapemorph.geometry.nesting import classify_contours
from shapemorph.geometry.uncross import split_self_crossing

BOW = np.array([[0, 0], [1, 1], [1, 0], [0, 1]], float)
T = np.linspace(0, 2 * np.pi, 200, endpoint=False)
EIGHT = np.column_stack([np.sin(T), np.sin(T) * np.cos(T)])
STAR5 = np.column_stack([np.cos(np.arange(5) * 4 * np.pi / 5), np.sin(np.arange(5) * 4 * np.pi / 5)])


def region(loops, rule):
    """The filled region of the repaired loops, nested and oriented by the same rule."""
    oriented, holes, _ = classify_contours(loops, rule)
    out = shapely.Polygon()
    for c, h in zip(oriented, holes):
        if not h:
            out = out.union(shapely.Polygon(c))
    for c, h in zip(oriented, holes):
        if h:
            out = out.difference(shapely.Polygon(c))
    return out


def winding(ring, point):
    d = ring - point
    angles = np.arctan2(d[:, 1], d[:, 0])
    turn = np.diff(np.append(angles, angles[0]))
    return int(np.rint(((turn + np.pi) % (2 * np.pi) - np.pi).sum() / (2 * np.pi)))


def filled_region(ring, rule):
    """The region a fill rule paints for a self-crossing ring, from the faces of the noded ring."""
    lines = shapely.unary_union(shapely.LineString(np.vstack([ring, ring[:1]])))
    faces = shapely.get_parts(shapely.polygonize([lines]))
    keep = []
    for face in faces:
        w = winding(ring, np.asarray(face.point_on_surface().coords[0]))
        if (w != 0) if rule == "nonzero" else (w % 2 == 1):
            keep.append(face)
    return shapely.unary_union(keep)


def test_bow_tie_crossing_is_found_exactly():
    found = find_crossings(BOW)
    assert len(found) == 1 and (found.first[0], found.second[0]) == (0, 2)
    np.testing.assert_array_equal(found.points[0], [0.5, 0.5])
    assert not found.overlap[0]


@pytest.mark.parametrize("scale", [1e-300, 1e-5, 1.0, 1e9, 1e300])
def test_crossings_and_repair_do_not_depend_on_the_scale(scale):
    found = find_crossings(BOW * scale)
    np.testing.assert_array_equal(found.points, [[0.5 * scale, 0.5 * scale]])
    loops = split_self_crossing(BOW * scale)
    assert len(loops) == 2 and all(len(c) == 3 for c in loops)
    assert all(np.isfinite(c).all() for c in loops)
    areas = sorted(abs(signed_area(c / scale)) for c in loops)
    np.testing.assert_allclose(areas, [0.25, 0.25], rtol=1e-12)


def test_crossing_points_agree_with_shapely_on_random_rings():
    rng = np.random.default_rng(3)
    for _ in range(200):
        ring = rng.random((int(rng.integers(4, 12)), 2))
        found = find_crossings(ring)
        assert (len(found) > 0) == (not shapely.LinearRing(ring).is_simple)
        segs = [shapely.LineString([ring[k], ring[(k + 1) % len(ring)]]) for k in range(len(ring))]
        for i, j, p in zip(found.first, found.second, found.points):
            assert segs[i].distance(shapely.Point(p)) < 1e-12 and segs[j].distance(shapely.Point(p)) < 1e-12


def test_self_crossing_flags_each_contour_like_crosses_itself():
    rng = np.random.default_rng(11)
    contours, closed = [], []
    for k in range(300):
        n = int(rng.integers(3, 9))
        c = rng.integers(0, 4, (n, 2)).astype(float) if k % 2 else rng.random((n, 2))
        c = c[np.r_[True, np.any(np.diff(c, axis=0) != 0, axis=1)]] + [3.0 * (k % 7), 0.0]
        while len(c) > 1 and np.all(c[-1] == c[0]):
            c = c[:-1]
        if len(c) >= 3:
            contours.append(c)
            closed.append(k % 3 != 0)
    flags = self_crossing(contours, closed, chunk_pairs=17)
    assert flags.tolist() == [crosses_itself(c, f) for c, f in zip(contours, closed)]
    assert 0 < flags.sum() < len(flags)


def test_the_figure_eight_splits_into_its_two_lobes():
    loops = split_self_crossing(EIGHT)
    assert len(loops) == 2
    assert not any(crosses_itself(c) for c in loops)
    want = filled_region(EIGHT, "nonzero")
    assert region(loops, "nonzero").symmetric_difference(want).area < 1e-12


@pytest.mark.parametrize("rule,inner_filled", [("nonzero", True), ("evenodd", False)])
def test_the_pentagram_follows_the_fill_rule(rule, inner_filled):
    loops = split_self_crossing(STAR5, rule)
    got, want = region(loops, rule), filled_region(STAR5, rule)
    assert got.symmetric_difference(want).area < 1e-9
    pentagon = filled_region(STAR5, "nonzero").difference(filled_region(STAR5, "evenodd"))
    assert pentagon.area > 0.1 and (got.intersection(pentagon).area > 0.1) is inner_filled
    assert len(loops) == (1 if inner_filled else 2)


def test_spikes_are_cut_and_overlaps_refused():
    spiky = np.array([[0, 0], [2, 0], [2, 1], [3, 1], [2, 1], [2, 2], [0, 2]], float)  # a zero-width spike
    assert crosses_itself(spiky)
    loops = split_self_crossing(spiky)
    assert len(loops) == 1 and abs(signed_area(loops[0])) == pytest.approx(4.0)
    along = np.array([[0, 0], [4, 0], [4, 1], [1, 1], [1, 0], [3, 0], [3, -1], [0, -1]], float)
    assert find_crossings(along).overlap.any()
    with pytest.raises(ValueError, match="overlap along a line"):
        split_self_crossing(along)


def test_a_simple_outline_comes_back_unchanged():
    square = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)
    (loop,) = split_self_crossing(square)
    np.testing.assert_array_equal(loop, square)
    assert len(find_crossings(square)) == 0
