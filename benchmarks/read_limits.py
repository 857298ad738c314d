"""Time and memory of reading the largest inputs shapemorph accepts, and of refusing hostile ones.

Each case is read by ``shapemorph.read`` in a fresh process (the input made
beforehand, not timed); the figures are the wall time of the read and the
process's peak resident memory above what it held before reading.  The
cases are the limits stated in the README: JSON and CSV of 10^6 vertices,
NPY of 4·10^6, an SVG path of 10 MB of data, an SVG of 99,999 elements
(the ``max_elements`` limit is 100,000), a 64 Mpx image, a font of 6,000
glyphs; and refusals that must stay cheap: ``<use>`` nesting that would
expand to billions of elements, a PNG declaring 10^10 pixels, ``/dev/zero``.

Usage::

    python benchmarks/read_limits.py [--quick] [--out benchmarks/results]

writes ``read_limits.json`` and ``read_limits.md`` to ``--out``.  The
machine is shared and noisy; ``--quick`` runs every case at a small size,
for a smoke test.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from machine import machine_info  # noqa: E402

# Reads one input and prints {"seconds", "peak_mb", "result"} (run in a fresh process).
_RUNNER = r"""
import json, resource, sys, time, warnings
import shapemorph
spec, options = sys.argv[1], json.loads(sys.argv[2])
def rss_mb():
    # The peak of this process image (VmHWM); ru_maxrss would carry over the parent's peak through fork.
    try:
        with open("/proc/self/status") as f:
            return next(int(line.split()[1]) for line in f if line.startswith("VmHWM:")) / 1024.0
    except (OSError, StopIteration):
        return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
before = rss_mb()
started = time.perf_counter()
with warnings.catch_warnings():
    warnings.simplefilter("ignore")
    try:
        shape = shapemorph.read(spec, **options)
        result = f"{shape.n_contours} contour(s), {shape.n_vertices} vertices"
    except shapemorph.ShapemorphError as exc:
        result = "refused: " + str(exc).split(": ", 1)[-1][:90]
print(json.dumps({"seconds": time.perf_counter() - started, "peak_mb": max(rss_mb() - before, 0.0),
                  "result": result}))
"""


def _circle(n: int) -> np.ndarray:
    t = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    return np.column_stack([500 + 400 * np.cos(t), 500 + 300 * np.sin(t)])


def _make_font(path: Path, glyphs: int) -> None:
    from fontTools.fontBuilder import FontBuilder
    from fontTools.pens.ttGlyphPen import TTGlyphPen

    fb = FontBuilder(1000, isTTF=True)
    names = [".notdef"] + [f"g{k}" for k in range(glyphs)]
    fb.setupGlyphOrder(names)
    fb.setupCharacterMap({0x4E00 + k: f"g{k}" for k in range(glyphs)})
    outlines = {".notdef": TTGlyphPen(None).glyph()}
    for k in range(glyphs):
        pen = TTGlyphPen(None)
        pen.moveTo((100, 0))
        for xy in [(100, 700 + k % 50), (600, 700), (600, 0)]:
            pen.lineTo(xy)
        pen.closePath()
        outlines[f"g{k}"] = pen.glyph()
    fb.setupGlyf(outlines)
    fb.setupHorizontalMetrics({n: (700, 100 if n != ".notdef" else 0) for n in names})
    fb.setupHorizontalHeader(ascent=800, descent=-200)
    fb.setupNameTable({"familyName": "Read Limits", "styleName": "Regular"})
    fb.setupOS2()
    fb.setupPost()
    fb.save(str(path))


def _png_header(width: int, height: int) -> bytes:
    import struct
    import zlib

    def chunk(tag: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF)

    head = chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0))
    return b"\x89PNG\r\n\x1a\n" + head + chunk(b"IDAT", zlib.compress(b"\x00" * 100)) + chunk(b"IEND", b"")


def make_cases(folder: Path, quick: bool) -> list[tuple[str, str, dict]]:
    """``(label, spec, read options)`` of every case, their files written to ``folder``."""
    svg = '<svg xmlns="http://www.w3.org/2000/svg" width="1000" height="1000">{}</svg>'
    cases = []
    n = 20_000 if quick else 1_000_000
    pts = _circle(n)
    (folder / "big.json").write_text(json.dumps(np.round(pts, 3).tolist()))
    cases.append((f"JSON, {n:,} vertices", str(folder / "big.json"), {}))
    (folder / "big.csv").write_text("x,y\n" + "\n".join(f"{x:.3f},{y:.3f}" for x, y in pts))
    cases.append((f"CSV, {n:,} vertices", str(folder / "big.csv"), {}))
    n_npy = 100_000 if quick else 4_000_000
    np.save(folder / "big.npy", _circle(n_npy))
    cases.append((f"NPY, {n_npy:,} vertices", str(folder / "big.npy"), {}))
    n_seg = 20_000 if quick else 900_000
    ring = _circle(n_seg)
    d = "M" + " ".join(f"{x:.2f},{y:.2f}" for x, y in ring) + "Z"
    (folder / "path.svg").write_text(svg.format(f'<path d="{d}"/>'))
    cases.append((f"SVG, one path of {len(d) / 1e6:.1f} MB of data ({n_seg:,} points)", str(folder / "path.svg"), {}))
    n_el = 2_000 if quick else 99_999
    rects = "".join(f'<rect x="{k % 300 * 3}" y="{k // 300 * 3}" width="2" height="2"/>' for k in range(n_el))
    (folder / "many.svg").write_text(svg.format(rects))
    cases.append((f"SVG, {n_el:,} elements", str(folder / "many.svg"), {}))
    levels = ['<rect id="l0" width="1" height="1"/>']
    levels += [f'<g id="l{k}">' + f'<use href="#l{k - 1}"/>' * 10 + "</g>" for k in range(1, 10)]
    (folder / "laughs.svg").write_text(svg.format("<defs>" + "".join(levels) + '</defs><use href="#l9"/>'))
    cases.append(("SVG, <use>s expanding to 2.2·10^9 elements", str(folder / "laughs.svg"), {}))
    side = 1_000 if quick else 8_000
    _write_disc_png(folder / "disc.png", side)
    cases.append((f"PNG, {side:,} x {side:,} pixels", str(folder / "disc.png"), {}))
    (folder / "bomb.png").write_bytes(_png_header(100_000, 100_000))
    cases.append(("PNG declaring 100,000 x 100,000 pixels", str(folder / "bomb.png"), {}))
    n_glyphs = 500 if quick else 6_000
    _make_font(folder / "many.ttf", n_glyphs)
    cases.append((f"font of {n_glyphs:,} glyphs, one glyph", f"{folder / 'many.ttf'}:U+{0x4E00 + n_glyphs // 2:04X}", {}))
    if os.path.exists("/dev/zero"):
        mb = 10 if quick else 200
        cases.append((f"/dev/zero, refused at {mb} MiB", "/dev/zero", {"fmt": "json", "max_bytes": mb * 2**20}))
    return cases


def _write_disc_png(path: Path, side: int) -> None:
    from PIL import Image

    yy, xx = np.ogrid[:side, :side]
    img = np.where(np.hypot(yy - side / 2, xx - side / 2) < side / 3, 0, 255).astype(np.uint8)
    Image.fromarray(img).save(path)


def run_case(spec: str, options: dict) -> dict:
    proc = subprocess.run([sys.executable, "-c", _RUNNER, spec, json.dumps(options)], capture_output=True,
                          text=True, timeout=900)
    if proc.returncode != 0:
        return {"seconds": None, "peak_mb": None, "result": f"crashed: {proc.stderr.strip().splitlines()[-1:]}"}
    return json.loads(proc.stdout)


def table(rows: dict) -> str:
    lines = ["| input | result | time, s | peak memory above the start, MB |", "|---|---|---|---|"]
    for label, r in rows.items():
        t = "-" if r["seconds"] is None else f"{r['seconds']:.2f}"
        m = "-" if r["peak_mb"] is None else f"{r['peak_mb']:.0f}"
        lines.append(f"| {label} | {r['result']} | {t} | {m} |")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="every case at a small size, for a smoke run")
    ap.add_argument("--out", default=str(HERE / "results"), help="folder for read_limits.json and .md")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    rows = {}
    with tempfile.TemporaryDirectory(prefix="read-limits-") as tmp:
        for label, spec, options in make_cases(Path(tmp), args.quick):
            started = time.perf_counter()
            rows[label] = run_case(spec, options)
            print(f"{label}: {rows[label]['result']} ({time.perf_counter() - started:.1f} s)", file=sys.stderr)
    md = table(rows)
    info = machine_info()
    (out / "read_limits.json").write_text(json.dumps({"machine": info, "quick": args.quick, "rows": rows}, indent=1))
    (out / "read_limits.md").write_text(md + f"\nMeasured on {info['summary']}.\n")
    print(md)
    return 0


if __name__ == "__main__":
    sys.exit(main())
