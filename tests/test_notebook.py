"""The example notebook runs (nbclient, a real IPython kernel) and its players work side by side in Chromium."""

from __future__ import annotations

import base64
import html
import os
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

import shapemorph

NOTEBOOK = Path(__file__).resolve().parents[1] / "examples" / "notebook.ipynb"


@pytest.fixture(scope="module")
def executed(tmp_path_factory):
    """The example notebook after a run in a fresh kernel (working folder: a temporary one)."""
    try:
        import nbclient
        import nbformat
    except ImportError:
        if os.environ.get("CI"):
            pytest.fail("CI is set but nbclient/nbformat are not installed")
        pytest.skip("nbclient and nbformat are not installed (pip install '.[test]'; required when CI is set)")
    nb = nbformat.read(NOTEBOOK, as_version=4)
    nbformat.validate(nb)
    src = str(Path(shapemorph.__file__).resolve().parents[1])  # the kernel imports this very package
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([src, os.environ.get("PYTHONPATH", "")]))
    client = nbclient.NotebookClient(nb, timeout=300, kernel_name="python3",
                                     resources={"metadata": {"path": str(tmp_path_factory.mktemp("nb"))}})
    client.execute(env=env)
    return [c for c in nb.cells if c.cell_type == "code"]


def results(cell) -> dict:
    (out,) = [o for o in cell.outputs if o.output_type == "execute_result"]
    return out["data"]


def test_notebook_runs_and_shows_what_each_cell_promises(executed):
    assert not [o for c in executed for o in c.outputs if o.output_type == "error"]
    assert not [o for c in executed for o in c.outputs if o.output_type == "stream" and o.name == "stderr"]
    shape_svg, morph_html, mid_svg, custom_html, areas, figure, saved = (results(c) for c in executed)
    for data in (shape_svg, mid_svg):  # Shape._repr_svg_: a filled part, parseable SVG
        root = ET.fromstring(data["image/svg+xml"].split("?>", 1)[-1])
        (path,) = root.iter("{http://www.w3.org/2000/svg}path")
        assert path.get("fill-rule") == "nonzero" and path.get("d").startswith("M")
    for data, width in ((morph_html, 360), (custom_html, 280)):  # the players: a sandboxed frame each
        page = data["text/html"]
        assert page.startswith('<iframe class="shapemorph-player"') and 'sandbox="allow-scripts"' in page
        assert f'width="{width}"' in page and "https:" not in html.unescape(page)
    assert len(eval(areas["text/plain"])) == 5  # noqa: S307 - the notebook's own list of floats
    png = base64.b64decode(figure["image/png"])
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 5000
    assert eval(saved["text/plain"]) == ["star-heart.gif", "star-heart.html", "star-heart.lottie.json"]  # noqa: S307


def test_two_players_on_one_page_do_not_interfere(executed, chromium_page):
    players = [results(executed[1])["text/html"], results(executed[3])["text/html"]]
    chromium_page.set_content("<!DOCTYPE html><html><body>" + "<div>text between</div>".join(players)
                              + "</body></html>")
    chromium_page.wait_for_function("document.querySelectorAll('iframe').length === 2")
    frames = [f for f in chromium_page.frames if f != chromium_page.main_frame]
    assert len(frames) == 2
    for frame in frames:
        frame.wait_for_function("window.shapemorph !== undefined")
    first, second = frames
    n = [f.evaluate("window.shapemorph.frames") for f in frames]
    assert n == [50, 16]  # 30 ping-pong frames keep one sweep of 16
    before = second.evaluate("window.shapemorph.path()")
    first.evaluate("window.shapemorph.show(window.shapemorph.frames - 1)")
    assert second.evaluate("window.shapemorph.path()") == before  # the second did not move
    assert first.evaluate("window.shapemorph.path()") != before
    first.evaluate("document.getElementById('play').click()")
    first.wait_for_timeout(400)
    assert first.evaluate("document.getElementById('play').getAttribute('aria-pressed')") == "true"
    assert second.evaluate("document.getElementById('play').getAttribute('aria-pressed')") == "false"
    assert second.evaluate("window.shapemorph.path()") == before
    # each draws its own shape: the first the default blue, the second its tomato fill
    fills = [f.evaluate("document.querySelector('path.layer').getAttribute('fill')") for f in frames]
    assert fills[0] == "rgb(31,119,180)" and fills[1] == "rgb(255,99,71)"
    assert chromium_page.requests == []  # nothing fetched
    boxes = [chromium_page.locator("iframe").nth(i).bounding_box() for i in range(2)]
    assert boxes[1]["y"] > boxes[0]["y"] + boxes[0]["height"] - 1  # laid out one after the other


def test_repr_html_and_repr_svg_without_a_notebook():
    m = shapemorph.morph(shapemorph.example_shape("star"), shapemorph.example_shape("heart"))
    page = html.unescape(re.search(r'srcdoc="([^"]*)"', m._repr_html_()).group(1))
    assert "Content-Security-Policy" in page and "default-src 'none'" in page
    curve = shapemorph.as_shape(np.c_[np.linspace(0, 1, 9), np.zeros(9)], closed=False)
    root = ET.fromstring(curve._repr_svg_().split("?>", 1)[-1])
    (path,) = root.iter("{http://www.w3.org/2000/svg}path")
    assert path.get("fill") == "none" and path.get("stroke") is not None  # an open curve is stroked
