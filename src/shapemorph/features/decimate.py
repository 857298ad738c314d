"""The vertices feature detection runs on when a contour is dense.

IPAN99's work per vertex grows with the vertices inside its arm window, so a
contour denser than ``max_detection_vertices`` is detected on a subset of its
original vertices (every detection is still an original vertex).  The subset
is thinned further when its arms are crowded: on a noisy outline (a traced
map or scan) the noise lengthens the path inside a disc of radius ``d_max``,
and the same window then holds ten times the vertices of a smooth curve.
"""

from __future__ import annotations

import numpy as np

__all__ = ["decimation", "edges"]

# Vertices an arm may hold, walking from its vertex to the first one beyond d_max,
# before the subset is thinned.  A smooth curve at the default budget holds about 45.
_ARM_VERTICES = 64
# Vertices whose arms are probed to measure crowding, and the longest run counted
# (a subset is thinned by at most this over _ARM_VERTICES at a time).
_PROBES = 16
_RUN_CAP = 4 * _ARM_VERTICES
# Thinning steps at most, and the vertices the thinned subset keeps at least.
_THINNING_STEPS = 3
_MIN_VERTICES = 64


def edges(points: np.ndarray, closed: bool) -> tuple[np.ndarray, np.ndarray]:
    """Edge vectors (the closing edge last if ``closed``) and their lengths."""
    n = points.shape[0]
    seg = np.empty((n if closed else n - 1, 2))
    np.subtract(points[1:], points[:-1], out=seg[: n - 1])
    if closed:
        np.subtract(points[0], points[-1], out=seg[n - 1])
    return seg, np.hypot(seg[:, 0], seg[:, 1])


def _turns(closed: bool, seg: np.ndarray) -> np.ndarray:
    """Absolute turning angle at every vertex (the endpoints of an open curve: pi, so they stay)."""
    ex, ey = seg[:, 0], seg[:, 1]
    if closed:
        px, py, qx, qy = np.roll(ex, 1), np.roll(ey, 1), ex, ey
    else:
        px, py, qx, qy = ex[:-1], ey[:-1], ex[1:], ey[1:]
    turn = np.abs(np.arctan2(px * qy - py * qx, px * qx + py * qy))
    return np.concatenate([[np.pi], turn, [np.pi]]) if not closed else turn


def _subset(closed: bool, n_max: int, s: np.ndarray, total: float, turn: np.ndarray) -> np.ndarray:
    """Original vertices nearest to ``3/4 n_max`` arc-length steps plus the ``n_max/4`` that turn most."""
    n = s.size
    n_uniform = max(3, (3 * n_max) // 4)
    u = np.arange(n_uniform) * (total / n_uniform if closed else s[-1] / (n_uniform - 1))
    near = np.clip(np.searchsorted(s, u), 1, n - 1)
    near = np.where(np.abs(s[near - 1] - u) <= np.abs(s[near] - u), near - 1, near)
    keep = np.zeros(n, dtype=bool)
    keep[near] = True
    if n_max > n_uniform:
        keep[np.argpartition(-turn, n_max - n_uniform)[: n_max - n_uniform]] = True
    return np.flatnonzero(keep)


def arm_run(points: np.ndarray, closed: bool, d_max: float) -> float:
    """Mean number of vertices an arm walks before the first one beyond ``d_max`` (probed, capped)."""
    n = points.shape[0]
    width = min(_RUN_CAP, n // 2 if closed else n - 1)
    if width < 1:
        return 0.0
    probes = np.unique(np.linspace(0, n - (0 if closed else width + 1), _PROBES, endpoint=False).astype(np.int64))
    idx = probes[:, None] + np.arange(1, width + 1)
    idx = idx % n if closed else np.minimum(idx, n - 1)
    d = points[idx] - points[probes, None]
    beyond = (d[..., 0] ** 2 + d[..., 1] ** 2) > d_max * d_max
    run = np.where(beyond.any(axis=1), np.argmax(beyond, axis=1), width)
    return float(run.mean())


def decimation(
    points: np.ndarray,
    closed: bool,
    n_max: int | None,
    seg: np.ndarray,
    lengths: np.ndarray,
    d_max: float,
) -> np.ndarray | None:
    """Vertices to detect on when a contour is denser than ``n_max``, or None for all.

    The subset is the original vertices nearest to ``3/4 n_max`` arc-length
    steps plus the ``n_max/4`` that turn most, so corners survive.  Where its
    arms hold more than 64 vertices on average (probed at 16 vertices), the
    budget shrinks in proportion and the subset is chosen again (up to three
    times).  ``seg`` and
    ``lengths`` are from :func:`edges`; ``d_max`` is the detection window's.
    """
    n = points.shape[0]
    if n_max is None or n <= n_max:
        return None
    s = np.zeros(n)
    np.cumsum(lengths[: n - 1], out=s[1:])
    total = s[-1] + (float(lengths[-1]) if closed else 0.0)
    turn = _turns(closed, seg)
    keep = _subset(closed, n_max, s, total, turn)
    for _ in range(_THINNING_STEPS):
        run = arm_run(points[keep], closed, d_max)
        smaller = max(_MIN_VERTICES, int(keep.size * _ARM_VERTICES / run)) if run > _ARM_VERTICES else keep.size
        if smaller >= keep.size:
            break
        keep = _subset(closed, smaller, s, total, turn)
    return keep
