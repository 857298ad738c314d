"""What every command shares: reading inputs with the limits of the options, pins, warnings and errors as one line.

A command reports through a :class:`Reporter`, fails with :class:`Failure`
(exit code 1) or :class:`UsageError` (exit code 2) and calls the library
through :func:`call_reporting`, which turns its warnings into one-line notes.
"""

from __future__ import annotations

import json
import os
import sys
import time
import warnings
from pathlib import Path

import shapemorph
import shapemorph.io
from shapemorph.cli.options import DEFAULT_MAX_VERTICES, LIMIT_DEFAULTS, LIMIT_FLAGS
from shapemorph.errors import InputLimitError, VertexLimitError
from shapemorph.geometry import crosses_itself

__all__ = ["EXIT_FAILURE", "EXIT_OK", "EXIT_USAGE", "Failure", "Reporter", "UsageError", "call_reporting",
           "check_figure", "check_outputs_early", "emit_json", "match_options", "one_contour", "one_line",
           "pins_by_segment", "read_shape", "report_warnings", "shown_path", "warn_crossing"]

EXIT_OK, EXIT_FAILURE, EXIT_USAGE = 0, 1, 2
# Outlines longer than this are not checked for crossing themselves (the check is O(n^2) at worst).
_CROSSING_CHECK_MAX = 20_000


class UsageError(Exception):
    """Bad combination of options (exit code 2)."""


class Reporter:
    """Progress, warnings and notes on standard error (none with ``--quiet``)."""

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

    def wrote(self, path: str, folder: bool = False) -> None:
        """``wrote PATH``: what a command wrote, named as :func:`shown_path` names it."""
        self.info(f"wrote {shown_path(path, folder)}")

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


class Failure(Exception):
    """A failure the CLI reports with exit code 1."""


def read_shape(spec: str, args, reporter: Reporter) -> shapemorph.Shape:
    """The shape in ``spec`` (a file, ``FONT:GLYPH`` or a system font), its warnings reported."""
    limit = getattr(args, "max_vertices", DEFAULT_MAX_VERTICES)
    limits = {"max_bytes": getattr(args, "max_input_mb", LIMIT_DEFAULTS["max_bytes"] // 2**20) * 2**20,
              "max_pixels": getattr(args, "max_pixels", LIMIT_DEFAULTS["max_pixels"]),
              "max_elements": getattr(args, "max_elements", LIMIT_DEFAULTS["max_elements"])}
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
            raise Failure(f"{exc.source}: {exc.what}, more than --max-vertices {limit}; raise the limit to try") from None
        except InputLimitError as exc:
            flag = LIMIT_FLAGS.get(exc.option, exc.option)
            value = limits[exc.option] // 2**20 if exc.option == "max_bytes" else exc.limit
            raise Failure(f"{exc.source}: {exc.what}, more than {flag} {value} allows; raise the limit to try") from None
    report_warnings(caught, reporter)
    if getattr(args, "open_curve", False) and shape.n_contours == 1 and shape.closed[0]:
        shape = shapemorph.as_shape(shape.contours[0], closed=False, name=shape.name)
    return shape


def report_warnings(caught, reporter: Reporter) -> None:  # noqa: ANN001 - recorded warnings
    """Each recorded warning once, as one line."""
    for message in dict.fromkeys(" ".join(str(w.message).split()) for w in caught):
        reporter.warn(message)


def one_contour(shape: shapemorph.Shape, reporter: Reporter) -> shapemorph.Contour:
    """The contour that stands for a shape in ``features`` and ``match`` (with a warning if others are left out)."""
    k = shape.main_contour()
    if shape.n_contours > 1:
        reporter.warn(f"{shape.name}: has {shape.n_contours} contours; using the outer contour of the largest part")
    return shape.contour(k)


def warn_crossing(shape: shapemorph.Shape, reporter: Reporter) -> None:
    """Warn about each contour that crosses itself: the morph may fold there."""
    if reporter.quiet or shape.n_vertices > _CROSSING_CHECK_MAX:
        return
    crossing = [k for k in range(shape.n_contours) if crosses_itself(shape.contours[k], shape.closed[k])]
    if crossing:
        which = ", ".join(map(str, crossing[:5])) + (" ..." if len(crossing) > 5 else "")
        what = "the outline crosses" if shape.n_contours == 1 else f"contour {which} crosses"
        reporter.warn(f"{shape.name}: {what} itself; the morph may fold")


def match_options(args) -> dict:  # noqa: ANN001 - the parsed arguments
    """The matching keywords of :func:`shapemorph.morph` the options give."""
    return {"weights": args.weights, "matcher": args.matcher, "alpha_max_deg": args.alpha_max,
            "d_min_rel": args.dmin, "d_max_ratio": args.dmax_ratio, "smooth": args.smooth,
            "rotation": args.rotation, "mirror": args.mirror, "tangent_warp": args.tangent_warp}


def _read_pins_file(path: str) -> list[tuple[int, object]]:
    """``(segment, pin)`` from a JSON file: a morph's or match's output (its ``"pins"``) or a list of point pairs."""
    try:
        with open(path, encoding="utf-8") as fh:
            doc = json.load(fh)
    except OSError as exc:
        raise Failure(f"{path}: cannot be read ({exc.strerror or exc})") from None
    except (ValueError, UnicodeDecodeError) as exc:
        raise Failure(f"{path}: is not JSON ({one_line(exc)})") from None
    items = doc.get("pins") if isinstance(doc, dict) else doc
    if not isinstance(items, list):
        raise Failure(f"{path}: holds no list of pins (expected a list, or an object with \"pins\")")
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
            raise Failure(f"{path}: pin {n} is not a pair of points (\"source\" and \"target\", "
                          "or [[x0, y0], [x1, y1]])") from None
    return out


def pins_by_segment(args, n_segments: int) -> dict[int, list]:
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


def call_reporting(reporter: Reporter, fn, *args, **kwargs):
    """``fn(*args, **kwargs)`` with its warnings reported as one-line warnings."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", shapemorph.ShapemorphWarning)
        out = fn(*args, **kwargs)
    report_warnings(caught, reporter)
    return out


def emit_json(path: str | None, doc: dict, reporter: Reporter) -> None:
    """Write ``doc`` to ``path`` atomically, or as one line on standard output without a path."""
    if path:
        shapemorph.io.write_json(path, doc)
        reporter.wrote(path)
    else:
        json.dump(doc, sys.stdout, separators=(",", ":"))
        sys.stdout.write("\n")


def check_outputs_early(args) -> None:
    """Refuse unusable output paths before any work, so that a long morph does not fail at its end."""
    output = getattr(args, "output", None)
    if args.command == "batch":  # a folder, checked (and made) by the batch itself
        return
    if args.command in ("morph", "demo"):
        shapemorph.io.check_output(output, getattr(args, "to_fmt", None))
    elif args.command == "align":
        shapemorph.io.check_aligned_output(output)
    elif output:
        shapemorph.io.check_output_path(output)
    for figure in (getattr(args, "figure", None), getattr(args, "filmstrip", None)):
        check_figure(figure)
        if figure:
            shapemorph.io.check_output_path(figure)


def check_figure(figure: str | None) -> None:
    """Refuse a figure path whose extension matplotlib is not asked to write, or a figure without matplotlib.

    Checked before any work, so that a missing extra does not leave the
    command's other outputs written and the figure not.
    """
    if figure:
        if Path(figure).suffix.lower() not in (".pdf", ".png", ".svg"):
            raise Failure(f"{figure}: unsupported figure format {Path(figure).suffix or '(no extension)'!r}; "
                          "use one of .pdf, .png, .svg")
        from shapemorph.viz.canvas import import_matplotlib

        import_matplotlib()


def shown_path(path: str, folder: bool = False) -> str:
    """``path`` as the commands name what they wrote: relative to the current folder when it is inside it,
    else absolute; a ``folder`` (PNG frames, or a path given with a trailing separator) ends in the separator.

    So that ``demo`` (which picks its output's name) and ``morph`` (which is given one) say it alike.
    """
    text = os.fspath(path)
    full = os.path.abspath(text)
    try:
        rel = os.path.relpath(full)
    except ValueError:  # another drive (Windows)
        rel = os.pardir
    shown = full if rel == os.pardir or rel.startswith(os.pardir + os.sep) else rel
    if (folder or text.endswith(("/", os.sep))) and not shown.endswith(os.sep):
        shown += os.sep
    return shown


def one_line(exc: BaseException) -> str:
    """The message of ``exc`` on one line."""
    return " ".join(str(exc).split())
