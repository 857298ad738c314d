"""Compatible triangulation of two polygons: brute-force and geometric references."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from shapely.geometry import LineString, Polygon

from shapemorph.interpolate.triangulate import compatible_triangulation, inside_diagonals


def _star(k: int, rng: np.random.Generator) -> np.ndarray:
    """A random star-shaped (hence simple) counter-clockwise polygon of k vertices."""
    ang = np.sort(rng.uniform(0, 2 * np.pi, k))
    r = rng.uniform(0.3, 1.0, k)
    return np.column_stack([r * np.cos(ang), r * np.sin(ang)])


def _signed(P, tri):
    a, b, c = P[tri[:, 0]], P[tri[:, 1]], P[tri[:, 2]]
    return 0.5 * ((b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0])


def _triangulations(i: int, j: int):
    """Every triangulation of the sub-polygon i..j (as lists of triangles)."""
    if j - i < 2:
        yield []
        return
    for k in range(i + 1, j):
        for left in _triangulations(i, k):
            for right in _triangulations(k, j):
                yield [(i, k, j), *left, *right]


@pytest.mark.parametrize("seed", range(12))
def test_inside_diagonals_agree_with_shapely(seed):
    P = _star(9, np.random.default_rng(seed))
    poly = Polygon(P)
    ok = inside_diagonals(P)
    for i, j in itertools.combinations(range(len(P)), 2):
        if (j - i) % len(P) in (1, len(P) - 1):
            assert ok[i, j]
            continue
        chord = LineString([P[i], P[j]])
        # Shapely: the open chord lies in the interior and meets the boundary only at its ends.
        interior = poly.contains(chord) and chord.intersection(poly.exterior).geom_type == "MultiPoint" \
            and len(chord.intersection(poly.exterior).geoms) == 2
        assert ok[i, j] == interior, (i, j)
    assert np.array_equal(ok, ok.T)


@pytest.mark.parametrize("seed", range(20))
def test_finds_a_compatible_triangulation_exactly_when_one_exists(seed):
    rng = np.random.default_rng(100 + seed)
    k = int(rng.integers(4, 8))
    P, Q = _star(k, rng), _star(k, rng)
    tri, invalid = compatible_triangulation(P, Q)
    assert tri.shape == (k - 2, 3)
    exists = any(
        all(a > 0 for a in _signed(P, np.array(t))) and all(a > 0 for a in _signed(Q, np.array(t)))
        and all(inside_diagonals(P)[a, c] and inside_diagonals(Q)[a, c] for a, _, c in t)
        for t in _triangulations(0, k - 1)
    )
    assert (invalid == 0) == exists
    # Always a triangulation of the source: it tiles P's area with positive triangles.
    area = _signed(P, tri)
    x, y = P.T
    if invalid == 0:
        assert np.all(area > 0) and np.all(_signed(Q, tri) > 0)
        assert np.isclose(area.sum(), 0.5 * (x @ np.roll(y, -1) - np.roll(x, -1) @ y))


def test_prefers_well_shaped_triangles_at_both_ends():
    # A square and its stretched copy: both diagonals are valid; the DP takes the one
    # splitting the stretched quad into less slender triangles.
    P = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    Q = np.array([[0.0, 0.0], [3.0, 0.0], [3.2, 1.0], [0.2, 1.0]])
    tri, invalid = compatible_triangulation(P, Q)
    assert invalid == 0
    edges = {tuple(sorted(e)) for t in tri for e in ((t[0], t[1]), (t[1], t[2]), (t[0], t[2]))}
    # The short diagonal of the stretched quad gives the rounder triangles there (the square does not mind).
    l02, l13 = np.linalg.norm(Q[2] - Q[0]), np.linalg.norm(Q[3] - Q[1])
    assert ((1, 3) in edges) == (l13 < l02) and ((0, 2) in edges) == (l02 < l13)


def test_no_compatible_triangulation_is_reported():
    # Two quads, each with one reflex vertex, at opposite corners: each has one inside
    # diagonal (from its reflex vertex) and they differ, so no triangulation fits both.
    P = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.8, 0.5]])  # reflex at 3: only (1, 3)
    ok_p = inside_diagonals(P)
    assert ok_p[1, 3] and not ok_p[0, 2]
    Q = np.array([[0.0, 0.0], [2.0, 0.0], [0.6, 0.6], [0.0, 2.0]])  # reflex at 2: only (0, 2)
    ok_q = inside_diagonals(Q)
    assert ok_q[0, 2] and not ok_q[1, 3]
    tri, invalid = compatible_triangulation(P, Q)
    assert invalid > 0
    assert np.all(_signed(P, tri) > 0)  # still the source's triangulation
