"""Which rows of a frame form which contour, and the checks every measure makes of its input."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from shapemorph.errors import InvalidShapeError

__all__ = [
    "SAME_POINT_REL",
    "ContourLayout",
    "as_frames",
    "as_layout",
    "as_ragged",
    "as_times",
    "contour_layout",
    "diagonals",
    "no_layout",
]

# Points closer than this fraction of the frame's bounding-box diagonal are one point
# (a zero-length edge has no direction and would touch both its neighbours).
SAME_POINT_REL = 1e-12


@dataclass(frozen=True)
class ContourLayout:
    """Which rows of a frame form which contour.

    Build it with :func:`contour_layout`.

    Attributes
    ----------
    n_vertices : int
        Rows of a frame.
    ranges : tuple of (int, int)
        ``(start, stop)`` rows of each contour, in order, not overlapping.
    closed : tuple of bool
        Whether each contour is closed.
    parents : tuple of int or None
        For each contour, the index of the outer contour it is a hole of, or
        -1 for an outer contour; ``None`` if not known (holes are then not
        checked).
    """

    n_vertices: int
    ranges: tuple[tuple[int, int], ...]
    closed: tuple[bool, ...]
    parents: tuple[int, ...] | None = None

    @property
    def n_contours(self) -> int:
        """Number of contours."""
        return len(self.ranges)


def contour_layout(
    n_vertices: int,
    contours: ArrayLike | None = None,
    *,
    closed: bool | Sequence[bool] = True,
    parents: Sequence[int] | None = None,
) -> ContourLayout:
    """The layout of frames of ``n_vertices`` rows.

    Parameters
    ----------
    n_vertices : int
        Rows of a frame.
    contours : (K, 2) or (K - 1,) array_like of int, optional
        ``(start, stop)`` row ranges of the contours, or the split offsets
        of consecutive contours covering all rows (as for ``numpy.split``).
        By default the whole array is one contour.
    closed : bool or sequence of bool, optional
        Whether the contours are closed (one flag for all, or one each).
    parents : sequence of int, optional
        For each contour, -1 for an outer contour or the index of the outer
        contour it is a hole of (as ``ShapeMorph.parents``).

    Returns
    -------
    ContourLayout

    Raises
    ------
    InvalidShapeError
        If the ranges overlap or leave the rows, a contour is too short (3
        vertices closed, 2 open), or the flags or parents do not fit.
    """
    n = int(n_vertices)
    if contours is None:
        ranges = [(0, n)]
    else:
        spec = np.asarray(contours, dtype=np.int64)
        if spec.ndim == 2 and spec.shape[1] == 2:
            ranges = [(int(a), int(b)) for a, b in spec]
        elif spec.ndim == 1:
            cuts = np.concatenate([[0], spec, [n]])
            ranges = [(int(a), int(b)) for a, b in zip(cuts[:-1], cuts[1:])]
        else:
            raise InvalidShapeError(f"contours must be (K, 2) row ranges or (K - 1,) split offsets, got shape {spec.shape}")
    flags = (bool(closed),) * len(ranges) if isinstance(closed, (bool, np.bool_)) else tuple(bool(c) for c in closed)
    if len(flags) != len(ranges):
        raise InvalidShapeError(f"closed has {len(flags)} flags for {len(ranges)} contours")
    previous = 0
    for (a, b), c in zip(ranges, flags):
        if a < previous or b > n:
            raise InvalidShapeError(f"contour rows {a}:{b} overlap another or leave the {n} rows")
        if b - a < (3 if c else 2):
            raise InvalidShapeError(f"contour rows {a}:{b} are too few for a {'closed' if c else 'open'} contour")
        previous = b
    par = None
    if parents is not None:
        par = tuple(int(p) for p in parents)
        if len(par) != len(ranges):
            raise InvalidShapeError(f"parents has {len(par)} entries for {len(ranges)} contours")
        for k, p in enumerate(par):
            if p != -1 and not (0 <= p < len(par) and par[p] == -1 and p != k and flags[k] and flags[p]):
                raise InvalidShapeError(f"contour {k}: parent {p} is not a closed outer contour")
    return ContourLayout(n, tuple(ranges), flags, par)


def as_layout(layout: ContourLayout | None, n_vertices: int) -> ContourLayout:
    """``layout``, or one closed contour, checked against the frames' row count."""
    if layout is None:
        return contour_layout(n_vertices)
    if layout.n_vertices != n_vertices:
        raise InvalidShapeError(f"the layout is for {layout.n_vertices} rows, the frames have {n_vertices}")
    return layout


def as_frames(frames: ArrayLike) -> np.ndarray:
    """``frames`` as a finite (T, M, 2) float array."""
    F = np.asarray(frames, dtype=np.float64)
    if F.ndim != 3 or F.shape[2] != 2 or F.shape[0] < 1 or F.shape[1] < 1:
        raise InvalidShapeError(f"frames must be a (T, M, 2) array, got shape {F.shape}")
    if not np.all(np.isfinite(F)):
        raise InvalidShapeError("frames hold non-finite coordinates")
    return F


def as_ragged(frames: ArrayLike) -> np.ndarray | list[np.ndarray]:
    """A ``(T, M, 2)`` array, or a list of ``(M_t, 2)`` arrays if the vertex count changes."""
    if not isinstance(frames, np.ndarray) and isinstance(frames, Sequence) and len({np.shape(f) for f in frames}) > 1:
        return [as_frames(np.asarray(f, dtype=np.float64)[None])[0] for f in frames]
    return as_frames(frames)


def no_layout(layout: ContourLayout | None) -> None:
    """Refuse a layout for frames whose vertex count changes."""
    if layout is not None:
        raise InvalidShapeError("frames whose vertex count changes must be one closed contour each (no layout)")


def as_times(ts: ArrayLike, n_frames: int) -> np.ndarray:
    """``ts`` as increasing finite times, one per frame."""
    t = np.asarray(ts, dtype=np.float64)
    if t.shape != (n_frames,) or not np.all(np.isfinite(t)):
        raise InvalidShapeError(f"ts must be {n_frames} finite times, got shape {t.shape}")
    if n_frames > 1 and not np.all(np.diff(t) > 0):
        raise InvalidShapeError("ts must increase")
    return t


def diagonals(F: np.ndarray) -> np.ndarray:
    """Bounding-box diagonal of each frame ``(T,)``."""
    return np.hypot(np.ptp(F[..., 0], axis=1), np.ptp(F[..., 1], axis=1))
