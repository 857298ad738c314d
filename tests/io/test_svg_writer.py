"""Tests for shapemorph.io.svg_writer: filmstrip and SMIL-animated SVG."""

from __future__ import annotations

import json
import os
import re
import select
import shutil
import subprocess
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from shapemorph.errors import InputFileError
from shapemorph.io.render import RenderOptions, frame_times
from shapemorph.io.svg_writer import filmstrip_grid, write_animated_svg, write_svg_filmstrip
from shapemorph.io.view import view_transform
from shapemorph.shape import Paint, Shape

SVG = "{http://www.w3.org/2000/svg}"


def circle(n: int, r: float, *, clockwise: bool = False) -> np.ndarray:
    a = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    return r * np.c_[np.cos(a), -np.sin(a) if clockwise else np.sin(a)]


def square(n: int, half: float) -> np.ndarray:
    c = circle(n, 1.0)
    return half * c / np.abs(c).max(axis=1, keepdims=True)


def ring_to_square(n_frames: int = 6):
    """A ring (outer CCW, hole CW) morphing linearly into a square with a bigger hole: (shapes, ts)."""
    ts = frame_times(n_frames)
    src = [circle(48, 1.0), circle(48, 0.4, clockwise=True)]
    tgt = [square(48, 1.3), circle(48, 0.6, clockwise=True)]
    shapes = [Shape(tuple((1 - t) * a + t * b for a, b in zip(src, tgt)), (False, True), (-1, 0)) for t in ts]
    return shapes, ts


def numbers(d: str) -> np.ndarray:
    return np.array([float(v) for v in re.findall(r"-?\d+(?:\.\d+)?", d)]).reshape(-1, 2)


def subpaths(d: str) -> list[np.ndarray]:
    return [numbers(p) for p in re.findall(r"M[^M]*", d)]


def winding(x: float, y: float, polygons: list[np.ndarray]) -> int:
    """Winding number of the point (x, y) (pixels, y down) around closed polygons."""
    w = 0
    for poly in polygons:
        for (xa, ya), (xb, yb) in zip(poly, np.roll(poly, -1, axis=0)):
            if (ya > y) != (yb > y) and x < xa + (y - ya) * (xb - xa) / (yb - ya):
                w += 1 if yb > ya else -1
    return w


def frame_groups(root) -> list:
    return root.findall(f".//{SVG}g[@class='frame']")


def test_filmstrip_structure_and_coordinates(tmp_path):
    frames, ts = ring_to_square(6)
    opts = RenderOptions(size=(120, 100))
    out = write_svg_filmstrip(tmp_path / "strip.svg", frames, ts, options=opts)
    assert out == tmp_path / "strip.svg"
    root = ET.parse(out).getroot()
    assert root.tag == f"{SVG}svg"
    assert (root.get("width"), root.get("height"), root.get("viewBox")) == ("360", "200", "0 0 360 200")  # 3 x 2
    groups = frame_groups(root)
    assert len(groups) == 6
    np.testing.assert_allclose([float(g.get("data-t")) for g in groups], ts, atol=1e-6)
    view = view_transform(frames, opts)  # one scale for all frames
    for i in (0, 4, 5):
        (path,) = groups[i].findall(f"{SVG}path")  # the part and its hole: one compound path
        assert path.get("fill-rule") == "nonzero" and path.get("fill") == "#1f77b4"
        parts = subpaths(path.get("d"))
        assert len(parts) == 2
        for part, contour in zip(parts, frames[i].contours):
            expected = view.apply(contour) + [120 * (i % 3), 100 * (i // 3)]
            np.testing.assert_allclose(part, expected, atol=0.006)
    # y is flipped: the source's top point (max y) has the smallest row
    first = subpaths(groups[0].find(f"{SVG}path").get("d"))[0]
    assert first[np.argmax(frames[0].contours[0][:, 1]), 1] == pytest.approx(first[:, 1].min())


def test_filmstrip_hole_is_a_hole_under_nonzero(tmp_path):
    frames, ts = ring_to_square(3)
    opts = RenderOptions(size=(100, 100))
    root = ET.parse(write_svg_filmstrip(tmp_path / "s.svg", frames, ts, options=opts)).getroot()
    parts = subpaths(frame_groups(root)[0].find(f"{SVG}path").get("d"))
    assert winding(50.0, 50.0, parts) == 0  # centre of the ring
    assert winding(50.0, 50.0 - 0.7 * view_transform(frames, opts).scale, parts) != 0  # in the ring body


def test_overlapping_parts_wind_alike_so_the_overlap_stays_filled(tmp_path):
    # Two overlapping discs, the second given clockwise: nonzero must still fill their overlap.
    shape = Shape((circle(64, 1.0) - [0.5, 0], (circle(64, 1.0, clockwise=True) + [0.5, 0])), (False, False), (-1, -1))
    root = ET.parse(write_svg_filmstrip(tmp_path / "o.svg", [shape], [0.0],
                                        options=RenderOptions(size=(100, 100)))).getroot()
    (path,) = frame_groups(root)[0].findall(f"{SVG}path")
    parts = subpaths(path.get("d"))
    assert path.get("fill-rule") == "nonzero"
    assert abs(winding(50.0, 50.0, parts)) == 2  # the overlap: both parts, same direction, never a hole


@pytest.mark.parametrize(("n", "grid"), [(1, (1, 1)), (2, (2, 1)), (3, (3, 1)), (6, (3, 2)), (8, (4, 2)),
                                         (9, (3, 3)), (11, (4, 3)), (12, (4, 3)), (16, (4, 4)), (19, (5, 4)),
                                         (50, (8, 7))])
def test_filmstrip_grid_is_balanced(n, grid):
    cols, rows = filmstrip_grid(n)
    assert (cols, rows) == grid
    assert cols <= 8 and cols * rows >= n and cols * (rows - 1) < n  # no empty row


def test_filmstrip_wraps_into_rows(tmp_path):
    frames, ts = ring_to_square(9)
    opts = RenderOptions(size=(50, 40))
    root = ET.parse(write_svg_filmstrip(tmp_path / "s.svg", frames, ts, options=opts)).getroot()
    assert (root.get("width"), root.get("height")) == ("150", "120")  # 3 columns, 3 rows: not 8 + 1
    groups = frame_groups(root)
    assert len(groups) == 9
    last = numbers(groups[-1].find(f"{SVG}path").get("d"))
    assert 100 <= last[:, 0].min() and last[:, 0].max() <= 150  # column 2
    assert 80 <= last[:, 1].min() and last[:, 1].max() <= 120  # row 2


def test_filmstrip_background_and_stroke(tmp_path):
    frames, ts = ring_to_square(2)
    opts = RenderOptions(size=(64, 64), background="transparent", stroke="#000", stroke_width=2, fill="red")
    root = ET.parse(write_svg_filmstrip(tmp_path / "s.svg", frames, ts, options=opts)).getroot()
    assert root.find(f"{SVG}rect") is None
    path = frame_groups(root)[0].find(f"{SVG}path")
    assert (path.get("stroke"), path.get("stroke-width"), path.get("fill")) == ("#000000", "2", "#ff0000")
    opaque = ET.parse(write_svg_filmstrip(tmp_path / "o.svg", frames, ts,
                                          options=RenderOptions(background="#eeeeee"))).getroot()
    assert opaque.find(f"{SVG}rect").get("fill") == "#eeeeee"


def test_open_curves_are_stroked_not_filled(tmp_path):
    line = np.c_[np.linspace(0, 1, 20), np.sin(np.linspace(0, 3, 20))]
    curve = Shape((line,), (False,), (-1,), (False,))
    for writer in (write_svg_filmstrip, write_animated_svg):
        root = ET.parse(writer(tmp_path / "c.svg", [curve, curve], [0.0, 1.0],
                               options=RenderOptions(size=(80, 80), fill="#123456"))).getroot()
        path = root.find(f".//{SVG}path[@class='layer']")
        assert path.get("fill") == "none" and path.get("stroke") == "#123456"  # a curve takes the fill colour
        assert float(path.get("stroke-width")) > 0 and path.get("stroke-linecap") == "round"
        assert "Z" not in path.get("d")


def test_input_paints_are_kept_and_blended(tmp_path):
    red, blue = Paint(fill=(1.0, 0.0, 0.0, 1.0)), Paint(fill=(0.0, 0.0, 1.0, 0.5))
    a = Shape((circle(32, 1.0),), (False,), (-1,), paints=(red,))
    mid = a.with_paints([Paint(fill=(0.5, 0.0, 0.5, 0.75))])
    b = a.with_paints([blue])
    root = ET.parse(write_svg_filmstrip(tmp_path / "p.svg", [a, mid, b], [0.0, 0.5, 1.0])).getroot()
    fills = [(p.get("fill"), p.get("fill-opacity")) for p in root.findall(f".//{SVG}path[@class='layer']")]
    assert fills == [("#ff0000", None), ("#800080", "0.75"), ("#0000ff", "0.5")]
    forced = ET.parse(write_svg_filmstrip(tmp_path / "f.svg", [a, b], [0.0, 1.0],
                                          options=RenderOptions(fill="green"))).getroot()
    assert {p.get("fill") for p in forced.findall(f".//{SVG}path[@class='layer']")} == {"#008000"}
    anim = ET.parse(write_animated_svg(tmp_path / "a.svg", [a, mid, b], [0.0, 0.5, 1.0])).getroot()
    fill_anim = anim.find(f".//{SVG}animate[@attributeName='fill']")
    assert fill_anim.get("values") == "#ff0000;#800080;#0000ff;#0000ff"  # the last frame held for its 1 / fps


def test_animated_svg(tmp_path):
    frames, ts = ring_to_square(7)
    opts = RenderOptions(size=(100, 80), fps=12)
    out = write_animated_svg(tmp_path / "anim.svg", frames, ts, options=opts)
    root = ET.parse(out).getroot()
    paths = root.findall(f".//{SVG}path")
    assert len(paths) == 1 and paths[0].get("id") == "layer-0"
    assert paths[0].get("fill-rule") == "nonzero"
    anim = paths[0].find(f"{SVG}animate[@attributeName='d']")
    assert anim is not None and anim.get("repeatCount") == "indefinite"
    values = anim.get("values").split(";")
    assert len(values) == 8 and values[-1] == values[-2]  # the last frame held to the end of the cycle
    key_times = [float(k) for k in anim.get("keyTimes").split(";")]
    np.testing.assert_allclose(key_times, [*np.arange(7) / 7, 1.0], atol=1e-6)
    assert float(anim.get("dur").rstrip("s")) == pytest.approx(7 / 12)  # 7 frames of 1/12 s, as a GIF plays them
    assert values[0] == paths[0].get("d")
    # identical command structure in every value, so browsers interpolate
    skeleton = {re.sub(r"-?\d+(?:\.\d+)?", "#", v) for v in values}
    assert len(skeleton) == 1
    view = view_transform(frames, opts)
    for value, frame in ((values[0], frames[0]), (values[-1], frames[-1])):
        for part, contour in zip(subpaths(value), frame.contours):
            np.testing.assert_allclose(part, view.apply(contour), atol=0.006)


def test_svg_writers_are_atomic(tmp_path):
    frames, ts = ring_to_square(5)
    for writer in (write_svg_filmstrip, write_animated_svg):
        target = tmp_path / f"{writer.__name__}.svg"
        target.write_text("keep me")

        def interrupt(done, total):
            if done == 3:
                raise KeyboardInterrupt

        with pytest.raises(KeyboardInterrupt):
            writer(target, frames, ts, progress=interrupt)
        assert target.read_text() == "keep me"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["write_animated_svg.svg", "write_svg_filmstrip.svg"]


def test_svg_progress_and_bad_paths(tmp_path):
    frames, ts = ring_to_square(4)
    calls = []
    write_animated_svg(tmp_path / "a.svg", frames, ts, progress=lambda d, t: calls.append((d, t)))
    assert calls == [(1, 4), (2, 4), (3, 4), (4, 4)]
    with pytest.raises(InputFileError, match="does not exist"):
        write_svg_filmstrip(tmp_path / "missing" / "s.svg", frames, ts)
    with pytest.raises(InputFileError, match="folder"):
        write_animated_svg(tmp_path, frames, ts)
    assert not Path(tmp_path / "missing").exists()


# ---------------------------------------------------------------- in a browser


def _chromium() -> str | None:
    for name in ("chromium", "chromium-browser"):
        if shutil.which(name):
            return shutil.which(name)
    return "/usr/bin/chromium" if os.path.exists("/usr/bin/chromium") else None


class DevToolsPipe:
    """Minimal Chrome DevTools Protocol client over ``--remote-debugging-pipe`` (stdlib only).

    Chromium reads NUL-terminated JSON commands on fd 3 and answers on fd 4.
    """

    def __init__(self, browser: str, profile) -> None:
        to_chrome_r, self._to_chrome = os.pipe()
        self._from_chrome, from_chrome_w = os.pipe()
        keep_r, keep_w = os.dup(to_chrome_r), os.dup(from_chrome_w)

        def as_fds_3_and_4() -> None:
            os.dup2(keep_r, 3)
            os.dup2(keep_w, 4)

        self.proc = subprocess.Popen(
            [browser, "--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
             "--no-first-run", "--disable-background-networking", f"--user-data-dir={profile}",
             "--remote-debugging-pipe", "about:blank"],
            stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
            preexec_fn=as_fds_3_and_4, close_fds=False,
        )
        for fd in (to_chrome_r, from_chrome_w, keep_r, keep_w):
            os.close(fd)
        self._buffer = b""
        self._id = 0

    def send(self, method: str, params: dict | None = None, session: str | None = None, timeout: float = 60.0):
        self._id += 1
        message = {"id": self._id, "method": method, "params": params or {}}
        if session:
            message["sessionId"] = session
        os.write(self._to_chrome, json.dumps(message).encode() + b"\0")
        deadline = time.monotonic() + timeout
        while True:
            while b"\0" not in self._buffer:
                ready, _, _ = select.select([self._from_chrome], [], [], max(0.0, deadline - time.monotonic()))
                if not ready:
                    raise TimeoutError(f"no answer to {method}")
                chunk = os.read(self._from_chrome, 1 << 16)
                if not chunk:
                    raise EOFError("chromium closed the pipe")
                self._buffer += chunk
            raw, self._buffer = self._buffer.split(b"\0", 1)
            reply = json.loads(raw)
            if reply.get("id") == self._id:  # anything else is an event
                if "error" in reply:
                    raise RuntimeError(f"{method}: {reply['error']}")
                return reply["result"]

    def open_page(self, url: str) -> str:
        target = self.send("Target.createTarget", {"url": "about:blank"})["targetId"]
        session = self.send("Target.attachToTarget", {"targetId": target, "flatten": True})["sessionId"]
        self.send("Page.navigate", {"url": url}, session)
        self.evaluate(session, "new Promise(r => document.readyState === 'complete' ? r() : addEventListener('load', r))")
        return session

    def evaluate(self, session: str, expression: str):
        result = self.send("Runtime.evaluate", {"expression": expression, "awaitPromise": True,
                                                "returnByValue": True}, session)
        if "exceptionDetails" in result:
            raise RuntimeError(result["exceptionDetails"])
        return result["result"].get("value")

    def close(self) -> None:
        try:
            self.send("Browser.close", timeout=10)
            self.proc.wait(timeout=10)
        except Exception:
            self.proc.kill()
            self.proc.wait()
        finally:
            os.close(self._to_chrome)
            os.close(self._from_chrome)


@pytest.mark.skipif(
    _chromium() is None and not os.environ.get("CI"),
    reason="chromium is not installed (the test is required when CI is set)",
)
def test_animated_svg_plays_in_chromium_without_script(tmp_path):
    browser = _chromium()
    if browser is None:
        pytest.fail("CI is set but chromium is not installed")
    frames, ts = ring_to_square(5)
    opts = RenderOptions(size=(100, 80), fps=4)  # 5 frames of 1/4 s: one cycle lasts 1.25 s
    page = write_animated_svg(tmp_path / "anim.svg", frames, ts, options=opts)
    assert b"<script" not in page.read_bytes()
    view = view_transform(frames, opts)
    # The browser's animation clock is set through the SVG DOM, from DevTools; the file is not touched.
    probe = """(async () => {{
        const svg = document.documentElement;
        svg.pauseAnimations(); svg.setCurrentTime({t});
        await new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)));
        return getComputedStyle(document.getElementById("layer-0")).d;
    }})()"""
    chrome = DevToolsPipe(browser, tmp_path / "profile")
    try:
        session = chrome.open_page(page.resolve().as_uri())
        shown = {t: chrome.evaluate(session, probe.format(t=t)) for t in (0.0, 0.25, 0.375, 0.999, 1.0, 1.2, 1.5)}
    finally:
        chrome.close()

    def assert_frame(d: str, frame, tol: float = 0.02) -> None:
        frame = frame.contours if isinstance(frame, Shape) else frame
        parts = subpaths(d)
        assert len(parts) == len(frame)
        for part, contour in zip(parts, frame):
            np.testing.assert_allclose(part, view.apply(contour), atol=tol)

    assert_frame(shown[0.0], frames[0])  # start: the source
    assert_frame(shown[0.25], frames[1])  # keyTimes evenly spaced
    assert_frame(shown[0.375], [(a + b) / 2 for a, b in zip(frames[1].contours, frames[2].contours)])  # interpolated in between
    assert_frame(shown[0.999], frames[-1], tol=0.1)  # about to reach the target
    assert_frame(shown[1.0], frames[-1])  # the target, reached at 4 / fps ...
    assert_frame(shown[1.2], frames[-1])  # ... and shown for its 1 / fps, as a GIF would
    assert_frame(shown[1.5], frames[1])  # and it repeats every 5 / fps


# ---------------------------------------------------------------- contours shrunk to a point


def shown_in_chromium(page, document: str, width: int, height: int, *, at: float | None = None) -> np.ndarray:
    """Chromium's picture of an SVG document (at SMIL time ``at``), as (H, W, 3) float in [0, 1]."""
    import io

    from PIL import Image

    page.set_content("<!DOCTYPE html><html><body style='margin:0'>"
                     + document.split("?>", 1)[-1] + "</body></html>")
    if at is not None:
        page.evaluate("""(t) => new Promise(done => {
            const svg = document.querySelector('svg'); svg.pauseAnimations(); svg.setCurrentTime(t);
            requestAnimationFrame(() => requestAnimationFrame(done));
        })""", at)
    raw = page.screenshot(clip={"x": 0, "y": 0, "width": width, "height": height})
    return np.asarray(Image.open(io.BytesIO(raw)).convert("RGB"), dtype=float) / 255.0


def test_a_contour_shrunk_to_a_point_leaves_no_dot_in_a_filmstrip(tmp_path, chromium_page, shrinking, assert_no_dot):
    m, n, opts = shrinking.morph, shrinking.frames, shrinking.options
    text = m.save(tmp_path / "m.svg", frames=n, options=opts).read_text()
    cols, rows = filmstrip_grid(n)
    (w, h), view = opts.size, view_transform(m.shapes(np.linspace(0, 1, n)), opts)
    picture = shown_in_chromium(chromium_page, text, cols * w, rows * h)
    for index, points in shrinking.points.items():
        cell = np.array([(index % cols) * w, (index // cols) * h])
        assert_no_dot(picture, view.apply(np.array(points)) + cell, shrinking.stroke_px(view.scale))
    # Left out of its frame's path, and kept in the animation's paths, whose commands must not change.
    frame = ET.fromstring(text).find(f".//{SVG}g[@id='frame-{max(shrinking.points):04d}']")
    drawn = sum(len(subpaths(p.get("d"))) for p in frame.iter(f"{SVG}path"))
    assert drawn == m.n_contours - len(shrinking.points[max(shrinking.points)])


def test_a_contour_shrunk_to_a_point_leaves_no_dot_in_an_animation(tmp_path, chromium_page, shrinking,
                                                                    assert_no_dot):
    m, n, opts = shrinking.morph, shrinking.frames, shrinking.options
    text = m.save(tmp_path / "m.svg", frames=n, options=opts, animate=True).read_text()
    for anim in ET.fromstring(text).iter(f"{SVG}animate"):
        if anim.get("attributeName") == "d":
            assert len({re.sub(r"-?\d+(?:\.\d+)?", "#", v) for v in anim.get("values").split(";")}) == 1
    view = view_transform(m.shapes(frame_times(n)), opts)
    for index, points in shrinking.points.items():
        at = (index + 0.5) / opts.fps if index else 0.0  # the last frame, held for its 1 / fps
        picture = shown_in_chromium(chromium_page, text, *opts.size, at=at)
        assert_no_dot(picture, view.apply(np.array(points)), shrinking.stroke_px(view.scale))
