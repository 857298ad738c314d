"""The compiled evaluation of the intrinsic interpolation (``src/kernels/frames.c``) against numpy.

The same contours, feature ends and area moments to rounding, and the frame
vertices exactly, on one (numpy) set-up.
"""

from __future__ import annotations

import sys
from pathlib import Path
from unittest import mock

import numpy as np
import pytest

import shapemorph
from shapemorph.interpolate import FeatureInterpolator, FrameInterpolator, linear_frames
from shapemorph.interpolate.size import area_moments

BENCHMARKS = Path(__file__).resolve().parents[2] / "benchmarks"
CLOSINGS = ("similarity", "paper")


@pytest.fixture
def build(kernels):
    """``build(P, Q, anchors, closed, closing)`` -> the interpolator (the kernels required)."""

    def run(P, Q, anchors, closed=True, closing="similarity"):
        return FeatureInterpolator(P, Q, anchors, closed, closing=closing)

    return run


def _assert_bits_equal(got: np.ndarray, want: np.ndarray, name: str) -> None:
    assert got.dtype == want.dtype and got.shape == want.shape, name
    assert got.flags.writeable == want.flags.writeable, name
    # Bit patterns, so that -0.0 and 0.0 (and NaN payloads) count as different.
    np.testing.assert_array_equal(
        np.ascontiguousarray(got).view(np.uint8), np.ascontiguousarray(want).view(np.uint8), err_msg=name
    )


def _frame_sets(P: np.ndarray, Q: np.ndarray, anchors: np.ndarray, closed: bool, rng: np.random.Generator):
    """A few (ts, frames) to evaluate on: linear and ARAP frames, and jittered ones."""
    ts = np.linspace(0.0, 1.0, 7)
    linear = linear_frames(P[anchors], Q[anchors], ts)
    size = float(np.ptp(np.vstack([P, Q]), axis=0).max()) or 1.0
    sets = [(ts, linear), (0.37, linear[2] + 0.05 * size * rng.standard_normal(linear[2].shape))]
    if anchors.shape[0] >= 3:
        try:
            sets.append((ts, FrameInterpolator(P[anchors], Q[anchors], closed)(ts)))
        except shapemorph.ShapemorphError:
            pass  # degenerate frame polygons: the linear ones suffice
    return sets


def _check(build, P, Q, anchors, closed, closing, rng=None) -> None:
    anchors = np.asarray(anchors, dtype=np.int64)
    got = build(P, Q, anchors, closed, closing)
    rng = np.random.default_rng(0) if rng is None else rng
    for ts, frames in _frame_sets(np.asarray(P, float), np.asarray(Q, float), anchors, closed, rng):
        _check_frames_kernel(got, ts, frames, anchors)


def _check_frames_kernel(fe: FeatureInterpolator, ts, frames: np.ndarray, anchors: np.ndarray) -> None:
    """The compiled evaluation (``src/kernels/frames.c``) against the numpy one, on the same set-up.

    Same contours, ends and area moments to rounding; the contours pass
    through the frame vertices exactly.  The paper's closing stays in numpy.
    """
    got, got_ends, got_moments = fe.evaluate_with_areas(ts, frames)
    with mock.patch.object(shapemorph.native, "_LIB", None):
        want, want_ends, want_moments = fe.evaluate_with_areas(ts, frames)
    assert want_moments is None
    if fe.closing == "paper":
        assert got_moments is None
        _assert_bits_equal(got, want, "contours (paper closing)")
        return
    size = max(float(np.max(np.abs(want))), float(np.max(np.abs(frames))), 1e-300)
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-11 * size)
    np.testing.assert_allclose(got_ends, want_ends, rtol=0, atol=1e-11 * size)
    fr = np.asarray(frames)
    np.testing.assert_array_equal(got[..., anchors, :], fr if fr.ndim == got.ndim else fr.reshape(got[..., anchors, :].shape))
    if fe.closed:
        twice, moments = area_moments(want if want.ndim == 3 else want[None])
        np.testing.assert_allclose(got_moments[0], twice, rtol=0, atol=1e-11 * size**2)
        np.testing.assert_allclose(got_moments[1], moments, rtol=0, atol=1e-11 * size**3)
    else:
        assert got_moments is None


# Inputs.


def _benchmark_pair(n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The speed benchmark's pair at ``n`` vertices, aligned as morph() aligns it, and its frame anchors."""
    sys.path.insert(0, str(BENCHMARKS))
    try:
        from compare_speed import synthetic_pair
    finally:
        sys.path.remove(str(BENCHMARKS))
    m = shapemorph.morph(*synthetic_pair(n))
    src, tgt, anchors = m._unit[0]
    return src, tgt, np.asarray(anchors)


def _contour(rng: np.random.Generator, n: int) -> np.ndarray:
    """A wobbly star-shaped polygon at uneven spacing."""
    t = np.sort(rng.uniform(0.0, 2.0 * np.pi, n))
    r = 1.0 + 0.3 * np.sin(rng.integers(2, 7) * t + rng.uniform(0, 6)) + 0.05 * rng.standard_normal(n)
    return np.column_stack([r * np.cos(t), r * np.sin(t)]) * rng.uniform(0.1, 10.0) + rng.uniform(-5, 5, 2)


def _anchors(rng: np.random.Generator, n: int, k: int, closed: bool) -> np.ndarray:
    if closed:
        return np.sort(rng.choice(n, size=min(k, n), replace=False))
    inner = rng.choice(np.arange(1, n - 1), size=min(k, n - 2), replace=False) if n > 2 else np.array([], int)
    return np.concatenate([[0], np.sort(inner), [n - 1]]).astype(np.int64)


def _with_duplicates(rng: np.random.Generator, P: np.ndarray, Q: np.ndarray, count: int):
    """Repeat ``count`` random vertices (zero-length edges), in P, in Q or in both."""
    idx = np.sort(rng.choice(P.shape[0], size=count))
    P2, Q2 = np.insert(P, idx, P[idx], axis=0), np.insert(Q, idx, Q[idx], axis=0)
    # Only in one of the two shapes for some of them: the other one moves on.
    lonely = rng.random(count) < 0.5
    pos = idx + np.arange(count)
    Q2[pos[lonely]] = 0.5 * (Q2[pos[lonely]] + Q2[np.minimum(pos[lonely] + 2, Q2.shape[0] - 1)])
    return P2, Q2


# Tests.


@pytest.mark.parametrize("closing", CLOSINGS)
@pytest.mark.parametrize("n", [50, 200, 1000, 5000, 20000])
def test_benchmark_pairs(build, n, closing):
    src, tgt, fa = _benchmark_pair(n)
    _check(build, src, tgt, fa, True, closing)


@pytest.mark.parametrize("closing", CLOSINGS)
def test_benchmark_pair_open(build, closing):
    src, tgt, fa = _benchmark_pair(1000)
    cut = int(fa[3])  # open it at an anchor, keep the others
    P, Q = np.roll(src, -cut, axis=0), np.roll(tgt, -cut, axis=0)
    anchors = np.unique(np.concatenate([[0], (fa - cut) % src.shape[0], [src.shape[0] - 1]]))
    _check(build, P, Q, anchors, False, closing)


@pytest.mark.parametrize("closed", [True, False])
@pytest.mark.parametrize("seed", range(24))
def test_random_contours(build, seed, closed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(3 if closed else 2, 400))
    P, Q = _contour(rng, n), _contour(rng, n)
    anchors = _anchors(rng, n, int(rng.integers(1, 20)), closed)
    _check(build, P, Q, anchors, closed, CLOSINGS[seed % 2], rng)


@pytest.mark.parametrize("closed", [True, False])
@pytest.mark.parametrize("seed", range(12))
def test_zero_length_edges(build, seed, closed):
    rng = np.random.default_rng(100 + seed)
    n = int(rng.integers(8, 300))
    P, Q = _with_duplicates(rng, _contour(rng, n), _contour(rng, n), int(rng.integers(1, n // 2)))
    anchors = _anchors(rng, P.shape[0], int(rng.integers(2, 12)), closed)
    _check(build, P, Q, anchors, closed, CLOSINGS[seed % 2], rng)


@pytest.mark.parametrize("closing", CLOSINGS)
@pytest.mark.parametrize("closed", [True, False])
def test_runs_of_zero_edges_at_feature_ends(build, closed, closing):
    rng = np.random.default_rng(7)
    P, Q = _contour(rng, 60), _contour(rng, 60)
    anchors = np.array([0, 10, 25, 40, 59])
    # Zero edges opening and closing features, a feature of zero edges only, and the closing edge.
    for i in (0, 1, 2, 9, 24, 41, 42, 57, 58):
        P[i + 1] = P[i]
    Q[11:26] = Q[11]
    Q[26:40] = Q[25]
    P[-1] = P[0]
    _check(build, P, Q, anchors, closed, closing, rng)


@pytest.mark.parametrize("closing", CLOSINGS)
def test_all_points_equal_in_one_shape(build, closing):
    rng = np.random.default_rng(8)
    P = _contour(rng, 30)
    Q = np.repeat(P[:1], 30, axis=0)
    _check(build, P, Q, np.array([0, 7, 19]), True, closing, rng)
    _check(build, P, Q, np.array([0, 7, 19, 29]), False, closing, rng)


@pytest.mark.parametrize("closing", CLOSINGS)
@pytest.mark.parametrize("closed", [True, False])
def test_loops(build, closed, closing):
    """Features whose ends coincide (degenerate frame edges: the slow axis search)."""
    t = np.linspace(0.0, 2.0 * np.pi, 121)[:-1]
    # A figure of eight whose crossing is hit twice, and a petal that returns to its start.
    P = np.column_stack([np.sin(2 * t), np.sin(t)])
    Q = np.column_stack([np.cos(t), np.sin(t)]) * [2.0, 1.0] + [0.3, 0.0]
    anchors = np.array([0, 30, 60, 90, 119])
    Q[90] = Q[60]
    P[30] = P[0]
    _check(build, P, Q, anchors, closed, closing)
    # Every frame vertex on one point: no pair to take an axis from.
    R = P.copy()
    R[anchors] = R[0]
    _check(build, R, Q, anchors, closed, closing)


@pytest.mark.parametrize("closing", CLOSINGS)
def test_identical_and_transformed_shapes(build, closing):
    rng = np.random.default_rng(9)
    P = _contour(rng, 150)
    anchors = np.array([3, 40, 41, 90, 149])
    _check(build, P, P, anchors, True, closing, rng)
    c, s = np.cos(2.9), np.sin(2.9)
    _check(build, P, 1e-6 * P @ np.array([[c, -s], [s, c]]).T, anchors, True, closing, rng)
    _check(build, 1e6 * P, P[::-1].copy(), anchors, True, closing, rng)


def test_fewest_anchors(build):
    rng = np.random.default_rng(10)
    P, Q = _contour(rng, 40), _contour(rng, 40)
    _check(build, P, Q, np.array([17]), True, "similarity", rng)  # one feature, all the way round
    _check(build, P[:3], Q[:3], np.array([0, 2]), True, "paper", rng)
    _check(build, P, Q, np.array([0, 39]), False, "similarity", rng)
    _check(build, P[:2], Q[:2], np.array([0, 1]), False, "paper", rng)  # a single edge


class _Declining:
    """The kernels, but ``name`` declines (returns 1) after writing its output."""

    def __init__(self, lib, name: str) -> None:
        self._lib, self._name = lib, name

    def __getattr__(self, name):
        fn = getattr(self._lib, name)
        if name != self._name:
            return fn

        def run(*args):
            fn(*args)
            return 1

        run.argtypes = fn.argtypes
        return run


@pytest.mark.parametrize("times", ["grid", "uneven"])
def test_frames_kernel_over_many_frames(build, times):
    """Past the rows where directions are evaluated directly (every 32nd), and without a time grid."""
    src, tgt, fa = _benchmark_pair(1000)
    got = build(src, tgt, fa, True, "similarity")
    if times == "grid":
        ts = np.linspace(0.0, 1.0, 100)
    else:
        ts = np.sort(np.random.default_rng(12).uniform(0.0, 1.0, 70))
    _check_frames_kernel(got, ts, FrameInterpolator(src[fa], tgt[fa], True)(ts), fa)


def test_morph_frames_with_and_without_kernels(numpy_path):
    """The whole morph, size correction included, on either path."""
    sys.path.insert(0, str(BENCHMARKS))
    try:
        from compare_speed import synthetic_pair
    finally:
        sys.path.remove(str(BENCHMARKS))
    m = shapemorph.morph(*synthetic_pair(200))
    ts = np.linspace(0.0, 1.0, 41)
    got = m.frames(ts)
    want = numpy_path(m.frames, ts)
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-11 * np.max(np.abs(want)))
    np.testing.assert_array_equal(got[0], m.source)
    np.testing.assert_array_equal(got[-1], m.target)


def test_declining_frames_kernel_falls_back_to_numpy(build, kernels, monkeypatch):
    rng = np.random.default_rng(13)
    P, Q = _contour(rng, 80), _contour(rng, 80)
    anchors = np.array([5, 30, 61])
    fe = build(P, Q, anchors)
    ts = np.linspace(0.0, 1.0, 9)
    frames = linear_frames(P[anchors], Q[anchors], ts)
    assert fe.evaluate_with_areas(ts, frames)[2] is not None  # the kernel runs (and has its prototype)
    with monkeypatch.context() as m:
        m.setattr(shapemorph.native, "_LIB", None)
        want = fe.evaluate_with_areas(ts, frames)
    monkeypatch.setattr(shapemorph.native, "_LIB", _Declining(kernels, "sm_feature_frames"))
    got = fe.evaluate_with_areas(ts, frames)
    assert got[2] is None
    _assert_bits_equal(got[0], want[0], "contours")
    _assert_bits_equal(got[1], want[1], "ends")


@pytest.mark.parametrize("closing", CLOSINGS)
def test_no_times_give_no_frames_on_either_path(kernels, closing):
    rng = np.random.default_rng(14)
    P, Q = _contour(rng, 40), _contour(rng, 40)
    anchors = np.array([3, 17, 30])
    fe = FeatureInterpolator(P, Q, anchors, True, closing=closing)
    for lib in (kernels, None):
        with mock.patch.object(shapemorph.native, "_LIB", lib):
            out, ends, moments = fe.evaluate_with_areas(np.zeros(0), np.zeros((0, 3, 2)))
            assert out.shape == (0, 40, 2) and ends.shape == (0, 3, 2)
            assert moments[0].shape == (0,) and moments[1].shape == (0, 2)
