"""The compiled IPAN99 kernel (``src/kernels/ipan.c``) against the numpy path.

Detected indices must be identical and sharpness equal within 1e-12, NaN
where NaN.  Below an opening angle of 1e-3 rad arccos turns one rounding unit
of the cosine into more than 1e-12, and numpy's own choice among samples in
one direction from p rests on its arctan2 and sort; there the cosines must
agree to four units in the last place instead.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest

import shapemorph
from shapemorph.features import detect_features, feature_sharpness, ipan, ipan_native
from shapemorph.geometry.contour import as_contour
from shapemorph.params import DetectionParams

BENCHMARKS = Path(__file__).resolve().parents[2] / "benchmarks"
DATA = Path(shapemorph.__file__).resolve().parent / "data"
ATOL = 1e-12
# Below this opening angle the comparison is made on the cosine.
TINY_RAD = 1e-3
COS_ATOL = 4 * np.finfo(float).eps / 2


@pytest.fixture
def kernels(kernels):
    """The shared requirement, plus the IPAN entry points in the loaded library."""
    if not ipan_native.available():
        pytest.fail("the compiled kernels load but lack the IPAN entry points (a stale build?)")
    return kernels


@pytest.fixture
def same(numpy_path):
    """``same(points, closed, d_min, d_max, alpha_max_rad)``: both passes agree."""

    def check(points, closed, d_min, d_max, alpha_max_rad):
        args = (points, closed, d_min, d_max, alpha_max_rad)
        got, want = ipan.ipan_sharpness(*args), numpy_path(ipan.ipan_sharpness, *args)
        _assert_same_sharpness(got, want)
        found, expected = ipan._ipan_features(*args), numpy_path(ipan._ipan_features, *args)
        np.testing.assert_array_equal(found, expected)
        assert found.dtype == np.int64

    return check


def _assert_same_sharpness(got: np.ndarray, want: np.ndarray) -> None:
    assert got.shape == want.shape and got.dtype == want.dtype == np.float64
    np.testing.assert_array_equal(np.isnan(got), np.isnan(want))
    g, w = got[~np.isnan(got)], want[~np.isnan(want)]
    tiny = np.pi - w < TINY_RAD
    np.testing.assert_allclose(g[~tiny], w[~tiny], rtol=0, atol=ATOL)
    np.testing.assert_allclose(np.cos(np.pi - g[tiny]), np.cos(np.pi - w[tiny]), rtol=0, atol=COS_ATOL)


def _perimeter(points: np.ndarray, closed: bool) -> float:
    ring = np.vstack([points, points[:1]]) if closed else points
    return float(np.hypot(*np.diff(ring, axis=0).T).sum())


def _window(rng: np.random.Generator, points: np.ndarray, closed: bool):
    length = _perimeter(points, closed)
    rel, ratio = rng.uniform(0.005, 0.15), rng.uniform(1.0, 3.0)
    return rel * length, rel * ratio * length, np.deg2rad(rng.uniform(120.0, 178.0))


def _star(rng: np.random.Generator, n: int) -> np.ndarray:
    """A star-shaped polygon, non-convex, with uneven angular spacing."""
    angle = np.sort(rng.uniform(0.0, 2.0 * np.pi, n))
    radius = rng.uniform(0.3, 1.0, n)
    return np.column_stack([radius * np.cos(angle), radius * np.sin(angle)])


def _wobbly(rng: np.random.Generator, n: int, kind: str) -> np.ndarray:
    """A smooth closed curve with noise, hair-pin spikes or a sawtooth."""
    t = np.sort(rng.uniform(0.0, 2.0 * np.pi, n))
    r = 1.0 + 0.3 * np.sin(5.0 * t)
    if kind == "noise":
        r = r + rng.normal(0.0, 0.01, n)
    elif kind == "spikes":
        r = r + 0.4 * (np.arange(n) % 11 == 0)
    elif kind == "sawtooth":
        r = r + 0.02 * (np.arange(n) % 2)
    return np.column_stack([r * np.cos(t), r * np.sin(t)])


def _subdivided(corners: np.ndarray, per_side: int) -> np.ndarray:
    """A polygon with ``per_side`` collinear vertices on every side."""
    t = np.arange(per_side) / per_side
    nxt = np.roll(corners, -1, axis=0)
    return np.vstack([a + (b - a) * t[:, None] for a, b in zip(corners, nxt)])


def _bundled() -> list[np.ndarray]:
    shapes = []
    for path in sorted(DATA.glob("*.json")):
        for points in json.loads(path.read_text())["contours"]:
            shapes.append(as_contour(np.asarray(points, dtype=float)).points)
    return shapes


def _benchmark_pair(n: int) -> tuple[np.ndarray, np.ndarray]:
    sys.path.insert(0, str(BENCHMARKS))
    try:
        from compare_speed import synthetic_pair
    finally:
        sys.path.remove(str(BENCHMARKS))
    return synthetic_pair(n)


def test_random_star_polygons(same):
    rng = np.random.default_rng(20260101)
    for _ in range(300):
        points = _star(rng, int(rng.integers(4, 60)))
        same(points, True, *_window(rng, points, True))


def test_random_walks_open_and_closed(same):
    # Self-intersecting polylines: arms that cross, curl and double back.
    rng = np.random.default_rng(20260102)
    for trial in range(300):
        points = np.cumsum(rng.normal(size=(int(rng.integers(3, 50)), 2)), axis=0)
        closed = trial % 2 == 0
        same(points, closed, *_window(rng, points, closed))


@pytest.mark.parametrize("kind", ["smooth", "noise", "spikes", "sawtooth"])
def test_dense_noisy_contours(same, kind):
    rng = np.random.default_rng(20260103)
    for n in (1500, 3000):
        points = _wobbly(rng, n, kind)
        length = _perimeter(points, True)
        same(points, True, 0.015 * length, 0.03 * length, np.deg2rad(165.0))
        same(points[: n // 3], False, 0.02 * length, 0.05 * length, np.deg2rad(170.0))


def test_open_curves(same):
    rng = np.random.default_rng(20260104)
    for _ in range(60):
        n = int(rng.integers(3, 300))
        t = np.linspace(0.0, rng.uniform(0.5, 4.0) * np.pi, n)
        points = np.column_stack([np.cos(t), np.sin(t)]) * (1.0 + 0.2 * t)[:, None]
        points = points + rng.normal(0.0, rng.choice([0.0, 1e-3, 1e-2]), points.shape)
        same(points, False, *_window(rng, points, False))


@pytest.mark.parametrize("per_side", [1, 2, 3, 5, 8, 25])
def test_collinear_runs_with_exact_grid_ties(same, per_side):
    # Axis-aligned sides put vertices and grid samples exactly on d_min, d_max and one line.
    points = _subdivided(np.array([(0.0, 0.0), (4.0, 0.0), (4.0, 1.0), (0.0, 1.0)]), per_side)
    for closed in (True, False):
        for rel, ratio in [(0.015, 2.0), (0.05, 2.0), (0.1, 1.5), (0.025, 1.0), (0.125, 2.0)]:
            same(points, closed, rel * 10.0, rel * ratio * 10.0, np.deg2rad(165.0))


def test_collinear_runs_on_random_polygons(same):
    rng = np.random.default_rng(20260105)
    for _ in range(100):
        points = _subdivided(_star(rng, int(rng.integers(4, 30))), int(rng.integers(2, 6)))
        same(points, True, *_window(rng, points, True))


def test_equal_window_has_no_grid(same):
    rng = np.random.default_rng(20260106)
    for _ in range(100):
        points = _star(rng, int(rng.integers(4, 60)))
        d = rng.uniform(0.01, 0.3) * _perimeter(points, True)
        same(points, True, d, d, np.deg2rad(rng.uniform(120.0, 178.0)))


@pytest.mark.parametrize("rel, ratio", [(1e-4, 2.0), (1e-3, 1.001), (0.3, 1.0), (0.6, 1.5), (2.0, 2.0)])
def test_very_small_and_very_large_windows(same, rel, ratio):
    rng = np.random.default_rng(20260107)
    for trial in range(60):
        closed = trial % 2 == 0
        points = _star(rng, int(rng.integers(4, 40))) if closed else np.cumsum(rng.normal(size=(30, 2)), axis=0)
        length = _perimeter(points, closed)
        same(points, closed, rel * length, rel * ratio * length, np.deg2rad(rng.uniform(120.0, 179.0)))


def test_tiny_contours(same):
    rng = np.random.default_rng(20260108)
    for n in (2, 3, 4, 5):
        for trial in range(40):
            closed = n > 2 and trial % 2 == 0
            points = rng.normal(size=(n, 2))
            same(points, closed, *_window(rng, points, closed))
    same(np.array([(0.0, 0.0), (1.0, 0.0), (0.0, 1.0)]), True, 0.5, 1.0, np.deg2rad(165.0))


@pytest.mark.parametrize("scale", [1e-150, 1e-60, 1e60, 1e150])
@pytest.mark.filterwarnings("ignore::RuntimeWarning")  # numpy's products of squared lengths overflow
def test_far_from_unit_size(same, scale):
    # Outside the range where squared lengths multiply safely the kernel ranks every sample.
    rng = np.random.default_rng(20260109)
    for _ in range(20):
        points = _star(rng, int(rng.integers(4, 40))) * scale
        same(points, True, *_window(rng, points, True))


def test_bundled_shapes(same):
    for points in _bundled():
        length = _perimeter(points, True)
        for rel, ratio in [(0.015, 2.0), (0.005, 3.0), (0.04, 1.5)]:
            same(points, True, rel * length, rel * ratio * length, np.deg2rad(165.0))


@pytest.mark.parametrize("n", [50, 200, 1000, 5000, 20000])
def test_benchmark_pairs_detect_identically(kernels, numpy_path, n):
    for points in _benchmark_pair(n):
        np.testing.assert_array_equal(detect_features(points), numpy_path(detect_features, points))
        np.testing.assert_array_equal(
            np.isnan(feature_sharpness(points, scale=2.0)), np.isnan(numpy_path(feature_sharpness, points, scale=2.0))
        )


def test_detection_settings_on_bundled_shapes(kernels, numpy_path):
    params = [DetectionParams(), DetectionParams(smooth="auto"), DetectionParams(d_max_ratio=1.0)]
    for points in _bundled():
        for p in params:
            np.testing.assert_array_equal(detect_features(points, p), numpy_path(detect_features, points, p))
            _assert_same_sharpness(feature_sharpness(points, p), numpy_path(feature_sharpness, points, p))
        np.testing.assert_array_equal(
            detect_features(points[:40], closed=False), numpy_path(detect_features, points[:40], closed=False)
        )


def test_any_layout_and_dtype_is_read_as_numpy_reads_it(same):
    rng = np.random.default_rng(20260110)
    points = _star(rng, 40)
    d_min, d_max, alpha = _window(rng, points, True)
    same(np.asfortranarray(points), True, d_min, d_max, alpha)
    same(points.astype(np.float32), True, d_min, d_max, alpha)
    same(np.repeat(points, 2, axis=0)[::2], True, d_min, d_max, alpha)


def test_inputs_not_mutated(kernels):
    rng = np.random.default_rng(20260111)
    points = _star(rng, 50)
    copy = points.copy()
    ipan.ipan_sharpness(points, True, 0.1, 0.2, np.deg2rad(165.0))
    ipan._ipan_features(points, True, 0.1, 0.2, np.deg2rad(165.0))
    np.testing.assert_array_equal(points, copy)


def test_numpy_path_when_the_kernel_gives_up(kernels, monkeypatch, numpy_path):
    # Out of memory in C (or a library built without ipan.c): the numpy path answers.
    rng = np.random.default_rng(20260112)
    points = _star(rng, 50)
    args = (points, True, 0.1, 0.2, np.deg2rad(165.0))
    want_sharp, want_found = numpy_path(ipan.ipan_sharpness, *args), numpy_path(ipan._ipan_features, *args)
    monkeypatch.setattr(ipan_native, "sharpness", lambda *a: None)
    np.testing.assert_array_equal(ipan.ipan_sharpness(*args), want_sharp)
    np.testing.assert_array_equal(ipan._ipan_features(*args), want_found)
    monkeypatch.undo()
    monkeypatch.setattr(shapemorph.native, "_LIB", object())
    assert not ipan_native.available()
    np.testing.assert_array_equal(ipan._ipan_features(*args), want_found)


def test_invalid_window_raises_before_the_kernel(kernels):
    points = np.array([(0.0, 0.0), (1.0, 0.0), (0.0, 1.0)])
    with pytest.raises(ValueError):
        ipan.ipan_sharpness(points, True, 0.0, 0.1, 2.8)
    with pytest.raises(ValueError):
        ipan._ipan_features(points, True, 0.2, 0.1, 2.8)


def test_windows_with_astronomically_many_steps_are_not_given_to_the_kernel():
    # d_max a hair above d_min makes h tiny: the kernel's buffers are sized from the
    # number of regular steps, so such windows stay on the numpy path.
    pts = np.c_[np.cos(np.linspace(0, 6, 200)), np.sin(np.linspace(0, 6, 200))]
    assert ipan_native.native_ok(pts, False, 0.1, 0.2)
    assert not ipan_native.native_ok(pts, False, 1.0, float(np.nextafter(1.0, 2.0)))
    assert not ipan_native.native_ok(np.vstack([pts, [[np.nan, 0.0]]]), False, 0.1, 0.2)
