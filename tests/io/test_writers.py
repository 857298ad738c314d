"""Tests for shapemorph.io.writers: format choice, dispatch and errors."""

from __future__ import annotations

import os

import numpy as np
import pytest

from shapemorph.errors import InputFileError, InvalidShapeError, ShapemorphWarning
from shapemorph.io.render import RenderOptions, frame_times
from shapemorph.io.writers import SUPPORTED_OUTPUTS, output_format, output_name, write_frames
from shapemorph.shape import Shape

pytest.importorskip("PIL")


def circle(n: int, r: float, *, clockwise: bool = False) -> np.ndarray:
    a = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    return r * np.c_[np.cos(a), -np.sin(a) if clockwise else np.sin(a)]


def ring_frames(n_frames: int = 4):
    ts = frame_times(n_frames)
    frames = [[circle(32, 1.0 + 0.5 * t), circle(32, 0.4, clockwise=True)] for t in ts]
    for frame in frames:
        for c in frame:
            c.setflags(write=False)  # writers must not modify their input
    return [Shape(tuple(f), (False, True), (-1, 0)) for f in frames], [False, True], ts


SMALL = RenderOptions(size=(32, 24))


def test_supported_outputs_pinned():
    assert SUPPORTED_OUTPUTS == (".apng", ".gif", ".html", ".json", ".lottie", ".lottie.json", ".mp4", ".png", ".svg",
                                 "folder/")


@pytest.mark.parametrize(
    "name, fmt, expected",
    [
        ("a.svg", None, "svg"),
        ("a.SVG", None, "svg"),
        ("a.gif", None, "gif"),
        ("a.apng", None, "apng"),
        ("a.png", None, "apng"),
        ("a.mp4", None, "mp4"),
        ("a.html", None, "html"),
        ("a.htm", None, "html"),
        ("frames/", None, "frames"),
        ("a.bin", "gif", "gif"),
        ("a.gif", ".mp4", "mp4"),
        ("a.gif", "png", "apng"),
        ("out", "folder", "frames"),
    ],
)
def test_output_format(name, fmt, expected):
    assert output_format(name, fmt) == expected


def test_existing_folder_means_png_frames(tmp_path):
    assert output_format(tmp_path) == "frames"
    assert output_format(str(tmp_path) + os.sep) == "frames"


@pytest.mark.parametrize("name, fmt", [("a.bmp", None), ("noext", None), ("a.gif", "tiff")])
def test_unknown_format_lists_the_supported_ones(name, fmt):
    with pytest.raises(InputFileError) as err:
        output_format(name, fmt)
    message = str(err.value)
    assert name in message and "\n" not in message
    for ext in SUPPORTED_OUTPUTS:
        assert ext in message


def test_json_is_left_to_the_caller():
    with pytest.raises(InputFileError, match="JSON"):
        output_format("morph.json")
    with pytest.raises(InputFileError, match="JSON"):
        output_format("x.gif", "json")


MAGIC = {
    "a.svg": lambda b: b.startswith(b"<?xml") and b"<svg" in b and b"<animate" not in b,
    "a.gif": lambda b: b[:6] == b"GIF89a",
    "a.apng": lambda b: b[:8] == b"\x89PNG\r\n\x1a\n" and b"acTL" in b[:200],
    "a.png": lambda b: b[:8] == b"\x89PNG\r\n\x1a\n" and b"acTL" in b[:200],
    "a.mp4": lambda b: b[4:8] == b"ftyp",
    "a.html": lambda b: b.startswith(b"<!DOCTYPE html>"),
}


@pytest.mark.parametrize("name", sorted(MAGIC))
def test_write_frames_dispatches_by_extension(tmp_path, name):
    if name.endswith(".mp4"):
        pytest.importorskip("imageio_ffmpeg")
    frames, holes, ts = ring_frames()
    calls = []
    out = write_frames(str(tmp_path / name), frames, ts, options=SMALL, progress=lambda d, t: calls.append((d, t)))
    assert out == tmp_path / name
    assert MAGIC[name](out.read_bytes())
    assert calls == [(1, 4), (2, 4), (3, 4), (4, 4)]
    assert sorted(p.name for p in tmp_path.iterdir()) == [name]


def test_write_frames_animated_svg_and_explicit_format(tmp_path):
    frames, holes, ts = ring_frames()
    out = write_frames(tmp_path / "a.svg", frames, ts, options=SMALL, animate=True)
    assert b"<animate " in out.read_bytes()
    out = write_frames(tmp_path / "anim.bin", frames, ts, fmt="gif", options=SMALL)
    assert out.read_bytes()[:6] == b"GIF89a"


def test_write_frames_png_folder(tmp_path):
    frames, holes, ts = ring_frames(3)
    out = write_frames(str(tmp_path / "frames") + "/", frames, ts, options=SMALL)
    assert out == tmp_path / "frames"
    assert sorted(p.name for p in out.iterdir()) == ["frame_0000.png", "frame_0001.png", "frame_0002.png"]
    existing = tmp_path / "again"
    existing.mkdir()
    write_frames(existing, frames, ts, options=SMALL)
    assert len(list(existing.iterdir())) == 3


@pytest.mark.parametrize("name", ["a.svg", "a.gif", "a.apng", "a.mp4", "a.html", "sub/"])
def test_missing_folder_is_an_input_file_error(tmp_path, name):
    frames, holes, ts = ring_frames(2)
    with pytest.raises(InputFileError, match="does not exist"):
        write_frames(f"{tmp_path}/missing/{name}", frames, ts, options=SMALL)
    assert list(tmp_path.iterdir()) == []


def test_inconsistent_input_is_rejected_before_writing(tmp_path):
    frames, holes, ts = ring_frames(3)
    with pytest.raises(InvalidShapeError):
        write_frames(tmp_path / "a.gif", [frames[0], Shape(frames[1].contours[:1], (False,), (-1,))], ts[:2],
                     options=SMALL)
    with pytest.raises(InvalidShapeError):
        write_frames(tmp_path / "a.svg", frames, ts[:2], options=SMALL)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(("fmt", "name"), [
    (None, "out.svg"), ("svg", "out.svg"), ("json", "out.json"), ("gif", "out.gif"), ("apng", "out.apng"),
    ("png", "out.png"), (".mp4", "out.mp4"), ("html", "out.html"), ("htm", "out.htm"), ("lottie", "out.lottie.json"),
    ("dotlottie", "out.lottie"), ("frames", "out/"), ("folder", "out/"),
])
def test_an_output_is_named_for_its_format(fmt, name):
    assert output_name("out", fmt) == name
    if fmt is not None and fmt != "json":
        assert output_format(name) == output_format("x", fmt)  # the name says the format again


def test_output_name_refuses_an_unknown_format():
    with pytest.raises(InputFileError, match="unknown output format 'webm'"):
        output_name("out", "webm")


def test_options_the_format_ignores_are_warned_about(tmp_path, recwarn):
    frames, _, ts = ring_frames()
    write_frames(tmp_path / "a.gif", frames, ts, options=SMALL, animate=True)
    write_frames(tmp_path / "b.svg", frames, ts, fmt="gif", options=SMALL)
    said = [str(w.message) for w in recwarn if issubclass(w.category, ShapemorphWarning)]
    assert said == [f"{tmp_path / 'a.gif'}: animate (--animate) only applies to SVG output; ignored for GIF",
                    f"{tmp_path / 'b.svg'}: written as GIF (--to gif), though its extension says SVG"]
    assert (tmp_path / "b.svg").read_bytes()[:6] == b"GIF89a"
    recwarn.clear()
    for name, fmt, animate in (("c.svg", None, True), ("d.bin", "gif", False), ("e.png", "apng", False),
                               ("f.htm", "html", False), ("g.svg", "svg", True)):
        write_frames(tmp_path / name, frames, ts, fmt=fmt, options=SMALL, animate=animate)
    assert [w for w in recwarn if issubclass(w.category, ShapemorphWarning)] == []  # nothing ignored there
