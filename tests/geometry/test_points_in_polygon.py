"""The crossing-number test, direct and in strips, against shapely."""

import numpy as np
import pytest
import shapely

import shapemorph.geometry.nesting as nesting
from shapemorph import native
from shapemorph.geometry.nesting import points_in_polygon


def star(n, seed):
    rng = np.random.default_rng(seed)
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    r = 1 + 0.4 * np.cos(5 * t + seed) + 0.05 * rng.random(n)
    return np.c_[r * np.cos(t), r * np.sin(t)]


@pytest.mark.parametrize("compiled", [True, False])
@pytest.mark.parametrize("m, n", [(10, 30), (50, 5000), (600, 500), (1000, 100)])
def test_matches_shapely_on_both_paths(m, n, compiled, monkeypatch):
    if not compiled:
        monkeypatch.setattr(native, "_LIB", None)
    poly = star(n, m)
    pts = np.random.default_rng(n).uniform(-1.5, 1.5, (m, 2))
    truth = shapely.contains_xy(shapely.Polygon(poly), pts[:, 0], pts[:, 1])
    np.testing.assert_array_equal(points_in_polygon(pts, poly), truth)
    for direct in (0, 1 << 40):  # force strips, then force the direct test
        monkeypatch.setattr(nesting, "_PIP_DIRECT", direct)
        monkeypatch.setattr(nesting, "_PIP_DIRECT_NATIVE", direct)
        np.testing.assert_array_equal(points_in_polygon(pts, poly), truth)


def test_compiled_and_numpy_tests_agree_on_boundaries(numpy_path):
    """Points on vertices, on edges and level with horizontal edges: the same answer both ways."""
    rng = np.random.default_rng(7)
    grid = np.array([[x, y] for x in range(5) for y in range(5)], float)
    polys = [grid[rng.choice(25, 8, replace=False)] for _ in range(40)]  # self-crossing rings too
    pts = np.vstack([grid, (grid[:-1] + grid[1:]) / 2, rng.uniform(-1, 5, (100, 2)), [[np.nan, 1.0]]])
    for p in polys:
        np.testing.assert_array_equal(points_in_polygon(pts, p), numpy_path(points_in_polygon, pts, p))


def test_points_level_with_vertices_and_horizontal_edges():
    square = np.array([[0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2]], float)  # an L
    pts = np.array([[0.5, 1.0], [1.5, 1.0], [0.5, 0.5], [1.5, 1.5], [0.5, 1.5], [3.0, 1.0]])
    np.testing.assert_array_equal(points_in_polygon(pts, square), [True, False, True, False, True, False])
