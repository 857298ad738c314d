"""Every bad or extreme input gets a clear answer from the command line.

One parametrised case per kind of input.  A failure (exit 1) must print
exactly one non-empty line on stderr, naming the file; a usage error (exit 2)
ends with one line naming the option; a success (exit 0), where a user would
expect one, may print warnings that name the file.  No case may print a
traceback or a Python warning, or leave an output file (or a temporary one)
behind.  The bad JSON inputs already in ``tests/test_cli.py`` (empty, garbage,
truncated, wrong structure, strings, nulls, two points, all equal, collinear,
NaN, infinity) are not repeated; their kinds are covered here through the
other readers.

The CLI runs in-process for speed; Python warnings are recorded and count as
stderr lines, as they would be in a real run.
"""

from __future__ import annotations

import base64
import gzip
import json
import os
import re
import socket
import struct
import threading
import time
import warnings
import zlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from shapemorph.cli import main
from shapemorph.examples import example_path, example_shape

HEART = example_path("heart")
STAR = example_shape("star")
SVG = '<svg xmlns="http://www.w3.org/2000/svg" width="100" height="100">{}</svg>'
SQUARE = [[0, 0], [1, 0], [1, 1], [0, 1]]


# --------------------------------------------------------------------------- running the CLI
@dataclass
class Env:
    tmp: Path
    port: int
    monkeypatch: pytest.MonkeyPatch

    def file(self, name: str, content) -> Path:
        p = self.tmp / name
        if isinstance(content, bytes):
            p.write_bytes(content)
        elif isinstance(content, str):
            p.write_text(content, encoding="utf-8")
        else:
            p.write_text(json.dumps(content), encoding="utf-8")
        return p

    @property
    def out(self) -> Path:
        return self.tmp / "out.json"


def run_cli(capsys, argv):
    """Exit code, stdout, stderr lines and the Python warnings a real run would print."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            code = main([str(a) for a in argv])
        except SystemExit as exc:  # argparse
            code = exc.code
    out, err = capsys.readouterr()
    shown = [w for w in caught if not issubclass(w.category, (ResourceWarning, DeprecationWarning,
                                                              PendingDeprecationWarning))]
    return code, out, [line for line in err.splitlines() if line.strip()], shown


@pytest.fixture
def listener():
    """A local TCP port that records every connection: proof that nothing is fetched."""
    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    server.listen(8)
    server.settimeout(0.05)
    hits: list = []
    stop = threading.Event()

    def accept():
        while not stop.is_set():
            try:
                conn, _ = server.accept()
            except OSError:
                continue
            hits.append(conn)
            conn.close()

    thread = threading.Thread(target=accept, daemon=True)
    thread.start()
    yield server.getsockname()[1], hits
    stop.set()
    thread.join(1)
    server.close()


# --------------------------------------------------------------------------- the cases
CASES: dict = {}


def case(code: int, *, warns: str | None = None, slow_s: float = 10.0):
    """Register a builder ``env -> (argv, named)``; ``named`` must appear in the message."""

    def register(fn):
        CASES[fn.__name__] = (fn, code, warns, slow_s)
        return fn

    return register


def _morph(src, env: Env, *extra, dst=HEART):
    return ["morph", src, dst, "-o", env.out, *extra]


def _png(env: Env, name: str, array: np.ndarray, mode: str = "L") -> Path:
    from PIL import Image

    p = env.tmp / name
    Image.fromarray(np.asarray(array, dtype=np.uint8), mode).save(p)
    return p


def _png_chunk(tag: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF)


def _font(env: Env, name: str = "test.ttf") -> Path:
    """A TrueType font with a square 'A' and an empty 'space'."""
    from fontTools.fontBuilder import FontBuilder
    from fontTools.pens.ttGlyphPen import TTGlyphPen

    fb = FontBuilder(1000, isTTF=True)
    fb.setupGlyphOrder([".notdef", "space", "A"])
    fb.setupCharacterMap({32: "space", 65: "A"})
    pen = TTGlyphPen(None)
    for p in [(100, 0), (100, 700), (600, 700), (600, 0)]:
        (pen.moveTo if p == (100, 0) else pen.lineTo)(p)
    pen.closePath()
    glyphs = {".notdef": TTGlyphPen(None).glyph(), "space": TTGlyphPen(None).glyph(), "A": pen.glyph()}
    fb.setupGlyf(glyphs)
    fb.setupHorizontalMetrics({n: (700, 100 if n == "A" else 0) for n in glyphs})
    fb.setupHorizontalHeader(ascent=800, descent=-200)
    fb.setupNameTable({"familyName": "Robustness Test", "styleName": "Regular"})
    fb.setupOS2()
    fb.setupPost()
    path = env.tmp / name
    fb.save(str(path))
    return path


def _circle(n: int, r: float = 1.0) -> np.ndarray:
    t = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    return np.column_stack([r * np.cos(t), r * (0.7 + 0.3 * np.sin(3 * t)) * np.sin(t)])


def _koch(levels: int, outward: bool = True) -> np.ndarray:
    p = np.array([[0.0, 0.0], [0.5, np.sqrt(3) / 2], [1.0, 0.0]])  # clockwise
    s = np.sqrt(3) / 2 if outward else -np.sqrt(3) / 2
    rot = np.array([[0.5, -s], [s, 0.5]])
    for _ in range(levels):
        a, d = p, np.roll(p, -1, axis=0) - p
        p = np.stack([a, a + d / 3, a + d / 3 + (d / 3) @ rot.T, a + 2 * d / 3], axis=1).reshape(-1, 2)
    return p


# -- files and paths
@case(1)
def missing_file(env):
    p = env.tmp / "nope.svg"
    return _morph(p, env), p


@case(1)
def directory_instead_of_file(env):
    return _morph(STAR_FILE(env), env, dst=env.tmp), env.tmp


@case(1)
def empty_svg(env):
    p = env.file("empty.svg", b"")
    return _morph(p, env), p


@case(1)
def empty_npy(env):
    p = env.file("empty.npy", b"")
    return _morph(p, env), p


@case(1)
def special_file_dev_null(env):
    return _morph("/dev/null", env, "--from", "json"), "/dev/null"


@case(1)
def nul_byte_in_file_name(env):
    return _morph("bad\x00name.json", env), "bad\\x00name.json"


@case(1)
def unknown_input_extension(env):
    p = env.file("shape.xyz", "0,0\n1,0\n0,1\n")
    return _morph(p, env), p


# -- garbage and truncation
@case(1)
def binary_garbage_png(env):
    p = env.file("garbage.png", np.random.default_rng(1).bytes(400))
    return _morph(p, env), p


@case(1)
def binary_garbage_svg(env):
    p = env.file("garbage.svg", np.random.default_rng(2).bytes(400))
    return _morph(p, env), p


@case(1)
def binary_garbage_ttf(env):
    p = env.file("garbage.ttf", np.random.default_rng(3).bytes(400))
    return _morph(f"{p}:A", env), p


@case(1)
def binary_garbage_npy(env):
    p = env.file("garbage.npy", b"\x93NUMPY" + np.random.default_rng(4).bytes(400))
    return _morph(p, env), p


@case(1)
def binary_garbage_csv(env):
    p = env.file("garbage.csv", np.random.default_rng(5).bytes(400))
    return _morph(p, env), p


@case(1)
def truncated_svg(env):
    p = env.file("cut.svg", SVG.format('<path d="M0 0 L10 0 L10 10 Z"/>')[:70])
    return _morph(p, env), p


@case(1)
def truncated_svgz(env):
    p = env.file("cut.svgz", gzip.compress(SVG.format('<rect width="10" height="10"/>').encode())[:40])
    return _morph(p, env), p


@case(1)
def truncated_png(env):
    a = np.full((64, 64), 255)
    a[16:48, 20:44] = 0
    data = _png(env, "whole.png", a).read_bytes()
    p = env.file("cut.png", data[: len(data) // 2])
    return _morph(p, env), p


@case(1)
def truncated_ttf(env):
    p = env.file("cut.ttf", _font(env).read_bytes()[:100])
    return _morph(f"{p}:A", env), p


@case(1)
def truncated_npy(env):
    np.save(env.tmp / "whole.npy", np.asarray(STAR))
    p = env.file("cut.npy", (env.tmp / "whole.npy").read_bytes()[:-7])
    return _morph(p, env), p


# -- structure and types
@case(1)
def json_contours_not_a_list(env):
    p = env.file("wrong.json", {"contours": 5})
    return _morph(p, env), p


@case(1)
def json_closed_flag_wrong_type(env):
    p = env.file("types.json", {"contours": [SQUARE], "closed": "yes"})
    return _morph(p, env), p


@case(1)
def json_points_with_three_coordinates(env):
    p = env.file("xyz.json", {"contours": [[[0, 0, 0], [1, 0, 0], [0, 1, 0]]]})
    return _morph(p, env), p


@case(1)
def json_null_contour(env):
    p = env.file("nullcontour.json", {"contours": [None]})
    return _morph(p, env), p


@case(1)
def json_booleans_as_coordinates(env):
    p = env.file("bools.json", [[True, False], [1, 0], [0, 1]])
    return _morph(p, env), p


@case(1)
def json_nested_too_deeply(env):
    p = env.file("deep.json", "[" * 100_000 + "]" * 100_000)
    return _morph(p, env), p


@case(1)
def json_not_utf8(env):
    p = env.file("latin1.json", ('{"name": "caf\u00e9", "contours": [%s]}' % json.dumps(SQUARE)).encode("latin-1"))
    return _morph(p, env), p


@case(0)
def json_in_utf16_with_byte_order_mark(env):
    p = env.file("utf16.json", json.dumps(np.asarray(STAR).tolist()).encode("utf-16"))
    return _morph(p, env), p


@case(1)
def json_hole_without_outer(env):
    p = env.file("hole.json", {"contours": [SQUARE], "holes": [True]})
    return _morph(p, env), p


@case(1)
def csv_strings_as_coordinates(env):
    p = env.file("strings.csv", "x,y\n0,0\na,b\n1,1\n")
    return _morph(p, env), p


@case(1)
def csv_three_columns(env):
    p = env.file("cols.csv", "0,0,0\n1,0,0\n0,1,0\n")
    return _morph(p, env), p


@case(1)
def npy_object_array_not_unpickled(env):
    p = env.tmp / "objects.npy"
    np.save(p, np.array([[0, 0], [1, 0], [0, 1]], dtype=object), allow_pickle=True)
    return _morph(p, env), p


@case(1)
def npz_archive_as_npy(env):
    np.savez(env.tmp / "arch.npz", a=np.asarray(STAR))
    p = env.tmp / "arch.npy"
    os.replace(env.tmp / "arch.npz", p)
    return _morph(p, env), p


# -- degenerate geometry
@case(1)
def fewer_than_three_distinct_points(env):
    p = env.file("two.csv", "0,0\n1,1\n1,1\n0,0\n")
    return _morph(p, env), p


@case(1)
def all_points_equal(env):
    p = env.tmp / "same.npy"
    np.save(p, np.full((6, 2), 3.25))
    return _morph(p, env), p


@case(1)
def all_points_collinear(env):
    p = env.file("line.svg", SVG.format('<polygon points="0,0 10,10 20,20 30,30"/>'))
    return _morph(p, env), p


@case(1)
def nan_coordinate(env):
    p = env.file("nan.csv", "0,0\nnan,1\n1,0\n")
    return _morph(p, env), p


@case(1)
def inf_coordinate(env):
    p = env.tmp / "inf.npy"
    np.save(p, np.array([[0.0, 0.0], [np.inf, 0.0], [0.0, 1.0]]))
    return _morph(p, env), p


@case(1)
def open_and_closed_inputs(env):
    p = env.file("open.json", {"contours": [SQUARE], "closed": False})
    return _morph(p, env), p


# -- extreme scales and outlines (these work)
@case(0)
def coordinates_near_1e300(env):
    src = env.file("huge.json", (np.asarray(STAR) * 1e300).tolist())
    dst = env.file("huge2.json", (np.asarray(example_shape("heart")) * 1e300 + 5e299).tolist())
    return _morph(src, env, dst=dst), src


@case(0)
def coordinates_near_1e_300(env):
    src = env.file("tiny.json", (np.asarray(STAR) * 1e-300).tolist())
    dst = env.file("tiny2.json", (np.asarray(example_shape("heart")) * 3e-300).tolist())
    return _morph(src, env, dst=dst), src


@case(0)
def source_and_target_1e300_apart_in_scale(env):
    src = env.file("huge.json", (np.asarray(STAR) * 1e150).tolist())
    dst = env.file("tiny.json", (np.asarray(example_shape("heart")) * 1e-150).tolist())
    return _morph(src, env, dst=dst), src


@case(0)
def several_contours_near_1e_200(env):
    ring = [(np.asarray(STAR) * 1e-200).tolist(), (np.asarray(STAR) * 3e-201).tolist()]
    src = env.file("tiny_ring.json", {"contours": ring})
    dst = env.file("tiny_disc.json", {"contours": [(np.asarray(example_shape("heart")) * 1e-200).tolist()]})
    return _morph(src, env, dst=dst), src


@case(1)
def coordinates_beyond_float_range(env):
    p = env.file("beyond.json", (np.asarray(STAR) * 1e306).tolist())
    return _morph(p, env), p


@case(1)
def shape_in_subnormal_range(env):
    p = env.file("subnormal.json", (np.asarray(STAR) * 1e-310).tolist())
    return _morph(p, env), p


@case(0)
def mixed_huge_and_tiny_edges(env):
    notch = [[5e5, 1e6], [5e5, 1e6 + 1e-6], [5e5 - 1e-6, 1e6 + 1e-6]]
    p = env.file("mixed.json", [[0, 0], [1e6, 0], [1e6, 1e6], *notch, [0, 1e6]])
    return _morph(p, env), p


@case(0)
def zero_length_edges(env):
    p = env.file("repeats.json", np.repeat(np.asarray(STAR), 3, axis=0).tolist())
    return _morph(p, env), p


@case(1)
def self_intersecting_outline(env):
    t = np.linspace(0, 2 * np.pi, 200, endpoint=False)
    eight = np.column_stack([np.sin(t), np.sin(t) * np.cos(t)])  # a lemniscate
    p = env.file("eight.json", eight.tolist())
    return _morph(p, env), "crosses itself at (0, 0)"


@case(0, warns="repaired into 2 loop(s)")
def self_intersecting_outline_repaired(env):
    t = np.linspace(0, 2 * np.pi, 200, endpoint=False)
    eight = np.column_stack([np.sin(t), np.sin(t) * np.cos(t)])
    p = env.file("eight.json", eight.tolist())
    return _morph(p, env, "--repair"), p


@case(1)
def outline_touching_itself_at_a_vertex(env):
    anti = _koch(3, outward=False)  # the anti-snowflake: its inward bumps touch at vertices
    p = env.file("anti.json", anti.tolist())
    return _morph(p, env), "crosses itself"


@case(1)
def bow_tie_csv(env):
    p = env.file("bow.csv", "0,0\n1,1\n1,0\n0,1\n")
    return _morph(p, env), "crosses itself at (0.5, 0.5)"


@case(0)
def spiky_outline(env):
    t = np.linspace(0, 2 * np.pi, 800, endpoint=False)
    r = np.where(np.arange(800) % 2, 0.3, 1.0)
    p = env.file("spiky.json", np.column_stack([r * np.cos(t), r * np.sin(t)]).tolist())
    return _morph(p, env), p


@case(0)
def fractal_outline(env):
    p = env.file("koch.json", _koch(4).tolist())
    return _morph(p, env), p


@case(1)
def million_vertex_contour_refused(env):
    p = env.tmp / "million.npy"
    np.save(p, _circle(1_000_000))
    return _morph(p, env), p


@case(1)
def vertex_limit_flag(env):
    p = env.tmp / "circle.npy"
    np.save(p, _circle(3000))
    return _morph(p, env, "--max-vertices", "2000"), p


@case(0)
def vertex_limit_raised(env):
    p = env.tmp / "circle.npy"
    np.save(p, _circle(3000))
    return _morph(p, env, "--max-vertices", "5000"), p


@case(1, slow_s=5.0)
def svg_path_data_over_the_vertex_limit(env):
    def parse(*args, **kwargs):
        raise AssertionError("refused only after the file was parsed")

    env.monkeypatch.setattr("shapemorph.io.svg_reader.parse_document", parse)  # refused from the raw text
    points = " ".join(f"{x:.3f},{y:.3f}" for x, y in _circle(3000) * 40 + 50)
    p = env.file("dense.svg", SVG.format(f'<polygon points="{points}"/>'))
    return _morph(p, env, "--max-vertices", "1000"), f"{p}: a path in it has at least 2999 points, more than --max-vertices 1000"


@case(1, slow_s=5.0)
def too_many_contours(env):
    squares = [(np.asarray(SQUARE) + [2 * (k % 8), 2 * (k // 8)]).tolist() for k in range(40)]
    p = env.file("squares.json", {"contours": squares})
    return _morph(p, env, "--max-contours", "30"), f"{p}: has 40 contours, more than --max-contours 30"


# -- SVG
@case(1)
def svg_without_drawable_shape(env):
    p = env.file("text.svg", SVG.format("<g><text>hello</text><title>t</title></g>"))
    return _morph(p, env), p


@case(0)
def svg_unknown_elements(env):
    p = env.file("unknown.svg", SVG.format('<blink>x</blink><foo:bar xmlns:foo="urn:x"/>'
                                           '<polygon points="0,0 50,0 50,50 0,60"/>'))
    return _morph(p, env), p


@case(1)
def svg_malformed_path_data(env):
    p = env.file("badpath.svg", SVG.format('<path d="M0 0 L10 Q Z"/>'))
    return _morph(p, env), p


@case(1)
def svg_malformed_points(env):
    p = env.file("badpoints.svg", SVG.format('<polygon points="0,0 10,0 10"/>'))
    return _morph(p, env), p


@case(1)
def svg_external_entity(env):
    p = env.file("xxe.svg", f'<?xml version="1.0"?><!DOCTYPE svg [<!ENTITY x SYSTEM "http://127.0.0.1:{env.port}/x">]>'
                            + SVG.format('<text>&x;</text><rect width="10" height="12"/>'))
    return _morph(p, env), p


@case(1)
def svg_parameter_entity(env):
    p = env.file("pe.svg", f'<?xml version="1.0"?><!DOCTYPE svg [<!ENTITY % p SYSTEM "http://127.0.0.1:{env.port}/p"> %p;]>'
                           + SVG.format('<rect width="10" height="12"/>'))
    return _morph(p, env), p


@case(1, slow_s=2.0)
def svg_billion_laughs(env):
    ents = "".join(f'<!ENTITY l{i} "{("&l%d;" % (i - 1)) * 10}">' for i in range(1, 10))
    p = env.file("lol.svg", f'<?xml version="1.0"?><!DOCTYPE svg [<!ENTITY l0 "lol">{ents}]>'
                            + SVG.format('<text>&l9;</text><rect width="10" height="12"/>'))
    return _morph(p, env), p


@case(0)
def svg_external_references_not_fetched(env):
    url = f"http://127.0.0.1:{env.port}"
    p = env.file("refs.svg", f'<?xml version="1.0"?><!DOCTYPE svg PUBLIC "-//W3C//DTD SVG 1.1//EN" "{url}/svg.dtd">'
                             '<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink" '
                             'xmlns:xi="http://www.w3.org/2001/XInclude" width="100" height="100">'
                             f'<xi:include href="{url}/inc.svg"/><use xlink:href="{url}/u.svg#a"/>'
                             f'<image xlink:href="{url}/i.png" width="5" height="5"/>'
                             '<rect width="10" height="12"/></svg>')
    return _morph(p, env), p


@case(1)
def svgz_decompression_bomb(env):
    p = env.file("bomb.svgz", gzip.compress(b"<svg>" + b" " * (4 * 2**20) + b"</svg>"))
    return _morph(p, env, "--max-input-mb", "1"), f"{p}: decompresses to more than 1048576 bytes, more than --max-input-mb 1"


@case(0, slow_s=20.0)
def svg_nested_20000_groups_deep(env):
    p = env.file("deep.svg", SVG.format('<g transform="translate(0.001)">' * 20_000
                                        + '<rect width="10" height="10"/>' + "</g>" * 20_000))
    return _morph(p, env), p


@case(1)
def svg_too_many_subpaths(env):
    p = env.file("many.svg", SVG.format('<path d="' + " ".join(f"M{i} 0 l1 0 l0 1 z" for i in range(60)) + '"/>'))
    return _morph(p, env, "--max-elements", "50"), "--max-elements 50"


@case(1)
def svg_element_id_not_found(env):
    p = env.file("ids.svg", SVG.format('<rect id="r" width="10" height="12"/>'))
    return _morph(p, env, "--element", "nosuch"), p


# -- images
@case(1)
def image_all_background(env):
    p = _png(env, "white.png", np.full((32, 32), 255))
    return _morph(p, env), p


@case(1)
def image_all_foreground(env):
    p = _png(env, "black.png", np.zeros((32, 32)))
    return _morph(p, env), p


@case(1)
def image_all_foreground_at_threshold(env):
    a = np.full((32, 32), 60)
    a[8:24, 8:24] = 100
    p = _png(env, "dark.png", a)
    return _morph(p, env, "--threshold", "0.9"), p


@case(1)
def image_only_specks(env):
    a = np.full((64, 64), 255)
    a[10, 10] = 0
    p = _png(env, "speck.png", a)
    return _morph(p, env), p


@case(1)
def damaged_gif_found_by_fuzzing(env):
    # Pillow reads its frame count with struct.unpack, which raised struct.error here.
    data = base64.b64decode(
        "R0lGODdhgQAgABgAAAAAR0lhIDQAN0YYAIEAJQAAAAAAAAAAAP8AzggAAElhIDQAN0YYAIEAJQAAAAAAAAAAAADOCAAA0P///ywAAAAA"
        "IGEYAEAIAESwoF3BikOKHEnS48f///8sAAAAACBhGABACABEsKBdwYpDihxJ0uPH0P///yw="
    )
    p = env.file("damaged.gif", data)
    return _morph(p, env), p


@case(1)
def image_decompression_bomb(env):
    ihdr = struct.pack(">IIBBBBB", 100_000, 100_000, 8, 0, 0, 0, 0)
    data = (b"\x89PNG\r\n\x1a\n" + _png_chunk(b"IHDR", ihdr) + _png_chunk(b"IDAT", zlib.compress(b"\x00" * 1000))
            + _png_chunk(b"IEND", b""))
    p = env.file("bomb.png", data)
    return _morph(p, env), p


# -- fonts
@case(1)
def font_without_the_glyph(env):
    p = _font(env)
    return _morph(f"{p}:Z", env), p


@case(1)
def font_glyph_without_outline(env):
    p = _font(env)
    return _morph(f"{p}:U+0020", env), p


@case(1)
def font_without_glyph_named(env):
    p = _font(env)
    return _morph(p, env), p


# -- outputs
@case(1)
def output_without_extension(env):
    return ["morph", STAR_FILE(env), HEART, "-o", env.tmp / "out"], env.tmp / "out"


@case(1)
def output_folder_missing(env):
    out = env.tmp / "missing" / "out.gif"
    return ["morph", STAR_FILE(env), HEART, "-o", out], out


@case(1)
def output_parent_is_a_file(env):
    out = env.file("plain.txt", "x") / "out.json"
    return ["morph", STAR_FILE(env), HEART, "-o", out], out


@case(1)
def output_is_a_folder(env):
    return ["features", STAR_FILE(env), "-o", env.tmp], env.tmp


@case(1)
def output_not_writable(env):
    if not Path("/proc/self").is_dir():
        pytest.skip("needs /proc (root can write anywhere else)")
    out = Path("/proc/shapemorph-robustness.json")
    return ["morph", STAR_FILE(env), HEART, "-o", out], out


@case(1)
def frames_folder_not_writable(env):
    if not Path("/proc/self").is_dir():
        pytest.skip("needs /proc (root can write anywhere else)")
    out = "/proc/shapemorph-frames/"
    return ["morph", STAR_FILE(env), HEART, "-o", out, "--frames", "2"], "/proc/shapemorph-frames"


@case(1)
def figure_with_unknown_extension(env):
    fig = env.tmp / "fig.xyz"
    return _morph(STAR_FILE(env), env, "--figure", fig), fig


# -- options (usage errors)
@case(2)
def frames_zero(env):
    return ["demo", "-o", env.tmp / "d.svg", "--frames", "0"], "--frames"


@case(2)
def frames_not_a_number(env):
    return _morph(STAR_FILE(env), env, "--frames", "ten"), "--frames"


@case(2)
def frames_too_many(env):
    return _morph(STAR_FILE(env), env, "--frames", "1000000"), "frames"


@case(2)
def duration_and_fps_too_many_frames(env):
    return ["morph", STAR_FILE(env), HEART, "-o", env.tmp / "o.gif", "--duration", "3600", "--fps", "240"], "--fps"


@case(2)
def negative_fps(env):
    return _morph(STAR_FILE(env), env, "--fps", "-1"), "--fps"


@case(2)
def non_numeric_size(env):
    return _morph(STAR_FILE(env), env, "--size", "bigxbig"), "--size"


@case(2)
def negative_size(env):
    return _morph(STAR_FILE(env), env, "--size=-5x5"), "--size"


@case(2)
def raster_output_too_large(env):
    return ["morph", STAR_FILE(env), HEART, "-o", env.tmp / "o.png", "--frames", "2",
            "--size", "16384x16384"], "--size"


@case(2)
def tolerance_out_of_range(env):
    return _morph(STAR_FILE(env), env, "--tolerance", "0.5"), "--tolerance"


@case(2)
def threshold_at_white(env):
    return _morph(STAR_FILE(env), env, "--threshold", "1"), "--threshold"


@case(2)
def negative_weight(env):
    return _morph(STAR_FILE(env), env, "--weights", "1,-1,0"), "--weights"


@case(2)
def nan_weight(env):
    return _morph(STAR_FILE(env), env, "--weights", "nan,0,0"), "--weights"


@case(2)
def weights_all_zero_with_negative_zero(env):
    return _morph(STAR_FILE(env), env, "--weights", "0,-0,0.0"), "--weights"


@case(2)
def max_vertices_zero(env):
    return _morph(STAR_FILE(env), env, "--max-vertices", "0"), "--max-vertices"


@case(2)
def frames_and_duration_together(env):
    return _morph(STAR_FILE(env), env, "--frames", "3", "--duration", "2"), "--duration"


def STAR_FILE(env: Env) -> Path:  # noqa: N802 - reads like the constant it stands for
    return env.file("star.json", np.asarray(STAR).tolist())


# --------------------------------------------------------------------------- the test
def _left_behind(env: Env, output) -> list[str]:
    found = [p.name for p in env.tmp.rglob("*") if p.name.endswith(".part")]
    if output is not None and Path(output) != env.tmp and Path(output).exists():
        found.append(str(output))
    return found


def _output_of(argv) -> str | None:
    argv = [str(a) for a in argv]
    return argv[argv.index("-o") + 1] if "-o" in argv else None


@pytest.mark.parametrize("kind", sorted(CASES))
def test_bad_input(kind, tmp_path, capsys, monkeypatch, listener):
    build, expected, warns, slow_s = CASES[kind]
    port, hits = listener
    env = Env(tmp_path, port, monkeypatch)
    argv, named = build(env)
    output = _output_of(argv)
    started = time.monotonic()
    code, stdout, lines, shown = run_cli(capsys, argv)
    elapsed = time.monotonic() - started
    text = "\n".join(lines)
    assert code == expected, text
    assert "Traceback" not in text and "internal error" not in text, text
    assert not shown, [str(w.message) for w in shown]
    assert not hits, "the CLI opened a network connection"
    assert elapsed < slow_s, f"took {elapsed:.1f} s"
    named = str(named)
    if expected == 1:
        assert len(lines) == 1, text
        assert lines[0].startswith("shapemorph: error: ") and named in lines[0], text
        assert not _left_behind(env, output)
        assert not stdout
    elif expected == 2:
        assert lines[-1].startswith("shapemorph ") and ": error: " in lines[-1] and named in lines[-1], text
        assert not _left_behind(env, output)
    else:
        warnings_ = [line for line in lines if line.startswith("shapemorph: warning: ")]
        others = [line for line in lines if line not in warnings_]
        assert others == [f"wrote {output}"], text
        for line in warnings_:
            assert named in line or "shape elements" in line, text
        if warns:
            assert any(warns in line for line in warnings_), text
        assert not [p for p in tmp_path.rglob("*.part")]
        doc = json.loads(Path(output).read_text())
        frames = [np.array(f["contours"][0]) for f in doc["frames"]]
        assert all(np.isfinite(f).all() for f in frames)


GARBAGE_BY_EXTENSION = (".json", ".csv", ".npy", ".svg", ".png", ".ttf")


def test_every_input_format_refuses_garbage_in_one_line(tmp_path, capsys):
    """Each registered reader (one extension of each format) refuses bytes that are no such file, naming it."""
    import shapemorph
    import shapemorph.io

    assert {shapemorph.io.format_for_path(f"x{ext}") for ext in GARBAGE_BY_EXTENSION} == set(shapemorph.io.FORMATS)
    for ext in GARBAGE_BY_EXTENSION:
        bad = tmp_path / f"garbage{ext}"
        bad.write_bytes(b"\x00\x01garbage\xff" * 10)
        with pytest.raises(shapemorph.InputFileError, match=re.escape(str(bad))):
            shapemorph.read(bad)
        code, stdout, lines, _ = run_cli(capsys, ["features", bad])
        assert code == 1 and not stdout and len(lines) == 1, lines
        assert lines[0].startswith(f"shapemorph: error: {bad}: "), lines


def test_a_real_run_prints_one_line(tmp_path):
    """The same contract in a subprocess: nothing the in-process runs could hide."""
    import subprocess
    import sys

    bad = tmp_path / "bad.svg"
    bad.write_text(SVG.format('<path d="M0 0 L10 Q Z"/>'))
    r = subprocess.run([sys.executable, "-m", "shapemorph.cli", "morph", str(bad), HEART, "-o",
                        str(tmp_path / "o.json")], capture_output=True, text=True, timeout=60)
    assert r.returncode == 1 and r.stderr.count("\n") == 1 and str(bad) in r.stderr, r.stderr
    huge = tmp_path / "huge.json"
    huge.write_text(json.dumps((np.asarray(STAR) * 1e300).tolist()))
    r = subprocess.run([sys.executable, "-m", "shapemorph.cli", "morph", str(huge), HEART, "-o",
                        str(tmp_path / "o.json"), "-q"], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0 and r.stderr == "", r.stderr
