"""Command-line front end: ``shapemorph features | match | morph | demo``.

Uses only the public library API.  Library errors become one line on
stderr and exit code 1; usage errors exit with 2 (argparse); success is 0.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import numpy as np

__all__ = ["main"]

EXIT_OK, EXIT_FAILURE, EXIT_USAGE = 0, 1, 2
DEFAULT_MAX_VERTICES = 200_000
# Contours per input when every contour is morphed: pairing them costs time growing with
# the square of the count (about 6 s for 400 small contours, 23 s for 1,000; 0.2 GB).
DEFAULT_MAX_CONTOURS = 500
# Outlines longer than this are not checked for crossing themselves (the check is O(n^2) at worst).
_CROSSING_CHECK_MAX = 20_000
MAX_FRAMES = 10_000
# Frames x vertices held at once (float64: 16 bytes each), and pixels of the frames a GIF
# or APNG is assembled from in memory (about 10 bytes each).
_MAX_FRAME_VERTICES = 50_000_000
_MAX_BUFFERED_PIXELS = 2**28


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


def _input_options(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("input")
    g.add_argument("--from", dest="fmt", choices=["json", "csv", "npy", "svg", "image", "font"],
                   help="input format (default: from the file extension)")
    g.add_argument("--element", metavar="ID", help="SVG: use the element with this id (default: the largest filled shape)")
    g.add_argument("--tolerance", type=_number(1e-6, 0.1), metavar="REL",
                   help="SVG/font: curve flattening tolerance as a fraction of the shape's diagonal")
    g.add_argument("--threshold", type=_open_unit, metavar="LEVEL",
                   help="images: grey level in (0, 1) separating shape from background (default: Otsu)")
    g.add_argument("--invert", action="store_true", help="images: the shape is light on a dark background")
    g.add_argument("--min-area", type=_number(0.0), metavar="PX", help="images: drop specks smaller than this many pixels")
    g.add_argument("--glyph", help="fonts: the glyph (a character, U+XXXX or a glyph name) when not given as FONT:GLYPH")
    g.add_argument("--open", dest="open_curve", action="store_true",
                   help="treat point-list inputs as open curves (JSON inputs may say \"closed\": false)")
    g.add_argument("--max-vertices", type=_positive_int, default=DEFAULT_MAX_VERTICES, metavar="N",
                   help=f"refuse inputs with more vertices than this, and SVG files with a path of more points, "
                        f"before they are parsed (default: {DEFAULT_MAX_VERTICES})")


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


def _render_options(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("rendering (GIF, APNG, MP4, PNG frames, HTML, SVG)")
    g.add_argument("--size", type=_size, default=(512, 512), metavar="WxH", help="frame size in pixels (default: 512x512)")
    g.add_argument("--fps", type=_number(0.0, 240.0, strict_low=True), default=25.0, help="frames per second (default: 25)")
    g.add_argument("--duration", type=_number(0.0, 3600.0, strict_low=True), metavar="SECONDS",
                   help="length of the animation; sets the frame count from --fps (instead of --frames)")
    g.add_argument("--fill", default="#1f77b4", help="fill colour (CSS name or #rrggbb; default #1f77b4)")
    g.add_argument("--stroke", default=None, help="outline colour (default: none)")
    g.add_argument("--stroke-width", type=_number(0.0), default=0.0, metavar="PX", help="outline width in pixels")
    g.add_argument("--background", default="white", help="background colour, or 'transparent' where the format allows")
    g.add_argument("--easing", choices=["linear", "ease-in-out"], default="linear", help="timing of the animation")
    g.add_argument("--loop", choices=["forward", "pingpong"], default="forward", help="play once forward, or forward and back")
    g.add_argument("--animate", action="store_true", help="SVG output: an animated SVG (SMIL) instead of a filmstrip")
    g.add_argument("--to", dest="to_fmt", choices=["json", "svg", "gif", "apng", "png", "mp4", "html", "frames"],
                   help="output format (default: from the extension of -o)")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser (exposed for documentation and tests)."""
    parser = argparse.ArgumentParser(
        prog="shapemorph",
        description="Morph one 2D shape into another: automatic feature matching and hierarchical interpolation.",
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {_version()}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True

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
    _common(p)

    p = sub.add_parser("morph", help="morph one shape into another and write the frames",
                       description="Morph SRC into DST. The output format follows the extension of -o: "
                                   ".json (frames as data), .svg (filmstrip; --animate for SMIL), .gif, .apng/.png, "
                                   ".mp4, .html (player), or a folder ending in / for PNG frames.")
    p.add_argument("src", metavar="SRC", help="source shape file")
    p.add_argument("dst", metavar="DST", help="target shape file")
    p.add_argument("-o", "--output", metavar="OUT", required=True, help="output file (format from the extension)")
    p.add_argument("--frames", type=_positive_int, default=None, metavar="N",
                   help="number of frames, both ends included (default: 11 for JSON/SVG filmstrips, else 50)")
    p.add_argument("--method", choices=["hierarchical", "intrinsic", "linear"], default="hierarchical",
                   help="interpolation (default: hierarchical, Yang & Feng 2009)")
    p.add_argument("--closing", choices=["similarity", "paper"], default="similarity",
                   help="how features are fitted onto the frame: 'similarity' (continuous in t) or the paper's length tweak")
    p.add_argument("--size-correction", type=_number(0.0, 10.0), default=0.25, metavar="REL",
                   help="hierarchical method, closed shapes: scale each in-between frame about its centroid by at most "
                        "this fraction of its size so that its linear size changes linearly from source to target "
                        "(default: 0.25; 0 leaves the frames as the interpolation makes them)")
    p.add_argument("--figure", metavar="OUT.png", help="also draw the frame polygons (the paper's Figs. 5 and 6)")
    p.add_argument("--filmstrip", metavar="OUT.png",
                   help="also draw a filmstrip figure of 7 frames, tinted from source to target (PNG/SVG/PDF)")
    p.add_argument("--contour-pairs", type=_contour_pairs, metavar="I:J,...",
                   help="shapes of several contours: source contour I becomes target contour J "
                        "(indices in file order, -1: vanishes or appears); other contours are paired automatically")
    p.add_argument("--max-contours", type=_positive_int, default=DEFAULT_MAX_CONTOURS, metavar="N",
                   help=f"refuse to morph every contour of inputs with more contours than this "
                        f"(default: {DEFAULT_MAX_CONTOURS})")
    _input_options(p)
    _matching_options(p)
    _render_options(p)
    _common(p)

    p = sub.add_parser("demo", help="morph the bundled example shapes and write a filmstrip",
                       description="Morph the bundled figure with its arms down into the same figure with its arms raised, "
                                   "and write the result (an SVG filmstrip by default).")
    p.add_argument("-o", "--output", metavar="OUT", default="shapemorph-demo.svg",
                   help="output file (default: shapemorph-demo.svg in the current folder)")
    p.add_argument("--frames", type=_positive_int, default=None, metavar="N", help="number of frames")
    _render_options(p)
    _common(p)
    return parser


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
def _read(spec: str, args, reporter: _Reporter):
    return _main_contour(_read_data(spec, args, reporter), spec, args, reporter)


def _read_data(spec: str, args, reporter: _Reporter):
    from shapemorph.errors import VertexLimitError
    from shapemorph.io.readers import read_shape

    limit = getattr(args, "max_vertices", DEFAULT_MAX_VERTICES)
    try:
        shape = read_shape(
            spec,
            fmt=getattr(args, "fmt", None),
            element=getattr(args, "element", None),
            tolerance=getattr(args, "tolerance", None),
            threshold=getattr(args, "threshold", None),
            invert=getattr(args, "invert", False),
            min_area=getattr(args, "min_area", None),
            glyph=getattr(args, "glyph", None),
            max_vertices=limit,
        )
    except VertexLimitError as exc:
        what = f"a path in it has at least {exc.count} points" if exc.in_path_data else f"has {exc.count} vertices"
        raise _Failure(f"{spec}: {what}, more than --max-vertices {limit}; raise the limit to try") from None
    for w in shape.warnings:
        reporter.warn(w)
    return shape


def _main_contour(shape, spec: str, args, reporter: _Reporter):
    from shapemorph.geometry.contour import as_contour
    from shapemorph.io.readers import main_contour

    points, closed, warnings = main_contour(shape)
    for w in warnings:
        reporter.warn(w)
    if getattr(args, "open_curve", False):
        closed = False
    contour = as_contour(points, closed=closed, name=spec)
    if not reporter.quiet and contour.n_vertices <= _CROSSING_CHECK_MAX:
        from shapemorph.geometry.intersect import crosses_itself

        if crosses_itself(contour.points, contour.closed):
            reporter.warn(f"{spec}: the outline crosses itself; the morph may fold")
    return contour


def _warn_crossing_contours(shape, spec: str, reporter: _Reporter) -> None:
    """Warn about each contour of a several-contour input that crosses itself."""
    if reporter.quiet or sum(len(c) for c in shape.contours) > _CROSSING_CHECK_MAX:
        return
    from shapemorph.errors import InvalidShapeError
    from shapemorph.geometry.contour import as_contour
    from shapemorph.geometry.intersect import crosses_itself

    crossing = []
    for k, points in enumerate(shape.contours):
        try:
            contour = as_contour(points, closed=True, name=f"{spec} contour {k}")
        except InvalidShapeError:
            continue  # refused with its own message by the morph
        if crosses_itself(contour.points, True):
            crossing.append(k)
    if crossing:
        which = ", ".join(map(str, crossing[:5])) + (" ..." if len(crossing) > 5 else "")
        reporter.warn(f"{spec}: contour {which} crosses itself; the morph may fold")


def _detection_params(args):
    from shapemorph.params import DetectionParams

    return DetectionParams(
        alpha_max_deg=args.alpha_max, d_min_rel=args.dmin, d_max_ratio=args.dmax_ratio, smooth=args.smooth
    )


def _match_params(args):
    from shapemorph.params import MatchParams

    return MatchParams(weights=args.weights, matcher=args.matcher, detection=_detection_params(args))


def _cmd_features(args, reporter: _Reporter) -> int:
    from shapemorph.features.detect import detect_features

    contour = _read(args.src, args, reporter)
    idx = detect_features(contour, _detection_params(args))
    doc = {
        "features": contour.input_index[idx].tolist(),
        "points": contour.points[idx].tolist(),
        "closed": contour.closed,
        "n_vertices": contour.n_vertices,
    }
    _emit_json(args.output, doc)
    if args.figure:
        from shapemorph.viz.figures import features_figure

        features_figure(args.figure, contour.points, idx, closed=contour.closed, title=Path(args.src).name)
    return EXIT_OK


def _emit_json(path: str | None, doc: dict) -> None:
    from shapemorph.io.json_writer import write_json

    if path:
        write_json(path, doc)
    else:
        json.dump(doc, sys.stdout, separators=(",", ":"))
        sys.stdout.write("\n")


def _cmd_match(args, reporter: _Reporter) -> int:
    from shapemorph.correspond.match import match_features
    from shapemorph.io.json_writer import match_document

    src = _read(args.src, args, reporter)
    dst = _read(args.dst, args, reporter)
    _check_same_kind(src, dst, args)
    if args.output:
        _check_output(args.output, "json")
    corr = match_features(src, dst, params=_match_params(args))
    _emit_json(args.output, match_document(corr))
    if args.figure:
        from shapemorph.viz.figures import match_figure

        match_figure(args.figure, src.points, dst.points, corr.source_features, corr.target_features,
                     corr.pairs, closed=src.closed)
    return EXIT_OK


def _check_same_kind(src, dst, args) -> None:
    if src.closed != dst.closed:
        raise _Failure(f"{args.src} and {args.dst}: one is an open curve and the other closed; both must be the same kind")


class _Failure(Exception):
    """A failure the CLI reports with exit code 1."""


def _output_format(path: str, to_fmt: str | None) -> str:
    if to_fmt:
        return to_fmt
    if path.endswith(("/", os.sep)) or os.path.isdir(path):
        return "frames"
    ext = Path(path).suffix.lower().lstrip(".")
    return ext


def _check_output(path: str, fmt: str) -> None:
    from shapemorph.io.atomic import check_output_path

    if fmt == "frames":
        parent = Path(path.rstrip("/\\") or ".").parent
        if not parent.is_dir():
            raise _Failure(f"{path}: the folder {parent} does not exist")
        return
    check_output_path(path)


def _frame_times(n: int, args):
    from shapemorph.io.render import frame_times

    return frame_times(n, getattr(args, "easing", "linear"), getattr(args, "loop", "forward"))


def _checked_output_format(args) -> str:
    fmt = _output_format(args.output, getattr(args, "to_fmt", None))
    known = {"json", "svg", "gif", "apng", "png", "mp4", "html", "frames"}
    if fmt not in known:
        raise _Failure(
            f"{args.output}: unknown output format {('.' + fmt) if fmt else '(no extension)'}; "
            "use .json, .svg, .gif, .apng, .png, .mp4, .html or a folder ending in /"
        )
    _check_output(args.output, fmt)
    return fmt


def _check_outputs_early(args) -> None:
    """Refuse unusable output paths before any work, so that a long morph does not fail at its end."""
    from shapemorph.io.atomic import check_output_path

    if args.command in ("morph", "demo"):
        _checked_output_format(args)
    elif getattr(args, "output", None):
        _check_output(args.output, "json")
    figure = getattr(args, "figure", None)
    if figure:
        if Path(figure).suffix.lower() not in (".pdf", ".png", ".svg"):
            raise _Failure(f"{figure}: unsupported figure format {Path(figure).suffix or '(no extension)'!r}; "
                           "use one of .pdf, .png, .svg")
        check_output_path(figure)


def _render_and_write(args, reporter, m, n_default_still: int = 11):
    fmt = _checked_output_format(args)
    still = fmt == "json" or (fmt == "svg" and not args.animate)
    if args.duration is not None and args.frames is not None:
        raise UsageError("give either --frames or --duration, not both")
    if args.duration is not None:
        n = max(2, int(round(args.duration * args.fps)))
    else:
        n = args.frames if args.frames is not None else (n_default_still if still else 50)
    if n > MAX_FRAMES:
        raise UsageError(f"{n} frames is more than the {MAX_FRAMES} shapemorph writes; "
                         "use fewer --frames, a shorter --duration or a lower --fps")
    per_frame = m.n_vertices if hasattr(m, "n_vertices") else sum(len(c) for c in m.frames(np.zeros(1))[0])
    if n * per_frame > _MAX_FRAME_VERTICES:
        raise _Failure(f"{args.output}: {n} frames of {per_frame} vertices is more than "
                       f"{_MAX_FRAME_VERTICES} vertices in all; use fewer --frames")
    if fmt in ("gif", "apng", "png") and n * args.size[0] * args.size[1] > _MAX_BUFFERED_PIXELS:
        raise UsageError(f"{n} frames of {args.size[0]}x{args.size[1]} pixels is more than the "
                         f"{_MAX_BUFFERED_PIXELS} pixels a GIF or APNG is built from in memory; "
                         "lower --size or --frames")
    if fmt == "json":
        ts = np.linspace(0.0, 1.0, n) if n > 1 else np.array([0.0])
    elif still:
        ts = np.linspace(0.0, 1.0, n) if n > 1 else np.array([0.0])
    else:
        ts = _frame_times(n, args)
    frames = m.frames(ts)
    multi = hasattr(m, "contour_pairs")  # a ShapeMorph: frames are lists of contours already
    contours, holes = (frames, list(m.holes)) if multi else ([[f] for f in frames], [False])
    if fmt == "json":
        from shapemorph.io.json_writer import morph_document, write_json

        if multi:
            write_json(args.output, _multi_document(ts, contours, m))
        else:
            write_json(args.output, morph_document(ts, contours, m.source_features,
                                                   m.target_features, m.pairs, method=m.method))
        return
    from shapemorph.io.render import RenderOptions
    from shapemorph.io.writers import write_frames

    options = RenderOptions(size=args.size, fps=args.fps, fill=args.fill, stroke=args.stroke,
                            stroke_width=args.stroke_width, background=args.background)
    import warnings

    with warnings.catch_warnings(record=True) as caught:  # as one-line warnings, not Python's two
        warnings.simplefilter("always")
        write_frames(args.output, contours, holes, ts,
                     fmt=None if fmt in ("svg", "gif", "apng", "png", "mp4", "html") and not args.to_fmt else fmt,
                     options=options, animate=args.animate, progress=reporter.progress)
    for message in dict.fromkeys(str(w.message) for w in caught):
        reporter.warn(message)


def _multi_document(ts, frames, m) -> dict:
    """The morph JSON of a shape of several contours: every contour, the hole flags and the pairs.

    ``source_features``, ``target_features`` and ``pairs`` are those of the
    main pair of outer contours (vertex indices of its own contours).
    """
    from shapemorph.io.json_writer import morph_document

    main = m.correspondences[m.main_pair] if m.main_pair >= 0 else None
    f1, f2 = main.input_features() if main is not None else ([], [])
    pairs = main.input_pairs() if main is not None else np.zeros((0, 2), int)
    doc = morph_document(ts, frames, f1, f2, pairs, holes=m.holes, method=m.method)
    doc["parents"] = list(m.parents)
    doc["contour_pairs"] = [list(p) for p in m.contour_pairs]
    return doc


def _several_contours(src_data, dst_data, args, reporter: _Reporter) -> bool:
    """Whether to morph every contour: either input has several, all closed, and --open is not given."""
    several = max(len(src_data.contours), len(dst_data.contours)) > 1
    usable = several and all(src_data.closed) and all(dst_data.closed) and not getattr(args, "open_curve", False)
    if getattr(args, "contour_pairs", None) and not usable:
        reporter.warn("--contour-pairs ignored: it needs inputs of closed contours, one of them with several")
    return usable


def _cmd_morph_shapes(args, reporter: _Reporter, src_data, dst_data) -> int:
    from shapemorph.morph import Morph
    from shapemorph.multimorph import morph_shapes

    _warn_crossing_contours(src_data, args.src, reporter)
    _warn_crossing_contours(dst_data, args.dst, reporter)

    m = morph_shapes(src_data, dst_data, method=args.method, closing=args.closing, params=_match_params(args),
                     contour_pairs=args.contour_pairs, size_correction=args.size_correction)
    _render_and_write(args, reporter, m)
    if args.figure and m.main_pair >= 0:
        from shapemorph.viz.figures import frame_figure

        main = Morph(m.correspondences[m.main_pair], method=args.method, closing=args.closing)
        frame_figure(args.figure, main.source, main.target, main.frame_anchors,
                     main.frame_polygons(np.linspace(0, 1, 5)), closed=True)
    if args.filmstrip:
        _filmstrip(args.filmstrip, m.frames(_FILMSTRIP_TS), list(m.holes))
    reporter.info(f"wrote {args.output}")
    return EXIT_OK


_FILMSTRIP_TS = np.linspace(0.0, 1.0, 7)


def _filmstrip(path: str, frames, holes, closed: bool = True) -> None:
    from shapemorph.viz.figures import filmstrip_figure

    filmstrip_figure(path, frames, _FILMSTRIP_TS, holes=holes, closed=closed)


def _cmd_morph(args, reporter: _Reporter) -> int:
    from shapemorph.morph import morph

    src_data = _read_data(args.src, args, reporter)
    dst_data = _read_data(args.dst, args, reporter)
    if _several_contours(src_data, dst_data, args, reporter):
        for spec, data in ((args.src, src_data), (args.dst, dst_data)):
            if len(data.contours) > args.max_contours:
                raise _Failure(f"{spec}: has {len(data.contours)} contours, more than --max-contours "
                               f"{args.max_contours}; raise the limit to try")
        return _cmd_morph_shapes(args, reporter, src_data, dst_data)
    src = _main_contour(src_data, args.src, args, reporter)
    dst = _main_contour(dst_data, args.dst, args, reporter)
    _check_same_kind(src, dst, args)
    m = morph(src, dst, method=args.method, closing=args.closing, params=_match_params(args),
              size_correction=args.size_correction)
    _render_and_write(args, reporter, m)
    if args.figure:
        from shapemorph.viz.figures import frame_figure

        frame_figure(args.figure, m.source, m.target, m.frame_anchors, m.frame_polygons(np.linspace(0, 1, 5)),
                     closed=m.closed)
    if args.filmstrip:
        _filmstrip(args.filmstrip, [[f] for f in m.frames(_FILMSTRIP_TS)], [False], closed=m.closed)
    reporter.info(f"wrote {args.output}")
    return EXIT_OK


def _cmd_demo(args, reporter: _Reporter) -> int:
    from shapemorph.examples import example_shape
    from shapemorph.morph import morph

    m = morph(example_shape("person_arms_down"), example_shape("person_arms_up"))
    args.to_fmt = getattr(args, "to_fmt", None)
    _render_and_write(args, reporter, m, n_default_still=9)
    print(f"wrote {Path(args.output).resolve()}")
    return EXIT_OK


_COMMANDS = {"features": _cmd_features, "match": _cmd_match, "morph": _cmd_morph, "demo": _cmd_demo}


def main(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit code."""
    from shapemorph.errors import MissingDependencyError, ShapemorphError

    parser = build_parser()
    args = parser.parse_args(argv)
    reporter = _Reporter(getattr(args, "quiet", False))
    try:
        _check_outputs_early(args)
        return _COMMANDS[args.command](args, reporter)
    except UsageError as exc:
        parser.print_usage(sys.stderr)
        print(f"shapemorph {args.command}: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except (ShapemorphError, _Failure, MissingDependencyError) as exc:
        print(f"shapemorph: error: {_one_line(exc)}", file=sys.stderr)
        return EXIT_FAILURE
    except OSError as exc:
        where = f"{exc.filename}: " if getattr(exc, "filename", None) else ""
        print(f"shapemorph: error: {where}{exc.strerror or exc}", file=sys.stderr)
        return EXIT_FAILURE
    except KeyboardInterrupt:
        print("shapemorph: interrupted", file=sys.stderr)
        return 130
    except (ValueError, MemoryError, RecursionError) as exc:
        print(f"shapemorph: error: {_one_line(exc) or type(exc).__name__}", file=sys.stderr)
        return EXIT_FAILURE
    except Exception as exc:  # last resort: never a traceback from the CLI
        if os.environ.get("SHAPEMORPH_DEBUG"):
            raise
        print(f"shapemorph: internal error: {type(exc).__name__}: {_one_line(exc)} "
              "(set SHAPEMORPH_DEBUG=1 for details)", file=sys.stderr)
        return EXIT_FAILURE


def _one_line(exc: BaseException) -> str:
    return " ".join(str(exc).split())


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
