"""The command line end to end on real formats: SVG, images and fonts in; animations out."""

import json
import subprocess
import sys

import numpy as np
import pytest

from shapemorph.cli import main
from shapemorph.examples import example_path


def run(*args):
    """Run the CLI in a subprocess, as a user would: for what it prints and its exit code."""
    r = subprocess.run([sys.executable, "-m", "shapemorph.cli", *map(str, args)], capture_output=True, text=True)
    return r.returncode, r.stdout, r.stderr


def written(*args) -> None:
    """Run the CLI in-process, for what it writes: it must succeed (its messages are in the captured stderr)."""
    assert main([str(a) for a in args]) == 0


@pytest.fixture
def svg_pair(tmp_path):
    a = tmp_path / "a.svg"
    a.write_text(
        '<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100">'
        '<path d="M10 90 L50 10 L90 90 Q50 60 10 90 Z"/></svg>'
    )
    b = tmp_path / "b.svg"
    b.write_text(
        '<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100">'
        '<g transform="translate(50 50) rotate(20)"><rect x="-30" y="-20" width="60" height="40" rx="6"/></g></svg>'
    )
    return a, b


def test_svg_to_json_keeps_units_and_y_up(tmp_path, svg_pair):
    a, b = svg_pair
    out = tmp_path / "m.json"
    written("morph", a, b, "-o", out, "--frames", "3", "-q")
    first = np.array(json.loads(out.read_text())["frames"][0]["contours"][0])
    # The triangle's apex (SVG y = 10, near the top) has the largest y in a y-up frame.
    apex = first[np.argmax(first[:, 1])]
    assert abs(apex[0] - 50) < 1 and abs(apex[1] - 90) < 1


@pytest.mark.parametrize("ext", ["gif", "apng", "mp4", "html", "svg"])
def test_every_output_format_from_the_command_line(tmp_path, svg_pair, ext):
    a, b = svg_pair
    out = tmp_path / f"m.{ext}"
    written("morph", a, b, "-o", out, "--frames", "8", "--size", "96x64", "-q")
    assert out.stat().st_size > 100
    if ext == "gif":
        from PIL import Image

        im = Image.open(out)
        assert im.size == (96, 64) and im.n_frames >= 2


def test_png_frames_folder_and_filmstrip_figure(tmp_path):
    folder = tmp_path / "frames"
    fig = tmp_path / "strip.png"
    written("morph", example_path("star"), example_path("heart"), "-o", f"{folder}/", "--frames", "5",
            "--size", "64x64", "--filmstrip", fig, "-q")
    assert len(list(folder.glob("*.png"))) == 5
    assert fig.stat().st_size > 1000


def test_image_input(tmp_path):
    from PIL import Image, ImageDraw

    for name, box in [("disc.png", (40, 40, 160, 160)), ("oval.png", (20, 60, 180, 140))]:
        im = Image.new("L", (200, 200), 255)
        ImageDraw.Draw(im).ellipse(box, fill=0)
        im.save(tmp_path / name)
    out = tmp_path / "m.json"
    written("morph", tmp_path / "disc.png", tmp_path / "oval.png", "-o", out, "-q")
    frames = json.loads(out.read_text())["frames"]
    disc = np.array(frames[0]["contours"][0])
    r = np.hypot(*(disc - disc.mean(0)).T)
    assert abs(r.mean() - 60) < 2 and r.std() < 1.5


def test_invert_takes_the_other_class_of_pixels_and_the_help_and_warning_say_so(tmp_path):
    from PIL import Image, ImageDraw

    im = Image.new("L", (200, 150), 0)
    ImageDraw.Draw(im).rectangle([50, 40, 150, 110], fill=255)  # a white rectangle on black
    path = tmp_path / "inv.png"
    im.save(path)
    code, out, err = run("features", path)
    assert code == 0, err
    # The rectangle's four corners, within a pixel, and one line saying the light pixels were taken.
    corners = np.array(json.loads(out)["points"])
    np.testing.assert_allclose(np.sort(corners[:, 0]), [50, 50, 151, 151], atol=1.0)
    np.testing.assert_allclose(np.sort(corners[:, 1]), [39, 39, 110, 110], atol=1.0)
    assert err.splitlines() == [f"shapemorph: warning: {path}: traced by brightness; the shape is the light pixels, "
                                "as the dark ones cover 100 % of the border (--invert takes the dark ones)"]
    code, out, err = run("features", path, "--invert")
    assert code == 0, err
    corners = np.array(json.loads(out)["points"])  # the black surround: the image's corners
    np.testing.assert_allclose(np.sort(corners[:, 0]), [0.5, 0.5, 199.5, 199.5], atol=1.0)
    assert "the shape is the dark pixels, as --invert asks" in err.splitlines()[0]
    code, helptext, _ = run("features", "--help")
    flat = " ".join(helptext.split())
    assert "light on a dark background" not in flat
    assert "--invert images: take as the shape the other class of pixels than the automatic choice" in flat


def test_font_glyph_input(tmp_path):
    from fontTools.fontBuilder import FontBuilder
    from fontTools.pens.ttGlyphPen import TTGlyphPen

    fb = FontBuilder(1000, isTTF=True)
    fb.setupGlyphOrder([".notdef", "A", "B"])
    fb.setupCharacterMap({ord("A"): "A", ord("B"): "B"})
    glyphs = {}
    for name, pts in [(".notdef", [(0, 0), (10, 0), (10, 10)]),
                      ("A", [(100, 0), (500, 700), (900, 0)]),
                      ("B", [(100, 0), (800, 0), (800, 700), (100, 700)])]:
        pen = TTGlyphPen(None)
        pen.moveTo(pts[0])
        for p in pts[1:]:
            pen.lineTo(p)
        pen.closePath()
        glyphs[name] = pen.glyph()
    fb.setupGlyf(glyphs)
    fb.setupHorizontalMetrics({n: (1000, 0) for n in glyphs})
    fb.setupHorizontalHeader(ascent=800, descent=-200)
    fb.setupNameTable({"familyName": "Test", "styleName": "Regular"})
    fb.setupOS2()
    fb.setupPost()
    font = tmp_path / "t.ttf"
    fb.save(str(font))
    out = tmp_path / "m.json"
    written("morph", f"{font}:A", f"{font}:B", "-o", out, "--frames", "3", "-q")
    first = np.array(json.loads(out.read_text())["frames"][0]["contours"][0])
    assert np.isclose(first[:, 1].max(), 700) and np.isclose(first[:, 1].min(), 0)
    code, _, err = run("morph", f"{font}:Z", f"{font}:B", "-o", out)
    assert code == 1 and "Z" in err and "Traceback" not in err
