"""The studio: its API in-process, and the page end to end in headless Chromium (Playwright)."""

from __future__ import annotations

import contextlib
import inspect
import json
import os
import subprocess
import sys
import urllib.request
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

import shapemorph
from shapemorph.correspond.prior import ROTATION_MODES
from shapemorph.studio import Studio

DATA = Path(__file__).resolve().parents[2] / "benchmarks" / "data" / "real" / "icon_heart_mdi__icon_heart_ph"


@pytest.fixture
def shapes():
    return shapemorph.read(DATA / "source.json"), shapemorph.read(DATA / "target.json")


@pytest.fixture
def studio(shapes, tmp_path):
    s = Studio(*shapes, out_dir=tmp_path).start()
    yield s
    s.close()


def post(url, body, host=None):
    req = urllib.request.Request(url, data=json.dumps(body).encode(), headers={"Content-Type": "application/json"})
    if host:
        req.add_header("Host", host)
    with urllib.request.urlopen(req, timeout=60) as r:
        return json.loads(r.read())


def test_api_morph_matches_the_library(studio, shapes):
    a, b = shapes
    pin = (tuple(a.contours[0][5]), tuple(b.contours[0][40]))
    doc = post(studio.url + "api/morph", {"pins": [pin], "frames": 5})
    assert doc["ok"], doc
    m = shapemorph.morph(a, b, pins=[pin])
    np.testing.assert_array_equal(np.array(doc["frames"][-1][0]).reshape(-1, 2), m.frames([1.0])[0])
    assert doc["pins"][0]["row"] == m.pins[0].row


def test_api_morph_times_are_the_fractions_i_over_n_minus_1(studio):
    doc = post(studio.url + "api/morph", {"frames": 11})
    assert doc["ok"], doc
    assert doc["ts"] == [i / 10 for i in range(11)]  # 0.3, not 0.30000000000000004


@contextlib.contextmanager
def _running(studio):
    studio.start()
    try:
        yield studio
    finally:
        studio.close()


def _turned(shape, degrees):
    th = np.radians(degrees)
    rot = np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
    return shapemorph.as_shape([shape.contours[0] @ rot.T])


def _frames(doc):
    return np.array([np.array(f[0]).reshape(-1, 2) for f in doc["frames"]])


def test_api_offers_the_librarys_methods_rotations_and_defaults(studio, shapes):
    with urllib.request.urlopen(studio.url + "api/shapes", timeout=60) as r:
        doc = json.loads(r.read())
    assert doc["choices"]["method"] == list(shapemorph.METHODS)
    assert doc["choices"]["rotation"] == list(ROTATION_MODES)
    params = inspect.signature(shapemorph.morph).parameters
    assert doc["defaults"] == {"matcher": shapemorph.MatchParams().matcher, "method": params["method"].default,
                               "rotation": shapemorph.MatchParams().rotation, "mirror": shapemorph.MatchParams().mirror}
    assert doc["defaults"]["method"] == "straight"
    # Left out, a setting is the library's default: the in-between frames are morph()'s own.
    a, b = shapes
    ts = np.linspace(0.0, 1.0, 5)
    plain = post(studio.url + "api/morph", {"frames": 5})
    np.testing.assert_array_equal(_frames(plain), shapemorph.morph(a, b).frames(ts))
    for method in shapemorph.METHODS:
        doc = post(studio.url + "api/morph", {"frames": 5, "method": method})
        np.testing.assert_array_equal(_frames(doc), shapemorph.morph(a, b, method=method).frames(ts))
    hierarchical = post(studio.url + "api/morph", {"frames": 5, "method": "hierarchical"})
    assert np.abs(_frames(hierarchical)[2] - _frames(plain)[2]).max() > 0.05  # the default is not hierarchical


def test_api_passes_rotation_and_mirror_to_the_library(shapes, tmp_path):
    a, b = shapes
    ts = np.linspace(0.0, 1.0, 5)
    with _running(Studio(a, b, out_dir=tmp_path)) as s:
        doc = post(s.url + "api/morph", {"frames": 5, "mirror": False})
        m = shapemorph.morph(a, b, mirror=False)
        assert m.correspondence.pairs.tolist() != shapemorph.morph(a, b).correspondence.pairs.tolist()
        np.testing.assert_array_equal(_frames(doc), m.frames(ts))
        bad = post(s.url + "api/morph", {"mirror": "no"})
        assert not bad["ok"] and bad["error"] == "mirror must be true or false, got 'no'"
    turned = _turned(b, 90)
    with _running(Studio(a, turned, out_dir=tmp_path)) as s:
        for rotation in ROTATION_MODES:
            doc = post(s.url + "api/morph", {"frames": 5, "rotation": rotation})
            np.testing.assert_array_equal(_frames(doc), shapemorph.morph(a, turned, rotation=rotation).frames(ts))
        upright = post(s.url + "api/morph", {"frames": 5, "rotation": "none"})
        assert upright["n_vertices"] != post(s.url + "api/morph", {"frames": 5})["n_vertices"]
        bad = post(s.url + "api/morph", {"rotation": "sideways"})
        assert not bad["ok"] and bad["error"] == "rotation must be one of auto, none, free, got 'sideways'"


def test_api_answers_bad_requests_in_one_line(studio):
    for body, words in (({"weights": [1, 2]}, "weights must be three numbers"),
                        ({"frames": 1}, "frames must be a whole number"),
                        ({"pins": [[[0, 0]]]}, "pins must be a list")):
        doc = post(studio.url + "api/morph", body)
        assert not doc["ok"] and words in doc["error"] and "\n" not in doc["error"]
    doc = post(studio.url + "api/export", {"format": "svg", "name": "../evil"})
    assert not doc["ok"] and "name it with letters" in doc["error"]


def test_requests_under_another_host_name_are_refused(studio):
    req = urllib.request.Request(studio.url + "api/shapes", headers={"Host": "evil.example:80"})
    with pytest.raises(urllib.error.HTTPError) as info:
        urllib.request.urlopen(req, timeout=10)
    assert info.value.code == 403


# ---------------------------------------------------------------- in a browser

def _idle(page):
    page.wait_for_function("() => window.studio && document.body.dataset.state === 'idle' && studio.state.morph")


def _click(page, side, point):
    c = page.evaluate("([s, x, y]) => studio.toClient(s, x, y)", [side, float(point[0]), float(point[1])])
    page.mouse.click(c["x"], c["y"])


def test_the_page_pins_by_clicking_removes_pins_and_exports(shapes, tmp_path, chromium_browser):
    a, b = shapes
    studio = Studio(a, b, out_dir=tmp_path).start()
    requests, problems = [], []
    try:
        with chromium_browser.new_context() as context:
            page = context.new_page()
            page.on("request", lambda r: requests.append(r.url))
            page.on("pageerror", lambda e: problems.append(str(e)))
            page.on("console", lambda m: problems.append(m.text) if m.type == "error" else None)
            page.goto(studio.url)
            _idle(page)
            auto = shapemorph.morph(a, b)
            assert page.evaluate("studio.state.pins") == []
            assert len(page.evaluate("studio.state.morph.pairs")) == len(auto.correspondence.pairs)

            # A pin by clicking a point on each shape: the correspondence is the API's with that pin.
            _click(page, "source", a.contours[0][3])
            _click(page, "target", b.contours[0][70])
            page.wait_for_function("() => studio.state.pins.length === 1")
            _idle(page)
            given = page.evaluate("studio.state.pins")[0]
            m = shapemorph.morph(a, b, pins=[given])
            shown = page.evaluate("studio.state.morph")
            assert shown["pins"][0]["row"] == m.pins[0].row
            assert list(m.pins[0].source) == shown["pins"][0]["source"]
            corr = m.correspondence
            expected = [[corr.source.points[i].tolist(), corr.target.points[j].tolist()] for i, j in corr.pairs]
            assert shown["pairs"] == expected
            assert shown["pairs"] != [[auto.correspondence.source.points[i].tolist(),
                                       auto.correspondence.target.points[j].tolist()]
                                      for i, j in auto.correspondence.pairs]
            np.testing.assert_allclose(np.array(shown["frames"][-1][0]).reshape(-1, 2), m.frames([1.0])[0])
            assert page.locator("#source-view circle.pin").count() == 1

            # Scrubbing shows the pinned vertex where the morph has it.
            page.fill("#t", "0.5")
            page.dispatch_event("#t", "input")
            assert page.locator("#morph-view circle.pin").count() == 1

            # Export writes a valid file.
            page.select_option("#format", "svg")
            page.fill("#export-name", "heart")
            page.click("#export")
            page.wait_for_function("() => document.getElementById('export-result').textContent.includes('wrote')")
            root = ET.parse(tmp_path / "heart.svg").getroot()
            assert root.tag.endswith("svg")
            page.select_option("#format", "json")
            page.click("#export")
            page.wait_for_function("() => document.getElementById('export-result').textContent.includes('.json')")
            doc = json.loads((tmp_path / "heart.json").read_text())
            assert doc["pins"][0]["source"] == given[0] or doc["pins"][0]["source"] == list(m.pins[0].source)

            # A setting the library refuses: a readable message, and the pins stay as they were.
            page.fill("#contour-pairs", "0:7")
            page.dispatch_event("#contour-pairs", "change")
            page.wait_for_function("() => document.getElementById('message').className === 'error'")
            text = page.text_content("#message")
            assert "out of range" in text and "Traceback" not in text
            assert len(page.evaluate("studio.state.pins")) == 1
            page.fill("#contour-pairs", "")
            page.dispatch_event("#contour-pairs", "change")
            _idle(page)

            # Clicking the pin removes it: back to the automatic correspondence.
            page.locator("#source-view circle.pin").first.click()
            page.wait_for_function("() => studio.state.pins.length === 0")
            _idle(page)
            assert len(page.evaluate("studio.state.morph.pairs")) == len(auto.correspondence.pairs)

            # A broken file loaded from the page: a one-line message, no stack trace.
            bad = tmp_path / "broken.svg"
            bad.write_text("<svg><path d='M 0 0 L 1'/></svg>")
            page.set_input_files("#load-source", str(bad))
            page.wait_for_function("() => document.getElementById('message').textContent.includes('broken.svg')")
            text = page.text_content("#message")
            assert "Traceback" not in text and "File \"" not in text
    finally:
        studio.close()
    assert not problems, problems
    assert all(u.startswith(studio.url) for u in requests), requests


def test_the_page_offers_every_method_the_default_first_and_rotation_and_mirror(shapes, tmp_path, chromium_browser):
    a, b = shapes
    turned = _turned(b, 90)  # a turned copy: the rotation setting matters, and so does mirror
    ts = np.linspace(0.0, 1.0, 24)
    studio = Studio(a, turned, out_dir=tmp_path).start()
    bodies, problems = [], []

    def shown(page):
        return np.array([np.array(f[0]).reshape(-1, 2) for f in page.evaluate("studio.state.morph.frames")])

    def changed(page, action):
        n = page.evaluate("studio.state.requests")
        action()
        page.wait_for_function(f"() => studio.state.requests > {n} && document.body.dataset.state === 'idle'")

    try:
        with chromium_browser.new_context() as context:
            page = context.new_page()
            page.on("request", lambda r: bodies.append(json.loads(r.post_data)) if r.url.endswith("/api/morph") else None)
            page.on("pageerror", lambda e: problems.append(str(e)))
            page.goto(studio.url)
            _idle(page)
            default = inspect.signature(shapemorph.morph).parameters["method"].default
            assert page.eval_on_selector_all("#method option", "os => os.map(o => o.value)") == list(shapemorph.METHODS)
            assert page.input_value("#method") == default == "straight"
            assert page.text_content("#method option:checked") == "straight (default)"
            assert page.eval_on_selector_all("#rotation option", "os => os.map(o => o.value)") == list(ROTATION_MODES)
            assert page.input_value("#rotation") == "auto" and page.is_checked("#mirror")
            # The first preview is morph()'s default, as `shapemorph morph` writes it.
            assert bodies[-1]["method"] == "straight" and bodies[-1]["rotation"] == "auto" and bodies[-1]["mirror"] is True
            np.testing.assert_allclose(shown(page), shapemorph.morph(a, turned).frames(ts), rtol=0, atol=1e-12)

            changed(page, lambda: page.uncheck("#mirror"))
            assert bodies[-1]["mirror"] is False
            m = shapemorph.morph(a, turned, mirror=False)
            assert m.n_vertices != shapemorph.morph(a, turned).n_vertices
            np.testing.assert_allclose(shown(page), m.frames(ts), rtol=0, atol=1e-12)

            changed(page, lambda: page.select_option("#rotation", "none"))
            assert bodies[-1]["rotation"] == "none"
            m = shapemorph.morph(a, turned, mirror=False, rotation="none")
            assert page.evaluate("studio.state.morph.n_vertices") == m.n_vertices
            np.testing.assert_allclose(shown(page), m.frames(ts), rtol=0, atol=1e-12)

            changed(page, lambda: page.select_option("#method", "hierarchical"))
            m = shapemorph.morph(a, turned, mirror=False, rotation="none", method="hierarchical")
            np.testing.assert_allclose(shown(page), m.frames(ts), rtol=0, atol=1e-12)

            # The export is made with the same settings.
            page.select_option("#format", "json")
            page.fill("#export-name", "set")
            page.click("#export")
            page.wait_for_function("() => document.getElementById('export-result').textContent.includes('set.json')")
            written = json.loads((tmp_path / "set.json").read_text())
            frames = np.array([f["contours"][0] for f in written["frames"]])
            np.testing.assert_allclose(frames, m.frames(ts), rtol=0, atol=1e-9)
    finally:
        studio.close()
    assert not problems, problems


def test_the_command_serves_the_page_and_stops(tmp_path):
    env = dict(os.environ, PYTHONPATH=str(Path(shapemorph.__file__).parents[1]))
    proc = subprocess.Popen([sys.executable, "-m", "shapemorph.cli", "studio", str(DATA / "source.json"),
                             str(DATA / "target.json"), "--no-browser", "--out-dir", str(tmp_path)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    try:
        line = proc.stdout.readline()
        url = line.split()[2]
        assert url.startswith("http://127.0.0.1:")
        with urllib.request.urlopen(url, timeout=30) as r:
            page = r.read().decode()
        assert "default-src 'none'" in page and "connect-src 'self'" in page
        assert not any(s in page for s in ("http://", "https://")) or "www.w3.org/2000/svg" in page
    finally:
        proc.terminate()
        proc.wait(timeout=30)


def test_the_command_refuses_a_broken_input_in_one_line(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text("{")
    env = dict(os.environ, PYTHONPATH=str(Path(shapemorph.__file__).parents[1]))
    proc = subprocess.run([sys.executable, "-m", "shapemorph.cli", "studio", str(bad), str(DATA / "target.json"),
                           "--no-browser"], capture_output=True, text=True, env=env, timeout=60)
    assert proc.returncode == 1 and proc.stderr.count("\n") == 1 and "bad.json" in proc.stderr
