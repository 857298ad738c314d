"""``shapemorph align``: both outlines on common vertices, checked with shapely and by CSS in Chromium."""

from __future__ import annotations

import json
import re
import subprocess
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pytest

import shapemorph
from shapemorph.cli import main
from shapemorph.errors import InputFileError
from shapemorph.examples import example_path
from shapemorph.io.aligned_writer import aligned_pair, write_aligned
from shapemorph.shape import as_shape

shapely = pytest.importorskip("shapely")

SVG = "{http://www.w3.org/2000/svg}"


def cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "shapemorph.cli", *args], capture_output=True, text=True)


def numbers(d: str) -> np.ndarray:
    return np.array([float(v) for v in re.findall(r"-?\d+(?:\.\d+)?(?:e-?\d+)?", d)])


def commands(d: str) -> list[str]:
    return re.findall(r"[A-Za-z]", d)


def circle(n: int, r: float, cx: float = 0.0) -> np.ndarray:
    a = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    return np.c_[cx + r * np.cos(a), r * np.sin(a)]


def test_json_pair_has_common_vertices_on_the_original_outlines(tmp_path):
    out = tmp_path / "aligned.json"
    proc = cli("align", example_path("star"), example_path("heart"), "-o", str(out))
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr.strip() == f"wrote {out}"
    doc = json.loads(out.read_text())
    (src,), (dst,) = doc["source"]["contours"], doc["target"]["contours"]
    assert len(src) == len(dst) > 60
    assert doc["closed"] == [True] and doc["holes"] == [False] and doc["size"] == [512, 512]
    for pts, name in ((src, "star"), (dst, "heart")):
        original = shapely.Polygon(shapemorph.read(example_path(name)).contours[0])
        resampled = shapely.Polygon(pts)
        assert original.symmetric_difference(resampled).area < 1e-9 * original.area  # the same outline
        assert max(original.exterior.distance(shapely.Point(p)) for p in pts) < 1e-9  # every vertex on it
    # vertex k corresponds: it is the morph's own correspondence (frames at t = 0 and t = 1)
    m = shapemorph.morph(shapemorph.read(example_path("star")), shapemorph.read(example_path("heart")))
    a, b = aligned_pair(m)
    np.testing.assert_allclose(src, a.contours[0], atol=1e-12)
    np.testing.assert_allclose(dst, b.contours[0], atol=1e-12)
    ds, dt = doc["path_data"]["source"][0], doc["path_data"]["target"][0]
    assert commands(ds) == commands(dt) and len(numbers(ds)) == len(numbers(dt)) == 2 * len(src)


def test_svg_pair_holes_and_parts_share_the_command_structure(tmp_path):
    src = as_shape([circle(48, 1.0), circle(24, 0.4)[::-1], circle(24, 0.3, 2.5)])
    dst = as_shape([circle(64, 1.2, 0.3), circle(32, 0.6, 0.3)[::-1]])
    out = write_aligned(tmp_path / "a.svg", shapemorph.morph(src, dst))
    root = ET.parse(out).getroot()
    assert (root.get("width"), root.get("height")) == ("1024", "512")
    source = root.findall(f".//{SVG}g[@id='source']/{SVG}path")
    target = root.findall(f".//{SVG}g[@id='target']/{SVG}path")
    assert [p.get("id") for p in source] == ["source-0"] and [p.get("id") for p in target] == ["target-0"]
    ds, dt = source[0].get("d"), target[0].get("d")
    assert commands(ds) == commands(dt) and numbers(ds).size == numbers(dt).size
    assert commands(ds).count("M") == 3  # the ring, its hole, and the part that vanishes into a point
    assert source[0].get("fill-rule") == "nonzero"


def test_a_contour_that_is_a_point_on_one_side_keeps_its_commands_and_draws_nothing(tmp_path, shrinking):
    root = ET.parse(write_aligned(tmp_path / "a.svg", shrinking.morph, shrinking.options)).getroot()
    pairs = zip(root.findall(f".//{SVG}g[@id='source']/{SVG}path"), root.findall(f".//{SVG}g[@id='target']/{SVG}path"))
    hidden = 0
    for source, target in pairs:
        assert commands(source.get("d")) == commands(target.get("d"))  # CSS still blends the pair
        for path in (source, target):
            if path.get("fill") != "none":  # closed outlines: butt caps, so that a point shows no dot
                assert path.get("stroke") is None or path.get("stroke-linecap") == "butt"
            elif np.ptp(numbers(path.get("d")).reshape(-1, 2), axis=0).max() == 0:  # a curve shrunk to a point
                assert path.get("stroke") is None
                hidden += 1
    ends = shrinking.morph.shapes([0.0, 1.0])
    assert hidden == sum(not closed and np.ptp(c, axis=0).max() == 0 for s in ends for c, closed in zip(s.contours, s.closed))


def test_bad_outputs_are_refused_before_any_work(tmp_path):
    for name, message in (("a.gif", "written as .json or .svg, not '.gif'"), ("missing/a.svg", "does not exist")):
        proc = cli("align", example_path("star"), example_path("heart"), "-o", str(tmp_path / name))
        assert proc.returncode == 1 and proc.stderr.count("\n") == 1 and message in proc.stderr
    with pytest.raises(InputFileError):
        write_aligned(tmp_path / "b.png", shapemorph.morph(circle(8, 1.0), circle(9, 2.0)))
    assert list(tmp_path.iterdir()) == []


def test_css_blends_the_pair_vertex_by_vertex_in_chromium(tmp_path, chromium_page):
    """The browser's own ``d`` interpolation of the two paths lands halfway between matching vertices."""
    out = tmp_path / "a.svg"
    assert main(["align", example_path("star"), example_path("heart"), "-o", str(out), "--size", "300x300"]) == 0
    root = ET.parse(out).getroot()
    ds = root.find(f".//{SVG}path[@id='source-0']").get("d")
    dt = root.find(f".//{SVG}path[@id='target-0']").get("d")
    page = out.read_text().split("?>", 1)[1].replace(
        "</svg>", f"<style>#source-0 {{ animation: m 2s linear -1s paused; }} "
                  f"@keyframes m {{ from {{ d: path('{ds}'); }} to {{ d: path('{dt}'); }} }}</style></svg>")
    chromium_page.set_content(f"<!DOCTYPE html><html><body style='margin:0'>{page}</body></html>")
    shown = chromium_page.evaluate("getComputedStyle(document.getElementById('source-0')).d")
    assert shown.startswith("path(")
    np.testing.assert_allclose(numbers(shown), 0.5 * (numbers(ds) + numbers(dt)), atol=0.01)
