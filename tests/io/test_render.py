"""Tests for shapemorph.io.render: options, frame times, framing and the rasteriser."""

from __future__ import annotations

import dataclasses
import sys

import numpy as np
import pytest

from shapemorph.errors import InvalidShapeError, MissingDependencyError
from shapemorph.io.render import (
    RenderOptions,
    as_frames,
    frame_times,
    parse_colour,
    render_frame,
    render_frames,
    view_transform,
)

PIL = pytest.importorskip("PIL")


def circle(n: int, r: float, cx: float = 0.0, cy: float = 0.0, *, clockwise: bool = False) -> np.ndarray:
    a = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    if clockwise:
        a = -a
    return np.c_[cx + r * np.cos(a), cy + r * np.sin(a)]


def ring(r_out: float = 1.0, r_in: float = 0.5, n: int = 256) -> list[np.ndarray]:
    return [circle(n, r_out), circle(n, r_in, clockwise=True)]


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
    assert RenderOptions(background="Transparent").transparent
    assert not RenderOptions(stroke="black").draws_stroke  # width 0
    assert RenderOptions(size=[30.0, 20]).size == (30, 20)


def test_parse_colour():
    assert parse_colour("#fff") == (255, 255, 255, 255)
    assert parse_colour("#1f77b4") == (0x1F, 0x77, 0xB4, 255)
    assert parse_colour("#00000080") == (0, 0, 0, 128)
    assert parse_colour("red") == (255, 0, 0, 255)
    assert parse_colour("transparent", allow_transparent=True) == (0, 0, 0, 0)


def test_colour_names_without_pillow_are_left_to_the_browser(monkeypatch):
    monkeypatch.setitem(sys.modules, "PIL", None)
    with pytest.raises(MissingDependencyError):
        parse_colour("red")
    assert parse_colour("#ff0000") == (255, 0, 0, 255)
    RenderOptions(fill="red")  # accepted: SVG/HTML writers pass names through


def test_render_without_pillow_names_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "PIL", None)
    with pytest.raises(MissingDependencyError) as err:
        render_frames([ring()], [False, True], RenderOptions(size=(20, 20)))
    assert err.value.extra == "raster" and "pillow" in str(err.value)


# ---------------------------------------------------------------- framing


def test_view_transform_union_of_all_frames_fits_with_margin():
    frames = [[circle(64, 1.0)], [circle(64, 3.0, cx=10.0, cy=-2.0)]]
    opts = RenderOptions(size=(400, 200), margin_rel=0.1)
    view = view_transform(frames, opts)
    uv = np.concatenate([view.apply(c) for f in frames for c in f])
    lo, hi = uv.min(0), uv.max(0)
    assert lo[0] >= 40 - 1e-9 and hi[0] <= 360 + 1e-9
    assert lo[1] >= 20 - 1e-9 and hi[1] <= 180 + 1e-9
    # the tight axis touches the margin, and the union is centred
    assert np.isclose([hi[0] - lo[0], hi[1] - lo[1]], [320, 160], atol=1e-9).any()
    np.testing.assert_allclose((lo + hi) / 2, [200, 100], atol=1e-9)


def test_view_transform_keeps_aspect_and_flips_y():
    pts = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]])
    view = view_transform([[pts]], RenderOptions(size=(100, 100), margin_rel=0.0))
    uv = view.apply(pts)
    assert uv[1, 0] - uv[0, 0] == pytest.approx(100.0)  # width 2 -> 100 px
    assert uv[0, 1] - uv[3, 1] == pytest.approx(50.0)  # height 1 -> 50 px, upwards is smaller row
    assert uv[3, 1] < uv[0, 1]


def test_view_transform_degenerate_extent():
    flat = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]])
    view = view_transform([[flat]], RenderOptions(size=(100, 100), margin_rel=0.0))
    assert np.isfinite(view.scale) and view.scale == pytest.approx(50.0)


# ---------------------------------------------------------------- rasteriser


def test_ring_renders_with_a_hole_and_exact_area():
    opts = RenderOptions(size=(200, 200), fill="#000000", background="white", margin_rel=0.0)
    (img,) = render_frames([ring(1.0, 0.5, n=720)], [False, True], opts)
    assert img.mode == "RGBA" and img.size == (200, 200)
    a = np.asarray(img).astype(float)
    assert (a[100, 100, :3] == 255).all()  # hole centre is background
    assert (a[100, 25, :3] == 0).all()  # ring body is fill
    assert (a[0, 0, :3] == 255).all()  # outside
    coverage = 1.0 - a[..., 0] / 255.0
    expected = np.pi * (1.0 - 0.25) * 100.0**2  # 100 px per unit
    assert coverage.sum() == pytest.approx(expected, rel=2e-3)
    edge = (coverage > 0.05) & (coverage < 0.95)
    assert edge.sum() > 100  # antialiased boundary


def _inside_evenodd(px: np.ndarray, py: np.ndarray, polygons: list[np.ndarray]) -> np.ndarray:
    """Brute-force even-odd ray casting at many points."""
    inside = np.zeros(px.shape, dtype=bool)
    for poly in polygons:
        for (xa, ya), (xb, yb) in zip(poly, np.roll(poly, -1, axis=0)):
            crosses = (ya > py) != (yb > py)
            with np.errstate(divide="ignore", invalid="ignore"):
                xc = xa + (py - ya) * (xb - xa) / (yb - ya)
            inside ^= crosses & (px < xc)
    return inside


def test_coverage_matches_brute_force_supersampling():
    rng = np.random.default_rng(7)
    ang = np.sort(rng.uniform(0, 2 * np.pi, 9))
    star = np.c_[np.cos(ang), np.sin(ang)] * rng.uniform(0.3, 1.0, 9)[:, None]
    shape = [star, 0.2 * circle(7, 1.0, clockwise=True)]
    opts = RenderOptions(size=(23, 17), fill="#000000", margin_rel=0.02)
    view = view_transform([shape], opts)
    (img,) = render_frames([shape], [False, True], opts)
    got = 1.0 - np.asarray(img)[..., 0] / 255.0
    m = 64  # reference: 64 x 64 point samples per pixel
    sub = (np.arange(m) + 0.5) / m
    gx = (np.arange(23)[:, None] + sub[None, :]).ravel()
    gy = (np.arange(17)[:, None] + sub[None, :]).ravel()
    px, py = np.meshgrid(gx, gy)
    ref = _inside_evenodd(px, py, [view.apply(c) for c in shape]).reshape(17, m, 23, m).mean(axis=(1, 3))
    assert np.abs(got - ref).max() < 1.0 / 16 + 1.0 / 64 + 2.0 / 255
    assert np.abs(got - ref).mean() < 0.01


def test_disc_area_is_unbiased():
    opts = RenderOptions(size=(101, 101), fill="#000000", margin_rel=0.0)
    (img,) = render_frames([[circle(2000, 1.0)]], [False], opts)
    coverage = 1.0 - np.asarray(img)[..., 0] / 255.0
    assert coverage.sum() == pytest.approx(np.pi * 50.5**2, rel=1e-3)


def test_holes_are_holes_whatever_their_orientation():
    opts = RenderOptions(size=(64, 64))
    ccw_hole = [circle(128, 1.0), circle(128, 0.5)]
    (img,) = render_frames([ccw_hole], [False, True], opts)
    assert np.asarray(img)[32, 32].tolist() == [255, 255, 255, 255]


def test_render_is_pixel_centre_symmetric():
    sq = np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]])
    (img,) = render_frames([[sq]], [False], RenderOptions(size=(37, 37), margin_rel=0.13))
    a = np.asarray(img).astype(int)
    assert np.abs(a - a[::-1]).max() <= 1 and np.abs(a - a[:, ::-1]).max() <= 1


def test_transparent_background_and_translucent_fill():
    opts = RenderOptions(size=(64, 64), background="transparent", fill="#ff000080")
    (img,) = render_frames([ring()], [False, True], opts)
    a = np.asarray(img)
    assert a[32, 32, 3] == 0 and a[0, 0, 3] == 0
    assert abs(int(a[32, 6, 3]) - 128) <= 1 and a[32, 6, 0] == 255


def test_stroke_is_drawn_on_the_boundary():
    opts = RenderOptions(size=(100, 100), fill="#0000ff", stroke="#ff0000", stroke_width=4, margin_rel=0.1)
    (img,) = render_frames([ring()], [False, True], opts)
    a = np.asarray(img).astype(int)
    assert a[50, 10, 0] > 200 and a[50, 10, 2] < 60  # x = 10 px is the outer boundary
    assert a[50, 20, 2] > 200  # inside the ring: fill


def test_stroke_band_area_and_solid_joins():
    side, w = 60.0, 6.0
    sq = np.array([[0.0, 0.0], [side, 0.0], [side, side], [0.0, side]])
    opts = RenderOptions(size=(100, 100), fill="#00000000", stroke="#ffffff", stroke_width=w, background="black",
                         margin_rel=0.2)
    (img,) = render_frames([[sq]], [False], opts)
    cover = np.asarray(img)[..., 0] / 255.0
    r = w / 2
    assert cover.sum() == pytest.approx(8 * side * r + (np.pi - 4) * r * r, rel=5e-3)
    assert cover[20:80, 20].min() > 0.99 and cover[20, 20:80].min() > 0.99  # along the outline, no gaps
    assert cover[50, 50] == 0.0


def test_same_framing_for_every_frame_and_explicit_view():
    small, big = [circle(64, 0.5)], [circle(64, 1.0)]
    opts = RenderOptions(size=(50, 50))
    both = render_frames([small, big], [False], opts)
    view = view_transform([small, big], opts)
    alone = render_frames([small], [False], opts, view=view)
    np.testing.assert_array_equal(np.asarray(both[0]), np.asarray(alone[0]))
    own = render_frames([small], [False], opts)  # framed alone, the small circle fills the picture
    assert not np.array_equal(np.asarray(own[0]), np.asarray(alone[0]))


def test_render_frames_progress_and_no_mutation():
    frames = [ring(1.0 + 0.1 * i, 0.5) for i in range(4)]
    for f in frames:
        for c in f:
            c.setflags(write=False)
    before = [[c.copy() for c in f] for f in frames]
    calls = []
    imgs = render_frames(frames, [False, True], RenderOptions(size=(16, 16)), progress=lambda d, t: calls.append((d, t)))
    assert len(imgs) == 4 and calls == [(1, 4), (2, 4), (3, 4), (4, 4)]
    for f, g in zip(frames, before):
        for c, d in zip(f, g):
            np.testing.assert_array_equal(c, d)


@pytest.mark.parametrize(
    "frames, holes",
    [
        ([], [False]),
        ([[circle(8, 1.0)]], [False, True]),
        ([[circle(8, 1.0)], [circle(8, 1.0), circle(8, 0.5)]], [False]),
        ([[np.zeros((2, 2))]], [False]),
        ([[np.full((4, 2), np.nan)]], [False]),
        ([[np.zeros((4, 3))]], [False]),
    ],
)
def test_as_frames_rejects_inconsistent_input(frames, holes):
    with pytest.raises(InvalidShapeError):
        as_frames(frames, holes)


def test_render_frame_background_override():
    opts = RenderOptions(size=(16, 16), background="transparent")
    checked, flags = as_frames([ring()], [False, True])
    img = render_frame(checked[0], flags, view_transform(checked, opts), opts, background="white")
    assert np.asarray(img)[0, 0].tolist() == [255, 255, 255, 255]
