"""Tests for shapemorph.geometry.nesting: holes from fill rules and containment."""

import numpy as np
import pytest
import shapely

from shapemorph.geometry.contour import signed_area
from shapemorph.geometry.nesting import assign_parents, classify_contours, orient_contours


def square(cx, cy, half, ccw=True):
    pts = np.array([[cx - half, cy - half], [cx + half, cy - half],
                    [cx + half, cy + half], [cx - half, cy + half]], dtype=float)
    return pts if ccw else pts[::-1].copy()


def circle(cx, cy, r, n=40, ccw=True):
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    pts = np.column_stack([cx + r * np.cos(t), cy + r * np.sin(t)])
    return pts if ccw else pts[::-1].copy()


def nested_scene():
    """Two parts: one with a hole holding an island with its own hole; one with two holes."""
    return [
        square(0, 0, 10, ccw=True),       # 0 outer
        square(0, 0, 7, ccw=False),       # 1 hole of 0
        square(0, 0, 5, ccw=True),        # 2 island (outer)
        square(0, 0, 2, ccw=False),       # 3 hole of 2
        circle(30, 0, 8, ccw=True),       # 4 outer
        circle(27, 0, 2, ccw=False),      # 5 hole of 4
        circle(33, 0, 2, ccw=False),      # 6 hole of 4
    ]


EXPECTED_HOLES = [False, True, False, True, False, True, True]
EXPECTED_PARENTS = [-1, 0, -1, 2, -1, 4, 4]


@pytest.mark.parametrize("rule", ["nonzero", "evenodd"])
def test_nested_scene(rule):
    contours = nested_scene()
    oriented, holes, parents = classify_contours(contours, rule)
    assert holes == EXPECTED_HOLES
    assert parents == EXPECTED_PARENTS
    for c, h in zip(oriented, holes):
        assert (signed_area(c) < 0) == h


@pytest.mark.parametrize("seed", range(5))
def test_order_and_orientation_independence(seed):
    rng = np.random.default_rng(seed)
    contours = nested_scene()
    perm = rng.permutation(len(contours))
    flip = rng.random(len(contours)) < 0.5
    shuffled = [contours[k][::-1].copy() if f else contours[k] for k, f in zip(perm, flip)]
    # Even-odd ignores orientation entirely.
    _, holes, parents = classify_contours(shuffled, "evenodd")
    assert holes == [EXPECTED_HOLES[k] for k in perm]
    inverse = np.argsort(perm)
    assert parents == [-1 if EXPECTED_PARENTS[k] < 0 else int(inverse[EXPECTED_PARENTS[k]])
                       for k in perm]
    # Nonzero: order does not matter, and neither does reversing every contour at once.
    for variant in ([contours[k] for k in perm], [contours[k][::-1].copy() for k in perm]):
        _, holes_nz, parents_nz = classify_contours(variant, "nonzero")
        assert holes_nz == holes
        assert parents_nz == parents


def test_evenodd_and_nonzero_differ_on_same_direction_squares():
    same = [square(0, 0, 10), square(0, 0, 4)]
    assert classify_contours(same, "evenodd")[1:] == ([False, True], [-1, 0])
    # Nonzero: winding 2 inside the inner square, still filled: not a hole.
    assert classify_contours(same, "nonzero")[1:] == ([False, False], [-1, -1])
    opposite = [square(0, 0, 10), square(0, 0, 4, ccw=False)]
    assert classify_contours(opposite, "nonzero")[1:] == ([False, True], [-1, 0])
    # TrueType convention (outer clockwise, hole counter-clockwise) works the same.
    truetype = [square(0, 0, 10, ccw=False), square(0, 0, 4, ccw=True)]
    oriented, holes, parents = classify_contours(truetype, "nonzero")
    assert (holes, parents) == ([False, True], [-1, 0])
    assert signed_area(oriented[0]) > 0 > signed_area(oriented[1])


def test_inputs_not_mutated_and_outputs_are_copies():
    contours = [square(0, 0, 10, ccw=False), square(0, 0, 4, ccw=False)]
    before = [c.copy() for c in contours]
    oriented, _, _ = classify_contours(contours, "evenodd")
    for c, b, o in zip(contours, before, oriented):
        np.testing.assert_array_equal(c, b)
        assert not np.shares_memory(c, o)
        assert o.dtype == np.float64 and o.flags.c_contiguous


def test_hole_touching_its_outer_at_a_vertex():
    outer = np.array([[0, 0], [10, 0], [10, 10], [0, 10]], dtype=float)
    # A diamond hole whose left vertex lies on the outer's left edge.
    hole = np.array([[0, 5], [5, 8], [8, 5], [5, 2]], dtype=float)
    _, holes, parents = classify_contours([hole, outer], "evenodd")
    assert holes == [True, False] and parents == [1, -1]


def test_parent_is_smallest_enclosing_outer():
    contours = [square(0, 0, 20), square(0, 0, 15, ccw=False), square(0, 0, 10),
                square(3, 3, 1, ccw=False)]
    _, holes, parents = classify_contours(contours, "nonzero")
    assert holes == [False, True, False, True]
    assert parents == [-1, 0, -1, 2]


def test_against_shapely_depth_on_random_rings():
    rng = np.random.default_rng(7)
    contours = []
    for k in range(6):  # six separate stacks of concentric, jittered circles
        cx, cy = 100.0 * k, rng.uniform(-5, 5)
        radii = np.sort(rng.uniform(1, 40, size=rng.integers(1, 5)))[::-1]
        for j, r in enumerate(radii):
            contours.append(circle(cx + rng.uniform(-0.1, 0.1), cy, r * (1 - 0.05 * j),
                                   n=int(rng.integers(12, 80)), ccw=bool(rng.random() < 0.5)))
    polys = [shapely.Polygon(c) for c in contours]
    depth = [sum(p.contains(q) for p in polys if p is not q) for q in polys]
    _, holes, _ = classify_contours(contours, "evenodd")
    assert holes == [d % 2 == 1 for d in depth]


def test_orient_and_assign_parents_for_given_holes():
    contours = [square(5, 5, 1, ccw=True), square(0, 0, 10, ccw=False), square(20, 0, 3)]
    assert assign_parents(contours, [True, False, False]) == [1, -1, -1]
    oriented = orient_contours(contours, [True, False, False])
    assert signed_area(oriented[0]) < 0 < signed_area(oriented[1])


def test_bad_fill_rule_and_empty_input():
    with pytest.raises(ValueError, match="nonzero"):
        classify_contours([square(0, 0, 1)], "even-odd")
    assert classify_contours([], "nonzero") == ([], [], [])


@pytest.mark.parametrize("scale", [1e300, 1e-300, 1e-3])
def test_extreme_scales(scale):
    import warnings

    contours = [c * scale + 5 * scale for c in nested_scene()]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        oriented, holes, parents = classify_contours(contours, "evenodd")
    assert holes == EXPECTED_HOLES and parents == EXPECTED_PARENTS
    np.testing.assert_array_equal(np.abs(oriented[0]).max(), np.abs(contours[0]).max())


def test_many_small_contours_in_a_large_wiggly_one_match_shapely():
    rng = np.random.default_rng(3)
    t = np.linspace(0, 2 * np.pi, 6000, endpoint=False)
    r = 100 * (1 + 0.3 * np.sin(37 * t))
    big = np.column_stack([r * np.cos(t), r * np.sin(t)])
    centres = rng.uniform(-130, 130, size=(400, 2))
    small = [circle(x, y, 0.5, n=8) for x, y in centres]
    body = shapely.Polygon(big)
    expected = [body.contains(shapely.Polygon(c)) for c in small]
    keep = [k for k, c in enumerate(small)
            if body.contains(shapely.Polygon(c)) or body.disjoint(shapely.Polygon(c))]
    contours = [big] + [small[k] for k in keep]
    _, holes, parents = classify_contours(contours, "evenodd")
    assert holes[1:] == [expected[k] for k in keep]
    assert parents[1:] == [0 if expected[k] else -1 for k in keep]
    assert 50 < sum(holes) < len(keep)
