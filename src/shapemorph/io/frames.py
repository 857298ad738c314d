"""The frames a writer is given: checked once, in one pass that also gathers what framing needs.

Writers take a sequence of :class:`~shapemorph.shape.Shape`, one per frame,
all with the same contours (vertex counts may change, the flags may not).
The sequence may be lazy (computed chunk by chunk, see
:class:`~shapemorph.io.save.MorphFrames`): writers only iterate over it, so
streaming formats hold one chunk at a time.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from shapemorph.errors import InvalidShapeError
from shapemorph.io.render import as_times
from shapemorph.shape import Paint, Shape

__all__ = ["POINT_REL", "FrameScan", "extent", "scan_frames"]

#: A contour no wider than this fraction of all frames' extent has shrunk to a point (an appearing or
#: vanishing part at its end time, scaled by exactly 0, or a keyframe chain's vanished contour after it).
POINT_REL = 1e-9


@dataclass(frozen=True)
class FrameScan:
    """What a pass over all frames found.

    Attributes
    ----------
    n_frames : int
    holes, parents, closed : tuple
        The contour flags shared by every frame.
    lo, hi : (2,) ndarray
        Lower-left and upper-right corners of all frames together (y up).
    reverse : tuple of bool
        Per contour: whether to reverse its vertex order so that, summed over
        the frames, outer contours wind counter-clockwise and holes clockwise
        (y up).  Filling with the nonzero rule then unites overlapping parts
        and keeps holes empty.  One decision per contour for the whole
        animation, so that animated outputs blend matching vertices.
    paint_class : tuple of int
        Contours with equal labels have equal paints in every frame.
    times : (T,) ndarray
        The frames' morph times.
    points : tuple of bool
        Per contour: whether it has shrunk to a point in at least one frame
        (:meth:`is_point`).
    point_size : float
        The largest extent, in shape units, of a contour that is a point:
        :data:`POINT_REL` of the extent of all frames together.
    """

    n_frames: int
    holes: tuple[bool, ...]
    parents: tuple[int, ...]
    closed: tuple[bool, ...]
    lo: np.ndarray
    hi: np.ndarray
    reverse: tuple[bool, ...]
    paint_class: tuple[int, ...]
    times: np.ndarray
    points: tuple[bool, ...]
    point_size: float

    def is_point(self, contour: np.ndarray) -> bool:
        """Whether ``contour`` (of one of the frames) has shrunk to a point, and so is not drawn.

        Such a contour encloses nothing and has no length, yet an outline
        stroked with round caps would show it as a dot of the stroke's width.
        """
        return extent(contour) <= self.point_size


def extent(contour: np.ndarray) -> float:
    """The larger side of the bounding box of an ``(N, 2)`` contour."""
    return float(np.ptp(contour, axis=0).max())


def _signed_areas(shape: Shape) -> np.ndarray:
    out = np.zeros(shape.n_contours)
    for k, (c, closed) in enumerate(zip(shape.contours, shape.closed)):
        if closed:
            x, y = c[:, 0], c[:, 1]
            out[k] = 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))
    return out


def _check(shape: object, i: int, first: Shape | None) -> Shape:
    if not isinstance(shape, Shape):
        raise InvalidShapeError(f"frame {i}: expected a Shape, got {type(shape).__name__}")
    if shape.n_contours == 0:
        raise InvalidShapeError(f"frame {i}: holds no contour")
    if first is not None and (shape.holes, shape.parents, shape.closed) != (first.holes, first.parents, first.closed):
        raise InvalidShapeError(
            f"frame {i} has other contours than frame 0 ({shape.n_contours} against {first.n_contours}, "
            "or other hole, parent or closed flags)"
        )
    for j, (c, closed) in enumerate(zip(shape.contours, shape.closed)):
        least = 3 if closed else 2
        if not (isinstance(c, np.ndarray) and c.ndim == 2 and c.shape[1] == 2 and c.shape[0] >= least):
            raise InvalidShapeError(
                f"frame {i}, contour {j}: expected an (N, 2) array with N >= {least}, got shape {np.shape(c)}"
            )
        if not np.isfinite(c).all():
            raise InvalidShapeError(f"frame {i}, contour {j}: coordinates must be finite")
    return shape


def _refine(labels: np.ndarray, paints: tuple[Paint, ...]) -> np.ndarray:
    keys: dict = {}
    return np.array([keys.setdefault((int(a), p), len(keys)) for a, p in zip(labels, paints)])


def scan_frames(shapes: Iterable[Shape], ts: ArrayLike) -> FrameScan:
    """Check every frame and gather bounds, orientation and paint classes in one pass.

    Parameters
    ----------
    shapes : iterable of Shape
        ``T`` frames in display order.
    ts : (T,) array_like
        Morph time of each frame.

    Returns
    -------
    FrameScan

    Raises
    ------
    InvalidShapeError
        On no frames, frames whose contours or flags differ, a contour that is
        not ``(N, 2)`` with enough points, non-finite coordinates, or times
        that do not match the frames.
    """
    first: Shape | None = None
    lo = np.full(2, np.inf)
    hi = np.full(2, -np.inf)
    area = None
    labels = None
    least = None  # each contour's smallest extent over the frames
    n = 0
    for i, shape in enumerate(shapes):
        shape = _check(shape, i, first)
        if first is None:
            first = shape
            area = np.zeros(shape.n_contours)
            labels = np.zeros(shape.n_contours, dtype=np.int64)
            least = np.full(shape.n_contours, np.inf)
        for k, c in enumerate(shape.contours):
            c_lo, c_hi = c.min(axis=0), c.max(axis=0)
            lo = np.minimum(lo, c_lo)
            hi = np.maximum(hi, c_hi)
            least[k] = min(least[k], float((c_hi - c_lo).max()))
        area += _signed_areas(shape)
        labels = _refine(labels, shape.paints)
        n += 1
    if first is None:
        raise InvalidShapeError("no frames to write")
    times = as_times(ts, n)
    reverse = tuple(bool(closed and a != 0 and (a > 0) == hole)
                    for a, hole, closed in zip(area, first.holes, first.closed))
    point_size = POINT_REL * float((hi - lo).max())
    return FrameScan(n, first.holes, first.parents, first.closed, lo, hi, reverse,
                     tuple(int(v) for v in labels), times, tuple(bool(v <= point_size) for v in least), point_size)

