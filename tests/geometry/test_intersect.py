"""Tests for shapemorph.geometry.intersect against shapely's is_simple."""

import numpy as np
import pytest
import shapely

from shapemorph.geometry.intersect import contours_cross, crosses_itself, find_crossings


@pytest.mark.parametrize(
    "points, closed, expected",
    [
        ([[0, 0], [1, 0], [1, 1], [0, 1]], True, False),
        ([[0, 0], [1, 1], [1, 0], [0, 1]], True, True),  # bow tie
        ([[0, 1], [2, 3], [3, 0], [1, 2], [0, 0]], True, True),  # a vertex on another edge
        ([[0, 0], [2, 0], [1, 0], [1, 1]], True, True),  # a spike folding back on itself
        ([[0, 0], [1, 0], [1, 1], [0, 0]], False, False),  # an open loop ending where it starts
        ([[0, 0], [2, 0], [2, 1], [1, -1]], False, True),
        ([[0, 0], [1, 0], [0, 1]], True, False),
    ],
)
def test_known_cases(points, closed, expected):
    assert crosses_itself(np.array(points, float), closed) is expected


def test_agrees_with_shapely_on_random_polylines():
    rng = np.random.default_rng(7)
    for trial in range(1500):
        n = int(rng.integers(3, 25))
        # Grid points make touching and collinear overlaps common; floats, proper crossings.
        p = rng.integers(0, 4, (n, 2)).astype(float) if trial % 2 else rng.random((n, 2))
        p = p[np.r_[True, np.any(np.diff(p, axis=0) != 0, axis=1)]]
        closed = trial % 3 != 0
        while closed and len(p) > 1 and np.all(p[-1] == p[0]):
            p = p[:-1]
        if len(p) < 3:
            continue
        simple = (shapely.LinearRing(p) if closed else shapely.LineString(p)).is_simple
        assert crosses_itself(p, closed, chunk_pairs=5) is (not simple), (closed, p.tolist())


def test_scale_does_not_matter():
    bow = np.array([[0, 0], [1, 1], [1, 0], [0, 1]], float)
    square = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)
    for s in (1e-300, 1e300):
        assert crosses_itself(bow * s) and not crosses_itself(square * s)


def test_large_simple_outline_is_fast():
    import time

    t = np.linspace(0, 2 * np.pi, 200_000, endpoint=False)
    r = 1 + 0.3 * np.sin(7 * t)
    started = time.perf_counter()
    assert not crosses_itself(np.column_stack([r * np.cos(t), r * np.sin(t)]))
    assert time.perf_counter() - started < 5.0


def _random_polyline(rng, trial):
    n = int(rng.integers(3, 15))
    p = rng.integers(0, 5, (n, 2)).astype(float) if trial % 2 else rng.random((n, 2)) * 4
    p = p[np.r_[True, np.any(np.diff(p, axis=0) != 0, axis=1)]]
    while len(p) > 1 and np.all(p[-1] == p[0]):
        p = p[:-1]
    return p


def test_several_polylines_agree_with_shapely():
    rng = np.random.default_rng(11)
    seen = set()
    for trial in range(1500):
        lines = [_random_polyline(rng, trial) for _ in range(int(rng.integers(2, 4)))]
        closed = [bool(rng.random() < 0.7) for _ in lines]
        if any(len(p) < 3 for p in lines):
            continue
        geoms = [shapely.LinearRing(p) if c else shapely.LineString(p) for p, c in zip(lines, closed)]
        expected = not all(g.is_simple for g in geoms) or any(
            geoms[i].intersects(geoms[j]) for i in range(len(geoms)) for j in range(i + 1, len(geoms))
        )
        seen.add(expected)
        assert contours_cross(lines, closed, chunk_pairs=7) is expected, (closed, [p.tolist() for p in lines])
    assert seen == {True, False}


def test_contours_that_only_touch_or_nest():
    square = np.array([[0, 0], [4, 0], [4, 4], [0, 4]], float)
    inner = np.array([[1, 1], [1, 3], [3, 3], [3, 1]], float)
    assert not contours_cross([square, inner])
    assert contours_cross([square, inner + [1, 0]])  # shares the edge x = 4
    assert contours_cross([square, inner + [0, 2.5]])  # sticks out
    assert not contours_cross([square, inner + [10, 0]])
    assert contours_cross([square, square[::-1] + [4, 4]])  # one corner in common


def test_one_polyline_as_crosses_itself():
    bow = np.array([[0, 0], [1, 1], [1, 0], [0, 1]], float)
    assert contours_cross([bow]) and contours_cross([bow[:3]], [False]) is False
    assert not contours_cross([])
    with pytest.raises(ValueError, match="flags"):
        contours_cross([bow, bow], [True])


def _bits(x):
    return np.ascontiguousarray(x, dtype=np.float64).view(np.uint64)


@pytest.mark.parametrize("closed", [True, False])
def test_compiled_crossing_search_equals_numpy(closed, numpy_path):
    """Every crossing, touch and overlap, with its point, as the numpy path finds them, bit for bit
    (-0.0 told from 0.0): random tangles, grid points (collinear overlaps, vertices touching edges),
    tiny, huge and far-off coordinates; with and without the length limit along the polyline."""
    import os

    from shapemorph import native

    if "crossings" in os.environ.get("SHAPEMORPH_NATIVE_OFF", ""):
        pytest.skip("the crossings kernel is switched off by SHAPEMORPH_NATIVE_OFF")
    assert getattr(native.library(), "sm_edge_meetings", None) is not None  # the kernel, not numpy twice
    rng = np.random.default_rng(11)
    checked = 0
    for k in range(300):
        n = int(rng.integers(3, 60))
        P = rng.normal(size=(n, 2))
        if k % 3 == 1:
            P = np.round(P * 2) / 2  # on a grid: collinear edges and touching vertices
        if k % 3 == 2:
            scale = 10.0 ** rng.integers(-200, 200)
            P = (P + 10.0 ** rng.integers(0, 6)) * scale  # tiny to huge, and far from the origin
        step = np.any(np.diff(P, axis=0, append=P[:1] if closed else P[-1:]) != 0, axis=1)
        P = P[step | (not closed and np.arange(P.shape[0]) == P.shape[0] - 1)]
        if P.shape[0] < 3:
            continue
        total = float(np.hypot(*np.diff(P, axis=0).T).sum())
        for within in (None, 0.1 * total, float("inf"), -float("inf")):
            a = find_crossings(P, closed, within=within)
            b = numpy_path(find_crossings, P, closed, within=within)
            for field in ("first", "second", "overlap"):
                np.testing.assert_array_equal(getattr(a, field), getattr(b, field))
            np.testing.assert_array_equal(_bits(a.points), _bits(b.points))
            checked += len(a)
    assert checked > 100


def test_the_length_limit_finds_the_small_loops_only():
    # A bottom edge that curls into a small loop, and a bow tie across the whole shape.
    P = np.array([(0, 0), (4, 0), (5, 1), (4.5, 1.5), (4.2, -0.5), (10, 0), (0, 10), (10, 10), (0, 5)], dtype=float)
    everything = find_crossings(P, True)
    assert len(everything) >= 2
    near = find_crossings(P, True, within=3.0)
    assert len(near) == 1 and (near.first[0], near.second[0]) == (1, 3)
