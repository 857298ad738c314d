"""Tests for Morph.save / shapemorph.io.save: the Python twin of ``shapemorph morph -o``."""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET

import numpy as np
import pytest

import shapemorph
from shapemorph.cli import main
from shapemorph.errors import InputFileError
from shapemorph.examples import example_path
from shapemorph.io.render import RenderOptions
from shapemorph.io.save import MorphFrames

SVG = "{http://www.w3.org/2000/svg}"


@pytest.fixture(scope="module")
def star_heart() -> shapemorph.Morph:
    return shapemorph.morph(shapemorph.read(example_path("star")), shapemorph.read(example_path("heart")))


@pytest.mark.parametrize(("name", "magic"), [("m.json", b"{"), ("m.svg", b"<?xml"), ("m.gif", b"GIF89a"),
                                             ("m.apng", b"\x89PNG"), ("m.png", b"\x89PNG"),
                                             ("m.mp4", b"ftyp"), ("m.html", b"<!DOCTYPE html>"),
                                             ("m.lottie.json", b'{"v":'), ("m.lottie", b"PK\x03\x04")])
def test_format_from_the_extension(star_heart, tmp_path, name, magic):
    pytest.importorskip("PIL")
    if name.endswith(".mp4"):
        pytest.importorskip("imageio_ffmpeg")
    out = star_heart.save(tmp_path / name, frames=4, size=(64, 48))
    assert out == tmp_path / name
    head = out.read_bytes()[:16]
    assert magic in head
    assert [p.name for p in tmp_path.iterdir()] == [name]  # nothing else left behind


def test_png_frames_folder(star_heart, tmp_path):
    pytest.importorskip("PIL")
    out = star_heart.save(f"{tmp_path}/frames/", frames=3, size=(20, 20))
    assert sorted(p.name for p in out.iterdir()) == ["frame_0000.png", "frame_0001.png", "frame_0002.png"]


def test_the_same_file_as_the_command_line(star_heart, tmp_path):
    """Same options by the same names, same defaults: byte-identical outputs."""
    api = star_heart.save(tmp_path / "api.svg", frames=9, size=(120, 90), fill="#ff8800", stroke="black",
                          stroke_width=2, background="#eeeeee")
    assert main(["morph", example_path("star"), example_path("heart"), "-o", str(tmp_path / "cli.svg"),
                 "--frames", "9", "--size", "120x90", "--fill", "#ff8800", "--stroke", "black",
                 "--stroke-width", "2", "--background", "#eeeeee", "--quiet"]) == 0
    assert api.read_bytes() == (tmp_path / "cli.svg").read_bytes()
    for name, extra in (("d.json", []), ("e.html", ["--fps", "12", "--easing", "ease-in-out", "--loop", "pingpong"])):
        kwargs = {"fps": 12.0, "easing": "ease-in-out", "loop": "pingpong"} if extra else {}
        star_heart.save(tmp_path / f"api-{name}", **kwargs)
        assert main(["morph", example_path("star"), example_path("heart"), "-o", str(tmp_path / f"cli-{name}"),
                     "--quiet", *extra]) == 0
        assert (tmp_path / f"api-{name}").read_bytes() == (tmp_path / f"cli-{name}").read_bytes()


def test_keywords_override_options_and_defaults_match(star_heart, tmp_path):
    root = ET.parse(star_heart.save(tmp_path / "a.svg", frames=2, options=RenderOptions(size=(50, 50), fill="red"),
                                    size=(80, 40))).getroot()
    assert (root.get("width"), root.get("height")) == ("160", "40")  # 2 frames of 80 x 40
    assert {p.get("fill") for p in root.iter(f"{SVG}path")} == {"#ff0000"}
    doc = json.loads(star_heart.save(tmp_path / "d.json").read_text())
    assert len(doc["frames"]) == 11  # the CLI's default for data and filmstrips
    assert len(json.loads(star_heart.save(tmp_path / "l.lottie.json").read_text())["layers"]) == 2
    assert json.loads((tmp_path / "l.lottie.json").read_text())["op"] == 50  # animations: 50 frames


def test_duration_frames_and_limits(star_heart, tmp_path):
    doc = json.loads(star_heart.save(tmp_path / "a.lottie.json", duration=2.0, fps=10).read_text())
    assert doc["op"] == 20
    with pytest.raises(ValueError, match="either frames or duration"):
        star_heart.save(tmp_path / "b.gif", frames=3, duration=1.0)
    with pytest.raises(ValueError, match="raise the limit"):
        star_heart.save(tmp_path / "c.json", frames=20_001, max_frames=20_000)
    with pytest.raises(InputFileError, match=r"d.xyz: unsupported output \(extension .\.xyz.\)"):
        star_heart.save(tmp_path / "d.xyz")
    assert list(tmp_path.iterdir()) == [tmp_path / "a.lottie.json"]


def test_json_times_are_the_fractions_i_over_n_minus_1_and_the_frames_are_taken_there(star_heart, tmp_path):
    """0.3, not np.linspace's 0.30000000000000004: the double nearest to i / (n - 1), as a reader computes it."""
    for n in (6, 11, 21):
        text = star_heart.save(tmp_path / f"m{n}.json", frames=n).read_text()
        doc = json.loads(text)
        assert [f["t"] for f in doc["frames"]] == [i / (n - 1) for i in range(n)]
        assert "000000000" not in "".join(repr(f["t"]) for f in doc["frames"])
        k = round(0.6 * (n - 1))  # t = 0.6 (np.linspace: 0.6000000000000001 at n = 6, 11 and 21)
        assert doc["frames"][k]["t"] == 0.6
        np.testing.assert_array_equal(np.array(doc["frames"][k]["contours"][0]), star_heart.frames([0.6])[0])


def test_frames_are_computed_chunk_by_chunk(star_heart):
    ts = np.linspace(0.0, 1.0, 150)
    calls = []
    real = star_heart.shapes

    class Spy:
        n_vertices = star_heart.n_vertices

        def shapes(self, t):
            calls.append(len(t))
            return real(t)

    frames = MorphFrames(Spy(), ts, chunk=64)
    assert len(frames) == 150 and calls == []  # nothing computed up front
    got = [f.contours[0] for f in frames]
    assert calls == [64, 64, 22]
    np.testing.assert_array_equal(got[149], real([1.0])[0].contours[0])
    np.testing.assert_array_equal(frames[-1].contours[0], got[-1])
    assert len(frames[10:20]) == 10


def test_input_paints_are_blended_from_source_to_target_unless_overridden(tmp_path):
    from shapemorph.shape import Paint, as_shape

    a = np.linspace(0.0, 2.0 * np.pi, 40, endpoint=False)
    red = as_shape(np.c_[np.cos(a), np.sin(a)], paints=[Paint(fill=(1.0, 0.0, 0.0, 1.0), stroke=(0.0, 0.0, 0.0, 1.0),
                                                             stroke_width=0.1)])
    blue = as_shape(np.c_[2 * np.cos(a), np.sin(a)], paints=[Paint(fill=(0.0, 0.0, 1.0, 1.0),
                                                                   stroke=(0.0, 0.0, 0.0, 1.0), stroke_width=0.3)])
    m = shapemorph.morph(red, blue)
    root = ET.parse(m.save(tmp_path / "p.svg", frames=3, size=(100, 100))).getroot()
    paths = list(root.iter(f"{SVG}path"))
    assert [p.get("fill") for p in paths] == ["#ff0000", "#800080", "#0000ff"]
    widths = [float(p.get("stroke-width")) for p in paths]
    assert widths[0] < widths[1] < widths[2]  # the inputs' widths (shape units), blended, in pixels
    root = ET.parse(m.save(tmp_path / "o.svg", frames=3, size=(100, 100), fill="#00ff00", stroke="none")).getroot()
    assert {(p.get("fill"), p.get("stroke")) for p in root.iter(f"{SVG}path")} == {("#00ff00", None)}
    pytest.importorskip("PIL")
    from PIL import Image

    gif = m.save(tmp_path / "p.gif", frames=3, size=(100, 100), stroke="none")
    with Image.open(gif) as im:
        im.seek(1)
        centre = im.convert("RGB").getpixel((50, 50))
    assert centre == (128, 0, 128)  # the middle frame's blended fill, in the pixels too


def seconds_shown(path, page) -> float:
    """How long one cycle of the animation at ``path`` lasts, as its players are told."""
    name = path.name
    if name.endswith((".gif", ".apng")):
        from PIL import Image, ImageSequence

        with Image.open(path) as im:
            return sum(frame.info["duration"] for frame in ImageSequence.Iterator(im)) / 1000.0
    if name.endswith(".mp4"):
        import imageio.v3 as iio

        return iio.immeta(path, plugin="FFMPEG")["duration"]
    if name.endswith(".svg"):
        durations = {a.get("dur") for a in ET.parse(path).getroot().iter(f"{SVG}animate")}
        (dur,) = durations
        return float(dur.rstrip("s"))
    if name.endswith(".lottie.json"):
        doc = json.loads(path.read_text())
        return (doc["op"] - doc["ip"]) / doc["fr"]
    page.set_content(path.read_text())  # the HTML player
    return page.evaluate("window.shapemorph.seconds()")


@pytest.mark.parametrize(("frames", "loop"), [(50, "forward"), (8, "pingpong"), (9, "pingpong")])
def test_every_animation_of_n_frames_lasts_n_over_fps(star_heart, tmp_path, chromium_page, frames, loop):
    pytest.importorskip("imageio_ffmpeg")
    names = ["m.gif", "m.apng", "m.mp4", "m.svg", "m.lottie.json", "m.html"]
    shown = {}
    for name in names:
        out = star_heart.save(tmp_path / name, frames=frames, fps=25, loop=loop, size=(32, 32), animate=name == "m.svg")
        shown[name] = seconds_shown(out, chromium_page)
    assert shown == pytest.approx(dict.fromkeys(names, frames / 25), abs=1e-9)  # each frame shown 1 / fps
    again = star_heart.save(tmp_path / "d.svg", duration=2.0, fps=25, loop=loop, size=(32, 32), animate=True)
    assert seconds_shown(again, chromium_page) == pytest.approx(2.0)  # --duration 2: 50 frames, 2 s


def test_options_the_format_ignores_are_warned_about(star_heart, tmp_path, recwarn):
    import warnings

    from shapemorph.errors import ShapemorphWarning

    warnings.simplefilter("always", ShapemorphWarning)
    star_heart.save(tmp_path / "a.json", animate=True, frames=3)
    star_heart.save(tmp_path / "b.lottie.json", animate=True, frames=3, size=(32, 32))
    star_heart.save(tmp_path / "c.svg", fmt="json", frames=3)
    star_heart.save(tmp_path / "d.gif", animate=True, frames=3, size=(32, 32))
    said = [str(w.message).replace(str(tmp_path) + "/", "") for w in recwarn if w.category is ShapemorphWarning]
    assert said == ["a.json: animate (--animate) only applies to SVG output; ignored for JSON",
                    "b.lottie.json: animate (--animate) only applies to SVG output; ignored for Lottie",
                    "c.svg: written as JSON (--to json), though its extension says SVG",
                    "d.gif: animate (--animate) only applies to SVG output; ignored for GIF"]  # each said once
    assert json.loads((tmp_path / "c.svg").read_text())["frames"]


def test_a_wrong_keyword_names_the_public_method(star_heart, tmp_path):
    with pytest.raises(TypeError, match=r"^Morph\.save\(\) got an unexpected keyword argument 'frame' "
                                        r"\(did you mean 'frames'\?\); it takes frames, duration, fmt, "):
        star_heart.save(tmp_path / "m.gif", frame=5)
    with pytest.raises(TypeError, match=r"^Morph\.save\(\) got an unexpected keyword argument 'colour'; it takes"):
        star_heart.save(tmp_path / "m.gif", colour="red")
    assert list(tmp_path.iterdir()) == []
