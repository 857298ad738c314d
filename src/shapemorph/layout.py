"""How the rows of a morph's frames split into contours, and the times frames are asked at."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["FrameLayout", "checked_times", "even_times"]


@dataclass(frozen=True)
class FrameLayout:
    """How the rows of a frame split into contours.

    Attributes
    ----------
    splits : tuple of int
        Contour ``c`` is rows ``splits[c]:splits[c + 1]`` of every frame.
    closed, holes : tuple of bool
        Per contour.
    parents : tuple of int
        The outer contour (output index) of each hole; -1 otherwise.
    """

    splits: tuple[int, ...]
    closed: tuple[bool, ...]
    holes: tuple[bool, ...]
    parents: tuple[int, ...]

    @property
    def n_contours(self) -> int:
        """Contours per frame."""
        return len(self.closed)

    def contours(self, frame: np.ndarray) -> list[np.ndarray]:
        """The contours of one ``(M, 2)`` frame (views)."""
        return [frame[a:b] for a, b in zip(self.splits[:-1], self.splits[1:])]


def checked_times(ts: ArrayLike) -> np.ndarray:
    """Times as a ``(T,)`` float64 array; ValueError unless one-dimensional and within [0, 1]."""
    ts = np.atleast_1d(np.asarray(ts, dtype=np.float64))
    if ts.ndim != 1:
        raise ValueError("ts must be a one-dimensional sequence of times")
    if not np.all(np.isfinite(ts)) or ts.size and (ts.min() < 0.0 or ts.max() > 1.0):
        raise ValueError("times must lie in [0, 1]")
    return ts


def even_times(n: int) -> np.ndarray:
    """``n`` evenly spaced times from 0 to 1, both included: ``t_i = i / (n - 1)`` (``[0.0]`` when ``n == 1``).

    Each time is the double nearest to ``i / (n - 1)`` (``0.3``, where
    ``np.linspace`` gives ``0.30000000000000004``), so that the times written
    to JSON read as the fractions they are and equal what a reader computes.
    """
    n = int(n)
    if n < 1:
        raise ValueError(f"n must be at least 1, got {n}")
    return np.arange(n, dtype=np.float64) / (n - 1) if n > 1 else np.zeros(1)
