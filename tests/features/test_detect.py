"""Feature detection on reference shapes, invariances, open curves and smoothing."""

import numpy as np
import pytest

from shapemorph.features import (
    detect_features,
    feature_sharpness,
    ipan_sharpness,
    suppress_non_maxima,
)
from shapemorph.geometry import as_contour
from shapemorph.params import DetectionParams


def polygon_with_edge_points(corners, per_edge):
    """Closed polygon through ``corners`` with ``per_edge`` points per edge (corners first)."""
    corners = np.asarray(corners, dtype=float)
    t = np.arange(per_edge) / per_edge
    nxt = np.roll(corners, -1, axis=0)
    return np.vstack([a + (b - a) * t[:, None] for a, b in zip(corners, nxt)])


def rectangle(per_side):
    return polygon_with_edge_points([(0, 0), (4, 0), (4, 1), (0, 1)], per_side)


def star(n_points=5, r_out=1.0, r_in=0.4):
    k = np.arange(2 * n_points)
    r = np.where(k % 2 == 0, r_out, r_in)
    a = np.pi / 2 + k * np.pi / n_points
    return np.column_stack([r * np.cos(a), r * np.sin(a)])


def ellipse(n, a=4.0, b=1.0):
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    return np.column_stack([a * np.cos(t), b * np.sin(t)])


def irregular_polygon(seed=1, n=24):
    """A star-shaped polygon with distinct, well-separated sharpness values."""
    rng = np.random.default_rng(seed)
    angle = np.sort(rng.uniform(0, 2 * np.pi, n))
    radius = rng.uniform(0.4, 1.0, n)
    return np.column_stack([radius * np.cos(angle), radius * np.sin(angle)])


def zigzag_square(teeth=10, amplitude=0.03, seed=0):
    """Unit square whose edges carry zig-zags of jittered height (2 vertices per tooth)."""
    rng = np.random.default_rng(seed)
    corners = np.array([(0, 0), (1, 0), (1, 1), (0, 1)], dtype=float)
    points = []
    for a, b in zip(corners, np.roll(corners, -1, axis=0)):
        d = b - a
        outward = np.array([d[1], -d[0]])
        for j in range(2 * teeth):
            height = amplitude * rng.uniform(0.5, 1.5) if j % 2 else 0.0
            points.append(a + j / (2 * teeth) * d + height * outward)
    return np.array(points)


def detected_input_ids(points, params=DetectionParams(), closed=True):
    """Detected vertices in the caller's numbering."""
    contour = as_contour(points, closed=closed)
    return set(contour.input_index[detect_features(contour, params)].tolist())


# --- reference shapes -------------------------------------------------------


@pytest.mark.parametrize("per_side", [1, 2, 50])
def test_rectangle_has_its_four_corners(per_side):
    found = detect_features(rectangle(per_side))
    np.testing.assert_array_equal(found, np.arange(4) * per_side)


def test_rectangle_with_uneven_sampling():
    rng = np.random.default_rng(0)
    corners = [(0, 0), (4, 0), (4, 1), (0, 1)]
    pieces = []
    for a, b in zip(np.array(corners, float), np.roll(np.array(corners, float), -1, 0)):
        t = np.concatenate([[0.0], np.sort(rng.uniform(0, 1, int(rng.integers(1, 40))))])
        pieces.append(a + (b - a) * t[:, None])
    points = np.vstack(pieces)
    starts = np.cumsum([0] + [len(p) for p in pieces[:-1]])
    np.testing.assert_array_equal(detect_features(points), starts)


def test_star_has_ten_points_convex_and_concave():
    np.testing.assert_array_equal(detect_features(star()), np.arange(10))


def test_dense_star_has_ten_points():
    points = polygon_with_edge_points(star(), 20)
    np.testing.assert_array_equal(detect_features(points), np.arange(10) * 20)


@pytest.mark.parametrize("n", [64, 500, 2000])
def test_circle_has_no_features(n):
    assert detect_features(ellipse(n, 1.0, 1.0)).size == 0


@pytest.mark.parametrize("n", [200, 400, 1000])
def test_ellipse_has_two_features_at_the_major_axis(n):
    found = detect_features(ellipse(n))
    assert found.size == 2
    # The ends of the major axis are vertices 0 and n/2; discrete sampling of
    # the arms may move the sharpest triangle a vertex or two.
    ends = np.array([0, n // 2])
    distance = np.abs(found[:, None] - ends[None, :])
    distance = np.minimum(distance, n - distance).min(axis=1)
    assert (distance <= max(2, n // 100)).all()
    assert abs(found[1] - found[0] - n // 2) <= 2 * max(2, n // 100)


def test_return_type_and_contour_input():
    points = star()
    found = detect_features(points)
    assert found.dtype == np.int64
    assert np.all(np.diff(found) > 0)
    np.testing.assert_array_equal(detect_features(as_contour(points)), found)


def test_input_not_mutated():
    points = rectangle(10)
    copy = points.copy()
    detect_features(points, DetectionParams(smooth="auto"))
    np.testing.assert_array_equal(points, copy)


# --- invariances ------------------------------------------------------------


SHAPES = {
    "irregular": irregular_polygon(),
    "irregular_dense": polygon_with_edge_points(irregular_polygon(seed=2, n=15), 7),
    "star": polygon_with_edge_points(star(), 5),
}


@pytest.mark.parametrize("name", sorted(SHAPES))
def test_similarity_invariance(name):
    points = SHAPES[name]
    base = detected_input_ids(points)
    assert len(base) >= 4
    theta = 0.7
    rot = np.array([[np.cos(theta), -np.sin(theta)], [np.sin(theta), np.cos(theta)]])
    assert detected_input_ids(points @ rot.T) == base
    assert detected_input_ids(points * 37.5) == base
    assert detected_input_ids(points * 1e-3) == base
    assert detected_input_ids(points + np.array([123.0, -45.0])) == base
    assert detected_input_ids(3.0 * points @ rot.T + np.array([-7.0, 2.0])) == base


@pytest.mark.parametrize("name", sorted(SHAPES))
def test_start_vertex_and_orientation_invariance(name):
    points = SHAPES[name]
    n = len(points)
    base = detected_input_ids(points)
    for shift in (1, 5, n // 2, n - 1):
        rolled = np.roll(points, -shift, axis=0)  # rolled[i] is points[(i + shift) % n]
        got = {(i + shift) % n for i in detected_input_ids(rolled)}
        assert got == base
    reversed_ids = {n - 1 - i for i in detected_input_ids(points[::-1])}
    assert reversed_ids == base


def test_clockwise_input_gives_the_same_corners():
    points = irregular_polygon(seed=4)
    cw = points[::-1].copy()
    n = len(points)
    assert {n - 1 - i for i in detected_input_ids(cw)} == detected_input_ids(points)


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_stable_under_inserting_points_on_edges(seed):
    corners = irregular_polygon(seed=seed, n=12)
    base = detect_features(corners)
    rng = np.random.default_rng(seed)
    pieces, corner_ids = [], []
    for a, b in zip(corners, np.roll(corners, -1, axis=0)):
        corner_ids.append(sum(len(p) for p in pieces))
        t = np.concatenate([[0.0], np.sort(rng.uniform(0.05, 0.95, int(rng.integers(0, 12))))])
        pieces.append(a + (b - a) * t[:, None])
    dense = np.vstack(pieces)
    found = detect_features(dense)
    np.testing.assert_array_equal(found, np.array(corner_ids)[base])


# --- open curves ------------------------------------------------------------


def test_open_l_shape_gives_corner_and_endpoints():
    leg = np.linspace(0, 1, 30, endpoint=False)
    bottom = np.column_stack([leg, np.zeros_like(leg)])
    right = np.column_stack([np.ones(31), np.linspace(0, 1, 31)])
    points = np.vstack([bottom, right])
    np.testing.assert_array_equal(detect_features(points, closed=False), [0, 30, 60])


def test_open_straight_line_gives_only_endpoints():
    points = np.column_stack([np.linspace(0, 3, 40), np.zeros(40)])
    np.testing.assert_array_equal(detect_features(points, closed=False), [0, 39])


def test_open_zigzag_keeps_its_corners():
    points = np.array([(0, 0), (1, 1), (2, 0), (3, 1), (4, 0)], dtype=float)
    dense = polygon_with_edge_points(points, 10)[:-9]  # open: drop the closing edge
    found = detect_features(dense, closed=False)
    np.testing.assert_array_equal(found, [0, 10, 20, 30, 40])


# --- smoothing --------------------------------------------------------------


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_auto_smoothing_keeps_only_the_main_corners(seed):
    points = zigzag_square(seed=seed)
    raw = detect_features(points)
    smooth = detect_features(points, DetectionParams(smooth="auto"))
    corners = np.arange(4) * 20
    assert raw.size >= 8
    assert smooth.size == 4
    distance = np.abs(smooth[:, None] - corners[None, :])
    distance = np.minimum(distance, len(points) - distance)
    assert (distance.min(axis=1) <= 2).all()
    assert len(set(distance.argmin(axis=1))) == 4


def test_explicit_sigma_and_iterations():
    points = zigzag_square(seed=0)
    sigma = float(as_contour(points).edge_lengths.mean())
    auto = detect_features(points, DetectionParams(smooth="auto"))
    np.testing.assert_array_equal(detect_features(points, DetectionParams(smooth=sigma)), auto)
    twice = detect_features(points, DetectionParams(smooth=sigma, smooth_iterations=2))
    assert twice.size == 4
    np.testing.assert_array_equal(
        detect_features(points, DetectionParams(smooth=0.0)), detect_features(points)
    )


# --- feature_sharpness --------------------------------------------------------


def test_feature_sharpness_matches_ipan_at_scale_one():
    points = irregular_polygon()
    contour = as_contour(points)
    length = contour.perimeter
    want = ipan_sharpness(contour.points, True, 0.015 * length, 0.03 * length, np.deg2rad(165))
    got = feature_sharpness(points)
    np.testing.assert_array_equal(np.isnan(got), np.isnan(want))
    np.testing.assert_allclose(got[~np.isnan(got)], want[~np.isnan(want)])


def test_feature_sharpness_scale_persistence():
    points = rectangle(50)
    at1 = feature_sharpness(points)
    at2 = feature_sharpness(points, scale=2.0)
    corners = np.arange(4) * 50
    assert np.isfinite(at1[corners]).all() and np.isfinite(at2[corners]).all()
    # The larger window sees the corners from farther away.
    assert np.isfinite(at2).sum() > np.isfinite(at1).sum()
    with pytest.raises(ValueError):
        feature_sharpness(points, scale=0.0)


@pytest.mark.parametrize("closed", [True, False])
def test_detect_is_the_two_passes(closed):
    rng = np.random.default_rng(9)
    t = np.linspace(0, 2 * np.pi, 300, endpoint=False)
    r = 1 + 0.3 * np.sin(5 * t) + rng.normal(0, 0.01, t.size)
    points = np.column_stack([r * np.cos(t), r * np.sin(t)])
    if not closed:
        points = points[:200]
    contour = as_contour(points, closed=closed)
    length = contour.perimeter
    sigma = ipan_sharpness(contour.points, closed, 0.015 * length, 0.03 * length, np.deg2rad(165))
    want = suppress_non_maxima(contour.points, closed, sigma, 0.03 * length)
    if not closed:
        want = np.union1d(want, [0, contour.n_vertices - 1])
    np.testing.assert_array_equal(detect_features(contour), want)
