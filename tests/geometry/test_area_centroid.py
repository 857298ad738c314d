"""Area centroids, the points the frames turn and scale about, against shapely."""

from __future__ import annotations

import numpy as np
import pytest
from shapely.geometry import Polygon

from shapemorph.geometry.contour import area_centroid, area_centroids, shape_centroid


def _star(n: int, seed: int, centre=(0.0, 0.0), size=1.0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    a = np.sort(rng.uniform(0, 2 * np.pi, n))
    r = rng.uniform(0.4, 1.0, n)
    return size * np.column_stack([r * np.cos(a), r * np.sin(a)]) + centre


@pytest.mark.parametrize("seed", range(6))
def test_area_centroids_match_shapely(seed):
    polys = np.stack([_star(30, seed * 10 + k, centre=(k, -2 * k)) for k in range(4)])
    got, areas = area_centroids(polys)
    for p, g, a in zip(polys, got, areas):
        ref = Polygon(p)
        np.testing.assert_allclose(g, [ref.centroid.x, ref.centroid.y], atol=1e-12)
        assert a == pytest.approx(ref.area, rel=1e-12)  # counter-clockwise: positive
    np.testing.assert_allclose(area_centroid(polys[0]), got[0], atol=0)


def test_area_centroid_ignores_how_densely_a_side_is_sampled():
    side = np.linspace(0.0, 1.0, 50, endpoint=False)
    dense = np.concatenate([np.column_stack([side, 0 * side]), [[1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]])
    assert dense.mean(axis=0)[1] < 0.1  # the vertex mean is pulled to the dense side
    np.testing.assert_allclose(area_centroid(dense), [0.5, 0.5], atol=1e-12)


@pytest.mark.parametrize("scale", [1e-300, 1.0, 1e300])
def test_area_centroid_at_extreme_scales(scale):
    p = _star(20, 3, centre=(0.3, 0.2))
    np.testing.assert_allclose(area_centroid(p * scale) / scale, area_centroid(p), rtol=1e-12)
    np.testing.assert_allclose(shape_centroid(p * scale, [0, 20], [True], [False]) / scale, area_centroid(p),
                               rtol=1e-12)


def test_a_flat_polygon_gets_its_vertex_mean():
    line = np.array([[0.0, 0.0], [1.0, 1.0], [3.0, 3.0]])
    np.testing.assert_allclose(area_centroid(line), line.mean(axis=0))


def test_shape_centroid_subtracts_holes_and_skips_open_curves():
    outer = np.array([[0.0, 0.0], [4.0, 0.0], [4.0, 3.0], [0.0, 3.0]])
    hole = np.array([[0.5, 0.5], [0.5, 2.5], [1.5, 2.5], [1.5, 0.5]])  # clockwise, as drawn
    part = _star(25, 9, centre=(7.0, 1.0), size=0.8)
    curve = np.array([[10.0, 10.0], [12.0, 11.0], [14.0, 10.0]])
    pts = np.concatenate([outer, hole, part, curve])
    splits = [0, 4, 8, 33, 36]
    got = shape_centroid(pts, splits, [True, True, True, False], [False, True, False, False])
    ref = Polygon(outer, [hole]).union(Polygon(part)).centroid
    np.testing.assert_allclose(got, [ref.x, ref.y], atol=1e-12)
    # Only open curves: no area, the vertex mean.
    np.testing.assert_allclose(shape_centroid(curve, [0, 3], [False], [False]), curve.mean(axis=0))
