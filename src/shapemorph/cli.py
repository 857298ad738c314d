"""Command-line front end: ``shapemorph features | match | morph | batch | studio | demo``.

Uses only the public library API.  Library errors become one line on
stderr and exit code 1; usage errors exit with 2 (argparse); success is 0.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
import warnings
from pathlib import Path

import numpy as np

import shapemorph
import shapemorph.io
from shapemorph import viz
from shapemorph.errors import InputLimitError, ShapemorphError, VertexLimitError
from shapemorph.measures import format_report
from shapemorph.geometry import crosses_itself
from shapemorph.interrupts import EXIT_TERMINATED, Terminated, interruption_in_c_call, signals_as_interrupts
from shapemorph.io.aligned_writer import check_aligned_output, write_aligned

__all__ = ["main"]

EXIT_OK, EXIT_FAILURE, EXIT_USAGE = 0, 1, 2
DEFAULT_MAX_VERTICES = 200_000
# Contours per input when every contour is morphed: pairing them costs time growing with
# the square of the count (about 6 s for 400 small contours, 23 s for 1,000; 0.2 GB).
DEFAULT_MAX_CONTOURS = 500
# Outlines longer than this are not checked for crossing themselves (the check is O(n^2) at worst).
_CROSSING_CHECK_MAX = 20_000
MAX_FRAMES = shapemorph.io.save.MAX_FRAMES
# The reader limits the command line can raise, and their options.
_LIMIT_DEFAULTS = {"max_bytes": shapemorph.io.base.MAX_INPUT_BYTES, "max_pixels": shapemorph.io.readers.MAX_PIXELS,
                   "max_elements": shapemorph.io.readers.MAX_ELEMENTS}
_LIMIT_FLAGS = {"max_bytes": "--max-input-mb", "max_pixels": "--max-pixels", "max_elements": "--max-elements"}
_MAX_BUFFERED_PIXELS = 2**28  # pixels of the frames a GIF or APNG is assembled from in memory (~10 bytes each)


class UsageError(Exception):
    """Bad combination of options (exit code 2)."""


# --------------------------------------------------------------------------- parsing helpers
def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, got {value}")
    return value


def _number(low: float | None = None, high: float | None = None, *, strict_low: bool = False):
    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
        if not np.isfinite(value):
            raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
        if low is not None and (value <= low if strict_low else value < low):
            raise argparse.ArgumentTypeError(f"must be {'>' if strict_low else '>='} {low:g}, got {value:g}")
        if high is not None and value > high:
            raise argparse.ArgumentTypeError(f"must be <= {high:g}, got {value:g}")
        return value

    return parse


def _weights(text: str) -> tuple[float, float, float]:
    parts = text.split(",")
    try:
        values = tuple(float(p) for p in parts)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected three numbers WV,WR,WS, got {text!r}") from None
    if len(values) != 3 or not all(np.isfinite(values)) or min(values) < 0:
        raise argparse.ArgumentTypeError(f"expected three non-negative numbers WV,WR,WS, got {text!r}")
    if sum(values) == 0:
        raise argparse.ArgumentTypeError("the weights must not all be zero")
    return values  # type: ignore[return-value]


def _count(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be 0 or more, got {value}")
    return value


def _open_unit(text: str) -> float:
    value = _number(0.0, 1.0, strict_low=True)(text)
    if value >= 1.0:
        raise argparse.ArgumentTypeError(f"must be < 1, got {value:g}")
    return value


def _smooth(text: str) -> str | float:
    if text == "auto":
        return "auto"
    return _number(0.0, strict_low=True)(text)


def _size(text: str) -> tuple[int, int]:
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected WIDTHxHEIGHT, e.g. 512x512, got {text!r}") from None
    if not (1 <= w <= 16384 and 1 <= h <= 16384):
        raise argparse.ArgumentTypeError(f"size must be between 1x1 and 16384x16384, got {text!r}")
    return w, h


def _contour_pairs(text: str) -> list[tuple[int, int]]:
    pairs = []
    for item in text.split(","):
        try:
            i, j = (int(v) for v in item.split(":"))
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"expected SRC:DST contour index pairs such as 0:0,1:2 (-1: no partner), got {text!r}"
            ) from None
        pairs.append((i, j))
    return pairs


def _pin(text: str) -> tuple[int | None, tuple[tuple[float, float], tuple[float, float]]]:
    """``[SEG@]X0,Y0:X1,Y1`` -> (segment or None, ((x0, y0), (x1, y1)))."""
    seg, _, body = text.rpartition("@")
    try:
        ends = body.split(":")
        xy = [tuple(float(v) for v in end.split(",")) for end in ends]
        if len(ends) != 2 or any(len(p) != 2 for p in xy) or not np.isfinite(xy).all():
            raise ValueError
        segment = int(seg) if seg else None
        if segment is not None and segment < 0:
            raise ValueError
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected X0,Y0:X1,Y1 (a source point and the target point it becomes), or SEG@X0,Y0:X1,Y1 "
            f"for segment SEG of a chain; got {text!r}") from None
    return segment, (xy[0], xy[1])


def _key_times(text: str) -> list[float]:
    try:
        return [float(v) for v in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected comma-separated times such as 0,0.3,1; got {text!r}") from None


def _pin_options(p: argparse.ArgumentParser, chain: bool) -> None:
    g = p.add_argument_group("pins (points that must correspond)")
    seg = " In a chain, SEG@X0,Y0:X1,Y1 pins segment SEG (0: the first two shapes; default 0)." if chain else ""
    g.add_argument("--pin", dest="pin", type=_pin, action="append", default=[], metavar="X0,Y0:X1,Y1",
                   help="the source outline point nearest to X0,Y0 becomes the target outline point nearest to X1,Y1, "
                        "in the coordinates of the inputs as read (y up; those of the JSON output); repeatable. "
                        "SVG inputs also pin <circle id=\"pin-...\"> centres to the circle of the same id in the "
                        f"other file.{seg}")
    g.add_argument("--pins", dest="pins_file", metavar="FILE.json",
                   help="pins from a file: the JSON output of an earlier morph or match (its \"pins\"), or a list "
                        "of [[x0, y0], [x1, y1]]")


def _input_options(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("input")
    g.add_argument("--from", dest="fmt", choices=["json", "csv", "npy", "svg", "image", "font"],
                   help="input format (default: from the file extension)")
    g.add_argument("--element", metavar="ID", action="append",
                   help="SVG: read only this element (an id, or TAG:N for the N-th <TAG>, e.g. path:3; a group "
                        "stands for its content); repeat it to pick several (default: everything the drawing fills)")
    g.add_argument("--tolerance", type=_number(1e-6, 0.1), metavar="REL",
                   help="SVG/font: curve flattening tolerance as a fraction of the shape's diagonal")
    g.add_argument("--threshold", type=_open_unit, metavar="LEVEL",
                   help="images: grey level in (0, 1) separating shape from background (default: Otsu)")
    g.add_argument("--invert", action="store_true", help="images: the shape is light on a dark background")
    g.add_argument("--min-area", type=_number(0.0), metavar="PX", help="images: drop specks smaller than this many pixels")
    g.add_argument("--glyph", help="fonts: the glyph (a character, U+XXXX or a glyph name) when not given as FONT:GLYPH")
    g.add_argument("--open", dest="open_curve", action="store_true",
                   help="treat point-list inputs as open curves (JSON inputs may say \"closed\": false)")
    g.add_argument("--repair", action="store_true",
                   help="split closed outlines that cross themselves (a figure eight, a bow tie) into loops that do "
                        "not, by the input's fill rule, instead of refusing them")
    g.add_argument("--max-vertices", type=_positive_int, default=DEFAULT_MAX_VERTICES, metavar="N",
                   help=f"refuse inputs with more vertices than this, and SVG files with a path of more points, "
                        f"before they are parsed (default: {DEFAULT_MAX_VERTICES})")
    g.add_argument("--max-input-mb", type=_positive_int, default=_LIMIT_DEFAULTS["max_bytes"] // 2**20, metavar="MB",
                   help="refuse input files (and .svgz after inflating, and standard input) larger than this "
                        f"(default: {_LIMIT_DEFAULTS['max_bytes'] // 2**20})")
    g.add_argument("--max-pixels", type=_positive_int, default=_LIMIT_DEFAULTS["max_pixels"], metavar="N",
                   help=f"images: refuse more pixels than this, before decoding (default: {_LIMIT_DEFAULTS['max_pixels']})")
    g.add_argument("--max-elements", type=_positive_int, default=_LIMIT_DEFAULTS["max_elements"], metavar="N",
                   help="SVG: refuse files of more elements, drawing more elements (each <use> copy counts) or "
                        f"subpaths than this (default: {_LIMIT_DEFAULTS['max_elements']})")


def _detection_options(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("feature points (IPAN99)")
    g.add_argument("--alpha-max", type=_number(0.0, 180.0, strict_low=True), default=165.0, metavar="DEG",
                   help="largest opening angle of a corner, degrees (default: 165)")
    g.add_argument("--dmin", type=_number(0.0, 0.5, strict_low=True), default=0.015, metavar="REL",
                   help="shortest corner arm as a fraction of the perimeter (default: 0.015)")
    g.add_argument("--dmax-ratio", type=_number(1.0), default=2.0, metavar="X",
                   help="longest corner arm as a multiple of the shortest (default: 2)")
    g.add_argument("--smooth", type=_smooth, metavar="auto|SIGMA",
                   help="detect on a Gaussian-smoothed copy: 'auto' (sigma = mean edge length) or sigma in shape units")


def _matching_options(p: argparse.ArgumentParser) -> None:
    _detection_options(p)
    g = p.add_argument_group("correspondence")
    g.add_argument("--matcher", choices=["default", "paper"], default="default",
                   help="'default' (robust: global prior, skips) or 'paper' (Yang & Feng 2009 as published)")
    g.add_argument("--weights", type=_weights, default=(1.0, 0.0, 0.0), metavar="WV,WR,WS",
                   help="weights of appearance, orientation and size in the matching cost (default: 1,0,0)")
    g.add_argument("--rotation", choices=["auto", "none", "free"], default="auto",
                   help="which reading of the target the matching takes: 'auto' (default: upright unless the target "
                        "clearly is a turned copy), 'none' (never more than a small turn) or 'free' "
                        "(rotation-invariant)")


def _picture_options(g) -> None:  # noqa: ANN001 - an argument group
    g.add_argument("--size", type=_size, default=(512, 512), metavar="WxH", help="frame size in pixels (default: 512x512)")
    g.add_argument("--fill", default=None,
                   help="fill colour of closed parts (a CSS colour: name, #rrggbb, #rrggbbaa, rgb(), hsl(); or 'none'); "
                        "default: the inputs' own fills, else #1f77b4")
    g.add_argument("--stroke", default=None,
                   help="outline colour, also the colour of open curves ('none': no outline); "
                        "default: the inputs' own strokes, else no outline (open curves: the fill colour)")
    g.add_argument("--stroke-width", type=_number(0.0), default=None, metavar="PX",
                   help="outline and curve width in pixels; default: the inputs' own widths, "
                        "else 0.8%% of the smaller side of --size")
    g.add_argument("--background", default="white",
                   help="background colour, or 'transparent' where the format allows (MP4 has no alpha: drawn on white, with a warning)")


def _render_options(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("rendering (GIF, APNG, MP4, PNG frames, HTML, SVG, Lottie)")
    _picture_options(g)
    g.add_argument("--fps", type=_number(0.0, 240.0, strict_low=True), default=25.0, help="frames per second (default: 25)")
    g.add_argument("--duration", type=_number(0.0, 3600.0, strict_low=True), metavar="SECONDS",
                   help="length of the animation; sets the frame count from --fps (instead of --frames)")
    g.add_argument("--easing", choices=["linear", "ease-in-out"], default="linear", help="timing of the animation")
    g.add_argument("--loop", choices=["forward", "pingpong"], default="forward", help="play once forward, or forward and back")
    g.add_argument("--animate", action="store_true", help="SVG output: an animated SVG (SMIL) instead of a filmstrip")
    g.add_argument("--to", dest="to_fmt", choices=["json", "svg", "gif", "apng", "png", "mp4", "html", "lottie", "dotlottie", "frames"],
                   help="output format (default: from the extension of -o)")
    g.add_argument("--max-frames", type=_positive_int, default=MAX_FRAMES, metavar="N",
                   help=f"refuse to write more frames than this (default: {MAX_FRAMES}); MP4, PNG frames and JSON "
                        "are written frame by frame, so a higher limit costs only time and disk")


_SUBPARSERS: dict[str, argparse.ArgumentParser] = {}


def build_parser() -> argparse.ArgumentParser:
    """The argument parser (exposed for documentation and tests)."""
    parser = argparse.ArgumentParser(
        prog="shapemorph",
        description="Morph one 2D shape into another: automatic feature matching and hierarchical interpolation.",
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {_version()}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    _SUBPARSERS.clear()

    p = sub.add_parser("features", help="detect the feature points of one shape",
                       description="Detect high-curvature feature points (IPAN99) and print them as JSON.")
    p.add_argument("src", metavar="SRC", help="shape file (JSON, CSV, NPY, SVG, image, or FONT:GLYPH)")
    p.add_argument("-o", "--output", metavar="OUT.json", help="write the JSON here instead of standard output")
    p.add_argument("--figure", metavar="OUT.png", help="also draw the shape with numbered feature points (PNG/SVG/PDF)")
    _input_options(p)
    _detection_options(p)
    _common(p)

    p = sub.add_parser("match", help="match feature points of two shapes and align their vertices",
                       description="Match two shapes and write the correspondence as JSON.")
    p.add_argument("src", metavar="SRC", help="source shape file")
    p.add_argument("dst", metavar="DST", help="target shape file")
    p.add_argument("-o", "--output", metavar="OUT.json", help="write the JSON here instead of standard output")
    p.add_argument("--figure", metavar="OUT.png", help="also draw both shapes with their matched feature points")
    _input_options(p)
    _matching_options(p)
    _pin_options(p, chain=False)
    _common(p)

    p = sub.add_parser("morph", help="morph one shape into another (or through several) and write the frames",
                       description="Morph SRC into DST, or through a chain of keys SRC -> DST -> NEXT ... with one "
                                   "vertex set. The output format follows the extension of -o: "
                                   ".json (frames as data), .svg (filmstrip; --animate for SMIL), .gif, .apng/.png, "
                                   ".mp4, .html (player), .lottie.json (Lottie animation), .lottie (the same, "
                                   "zipped as dotLottie), or a folder ending in / for PNG frames.")
    p.add_argument("src", metavar="SRC", help="source shape file")
    p.add_argument("dst", metavar="DST", help="target shape file")
    p.add_argument("more", metavar="NEXT", nargs="*", help="further key shapes: the morph runs SRC -> DST -> NEXT ...")
    p.add_argument("-o", "--output", metavar="OUT", required=True, help="output file (format from the extension)")
    p.add_argument("--frames", type=_positive_int, default=None, metavar="N",
                   help="number of frames, both ends included (default: 11 for JSON/SVG filmstrips, else 50; "
                        "at most --max-frames)")
    p.add_argument("--method", choices=["straight", "hierarchical", "intrinsic", "linear"], default="straight",
                   help="interpolation: 'straight' (default: every vertex straight to its counterpart in a frame that "
                        "turns and grows with the shape, untangled by the hierarchical frames where it would fold), "
                        "'hierarchical' (Yang & Feng 2009's two levels: keeps swinging limbs rigid), "
                        "'intrinsic' (Sederberg 1993) or 'linear'")
    p.add_argument("--frame", choices=["intrinsic", "rigid"], default="intrinsic",
                   help="hierarchical frame polygons: 'intrinsic' (edge lengths and angles blended, a steady turn; "
                        "default) or 'rigid' (the paper's as-rigid-as-possible triangles)")
    p.add_argument("--report", action="store_true",
                   help="also print the in-between measures (spin, turning overshoot, self-crossing frames, "
                        "folded triangles, jerk) to standard error")
    p.add_argument("--closing", choices=["similarity", "paper"], default="similarity",
                   help="how features are fitted onto the frame: 'similarity' (continuous in t) or the paper's length tweak")
    p.add_argument("--size-correction", type=_number(0.0, 10.0), default=0.25, metavar="REL",
                   help="hierarchical method, closed shapes: scale each in-between frame about its centroid by at most "
                        "this fraction of its size so that its linear size changes linearly from source to target "
                        "(default: 0.25; 0 leaves the frames as the interpolation makes them)")
    p.add_argument("--figure", metavar="OUT.png", help="also draw the frame polygons (the paper's Figs. 5 and 6)")
    p.add_argument("--filmstrip", metavar="OUT.png",
                   help="also draw a filmstrip figure of 7 frames, tinted from source to target (PNG/SVG/PDF)")
    _pair_options(p)
    g = p.add_argument_group("chains (three or more inputs)")
    g.add_argument("--key-times", type=_key_times, metavar="T0,T1,...",
                   help="when each key is reached, rising from 0 to 1, one per input (default: evenly spaced)")
    g.add_argument("--timing", choices=["smooth", "hold"], default="smooth",
                   help="'smooth': the motion runs through the inner keys with continuous velocity (default); "
                        "'hold': it stops at every key")
    _input_options(p)
    _matching_options(p)
    _pin_options(p, chain=True)
    _render_options(p)
    _common(p)

    p = sub.add_parser("batch", help="morph every job of a manifest, on all local cores or a Dask cluster",
                       description="Run one morph per row of MANIFEST, each writing its output under OUTDIR. "
                                   "A rerun skips the jobs whose output is complete and up to date; a job that fails "
                                   "is reported in one line and the others go on. Exit code 1 if any job failed.")
    p.add_argument("manifest", metavar="MANIFEST",
                   help="CSV with a header row naming at least source,target,output, or JSON Lines (.jsonl) of "
                        "objects with source and target (or inputs, a list of keyframes) and output; every further "
                        "column or key is a morph option by its long name without dashes (frames, method, size, ...); "
                        "relative input paths are relative to the manifest's folder")
    p.add_argument("-o", "--output", metavar="OUTDIR", required=True,
                   help="output folder (created if missing); each job's output is a path inside it whose "
                        "extension picks the format as morph -o does")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--workers", type=_count, metavar="N",
                       help="worker processes on this machine (default: one per core; 0: one job after another "
                            "in this process)")
    where.add_argument("--scheduler", metavar="ADDRESS",
                       help="run the jobs on the Dask cluster of this scheduler (tcp://HOST:8786, or a scheduler "
                            "file); needs shapemorph[dask] here and the same shapemorph on every worker, which must "
                            "see the inputs and OUTDIR at the same paths")
    p.add_argument("--force", action="store_true", help="redo every job, also those whose output is up to date")
    p.add_argument("--report", metavar="FILE",
                   help="where the report of the run goes: .csv, or .jsonl for JSON Lines "
                        "(default: OUTDIR/batch-report.csv)")
    _common(p)

    p = sub.add_parser("align", help="write both shapes resampled so that vertex k of one matches vertex k of the other",
                       description="Match SRC and DST as morph does and write both outlines on common vertices "
                                   "(contour by contour the same vertex counts, vertex k of SRC becoming vertex k "
                                   "of DST), ready for any tool that blends paths vertex by vertex, such as CSS "
                                   "d: path() transitions. -o .svg: the two paths side by side (ids source-K and "
                                   "target-K, the same commands); -o .json: their coordinates and path data.")
    p.add_argument("src", metavar="SRC", help="source shape file")
    p.add_argument("dst", metavar="DST", help="target shape file")
    p.add_argument("-o", "--output", metavar="OUT.svg|OUT.json", required=True, help="output file")
    _pair_options(p)
    _input_options(p)
    _matching_options(p)
    _pin_options(p, chain=False)
    _picture_options(p.add_argument_group("drawing (SVG)"))
    _common(p)

    p = sub.add_parser("studio", help="an interactive page to pin points, tune the matching and export",
                       description="Serve a local page (on 127.0.0.1 only) that shows SRC and DST with their feature "
                                   "points and correspondence: click a point on each shape to pin them together, "
                                   "click a pin to remove it, change the matching, scrub and play the morph, and "
                                   "export it in any format 'morph' writes. Stop with Ctrl-C.")
    p.add_argument("src", metavar="SRC", help="source shape file")
    p.add_argument("dst", metavar="DST", help="target shape file")
    p.add_argument("--port", type=int, default=0, metavar="N", help="port to listen on (default: any free port)")
    p.add_argument("--no-browser", action="store_true", help="print the address instead of opening a browser")
    p.add_argument("--out-dir", default=".", metavar="DIR", help="folder exports are written to (default: here)")
    _input_options(p)
    _pin_options(p, chain=False)
    _common(p)

    p = sub.add_parser("demo", help="morph the bundled example shapes and write a filmstrip",
                       description="Morph the bundled figure with its arms down into the same figure with its arms raised, "
                                   "and write the result (an SVG filmstrip by default).")
    p.add_argument("-o", "--output", metavar="OUT", default="shapemorph-demo.svg",
                   help="output file (default: shapemorph-demo.svg in the current folder)")
    p.add_argument("--frames", type=_positive_int, default=None, metavar="N", help="number of frames")
    _render_options(p)
    _common(p)
    _SUBPARSERS.update(sub.choices)
    return parser


def _pair_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--contour-pairs", type=_contour_pairs, metavar="I:J,...",
                   help="shapes of several contours: source contour I becomes target contour J "
                        "(indices in file order, -1: vanishes or appears); other contours are paired automatically")
    p.add_argument("--max-contours", type=_positive_int, default=DEFAULT_MAX_CONTOURS, metavar="N",
                   help=f"refuse to morph every contour of inputs with more contours than this "
                        f"(default: {DEFAULT_MAX_CONTOURS})")


def _common(p: argparse.ArgumentParser) -> None:
    p.add_argument("-q", "--quiet", action="store_true", help="no progress or warnings on standard error")


def _version() -> str:
    try:
        from importlib.metadata import version

        return version("shapemorph")
    except Exception:  # pragma: no cover - not installed
        return "unknown"


# --------------------------------------------------------------------------- reporting
class _Reporter:
    def __init__(self, quiet: bool) -> None:
        self.quiet = quiet
        self._start = time.monotonic()
        self._shown = False

    def warn(self, message: str) -> None:
        if not self.quiet:
            print(f"shapemorph: warning: {message}", file=sys.stderr)

    def info(self, message: str) -> None:
        if not self.quiet:
            print(message, file=sys.stderr)

    def progress(self, done: int, total: int) -> None:
        if self.quiet or not sys.stderr.isatty() and not os.environ.get("SHAPEMORPH_PROGRESS"):
            return
        if not self._shown and time.monotonic() - self._start < 0.5 and done < total:
            return
        self._shown = True
        width = 30
        filled = int(width * done / max(total, 1))
        print(f"\rrendering [{'#' * filled}{'.' * (width - filled)}] {done}/{total}", end="", file=sys.stderr)
        if done >= total:
            print(file=sys.stderr)


# --------------------------------------------------------------------------- commands
class _Failure(Exception):
    """A failure the CLI reports with exit code 1."""


def _read(spec: str, args, reporter: _Reporter) -> shapemorph.Shape:
    """The shape in ``spec`` (a file, ``FONT:GLYPH`` or a system font), its warnings reported."""
    limit = getattr(args, "max_vertices", DEFAULT_MAX_VERTICES)
    limits = {"max_bytes": getattr(args, "max_input_mb", _LIMIT_DEFAULTS["max_bytes"] // 2**20) * 2**20,
              "max_pixels": getattr(args, "max_pixels", _LIMIT_DEFAULTS["max_pixels"]),
              "max_elements": getattr(args, "max_elements", _LIMIT_DEFAULTS["max_elements"])}
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", shapemorph.ShapemorphWarning)
        try:
            shape = shapemorph.read(
                spec, fmt=getattr(args, "fmt", None), element=getattr(args, "element", None),
                tolerance=getattr(args, "tolerance", None), threshold=getattr(args, "threshold", None),
                invert=getattr(args, "invert", False), min_area=getattr(args, "min_area", None),
                glyph=getattr(args, "glyph", None), max_vertices=limit, repair=getattr(args, "repair", False),
                **limits,
            )
        except VertexLimitError as exc:
            raise _Failure(f"{exc.source}: {exc.what}, more than --max-vertices {limit}; raise the limit to try") from None
        except InputLimitError as exc:
            flag = _LIMIT_FLAGS.get(exc.option, exc.option)
            value = limits[exc.option] // 2**20 if exc.option == "max_bytes" else exc.limit
            raise _Failure(f"{exc.source}: {exc.what}, more than {flag} {value} allows; raise the limit to try") from None
    _report_warnings(caught, reporter)
    if getattr(args, "open_curve", False) and shape.n_contours == 1 and shape.closed[0]:
        shape = shapemorph.as_shape(shape.contours[0], closed=False, name=shape.name)
    return shape


def _report_warnings(caught, reporter: _Reporter) -> None:
    for message in dict.fromkeys(" ".join(str(w.message).split()) for w in caught):
        reporter.warn(message)


def _one_contour(shape: shapemorph.Shape, reporter: _Reporter) -> shapemorph.Contour:
    """The contour that stands for a shape in ``features`` and ``match`` (with a warning if others are left out)."""
    k = shape.main_contour()
    if shape.n_contours > 1:
        reporter.warn(f"{shape.name}: has {shape.n_contours} contours; using the outer contour of the largest part")
    return shape.contour(k)


def _warn_crossing(shape: shapemorph.Shape, reporter: _Reporter) -> None:
    """Warn about each contour that crosses itself: the morph may fold there."""
    if reporter.quiet or shape.n_vertices > _CROSSING_CHECK_MAX:
        return
    crossing = [k for k in range(shape.n_contours) if crosses_itself(shape.contours[k], shape.closed[k])]
    if crossing:
        which = ", ".join(map(str, crossing[:5])) + (" ..." if len(crossing) > 5 else "")
        what = "the outline crosses" if shape.n_contours == 1 else f"contour {which} crosses"
        reporter.warn(f"{shape.name}: {what} itself; the morph may fold")


def _match_options(args) -> dict:
    return {"weights": args.weights, "matcher": args.matcher, "alpha_max_deg": args.alpha_max,
            "d_min_rel": args.dmin, "d_max_ratio": args.dmax_ratio, "smooth": args.smooth,
            "rotation": args.rotation}


def _read_pins_file(path: str) -> list[tuple[int, object]]:
    """``(segment, pin)`` from a JSON file: a morph's or match's output (its ``"pins"``) or a list of point pairs."""
    try:
        with open(path, encoding="utf-8") as fh:
            doc = json.load(fh)
    except OSError as exc:
        raise _Failure(f"{path}: cannot be read ({exc.strerror or exc})") from None
    except (ValueError, UnicodeDecodeError) as exc:
        raise _Failure(f"{path}: is not JSON ({_one_line(exc)})") from None
    items = doc.get("pins") if isinstance(doc, dict) else doc
    if not isinstance(items, list):
        raise _Failure(f"{path}: holds no list of pins (expected a list, or an object with \"pins\")")
    out = []
    for n, item in enumerate(items, start=1):
        try:
            if isinstance(item, dict):
                name = str(item.get("name", f"pin {n}"))
                src, tgt = (tuple(float(v) for v in item[k]) for k in ("source", "target"))
                pin = shapemorph.Pin(name, src, tgt, src, tgt, -1, -1)
                segment = int(item.get("segment", 0))
            else:
                pin, segment = [[float(v) for v in p] for p in item], 0
            out.append((segment, pin))
        except (KeyError, TypeError, ValueError):
            raise _Failure(f"{path}: pin {n} is not a pair of points (\"source\" and \"target\", "
                           "or [[x0, y0], [x1, y1]])") from None
    return out


def _pins_by_segment(args, n_segments: int) -> dict[int, list]:
    """The pins of ``--pin`` and ``--pins``, per segment (0 when there is one)."""
    found = [(0 if seg is None else seg, pq) for seg, pq in args.pin]
    if args.pins_file:
        found += _read_pins_file(args.pins_file)
    out: dict[int, list] = {}
    for seg, pin in found:
        if seg >= n_segments:
            what = "two inputs make one segment, 0" if n_segments == 1 else f"the inputs make segments 0..{n_segments - 1}"
            raise UsageError(f"a pin names segment {seg}, but {what}")
        out.setdefault(seg, []).append(pin)
    return out


def _call_reporting(reporter: _Reporter, fn, *args, **kwargs):
    """``fn(*args, **kwargs)`` with its warnings reported as one-line warnings."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", shapemorph.ShapemorphWarning)
        out = fn(*args, **kwargs)
    _report_warnings(caught, reporter)
    return out


def _emit_json(path: str | None, doc: dict, reporter: _Reporter) -> None:
    if path:
        shapemorph.io.write_json(path, doc)
        reporter.info(f"wrote {path}")
    else:
        json.dump(doc, sys.stdout, separators=(",", ":"))
        sys.stdout.write("\n")


def _check_outputs_early(args) -> None:
    """Refuse unusable output paths before any work, so that a long morph does not fail at its end."""
    output = getattr(args, "output", None)
    if args.command == "batch":  # a folder, checked (and made) by the batch itself
        return
    if args.command in ("morph", "demo"):
        shapemorph.io.check_output(output, getattr(args, "to_fmt", None))
    elif args.command == "align":
        check_aligned_output(output)
    elif output:
        shapemorph.io.check_output_path(output)
    for figure in (getattr(args, "figure", None), getattr(args, "filmstrip", None)):
        _check_figure(figure)
        if figure:
            shapemorph.io.check_output_path(figure)


def _check_figure(figure: str | None) -> None:
    if figure:
        if Path(figure).suffix.lower() not in (".pdf", ".png", ".svg"):
            raise _Failure(f"{figure}: unsupported figure format {Path(figure).suffix or '(no extension)'!r}; "
                           "use one of .pdf, .png, .svg")


def _cmd_features(args, reporter: _Reporter) -> int:
    _check_figure(args.figure)
    contour = _one_contour(_read(args.src, args, reporter), reporter)
    det = shapemorph.DetectionParams(alpha_max_deg=args.alpha_max, d_min_rel=args.dmin,
                                     d_max_ratio=args.dmax_ratio, smooth=args.smooth)
    idx = shapemorph.detect_features(contour, det)
    doc = {
        "features": contour.input_index[idx].tolist(),
        "points": contour.points[idx].tolist(),
        "closed": contour.closed,
        "n_vertices": contour.n_vertices,
    }
    _emit_json(args.output, doc, reporter)
    if args.figure:
        viz.features_figure(args.figure, contour.points, idx, closed=contour.closed, title=Path(args.src).name)
        reporter.info(f"wrote {args.figure}")
    return EXIT_OK


def _cmd_match(args, reporter: _Reporter) -> int:
    _check_figure(args.figure)
    src = _one_contour(_read(args.src, args, reporter), reporter)
    dst = _one_contour(_read(args.dst, args, reporter), reporter)
    if src.closed != dst.closed:
        raise _Failure(f"{args.src} and {args.dst}: one is an open curve and the other closed; both must be the same kind")
    pins = _pins_by_segment(args, 1).get(0)
    corr = _call_reporting(reporter, shapemorph.match_features, src, dst, pins=pins, **_match_options(args))
    _emit_json(args.output, shapemorph.io.match_document(corr), reporter)
    if args.figure:
        viz.match_figure(args.figure, src.points, dst.points, corr.source_features, corr.target_features,
                         corr.pairs, closed=src.closed)
        reporter.info(f"wrote {args.figure}")
    return EXIT_OK


def _render_settings(args) -> shapemorph.io.RenderOptions:
    return shapemorph.io.RenderOptions(size=args.size, fps=args.fps, fill=args.fill, stroke=args.stroke,
                                       stroke_width=args.stroke_width, background=args.background)


def _save(m: shapemorph.Morph, args, reporter: _Reporter, default_still: int | None = None) -> None:
    if args.duration is not None and args.frames is not None:
        raise UsageError("give either --frames or --duration, not both")
    frames = args.frames if args.frames is not None or default_still is None else default_still
    if args.duration is not None:
        frames = max(2, int(round(args.duration * args.fps)))
    limit = getattr(args, "max_frames", MAX_FRAMES)
    if frames is not None and frames > limit:
        raise UsageError(f"{frames} frames is more than --max-frames {limit}; "
                         "use fewer --frames, a shorter --duration or a lower --fps, or raise --max-frames")
    kind = shapemorph.io.save_format(args.output, args.to_fmt)
    n = frames if frames is not None else 50
    if kind in ("gif", "apng") and n * args.size[0] * args.size[1] > _MAX_BUFFERED_PIXELS:
        raise UsageError(f"{n} frames of {args.size[0]}x{args.size[1]} pixels is more than the "
                         f"{_MAX_BUFFERED_PIXELS} pixels a GIF or APNG is built from in memory; "
                         "lower --size or --frames")
    with warnings.catch_warnings(record=True) as caught:  # as one-line warnings, not Python's two
        warnings.simplefilter("always")
        m.save(args.output, frames=frames, fmt=args.to_fmt, animate=args.animate, easing=args.easing,
               loop=args.loop, options=_render_settings(args), max_frames=limit, progress=reporter.progress)
    _report_warnings(caught, reporter)


def _check_inputs(specs: list[str], shapes: list[shapemorph.Shape], args, reporter: _Reporter) -> None:
    """The checks every morph's inputs pass (``morph`` and ``align``): contour count, crossings, open or closed."""
    for spec, shape in zip(specs, shapes):
        if shape.n_contours > args.max_contours:
            raise _Failure(f"{spec}: has {shape.n_contours} contours, more than --max-contours "
                           f"{args.max_contours}; raise the limit to try")
        _warn_crossing(shape, reporter)
    for (a, sa), (b, sb) in zip(zip(specs, shapes), zip(specs[1:], shapes[1:])):
        if sa.n_contours == 1 and sb.n_contours == 1 and sa.closed[0] != sb.closed[0]:
            raise _Failure(f"{a} and {b}: one is an open curve and the other closed; both must be the same kind")
    if args.contour_pairs and max(shapes[0].n_contours, shapes[1].n_contours) == 1:
        reporter.warn("--contour-pairs ignored: it needs inputs of several contours")


def _contour_pairs_of(args, src: shapemorph.Shape, dst: shapemorph.Shape):
    return args.contour_pairs if max(src.n_contours, dst.n_contours) > 1 else None


def _cmd_morph(args, reporter: _Reporter) -> int:
    _check_figure(args.figure)
    _check_figure(args.filmstrip)
    specs = [args.src, args.dst, *args.more]
    chain = len(specs) > 2
    if not chain and args.key_times is not None:
        raise UsageError("--key-times needs three or more inputs (a chain)")
    if chain and (args.figure or args.contour_pairs):
        raise UsageError(f"{'--figure' if args.figure else '--contour-pairs'} is for two inputs, not a chain "
                         "(pin points on the contours to pair them)")
    pins = _pins_by_segment(args, len(specs) - 1)
    shapes = [_read(spec, args, reporter) for spec in specs]
    _check_inputs(specs, shapes, args, reporter)
    src, dst = shapes[0], shapes[1]
    options = dict(method=args.method, closing=args.closing, size_correction=args.size_correction,
                   frame=args.frame, **_match_options(args))
    if chain:
        m = _call_reporting(reporter, shapemorph.sequence, shapes, key_times=args.key_times, timing=args.timing,
                            pins=pins, **options)
    else:
        m = _call_reporting(reporter, shapemorph.morph, src, dst, pins=pins.get(0),
                            contour_pairs=_contour_pairs_of(args, src, dst), **options)
    _save(m, args, reporter)
    if args.figure:
        _frame_figure(m, args.figure)
        reporter.info(f"wrote {args.figure}")
    if args.filmstrip:
        ts = np.linspace(0.0, 1.0, 7)
        lay = m.layout
        viz.filmstrip_figure(args.filmstrip, [lay.contours(f) for f in m.frames(ts)], ts, holes=list(lay.holes),
                             closed=m.closed)
        reporter.info(f"wrote {args.filmstrip}")
    reporter.info(f"wrote {args.output}")
    if args.report:
        if chain:
            reporter.warn("--report measures one morph of two shapes; not printed for a chain")
        else:
            print(format_report(m.report()), file=sys.stderr)
    return EXIT_OK


def _frame_figure(m: shapemorph.Morph, path: str) -> None:
    """The frame polygons of the morph's main contour pair (the paper's Figs. 5 and 6)."""
    k = m.main_pair
    lo, hi = m.layout.splits[k], m.layout.splits[k + 1]
    rows = m.frame_anchors
    mine = (rows >= lo) & (rows < hi)
    polygons = m.frame_polygons(np.linspace(0.0, 1.0, 5))[:, mine]
    order = np.argsort(rows[mine])
    viz.frame_figure(path, m.source[lo:hi], m.target[lo:hi], rows[mine][order] - lo, polygons[:, order],
                     closed=m.layout.closed[k])


class _BatchScreen:
    """The batch's progress line on standard error (a terminal, or ``SHAPEMORPH_PROGRESS`` set)."""

    def __init__(self, reporter: _Reporter) -> None:
        self.on = not reporter.quiet and (sys.stderr.isatty() or bool(os.environ.get("SHAPEMORPH_PROGRESS")))
        self._line, self._shown_at = "", 0.0

    def show(self, tally) -> None:
        from shapemorph.batch import format_progress

        if self.on and (time.monotonic() - self._shown_at > 0.2 or tally.finished == tally.total):
            self._line = format_progress(tally)
            self._shown_at = time.monotonic()
            print(f"\r{self._line}\033[K", end="", file=sys.stderr, flush=True)

    def say(self, message: str) -> None:
        """A line above the progress line."""
        print(f"\r\033[K{message}" if self._line else message, file=sys.stderr)
        if self._line:
            print(self._line, end="", file=sys.stderr, flush=True)

    def end(self) -> None:
        if self._line:
            print(file=sys.stderr)
            self._line = ""


def _cmd_batch(args, reporter: _Reporter) -> int:
    from shapemorph import batch

    screen = _BatchScreen(reporter)
    counts = {"done": 0, "failed": 0, "skipped": 0}
    start = time.monotonic()
    client = batch.connect(args.scheduler) if args.scheduler else None
    try:
        for r in batch.iter_run(args.manifest, args.output, workers=args.workers, client=client, force=args.force,
                                report=args.report, progress=screen.show):
            counts[r.status] += 1
            where = f"{args.manifest} line {r.line}" + (f" ({r.output})" if r.output else "")
            if r.status == "failed":
                screen.say(f"shapemorph: error: {where}: {r.error}")
            elif not reporter.quiet:
                for message in r.warnings:
                    screen.say(f"shapemorph: warning: {where}: {message}")
    except KeyboardInterrupt:
        screen.end()
        print(f"shapemorph batch: interrupted after {counts['done']} done, {counts['failed']} failed; "
              "a rerun does what is missing", file=sys.stderr)
        raise
    finally:
        screen.end()
        if client is not None:
            client.close()
    report = args.report or os.path.join(args.output, batch.REPORT_NAME)
    print(f"shapemorph batch: {counts['done']} done, {counts['failed']} failed, {counts['skipped']} skipped "
          f"in {time.monotonic() - start:.1f} s; report: {report}", file=sys.stderr)
    return EXIT_FAILURE if counts["failed"] else EXIT_OK


def _cmd_demo(args, reporter: _Reporter) -> int:
    m = shapemorph.morph(shapemorph.example_shape("person_arms_down"), shapemorph.example_shape("person_arms_up"))
    args.to_fmt = getattr(args, "to_fmt", None)
    _save(m, args, reporter, default_still=9 if args.frames is None and args.duration is None
          and shapemorph.io.save_format(args.output, args.to_fmt) in ("json", "svg") and not args.animate else None)
    print(f"wrote {Path(args.output).resolve()}")
    return EXIT_OK


def _cmd_align(args, reporter: _Reporter) -> int:
    specs = [args.src, args.dst]
    shapes = [_read(spec, args, reporter) for spec in specs]
    _check_inputs(specs, shapes, args, reporter)
    m = _call_reporting(reporter, shapemorph.morph, shapes[0], shapes[1], pins=_pins_by_segment(args, 1).get(0),
                        contour_pairs=_contour_pairs_of(args, shapes[0], shapes[1]), **_match_options(args))
    options = shapemorph.io.RenderOptions(size=args.size, fill=args.fill, stroke=args.stroke,
                                          stroke_width=args.stroke_width, background=args.background)
    write_aligned(args.output, m, options)
    reporter.info(f"wrote {args.output}")
    return EXIT_OK


def _cmd_studio(args, reporter: _Reporter) -> int:
    from shapemorph.studio import Studio

    shapes = [_read(spec, args, reporter) for spec in (args.src, args.dst)]
    pins = _pins_by_segment(args, 1).get(0) or []
    out_dir = Path(args.out_dir)
    if not out_dir.is_dir():
        raise _Failure(f"{out_dir}: the folder does not exist")
    studio = _call_reporting(reporter, Studio, shapes[0], shapes[1], pins=pins, out_dir=out_dir, port=args.port,
                             read_options=dict(fmt=args.fmt, element=args.element, tolerance=args.tolerance,
                                               threshold=args.threshold, invert=args.invert, min_area=args.min_area,
                                               glyph=args.glyph, max_vertices=args.max_vertices))
    print(f"shapemorph studio: {studio.url}  (Ctrl-C stops it)", flush=True)
    if not args.no_browser:
        import webbrowser

        webbrowser.open(studio.url)
    try:
        studio.serve_forever()
    except KeyboardInterrupt:
        pass
    finally:
        studio.close()
    return EXIT_OK


_COMMANDS = {"features": _cmd_features, "match": _cmd_match, "morph": _cmd_morph, "batch": _cmd_batch,
             "align": _cmd_align,
             "studio": _cmd_studio, "demo": _cmd_demo}


def main(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    reporter = _Reporter(getattr(args, "quiet", False))
    try:
        with signals_as_interrupts():
            _check_outputs_early(args)
            return _COMMANDS[args.command](args, reporter)
    except UsageError as exc:
        _SUBPARSERS.get(args.command, parser).print_usage(sys.stderr)
        print(f"shapemorph {args.command}: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except (ShapemorphError, _Failure) as exc:
        print(f"shapemorph: error: {_one_line(exc)}", file=sys.stderr)
        return EXIT_FAILURE
    except OSError as exc:
        where = f"{exc.filename}: " if getattr(exc, "filename", None) else ""
        print(f"shapemorph: error: {where}{exc.strerror or _one_line(exc)}", file=sys.stderr)
        return EXIT_FAILURE
    except Terminated:
        print("shapemorph: terminated", file=sys.stderr)
        return EXIT_TERMINATED
    except KeyboardInterrupt:
        print("shapemorph: interrupted", file=sys.stderr)
        return 130
    except (ValueError, MemoryError, RecursionError) as exc:
        print(f"shapemorph: error: {_one_line(exc) or type(exc).__name__}", file=sys.stderr)
        return EXIT_FAILURE
    except Exception as exc:  # last resort: never a traceback from the CLI
        stopped = interruption_in_c_call(exc)
        if stopped is not None:
            print(f"shapemorph: {stopped}", file=sys.stderr)
            return EXIT_TERMINATED if stopped == "terminated" else 130
        if os.environ.get("SHAPEMORPH_DEBUG"):
            raise
        print(f"shapemorph: internal error: {type(exc).__name__}: {_one_line(exc)} "
              "(set SHAPEMORPH_DEBUG=1 for details)", file=sys.stderr)
        return EXIT_FAILURE


def _one_line(exc: BaseException) -> str:
    return " ".join(str(exc).split())


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
