"""Tests for shapemorph.io.lottie_writer: the document, the keyframe rule, and lottie-web playing it in Chromium.

The browser tests load lottie-web (the reference player, pinned in
``tests/io/lottie_web/package.json``; ``npm ci`` there installs it) into
headless Chromium, seek it to whole and fractional frames and compare the
filled pixels with shapemorph's own rasteriser at the same morph time.
"""

from __future__ import annotations

import base64
import io
import json
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest

import shapemorph
from shapemorph.cli import main
from shapemorph.errors import InvalidShapeError
from shapemorph.io.colour import as_rgba
from shapemorph.io.lottie_writer import (
    DOTLOTTIE_ANIMATION,
    SAMPLES_PER_FRAME,
    TOLERANCE_PX,
    select_keyframes,
    write_dotlottie,
    write_lottie,
)
from shapemorph.io.writers import output_format, write_frames
from shapemorph.io.raster import render_frame
from shapemorph.io.render import RenderOptions, frame_time_at
from shapemorph.io.style import plan
from shapemorph.shape import Paint, Shape, as_shape

LOTTIE_JS = Path(__file__).parent / "lottie_web" / "node_modules" / "lottie-web" / "build" / "player" / "lottie.min.js"


def circle(n: int, r: float, cx: float = 0.0, cy: float = 0.0, *, clockwise: bool = False) -> np.ndarray:
    a = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    return np.c_[cx + r * np.cos(a), cy + r * np.sin(-a if clockwise else a)]


def star_to_heart(**kw) -> shapemorph.Morph:
    return shapemorph.morph(shapemorph.example_shape("star"), shapemorph.example_shape("heart"), **kw)


def ring_and_dot_to_two_discs() -> shapemorph.Morph:
    """A part with a hole plus a second part, into two overlapping discs: holes, parts and an overlap."""
    src = as_shape([circle(64, 1.0), circle(48, 0.45, clockwise=True), circle(32, 0.3, 2.0)],
                   holes=[False, True, False], parents=[-1, 0, -1])
    tgt = as_shape([circle(64, 1.0, 0.2), circle(48, 0.2, 0.2, clockwise=True), circle(32, 0.8, 1.2)],
                   holes=[False, True, False], parents=[-1, 0, -1])
    return shapemorph.morph(src, tgt)


def lottie_keyframes(prop: dict) -> list[dict]:
    return prop["k"] if prop["a"] else [{"t": 0, "s": [prop["k"]]}]


def paths_of(doc: dict) -> list[dict]:
    groups = doc["layers"][0]["shapes"]
    return [item for g in groups for item in g["it"] if item["ty"] == "sh"]


# ---------------------------------------------------------------- the keyframe rule


def test_keyframes_keep_every_sample_within_the_tolerance():
    rng = np.random.default_rng(3)
    s = np.linspace(0.0, 1.0, 81)
    base = rng.normal(size=(1, 30, 2)) * 50
    uv = base + 40 * np.sin(3 * s)[:, None, None] * rng.normal(size=(1, 30, 2))  # curved vertex paths
    keys = select_keyframes(uv, tol=0.5)
    assert keys[0] == 0 and keys[-1] == 80 and np.all(np.diff(keys) > 0)
    for a, b in zip(keys[:-1], keys[1:]):
        w = (np.arange(a, b + 1) - a) / (b - a)
        blend = (1 - w)[:, None, None] * uv[a] + w[:, None, None] * uv[b]
        assert np.hypot(*(blend - uv[a : b + 1]).T).max() <= 0.5 + 1e-12
    # greedy: no keyframe can be dropped without breaking the tolerance
    for j in range(1, len(keys) - 1):
        a, b = keys[j - 1], keys[j + 1]
        w = (np.arange(a, b + 1) - a) / (b - a)
        blend = (1 - w)[:, None, None] * uv[a] + w[:, None, None] * uv[b]
        assert np.hypot(*(blend - uv[a : b + 1]).T).max() > 0.5


def test_linear_motion_needs_only_the_two_ends():
    uv = np.linspace(0.0, 1.0, 41)[:, None, None] * np.array([[[100.0, -30.0]]]) + np.zeros((1, 7, 2))
    assert select_keyframes(uv).tolist() == [0, 40]
    assert select_keyframes(uv, forced=[39, 40, 99]).tolist() == [0, 39, 40]  # forced ones kept, if samples


def test_forced_keyframes_are_kept_and_the_tolerance_holds_between_them():
    rng = np.random.default_rng(5)
    s = np.linspace(0.0, 1.0, 81)
    uv = rng.normal(size=(1, 20, 2)) * 50 + 40 * np.sin(3 * s)[:, None, None] * rng.normal(size=(1, 20, 2))
    free = select_keyframes(uv, tol=0.5)
    keys = select_keyframes(uv, tol=0.5, forced=[13, 14, 60])
    assert {0, 13, 14, 60, 80} <= set(keys.tolist()) and np.all(np.diff(keys) > 0)
    for a, b in zip(keys[:-1], keys[1:]):
        w = (np.arange(a, b + 1) - a) / (b - a)
        blend = (1 - w)[:, None, None] * uv[a] + w[:, None, None] * uv[b]
        assert np.hypot(*(blend - uv[a : b + 1]).T).max() <= 0.5 + 1e-12
    assert len(keys) <= len(free) + 3


def test_an_open_curve_shrunk_to_a_point_is_not_stroked_there_and_fades_within_a_sample(tmp_path, shrinking):
    m, n, opts = shrinking.morph, shrinking.frames, shrinking.options
    doc = json.loads(m.save(tmp_path / "m.lottie.json", frames=n, options=opts).read_text())
    groups = doc["layers"][0]["shapes"][::-1]  # in drawing order
    strokes = [next(i for i in g["it"] if i["ty"] == "st") for g in groups if any(i["ty"] == "st" for i in g["it"])]
    filled = [any(i["ty"] == "fl" for i in g["it"]) for g in groups if any(i["ty"] == "st" for i in g["it"])]
    assert [s["lc"] for s in strokes] == [1 if f else 2 for f in filled]  # butt caps on closed outlines
    step = (n - 1) / (SAMPLES_PER_FRAME * (n - 1))
    for stroke, closed in zip(strokes, filled):
        widths = lottie_keyframes(stroke["w"])
        if closed or not stroke["w"]["a"]:
            continue  # an outline's dot is left to its butt caps
        # the curve that vanishes: drawn until one sample before the end, then width 0 at the end
        assert widths[-1]["t"] == n - 1 and widths[-1]["s"] == [0.0]
        assert widths[-2]["t"] == pytest.approx(n - 1 - step) and widths[-2]["s"][0] > 0
        assert all(k["s"][0] > 0 for k in widths[:-1])


# ---------------------------------------------------------------- the document


def test_document_layout_frames_and_vertex_counts(tmp_path):
    m = ring_and_dot_to_two_discs()
    opts = RenderOptions(size=(320, 200), fps=30, background="#eeeeee")
    out = m.save(tmp_path / "a.lottie.json", frames=40, options=opts, easing="ease-in-out")
    doc = json.loads(out.read_text())
    assert (doc["w"], doc["h"], doc["fr"], doc["ip"], doc["op"]) == (320, 200, 30.0, 0, 40)  # 40 frames, as GIF/MP4
    shape_layer, background = doc["layers"]
    assert shape_layer["ty"] == 4 and (shape_layer["ip"], shape_layer["op"]) == (0, 40)
    (group,) = shape_layer["shapes"]  # both parts and the hole are painted alike: one compound path
    fills = [item for item in group["it"] if item["ty"] == "fl"]
    assert len(fills) == 1 and fills[0]["r"] == 1  # nonzero
    assert fills[0]["c"]["k"][:3] == pytest.approx(as_rgba("#1f77b4")[:3], abs=1e-4)
    paths = [item for item in group["it"] if item["ty"] == "sh"]
    assert len(paths) == 3
    for path, n in zip(paths, [len(c) for c in m.shapes([0.0])[0].contours]):
        keys = lottie_keyframes(path["ks"])
        assert keys[0]["t"] == 0 and keys[-1]["t"] == 39
        for key in keys:
            bez = key["s"][0]
            assert bez["c"] is True and len(bez["v"]) == len(bez["i"]) == len(bez["o"]) == n
    bg_fill = [i for i in background["shapes"][0]["it"] if i["ty"] == "fl"][0]
    assert bg_fill["c"]["k"][:3] == pytest.approx([0xEE / 255] * 3, abs=1e-4)
    transparent = json.loads(m.save(tmp_path / "t.lottie.json", frames=5,
                                    options=RenderOptions(background="transparent")).read_text())
    assert len(transparent["layers"]) == 1


def test_keyframe_density_follows_the_morph(tmp_path):
    def key_times(m, easing):
        doc = json.loads(m.save(tmp_path / "k.lottie.json", frames=50, easing=easing).read_text())
        return [k["t"] for k in lottie_keyframes(paths_of(doc)[0]["ks"])]

    # A linear morph moves every vertex linearly in t: with linear timing the ends suffice ...
    linear = star_to_heart(method="linear")
    assert key_times(linear, "linear") == [0, 49]
    # ... eased, or with the hierarchical in-betweens, more are baked, at sample positions (1/4 frame apart).
    for m, easing in ((linear, "ease-in-out"), (star_to_heart(), "linear")):
        keys = key_times(m, easing)
        assert 2 < len(keys) < 49 * SAMPLES_PER_FRAME
        assert all(float(t * SAMPLES_PER_FRAME).is_integer() for t in keys)


@pytest.fixture(scope="module")
def lottie_schema():
    """The Lottie 1.0 JSON schema of the Lottie Animation Community (package ``lottie-specs``)."""
    import os

    try:
        import jsonschema
        from lottie_specs.resources import load_specs
    except ImportError:
        if os.environ.get("CI"):
            pytest.fail("CI is set but lottie-specs or jsonschema is not installed")
        pytest.skip("lottie-specs and jsonschema are not installed (pip install '.[test]'; required when CI is set)")
    schema = load_specs()
    return jsonschema.validators.validator_for(schema)(schema)


def test_every_document_follows_the_lottie_schema(tmp_path, lottie_schema):
    curve = as_shape(np.c_[np.linspace(0, 1, 9), np.zeros(9)], closed=False,
                     paints=[Paint(stroke=(1.0, 0.0, 0.0, 0.5))])
    cases = [
        (star_to_heart(), {"stroke": "black", "stroke_width": 3, "easing": "ease-in-out"}),
        (ring_and_dot_to_two_discs(), {"background": "transparent", "loop": "pingpong", "fill": "#ff000080"}),
        (shapemorph.morph(curve, curve.with_contours([curve.contours[0] * 2])), {}),
    ]
    for k, (m, options) in enumerate(cases):
        doc = json.loads(m.save(tmp_path / f"{k}.lottie.json", frames=12, **options).read_text())
        problems = [f"{list(e.absolute_path)}: {e.message[:120]}" for e in lottie_schema.iter_errors(doc)]
        assert problems == [], (k, problems[:5])
    broken = dict(doc)
    del broken["w"]
    assert any("'w' is a required property" in e.message for e in lottie_schema.iter_errors(broken))


def test_open_curves_are_stroked_and_paints_are_keyframed(tmp_path):
    line = np.c_[np.linspace(0, 1, 12), np.zeros(12)]
    red, blue = Paint(stroke=(1.0, 0.0, 0.0, 1.0)), Paint(stroke=(0.0, 0.0, 1.0, 0.5))
    a = Shape((line,), (False,), (-1,), (False,), paints=(red,))
    b = Shape((line + [0, 0.5],), (False,), (-1,), (False,), paints=(blue,))
    doc = json.loads(write_lottie(tmp_path / "c.lottie.json", [a, b], [0.0, 1.0]).read_text())
    items = doc["layers"][0]["shapes"][0]["it"]
    assert [i["ty"] for i in items] == ["sh", "st", "tr"]  # no fill
    stroke = items[1]
    assert stroke["lc"] == 2 and stroke["lj"] == 2 and stroke["w"]["k"] > 0
    colours = [k["s"] for k in stroke["c"]["k"]]
    assert colours == [[1.0, 0.0, 0.0, 1], [0.0, 0.0, 1.0, 1]]
    assert [k["s"] for k in stroke["o"]["k"]] == [[100.0], [50.0]]
    assert items[0]["ks"]["k"][0]["s"][0]["c"] is False


def test_changing_vertex_counts_are_refused(tmp_path):
    a = as_shape(circle(8, 1.0))
    with pytest.raises(InvalidShapeError, match="same vertex count"):
        write_lottie(tmp_path / "x.lottie.json", [a, as_shape(circle(9, 1.0))], [0.0, 1.0])
    assert list(tmp_path.iterdir()) == []


def test_cli_writes_lottie_by_extension_and_by_name(tmp_path):
    star, heart = shapemorph.examples.example_path("star"), shapemorph.examples.example_path("heart")
    for out, extra in ((tmp_path / "a.lottie.json", []), (tmp_path / "b.json", ["--to", "lottie"])):
        assert main(["morph", star, heart, "-o", str(out), "--frames", "31", "--fps", "15", "--fill", "#ff8800",
                     "--loop", "pingpong", *extra]) == 0
        doc = json.loads(out.read_text())
        assert (doc["fr"], doc["op"]) == (15.0, 31) and "frames" not in doc
        fill = [i for i in doc["layers"][0]["shapes"][0]["it"] if i["ty"] == "fl"][0]
        assert fill["c"]["k"][:3] == pytest.approx([1.0, 0x88 / 255, 0.0], abs=1e-4)
        keys = lottie_keyframes(paths_of(doc)[0]["ks"])
        assert keys[0]["s"] == keys[-1]["s"]  # ping-pong, odd frame count: back at the source


# ---------------------------------------------------------------- dotLottie (.lottie)


def dotlottie_animation(path: Path) -> bytes:
    """The animation a dotLottie file holds, found as players find it: through its manifest."""
    with zipfile.ZipFile(path) as zf:
        assert zf.testzip() is None
        manifest = json.loads(zf.read("manifest.json"))
        assert manifest["version"] == "2" and manifest["generator"] == "shapemorph"
        (entry,) = manifest["animations"]
        assert sorted(zf.namelist()) == ["animations/" + entry["id"] + ".json", "manifest.json"]
        assert all(i.compress_type == zipfile.ZIP_DEFLATED for i in zf.infolist())
        return zf.read(f"animations/{entry['id']}.json")


def test_dotlottie_holds_the_lottie_json_document(tmp_path):
    m = ring_and_dot_to_two_discs()
    options = dict(frames=21, fps=12, easing="ease-in-out", fill="#ff8800", background="#000080")
    plain = m.save(tmp_path / "m.lottie.json", **options).read_bytes()
    zipped = m.save(tmp_path / "m.lottie", **options)
    assert dotlottie_animation(zipped) == plain
    assert json.loads(plain)["op"] == 21
    assert m.save(tmp_path / "again.lottie", **options).read_bytes() == zipped.read_bytes()  # no dates, no noise
    assert zipped.stat().st_size < len(plain)


def test_dotlottie_from_given_frames_and_by_format_name(tmp_path):
    m = star_to_heart()
    ts = np.linspace(0.0, 1.0, 6)
    write_lottie(tmp_path / "f.lottie.json", m.shapes(ts), ts)
    write_dotlottie(tmp_path / "f.lottie", m.shapes(ts), ts)
    assert dotlottie_animation(tmp_path / "f.lottie") == (tmp_path / "f.lottie.json").read_bytes()
    write_frames(tmp_path / "g.zip", m.shapes(ts), ts, fmt="dotlottie")
    assert dotlottie_animation(tmp_path / "g.zip") == (tmp_path / "f.lottie.json").read_bytes()
    assert (output_format("a.lottie"), output_format("a.LOTTIE"), output_format("a.lottie.json")) == (
        "dotlottie", "dotlottie", "lottie")
    assert DOTLOTTIE_ANIMATION == "shapemorph"


def test_cli_writes_dotlottie_by_extension_and_by_name(tmp_path):
    star, heart = shapemorph.examples.example_path("star"), shapemorph.examples.example_path("heart")
    common = ["--frames", "15", "--fps", "10", "--fill", "tomato"]
    outputs = {}
    for out, extra in (("a.lottie", []), ("b.bin", ["--to", "dotlottie"]), ("c.lottie.json", [])):
        assert main(["morph", star, heart, "-o", str(tmp_path / out), *common, *extra]) == 0
        outputs[out] = tmp_path / out
    assert dotlottie_animation(outputs["a.lottie"]) == outputs["c.lottie.json"].read_bytes()
    assert outputs["b.bin"].read_bytes() == outputs["a.lottie"].read_bytes()
    proc = subprocess.run([sys.executable, "-m", "shapemorph.cli", "morph", "--help"], capture_output=True, text=True)
    assert ".lottie (the same, zipped as dotLottie)" in " ".join(proc.stdout.split())


# ---------------------------------------------------------------- lottie-web in Chromium


@pytest.fixture
def lottie_page(chromium_page, missing):
    if not LOTTIE_JS.is_file():
        missing(f"lottie-web is not installed (run `npm ci` in {LOTTIE_JS.parents[3]})")
    chromium_page.set_content("<!DOCTYPE html><html><body style='margin:0;background:#000'>"
                              "<div id='c'></div></body></html>")
    chromium_page.add_script_tag(content=LOTTIE_JS.read_text(encoding="utf-8"))
    return chromium_page


def play(page, doc: dict, renderer: str, positions: list[float]) -> list[np.ndarray]:
    """lottie-web's pictures of ``doc`` at frame ``positions``, over the page's black, as (H, W, 3) float in [0, 1]."""
    from PIL import Image

    w, h = doc["w"], doc["h"]
    page.evaluate("""([data, renderer, w, h]) => {
        const box = document.getElementById('c');
        box.innerHTML = ''; box.style.width = w + 'px'; box.style.height = h + 'px';
        window.anim = lottie.loadAnimation({container: box, renderer: renderer, loop: false, autoplay: false,
                                            animationData: data});
    }""", [doc, renderer, w, h])
    pictures = []
    for f in positions:
        if renderer == "canvas":
            url = page.evaluate("(f) => { anim.goToAndStop(f, true); "
                                "return document.querySelector('#c canvas').toDataURL(); }", f)
            raw = base64.b64decode(url.split(",", 1)[1])
        else:
            page.evaluate("(f) => anim.goToAndStop(f, true)", f)
            raw = page.locator("#c").screenshot()
        rgba = np.asarray(Image.open(io.BytesIO(raw)).convert("RGBA"), dtype=np.float64) / 255.0
        pictures.append(rgba[..., :3] * rgba[..., 3:])  # a canvas keeps its alpha: composite it over black
    return pictures


def iou(a: np.ndarray, b: np.ndarray) -> float:
    return float((a & b).sum() / max(1, (a | b).sum()))


@pytest.mark.parametrize("renderer", ["canvas", "svg"])
@pytest.mark.parametrize(("case", "easing"), [("star_to_heart", "ease-in-out"), ("parts_and_holes", "linear")])
def test_lottie_web_plays_the_frames_shapemorph_draws(lottie_page, tmp_path, renderer, case, easing):
    m = star_to_heart() if case == "star_to_heart" else ring_and_dot_to_two_discs()
    n = 25
    opts = RenderOptions(size=(240, 200), fps=25, fill="#ffffff", background="transparent")
    doc = json.loads(m.save(tmp_path / "m.lottie.json", frames=n, options=opts, easing=easing).read_text())
    positions = [0.0, 5.0, 8.5, 12.0, 17.25, 24.0]  # whole frames and points between keyframes
    # shapemorph's own pictures, framed as the animation: planned over the samples the file was baked from
    samples = np.linspace(0.0, n - 1, SAMPLES_PER_FRAME * (n - 1) + 1)
    drawing = plan(m.shapes(frame_time_at(samples, n, easing)), np.zeros(samples.size), opts)
    shown = play(lottie_page, doc, renderer, positions)
    for f, picture in zip(positions, shown):
        (t,) = frame_time_at([f], n, easing)
        ours = np.asarray(render_frame(m.shapes([t])[0], drawing, opts, background="black"))[..., 0] >= 128
        theirs = picture[..., 0] >= 0.5  # the white shape on lottie's transparent stage, over the black page
        assert picture.shape[:2] == (200, 240)
        assert iou(ours, theirs) >= 0.98, (f, iou(ours, theirs))
    if case == "parts_and_holes":  # the hole stays empty, the overlap stays filled
        last = shown[-1][..., 0] >= 0.5
        ours_last = drawing.view.apply(np.array([[0.2, 0.0], [0.8, 0.0]])).round().astype(int)
        (hx, hy), (ox, oy) = ours_last
        assert not last[hy, hx] and last[oy, ox]
    assert lottie_page.requests == []


def test_lottie_web_draws_background_and_stroke_colours(lottie_page, tmp_path):
    m = star_to_heart()
    opts = RenderOptions(size=(160, 160), fill="#00ff00", stroke="#ff0000", stroke_width=6, background="#0000ff")
    doc = json.loads(m.save(tmp_path / "s.lottie.json", frames=10, options=opts).read_text())
    (picture,) = play(lottie_page, doc, "canvas", [0.0])
    assert tuple(picture[2, 2]) == (0, 0, 1)  # the background layer
    (t0,) = frame_time_at([0.0], 10)
    drawing = plan(m.shapes(frame_time_at(np.linspace(0, 9, 37), 10)), np.zeros(37), opts)
    ours = np.asarray(render_frame(m.shapes([t0])[0], drawing, opts))
    for channel in (0, 1):  # the red outline and the green fill land where shapemorph puts them
        assert iou(ours[..., channel] >= 128, picture[..., channel] >= 0.5) >= 0.95
    assert TOLERANCE_PX <= 0.5


@pytest.mark.parametrize("renderer", ["canvas", "svg"])
def test_a_contour_shrunk_to_a_point_leaves_no_dot(lottie_page, tmp_path, renderer, shrinking, assert_no_dot):
    m, n, opts = shrinking.morph, shrinking.frames, shrinking.options
    doc = json.loads(m.save(tmp_path / "m.lottie.json", frames=n, options=opts).read_text())
    samples = np.linspace(0.0, n - 1, SAMPLES_PER_FRAME * (n - 1) + 1)
    view = plan(m.shapes(frame_time_at(samples, n)), np.zeros(samples.size), opts).view
    positions = sorted(shrinking.points)
    for index, picture in zip(positions, play(lottie_page, doc, renderer, [float(i) for i in positions])):
        assert_no_dot(picture, view.apply(np.array(shrinking.points[index])), shrinking.stroke_px(view.scale))
    assert lottie_page.requests == []
