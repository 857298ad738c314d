"""Size correction: exact areas and centroids, factors that reach the reference, clipping."""

import numpy as np
import pytest
import shapely

from shapemorph.interpolate.size import area_moments, size_correction


def random_polygons(rng, n_frames=7, n_vertices=40):
    t = np.sort(rng.random(n_vertices)) * 2 * np.pi
    r = 1.0 + 0.4 * rng.random((n_frames, n_vertices))
    offset = rng.normal(size=(n_frames, 1, 2)) * 5
    return np.stack([r * np.cos(t), r * np.sin(t)], axis=-1) * rng.uniform(0.1, 10, (n_frames, 1, 1)) + offset


def test_areas_and_centroids_match_shapely():
    rng = np.random.default_rng(3)
    frames = random_polygons(rng)
    areas, centroids = _signed_areas_and_centroids(frames)
    for f, a, c in zip(frames, areas, centroids):
        poly = shapely.Polygon(f)
        assert a == pytest.approx(poly.area, rel=1e-12)  # counter-clockwise: positive
        np.testing.assert_allclose(c, np.array(poly.centroid.coords[0]), rtol=0, atol=1e-10 * np.ptp(f))
    flipped, _ = _signed_areas_and_centroids(frames[:, ::-1])
    np.testing.assert_allclose(flipped, -areas)


def _signed_areas_and_centroids(frames):
    twice, moments = area_moments(frames)
    return 0.5 * twice, moments / (3 * twice)[:, None]


def test_factors_give_the_reference_area_about_the_centroid():
    rng = np.random.default_rng(4)
    frames = random_polygons(rng)
    ts = np.linspace(0.1, 0.9, frames.shape[0])
    a0, a1 = 2.0, 30.0
    k, c = size_correction(frames, ts, a0, a1, max_rel=10.0)
    scaled = (frames - c[:, None]) * k[:, None, None] + c[:, None]
    areas, centroids = _signed_areas_and_centroids(scaled)
    ref = ((1 - ts) * np.sqrt(a0) + ts * np.sqrt(a1)) ** 2
    np.testing.assert_allclose(areas, ref, rtol=1e-12)
    np.testing.assert_allclose(centroids, c, atol=1e-9)  # scaling about the centroid keeps it


def test_factors_are_clipped_and_one_at_the_ends():
    rng = np.random.default_rng(5)
    frames = random_polygons(rng, n_frames=5)
    ts = np.array([0.0, 0.25, 0.5, 0.75, 1.0])
    areas, _ = _signed_areas_and_centroids(frames)
    k, _ = size_correction(frames, ts, 100 * areas.max(), 100 * areas.max(), max_rel=0.2)
    assert k[0] == k[-1] == 1.0
    np.testing.assert_array_equal(k[1:-1], 1.2)  # far too small: clipped growth
    k, _ = size_correction(frames, ts, 1e-3 * areas.min(), 1e-3 * areas.min(), max_rel=0.2)
    np.testing.assert_allclose(k[1:-1], 1 / 1.2)


def test_inside_out_frame_gets_the_largest_factor():
    square = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)
    frames = np.stack([square, square[::-1], np.zeros((4, 2)) + 0.5])
    k, c = size_correction(frames, np.array([0.3, 0.5, 0.7]), 1.0, 1.0, max_rel=0.25)
    np.testing.assert_array_equal(k, [1.0, 1.25, 1.25])
    np.testing.assert_allclose(c[2], [0.5, 0.5])  # zero area: the vertex mean
    assert np.isfinite(c).all()


def test_blocked_moments_equal_one_block(monkeypatch):
    import shapemorph.geometry.contour as contour

    frames = random_polygons(np.random.default_rng(9), n_frames=23, n_vertices=31)
    whole = area_moments(frames)
    monkeypatch.setattr(contour, "_BLOCK_ELEMENTS", 100)  # 3 frames per block, the last one short
    blocked = area_moments(frames)
    for a, b in zip(whole, blocked):
        np.testing.assert_allclose(a, b, rtol=1e-13, atol=0)
