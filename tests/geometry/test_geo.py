"""Tests for shapemorph.geometry.geo: __geo_interface__, Shape.from_shapely and Shape.to_shapely."""

from __future__ import annotations

import sys

import numpy as np
import pytest

import shapemorph
from shapemorph.errors import InvalidShapeError, MissingDependencyError
from shapemorph.shape import Shape, as_shape

shapely = pytest.importorskip("shapely")
from shapely.geometry import LineString, MultiPolygon, Polygon  # noqa: E402


def circle(n: int, r: float, cx: float = 0.0, cy: float = 0.0, *, clockwise: bool = False) -> np.ndarray:
    a = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    return np.c_[cx + r * np.cos(a), cy + r * np.sin(-a if clockwise else a)]


def ring_and_disc() -> Shape:
    return as_shape([circle(32, 1.0), circle(16, 0.4, clockwise=True), circle(24, 0.5, 3.0)],
                    holes=[False, True, False], parents=[-1, 0, -1])


def test_geo_interface_is_geojson():
    geo = ring_and_disc().__geo_interface__
    assert geo["type"] == "MultiPolygon" and len(geo["coordinates"]) == 2
    (outer, hole), (disc,) = geo["coordinates"]
    assert len(outer) == 33 and outer[0] == outer[-1]  # closed rings, first point repeated
    assert len(hole) == 17 and len(disc) == 25
    area = lambda ring: 0.5 * sum(x0 * y1 - x1 * y0 for (x0, y0), (x1, y1) in zip(ring[:-1], ring[1:]))  # noqa: E731
    assert area(outer) > 0 and area(hole) < 0  # RFC 7946: exteriors counter-clockwise, holes clockwise
    single = as_shape(circle(8, 1.0)).__geo_interface__
    assert single["type"] == "Polygon" and len(single["coordinates"]) == 1
    line = as_shape(np.c_[np.arange(5.0), np.zeros(5)], closed=False).__geo_interface__
    assert line == {"type": "LineString", "coordinates": np.c_[np.arange(5.0), np.zeros(5)].tolist()}
    both = as_shape([circle(8, 1.0), np.c_[np.arange(3.0), np.full(3, 5.0)]], closed=[True, False])
    kinds = [g["type"] for g in both.__geo_interface__["geometries"]]
    assert both.__geo_interface__["type"] == "GeometryCollection" and kinds == ["Polygon", "LineString"]


def test_to_shapely_keeps_parts_holes_and_area():
    shape = ring_and_disc()
    geom = shape.to_shapely()
    assert isinstance(geom, MultiPolygon) and geom.is_valid
    expected = sum(abs(a) * (-1 if h else 1) for a, h in zip(shape.areas, shape.holes))
    assert geom.area == pytest.approx(expected, rel=1e-12)
    assert [len(p.interiors) for p in geom.geoms] == [1, 0]
    assert isinstance(as_shape(circle(8, 1.0)).to_shapely(), Polygon)
    assert shapely.geometry.shape(shape).equals(geom)  # shapely reads __geo_interface__ itself


def test_from_shapely_round_trip_and_orientation():
    outer = circle(40, 2.0, clockwise=True)  # given clockwise: turned
    hole = circle(20, 0.5)  # given counter-clockwise: turned
    poly = Polygon(outer, [hole])
    shape = Shape.from_shapely(poly)
    assert shape.holes == (False, True) and shape.parents == (-1, 0) and shape.closed == (True, True)
    assert [len(c) for c in shape.contours] == [40, 20]  # closing point dropped
    np.testing.assert_allclose(sorted(map(tuple, shape.contours[0])), sorted(map(tuple, outer)))
    assert shape.to_shapely().equals(poly)
    multi = MultiPolygon([poly, Polygon(circle(12, 0.3, 5.0))])
    shape = Shape.from_shapely(multi)
    assert shape.holes == (False, True, False) and shape.parents == (-1, 0, -1)
    assert shape.to_shapely().equals(multi)
    curve = Shape.from_shapely(LineString([(0, 0), (1, 1), (2, 0)]))
    assert curve.closed == (False,) and curve.contours[0].tolist() == [[0, 0], [1, 1], [2, 0]]
    assert Shape.from_shapely({"type": "Polygon", "coordinates": [[[0, 0], [1, 0], [0, 1], [0, 0]]]}).n_vertices == 3


def test_from_shapely_refuses_what_is_not_an_area_or_a_line():
    with pytest.raises(InvalidShapeError, match="empty"):
        Shape.from_shapely(Polygon())
    with pytest.raises(InvalidShapeError, match="Point"):
        Shape.from_shapely(shapely.geometry.Point(0, 0))
    with pytest.raises(InvalidShapeError, match="__geo_interface__"):
        Shape.from_shapely(42)


def test_morph_frames_are_geometries_and_shapely_shapes_morph():
    m = shapemorph.morph(Shape.from_shapely(Polygon(circle(48, 1.0), [circle(24, 0.3)])),
                         Shape.from_shapely(Polygon([(-1, -1), (1, -1), (1, 1), (-1, 1)], [circle(24, 0.5)])))
    frames = m.shapes(np.linspace(0.0, 1.0, 5))
    areas = [shapely.geometry.shape(f).area for f in frames]
    assert areas[0] == pytest.approx(np.pi * (1 - 0.09), rel=0.01) and areas[-1] == pytest.approx(4 - np.pi * 0.25, rel=0.01)
    assert all(f.to_shapely().is_valid for f in frames)


def test_to_shapely_without_shapely_names_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "shapely", None)
    monkeypatch.setitem(sys.modules, "shapely.geometry", None)
    with pytest.raises(MissingDependencyError) as err:
        ring_and_disc().to_shapely()
    assert err.value.extra == "shapely"
    assert ring_and_disc().__geo_interface__["type"] == "MultiPolygon"  # the mapping needs no shapely
