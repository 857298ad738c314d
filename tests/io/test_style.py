"""Tests for shapemorph.io.style and shapemorph.io.frames: layers, paint precedence, orientation, checks."""

from __future__ import annotations

import numpy as np
import pytest

from shapemorph.errors import InvalidShapeError
from shapemorph.io.colour import as_rgba
from shapemorph.io.frames import scan_frames
from shapemorph.io.render import DEFAULT_FILL, RenderOptions
from shapemorph.io.style import Layer, Style, layer_contours, layer_style, plan, plan_layers
from shapemorph.shape import Paint, Shape, as_shape

RED, GREEN, BLUE = (1.0, 0.0, 0.0, 1.0), (0.0, 1.0, 0.0, 1.0), (0.0, 0.0, 1.0, 1.0)


def circle(n: int, r: float, cx: float = 0.0, *, clockwise: bool = False) -> np.ndarray:
    a = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    return np.c_[cx + r * np.cos(a), r * np.sin(-a if clockwise else a)]


def mixed(paints=None) -> Shape:
    """Outer 0 with hole 1, outer 2, open curve 3."""
    curve = np.array([[0.0, 3.0], [1.0, 3.5], [2.0, 3.0]])
    return as_shape([circle(16, 1.0), circle(16, 0.4, clockwise=True), circle(16, 1.0, 3.0), curve],
                    closed=[True, True, True, False], holes=[False, True, False, False], parents=[-1, 0, -1, -1],
                    paints=paints)


def test_layers_group_holes_with_their_part_and_keep_curves_apart():
    scan = scan_frames([mixed()], [0.0])
    layers = plan_layers(scan, RenderOptions())
    assert layers == (Layer((0, 1, 2), True, 0), Layer((3,), False, 3))


def test_parts_painted_differently_are_separate_layers_unless_an_option_overrides():
    paints = [Paint(fill=RED), Paint(), Paint(fill=GREEN), Paint(stroke=BLUE)]
    scan = scan_frames([mixed(paints)], [0.0])
    assert [layer.contours for layer in plan_layers(scan, RenderOptions())] == [(0, 1), (2,), (3,)]
    assert [layer.contours for layer in plan_layers(scan, RenderOptions(fill="black", stroke="none",
                                                                         stroke_width=1))] == [(0, 1, 2), (3,)]


def test_paint_changing_between_frames_splits_the_groups():
    a = mixed([Paint(fill=RED)] * 4)
    b = a.with_paints([Paint(fill=RED), Paint(fill=RED), Paint(fill=GREEN), Paint(fill=RED)])
    scan = scan_frames([a, b], [0.0, 1.0])
    assert scan.paint_class[0] == scan.paint_class[1] != scan.paint_class[2]
    assert [layer.contours for layer in plan_layers(scan, RenderOptions())][:2] == [(0, 1), (2,)]


def test_precedence_option_then_input_paint_then_default():
    shape = mixed([Paint(fill=RED, stroke=GREEN, stroke_width=0.5), Paint(), Paint(), Paint(fill=BLUE)])
    part, plain, curve = Layer((0, 1), True, 0), Layer((2,), True, 2), Layer((3,), False, 3)
    opts = RenderOptions(size=(100, 100))
    assert layer_style(part, shape, opts, 10.0) == (s := layer_style(part, shape, opts, 10.0))
    assert s.fill == RED and s.stroke == GREEN and s.stroke_width == 5.0  # input paint, width in shape units * scale
    s = layer_style(plain, shape, opts, 10.0)
    assert s.fill == pytest.approx(as_rgba(DEFAULT_FILL)) and s.stroke is None  # defaults: no outline
    s = layer_style(curve, shape, opts, 10.0)
    assert s.fill is None and s.stroke == BLUE  # an open curve: its stroke, else its fill colour
    assert s.stroke_width == opts.default_stroke_width
    forced = RenderOptions(size=(100, 100), fill="#000000", stroke="#ffffff", stroke_width=2)
    s = layer_style(part, shape, forced, 10.0)
    assert s.fill == (0.0, 0.0, 0.0, 1.0) and s.stroke == (1.0, 1.0, 1.0, 1.0) and s.stroke_width == 2.0
    s = layer_style(curve, shape, RenderOptions(fill="#000000"), 10.0)
    assert s.stroke == BLUE  # the curve's own colour beats the fill option
    s = layer_style(Layer((3,), False, 3), mixed(), RenderOptions(fill="#000000"), 10.0)
    assert s.stroke == (0.0, 0.0, 0.0, 1.0)  # no colour of its own: the fill option
    s = layer_style(part, shape, RenderOptions(stroke="none", fill="none"), 1.0)
    assert s.fill is None and s.stroke is None
    s = layer_style(part, shape, RenderOptions(stroke_width=0), 1.0)
    assert s.stroke is None  # width 0: no outline on closed parts ...
    assert layer_style(curve, shape, RenderOptions(stroke_width=0), 1.0).stroke_width > 0  # ... curves stay


def test_orientation_is_decided_once_per_contour_from_the_hole_flags():
    cw_outer = circle(16, 1.0, clockwise=True)
    ccw_hole = circle(16, 0.5)
    trusted = Shape((cw_outer, ccw_hole), (False, True), (-1, 0))
    scan = scan_frames([trusted, trusted], [0.0, 1.0])
    assert scan.reverse == (True, True)
    assert scan_frames([as_shape([cw_outer, ccw_hole], holes=[False, True])], [0.0]).reverse == (False, False)


def test_plan_frames_the_union_of_all_frames():
    drawing = plan([mixed(), mixed().with_contours([c * 2 for c in mixed().contours])], [0.0, 1.0],
                   RenderOptions(size=(100, 100), margin_rel=0.0))
    np.testing.assert_allclose(drawing.scan.lo, [-2.0, -2.0])
    np.testing.assert_allclose(drawing.scan.hi, [8.0, 7.0])
    assert drawing.view.scale == pytest.approx(10.0)


@pytest.mark.parametrize(
    "frames, ts, match",
    [
        ([], [], "no frames"),
        ([mixed()], [0.0, 1.0], "times"),
        ([mixed(), as_shape([circle(8, 1.0)])], [0.0, 1.0], "other contours"),
        ([Shape((np.zeros((2, 2)),), (False,), (-1,))], [0.0], "N >= 3"),
        ([Shape((np.full((4, 2), np.nan),), (False,), (-1,))], [0.0], "finite"),
        ([Shape((np.zeros((4, 3)),), (False,), (-1,))], [0.0], r"\(N, 2\)"),
        ([[circle(8, 1.0)]], [0.0], "expected a Shape"),
        ([mixed()], [float("nan")], "finite"),
    ],
)
def test_scan_rejects_inconsistent_input(frames, ts, match):
    with pytest.raises(InvalidShapeError, match=match):
        scan_frames(frames, ts)


# ---------------------------------------------------------------- contours shrunk to a point


def shrinking_frames() -> list[Shape]:
    """``mixed()`` whose hole (1) and curve (3) shrink to a point at the end, and whose part 2 grows from one."""
    start, end = mixed(), mixed()
    grown = [c.copy() for c in end.contours]
    start_contours = [c.copy() for c in start.contours]
    start_contours[2] = np.tile(start.contours[2].mean(axis=0), (16, 1))  # part 2: a point at t = 0
    grown[1] = np.tile([0.25, 0.0], (16, 1))  # the hole: a point at t = 1
    grown[3] = np.tile([1.0, 3.2], (3, 1))  # the curve: a point at t = 1
    mid = [0.5 * (a + b) for a, b in zip(start_contours, grown)]
    return [start.with_contours(start_contours), start.with_contours(mid), start.with_contours(grown)]


def test_contours_shrunk_to_a_point_are_found_and_left_out_of_single_frames():
    frames = shrinking_frames()
    drawing = plan(frames, [0.0, 0.5, 1.0], RenderOptions(size=(100, 100)))
    scan = drawing.scan
    assert scan.points == (False, True, True, True)  # a point in some frame
    assert scan.point_size == pytest.approx(1e-9 * 5.0)  # of the frames' extent (x from -1 to 4)
    assert [scan.is_point(c) for c in frames[2].contours] == [False, True, False, True]
    assert not scan.is_point(frames[2].contours[1] + [[1e-6, 0.0]] + np.eye(16, 2)[:, :1] * 1e-6)
    part, curve = drawing.layers[0], drawing.layers[-1]
    assert part.contours == (0, 1, 2) and part.cap == "butt"  # a closed outline's only "ends" are points
    assert curve.contours == (3,) and curve.cap == "round"
    assert [len(c) for c in layer_contours(part, frames[2], scan)] == [16, 16]  # the hole left out
    assert [len(c) for c in layer_contours(part, frames[0], scan)] == [16, 16]  # part 2 left out
    assert len(layer_contours(part, frames[2], scan, points=True)) == 3  # kept for animated paths
    assert layer_contours(curve, frames[2], scan) == []


def test_an_open_curve_that_shrinks_to_a_point_is_a_layer_of_its_own_not_drawn_there():
    curves = [np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 0.0]]) + [0.0, k] for k in range(3)]
    start = as_shape(curves, closed=[False] * 3)
    end = start.with_contours([curves[0], np.tile([1.0, 1.5], (3, 1)), curves[2]])
    drawing = plan([start, end], [0.0, 1.0], RenderOptions())
    assert [layer.contours for layer in drawing.layers] == [(0,), (1,), (2,)]  # painted alike, yet apart
    assert plan([start, start], [0.0, 1.0], RenderOptions()).layers == (Layer((0, 1, 2), False, 0),)
    shown = layer_style(drawing.layers[1], start, RenderOptions(), 10.0, drawing.scan)
    hidden = layer_style(drawing.layers[1], end, RenderOptions(), 10.0, drawing.scan)
    assert shown.stroke is not None and shown.stroke_width > 0
    assert hidden == Style(None, None, 0.0)
    assert layer_style(drawing.layers[1], end, RenderOptions(), 10.0).stroke is not None  # without the scan
