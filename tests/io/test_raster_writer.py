"""Tests for shapemorph.io.raster_writer: GIF, APNG and PNG-frame folders, read back with Pillow."""

from __future__ import annotations

import sys

import numpy as np
import pytest

from shapemorph.errors import InputFileError, MissingDependencyError
from shapemorph.io.raster import render_frames
from shapemorph.io.raster_writer import write_apng, write_gif, write_png_frames
from shapemorph.io.render import RenderOptions, frame_times
from shapemorph.io.view import view_transform
from shapemorph.shape import Shape

Image = pytest.importorskip("PIL.Image")
ImageSequence = pytest.importorskip("PIL.ImageSequence")


def circle(n: int, r: float, *, clockwise: bool = False) -> np.ndarray:
    a = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    return r * np.c_[np.cos(a), -np.sin(a) if clockwise else np.sin(a)]


def square(n: int, half: float) -> np.ndarray:
    c = circle(n, 1.0)
    return half * c / np.abs(c).max(axis=1, keepdims=True)


def ring_to_square(n_frames: int = 6):
    """A ring (outer CCW, hole CW) morphing linearly into a square with a bigger hole."""
    ts = frame_times(n_frames)
    src = [circle(64, 1.0), circle(64, 0.4, clockwise=True)]
    tgt = [square(64, 1.3), circle(64, 0.6, clockwise=True)]
    frames = [Shape(tuple((1 - t) * a + t * b for a, b in zip(src, tgt)), (False, True), (-1, 0)) for t in ts]
    return frames, ts


def reference(frames, opts, index):
    """Frame ``index`` rendered alone with the animation's framing, as float RGBA in [0, 1]."""
    view = view_transform(frames, opts)
    (img,) = render_frames([frames[index]], opts, view=view)
    return np.asarray(img, dtype=float) / 255.0


def read_frames(path):
    with Image.open(path) as im:
        return [np.asarray(f.convert("RGBA"), dtype=float) / 255.0 for f in ImageSequence.Iterator(im)]


def composite(rgba):
    """Flatten onto black so fully transparent pixels compare equal whatever their RGB."""
    return rgba[..., :3] * rgba[..., 3:]


def no_leftovers(folder, *keep):
    assert sorted(p.name for p in folder.iterdir()) == sorted(keep)


# ---------------------------------------------------------------- GIF


def test_gif_frames_sizes_timing_and_endpoints(tmp_path):
    frames, ts = ring_to_square(8)
    opts = RenderOptions(size=(96, 64), fps=20)
    out = write_gif(tmp_path / "m.gif", frames, ts, options=opts)
    with Image.open(out) as im:
        assert im.format == "GIF" and im.size == (96, 64) and im.n_frames == 8
        assert im.info["loop"] == 0
        durations = []
        for f in ImageSequence.Iterator(im):
            durations.append(f.info["duration"])
    assert durations == [50] * 8
    got = read_frames(out)
    for i in (0, -1):
        assert np.abs(got[i] - reference(frames, opts, i)).mean() < 2 / 255
    assert not np.allclose(got[0], got[-1])


def test_gif_durations_keep_the_average_rate(tmp_path):
    frames, ts = ring_to_square(6)
    out = write_gif(tmp_path / "m.gif", frames, ts, options=RenderOptions(size=(32, 32), fps=30))
    with Image.open(out) as im:
        durations = [f.info["duration"] for f in ImageSequence.Iterator(im)]
    assert set(durations) <= {30, 40} and sum(durations) == 200  # 6 frames at 30 fps, in 10 ms ticks


def test_gif_high_fps_warns(tmp_path):
    frames, ts = ring_to_square(3)
    with pytest.warns(UserWarning, match="GIF"):
        write_gif(tmp_path / "m.gif", frames, ts, options=RenderOptions(size=(16, 16), fps=60))


def test_gif_hole_and_transparency(tmp_path):
    frames, ts = ring_to_square(5)
    opts = RenderOptions(size=(80, 80), background="transparent", fill="#ff0000")
    out = write_gif(tmp_path / "t.gif", frames, ts, options=opts)
    with Image.open(out) as im:
        assert "transparency" in im.info
    got = read_frames(out)
    assert len(got) == 5
    for i in (0, -1):
        f = got[i]
        assert f[40, 40, 3] == 0 and f[0, 0, 3] == 0  # hole centre and outside are see-through
        ref = reference(frames, opts, i)
        body = ref[..., 3] == 1.0
        assert np.allclose(f[body], [1, 0, 0, 1])
        # 1-bit alpha: the mask agrees with the reference's coverage cut at 1/2
        assert ((f[..., 3] > 0.5) != (ref[..., 3] >= 0.5)).mean() < 0.005
    # frames do not pile up: what is transparent in the last frame is transparent in the file
    assert ((got[-1][..., 3] > 0) == (reference(frames, opts, -1)[..., 3] >= 0.5)).mean() > 0.995


def test_gif_hole_on_opaque_background(tmp_path):
    frames, ts = ring_to_square(3)
    out = write_gif(tmp_path / "h.gif", frames, ts, options=RenderOptions(size=(60, 60)))
    for f in read_frames(out):
        assert np.allclose(f[30, 30], 1.0)  # white centre


def test_gif_many_colours_fall_back_to_quantising(tmp_path):
    frames, ts = ring_to_square(3)
    opts = RenderOptions(size=(440, 440), fill="#ff000080", stroke="#00ff0080", stroke_width=1.5)
    (first,) = render_frames(frames[:1], opts, view=view_transform(frames, opts))
    assert len(first.getcolors(10**6)) > 255  # too many for an exact palette
    out = write_gif(tmp_path / "q.gif", frames, ts, options=opts)
    got = read_frames(out)
    for i in (0, -1):  # the last frame reuses the first one's median-cut palette
        assert np.abs(got[i] - reference(frames, opts, i)).mean() < 2 / 255


def test_gif_encoder_failure_leaves_existing_file(tmp_path, monkeypatch):
    frames, ts = ring_to_square(4)
    target = tmp_path / "m.gif"
    target.write_bytes(b"old")

    def broken_save(self, fp, *args, **kwargs):
        with open(fp, "wb") as fh:
            fh.write(b"GIF89a-partial")
        raise OSError("disk full")

    monkeypatch.setattr(Image.Image, "save", broken_save)
    with pytest.raises(InputFileError, match=r"m.gif: cannot be written \(disk full\)"):
        write_gif(target, frames, ts, options=RenderOptions(size=(16, 16)))
    assert target.read_bytes() == b"old"
    no_leftovers(tmp_path, "m.gif")


def test_gif_interrupt_leaves_no_file(tmp_path):
    frames, ts = ring_to_square(4)

    def interrupt(done, total):
        if done == 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        write_gif(tmp_path / "m.gif", frames, ts, options=RenderOptions(size=(16, 16)), progress=interrupt)
    no_leftovers(tmp_path)


# ---------------------------------------------------------------- APNG


@pytest.mark.parametrize("name", ["m.apng", "m.png"])
def test_apng_frames_sizes_and_endpoints(tmp_path, name):
    frames, ts = ring_to_square(6)
    opts = RenderOptions(size=(72, 90), fps=25, stroke="black", stroke_width=1.5)
    out = write_apng(tmp_path / name, frames, ts, options=opts)
    with Image.open(out) as im:
        assert im.format == "PNG" and im.size == (72, 90)
        assert getattr(im, "is_animated", False) and im.n_frames == 6
        assert im.info.get("loop") == 0
        assert im.info.get("duration") == pytest.approx(40.0)
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and b"acTL" in out.read_bytes()[:200]
    got = read_frames(out)
    for i in (0, -1):
        assert np.abs(got[i] - reference(frames, opts, i)).mean() < 2 / 255


def test_apng_alpha_and_hole(tmp_path):
    frames, ts = ring_to_square(5)
    opts = RenderOptions(size=(80, 80), background="transparent")
    got = read_frames(write_apng(tmp_path / "t.apng", frames, ts, options=opts))
    assert len(got) == 5
    for i in (0, -1):
        assert got[i][40, 40, 3] == 0 and got[i][0, 0, 3] == 0
        # full alpha survives, and no earlier frame shows through (blend = source)
        assert np.abs(composite(got[i]) - composite(reference(frames, opts, i))).max() < 1.5 / 255
        assert np.abs(got[i][..., 3] - reference(frames, opts, i)[..., 3]).max() < 1.5 / 255


def test_apng_failure_leaves_existing_file(tmp_path):
    frames, ts = ring_to_square(4)
    target = tmp_path / "m.apng"
    target.write_bytes(b"old")

    def interrupt(done, total):
        if done == 3:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        write_apng(target, frames, ts, options=RenderOptions(size=(16, 16)), progress=interrupt)
    assert target.read_bytes() == b"old"
    no_leftovers(tmp_path, "m.apng")


def test_raster_without_pillow_names_the_extra(tmp_path, monkeypatch):
    frames, ts = ring_to_square(2)
    monkeypatch.setitem(sys.modules, "PIL", None)
    for writer, name in ((write_gif, "m.gif"), (write_apng, "m.png"), (write_png_frames, "frames")):
        with pytest.raises(MissingDependencyError) as err:
            writer(tmp_path / name, frames, ts)
        assert err.value.extra == "raster"
    no_leftovers(tmp_path)


# ---------------------------------------------------------------- PNG folder


def test_png_frames_new_folder(tmp_path):
    frames, ts = ring_to_square(5)
    opts = RenderOptions(size=(40, 30), background="transparent")
    out = write_png_frames(tmp_path / "frames", frames, ts, options=opts)
    assert out == tmp_path / "frames" and out.is_dir()
    names = sorted(p.name for p in out.iterdir())
    assert names == [f"frame_{i:04d}.png" for i in range(5)]
    for i in (0, 4):
        with Image.open(out / names[i]) as im:
            assert im.size == (40, 30) and im.mode == "RGBA"
            got = np.asarray(im, dtype=float) / 255.0
        assert np.abs(got - reference(frames, opts, i)).max() < 1e-9  # lossless
    assert got[15, 20, 3] == 0  # the hole
    no_leftovers(tmp_path, "frames")


def test_png_frames_replace_old_frames_but_refuse_a_folder_of_other_files(tmp_path):
    folder = tmp_path / "out"
    folder.mkdir()
    (folder / "frame_0001.png").write_bytes(b"stale")
    (folder / "frame_0099.png").write_bytes(b"stale")
    frames, ts = ring_to_square(3)
    write_png_frames(folder, frames, ts, options=RenderOptions(size=(20, 20)))
    assert sorted(p.name for p in folder.iterdir()) == ["frame_0000.png", "frame_0001.png", "frame_0002.png"]
    with Image.open(folder / "frame_0001.png") as im:
        assert im.size == (20, 20)
    no_leftovers(tmp_path, "out")
    (folder / "notes.txt").write_text("mine")
    with pytest.raises(InputFileError, match="holds other files \\(notes.txt\\)"):
        write_png_frames(folder, frames, ts, options=RenderOptions(size=(20, 20)))
    assert (folder / "notes.txt").read_text() == "mine" and len(list(folder.iterdir())) == 4
    no_leftovers(tmp_path, "out")


def test_png_frames_interrupt_leaves_folder_untouched(tmp_path):
    folder = tmp_path / "out"
    folder.mkdir()
    (folder / "frame_0000.png").write_bytes(b"previous run")
    frames, ts = ring_to_square(6)

    def interrupt(done, total):
        if done == 4:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        write_png_frames(folder, frames, ts, options=RenderOptions(size=(20, 20)), progress=interrupt)
    assert sorted(p.name for p in folder.iterdir()) == ["frame_0000.png"]
    assert (folder / "frame_0000.png").read_bytes() == b"previous run"
    no_leftovers(tmp_path, "out")
    with pytest.raises(KeyboardInterrupt):
        write_png_frames(tmp_path / "new", frames, ts, options=RenderOptions(size=(20, 20)), progress=interrupt)
    no_leftovers(tmp_path, "out")


def test_png_frames_bad_paths(tmp_path):
    frames, ts = ring_to_square(2)
    with pytest.raises(InputFileError, match="does not exist"):
        write_png_frames(tmp_path / "missing" / "frames", frames, ts)
    (tmp_path / "file").write_text("x")
    with pytest.raises(InputFileError, match="not a folder"):
        write_png_frames(tmp_path / "file", frames, ts)
    no_leftovers(tmp_path, "file")


def test_png_frames_name_width_grows(tmp_path):
    sq = square(8, 1.0)
    frames = [Shape((sq * (1 + i / 20000),), (False,), (-1,)) for i in range(10001)]
    ts = np.linspace(0, 1, 10001)
    calls = []
    out = write_png_frames(tmp_path / "f", frames[:3] + frames[-1:], ts[:4],
                           options=RenderOptions(size=(4, 4)), progress=lambda d, t: calls.append(d))
    assert sorted(p.name for p in out.iterdir())[0] == "frame_0000.png" and calls == [1, 2, 3, 4]
    # 10001 frames need five digits; only the naming is checked, on a tiny picture
    out = write_png_frames(tmp_path / "g", frames, ts, options=RenderOptions(size=(1, 1)))
    names = sorted(p.name for p in out.iterdir())
    assert len(names) == 10001 and names[0] == "frame_00000.png" and names[-1] == "frame_10000.png"


# ---------------------------------------------------------------- contours shrunk to a point


@pytest.mark.parametrize("name", ["frames/", "m.gif", "m.apng"])
def test_a_contour_shrunk_to_a_point_leaves_no_dot(tmp_path, shrinking, assert_no_dot, name):
    m, n, opts = shrinking.morph, shrinking.frames, shrinking.options
    out = m.save(f"{tmp_path}/{name}", frames=n, options=opts)
    if name.endswith("/"):
        pictures = [np.asarray(Image.open(out / f"frame_{i:04d}.png").convert("RGB"), dtype=float) / 255.0
                    for i in range(n)]
    else:
        pictures = [rgba[..., :3] for rgba in read_frames(out)]
    assert len(pictures) == n
    view = view_transform(m.shapes(frame_times(n)), opts)
    for index, points in shrinking.points.items():
        assert_no_dot(pictures[index], view.apply(np.array(points)), shrinking.stroke_px(view.scale))
