"""Interpolation quality measures of ``benchmarks/quality.py`` (definitions in its docstring).

A morph is given as frames of one contour: ``(T, M, 2)`` arrays with aligned
vertices (vertex i corresponds across frames) and their times ``ts``.  The
area and self-intersection measures also accept a list of ``(M_k, 2)`` arrays
with differing ``M_k`` (some libraries return their raw inputs at t = 0, 1).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import shapely

__all__ = [
    "area_deviation",
    "edge_length_distortion",
    "enclosed_area",
    "popping_ratio",
    "self_intersecting",
]


def enclosed_area(contour: np.ndarray) -> float:
    """Area enclosed by a closed contour ``(M, 2)`` (absolute shoelace)."""
    x, y = contour[:, 0], contour[:, 1]
    return 0.5 * abs(float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y)))


def area_deviation(frames: Sequence[np.ndarray], ts: np.ndarray) -> float:
    """Largest relative deviation of the area from a morph whose linear size changes linearly.

    ``A_ref(t) = ((1 - t) sqrt(A(0)) + t sqrt(A(1)))**2`` with ``A(0)``, ``A(1)``
    the areas of the first and last frames (at ``ts[0] = 0``, ``ts[-1] = 1``);
    the result is ``max_t |A(t) - A_ref(t)| / A_ref(t)``.
    """
    ts = np.asarray(ts, float)
    A = np.array([enclosed_area(f) for f in frames])
    ref = ((1 - ts) * np.sqrt(A[0]) + ts * np.sqrt(A[-1])) ** 2
    return float(np.max(np.abs(A - ref) / ref))


def popping_ratio(frames: np.ndarray) -> float:
    """Largest frame-to-frame vertex step over the median step (all frames, all vertices)."""
    steps = np.linalg.norm(np.diff(np.asarray(frames, float), axis=0), axis=-1)
    med = float(np.median(steps))
    return float(steps.max() / med) if med > 0 else float("inf")


def self_intersecting(frames: Sequence[np.ndarray]) -> np.ndarray:
    """Per frame, whether the closed contour crosses or touches itself (``(T,)`` bool)."""
    rings = [shapely.linearrings(np.asarray(f, float)) for f in frames]
    return ~shapely.is_simple(np.array(rings, dtype=object))


def edge_length_distortion(frames: np.ndarray, ts: np.ndarray) -> float:
    """Mean over edges i and times t of ``|l_i(t) - lerp_t(l_i(start), l_i(end))| / mean_i l_i(t)``.

    The ends are the first and last frames; ``t`` is rescaled to [0, 1] between
    their times, so a sequence that starts at t = 0.001 (a library's own
    aligned ends) is measured against its own ends.
    """
    F = np.asarray(frames, float)
    ts = np.asarray(ts, float)
    s = ((ts - ts[0]) / (ts[-1] - ts[0]))[:, None]
    ell = np.linalg.norm(np.roll(F, -1, axis=1) - F, axis=-1)  # (T, M), closed
    lerp = (1 - s) * ell[0] + s * ell[-1]
    return float(np.mean(np.abs(ell - lerp) / ell.mean(axis=1, keepdims=True)))
