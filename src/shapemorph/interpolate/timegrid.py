"""Times and rotations shared by the interpolators.

Validation of the points and times an interpolator is given, and the unit
rotations ``exp(i (angle0 + t rate))`` of many edges at many times: on
evenly spaced times (``np.linspace``) these come from complex products
(angle addition) instead of a cos and a sin per entry.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from shapemorph.errors import InvalidShapeError

__all__ = ["as_points", "as_times", "grid_step", "rotation_factors", "rotations", "serial_matmul", "snap_ends", "wrap"]

GRID_MIN_TIMES = 4  # fewer times than this: direct cos / sin is cheaper than rotation products
_GRID_ULPS = 8  # times within this many ulp of an arithmetic progression count as one
_ROTATION_BLOCK = 32  # rows per directly evaluated rotation; products fill the rows in between
_SERIAL_GEMM_MNK = 1 << 18  # multiply-adds per BLAS call that stay on one thread (see serial_matmul)


def wrap(angle: np.ndarray | float) -> np.ndarray:
    """Wrap angles to [-pi, pi)."""
    return np.mod(np.asarray(angle) + np.pi, 2.0 * np.pi) - np.pi


def as_points(points: ArrayLike, name: str, min_points: int) -> np.ndarray:
    """Copy to a C-contiguous (N, 2) float64 array; check shape and finiteness."""
    arr = np.array(points, dtype=np.float64, order="C", copy=True)
    if arr.ndim != 2 or arr.shape[1] != 2:
        raise InvalidShapeError(f"{name} must have shape (N, 2), got {arr.shape}")
    if arr.shape[0] < min_points:
        raise InvalidShapeError(f"{name} needs at least {min_points} points, got {arr.shape[0]}")
    if not np.all(np.isfinite(arr)):
        raise InvalidShapeError(f"{name} contains NaN or infinite coordinates")
    arr.setflags(write=False)
    return arr


def as_times(ts: ArrayLike) -> tuple[np.ndarray, bool]:
    """Times as a (T,) float64 array and whether a scalar was given."""
    t = np.asarray(ts, dtype=np.float64)
    if t.ndim > 1:
        raise InvalidShapeError(f"ts must be a scalar or a 1-D array, got shape {t.shape}")
    if not np.all(np.isfinite(t)):
        raise InvalidShapeError("ts contains NaN or infinite values")
    return np.atleast_1d(t), t.ndim == 0


def grid_step(t: np.ndarray) -> float | None:
    """Step ``h`` if ``t[k] == t[0] + k h`` up to rounding (``np.linspace``, ``np.arange``), else None."""
    n = t.shape[0]
    if n < GRID_MIN_TIMES:
        return None
    h = (t[-1] - t[0]) / (n - 1)
    dev = np.max(np.abs(t - (t[0] + h * np.arange(n))))
    return float(h) if dev <= _GRID_ULPS * np.finfo(np.float64).eps * np.max(np.abs(t)) else None


def rotation_factors(rate: np.ndarray, t: np.ndarray, rows: int) -> list[np.ndarray] | None:
    """Factors for :func:`rotations` at times ``t``; None if t is not evenly spaced.

    ``exp(1j * 2^j * h * rate)`` for ``2^j < min(rows, _ROTATION_BLOCK)``, by
    repeated squaring (factor j is within about ``2^j`` ulp): enough for
    blocks of ``rows`` times, fewer products where blocks are short.
    """
    m = min(rows, _ROTATION_BLOCK, t.shape[0])
    h = grid_step(t) if m > 1 else None
    if h is None:
        return None
    a = h * rate
    out = [np.cos(a) + 1j * np.sin(a)]
    while 2 ** len(out) < m:
        out.append(out[-1] * out[-1])
    return out


def rotations(
    angle0: np.ndarray | float, rate: np.ndarray, t: np.ndarray, factors: list[np.ndarray] | None, out: np.ndarray
) -> np.ndarray:
    """``out[k] = exp(1j * (angle0 + t[k] * rate))``, (T, M) complex.

    With ``factors`` from :func:`rotation_factors` (evenly spaced t) the
    first row of every block (``2^len(factors)`` rows, at most
    ``_ROTATION_BLOCK``) is evaluated directly and row ``lo + k`` of a block
    is row ``lo`` times one factor per set bit of k (angle addition):
    complex products instead of a cos and a sin per entry, within a few tens
    of ulp of the direct values.
    """
    if factors is None:
        ang = rate * t[:, None]
        ang += angle0
        np.cos(ang, out=out.real)
        np.sin(ang, out=out.imag)
        return out
    block = min(_ROTATION_BLOCK, 2 ** len(factors))  # rows the factors can fill
    for lo in range(0, t.shape[0], block):
        rows = out[lo : lo + block]
        first = angle0 + t[lo] * rate
        np.cos(first, out=rows[0].real)
        np.sin(first, out=rows[0].imag)
        k = 1
        for w in factors:
            p = min(k, rows.shape[0] - k)
            if p <= 0:
                break
            np.multiply(rows[:p], w, out=rows[k : k + p])
            k += p
    return out


def serial_matmul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a @ b`` in row blocks of at most ``_SERIAL_GEMM_MNK`` multiply-adds each.

    OpenBLAS runs such a product on one thread (``interface/gemm.c`` threads
    from ``65536 * GEMM_MULTITHREAD_THRESHOLD``, default 4, multiply-adds).
    On a busy 2-core machine a (1000, 120) @ (120, 30) product took 5-16 ms
    in one threaded call, 3 ms by einsum and 0.4 ms in single-threaded blocks.
    """
    out = np.empty((a.shape[0], b.shape[1]))
    rows = max(1, _SERIAL_GEMM_MNK // max(1, a.shape[1] * b.shape[1]))
    for lo in range(0, a.shape[0], rows):
        np.matmul(a[lo : lo + rows], b, out=out[lo : lo + rows])
    return out


def snap_ends(out: np.ndarray, t: np.ndarray, start: np.ndarray, end: np.ndarray) -> np.ndarray:
    """Make frames at t == 0 and t == 1 bit-identical to the inputs."""
    out[t == 0.0] = start
    out[t == 1.0] = end
    return out
