"""Tests for shapemorph.io.video_writer: H.264 MP4, read back with imageio."""

from __future__ import annotations

import sys

import numpy as np
import pytest

from shapemorph.errors import InputFileError, MissingDependencyError
from shapemorph.io.raster import render_frames
from shapemorph.io.render import RenderOptions, frame_times
from shapemorph.io.video_writer import write_mp4
from shapemorph.io.view import view_transform
from shapemorph.shape import Shape

iio = pytest.importorskip("imageio.v3")
pytest.importorskip("imageio_ffmpeg")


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


def reference_rgb(frames, opts, index):
    view = view_transform(frames, opts)
    (img,) = render_frames([frames[index]], opts, view=view)
    return np.asarray(img.convert("RGB"), dtype=float) / 255.0


def iou(a: np.ndarray, b: np.ndarray) -> float:
    return float((a & b).sum() / (a | b).sum())


def test_mp4_frame_count_size_and_endpoints(tmp_path):
    frames, ts = ring_to_square(12)
    opts = RenderOptions(size=(96, 64), fps=24, fill="#000000")
    out = write_mp4(tmp_path / "m.mp4", frames, ts, options=opts)
    video = iio.imread(out, plugin="FFMPEG")  # (T, H, W, 3)
    assert video.shape == (12, 64, 96, 3)
    meta = iio.immeta(out, plugin="FFMPEG")
    assert meta["codec"] == "h264" and "yuv420p" in meta["pix_fmt"]
    assert meta["fps"] == pytest.approx(24.0)
    for i in (0, -1):
        got = video[i].astype(float) / 255.0
        ref = reference_rgb(frames, opts, i)
        assert np.abs(got - ref).mean() < 8 / 255
        assert iou(got.mean(-1) < 0.5, ref.mean(-1) < 0.5) > 0.97
    mid = video[0].astype(float) / 255.0
    assert mid[32, 48].min() > 0.9  # hole centre is background


def test_mp4_odd_size_rounds_up_and_transparent_becomes_white(tmp_path):
    frames, ts = ring_to_square(3)
    opts = RenderOptions(size=(51, 37), background="transparent")
    with pytest.warns(UserWarning) as caught:
        out = write_mp4(tmp_path / "m.mp4", frames, ts, options=opts)
    said = [str(w.message) for w in caught]
    assert any("51x37 is written as 52x38" in m for m in said)
    assert any("no alpha channel: the transparent background is drawn white" in m for m in said)
    video = iio.imread(out, plugin="FFMPEG")
    assert video.shape == (3, 38, 52, 3)
    assert video[0, 0, 0].min() > 240 and video[0, 19, 26].min() > 240  # corner and hole: white


def test_mp4_interrupt_leaves_existing_file(tmp_path):
    frames, ts = ring_to_square(8)
    target = tmp_path / "m.mp4"
    target.write_bytes(b"old video")

    def interrupt(done, total):
        if done == 5:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        write_mp4(target, frames, ts, options=RenderOptions(size=(32, 32)), progress=interrupt)
    assert target.read_bytes() == b"old video"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.mp4"]


def test_mp4_encoder_failure_is_one_line_and_leaves_no_file(tmp_path, monkeypatch):
    import imageio_ffmpeg

    fake = tmp_path.parent / f"{tmp_path.name}-ffmpeg"
    fake.write_text("#!/bin/sh\necho 'Conversion failed: no space left' >&2\nexit 1\n")
    fake.chmod(0o755)
    monkeypatch.setattr(imageio_ffmpeg, "get_ffmpeg_exe", lambda: str(fake))
    frames, ts = ring_to_square(6)
    with pytest.raises(InputFileError, match=r"m.mp4: cannot be written \(the video encoder failed: "
                                             r"Conversion failed: no space left\)"):
        write_mp4(tmp_path / "m.mp4", frames, ts, options=RenderOptions(size=(32, 32)))
    assert list(tmp_path.iterdir()) == []


def test_mp4_progress(tmp_path):
    frames, ts = ring_to_square(4)
    calls = []
    write_mp4(tmp_path / "m.mp4", frames, ts, options=RenderOptions(size=(16, 16)),
              progress=lambda d, t: calls.append((d, t)))
    assert calls == [(1, 4), (2, 4), (3, 4), (4, 4)]


def test_mp4_without_imageio_ffmpeg_names_the_extra(tmp_path, monkeypatch):
    frames, ts = ring_to_square(2)
    monkeypatch.setitem(sys.modules, "imageio_ffmpeg", None)
    with pytest.raises(MissingDependencyError) as err:
        write_mp4(tmp_path / "m.mp4", frames, ts)
    assert err.value.extra == "video" and "imageio-ffmpeg" in str(err.value)
    monkeypatch.delitem(sys.modules, "imageio_ffmpeg")
    monkeypatch.setitem(sys.modules, "PIL", None)
    with pytest.raises(MissingDependencyError) as err:
        write_mp4(tmp_path / "m.mp4", frames, ts)
    assert err.value.extra == "video" and "pillow" in str(err.value)
    assert list(tmp_path.iterdir()) == []


def test_a_contour_shrunk_to_a_point_leaves_no_dot(tmp_path, shrinking, assert_no_dot):
    m, n, opts = shrinking.morph, shrinking.frames, shrinking.options
    video = iio.imread(m.save(tmp_path / "m.mp4", frames=n, options=opts), plugin="FFMPEG")
    view = view_transform(m.shapes(frame_times(n)), opts)
    for index, points in shrinking.points.items():
        assert_no_dot(video[index] / 255.0, view.apply(np.array(points)), shrinking.stroke_px(view.scale))
