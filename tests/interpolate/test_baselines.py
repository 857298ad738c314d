"""Tests for the baseline interpolators (vertex-wise linear; Sederberg et al. 1993 whole-contour)."""

from __future__ import annotations

import numpy as np
import pytest

from shapemorph.errors import InvalidShapeError
from shapemorph.interpolate import IntrinsicContourInterpolator, linear_frames


def _rot(theta: float) -> np.ndarray:
    c, s = np.cos(theta), np.sin(theta)
    return np.array([[c, -s], [s, c]])


def _diag(*shapes: np.ndarray) -> float:
    pts = np.vstack(shapes)
    return float(np.hypot(*(pts.max(0) - pts.min(0))))


def _area(poly: np.ndarray) -> float:
    x, y = poly[..., 0], poly[..., 1]
    return 0.5 * (np.sum(x * np.roll(y, -1, -1), -1) - np.sum(np.roll(x, -1, -1) * y, -1))


def _ellipse(n: int, a: float = 1.0, b: float = 1.0, phase: float = 0.0) -> np.ndarray:
    s = phase + 2 * np.pi * np.arange(n) / n
    return np.column_stack([a * np.cos(s), b * np.sin(s)])


def _star(n_per_edge: int, inner: float = 0.4, phase: float = 0.0) -> np.ndarray:
    ang = phase + np.pi / 2 + np.pi * np.arange(10) / 5
    rad = np.where(np.arange(10) % 2 == 0, 1.0, inner)
    c = np.column_stack([rad * np.cos(ang), rad * np.sin(ang)])
    u = np.arange(n_per_edge)[:, None] / n_per_edge
    return np.vstack([c0 + u * (c1 - c0) for c0, c1 in zip(c, np.roll(c, -1, 0))])


def _thin_rect(n_per_edge: int) -> np.ndarray:
    c = np.array([[0, 0], [100, 0], [100, 1], [0, 1]], float)
    u = np.arange(n_per_edge)[:, None] / n_per_edge
    return np.vstack([c0 + u * (c1 - c0) for c0, c1 in zip(c, np.roll(c, -1, 0))])


STAR = _star(8)
PAIRS = [
    ("star-star", STAR, _star(8, 0.6, 0.4) * [1.5, 0.7] + [2, 0], True),
    ("star-circle", STAR, _ellipse(80, phase=np.pi / 2), True),
    ("circle-ellipse", _ellipse(80), _ellipse(80, 3.0, 0.4, 0.5) + [1, 1], True),
    ("thin-rect", _thin_rect(20), _thin_rect(20) @ _rot(2.0).T * 0.5, True),
    ("open", _ellipse(40)[:25], (_ellipse(40, 2.0, 0.5)[:25] @ _rot(1.0).T), False),
]
IDS = [p[0] for p in PAIRS]


@pytest.mark.parametrize("name, P, Q, closed", PAIRS, ids=IDS)
def test_linear_endpoints_and_shape(name, P, Q, closed) -> None:
    ts = np.linspace(0, 1, 11)
    out = linear_frames(P, Q, ts)
    assert out.shape == (11,) + P.shape
    np.testing.assert_array_equal(out[0], P)
    np.testing.assert_array_equal(out[-1], Q)
    np.testing.assert_allclose(out[5], 0.5 * (P + Q), atol=1e-15)
    assert linear_frames(P, Q, 0.3).shape == P.shape


@pytest.mark.parametrize("name, P, Q, closed", PAIRS, ids=IDS)
def test_intrinsic_endpoints_and_finite(name, P, Q, closed) -> None:
    f = IntrinsicContourInterpolator(P, Q, closed)
    tol = 1e-9 * _diag(P, Q)
    ts = np.linspace(0, 1, 201)
    out = f(ts)
    assert np.isfinite(out).all()
    assert np.abs(out[0] - P).max() <= tol and np.abs(out[-1] - Q).max() <= tol
    assert np.abs(f(1e-13) - P).max() <= 1e-9 * _diag(P, Q)  # not only the snapped values
    np.testing.assert_allclose(out.mean(axis=1), (1 - ts)[:, None] * P.mean(0) + ts[:, None] * Q.mean(0), atol=tol)


def test_intrinsic_array_equals_stacked_single_calls() -> None:
    P, Q = PAIRS[0][1], PAIRS[0][2]
    f = IntrinsicContourInterpolator(P, Q)
    ts = np.linspace(0, 1, 7)
    np.testing.assert_allclose(f(ts), np.stack([f(t) for t in ts]), rtol=0, atol=1e-12)


@pytest.mark.parametrize("angle_deg", [90.0, 150.0])
def test_intrinsic_rotation_is_rigid_where_linear_shrinks(angle_deg: float) -> None:
    P = STAR
    Q = P @ _rot(np.deg2rad(angle_deg)).T + [4.0, 1.0]
    ts = np.linspace(0, 1, 21)
    out = IntrinsicContourInterpolator(P, Q)(ts)
    np.testing.assert_allclose(_area(out), _area(P), rtol=1e-9)
    mid = out[10] - out[10].mean(0)
    np.testing.assert_allclose(mid, (P - P.mean(0)) @ _rot(np.deg2rad(angle_deg) / 2).T, atol=1e-9)
    assert _area(linear_frames(P, Q, 0.5)) < 0.8 * _area(P)


def test_intrinsic_closed_blend_keeps_turning_angles() -> None:
    # Sederberg's tweak only changes lengths: interior turning angles are the blended ones
    P, Q = PAIRS[1][1], PAIRS[1][2]
    out = IntrinsicContourInterpolator(P, Q)(0.5)

    def turns(x):
        d = np.roll(x, -1, 0) - x
        z = d[:, 0] + 1j * d[:, 1]
        return np.angle(z[1:] / z[:-1])

    np.testing.assert_allclose(turns(out), 0.5 * (turns(P) + turns(Q)), atol=1e-9)


def test_intrinsic_turning_angles_unwrapped() -> None:
    # an open spike pointing left blends into one pointing right through a straight line
    P = np.array([[0.0, 0.0], [1.0, 0.0], [1.05, 1.0], [1.1, 0.0], [2.0, 0.0]])
    out = IntrinsicContourInterpolator(P, P * [1.0, -1.0], closed=False)(0.5)
    assert np.abs(out[:, 1]).max() < 1e-9
    assert np.all(np.diff(out[:, 0]) > 0)


def test_intrinsic_invalid_input_raises() -> None:
    with pytest.raises(InvalidShapeError):
        IntrinsicContourInterpolator(STAR, STAR[:-1])
    with pytest.raises(InvalidShapeError):
        linear_frames(STAR, STAR[:-1], 0.5)
