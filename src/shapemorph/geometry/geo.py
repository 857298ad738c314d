"""Shapes as geometry objects: the ``__geo_interface__`` mapping, and shapely's Polygon and MultiPolygon.

The functions work on a shape's parts (its contours with their hole, parent
and closed flags), so that :class:`~shapemorph.shape.Shape` builds on them
without this module knowing the class.

The mapping follows GeoJSON (RFC 7946) geometry objects: each outer contour
with its holes is a polygon (exterior counter-clockwise, holes clockwise, the
first point repeated at the end of every ring); a shape of one part is a
``"Polygon"``, of several a ``"MultiPolygon"``; open curves are
``"LineString"``/``"MultiLineString"``, and a shape holding both kinds is a
``"GeometryCollection"``.  Any object with a ``__geo_interface__`` (shapely,
GeoPandas rows, many GIS libraries) can be read back, so reading needs no
shapely; :func:`to_shapely` needs the ``shapely`` extra.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from shapemorph.errors import InvalidShapeError, import_optional

__all__ = ["geo_interface", "geo_parts", "to_shapely"]


def _ring(points: np.ndarray, hole: bool) -> list[list[float]]:
    """A closed ring, counter-clockwise for an exterior and clockwise for a hole (frames may have turned)."""
    x, y = points[:, 0], points[:, 1]
    ccw = float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y)) > 0
    if ccw == hole:
        points = points[::-1]
    return np.vstack([points, points[:1]]).tolist()


def geo_interface(
    contours: Sequence[np.ndarray], holes: Sequence[bool], parents: Sequence[int], closed: Sequence[bool]
) -> dict[str, Any]:
    """The GeoJSON-like geometry mapping of a shape's parts (see the module notes)."""
    polygons = [[_ring(contours[k], False)] + [_ring(contours[h], True) for h, p in enumerate(parents) if p == k]
                for k in range(len(contours)) if closed[k] and not holes[k]]
    lines = [contours[k].tolist() for k in range(len(contours)) if not closed[k]]
    parts = []
    if polygons:
        parts.append({"type": "Polygon", "coordinates": polygons[0]} if len(polygons) == 1
                     else {"type": "MultiPolygon", "coordinates": polygons})
    if lines:
        parts.append({"type": "LineString", "coordinates": lines[0]} if len(lines) == 1
                     else {"type": "MultiLineString", "coordinates": lines})
    if len(parts) == 1:
        return parts[0]
    return {"type": "GeometryCollection", "geometries": parts}


def _open_ring(coords: Any, what: str) -> np.ndarray:
    pts = np.asarray(coords, dtype=np.float64)
    if pts.ndim != 2 or pts.shape[1] < 2:
        raise InvalidShapeError(f"{what}: expected a list of (x, y) points")
    pts = pts[:, :2]  # a z coordinate is dropped
    if len(pts) > 1 and np.array_equal(pts[0], pts[-1]):
        pts = pts[:-1]
    return pts


def _collect(geometry: dict, contours: list, holes: list, parents: list, closed: list) -> None:
    kind = geometry.get("type")
    coords = geometry.get("coordinates")
    if kind == "Polygon":
        polygons = [coords]
    elif kind == "MultiPolygon":
        polygons = coords
    elif kind in ("LineString", "MultiLineString"):
        for line in [coords] if kind == "LineString" else coords:
            contours.append(_open_ring(line, kind))
            holes.append(False), parents.append(-1), closed.append(False)
        return
    elif kind == "GeometryCollection":
        for part in geometry.get("geometries", ()):
            _collect(part, contours, holes, parents, closed)
        return
    else:
        raise InvalidShapeError(f"geometry of type {kind!r}: expected a Polygon, MultiPolygon, LineString, "
                                "MultiLineString or GeometryCollection")
    for rings in polygons:
        if not rings or not len(rings[0]):
            continue  # an empty polygon
        outer = len(contours)
        for r, ring in enumerate(rings):
            contours.append(_open_ring(ring, kind))
            holes.append(r > 0), parents.append(outer if r > 0 else -1), closed.append(True)


def geo_parts(geometry: Any, *, name: str = "geometry") -> dict[str, list]:
    """The parts of a shapely geometry, or of anything with ``__geo_interface__``, for :func:`~shapemorph.shape.as_shape`.

    Parameters
    ----------
    geometry : object or dict
        A shapely ``Polygon``/``MultiPolygon`` (holes kept), ``LineString``,
        ``MultiLineString``, ``GeometryCollection``, another object with
        ``__geo_interface__``, or such a mapping itself.
    name : str, optional
        The shape's name in messages.

    Returns
    -------
    dict
        ``contours`` (the closing point of each ring dropped), ``closed``,
        ``holes`` and ``parents``, one per ring or line.

    Raises
    ------
    InvalidShapeError
        On an empty geometry or an unsupported type.
    """
    mapping = geometry.__geo_interface__ if hasattr(geometry, "__geo_interface__") else geometry
    if not isinstance(mapping, dict):
        raise InvalidShapeError(f"{name}: expected a geometry with __geo_interface__, got {type(geometry).__name__}")
    parts: dict[str, list] = {"contours": [], "holes": [], "parents": [], "closed": []}
    _collect(mapping, parts["contours"], parts["holes"], parts["parents"], parts["closed"])
    if not parts["contours"]:
        raise InvalidShapeError(f"{name}: the geometry is empty")
    return parts


def to_shapely(mapping: dict[str, Any]) -> Any:
    """A :func:`geo_interface` mapping as a shapely geometry: ``Polygon``, ``MultiPolygon``, lines, or a collection.

    Raises
    ------
    MissingDependencyError
        If shapely is not installed (extra ``shapely``).
    """
    return import_optional("shapely.geometry", "shapely", "shapely", "Converting shapes to shapely").shape(mapping)
