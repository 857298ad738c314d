"""Arc-length parameterisation and resampling of polylines."""

from __future__ import annotations

import numpy as np

__all__ = ["cumulative_length", "points_at_params", "resample_uniform", "vertex_params"]


def cumulative_length(points: np.ndarray, closed: bool) -> np.ndarray:
    """Arc length at each vertex, and the total at the end.

    Returns
    -------
    (N + 1,) ndarray if closed (the last entry is the perimeter, reached when
    returning to vertex 0), (N,) ndarray if open.
    """
    pts = np.vstack([points, points[:1]]) if closed else points
    d = np.diff(pts, axis=0)
    return np.concatenate([[0.0], np.cumsum(np.hypot(d[:, 0], d[:, 1]))])


def vertex_params(points: np.ndarray, closed: bool) -> np.ndarray:
    """Normalised arc-length parameter in [0, 1) (closed) or [0, 1] (open) of each vertex."""
    s = cumulative_length(points, closed)
    u = s / s[-1]
    return u[:-1] if closed else u


def points_at_params(points: np.ndarray, closed: bool, u: np.ndarray) -> np.ndarray:
    """Points at normalised arc-length parameters ``u`` (wrapped modulo 1 if closed).

    Parameters
    ----------
    points : (N, 2) ndarray
    closed : bool
    u : (K,) array_like

    Returns
    -------
    (K, 2) ndarray
    """
    s = cumulative_length(points, closed)
    knots = s / s[-1]
    pts = np.vstack([points, points[:1]]) if closed else points
    u = np.asarray(u, dtype=np.float64)
    u = np.mod(u, 1.0) if closed else np.clip(u, 0.0, 1.0)
    return np.column_stack([np.interp(u, knots, pts[:, 0]), np.interp(u, knots, pts[:, 1])])


def resample_uniform(points: np.ndarray, closed: bool, n: int, offset: float = 0.0) -> np.ndarray:
    """``n`` points evenly spaced in arc length, the first at parameter ``offset``."""
    if closed:
        u = offset + np.arange(n) / n
    else:
        u = np.linspace(0.0, 1.0, n)
    return points_at_params(points, closed, u)
