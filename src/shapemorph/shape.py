"""The shape value object: several closed contours, outer ones and holes.

A :class:`Shape` is what a letter, an icon or a silhouette is made of: outer
contours (counter-clockwise) and holes (clockwise), each hole belonging to
the outer contour that encloses it.  Build one with :func:`as_shape` from a
reader's :class:`~shapemorph.io.readers.ShapeData`, from a list of arrays, or
from one array (a single-contour shape).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike

from shapemorph.errors import InvalidShapeError
from shapemorph.geometry.contour import Contour, as_contour, orientation, signed_area

__all__ = ["FILL_RULES", "Shape", "as_shape"]

FILL_RULES = ("evenodd", "nonzero")


@dataclass(frozen=True, eq=False)
class Shape:
    """Closed contours with their nesting; immutable.

    Build it with :func:`as_shape`, which validates; the constructor trusts
    its input.

    Attributes
    ----------
    contours : tuple of (N_c, 2) ndarray
        Read-only C-contiguous float64 ``(x, y)``, y up, first point not
        repeated; outer contours counter-clockwise, holes clockwise.
    holes : tuple of bool
        Whether each contour is a hole.
    parents : tuple of int
        For a hole, the index of the outer contour enclosing it; -1 for
        outer contours.
    """

    contours: tuple[np.ndarray, ...]
    holes: tuple[bool, ...]
    parents: tuple[int, ...]

    @property
    def n_contours(self) -> int:
        """Number of contours."""
        return len(self.contours)

    @property
    def outers(self) -> tuple[int, ...]:
        """Indices of the outer contours."""
        return tuple(k for k, h in enumerate(self.holes) if not h)

    def holes_of(self, outer: int) -> tuple[int, ...]:
        """Indices of the holes of outer contour ``outer``."""
        return tuple(k for k, p in enumerate(self.parents) if p == outer)

    @cached_property
    def areas(self) -> np.ndarray:
        """Unsigned area of each contour, ``(n_contours,)`` (computed once, read-only)."""
        out = np.array([abs(signed_area(c)) for c in self.contours])
        out.setflags(write=False)
        return out

    @property
    def bounds(self) -> np.ndarray:
        """``[[xmin, ymin], [xmax, ymax]]`` of all contours."""
        pts = np.vstack(self.contours)
        return np.array([pts.min(axis=0), pts.max(axis=0)])

    @property
    def diagonal(self) -> float:
        """Length of the bounding-box diagonal of the whole shape."""
        lo, hi = self.bounds
        return float(np.hypot(*(hi - lo)))

    def __repr__(self) -> str:
        n_h = sum(self.holes)
        return f"Shape(outer={self.n_contours - n_h}, holes={n_h})"


def _oriented(contour: Contour, hole: bool) -> np.ndarray:
    pts = contour.points
    if (orientation(pts) > 0) == hole:
        pts = pts[::-1]
    out = np.ascontiguousarray(pts, dtype=np.float64).copy()
    out.setflags(write=False)
    return out


def as_shape(
    contours: "Shape | ArrayLike | Sequence[ArrayLike]",
    *,
    holes: Sequence[bool] | None = None,
    parents: Sequence[int] | None = None,
    fill_rule: str = "evenodd",
    name: str = "shape",
) -> Shape:
    """Validate contours into a :class:`Shape`.

    Parameters
    ----------
    contours : Shape, ShapeData, (N, 2) array_like or sequence of them
        A :class:`Shape` is returned as it is.  A
        :class:`~shapemorph.io.readers.ShapeData` keeps its hole flags and
        parents (its contours must all be closed).  One ``(N, 2)`` array is a
        shape of one outer contour.
    holes : sequence of bool, optional
        Which contours are holes; by default found from ``fill_rule`` and
        containment (:func:`~shapemorph.geometry.nesting.classify_contours`).
    parents : sequence of int, optional
        The outer contour of each hole (-1 for outer contours); by default
        the smallest outer contour enclosing it.  Only with ``holes``.
    fill_rule : {"evenodd", "nonzero"}, optional
        How holes are found when ``holes`` is not given.  The default
        ``"evenodd"`` does not depend on the orientation of the arrays.
    name : str, optional
        Used in error messages.

    Returns
    -------
    Shape

    Raises
    ------
    InvalidShapeError
        If a contour is not a valid closed contour (see
        :func:`~shapemorph.geometry.contour.as_contour`), a shape has no
        contour or an open one, a hole has no enclosing outer contour, or the
        flags do not match the contours.
    ValueError
        If ``fill_rule`` is not one of :data:`FILL_RULES`.
    """
    from shapemorph.geometry.nesting import assign_parents, classify_contours
    from shapemorph.io.readers import ShapeData

    if isinstance(contours, Shape):
        return contours
    if fill_rule not in FILL_RULES:
        raise ValueError(f"fill_rule must be one of {', '.join(FILL_RULES)}; got {fill_rule!r}")
    if isinstance(contours, ShapeData):
        if not all(contours.closed):
            raise InvalidShapeError(f"{contours.source}: a shape of several contours must have closed contours only")
        if holes is None:
            holes, parents = contours.holes, contours.parents
        name = contours.source
        contours = contours.contours
    elif isinstance(contours, np.ndarray) and contours.ndim == 2:
        contours = [contours]
    items = list(contours)
    if not items:
        raise InvalidShapeError(f"{name}: holds no contour")
    if all(np.ndim(c) == 1 for c in items):  # one contour given as a list of points
        items = [items]
    valid = [as_contour(c, closed=True, orient=False, name=f"{name}: contour {k}") for k, c in enumerate(items)]
    if parents is not None and holes is None:
        raise InvalidShapeError(f"{name}: parents given without hole flags")
    if holes is None:
        _, hole_flags, parent_idx = classify_contours([c.points for c in valid], fill_rule)
    else:
        hole_flags = [bool(h) for h in holes]
        if len(hole_flags) != len(valid):
            raise InvalidShapeError(f"{name}: {len(hole_flags)} hole flags for {len(valid)} contours")
        if parents is None:
            parent_idx = assign_parents([c.points for c in valid], hole_flags)
        else:
            parent_idx = [int(p) for p in parents]
            if len(parent_idx) != len(valid):
                raise InvalidShapeError(f"{name}: {len(parent_idx)} parents for {len(valid)} contours")
    for k, (h, p) in enumerate(zip(hole_flags, parent_idx)):
        if h and not (0 <= p < len(valid) and not hole_flags[p]):
            raise InvalidShapeError(f"{name}: contour {k} is a hole but no outer contour encloses it")
        if not h and p != -1:
            raise InvalidShapeError(f"{name}: contour {k} is an outer contour but has parent {p}")
    return Shape(
        contours=tuple(_oriented(c, h) for c, h in zip(valid, hole_flags)),
        holes=tuple(hole_flags),
        parents=tuple(int(p) if h else -1 for p, h in zip(parent_idx, hole_flags)),
    )
