"""How evenly a morph's vertices move from frame to frame: steps that jump rather than move."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from shapemorph.errors import InvalidShapeError

from shapemorph.measures.layout import as_frames, as_times

__all__ = ["jerk_ratio", "step_ratios"]


def step_ratios(frames: ArrayLike, ts: ArrayLike) -> np.ndarray:
    """For each step between consecutive frames, the largest vertex speed over that vertex's usual speed.

    A vertex's speed over a step is its displacement over the time step; its
    usual speed is the median of its speeds over all steps, raised to the
    median over vertices of those medians (so that a vertex that mostly
    rests but then jumps is compared with how the shape moves).  An evenly
    paced morph scores 1 at every step; a frame that jumps shows as a large
    ratio at the steps into and out of it.  (Second differences of the
    positions are 0 all along a linear morph, so ratios of them say
    nothing; speeds do.)

    Parameters
    ----------
    frames : (T, M, 2) array_like
        At least 2 frames.
    ts : (T,) array_like
        Increasing times.

    Returns
    -------
    (T - 1,) ndarray
        Scale-free; all ones when nothing moves.
    """
    F = as_frames(frames)
    t = as_times(ts, F.shape[0])
    if F.shape[0] < 2:
        raise InvalidShapeError("step ratios need at least 2 frames")
    D = np.diff(F, axis=0)
    speed = np.hypot(D[..., 0], D[..., 1]) / np.diff(t)[:, None]  # (T - 1, M)
    usual = np.median(speed, axis=0)
    floor = float(np.median(usual))
    if floor <= 0:
        floor = float(speed.mean())
    if floor <= 0:
        return np.ones(speed.shape[0])
    return (speed / np.maximum(usual, floor)).max(axis=1)


def jerk_ratio(frames: ArrayLike, ts: ArrayLike) -> float:
    """The largest of :func:`step_ratios`: about 1 for a smooth, evenly paced morph, large where a frame jumps."""
    return float(step_ratios(frames, ts).max())
