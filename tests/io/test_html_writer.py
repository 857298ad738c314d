"""Tests for shapemorph.io.html_writer: the page's structure, and the player in headless Chromium."""

from __future__ import annotations

import html
import json
import os
import re
import shutil
import subprocess
from html.parser import HTMLParser

import numpy as np
import pytest

from shapemorph.errors import InputFileError
from shapemorph.io.html_writer import write_html
from shapemorph.io.render import RenderOptions, frame_times
from shapemorph.io.view import view_transform
from shapemorph.shape import Shape


def circle(n: int, r: float, *, clockwise: bool = False) -> np.ndarray:
    a = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    return r * np.c_[np.cos(a), -np.sin(a) if clockwise else np.sin(a)]


def square(n: int, half: float) -> np.ndarray:
    c = circle(n, 1.0)
    return half * c / np.abs(c).max(axis=1, keepdims=True)


def ring_to_square(n_frames: int = 6, *, loop: str = "forward"):
    """A ring (outer CCW, hole CW) morphing linearly into a square with a bigger hole."""
    ts = frame_times(n_frames, loop=loop)
    src = [circle(48, 1.0), circle(48, 0.4, clockwise=True)]
    tgt = [square(48, 1.3), circle(48, 0.6, clockwise=True)]
    frames = [Shape(tuple((1 - t) * a + t * b for a, b in zip(src, tgt)), (False, True), (-1, 0)) for t in ts]
    return frames, ts


class _Elements(HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.elements: list[tuple[str, dict[str, str | None]]] = []
        self.data: dict[str, str] = {}
        self._open: str | None = None

    def handle_starttag(self, tag, attrs):
        self.elements.append((tag, dict(attrs)))
        self._open = dict(attrs).get("id")

    def handle_startendtag(self, tag, attrs):
        self.elements.append((tag, dict(attrs)))

    def handle_data(self, data):
        if self._open:
            self.data[self._open] = self.data.get(self._open, "") + data

    def by_id(self, ident):
        return next(attrs | {"tag": tag} for tag, attrs in self.elements if attrs.get("id") == ident)


def parse(path):
    p = _Elements()
    p.feed(path.read_text(encoding="utf-8"))
    return p


def subpaths(d: str) -> list[np.ndarray]:
    return [np.array([float(v) for v in re.findall(r"-?\d+(?:\.\d+)?", part)]).reshape(-1, 2)
            for part in re.findall(r"M[^M]*", d)]


def assert_path_matches(d: str, frame, view, tol: float) -> None:
    frame = frame.contours if isinstance(frame, Shape) else frame
    parts = subpaths(d)
    assert len(parts) == len(frame)
    for part, contour in zip(parts, frame):
        np.testing.assert_allclose(part, view.apply(contour), atol=tol)


# ---------------------------------------------------------------- the file itself


def test_page_structure_and_embedded_frames(tmp_path):
    frames, ts = ring_to_square(7)
    opts = RenderOptions(size=(300, 200), fps=10)
    out = write_html(tmp_path / "p.html", frames, ts, options=opts)
    page = parse(out)
    assert page.by_id("t")["tag"] == "input" and page.by_id("t")["type"] == "range"
    assert page.by_id("t")["min"] == "0" and page.by_id("t")["max"] == "6"
    assert page.by_id("play")["tag"] == "button"
    assert page.by_id("speed")["tag"] == "select" and page.by_id("loop")["tag"] == "select"
    assert page.by_id("shape")["tag"] == "g"  # the layers' paths are made by the script
    data = json.loads(page.data["data"])
    (layer,) = data["layers"]  # the ring and its hole: one compound path, filled
    assert layer["contours"] == [0, 1] and layer["closed"] is True
    fill, stroke, width = layer["styles"][0]
    assert fill == [round(v / 255, 4) for v in (31, 119, 180)] + [1.0] and stroke is None
    assert len(data["frames"]) == 7 and data["fps"] == 10 and (data["width"], data["height"]) == (300, 200)
    np.testing.assert_allclose(data["ts"], ts, atol=1e-6)
    view = view_transform(frames, opts)
    for i in (0, 6):
        for flat, contour in zip(data["frames"][i], frames[i].contours):
            pts = np.array(flat, dtype=float).reshape(-1, 2) * data["unit"]
            np.testing.assert_allclose(pts, view.apply(contour), atol=data["unit"])


def test_page_is_self_contained(tmp_path):
    frames, ts = ring_to_square(3)
    out = write_html(tmp_path / "p.html", frames, ts)
    text = out.read_text(encoding="utf-8")
    assert not re.search(r"https?:|ftp:|//[a-z0-9]", text, re.I)
    page = parse(out)
    for tag, attrs in page.elements:
        for key in ("src", "href", "action", "xlink:href", "data", "poster"):
            value = attrs.get(key)
            assert value is None or value.startswith(("data:", "#")), (tag, key, value)
        assert not (tag == "link" and attrs.get("rel") == "stylesheet")
    assert "@import" not in text and "url(" not in text
    csp = next(a["content"] for t, a in page.elements if a.get("http-equiv") == "Content-Security-Policy")
    assert "default-src 'none'" in csp


def test_pingpong_sequence_stores_one_sweep(tmp_path):
    frames, ts = ring_to_square(9, loop="pingpong")  # 0 .. 1 .. 0
    page = parse(write_html(tmp_path / "p.html", frames, ts))
    assert len(json.loads(page.data["data"])["frames"]) == 5
    assert page.by_id("t")["max"] == "4"
    selected = [a.get("value") for t, a in page.elements if t == "option" and "selected" in a]
    assert "pingpong" in selected and "forward" not in selected


def test_file_size_is_modest(tmp_path):
    a = np.linspace(0, 2 * np.pi, 1000, endpoint=False)
    frames = [Shape((np.c_[np.cos(a), np.sin(a)] * (1 + 0.3 * t * np.sin(5 * a))[:, None],), (False,), (-1,))
              for t in np.linspace(0, 1, 120)]
    out = write_html(tmp_path / "big.html", frames, np.linspace(0, 1, 120))
    assert out.stat().st_size < 12 * 2 * 1000 * 120  # under 12 bytes per coordinate


def test_html_atomic_and_bad_path(tmp_path):
    frames, ts = ring_to_square(4)
    target = tmp_path / "p.html"
    target.write_text("keep")

    def interrupt(done, total):
        if done == 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        write_html(target, frames, ts, progress=interrupt)
    assert target.read_text() == "keep"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["p.html"]
    with pytest.raises(InputFileError):
        write_html(tmp_path / "nope" / "p.html", frames, ts)


# ---------------------------------------------------------------- in a browser


def _chromium() -> str | None:
    for name in ("chromium", "chromium-browser"):
        found = shutil.which(name)
        if found:
            return found
    return "/usr/bin/chromium" if os.path.exists("/usr/bin/chromium") else None


CHROMIUM = _chromium()
needs_chromium = pytest.mark.skipif(
    CHROMIUM is None and not os.environ.get("CI"),
    reason="chromium is not installed (the test is required when CI is set)",
)


def run_selftest(page, tmp_path) -> dict:
    if CHROMIUM is None:
        pytest.fail("CI is set but chromium is not installed")
    cmd = [
        CHROMIUM,
        "--headless=new",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-dev-shm-usage",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--no-first-run",
        "--no-default-browser-check",
        f"--user-data-dir={tmp_path / 'profile'}",
        "--virtual-time-budget=5000",
        "--dump-dom",
        page.resolve().as_uri() + "#selftest",
    ]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    match = re.search(r'<pre id="selftest">(.*?)</pre>', proc.stdout, re.S)
    assert match, f"no self-test output; chromium exit {proc.returncode}: {proc.stderr[-2000:]}"
    return json.loads(html.unescape(match.group(1)))


@needs_chromium
def test_player_in_headless_chromium(tmp_path):
    frames, ts = ring_to_square(9)
    opts = RenderOptions(size=(240, 200), fps=10)
    page = write_html(tmp_path / "player.html", frames, ts, options=opts)
    result = run_selftest(page, tmp_path)
    view = view_transform(frames, opts)
    tol = max(opts.size) / 10000 + 0.006  # storage unit + two printed decimals
    assert_path_matches(result["first"], frames[0], view, tol)  # slider at 0: the source
    assert_path_matches(result["last"], frames[-1], view, tol)  # slider at max: the target
    samples = result["samples"]
    assert result["playing"] and result["paused"]
    # Play moves the shape (a looping player may pass the first frame again on a slow machine).
    moved = [d for d in samples if d != result["first"]]
    assert len(set(samples)) >= 4 and len(moved) >= 3, (result.get("elapsed_ms"), len(moved))
    for d in samples:
        assert len(subpaths(d)) == 2
    assert result["resources"] == [] and result["violations"] == []  # no request made or attempted


def player_picture(page, document: str, position: float) -> np.ndarray:
    """The player's picture at frame ``position`` in Chromium, as (H, W, 3) float in [0, 1]."""
    import io

    from PIL import Image

    page.set_content(document)
    page.add_style_tag(content="#view { border: 0 !important; }")
    page.evaluate("(p) => new Promise(done => { window.shapemorph.show(p); requestAnimationFrame(done); })", position)
    raw = page.locator("#view").screenshot()
    return np.asarray(Image.open(io.BytesIO(raw)).convert("RGB"), dtype=float) / 255.0


def test_a_contour_shrunk_to_a_point_leaves_no_dot(tmp_path, chromium_page, shrinking, assert_no_dot):
    m, n, opts = shrinking.morph, shrinking.frames, shrinking.options
    document = m.save(tmp_path / "m.html", frames=n, options=opts).read_text()
    view = view_transform(m.shapes(frame_times(n)), opts)
    for index, points in shrinking.points.items():
        picture = player_picture(chromium_page, document, index)
        assert picture.shape[:2] == opts.size[::-1]
        assert_no_dot(picture, view.apply(np.array(points)), shrinking.stroke_px(view.scale))
    assert chromium_page.requests == []


def test_the_player_shows_each_frame_for_one_over_fps_and_holds_the_last(tmp_path, chromium_page):
    frames, ts = ring_to_square(5)  # t = 0, 0.25, ..., 1
    page = write_html(tmp_path / "p.html", frames, ts, options=RenderOptions(size=(60, 40), fps=10))
    chromium_page.clock.install(time=0)
    chromium_page.set_content(page.read_text())
    assert chromium_page.evaluate("window.shapemorph.seconds()") == pytest.approx(0.5)  # 5 frames at 10 fps
    chromium_page.clock.pause_at(1000)  # from here the page's time moves only as the test says
    chromium_page.evaluate("window.shapemorph.play()")
    shown = []
    for _ in range(160):  # 1.6 s in steps of 10 ms, on the page's own clock
        chromium_page.clock.run_for(10)
        shown.append(float(chromium_page.inner_text("#tval").split("=")[1]))
    shown = np.array(shown)
    wraps = np.flatnonzero(np.diff(shown) < 0) + 1  # back to the start: once a cycle
    assert len(wraps) >= 3
    np.testing.assert_allclose(np.diff(wraps) * 10, 500, atol=20)  # a cycle lasts 5 / fps, as in a GIF
    for start, stop in zip(wraps[:-1], wraps[1:]):
        held = np.sum(shown[start:stop] == 1.0)  # the target, shown for its own frame before the start
        assert 80 <= held * 10 <= 120


def test_a_pingpong_cycle_lasts_as_long_as_its_frames(tmp_path, chromium_page):
    for n in (8, 9):  # 9 shows t = 0 twice, as the GIF of the same frames does
        frames, ts = ring_to_square(n, loop="pingpong")
        page = write_html(tmp_path / f"p{n}.html", frames, ts, options=RenderOptions(size=(60, 40), fps=10))
        chromium_page.set_content(page.read_text())
        assert chromium_page.evaluate("window.shapemorph.seconds()") == pytest.approx(n / 10)
        chromium_page.select_option("#loop", "forward")  # the stored sweep alone
        assert chromium_page.evaluate("window.shapemorph.seconds()") == pytest.approx((n // 2 + 1) / 10)
