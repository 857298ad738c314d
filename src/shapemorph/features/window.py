"""The IPAN99 arm window of a curve: ``d_min`` a fraction of a perimeter noise does not inflate.

Yang & Feng set ``d_min = 0.015 L`` with ``L`` the perimeter (ALGORITHM §1).
On a noisy outline (a traced map or scan) the vertex-to-vertex length grows
with the vertex count, not with the shape: 1 % radial noise makes it 1.5
times the smooth outline's at 1,000 vertices and 100 times at 100,000.  The
window grows with it until it holds the whole shape, no triangle is
admissible and nothing is detected.  Measured in chords of half ``d_min`` of
arc (two per shortest arm: the finest detail the window resolves) the same
outlines are as long as the smooth one to within 1 % (a unit circle at 500
vertices: 4 %).  The window's
perimeter is the vertex-to-vertex length capped at ``_ROUGHNESS`` times that
coarse length: on every contour of the public bench sets the ratio is at most
1.17 (median 1.01), so their windows are the paper's exactly, while a noisy
outline's window is at most 1.25 times its smooth outline's.  The cap is
continuous: a slightly rougher curve gets a slightly different window.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["arm_window", "coarse_length", "window_perimeter"]

# How much longer the curve may be vertex to vertex than in its coarse chords
# before the excess counts as noise (see the module docstring).
_ROUGHNESS = 1.25
# Coarse chords per d_min of arc.
_CHORDS_PER_D_MIN = 2


def coarse_length(points: np.ndarray, closed: bool, lengths: np.ndarray, chords: int) -> float:
    """``chords`` times the mean chord that spans ``1 / chords`` of the curve's arc length.

    The length of a polygon through ``chords`` equal arc-length steps,
    averaged over where the steps start (every vertex, weighted by the arc it
    stands for), so that it does not depend on which vertex is first.
    ``lengths`` are the edge lengths (the closing edge last if ``closed``).
    The chord ends are interpolated on the polyline, so the result depends
    on the shape and on the noise at scales above one step, not on how
    densely the curve is sampled.
    """
    n = points.shape[0]
    s = np.empty(lengths.size + 1)
    s[0] = 0.0
    np.cumsum(lengths, out=s[1:])
    step = s[-1] / chords
    weight = np.zeros(n)
    weight[: lengths.size] += 0.5 * lengths
    weight[1 : lengths.size + 1] += 0.5 * lengths[: n - 1]
    if closed:
        weight[0] += 0.5 * lengths[-1]
        start = np.arange(n)
        target = s[:n] + step
        target[target >= s[-1]] -= s[-1]
    else:
        start = np.flatnonzero(s[:n] + step <= s[-1])
        target = s[start] + step
    a = np.clip(np.searchsorted(s, target, side="right") - 1, 0, lengths.size - 1)
    b = a + 1
    if closed:
        b[b == n] = 0
    frac = ((target - s[a]) / lengths[a])[:, None]
    d = points[a] + frac * (points[b] - points[a]) - points[start]
    w = weight[start]
    return float(chords * (w * np.hypot(d[:, 0], d[:, 1])).sum() / w.sum())


def window_perimeter(points: np.ndarray, closed: bool, lengths: np.ndarray, d_min_rel: float) -> float:
    """The perimeter ``d_min`` is a fraction of: the length, at most 1.25 times its coarse length.

    The coarse length is in ``ceil(2 / d_min_rel)`` chords (two per ``d_min``
    of arc) by :func:`coarse_length`.
    """
    total = float(lengths.sum())
    chords = max(3, math.ceil(_CHORDS_PER_D_MIN / d_min_rel))
    return min(total, _ROUGHNESS * coarse_length(points, closed, lengths, chords))


def arm_window(points: np.ndarray, closed: bool, lengths: np.ndarray, params, scale: float) -> tuple[float, float]:
    """``(d_min, d_max)`` of IPAN99 on ``points`` for :class:`~shapemorph.params.DetectionParams`.

    ``d_min = d_min_rel * L * scale`` with ``L`` from :func:`window_perimeter`;
    ``d_max = d_max_ratio * d_min``.
    """
    d_min = params.d_min_rel * window_perimeter(points, closed, lengths, params.d_min_rel) * scale
    return d_min, params.d_max_ratio * d_min
