"""Tests for shapemorph.io.render (options, frame times), shapemorph.io.colour and shapemorph.io.view."""

from __future__ import annotations

import dataclasses
import sys

import numpy as np
import pytest

from shapemorph.errors import InvalidShapeError
from shapemorph.io.colour import as_rgba, css_colour, parse_colour
from shapemorph.io.render import RenderOptions, frame_time_at, frame_times
from shapemorph.io.view import view_transform
from shapemorph.shape import Shape


def circle(n: int, r: float, cx: float = 0.0, cy: float = 0.0, *, clockwise: bool = False) -> np.ndarray:
    a = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    if clockwise:
        a = -a
    return np.c_[cx + r * np.cos(a), cy + r * np.sin(a)]


def frames_of(*frames) -> list[Shape]:
    """Trusted shapes of outer contours, one per frame (the framing only reads their bounds)."""
    return [Shape(tuple(f), (False,) * len(f), (-1,) * len(f)) for f in frames]


# ---------------------------------------------------------------- frame_times


@pytest.mark.parametrize("n", [2, 3, 10, 121])
def test_frame_times_forward_linear(n):
    t = frame_times(n)
    assert t.shape == (n,)
    assert t[0] == 0.0 and t[-1] == 1.0
    np.testing.assert_allclose(np.diff(t), 1.0 / (n - 1))


def test_frame_times_single_frame():
    np.testing.assert_array_equal(frame_times(1), [0.0])
    np.testing.assert_array_equal(frame_times(1, loop="pingpong"), [0.0])


def test_frame_times_ease_in_out():
    t = frame_times(101, easing="ease-in-out")
    assert t[0] == 0.0 and t[-1] == 1.0
    assert (np.diff(t) > 0).all()
    np.testing.assert_allclose(t + t[::-1], 1.0, atol=1e-15)  # symmetric about the middle
    assert t[50] == pytest.approx(0.5)
    lin = frame_times(101)
    assert t[1] < 0.1 * lin[1]  # slow start


@pytest.mark.parametrize("n", [3, 5, 11, 121])
def test_frame_times_pingpong_odd(n):
    t = frame_times(n, loop="pingpong")
    assert t.shape == (n,)
    assert t[0] == 0.0 and t[-1] == 0.0
    assert np.count_nonzero(t == 1.0) == 1
    np.testing.assert_allclose(t, t[::-1], atol=1e-15)


@pytest.mark.parametrize("n", [2, 4, 10, 120])
def test_frame_times_pingpong_even_is_a_seamless_cycle(n):
    t = frame_times(n, loop="pingpong")
    assert t.shape == (n,)
    assert t[0] == 0.0
    assert np.count_nonzero(t == 1.0) == 1
    if n > 2:
        assert t[-1] > 0.0  # t = 0 is not shown twice when the animation loops
        steps = np.abs(np.diff(np.r_[t, t[0]]))
        np.testing.assert_allclose(steps, steps[0])


@pytest.mark.parametrize(
    "kwargs",
    [{"n_frames": 0}, {"n_frames": 2.5}, {"n_frames": 5, "easing": "bounce"}, {"n_frames": 5, "loop": "reverse"}],
)
def test_frame_times_rejects_bad_arguments(kwargs):
    with pytest.raises(InvalidShapeError):
        frame_times(**kwargs)


# ---------------------------------------------------------------- options and colours


@pytest.mark.parametrize(
    "kwargs",
    [
        {"size": (0, 10)},
        {"size": (10,)},
        {"size": (10.5, 10)},
        {"fps": 0},
        {"fps": float("nan")},
        {"stroke_width": -1},
        {"margin_rel": 0.5},
        {"fill": "not-a-colour"},
        {"fill": "transparent"},
        {"stroke": "#12"},
        {"background": "#ggg"},
    ],
)
def test_render_options_reject_bad_values(kwargs):
    with pytest.raises(InvalidShapeError):
        RenderOptions(**kwargs)


def test_render_options_frozen_and_defaults():
    opts = RenderOptions()
    assert opts.size == (512, 512) and opts.fps == 25.0 and opts.margin_rel == 0.05
    with pytest.raises(dataclasses.FrozenInstanceError):
        opts.fps = 10  # type: ignore[misc]
    assert opts.fill is None and opts.stroke is None and opts.stroke_width is None  # the inputs' paints
    assert RenderOptions(background="Transparent").transparent
    assert RenderOptions(size=[30.0, 20]).size == (30, 20)
    assert RenderOptions(fill="none", stroke="None").fill == "none"
    assert RenderOptions(size=(512, 300)).default_stroke_width == pytest.approx(0.008 * 300)
    assert RenderOptions(size=(40, 40)).default_stroke_width == 1.0


def test_parse_colour():
    assert parse_colour("#fff") == (255, 255, 255, 255)
    assert parse_colour("#1f77b4") == (0x1F, 0x77, 0xB4, 255)
    assert parse_colour("#00000080") == (0, 0, 0, 128)
    assert parse_colour("red") == (255, 0, 0, 255)
    assert parse_colour("transparent", allow_transparent=True) == (0, 0, 0, 0)


def test_every_css_colour_without_pillow_and_one_parser(monkeypatch):
    monkeypatch.setitem(sys.modules, "PIL", None)
    assert parse_colour("rebeccapurple") == (102, 51, 153, 255)  # every CSS name, no Pillow needed
    assert parse_colour("Red") == (255, 0, 0, 255) and parse_colour("white") == (255, 255, 255, 255)
    assert parse_colour("rgb(255, 128, 0)") == (255, 128, 0, 255)
    assert parse_colour("hsla(120, 100%, 50%, 0.5)") == (0, 255, 0, 128)
    from shapemorph.io.svg_color import parse_color

    for text in ("#1f77b480", "tomato", "rgb(10% 20% 30%)"):  # the options read colours as SVG input does
        assert as_rgba(text) == parse_color(text)
    for bad in ("nope", "url(#g)", "currentColor", "#12345"):
        with pytest.raises(InvalidShapeError, match="is not a colour"):
            parse_colour(bad, name="fill")
        with pytest.raises(InvalidShapeError):
            RenderOptions(fill=bad)


def test_rgba_floats_and_css_round_trip():
    assert as_rgba("#ff000080") == pytest.approx((1.0, 0.0, 0.0, 128 / 255))
    assert css_colour(as_rgba("#1f77b4")) == "#1f77b4"
    assert css_colour((2.0, -1.0, 0.5, 1.0)) == "#ff0080"  # clipped


# ---------------------------------------------------------------- fractional frame positions


@pytest.mark.parametrize("n", [1, 2, 3, 4, 9, 10])
@pytest.mark.parametrize("easing", ["linear", "ease-in-out"])
@pytest.mark.parametrize("loop", ["forward", "pingpong"])
def test_frame_time_at_integer_positions_are_the_frames(n, easing, loop):
    np.testing.assert_allclose(frame_time_at(np.arange(n), n, easing, loop), frame_times(n, easing, loop), atol=1e-15)


def test_frame_time_at_runs_linearly_between_frames():
    f = np.linspace(0.0, 8.0, 33)
    t = frame_time_at(f, 9)
    np.testing.assert_allclose(t, f / 8.0)
    back = frame_time_at(np.array([4.0, 4.5, 5.0, 8.0]), 9, loop="pingpong")
    np.testing.assert_allclose(back, [1.0, 0.875, 0.75, 0.0])


# ---------------------------------------------------------------- framing


def test_view_transform_union_of_all_frames_fits_with_margin():
    frames = frames_of([circle(64, 1.0)], [circle(64, 3.0, cx=10.0, cy=-2.0)])
    opts = RenderOptions(size=(400, 200), margin_rel=0.1)
    view = view_transform(frames, opts)
    uv = np.concatenate([view.apply(c) for f in frames for c in f.contours])
    lo, hi = uv.min(0), uv.max(0)
    assert lo[0] >= 40 - 1e-9 and hi[0] <= 360 + 1e-9
    assert lo[1] >= 20 - 1e-9 and hi[1] <= 180 + 1e-9
    # the tight axis touches the margin, and the union is centred
    assert np.isclose([hi[0] - lo[0], hi[1] - lo[1]], [320, 160], atol=1e-9).any()
    np.testing.assert_allclose((lo + hi) / 2, [200, 100], atol=1e-9)


def test_view_transform_keeps_aspect_and_flips_y():
    pts = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]])
    view = view_transform(frames_of([pts]), RenderOptions(size=(100, 100), margin_rel=0.0))
    uv = view.apply(pts)
    assert uv[1, 0] - uv[0, 0] == pytest.approx(100.0)  # width 2 -> 100 px
    assert uv[0, 1] - uv[3, 1] == pytest.approx(50.0)  # height 1 -> 50 px, upwards is smaller row
    assert uv[3, 1] < uv[0, 1]


def test_view_transform_degenerate_extent():
    flat = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]])
    view = view_transform(frames_of([flat]), RenderOptions(size=(100, 100), margin_rel=0.0))
    assert np.isfinite(view.scale) and view.scale == pytest.approx(50.0)
