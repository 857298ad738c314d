"""Tests for shapemorph.io.raster: exact-area coverage, nonzero filling, strokes and open curves, paints."""

from __future__ import annotations

import sys

import numpy as np
import pytest

from shapemorph.errors import InvalidShapeError, MissingDependencyError
from shapemorph.io.raster import render_frame, render_frames
from shapemorph.io.render import RenderOptions
from shapemorph.io.style import plan
from shapemorph.io.view import view_transform
from shapemorph.shape import Paint, Shape, as_shape

PIL = pytest.importorskip("PIL")


def circle(n: int, r: float, cx: float = 0.0, cy: float = 0.0, *, clockwise: bool = False) -> np.ndarray:
    a = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    if clockwise:
        a = -a
    return np.c_[cx + r * np.cos(a), cy + r * np.sin(a)]


def ring(r_out: float = 1.0, r_in: float = 0.5, n: int = 256) -> Shape:
    return as_shape([circle(n, r_out), circle(n, r_in, clockwise=True)], holes=[False, True])


def outers(*contours, paints=None) -> Shape:
    return as_shape(list(contours), holes=[False] * len(contours), paints=paints)


def coverage(img, channel: int = 0) -> np.ndarray:
    """Coverage of a black drawing on white, from one channel."""
    return 1.0 - np.asarray(img)[..., channel] / 255.0


BLACK = RenderOptions(size=(200, 200), fill="#000000", background="white", margin_rel=0.0)


# ---------------------------------------------------------------- filling


def test_ring_renders_with_a_hole_and_exact_area():
    (img,) = render_frames([ring(1.0, 0.5, n=720)], BLACK)
    assert img.mode == "RGBA" and img.size == (200, 200)
    a = np.asarray(img).astype(float)
    assert (a[100, 100, :3] == 255).all()  # hole centre is background
    assert (a[100, 25, :3] == 0).all()  # ring body is fill
    assert (a[0, 0, :3] == 255).all()  # outside
    cover = coverage(img)
    expected = np.pi * (1.0 - 0.25) * 100.0**2  # 100 px per unit
    assert cover.sum() == pytest.approx(expected, rel=2e-3)
    edge = (cover > 0.05) & (cover < 0.95)
    assert edge.sum() > 100  # antialiased boundary


def test_overlapping_parts_are_filled_not_punched_out():
    # Two discs of radius 1 whose centres are 1 apart: the lens between them is covered twice.
    shape = outers(circle(720, 1.0, -0.5), circle(720, 1.0, 0.5))
    opts = RenderOptions(size=(300, 200), fill="#000000", margin_rel=0.0)  # 100 px per unit
    (img,) = render_frames([shape], opts)
    cover = coverage(img)
    assert cover[100, 150] == pytest.approx(1.0)  # the centre of the overlap
    assert cover[95:106, 135:166].min() > 0.999  # the whole middle of the lens
    r, d = 1.0, 1.0
    lens = 2 * r * r * np.arccos(d / (2 * r)) - 0.5 * d * np.sqrt(4 * r * r - d * d)
    union = (2 * np.pi * r * r - lens) * 100.0**2
    assert cover.sum() == pytest.approx(union, rel=3e-3)  # even-odd would leave the lens empty: -35%


def _inside_nonzero(px: np.ndarray, py: np.ndarray, polygons: list[np.ndarray]) -> np.ndarray:
    """Brute-force winding numbers at many points (crossings of a rightward ray, signed)."""
    winding = np.zeros(px.shape, dtype=np.int64)
    for poly in polygons:
        for (xa, ya), (xb, yb) in zip(poly, np.roll(poly, -1, axis=0)):
            crosses = (ya > py) != (yb > py)
            with np.errstate(divide="ignore", invalid="ignore"):
                xc = xa + (py - ya) * (xb - xa) / (yb - ya)
            winding += np.where(crosses & (px < xc), np.where(yb > ya, 1, -1), 0)
    return winding != 0


def test_coverage_matches_brute_force_supersampling():
    rng = np.random.default_rng(7)
    ang = np.sort(rng.uniform(0, 2 * np.pi, 9))
    star = np.c_[np.cos(ang), np.sin(ang)] * rng.uniform(0.3, 1.0, 9)[:, None]
    blob = circle(11, 0.45, 0.5, 0.2)  # a second part overlapping the first
    shape = as_shape([star, 0.2 * circle(7, 1.0, clockwise=True), blob], holes=[False, True, False],
                     parents=[-1, 0, -1])
    opts = RenderOptions(size=(23, 17), fill="#000000", margin_rel=0.02)
    drawing = plan([shape], [0.0], opts)
    got = coverage(render_frame(shape, drawing, opts))
    m = 64  # reference: 64 x 64 point samples per pixel
    sub = (np.arange(m) + 0.5) / m
    gx = (np.arange(23)[:, None] + sub[None, :]).ravel()
    gy = (np.arange(17)[:, None] + sub[None, :]).ravel()
    px, py = np.meshgrid(gx, gy)
    polys = [drawing.view.apply(c[::-1] if rev else c) for c, rev in zip(shape.contours, drawing.scan.reverse)]
    ref = _inside_nonzero(px, py, polys).reshape(17, m, 23, m).mean(axis=(1, 3))
    assert np.abs(got - ref).max() < 1.0 / 16 + 1.0 / 64 + 2.0 / 255
    assert np.abs(got - ref).mean() < 0.01


def test_disc_area_is_unbiased():
    opts = RenderOptions(size=(101, 101), fill="#000000", margin_rel=0.0)
    (img,) = render_frames([outers(circle(2000, 1.0))], opts)
    assert coverage(img).sum() == pytest.approx(np.pi * 50.5**2, rel=1e-3)


def test_holes_are_holes_whatever_their_orientation():
    # A trusted shape whose hole winds like its outer contour: the hole flag decides.
    wrong = Shape((circle(128, 1.0), circle(128, 0.5)), (False, True), (-1, 0))
    (img,) = render_frames([wrong], RenderOptions(size=(64, 64)))
    assert np.asarray(img)[32, 32].tolist() == [255, 255, 255, 255]


def test_render_is_pixel_centre_symmetric():
    sq = np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]])
    (img,) = render_frames([outers(sq)], RenderOptions(size=(37, 37), margin_rel=0.13))
    a = np.asarray(img).astype(int)
    assert np.abs(a - a[::-1]).max() <= 1 and np.abs(a - a[:, ::-1]).max() <= 1


def test_transparent_background_and_translucent_fill():
    opts = RenderOptions(size=(64, 64), background="transparent", fill="#ff000080")
    (img,) = render_frames([ring()], opts)
    a = np.asarray(img)
    assert a[32, 32, 3] == 0 and a[0, 0, 3] == 0
    assert abs(int(a[32, 6, 3]) - 128) <= 1 and a[32, 6, 0] == 255


# ---------------------------------------------------------------- strokes and open curves


def test_stroke_is_drawn_on_the_boundary():
    opts = RenderOptions(size=(100, 100), fill="#0000ff", stroke="#ff0000", stroke_width=4, margin_rel=0.1)
    (img,) = render_frames([ring()], opts)
    a = np.asarray(img).astype(int)
    assert a[50, 10, 0] > 200 and a[50, 10, 2] < 60  # x = 10 px is the outer boundary
    assert a[50, 20, 2] > 200  # inside the ring: fill


def test_stroke_band_area_and_solid_joins():
    side, w = 60.0, 6.0
    sq = np.array([[0.0, 0.0], [side, 0.0], [side, side], [0.0, side]])
    opts = RenderOptions(size=(100, 100), fill="#00000000", stroke="#ffffff", stroke_width=w, background="black",
                         margin_rel=0.2)
    (img,) = render_frames([outers(sq)], opts)
    cover = np.asarray(img)[..., 0] / 255.0
    r = w / 2
    assert cover.sum() == pytest.approx(8 * side * r + (np.pi - 4) * r * r, rel=5e-3)
    assert cover[20:80, 20].min() > 0.99 and cover[20, 20:80].min() > 0.99  # along the outline, no gaps
    assert cover[50, 50] == 0.0


def test_open_polyline_covers_only_a_band_around_the_line():
    # An L-shaped open curve: filling it (as the even-odd filler did) would cover the triangle it spans.
    line = as_shape([np.array([[0.0, 0.0], [100.0, 0.0], [100.0, 100.0]])], closed=False)
    w = 6.0
    opts = RenderOptions(size=(140, 140), stroke_width=w, stroke="#000000", margin_rel=(140 - 100) / 2 / 140)
    (img,) = render_frames([line], opts)
    cover = coverage(img)
    length, r = 200.0, w / 2
    # Two segments of width w, round caps at both ends and a round join: length * w + pi r^2 + (pi r^2 / 4).
    expected = length * w + np.pi * r * r + 0.25 * np.pi * r * r
    assert cover.sum() == pytest.approx(expected, rel=0.01)
    assert cover[70, 50] == 0.0  # inside the triangle the curve spans: not filled
    assert cover[120, 40:100].min() > 0.99  # along the first segment (y = 0 at row 120)
    ys, xs = np.nonzero(cover > 0.01)
    # Every touched pixel lies within half the width (and a pixel) of the curve.
    d = np.minimum(np.hypot(xs + 0.5 - np.clip(xs + 0.5, 20, 120), ys + 0.5 - 120),
                   np.hypot(xs + 0.5 - 120, ys + 0.5 - np.clip(ys + 0.5, 20, 120)))
    assert d.max() <= r + 1.0


def test_open_curve_default_width_and_colour():
    line = as_shape([np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.5]])], closed=False)
    opts = RenderOptions(size=(250, 250), margin_rel=0.1)
    (img,) = render_frames([line], opts)
    a = np.asarray(img).astype(int)
    drawn = (a[..., :3] != 255).any(axis=2)
    assert drawn.any()
    band = drawn.sum() / (2.0 + np.hypot(1.0, 0.5)) / opts.size[0] * 2.5  # pixels per pixel of length
    assert band == pytest.approx(opts.default_stroke_width, abs=1.0)  # 0.8% of 250 px = 2 px
    centre = a[drawn & (coverage(img, 0) > 0.9)][:, :3]
    assert (np.abs(centre - [0x1F, 0x77, 0xB4]) <= 2).all()  # the default colour


# ---------------------------------------------------------------- paints


def test_input_paints_are_used_and_options_override_them():
    red, green = Paint(fill=(1.0, 0.0, 0.0, 1.0)), Paint(fill=(0.0, 1.0, 0.0, 1.0), stroke=(0, 0, 1.0, 1.0),
                                                             stroke_width=0.1)
    shape = outers(circle(256, 1.0, -1.5), circle(256, 1.0, 1.5), paints=[red, green])
    opts = RenderOptions(size=(200, 100), margin_rel=0.0)  # 40 px per unit
    a = np.asarray(render_frames([shape], opts)[0]).astype(int)
    assert a[50, 40, :3].tolist() == [255, 0, 0]
    assert a[50, 160, :3].tolist() == [0, 255, 0]
    assert a[50, 121, 2] > 200 and a[50, 121, 1] < 100  # the green disc's own blue outline, 4 px wide
    a = np.asarray(render_frames([shape], RenderOptions(size=(200, 100), margin_rel=0.0, fill="#000000",
                                                        stroke="none"))[0]).astype(int)
    assert a[50, 40, :3].tolist() == [0, 0, 0] and a[50, 160, :3].tolist() == [0, 0, 0]
    assert a[50, 121, :3].tolist() == [0, 0, 0]  # no outline


def test_later_parts_are_drawn_over_earlier_ones():
    red, blue = Paint(fill=(1.0, 0.0, 0.0, 1.0)), Paint(fill=(0.0, 0.0, 1.0, 1.0))
    shape = outers(circle(256, 1.0, -0.5), circle(256, 1.0, 0.5), circle(256, 0.3, -0.5), paints=[red, blue, red])
    a = np.asarray(render_frames([shape], RenderOptions(size=(300, 200), margin_rel=0.0))[0]).astype(int)
    assert a[100, 150, :3].tolist() == [0, 0, 255]  # blue over the first red disc
    assert a[100, 100, :3].tolist() == [255, 0, 0]  # the small red disc over the blue one


# ---------------------------------------------------------------- framing and checks


def test_same_framing_for_every_frame_and_explicit_view():
    small, big = outers(circle(64, 0.5)), outers(circle(64, 1.0))
    opts = RenderOptions(size=(50, 50))
    both = render_frames([small, big], opts)
    view = view_transform([small, big], opts)
    alone = render_frames([small], opts, view=view)
    np.testing.assert_array_equal(np.asarray(both[0]), np.asarray(alone[0]))
    own = render_frames([small], opts)  # framed alone, the small circle fills the picture
    assert not np.array_equal(np.asarray(own[0]), np.asarray(alone[0]))


def test_render_frames_progress_and_no_mutation():
    frames = [ring(1.0 + 0.1 * i, 0.5) for i in range(4)]
    before = [[c.copy() for c in f.contours] for f in frames]
    calls = []
    imgs = render_frames(frames, RenderOptions(size=(16, 16)), progress=lambda d, t: calls.append((d, t)))
    assert len(imgs) == 4 and calls == [(1, 4), (2, 4), (3, 4), (4, 4)]
    for f, g in zip(frames, before):
        for c, d in zip(f.contours, g):
            np.testing.assert_array_equal(c, d)


def test_render_frame_background_override():
    opts = RenderOptions(size=(16, 16), background="transparent")
    drawing = plan([ring()], [0.0], opts)
    img = render_frame(ring(), drawing, opts, background="white")
    assert np.asarray(img)[0, 0].tolist() == [255, 255, 255, 255]


def test_render_without_pillow_names_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "PIL", None)
    with pytest.raises(MissingDependencyError) as err:
        render_frames([ring()], RenderOptions(size=(20, 20), fill="#000000"))
    assert err.value.extra == "raster" and "pillow" in str(err.value)


def test_render_frames_rejects_frames_that_are_not_shapes():
    with pytest.raises(InvalidShapeError, match="expected a Shape"):
        render_frames([[circle(8, 1.0)]], RenderOptions(size=(8, 8)))
