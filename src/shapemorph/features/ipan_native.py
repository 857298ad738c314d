"""IPAN99's two passes in compiled code (``src/kernels/ipan.c``), when it is built.

The kernel finds the same samples with the same floating-point tests and
takes the same three routes as the numpy code, so the results agree to
rounding (bit for bit on most inputs).  The numpy code is the fallback and
the reference the kernel is tested against; :mod:`shapemorph.features.ipan`
chooses between them.
"""

from __future__ import annotations

import ctypes

import numpy as np

from shapemorph import native

__all__ = ["available", "native_ok", "sharpness", "suppress"]

# Fewer vertices take the numpy path, which handles them (and warns) its own way.
_NATIVE_MIN_VERTICES = 2
# Regular arm samples per curve length beyond which the kernel is not asked: its sample
# buffers are sized from the step count (a window with d_max a hair above d_min has
# astronomically many), and the numpy path then fails cleanly with MemoryError.
_NATIVE_MAX_STEPS = 1 << 24


def _cos_kernel():
    i64, f64 = ctypes.c_int64, ctypes.c_double
    return native.kernel("sm_ipan_cos", i64, [native.F64, i64, i64, f64, f64, native.F64, native.I64])


def _suppress_kernel():
    i64 = ctypes.c_int64
    return native.kernel("sm_ipan_suppress", i64, [i64, i64, native.F64, native.I64, native.I64, native.I64])


def available() -> bool:
    """Whether both passes have their kernel (not for an old build without ``ipan.c``)."""
    return _cos_kernel() is not None and _suppress_kernel() is not None


def native_ok(pts: np.ndarray, closed: bool, d_min: float, d_max: float) -> bool:
    """Whether the kernel may run: (N, 2) finite points and a window of bounded step count."""
    if not (pts.ndim == 2 and pts.shape[1] == 2 and pts.shape[0] >= _NATIVE_MIN_VERTICES):
        return False
    if not np.isfinite(pts).all():
        return False
    h = (d_max - d_min) / 6.0
    if h <= 0.0:
        return True
    e = np.diff(pts, axis=0)
    length = float(np.hypot(e[:, 0], e[:, 1]).sum()) + (float(np.hypot(*(pts[0] - pts[-1]))) if closed else 0.0)
    return length / h <= _NATIVE_MAX_STEPS


def sharpness(pts, closed, d_min, d_max, alpha_max_rad) -> tuple[np.ndarray, np.ndarray] | None:
    """Pass 1 in C: ``(sharpness, runs)``, or None (no kernel, input it does not take, out of memory).

    ``runs[i]`` and ``runs[n + i]`` count the vertices after and before
    vertex ``i`` up to the first one beyond ``d_max`` (pass 2's neighbours).
    The kernel returns cosines; taking numpy's arccos here rounds the angle
    as the numpy path does.
    """
    fn = _cos_kernel()
    if fn is None or _suppress_kernel() is None or not native_ok(pts, closed, d_min, d_max):
        return None
    n = pts.shape[0]
    cos = np.empty(n)
    runs = np.empty(2 * n, dtype=np.int64)
    if fn(pts, n, int(bool(closed)), float(d_min), float(d_max), cos, runs) != 0:
        return None
    alpha = np.arccos(cos)
    sharp = np.pi - alpha
    sharp[~(alpha <= alpha_max_rad)] = np.nan
    return sharp, runs


def suppress(n: int, closed: bool, sharp: np.ndarray, runs: np.ndarray) -> np.ndarray | None:
    """Pass 2 in C on pass 1's ``sharp`` and ``runs``: the kept vertices, or None (no kernel, out of memory)."""
    fn = _suppress_kernel()
    if fn is None:
        return None
    kept = np.empty(n, dtype=np.int64)
    count = np.zeros(1, dtype=np.int64)
    if fn(n, int(bool(closed)), np.ascontiguousarray(sharp, dtype=np.float64), np.ascontiguousarray(runs, dtype=np.int64), kept, count) != 0:
        return None
    return kept[: int(count[0])].copy()
