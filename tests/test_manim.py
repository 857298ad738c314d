"""shapemorph.manim: mobjects as shapes, MorphTransform's frames, and a scene rendered by manim itself.

The rendering test plays a short scene at manim's lowest quality (Cairo,
854x480, 15 frames a second), decodes the movie manim wrote, and compares
the filled pixels of frames with shapemorph's own rasteriser drawing the
morph at the same time, in the same camera framing.
"""

from __future__ import annotations

import os
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

import shapemorph
from shapemorph.errors import InvalidShapeError
from shapemorph.io.raster import render_frame
from shapemorph.io.render import RenderOptions
from shapemorph.io.style import plan
from shapemorph.io.view import ViewTransform


@pytest.fixture
def mn(missing):
    """The manim module (the ``manim`` extra), required when CI is set."""
    try:
        import manim
    except ImportError:
        missing("manim is not installed (Debian: libpango1.0-dev libcairo2-dev pkg-config, "
                "then pip install '.[manim]')")
    return manim


@pytest.fixture
def sm(mn):
    import shapemorph.manim

    return shapemorph.manim


def ring_and_square(mn):
    """A white ring (a hole) and a red square: two family members, three subpaths."""
    return mn.VGroup(mn.Annulus(inner_radius=0.5, outer_radius=1.2, fill_opacity=1, color=mn.WHITE,
                                stroke_width=0).shift(2 * mn.LEFT),
                     mn.Square(side_length=2, fill_opacity=1, color=mn.RED, stroke_width=0).shift(2 * mn.RIGHT))


def star_and_disc(mn):
    return mn.VGroup(mn.Star(outer_radius=1.5, fill_opacity=1, color=mn.BLUE, stroke_width=0).shift(2 * mn.LEFT),
                     mn.Circle(radius=1, fill_opacity=1, color=mn.WHITE, stroke_width=0).shift(2 * mn.RIGHT))


def anchors(vm) -> list[np.ndarray]:
    """Each subpath's anchor points (the start of every cubic), ``(K, 3)``."""
    return [np.asarray(sp)[::4] for sp in vm.get_subpaths()]


# ---------------------------------------------------------------- mobjects as shapes


def test_a_vmobject_becomes_a_shape_with_its_holes_and_areas(mn, sm):
    shape = sm.vmobject_shape(ring_and_square(mn))
    assert shape.n_contours == 3 and shape.holes == (False, True, False) and shape.parents == (-1, 0, -1)
    net = shape.areas[0] - shape.areas[1]
    assert net == pytest.approx(np.pi * (1.2**2 - 0.5**2), rel=1e-3)  # within the flattening tolerance
    assert shape.areas[2] == pytest.approx(4.0, rel=1e-12)
    np.testing.assert_allclose(shape.contours[2].mean(axis=0), [2.0, 0.0], atol=1e-12)


def test_members_cut_holes_only_into_themselves_and_open_strokes_stay_open(mn, sm):
    big = mn.Square(side_length=4, fill_opacity=1)
    small = mn.Square(side_length=1).reverse_points()  # drawn inside, the other way round, but its own mobject
    arc = mn.Arc(radius=3, angle=np.pi / 2)  # stroke only, ends apart
    shape = sm.vmobject_shape(mn.VGroup(big, small, arc))
    assert shape.holes == (False, False, False) and shape.closed == (True, True, False)
    one = mn.VMobject(fill_opacity=1)
    one.append_points(big.points)
    one.append_points(small.points)
    assert sm.vmobject_shape(one).holes == (False, True)  # one mobject, opposite turns: a hole (nonzero)


def test_a_mobject_without_outline_is_refused(mn, sm):
    with pytest.raises(InvalidShapeError, match="no outline"):
        sm.vmobject_shape(mn.VGroup())
    with pytest.raises(TypeError, match="VMobject"):
        sm.MorphTransform(mn.Mobject(), mn.Square())


# ---------------------------------------------------------------- the animation's frames


def test_each_frame_is_the_morph_at_the_rate_functions_time(mn, sm):
    a, b = ring_and_square(mn), star_and_disc(mn)
    anim = sm.MorphTransform(a, b, run_time=1, rate_func=mn.rate_functions.smooth)
    anim.begin()
    m = anim.morph
    assert m.n_contours == 3 and sum(m.holes) == 1  # the ring's hole shrinks away into the star
    for alpha in (0.2, 0.5, 0.9):
        anim.interpolate(alpha)
        t = mn.rate_functions.smooth(alpha)
        frame = m(t)
        drawn = a.family_members_with_points()
        assert len(drawn) == 2 and not len(a.points)  # one part per outer contour with its holes
        got = [ring for p in drawn for ring in anchors(p)]
        want = m.layout.contours(frame)
        assert sorted(len(g) for g in got) == sorted(len(w) for w in want)
        for g in got:  # every subpath drawn is one contour of the frame, exactly
            assert any(len(g) == len(w) and np.array_equal(g[:, :2], w) for w in want)
            np.testing.assert_allclose(g[:, 2], 0.0, atol=1e-12)
        # The style follows the time: the ring's white towards the star's blue.
        white, blue = np.array(mn.WHITE.to_rgb()), np.array(mn.BLUE.to_rgb())
        np.testing.assert_allclose(drawn[0].get_fill_color().to_rgb(), (1 - t) * white + t * blue, atol=1e-9)


def test_the_ends_are_the_two_mobjects_themselves(mn, sm):
    a, b = ring_and_square(mn), star_and_disc(mn)
    source_points = [vm.points.copy() for vm in a.family_members_with_points()]
    anim = sm.MorphTransform(a, b, rate_func=mn.rate_functions.linear)
    anim.begin()  # draws t = 0: the source's own curves, not polygons
    for vm, points in zip(a.family_members_with_points(), source_points):
        np.testing.assert_array_equal(vm.points, points)
    anim.finish()  # a takes on b: points, style and family
    got, want = a.family_members_with_points(), b.family_members_with_points()
    assert len(got) == len(want) == 2
    for g, w in zip(got, want):
        np.testing.assert_array_equal(g.points, w.points)
        assert g.get_fill_color() == w.get_fill_color()


def test_rate_functions_outside_the_unit_interval_are_clipped_and_there_and_back_ends_at_the_source(mn, sm):
    a, b = mn.Square(fill_opacity=1), mn.Circle(fill_opacity=1)
    start = a.points.copy()
    anim = sm.MorphTransform(a, b, rate_func=mn.rate_functions.there_and_back)
    anim.begin()
    anim.interpolate(0.5)  # t = 1: the circle's own curves
    np.testing.assert_array_equal(a.family_members_with_points()[0].points, b.points)
    anim.finish()
    np.testing.assert_array_equal(a.points, start)
    c = mn.Square(fill_opacity=1)
    anim = sm.MorphTransform(c, mn.Circle(fill_opacity=1), rate_func=mn.rate_functions.running_start)
    anim.begin()
    anim.interpolate(0.1)  # running_start dips below 0 here
    np.testing.assert_allclose(c.family_members_with_points()[0].points, mn.Square(fill_opacity=1).points)


def test_morph_options_reach_the_morph(mn, sm):
    anim = sm.MorphTransform(mn.Square(), mn.Circle(), morph_options={"method": "linear"})
    anim.begin()
    assert anim.morph.method == "linear"


# ---------------------------------------------------------------- manim renders it


def _movie_frames(path) -> list[np.ndarray]:
    import av  # manim's own video library

    with av.open(str(path)) as container:
        return [f.to_ndarray(format="rgb24") for f in container.decode(video=0)]


def _shapemorph_picture(m, t: float, cfg) -> np.ndarray:
    """shapemorph's own rasteriser drawing m(t) white on black, in the camera's pixel grid."""
    w, h = cfg.pixel_width, cfg.pixel_height
    sx, sy = w / cfg.frame_width, h / cfg.frame_height  # pixels per unit (the two differ by 0.1% at 854x480)
    (shape,) = m.shapes([t])
    shape = shape.with_contours([c * [sx / sy, 1.0] for c in shape.contours])
    opts = RenderOptions(size=(w, h), fill="#ffffff", stroke="none", background="black")
    drawing = replace(plan([shape], [t], opts), view=ViewTransform(sy, w / 2, h / 2, (w, h)))
    return np.asarray(render_frame(shape, drawing, opts))[..., 0] >= 128


def iou(a: np.ndarray, b: np.ndarray) -> float:
    return float((a & b).sum() / max(1, (a | b).sum()))


def _render(mn, scene_class, folder) -> tuple[list[np.ndarray], object]:
    """The frames of the movie manim writes for the scene at its lowest quality, and the config used."""
    with mn.tempconfig({"quality": "low_quality", "media_dir": str(folder), "disable_caching": True,
                        "verbosity": "ERROR", "progress_bar": "none"}):
        scene = scene_class()
        scene.render()
        return _movie_frames(scene.renderer.file_writer.movie_file_path), mn.config.copy()


def test_manim_renders_the_frames_shapemorph_draws(mn, sm, tmp_path):
    played = {}

    def scene(animation):
        class Morphing(mn.Scene):
            def construct(self):
                a, b = ring_and_square(mn).set_color(mn.WHITE), star_and_disc(mn).set_color(mn.WHITE)
                self.add(a)
                played["anim"] = anim = animation(a, b, run_time=2)  # the default rate: smooth
                self.play(anim)

        return Morphing

    plain, _ = _render(mn, scene(mn.Transform), tmp_path / "plain")
    frames, cfg = _render(mn, scene(sm.MorphTransform), tmp_path / "morph")
    assert (cfg.pixel_width, cfg.pixel_height, cfg.frame_rate) == (854, 480, 15)
    assert len(frames) == 30  # t = k / 30 of the run, k = 0 .. 29
    m = played["anim"].morph
    for k in (15, 10, 24):  # the middle frame, and two where smooth() is not the identity
        t = mn.rate_functions.smooth(k / 30)
        theirs = frames[k][..., 0] >= 128
        ours = _shapemorph_picture(m, t, cfg)
        assert iou(ours, theirs) >= 0.99, (k, iou(ours, theirs))  # 0.998 measured; 0.987 at t + 0.02
        assert ours.sum() > 10_000
        if k == 15:  # manim's own Transform of the same pair, for scale (0.60 measured)
            assert iou(ours, plain[k][..., 0] >= 128) < 0.8
    # The shrinking hole is still empty at its centre in the middle frame.
    (hole,) = [c for c, h in zip(m.layout.contours(m(0.5)), m.holes) if h]
    x, y = hole.mean(axis=0)
    column = int(cfg.pixel_width / 2 + x * cfg.pixel_width / cfg.frame_width)
    row = int(cfg.pixel_height / 2 - y * cfg.pixel_height / cfg.frame_height)
    assert not frames[15][row, column, 0] >= 128 and frames[15][row, column + 40, 0] >= 128


# ---------------------------------------------------------------- without manim


def test_without_manim_the_message_names_the_extra():
    code = ("import sys; sys.modules['manim'] = None\n"
            "try:\n    import shapemorph.manim\n"
            "except shapemorph.MissingDependencyError as e:\n    print(e)\n")
    src = str(Path(shapemorph.__file__).resolve().parents[1])
    out = subprocess.run([sys.executable, "-c", "import shapemorph\n" + code], capture_output=True, text=True,
                         env=dict(os.environ, PYTHONPATH=src))
    assert out.stdout.strip() == ("Morphing manim mobjects needs the package 'manim': "
                                  "install it with  pip install 'shapemorph[manim]'"), out.stderr
