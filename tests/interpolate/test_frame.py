"""Tests for the frame-polygon ARAP interpolation (Alexa et al. 2000, ALGORITHM §5)."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg

from shapemorph.errors import InvalidShapeError
from shapemorph.interpolate import FrameInterpolator, linear_frames
from shapemorph.interpolate import arap as frame_module
from shapemorph.interpolate import timegrid
from shapemorph.interpolate.timegrid import grid_step as _grid_step
from shapemorph.interpolate.timegrid import rotation_factors as _rotation_factors
from shapemorph.interpolate.timegrid import rotations as _rotations
from shapemorph.interpolate.timegrid import serial_matmul as _serial_matmul


def _rot(theta: float) -> np.ndarray:
    c, s = np.cos(theta), np.sin(theta)
    return np.array([[c, -s], [s, c]])


def _diag(*shapes: np.ndarray) -> float:
    pts = np.vstack(shapes)
    return float(np.hypot(*(pts.max(0) - pts.min(0))))


def _area(poly: np.ndarray) -> float:
    x, y = poly[:, 0], poly[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


HEXAGON = np.array([[0.0, 0.0], [2.0, -0.3], [3.1, 0.8], [2.6, 2.2], [1.0, 2.5], [-0.4, 1.3]])
# ALGORITHM §5: vertex 3 goes from reflex (1, 0.5) to convex (1, 1.6).
FLIP_P = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [1.0, 0.5], [0.0, 1.0]])
FLIP_Q = FLIP_P.copy()
FLIP_Q[3] = [1.0, 1.6]


def _warped(P: np.ndarray, theta: float, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return (P + 0.15 * rng.standard_normal(P.shape)) @ _rot(theta).T + [0.7, -1.2]


@pytest.mark.parametrize(
    "P, Q, closed",
    [
        (HEXAGON, _warped(HEXAGON, 0.4, 1), True),
        (HEXAGON, _warped(HEXAGON, 2.8, 2), True),
        (FLIP_P, FLIP_Q, True),
        (HEXAGON, _warped(HEXAGON, -1.0, 3), False),
        (HEXAGON[:2], _warped(HEXAGON[:2], 2.0, 4), False),
        (HEXAGON[:3], _warped(HEXAGON[:3], 0.3, 5), True),
    ],
)
def test_endpoints_reproduce_inputs(P: np.ndarray, Q: np.ndarray, closed: bool) -> None:
    f = FrameInterpolator(P, Q, closed)
    tol = 1e-9 * _diag(P, Q)
    assert np.abs(f(0.0) - P).max() <= tol
    assert np.abs(f(1.0) - Q).max() <= tol
    # Not only the snapped values: the solve itself reproduces the ends.
    assert np.abs(f(1e-14) - P).max() <= tol
    assert np.abs(f(1.0 - 1e-14) - Q).max() <= tol
    out = f(np.linspace(0.0, 1.0, 41))
    assert out.shape == (41, P.shape[0], 2)
    assert np.isfinite(out).all()


def test_array_equals_stacked_single_calls() -> None:
    P, Q = HEXAGON, _warped(HEXAGON, 2.0, 7)
    f = FrameInterpolator(P, Q)
    ts = np.linspace(-0.2, 1.2, 15)
    stacked = np.stack([f(t) for t in ts])
    np.testing.assert_allclose(f(ts), stacked, rtol=0, atol=1e-12)
    assert f(0.3).shape == (6, 2)


def _reference_arap(P: np.ndarray, Q: np.ndarray, closed: bool, t: float) -> np.ndarray:
    """Alexa et al. 2000 on the frame triangles, as a dense least-squares problem."""
    k = P.shape[0]
    centres = np.arange(k) if closed else np.arange(1, k - 1)
    rows, rhs = [], []
    for b in centres:
        a, c = (b - 1) % k, (b + 1) % k
        M_P = np.column_stack([P[a] - P[b], P[c] - P[b]])
        M_Q = np.column_stack([Q[a] - Q[b], Q[c] - Q[b]])
        A = np.linalg.solve(M_P.T, M_Q.T).T  # A M_P = M_Q
        U, sv, Vt = np.linalg.svd(A)
        assert np.linalg.det(U @ Vt) > 0  # no flips in these cases: the polar rotation is U V^T
        R = U @ Vt
        S = Vt.T @ np.diag(sv) @ Vt
        theta = np.arctan2(R[1, 0], R[0, 0])
        A_t = _rot(t * theta) @ ((1.0 - t) * np.eye(2) + t * S)
        M_inv = np.linalg.inv(M_P)
        # B = [v_a - v_b, v_c - v_b] M_inv; unknowns ordered (x_0..x_{k-1}, y_0..y_{k-1}).
        for r in range(2):
            for col in range(2):
                row = np.zeros(2 * k)
                row[r * k + a] += M_inv[0, col]
                row[r * k + c] += M_inv[1, col]
                row[r * k + b] -= M_inv[0, col] + M_inv[1, col]
                rows.append(row)
                rhs.append(A_t[r, col])
    x = scipy.linalg.lstsq(np.array(rows), np.array(rhs))[0]
    V = np.column_stack([x[:k], x[k:]])
    centre = (1.0 - t) * P.mean(0) + t * Q.mean(0)
    return V - V.mean(0) + centre


@pytest.mark.parametrize("closed", [True, False])
@pytest.mark.parametrize("theta", [0.3, 2.2])
def test_matches_dense_least_squares_arap(closed: bool, theta: float) -> None:
    P = HEXAGON
    Q = _warped(P, theta, 11)
    f = FrameInterpolator(P, Q, closed)
    assert not f.fallback
    for t in (0.25, 0.5, 0.8):
        ref = _reference_arap(P, Q, closed, t)
        np.testing.assert_allclose(f(t), ref, rtol=0, atol=1e-9 * _diag(P, Q))


def test_orientation_flip_does_not_jump() -> None:
    f = FrameInterpolator(FLIP_P, FLIP_Q)
    # the flipped triangle is at vertex 3; its angle must not be the spurious pi
    assert np.abs(f.theta_rad).max() < 1.0
    mid = f(0.5)
    assert np.abs(mid - 0.5 * (FLIP_P + FLIP_Q)).max() < 0.1
    path = f(np.linspace(0.0, 1.0, 101))
    assert np.isfinite(path).all()


@pytest.mark.parametrize("angle_deg", [90.0, 150.0, -170.0])
def test_rotation_is_rigid(angle_deg: float) -> None:
    P = HEXAGON
    Q = P @ _rot(np.deg2rad(angle_deg)).T + [5.0, 2.0]
    f = FrameInterpolator(P, Q)
    np.testing.assert_allclose(f.theta_rad, np.deg2rad(angle_deg), atol=1e-12)
    lengths0 = np.linalg.norm(np.roll(P, -1, 0) - P, axis=1)
    for frame in f(np.linspace(0.0, 1.0, 21)):
        np.testing.assert_allclose(np.linalg.norm(np.roll(frame, -1, 0) - frame, axis=1), lengths0, atol=1e-9)
        assert _area(frame) == pytest.approx(_area(P), rel=1e-9)
    assert _area(linear_frames(P, Q, 0.5)) < 0.8 * _area(P)


def test_collinear_triangle_is_weighted_out() -> None:
    # midpoints on two sides make two collinear frame triangles
    P = np.array([[0, 0], [1, 0], [2, 0], [2, 2], [1, 2], [0, 2]], dtype=float)
    Q = P @ _rot(0.7).T * 1.3
    Q[1] += [0.0, 0.3]
    f = FrameInterpolator(P, Q)
    np.testing.assert_array_equal(f.weights, [1, 0, 1, 1, 0, 1])
    assert not f.fallback
    out = f(np.linspace(0.0, 1.0, 51))
    assert np.isfinite(out).all()
    np.testing.assert_array_equal(out[0], P)
    np.testing.assert_array_equal(out[-1], Q)


def test_all_collinear_falls_back_to_linear() -> None:
    P = np.array([[0.0, 0.0], [1.0, 0.0], [3.0, 0.0]])
    Q = np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 0.0]])
    f = FrameInterpolator(P, Q)
    assert f.fallback
    ts = np.linspace(0.0, 1.0, 11)
    np.testing.assert_allclose(f(ts), linear_frames(P, Q, ts), atol=1e-15)


def test_single_edge_rotates_and_scales_intrinsically() -> None:
    P = np.array([[0.0, 0.0], [2.0, 0.0]])
    Q = np.array([[1.0, 1.0], [1.0, 5.0]])  # rotated by +90 deg, length 4
    f = FrameInterpolator(P, Q, closed=False)
    mid = f(0.5)
    d = mid[1] - mid[0]
    assert np.hypot(*d) == pytest.approx(3.0)
    assert np.arctan2(d[1], d[0]) == pytest.approx(np.pi / 4)
    np.testing.assert_allclose(mid.mean(0), 0.5 * (P.mean(0) + Q.mean(0)))


def test_inputs_are_not_mutated_and_attributes_read_only() -> None:
    P, Q = HEXAGON.copy(), _warped(HEXAGON, 1.0, 3)
    P0, Q0 = P.copy(), Q.copy()
    f = FrameInterpolator(P, Q)
    f(np.linspace(0, 1, 5))
    np.testing.assert_array_equal(P, P0)
    np.testing.assert_array_equal(Q, Q0)
    with pytest.raises(ValueError):
        f.theta_rad[0] = 1.0


@pytest.mark.parametrize(
    "P, Q, closed",
    [
        (HEXAGON[:2], HEXAGON[:2], True),
        (HEXAGON[:1], HEXAGON[:1], False),
        (HEXAGON, HEXAGON[:5], True),
        (np.full((4, 2), np.nan), HEXAGON[:4], True),
        (HEXAGON.ravel(), HEXAGON.ravel(), True),
    ],
)
def test_invalid_input_raises(P: np.ndarray, Q: np.ndarray, closed: bool) -> None:
    with pytest.raises(InvalidShapeError):
        FrameInterpolator(P, Q, closed)


def test_invalid_times_raise() -> None:
    f = FrameInterpolator(HEXAGON, HEXAGON)
    with pytest.raises(InvalidShapeError):
        f(np.array([0.0, np.nan]))
    with pytest.raises(InvalidShapeError):
        f(np.zeros((2, 2)))


def test_angles_consistent_across_plus_minus_pi() -> None:
    # near a half turn the raw atan2 angles straddle +-pi; they must be made consistent
    P = HEXAGON
    Q = _warped(P, np.deg2rad(179.0), 5)
    f = FrameInterpolator(P, Q)
    assert np.ptp(f.theta_rad) < 1.0
    assert np.abs(np.abs(f.theta_rad).mean() - np.pi) < 0.5
    areas = [_area(x) for x in f(np.linspace(0.0, 1.0, 21))]
    assert min(areas) > 0.5 * _area(P)


def test_nearly_collinear_short_arm_does_not_force_linear_fallback() -> None:
    # a frame vertex 1e-2 from a corner and 1e-7 off the side: sine ~ 1e-5 > collinear_rel,
    # but its tiny inverse makes H ill-conditioned; it must be weighted out, not the whole frame
    P = np.array([[0, 0], [1e-2, -1e-7], [1, 0], [1, 1], [0, 1]], dtype=float)
    Q = P @ _rot(np.deg2rad(150.0)).T
    f = FrameInterpolator(P, Q)
    assert not f.fallback
    assert f.weights[1] == 0.0 and f.weights.sum() == 4.0
    for frame in f(np.linspace(0.0, 1.0, 11)):
        assert _area(frame) == pytest.approx(_area(P), rel=1e-6)


@pytest.mark.parametrize(
    "ts, spaced",
    [
        (np.linspace(0.0, 1.0, 100), True),
        (np.linspace(0.3, -0.2, 7), True),
        (np.arange(50) * 0.02, True),
        (np.full(5, 0.4), True),
        (np.linspace(0.0, 1.0, 3), False),  # too few times to pay off
        (np.linspace(0.0, 1.0, 100) + 1e-12 * np.sin(np.arange(100)), False),
        (np.array([0.0, 0.1, 0.2, 0.4, 0.5]), False),
    ],
)
def test_grid_step_detects_evenly_spaced_times(ts: np.ndarray, spaced: bool) -> None:
    h = _grid_step(ts)
    assert (h is not None) == spaced
    if spaced:
        np.testing.assert_allclose(ts[0] + h * np.arange(ts.size), ts, rtol=0, atol=1e-15)


@pytest.mark.parametrize("n_t", [4, 5, 31, 32, 33, 100, 1000])
@pytest.mark.parametrize("rows", [1, 7, 32, 1000])
def test_rotation_products_match_direct_cos_sin(n_t: int, rows: int) -> None:
    rng = np.random.default_rng(n_t)
    rate = rng.uniform(-40.0, 40.0, 64)
    angle0 = rng.uniform(-np.pi, np.pi, 64)
    ts = np.linspace(0.1, 0.95, n_t)
    factors = _rotation_factors(rate, ts, rows)
    assert (factors is None) == (rows == 1)
    got = _rotations(angle0, rate, ts, factors, out=np.empty((n_t, 64), dtype=np.complex128))
    np.testing.assert_allclose(got, np.exp(1j * (angle0 + ts[:, None] * rate)), rtol=0, atol=1e-13)


def test_serial_matmul_matches_matmul_in_blocks(monkeypatch: pytest.MonkeyPatch) -> None:
    rng = np.random.default_rng(5)
    a, b = rng.standard_normal((53, 12)), rng.standard_normal((12, 8))
    for mnk in (1, 12 * 8 * 5, 1 << 18):
        monkeypatch.setattr(timegrid, "_SERIAL_GEMM_MNK", mnk)
        np.testing.assert_allclose(_serial_matmul(a, b), a @ b, rtol=0, atol=1e-12)


def test_evenly_spaced_times_match_uneven_path() -> None:
    # linspace takes the rotation products, the same times one by one cos / sin
    P, Q = HEXAGON, _warped(HEXAGON, 2.6, 3)
    f = FrameInterpolator(P, Q)
    ts = np.linspace(0.0, 1.0, 257)
    assert _grid_step(ts) is not None
    stacked = np.stack([f(t) for t in ts])
    np.testing.assert_allclose(f(ts), stacked, rtol=0, atol=1e-12 * _diag(P, Q))


# A frame from a random pair (unit size): the target has straight runs, so several of its
# triangles are exactly flat, and the frame turns by about 180 degrees.
FLAT_P = [[0.04163748831383851, 0.18357858737635807], [-0.15132342959683187, 0.1552145190198223],
          [-0.2953733184328341, 0.05140711048630371], [-0.41496769273150247, -0.09012196813570637],
          [-0.2972511359792989, -0.2733114547977353], [-0.13966978779420602, -0.40932458191909415],
          [-0.034615555670810774, -0.5], [0.10747559336634495, -0.3375982021096791],
          [0.24956674240350069, -0.17519640421935823], [0.34429417509493787, -0.06692853895914432],
          [0.31026257791978373, 0.14931587414901823], [0.10595779428406195, 0.19303327682853663]]
FLAT_Q = [[0.073930534173618, 0.22257938196063914], [0.073930534173618, 0.043713838429019686],
          [0.073930534173618, -0.1291954693526439], [0.073930534173618, -0.29912665925932974],
          [0.24060518114308935, -0.2457587038573036], [0.36914156295587086, -0.2046023311464691],
          [0.4548324841643918, -0.1771647493392461], [0.4548324841643918, 0.04264833092313411],
          [0.4548324841643918, 0.26246141118551436], [0.4548324841643918, 0.4090034646937682],
          [0.4110523525307199, 0.4681138120297047], [0.3205014532107171, 0.4021632794740599]]
FLAT_FILL = [[7, 5, 6], [4, 5, 7], [10, 11, 9], [8, 0, 7], [11, 8, 9], [8, 11, 0], [1, 4, 7], [0, 1, 7],
             [4, 2, 3], [1, 2, 4], [1, 5, 7], [5, 1, 2], [4, 5, 2]]


@pytest.mark.parametrize("flat_det, stable", [(None, True), (0.0, False)])
def test_flat_target_triangles_do_not_decide_the_rotation(flat_det, stable, monkeypatch):
    # A flat triangle's determinant is 0 +- rounding; letting its sign count moved the
    # mean rotation by 2 pi under a scaling of the inputs (the morph turned the other way).
    if flat_det is not None:
        monkeypatch.setattr(frame_module, "_FLAT_DET", flat_det)
    P, Q = np.array(FLAT_P), np.array(FLAT_Q)
    s = 3 * 2.0**-40
    ts = np.linspace(0, 1, 5)
    a = FrameInterpolator(P, Q, fill_triangles=FLAT_FILL)(ts)
    b = FrameInterpolator(P * s, Q * s, fill_triangles=FLAT_FILL)(ts) / s
    assert (np.abs(a - b).max() < 1e-9) == stable
