"""Hostile and huge inputs from the command line: bounded, clear, nothing fetched.

The cases run under the same contract as ``test_bad_inputs.py`` (its
harness is loaded from there): a failure prints one line naming the input
and exits 1, a success writes its output with finite frames, nothing is
fetched, no traceback or Python warning, no partial output, within the time
each case allows.  They are grouped by kind: size, structure, geometry,
streams and text encodings.
"""

from __future__ import annotations

import gzip
import importlib.util
import json
import os
import struct
import sys
import threading
import time
import zlib
from pathlib import Path

import numpy as np
import pytest

from shapemorph.examples import example_path, example_shape

_spec = importlib.util.spec_from_file_location("bad_inputs_harness", Path(__file__).with_name("test_bad_inputs.py"))
harness = importlib.util.module_from_spec(_spec)
sys.modules[_spec.name] = harness  # its dataclasses look their module up
_spec.loader.exec_module(harness)
listener = harness.listener  # the fixture, for this module's test

HEART = example_path("heart")
STAR = np.asarray(example_shape("star"))
SVG = harness.SVG
KINDS: dict[str, list[str]] = {}


def case(kind: str, code: int, **options):
    """Register a case in the harness (its contract and runner) under a kind of this module."""

    def register(fn):
        KINDS.setdefault(kind, []).append(fn.__name__)
        return harness.case(code, **options)(fn)

    return register


def _morph(src, env, *extra, dst=HEART):
    return ["morph", src, dst, "-o", env.out, *extra]


def _rects(n: int) -> str:
    return "".join(f'<rect x="{k % 300 * 3}" y="{k // 300 * 3}" width="2" height="2"/>' for k in range(n))


# --------------------------------------------------------------------------- size
@case("images", 1, slow_s=3.0)
def png_declaring_a_huge_canvas(env):
    def chunk(tag, data):
        return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF)

    head = chunk(b"IHDR", struct.pack(">IIBBBBB", 100_000, 100_000, 8, 0, 0, 0, 0))
    p = env.file("bomb.png", b"\x89PNG\r\n\x1a\n" + head + chunk(b"IDAT", zlib.compress(b"\x00" * 100)) + chunk(b"IEND", b""))
    return _morph(p, env), f"{p}: is 100000x100000 pixels, more than --max-pixels 89478485 allows"


@case("images", 1, slow_s=3.0)
def jpeg_declaring_a_huge_canvas(env):
    # A real 16 x 16 JPEG whose frame header (SOF0) is made to declare 60,000 x 60,000 pixels.
    import io

    from PIL import Image

    buf = io.BytesIO()
    Image.fromarray(np.zeros((16, 16), np.uint8)).save(buf, format="JPEG")
    data = bytearray(buf.getvalue())
    sof = data.index(b"\xff\xc0")
    data[sof + 5:sof + 9] = struct.pack(">HH", 60_000, 60_000)
    p = env.file("bomb.jpg", bytes(data))
    return _morph(p, env), f"{p}: is 60000x60000 pixels, more than --max-pixels 89478485 allows"


@case("images", 1)
def image_over_a_lowered_pixel_limit(env):
    p = harness._png(env, "small.png", np.pad(np.zeros((20, 20), np.uint8), 20, constant_values=255))
    return _morph(p, env, "--max-pixels", "1000"), f"{p}: is 60x60 pixels, more than --max-pixels 1000"


def _disc(size=80, r=25):
    yy, xx = np.mgrid[:size, :size]
    return np.hypot(yy - size / 2, xx - size / 2) < r


@case("images", 0, warns="traced by brightness, not by its alpha channel")
def png_opaque_with_a_few_transparent_corner_pixels(env):
    rgba = np.full((80, 80, 4), 255, np.uint8)
    rgba[_disc(), :3] = 0
    rgba[0, :3, 3] = 250  # like scikit-image's horse.png: alpha would trace the whole canvas
    return _morph(harness._png(env, "horse.png", rgba, "RGBA"), env), "horse.png"


@case("images", 0, warns="traced by its alpha channel")
def png_shape_on_a_transparent_background(env):
    rgba = np.zeros((80, 80, 4), np.uint8)
    rgba[_disc(), :] = 255  # white on transparent: brightness alone sees nothing
    return _morph(harness._png(env, "alpha.png", rgba, "RGBA"), env), "alpha.png"


@case("images", 1)
def image_traced_as_its_whole_canvas(env):
    grey = np.full((300, 400), 255, np.uint8)
    grey[0, :] = grey[-1, :] = grey[:, 0] = grey[:, -1] = 0  # a frame: the border is dark, the inside the shape
    p = harness._png(env, "frame.png", grey)
    return _morph(p, env), f"{p}: the shape traced covers 99 % of the image: nothing told it from a background"


@case("size", 1)
def file_over_a_lowered_byte_limit(env):
    t = np.linspace(0, 2 * np.pi, 60_000, endpoint=False)
    p = env.file("big.json", np.column_stack([np.cos(t), np.sin(t)]).tolist())
    return _morph(p, env, "--max-input-mb", "1"), "more than --max-input-mb 1 allows"


@case("size", 1, slow_s=15.0)
def svg_with_100000_paths(env):
    p = env.file("many.svg", SVG.format(_rects(100_000)))
    return _morph(p, env), f"{p}: has more than 100000 elements, more than --max-elements 100000"


@case("size", 1, slow_s=8.0)
def svg_with_10_mb_of_path_data(env):
    xy = np.random.default_rng(1).uniform(0, 100, (900_000, 2))
    d = "M" + " ".join(f"{x:.2f},{y:.2f}" for x, y in xy) + "Z"
    assert len(d) > 10_000_000
    p = env.file("huge_path.svg", SVG.format(f'<path d="{d}"/>'))
    return _morph(p, env), f"{p}: a path in it has at least 899999 points, more than --max-vertices 200000"


@case("size", 1, slow_s=8.0)
def json_of_a_million_vertices_refused_before_parsing(env):
    t = np.linspace(0, 2 * np.pi, 1_000_000, endpoint=False)
    text = "[" + ",".join(f"[{x:.4f},{y:.4f}]" for x, y in zip(np.cos(t), np.sin(t))) + "]"
    p = env.file("million.json", text)
    return _morph(p, env), f"{p}: holds 2000000 numbers, so up to 1000000 vertices, more than --max-vertices 200000"


@case("size", 1, slow_s=8.0)
def csv_of_a_million_lines_refused_before_parsing(env):
    p = env.file("million.csv", "x,y\n" + "1.5,2.5\n" * 1_000_000)
    return _morph(p, env), "up to 1000000 vertices, more than --max-vertices 200000"


@case("size", 1)
def npy_header_promising_ten_million_vertices(env):
    header = np.lib.format.header_data_from_array_1_0(np.zeros((1, 2)))
    header["shape"] = (10_000_000, 2)
    import io

    buf = io.BytesIO()
    np.lib.format.write_array_header_1_0(buf, header)
    p = env.file("ten_million.npy", buf.getvalue() + b"\x00" * 64)
    return _morph(p, env), f"{p}: has 10000000 vertices, more than --max-vertices 200000"


@case("size", 0, slow_s=10.0)
def font_of_3000_glyphs_one_glyph_read(env):
    # The same font the benchmark of reading limits measures.
    script = Path(__file__).resolve().parents[2] / "benchmarks" / "read_limits.py"
    spec = importlib.util.spec_from_file_location("read_limits_for_tests", script)
    read_limits = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(read_limits)
    p = env.tmp / "many.ttf"
    read_limits._make_font(p, 3000)
    spec = f"{p}:U+{0x4E00 + 1234:04X}"
    return _morph(spec, env), spec


@case("size", 0)
def svg_with_300_elements_read_whole(env):
    p = env.file("grid.svg", SVG.format(_rects(300)))
    return _morph(p, env, "--frames", "2"), p


# --------------------------------------------------------------------------- structure
@case("structure", 0, warns="a cycle")
def svg_use_referencing_itself(env):
    p = env.file("self.svg", SVG.format('<use id="u" href="#u"/><rect width="10" height="12"/>'))
    return _morph(p, env), p


@case("structure", 0, warns="a cycle")
def svg_cycle_of_two_uses(env):
    body = ('<defs><g id="a"><use href="#b"/></g><g id="b"><use href="#a"/><rect width="3" height="3"/></g></defs>'
            '<use href="#a"/><rect x="20" width="10" height="12"/>')
    p = env.file("cycle.svg", SVG.format(body))
    return _morph(p, env), p


@case("structure", 1, slow_s=3.0)
def svg_billion_laughs_through_use(env):
    levels = ['<rect id="l0" width="1" height="1"/>']
    levels += [f'<g id="l{k}">' + f'<use href="#l{k - 1}"/>' * 10 + "</g>" for k in range(1, 10)]
    p = env.file("laughs.svg", SVG.format("<defs>" + "".join(levels) + '</defs><use href="#l9"/>'))
    return _morph(p, env), f"{p}: draws 2222222224 elements, counting each copy <use> makes, more than --max-elements"


@case("structure", 0, warns="dropped")
def svg_transform_scaling_to_zero(env):
    p = env.file("zero.svg", SVG.format('<rect width="10" height="12" transform="scale(0)"/><rect x="20" width="10" '
                                        'height="12"/>'))
    return _morph(p, env), p


@case("structure", 1)
def svg_singular_matrix_only(env):
    p = env.file("flat.svg", SVG.format('<rect width="10" height="12" transform="matrix(1 2 2 4 0 0)"/>'))
    return _morph(p, env), p


@case("structure", 0, warns="malformed transform")
def svg_malformed_transform_ignored(env):
    p = env.file("badtf.svg", SVG.format('<rect width="10" height="12" transform="rotate(x)"/>'))
    return _morph(p, env), p


@case("structure", 0)
def svg_css_and_display_none(env):
    body = ('<style>.hide { display: none } #shown { fill: #336699 }</style>'
            '<g class="hide"><circle r="40" cx="50" cy="50"/></g><rect id="shown" width="10" height="12"/>')
    p = env.file("css.svg", SVG.format(body))
    return _morph(p, env), p


@case("structure", 0, warns="nothing is fetched")
def svg_stylesheet_import_not_fetched(env):
    body = (f'<style>@import url("http://127.0.0.1:{env.port}/x.css"); rect {{ fill: red }}</style>'
            '<rect width="10" height="12" style="fill: url(http://127.0.0.1:1/p) blue"/>')
    p = env.file("import.svg", f'<?xml-stylesheet href="http://127.0.0.1:{env.port}/s.css"?>' + SVG.format(body))
    return _morph(p, env), p


@case("structure", 0)
def svgz_is_read(env):
    p = env.file("a.svgz", gzip.compress(SVG.format('<rect width="10" height="12"/>').encode()))
    return _morph(p, env), p


@case("structure", 0)
def svg_elements_picked_by_tag_and_id(env):
    body = '<rect width="10" height="12"/><circle id="c" cx="50" cy="50" r="10"/><rect x="70" width="5" height="5"/>'
    p = env.file("pick.svg", SVG.format(body))
    return _morph(p, env, "--element", "rect:2", "--element", "c", "--max-contours", "10"), p


@case("structure", 1)
def svg_element_naming_a_gradient(env):
    p = env.file("grad.svg", SVG.format('<linearGradient id="g"/><rect width="10" height="12"/>'))
    return _morph(p, env, "--element", "g"), f"{p}: element 'g' is a <linearGradient>, which draws no shape"


@case("structure", 1)
def svg_only_invisible_elements(env):
    p = env.file("invisible.svg", SVG.format('<rect width="10" height="12" opacity="0"/><g display="none">'
                                             '<rect width="10" height="12"/></g>'))
    return _morph(p, env), f"{p}: has no drawable shape"


# --------------------------------------------------------------------------- geometry
@case("geometry", 1)
def svg_path_crossing_itself(env):
    p = env.file("bow.svg", SVG.format('<path id="bow" d="M0 0 L10 10 L10 0 L0 10 Z"/>'))
    return _morph(p, env), f"{p}: 'bow' crosses itself at (5, 5)"  # where its path data says, y down


@case("geometry", 0, warns="repaired into 2 loop(s) by the evenodd rule")
def svg_path_crossing_itself_repaired(env):
    p = env.file("bow.svg", SVG.format('<path fill-rule="evenodd" d="M0 0 L10 10 L10 0 L0 10 Z"/>'))
    return _morph(p, env, "--repair", "--max-contours", "4"), p


@case("geometry", 1)
def spike_of_zero_width(env):
    spiky = [[0, 0], [2, 0], [2, 1], [3, 1], [2, 1], [2, 2], [0, 2]]
    p = env.file("spike.json", spiky)
    return _morph(p, env), f"{p}: the outline overlaps itself"


@case("geometry", 0, warns="repaired into 1 loop(s)")
def spike_of_zero_width_cut_off(env):
    p = env.file("spike.json", [[0, 0], [2, 0], [2, 1], [3, 1], [2, 1], [2, 2], [0, 2]])
    return _morph(p, env, "--repair"), p


@case("geometry", 1)
def edges_overlapping_along_a_line_cannot_be_repaired(env):
    p = env.file("along.json", [[0, 0], [4, 0], [4, 1], [1, 1], [1, 0], [3, 0], [3, -1], [0, -1]])
    return _morph(p, env, "--repair"), "crosses itself and cannot be repaired (edges"


@case("geometry", 1)
def stated_hole_outside_its_outer_contour(env):
    hole = (np.asarray(harness.SQUARE) * 0.5 + [5, 5]).tolist()
    p = env.file("outside.json", {"contours": [harness.SQUARE, hole], "holes": [False, True]})
    return _morph(p, env), f"{p}: contour 1 is marked as a hole but lies inside no outer contour"


@case("geometry", 0)
def coordinates_near_the_largest_accepted(env):
    p = env.file("edge.json", (STAR * 2.0**1000).tolist())  # 1.07e301: near the largest accepted
    return _morph(p, env), p


@case("geometry", 0)
def shape_a_billion_units_off_the_origin(env):
    p = env.file("far.json", (STAR + 1e9).tolist())
    return _morph(p, env), p


@case("geometry", 0)
def repeated_points_and_zero_length_closing_edge(env):
    pts = np.repeat(STAR, 2, axis=0)
    p = env.file("repeats.csv", "\n".join(f"{x},{y}" for x, y in np.vstack([pts, pts[:1]])))
    return _morph(p, env), p


# --------------------------------------------------------------------------- streams
@case("streams", 1, slow_s=5.0)
def fifo_nobody_writes_to(env):
    if not hasattr(os, "mkfifo"):
        pytest.skip("no FIFOs")
    env.monkeypatch.setattr("shapemorph.io.streams.STREAM_TIMEOUT_S", 0.5)
    p = env.tmp / "silent.json"
    os.mkfifo(p)
    return _morph(p, env), f"{p}: no data arrived for 0.5 s"


@case("streams", 0)
def fifo_with_a_writer(env):
    if not hasattr(os, "mkfifo"):
        pytest.skip("no FIFOs")
    p = env.tmp / "live.json"
    os.mkfifo(p)

    def write():
        with open(p, "w") as f:
            json.dump(STAR.tolist(), f)

    threading.Thread(target=write, daemon=True).start()
    return _morph(p, env), p


@case("streams", 1, slow_s=5.0)
def dev_zero_as_input(env):
    if not os.path.exists("/dev/zero"):
        pytest.skip("no /dev/zero")
    return _morph("/dev/zero", env, "--from", "json", "--max-input-mb", "2"), \
        "/dev/zero: sends more than 2097152 bytes, more than --max-input-mb 2"


@case("streams", 1, slow_s=5.0)
def dev_urandom_of_unknown_format(env):
    if not os.path.exists("/dev/urandom"):
        pytest.skip("no /dev/urandom")
    return _morph("/dev/urandom", env, "--from", "npy", "--max-input-mb", "1"), "/dev/urandom: sends more than"


# --------------------------------------------------------------------------- text encodings
@case("encodings", 0)
def csv_in_utf16(env):
    p = env.file("u16.csv", "\n".join(f"{x},{y}" for x, y in STAR).encode("utf-16"))
    return _morph(p, env), p


@case("encodings", 1)
def csv_in_latin1(env):
    p = env.file("latin.csv", ("# r\u00e9sum\u00e9\n" + "\n".join(f"{x},{y}" for x, y in STAR)).encode("latin-1"))
    return _morph(p, env), f"{p}: is not UTF-8 text (undecodable byte at offset 3); save it as UTF-8"


@case("encodings", 0)
def json_with_a_utf8_byte_order_mark(env):
    p = env.file("bom.json", b"\xef\xbb\xbf" + json.dumps(STAR.tolist()).encode())
    return _morph(p, env), p


@case("encodings", 0)
def svg_declared_windows_1252(env):
    text = ('<?xml version="1.0" encoding="windows-1252"?>' + SVG.format("<title>\u20ac caf\u00e9</title>"
            '<rect width="10" height="12"/>'))
    p = env.file("cp1252.svg", text.encode("windows-1252"))
    return _morph(p, env), p


@case("encodings", 1)
def svg_bytes_invalid_in_its_declared_encoding(env):
    text = '<?xml version="1.0" encoding="shift_jis"?>' + SVG.format('<rect width="10" height="12"/>')
    p = env.file("sjis.svg", text.encode() + b"<!-- \x81\xff -->")
    return _morph(p, env), f"{p}: is not valid shift_jis text"


# --------------------------------------------------------------------------- the tests
MINE = sorted(name for names in KINDS.values() for name in names)


@pytest.mark.parametrize("kind", MINE)
def test_hostile_input(kind, tmp_path, capsys, monkeypatch, listener):
    harness.test_bad_input(kind, tmp_path, capsys, monkeypatch, listener)


@pytest.mark.parametrize("kind", KINDS["encodings"])
def test_the_api_reads_or_refuses_an_encoding_as_the_cli_does(kind, tmp_path, monkeypatch, listener):
    """The CLI is a thin layer: ``shapemorph.read`` accepts the same inputs and refuses the others in the same words."""
    import shapemorph

    build, code, _, _ = harness.CASES[kind]
    argv, named = build(harness.Env(tmp_path, listener[0], monkeypatch))
    if code == 0:
        shape = shapemorph.read(argv[1])
        assert shape.n_contours == 1 and np.isfinite(shape.contours[0]).all()
        if argv[1].suffix in (".csv", ".json"):  # the star, whatever its encoding
            np.testing.assert_allclose(np.sort(shape.contours[0], axis=0), np.sort(STAR, axis=0))
    else:
        with pytest.raises(shapemorph.InputFileError) as err:
            shapemorph.read(argv[1])
        assert str(named) in str(err.value)  # the words the CLI prints


@pytest.mark.parametrize("offset", [1e6, 1e9])
def test_a_shape_far_off_the_origin_morphs_as_it_would_at_the_origin(offset):
    import shapemorph

    shift = np.array([offset, -offset])
    far_src, far_dst = STAR + shift, np.asarray(example_shape("heart")) + shift
    ts = np.linspace(0, 1, 11)
    far = shapemorph.morph(far_src, far_dst).frames(ts)
    # The same shapes (as rounded that far out) at the origin: the subtraction is exact.
    near = shapemorph.morph(far_src - shift, far_dst - shift).frames(ts)
    assert np.isfinite(far).all() and far.shape == near.shape
    # The same morph, moved: exact up to the rounding of coordinates that large (2**-52 of the offset).
    np.testing.assert_allclose(far - shift, near, rtol=0, atol=50 * 2.0**-52 * offset)
