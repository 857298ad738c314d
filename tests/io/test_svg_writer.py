"""Tests for shapemorph.io.svg_writer: filmstrip and SMIL-animated SVG."""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from shapemorph.errors import InputFileError
from shapemorph.io.render import RenderOptions, frame_times, view_transform
from shapemorph.io.svg_writer import write_animated_svg, write_svg_filmstrip

SVG = "{http://www.w3.org/2000/svg}"


def circle(n: int, r: float, *, clockwise: bool = False) -> np.ndarray:
    a = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    return r * np.c_[np.cos(a), -np.sin(a) if clockwise else np.sin(a)]


def square(n: int, half: float) -> np.ndarray:
    c = circle(n, 1.0)
    return half * c / np.abs(c).max(axis=1, keepdims=True)


def ring_to_square(n_frames: int = 6):
    """A ring (outer CCW, hole CW) morphing linearly into a square with a bigger hole."""
    ts = frame_times(n_frames)
    src = [circle(48, 1.0), circle(48, 0.4, clockwise=True)]
    tgt = [square(48, 1.3), circle(48, 0.6, clockwise=True)]
    frames = [[(1 - t) * a + t * b for a, b in zip(src, tgt)] for t in ts]
    return frames, [False, True], ts


def numbers(d: str) -> np.ndarray:
    return np.array([float(v) for v in re.findall(r"-?\d+(?:\.\d+)?", d)]).reshape(-1, 2)


def subpaths(d: str) -> list[np.ndarray]:
    return [numbers(p) for p in re.findall(r"M[^M]*", d)]


def inside_evenodd(x: float, y: float, polygons: list[np.ndarray]) -> bool:
    inside = False
    for poly in polygons:
        for (xa, ya), (xb, yb) in zip(poly, np.roll(poly, -1, axis=0)):
            if (ya > y) != (yb > y) and x < xa + (y - ya) * (xb - xa) / (yb - ya):
                inside = not inside
    return inside


def test_filmstrip_structure_and_coordinates(tmp_path):
    frames, holes, ts = ring_to_square(6)
    opts = RenderOptions(size=(120, 100))
    out = write_svg_filmstrip(tmp_path / "strip.svg", frames, holes, ts, options=opts)
    assert out == tmp_path / "strip.svg"
    root = ET.parse(out).getroot()
    assert root.tag == f"{SVG}svg"
    assert (root.get("width"), root.get("height"), root.get("viewBox")) == ("720", "100", "0 0 720 100")
    paths = root.findall(f".//{SVG}path[@class='frame']")
    assert len(paths) == 6
    group = root.find(f".//{SVG}g[@id='frames']")
    assert group.get("fill-rule") == "evenodd" and group.get("fill") == opts.fill
    np.testing.assert_allclose([float(p.get("data-t")) for p in paths], ts, atol=1e-6)

    view = view_transform(frames, opts)  # one scale for all frames
    for i in (0, 5):
        parts = subpaths(paths[i].get("d"))
        assert len(parts) == 2
        for part, contour in zip(parts, frames[i]):
            expected = view.apply(contour) + [120 * i, 0]
            np.testing.assert_allclose(part, expected, atol=0.006)
    # y is flipped: the source's top point (max y) has the smallest row
    first = subpaths(paths[0].get("d"))[0]
    assert first[np.argmax(frames[0][0][:, 1]), 1] == pytest.approx(first[:, 1].min())


def test_filmstrip_hole_is_a_hole(tmp_path):
    frames, holes, ts = ring_to_square(3)
    opts = RenderOptions(size=(100, 100))
    root = ET.parse(write_svg_filmstrip(tmp_path / "s.svg", frames, holes, ts, options=opts)).getroot()
    d = root.findall(f".//{SVG}path[@class='frame']")[0].get("d")
    parts = subpaths(d)
    assert not inside_evenodd(50.0, 50.0, parts)  # centre of the ring
    assert inside_evenodd(50.0, 50.0 - 0.7 * view_transform(frames, opts).scale, parts)  # in the ring body
    assert root.find(f".//{SVG}g[@fill-rule='evenodd']") is not None


def test_filmstrip_wraps_into_rows(tmp_path):
    frames, holes, ts = ring_to_square(19)
    opts = RenderOptions(size=(50, 40))
    root = ET.parse(write_svg_filmstrip(tmp_path / "s.svg", frames, holes, ts, options=opts)).getroot()
    assert (root.get("width"), root.get("height")) == ("400", "120")  # 8 columns, 3 rows
    paths = root.findall(f".//{SVG}path[@class='frame']")
    assert len(paths) == 19
    last = numbers(paths[-1].get("d"))
    assert 100 <= last[:, 0].min() and last[:, 0].max() <= 150  # column 2
    assert 80 <= last[:, 1].min() and last[:, 1].max() <= 120  # row 2


def test_filmstrip_background_and_stroke(tmp_path):
    frames, holes, ts = ring_to_square(2)
    opts = RenderOptions(size=(64, 64), background="transparent", stroke="#000", stroke_width=2, fill="red")
    root = ET.parse(write_svg_filmstrip(tmp_path / "s.svg", frames, holes, ts, options=opts)).getroot()
    assert root.find(f"{SVG}rect") is None
    group = root.find(f".//{SVG}g[@id='frames']")
    assert (group.get("stroke"), group.get("stroke-width"), group.get("fill")) == ("#000", "2", "red")
    opaque = ET.parse(write_svg_filmstrip(tmp_path / "o.svg", frames, holes, ts,
                                          options=RenderOptions(background="#eeeeee"))).getroot()
    assert opaque.find(f"{SVG}rect").get("fill") == "#eeeeee"


def test_animated_svg(tmp_path):
    frames, holes, ts = ring_to_square(7)
    opts = RenderOptions(size=(100, 80), fps=12)
    out = write_animated_svg(tmp_path / "anim.svg", frames, holes, ts, options=opts)
    root = ET.parse(out).getroot()
    shapes = root.findall(f".//{SVG}path")
    assert len(shapes) == 1 and shapes[0].get("id") == "shape"
    assert shapes[0].get("fill-rule") == "evenodd"
    anim = shapes[0].find(f"{SVG}animate")
    assert anim is not None
    assert anim.get("attributeName") == "d" and anim.get("repeatCount") == "indefinite"
    values = anim.get("values").split(";")
    assert len(values) == 7
    key_times = [float(k) for k in anim.get("keyTimes").split(";")]
    np.testing.assert_allclose(key_times, np.linspace(0, 1, 7), atol=1e-6)
    assert float(anim.get("dur").rstrip("s")) == pytest.approx(6 / 12)
    assert values[0] == shapes[0].get("d")
    # identical command structure in every value, so browsers interpolate
    skeleton = {re.sub(r"-?\d+(?:\.\d+)?", "#", v) for v in values}
    assert len(skeleton) == 1
    view = view_transform(frames, opts)
    for value, frame in ((values[0], frames[0]), (values[-1], frames[-1])):
        for part, contour in zip(subpaths(value), frame):
            np.testing.assert_allclose(part, view.apply(contour), atol=0.006)


def test_svg_writers_are_atomic(tmp_path):
    frames, holes, ts = ring_to_square(5)
    for writer in (write_svg_filmstrip, write_animated_svg):
        target = tmp_path / f"{writer.__name__}.svg"
        target.write_text("keep me")

        def interrupt(done, total):
            if done == 3:
                raise KeyboardInterrupt

        with pytest.raises(KeyboardInterrupt):
            writer(target, frames, holes, ts, progress=interrupt)
        assert target.read_text() == "keep me"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["write_animated_svg.svg", "write_svg_filmstrip.svg"]


def test_svg_progress_and_bad_paths(tmp_path):
    frames, holes, ts = ring_to_square(4)
    calls = []
    write_animated_svg(tmp_path / "a.svg", frames, holes, ts, progress=lambda d, t: calls.append((d, t)))
    assert calls == [(1, 4), (2, 4), (3, 4), (4, 4)]
    with pytest.raises(InputFileError, match="does not exist"):
        write_svg_filmstrip(tmp_path / "missing" / "s.svg", frames, holes, ts)
    with pytest.raises(InputFileError, match="folder"):
        write_animated_svg(tmp_path, frames, holes, ts)
    assert not Path(tmp_path / "missing").exists()
