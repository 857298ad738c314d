"""The shape value object: contours with their nesting, open curves and paint.

A :class:`Shape` is what a letter, an icon, a drawing or a silhouette is
made of: outer contours (counter-clockwise), holes (clockwise, each inside
the outer contour that encloses it) and open curves (strokes, in the order
they were drawn).  Every reader returns one, :func:`as_shape` builds one
from arrays, and a morph's frames come back as shapes too.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike

from shapemorph.errors import InvalidShapeError
from shapemorph.geometry.contour import Contour, as_contour, orientations, signed_area

__all__ = ["FILL_RULES", "Paint", "Shape", "as_shape"]

FILL_RULES = ("evenodd", "nonzero")

RGBA = tuple[float, float, float, float]


@dataclass(frozen=True)
class Paint:
    """How a contour is drawn, as read from its file (``None``: not given there).

    Attributes
    ----------
    fill, stroke : (r, g, b, a) tuple of float in [0, 1], or None
    stroke_width : float or None
        In the shape's own units.
    """

    fill: RGBA | None = None
    stroke: RGBA | None = None
    stroke_width: float | None = None

    @property
    def given(self) -> bool:
        """Whether anything is set."""
        return self.fill is not None or self.stroke is not None or self.stroke_width is not None


@dataclass(frozen=True, eq=False)
class Shape:
    """Contours with their nesting; immutable.

    Build it with :func:`as_shape`, which validates; the constructor trusts
    its input.

    Attributes
    ----------
    contours : tuple of (N_c, 2) ndarray
        Read-only C-contiguous float64 ``(x, y)``, y up, first point not
        repeated; outer contours counter-clockwise, holes clockwise, open
        curves as drawn.
    holes : tuple of bool
        Whether each contour is a hole.
    parents : tuple of int
        For a hole, the index of the outer contour enclosing it; -1 otherwise.
    closed : tuple of bool
        Whether each contour is closed (holes always are).
    input_index : tuple of (N_c,) ndarray of int
        For each vertex, its index in the caller's own point list of that
        contour (duplicates dropped, reversal undone).
    paints : tuple of Paint
        Paint of each contour, from its file.
    name : str
        What the shape is called in messages (a file name, ``"source"``...).
    pin_points : tuple of (str, (float, float))
        Named points read with the shape (SVG ``<circle id="pin-...">``):
        :func:`~shapemorph.morph.morph` pins each to the point of the same
        name of the other shape.  Not part of the outline.
    """

    contours: tuple[np.ndarray, ...]
    holes: tuple[bool, ...]
    parents: tuple[int, ...]
    closed: tuple[bool, ...] = ()
    input_index: tuple[np.ndarray, ...] = ()
    paints: tuple[Paint, ...] = ()
    name: str = "shape"
    pin_points: tuple[tuple[str, tuple[float, float]], ...] = ()

    def __post_init__(self) -> None:
        n = len(self.contours)
        if not self.closed:
            object.__setattr__(self, "closed", (True,) * n)
        if not self.input_index:
            object.__setattr__(self, "input_index", tuple(_read_only(np.arange(len(c))) for c in self.contours))
        if not self.paints:
            object.__setattr__(self, "paints", (Paint(),) * n)
        if not (len(self.holes) == len(self.parents) == len(self.closed) == len(self.paints) == n):
            raise InvalidShapeError(f"{self.name}: one hole flag, parent, closed flag and paint per contour")

    @property
    def n_contours(self) -> int:
        """Number of contours."""
        return len(self.contours)

    @property
    def n_vertices(self) -> int:
        """Vertices of all contours."""
        return sum(len(c) for c in self.contours)

    @property
    def outers(self) -> tuple[int, ...]:
        """Indices of the closed outer contours."""
        return tuple(k for k, (h, c) in enumerate(zip(self.holes, self.closed)) if c and not h)

    @property
    def open_curves(self) -> tuple[int, ...]:
        """Indices of the open curves."""
        return tuple(k for k, c in enumerate(self.closed) if not c)

    def holes_of(self, outer: int) -> tuple[int, ...]:
        """Indices of the holes of outer contour ``outer``."""
        return tuple(k for k, p in enumerate(self.parents) if p == outer)

    def contour(self, k: int) -> Contour:
        """Contour ``k`` as a :class:`~shapemorph.geometry.contour.Contour` (trusted, no copy)."""
        return Contour(self.contours[k], self.closed[k], self.input_index[k])

    @cached_property
    def areas(self) -> np.ndarray:
        """Unsigned area of each contour, ``(n_contours,)`` (0 for open curves; read-only)."""
        out = np.array([abs(signed_area(c)) if closed else 0.0 for c, closed in zip(self.contours, self.closed)])
        out.setflags(write=False)
        return out

    @property
    def bounds(self) -> np.ndarray:
        """``[[xmin, ymin], [xmax, ymax]]`` of all contours."""
        pts = np.vstack(self.contours)
        return np.array([[pts[:, 0].min(), pts[:, 1].min()], [pts[:, 0].max(), pts[:, 1].max()]])

    @property
    def diagonal(self) -> float:
        """Length of the bounding-box diagonal of the whole shape."""
        lo, hi = self.bounds
        return float(np.hypot(*(hi - lo)))

    def main_contour(self) -> int:
        """The contour that stands for the shape when only one is used.

        The outer contour of the largest part (an outer contour minus its
        holes); with no closed contour, the open curve of the largest
        bounding box.
        """
        net = np.array(self.areas, dtype=np.float64)
        for k, (h, p) in enumerate(zip(self.holes, self.parents)):
            if h:
                net[p] -= net[k]
        outers = self.outers
        if outers:
            return max(outers, key=lambda k: (net[k], -k))
        extent = [float(np.hypot(*np.ptp(c, axis=0))) for c in self.contours]
        return max(range(self.n_contours), key=lambda k: (extent[k], -k))

    def with_contours(self, contours: Sequence[np.ndarray]) -> "Shape":
        """The same shape with moved vertices (same counts, flags and numbering; trusted)."""
        return replace(self, contours=tuple(_read_only(np.ascontiguousarray(c, dtype=np.float64)) for c in contours))

    def with_paints(self, paints: Sequence[Paint]) -> "Shape":
        """The same shape with other paints, one per contour."""
        return replace(self, paints=tuple(paints))

    @property
    def __geo_interface__(self) -> dict:
        """The shape as a GeoJSON-like geometry (Polygon, MultiPolygon, lines; :mod:`shapemorph.io.geo`)."""
        from shapemorph.io.geo import geo_interface

        return geo_interface(self)

    @classmethod
    def from_shapely(cls, geometry, *, name: str = "geometry") -> "Shape":
        """A shape from a shapely Polygon or MultiPolygon (holes kept), or any ``__geo_interface__`` object."""
        from shapemorph.io.geo import from_geo

        return from_geo(geometry, name=name)

    def to_shapely(self):  # noqa: ANN201 - a shapely geometry, imported lazily
        """The shape as a shapely ``Polygon``/``MultiPolygon`` (holes kept); needs the ``shapely`` extra."""
        from shapemorph.io.geo import to_shapely

        return to_shapely(self)

    def _repr_svg_(self) -> str:
        """An SVG picture of the shape (Jupyter shows it): filled parts, stroked open curves, own paints."""
        from shapemorph.io.render import RenderOptions
        from shapemorph.io.svg_writer import filmstrip_svg

        return filmstrip_svg([self], [0.0], RenderOptions(size=(240, 240), background="transparent"))

    def __repr__(self) -> str:
        n_h, n_o = sum(self.holes), len(self.open_curves)
        return f"Shape(outer={self.n_contours - n_h - n_o}, holes={n_h}, open={n_o})"


def _read_only(a: np.ndarray) -> np.ndarray:
    a.setflags(write=False)
    return a


def _oriented(contour: Contour, hole: bool, sign: float) -> tuple[np.ndarray, np.ndarray]:
    pts, idx = contour.points, contour.input_index
    if contour.closed and (sign > 0) == hole:
        pts, idx = pts[::-1], idx[::-1]
    return _read_only(np.ascontiguousarray(pts, dtype=np.float64).copy()), _read_only(np.ascontiguousarray(idx))


def _items(contours) -> list:
    if isinstance(contours, Contour):
        return [contours]
    if isinstance(contours, np.ndarray) and contours.ndim == 2:
        return [contours]
    items = list(contours)
    if items and all(np.ndim(c) == 1 for c in items) and not any(isinstance(c, Contour) for c in items):
        return [items]  # one contour given as a list of points
    return items


def as_shape(
    contours: "Shape | Contour | ArrayLike | Sequence[ArrayLike]",
    *,
    closed: bool | Sequence[bool] = True,
    holes: Sequence[bool] | None = None,
    parents: Sequence[int] | None = None,
    paints: Sequence[Paint] | None = None,
    fill_rule: str = "evenodd",
    name: str = "shape",
    pin_points: "Mapping[str, ArrayLike] | None" = None,
) -> Shape:
    """Validate contours into a :class:`Shape`.

    Parameters
    ----------
    contours : Shape, Contour, (N, 2) array_like or sequence of them
        A :class:`Shape` is returned as it is.  One ``(N, 2)`` array is a
        shape of one contour.
    closed : bool or sequence of bool, optional
        Whether the contours are closed: one flag for all or one per contour.
        Ignored for :class:`~shapemorph.geometry.contour.Contour` items.
    holes : sequence of bool, optional
        Which contours are holes; by default found from ``fill_rule`` and
        containment (:func:`~shapemorph.geometry.nesting.classify_contours`).
    parents : sequence of int, optional
        The outer contour of each hole (-1 otherwise); by default the smallest
        outer contour enclosing it.  Only with ``holes``.
    paints : sequence of Paint, optional
        One per contour.
    fill_rule : {"evenodd", "nonzero"}, optional
        How holes are found when ``holes`` is not given.
    name : str, optional
        Used in error messages.
    pin_points : mapping of str to (x, y), optional
        Named pin points (see :attr:`Shape.pin_points`).

    Returns
    -------
    Shape

    Raises
    ------
    InvalidShapeError
        If a contour is not valid (see
        :func:`~shapemorph.geometry.contour.as_contour`), there is no contour,
        a hole is open or has no enclosing outer contour, or the flags do not
        match the contours.
    ValueError
        If ``fill_rule`` is not one of :data:`FILL_RULES`.
    """
    from shapemorph.geometry.nesting import assign_parents, classify_contours

    if isinstance(contours, Shape):
        return contours if pin_points is None else replace(contours, pin_points=_pin_points(pin_points, name))
    if fill_rule not in FILL_RULES:
        raise ValueError(f"fill_rule must be one of {', '.join(FILL_RULES)}; got {fill_rule!r}")
    items = _items(contours)
    if not items:
        raise InvalidShapeError(f"{name}: holds no contour")
    flags = [bool(closed)] * len(items) if isinstance(closed, (bool, np.bool_)) else [bool(c) for c in closed]
    if len(flags) != len(items):
        raise InvalidShapeError(f"{name}: {len(flags)} closed flags for {len(items)} contours")
    valid = [
        c if isinstance(c, Contour) else as_contour(c, closed=f, orient=False, name=f"{name}: contour {k}")
        for k, (c, f) in enumerate(zip(items, flags))
    ]
    flags = [c.closed for c in valid]
    ring = [k for k, f in enumerate(flags) if f]
    if parents is not None and holes is None:
        raise InvalidShapeError(f"{name}: parents given without hole flags")
    hole_flags, parent_idx = [False] * len(valid), [-1] * len(valid)
    if holes is None:
        if len(ring) > 1:
            _, h, p = classify_contours([valid[k].points for k in ring], fill_rule)
            for k, hk, pk in zip(ring, h, p):
                hole_flags[k], parent_idx[k] = bool(hk), (ring[pk] if hk else -1)
    else:
        hole_flags = [bool(h) for h in holes]
        if len(hole_flags) != len(valid):
            raise InvalidShapeError(f"{name}: {len(hole_flags)} hole flags for {len(valid)} contours")
        if any(h and not f for h, f in zip(hole_flags, flags)):
            raise InvalidShapeError(f"{name}: an open curve cannot be a hole")
        if parents is None:
            found = assign_parents([valid[k].points for k in ring], [hole_flags[k] for k in ring])
            for k, p in zip(ring, found):
                parent_idx[k] = ring[p] if p >= 0 else -1
        else:
            parent_idx = [int(p) for p in parents]
            if len(parent_idx) != len(valid):
                raise InvalidShapeError(f"{name}: {len(parent_idx)} parents for {len(valid)} contours")
    for k, (h, p) in enumerate(zip(hole_flags, parent_idx)):
        if h and not (0 <= p < len(valid) and not hole_flags[p] and flags[p]):
            raise InvalidShapeError(f"{name}: contour {k} is a hole but no outer contour encloses it")
        if not h and p != -1:
            raise InvalidShapeError(f"{name}: contour {k} is not a hole but has parent {p}")
    paint_list = tuple(paints) if paints is not None else (Paint(),) * len(valid)
    if len(paint_list) != len(valid):
        raise InvalidShapeError(f"{name}: {len(paint_list)} paints for {len(valid)} contours")
    signs = dict(zip(ring, orientations([valid[k].points for k in ring])))
    oriented = [_oriented(c, h, signs.get(k, 0.0)) for k, (c, h) in enumerate(zip(valid, hole_flags))]
    return Shape(
        contours=tuple(p for p, _ in oriented),
        holes=tuple(hole_flags),
        parents=tuple(int(p) if h else -1 for p, h in zip(parent_idx, hole_flags)),
        closed=tuple(flags),
        input_index=tuple(i for _, i in oriented),
        paints=paint_list,
        name=name,
        pin_points=_pin_points(pin_points or {}, name),
    )


def _pin_points(points: "Mapping[str, ArrayLike]", name: str) -> tuple[tuple[str, tuple[float, float]], ...]:
    out = []
    for key, p in dict(points).items():
        xy = np.asarray(p, dtype=np.float64)
        if xy.shape != (2,) or not np.isfinite(xy).all():
            raise InvalidShapeError(f"{name}: pin point {key!r} is not a finite (x, y) point")
        out.append((str(key), (float(xy[0]), float(xy[1]))))
    return tuple(out)
