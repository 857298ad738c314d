"""Arc-length Gaussian smoothing of a polyline that keeps its vertex count (ALGORITHM §7)."""

from __future__ import annotations

import numpy as np

__all__ = ["gaussian_smooth"]


def gaussian_smooth(
    points: np.ndarray, closed: bool, sigma: float, iterations: int = 1
) -> np.ndarray:
    """Smooth with a Gaussian of standard deviation ``sigma`` in arc length.

    Each vertex becomes the quadrature-weighted average
    ``P'_i = sum_j g(d_ij) l_j P_j / sum_j g(d_ij) l_j`` with ``g`` a Gaussian
    truncated at ``3 sigma``, ``d_ij`` the (cyclic) arc-length distance and
    ``l_j`` the length a vertex stands for, so uneven sampling does not bias
    the result.  Vertex ``i`` of the output is vertex ``i`` of the input,
    which makes mapping detections back exact.

    Parameters
    ----------
    points : (N, 2) ndarray
    closed : bool
    sigma : float
        Standard deviation in the units of ``points``; ``<= 0`` returns a copy.
    iterations : int, optional
        Number of passes (``n`` passes act like ``sigma * sqrt(n)``).

    Returns
    -------
    (N, 2) ndarray
    """
    pts = np.array(points, dtype=np.float64)
    if sigma <= 0 or iterations < 1:
        return pts
    for _ in range(iterations):
        pts = _smooth_once(pts, closed, float(sigma))
    return pts


def _smooth_once(pts: np.ndarray, closed: bool, sigma: float) -> np.ndarray:
    n = pts.shape[0]
    if closed:
        seg = np.hypot(*(np.roll(pts, -1, 0) - pts).T)
        s = np.concatenate([[0.0], np.cumsum(seg)[:-1]])
        total = float(seg.sum())
        weight = 0.5 * (seg + np.roll(seg, 1))
    else:
        seg = np.hypot(*np.diff(pts, axis=0).T)
        s = np.concatenate([[0.0], np.cumsum(seg)])
        total = float(s[-1])
        weight = 0.5 * (np.concatenate([[0.0], seg]) + np.concatenate([seg, [0.0]]))
    reach = 3.0 * sigma
    if closed and reach >= 0.5 * total:
        # The window covers the whole curve: dense evaluation is exact and cheap enough.
        d = np.abs(s[:, None] - s[None, :])
        d = np.minimum(d, total - d)
        g = np.exp(-0.5 * (d / sigma) ** 2) * weight[None, :]
        return (g @ pts) / g.sum(1, keepdims=True)
    # Windowed evaluation: each vertex sees the vertices within 3 sigma along the curve.
    if closed:
        s_ext = np.concatenate([s - total, s, s + total])
        idx_ext = np.tile(np.arange(n), 3)
    else:
        s_ext, idx_ext = s, np.arange(n)
    lo = np.searchsorted(s_ext, s - reach, side="left")
    hi = np.searchsorted(s_ext, s + reach, side="right")
    width = int((hi - lo).max())
    offs = lo[:, None] + np.arange(width)[None, :]
    valid = offs < hi[:, None]
    offs = np.minimum(offs, s_ext.size - 1)
    d = s_ext[offs] - s[:, None]
    j = idx_ext[offs]
    g = np.where(valid, np.exp(-0.5 * (d / sigma) ** 2), 0.0) * weight[j]
    out = np.einsum("ij,ijk->ik", g, pts[j]) / g.sum(1, keepdims=True)
    return out
