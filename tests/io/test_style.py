"""Tests for shapemorph.io.style and shapemorph.io.frames: layers, paint precedence, orientation, checks."""

from __future__ import annotations

import numpy as np
import pytest

from shapemorph.errors import InvalidShapeError
from shapemorph.io.colour import as_rgba
from shapemorph.io.frames import scan_frames
from shapemorph.io.render import DEFAULT_FILL, RenderOptions
from shapemorph.io.style import Layer, layer_style, plan, plan_layers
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
