"""Tests for shapemorph.correspond.pins: snapping, vertex insertion, and pins that contradict each other."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import shapemorph
from shapemorph.correspond.pins import SNAP_REL, Pin, merge_contour_pairs, place_pins
from shapemorph.errors import InvalidShapeError, ShapemorphWarning

SQUARE = np.array([[0, 0], [4, 0], [4, 4], [0, 4]], float)


def ring(n, r, centre=(0.0, 0.0), clockwise=False):
    a = np.linspace(0, 2 * np.pi, n, endpoint=False)
    p = r * np.c_[np.cos(a), np.sin(a)] + centre
    return p[::-1] if clockwise else p


def test_a_pin_on_an_edge_becomes_a_vertex_there_and_keeps_every_input_vertex():
    src, tgt = shapemorph.as_shape(SQUARE), shapemorph.as_shape(2 * SQUARE)
    placed = place_pins(src, tgt, [((1.0, -0.5), (8.0, 3.0))])
    (pin,) = placed.pins
    assert pin.source == (1.0, 0.0) and pin.target == (8.0, 3.0)  # nearest outline points
    assert pin.given_source == (1.0, -0.5)
    i, j = placed.vertices[0]
    assert tuple(placed.source.contours[0][i]) == pin.source and tuple(placed.target.contours[0][j]) == pin.target
    assert placed.source.contours[0].shape[0] == 5 and placed.source.input_index[0][i] == -1
    assert all(tuple(v) in {tuple(p) for p in placed.source.contours[0]} for v in SQUARE)
    assert src.contours[0].shape[0] == 4  # the input is not changed


def test_a_pin_at_a_vertex_uses_it_and_a_near_one_snaps_to_it():
    src, tgt = shapemorph.as_shape(SQUARE), shapemorph.as_shape(SQUARE)
    tiny = 0.1 * SNAP_REL * src.diagonal
    placed = place_pins(src, tgt, [((4.0 + tiny, 4.0), (0.0, 0.0))])
    assert placed.source.contours[0].shape[0] == 4 and placed.pins[0].source == (4.0, 4.0)


def test_several_pins_on_one_edge_are_inserted_in_order():
    src = shapemorph.as_shape(SQUARE)
    placed = place_pins(src, shapemorph.as_shape(SQUARE), [((3, 0), (0, 1)), ((1, 0), (0, 3))])
    c = placed.source.contours[0]
    assert c.shape[0] == 6 and [tuple(p) for p in c[:4]] == [(0, 0), (1, 0), (3, 0), (4, 0)]
    assert [tuple(c[i]) for i, _ in placed.vertices] == [(3.0, 0.0), (1.0, 0.0)]


def test_two_pins_on_one_point_are_refused_by_name():
    s = shapemorph.as_shape(SQUARE)
    with pytest.raises(InvalidShapeError, match="pin 1 and pin 2 fall on one point of the source"):
        place_pins(s, s, [((1, 0), (0, 1)), ((1, 0), (0, 3))])


def test_pins_in_different_orders_are_refused_by_name():
    s = shapemorph.as_shape(SQUARE)
    # Counter-clockwise on the source, clockwise on the target.
    pins = [((1, 0), (1, 0)), ((4, 1), (0, 1)), ((3, 4), (3, 4))]
    with pytest.raises(InvalidShapeError, match="pin 1, pin 2 and pin 3 run in different orders"):
        place_pins(s, s, pins)
    place_pins(s, s, [pins[0], ((4, 1), (4, 1)), pins[2]])  # the same order: fine


def test_open_curves_keep_their_ends_and_their_order():
    line = shapemorph.as_shape(np.c_[np.linspace(0, 1, 11), np.zeros(11)], closed=False)
    with pytest.raises(InvalidShapeError, match="the ends of open curves correspond"):
        place_pins(line, line, [((0, 0), (1, 0))])
    with pytest.raises(InvalidShapeError, match="pin 1 and pin 2 cross"):
        place_pins(line, line, [((0.2, 0), (0.7, 0)), ((0.6, 0), (0.3, 0))])


def test_pins_pair_contours_and_pinned_holes_pair_their_outers():
    src = shapemorph.as_shape([ring(40, 4), ring(20, 1, (-2, 0), True), ring(20, 1, (2, 0), True)])
    tgt = shapemorph.as_shape([ring(40, 4), ring(20, 1, (-2, 0), True), ring(20, 1, (2, 0), True)])
    placed = place_pins(src, tgt, [((-1, 0), (3, 0))])  # left hole onto the right one
    assert placed.contour_pairs == ((0, 0), (1, 2))
    assert merge_contour_pairs(None, placed) == [(0, 0), (1, 2)]
    with pytest.raises(InvalidShapeError, match="contour_pairs pairs otherwise"):
        merge_contour_pairs([(1, 1)], placed)
    with pytest.raises(InvalidShapeError, match="pin 1 and pin 2 tie source contour 1 to two target contours"):
        place_pins(src, tgt, [((-1, 0), (3, 0)), ((-3, 0), (-1, 0))])
    with pytest.raises(InvalidShapeError, match="ties a hole .* to a outer contour|ties a hole"):
        place_pins(src, tgt, [((-1, 0), (4, 0))])


def test_named_pins_pair_by_name_and_the_unpaired_are_reported():
    src = shapemorph.as_shape(SQUARE, pin_points={"pin-a": (1, 0), "pin-b": (4, 2)}, name="a.svg")
    tgt = shapemorph.as_shape(SQUARE, pin_points={"pin-a": (0, 1)}, name="b.svg")
    with pytest.warns(ShapemorphWarning, match="'pin-b' has no pin of that id in b.svg"):
        placed = place_pins(src, tgt)
    assert [(p.name, p.source, p.target) for p in placed.pins] == [("pin-a", (1.0, 0.0), (0.0, 1.0))]
    # A Pin given by name replaces the named one (a re-run from JSON output).
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        again = place_pins(src, tgt, [Pin("pin-a", (3.0, 0.0), (0.0, 3.0), (3.0, 0.0), (0.0, 3.0), 0, 0)])
    assert [(p.name, p.source) for p in again.pins] == [("pin-a", (3.0, 0.0))]


def test_a_far_pin_snaps_with_a_warning_and_malformed_pins_are_refused():
    s = shapemorph.as_shape(SQUARE)
    with pytest.warns(ShapemorphWarning, match="pin 1: .* from the source outline"):
        place_pins(s, s, [((2, 2), (0, 1))])
    for bad in ([(1, 0)], [((1, 0), (0, np.nan))], ["ab"]):
        with pytest.raises(InvalidShapeError, match="pin 1 is not a pair of finite points"):
            place_pins(s, s, bad)
