"""Whether the contours of a frame stay apart: no crossings, every hole inside its parent.

The checks that the untangling blend and the hastening of contours with no
partner are judged by.  A frame is one ``(M, 2)`` array whose rows
``splits[k]:splits[k + 1]`` are contour k.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from shapemorph.geometry.intersect import contours_cross, meets_others
from shapemorph.geometry.nesting import points_in_polygon

__all__ = ["frame_tangles", "members_meet"]


def _parts(frame: np.ndarray, splits: Sequence[int]) -> list[np.ndarray]:
    return [frame[splits[k] : splits[k + 1]] for k in range(len(splits) - 1)]


def _outside(parts: list[np.ndarray], k: int, parent: int) -> bool:
    """Whether contour k, crossing nothing, lies outside its parent: its first vertex does."""
    return parent >= 0 and not bool(points_in_polygon(parts[k][:1], parts[parent])[0])


def frame_tangles(frame: np.ndarray, splits: Sequence[int], closed: Sequence[bool], parents: Sequence[int]) -> bool:
    """Whether a contour of the frame crosses itself or another one, or a hole lies outside its parent."""
    parts = _parts(frame, splits)
    if contours_cross(parts, list(closed)):
        return True
    return any(_outside(parts, k, p) for k, p in enumerate(parents))


def members_meet(
    frame: np.ndarray, splits: Sequence[int], closed: Sequence[bool], parents: Sequence[int], members: Sequence[int]
) -> bool:
    """Whether one of the ``members`` meets another contour or lies outside its parent (not counting
    what a contour does to itself, which moving or scaling it does not change)."""
    parts = _parts(frame, splits)
    if any(_outside(parts, k, parents[k]) for k in members):
        return True
    return meets_others(parts, closed, members)
