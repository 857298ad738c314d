"""``shapemorph morph``: one morph (or a chain) written in any output format, with its figures.

Also what ``align`` and ``demo`` share with it: the input checks and the saving.
"""

from __future__ import annotations

import argparse
import sys
import warnings

import numpy as np

import shapemorph
import shapemorph.io
from shapemorph import viz
from shapemorph.cli import arguments as arg
from shapemorph.cli import options as opt
from shapemorph.cli.session import (EXIT_OK, Failure, Reporter, UsageError, call_reporting, check_figure,
                                    match_options, pins_by_segment, read_shape, report_warnings, warn_crossing)
from shapemorph.measures import format_report
from shapemorph.morph import REPORT_FRAMES

__all__ = ["DESCRIPTION", "HELP", "MAX_BUFFERED_PIXELS", "NAME", "add_options", "check_contour_counts", "check_inputs",
           "contour_pairs_of", "render_settings", "run", "save", "warn_unused_contour_pairs"]


NAME = "morph"
HELP = "morph one shape into another (or through several) and write the frames"
DESCRIPTION = """\
Morph SRC into DST, or through a chain of keys SRC -> DST -> NEXT ... with one vertex set. The
output format follows the extension of -o: .json (frames as data), .svg (filmstrip; --animate for
SMIL), .gif, .apng/.png, .mp4, .html (player), .lottie.json (Lottie animation), .lottie (the same,
zipped as dotLottie), or a folder ending in / for PNG frames.
"""


def add_options(p: argparse.ArgumentParser) -> None:
    """The options of the command."""
    opt.two_inputs(p)
    p.add_argument("more", metavar="NEXT", nargs="*", default=[], help="further key shapes: the morph runs SRC -> DST -> NEXT ...")
    p.add_argument("-o", "--output", metavar="OUT", required=True, help="output file (format from the extension)")
    p.add_argument("--frames", type=arg.positive_int, default=None, metavar="N",
                   help="number of frames, both ends included (default: 11 for JSON/SVG filmstrips, else 50; "
                        "at most --max-frames)")
    p.add_argument("--method", choices=shapemorph.METHODS, default=shapemorph.DEFAULT_METHOD,
                   help="interpolation: 'straight' (default: every vertex straight to its counterpart in a frame that "
                        "turns and grows with the shape, untangled by the hierarchical frames where it would fold), "
                        "'hierarchical' (Yang & Feng 2009's two levels: keeps swinging limbs rigid), "
                        "'intrinsic' (Sederberg 1993) or 'linear'")
    p.add_argument("--frame", choices=["intrinsic", "rigid"], default="intrinsic",
                   help="hierarchical frame polygons: 'intrinsic' (edge lengths and angles blended, a steady turn; "
                        "default) or 'rigid' (the paper's as-rigid-as-possible triangles)")
    p.add_argument("--report", action="store_true",
                   help="also print the in-between measures (spin, turning overshoot, self-crossing frames, "
                        f"folded triangles, jerk) to standard error, measured on {REPORT_FRAMES} evenly spaced "
                        "frames of the morph's own, whatever --frames, --duration or --easing write")
    p.add_argument("--closing", choices=["similarity", "paper"], default="similarity",
                   help="how features are fitted onto the frame: 'similarity' (continuous in t) or the paper's length tweak")
    p.add_argument("--size-correction", type=arg.number(0.0, 10.0), default=0.25, metavar="REL",
                   help="hierarchical method, closed shapes: scale each in-between frame about its centroid by at most "
                        "this fraction of its size so that its linear size changes linearly from source to target "
                        "(default: 0.25; 0 leaves the frames as the interpolation makes them)")
    p.add_argument("--figure", metavar="OUT.png", help="also draw the frame polygons (the paper's Figs. 5 and 6)")
    p.add_argument("--filmstrip", metavar="OUT.png",
                   help="also draw a filmstrip figure of 7 frames, tinted from source to target (PNG/SVG/PDF)")
    opt.pair_options(p)
    g = p.add_argument_group("chains (three or more inputs)")
    g.add_argument("--key-times", type=arg.key_times, metavar="T0,T1,...",
                   help="when each key is reached, rising from 0 to 1, one per input (default: evenly spaced)")
    g.add_argument("--timing", choices=["smooth", "hold"], default="smooth",
                   help="'smooth': the motion runs through the inner keys with continuous velocity (default); "
                        "'hold': it stops at every key")
    opt.input_options(p)
    opt.matching_options(p)
    opt.pin_options(p, chain=True)
    opt.render_options(p)
    opt.common_options(p)


MAX_BUFFERED_PIXELS = 2**28  # pixels of the frames a GIF or APNG is assembled from in memory (~10 bytes each)


def render_settings(args: argparse.Namespace) -> shapemorph.io.RenderOptions:
    """The render options the rendering options give."""
    return shapemorph.io.RenderOptions(size=args.size, fps=args.fps, fill=args.fill, stroke=args.stroke,
                                       stroke_width=args.stroke_width, background=args.background)


def save(m: shapemorph.Morph, args: argparse.Namespace, reporter: Reporter, default_still: int | None = None) -> None:
    """Write ``m`` to ``args.output`` with the frame count, timing and pictures of the options."""
    if args.duration is not None and args.frames is not None:
        raise UsageError("give either --frames or --duration, not both")
    frames = args.frames if args.frames is not None or default_still is None else default_still
    if args.duration is not None:
        frames = max(2, int(round(args.duration * args.fps)))
    limit = getattr(args, "max_frames", opt.MAX_FRAMES)
    if frames is not None and frames > limit:
        raise UsageError(f"{frames} frames is more than --max-frames {limit}; "
                         "use fewer --frames, a shorter --duration or a lower --fps, or raise --max-frames")
    kind = shapemorph.io.save_format(args.output, args.to_fmt)
    n = frames if frames is not None else 50
    if kind in ("gif", "apng") and n * args.size[0] * args.size[1] > MAX_BUFFERED_PIXELS:
        raise UsageError(f"{n} frames of {args.size[0]}x{args.size[1]} pixels is more than the "
                         f"{MAX_BUFFERED_PIXELS} pixels a GIF or APNG is built from in memory; "
                         "lower --size or --frames")
    with warnings.catch_warnings(record=True) as caught:  # as one-line warnings, not Python's two
        warnings.simplefilter("always")
        m.save(args.output, frames=frames, fmt=args.to_fmt, animate=args.animate, easing=args.easing,
               loop=args.loop, options=render_settings(args), max_frames=limit, progress=reporter.progress)
    report_warnings(caught, reporter)


def check_inputs(specs: list[str], shapes: list[shapemorph.Shape], args, reporter: Reporter) -> None:
    """The checks every morph's inputs pass (``morph`` and ``align``): contour count, crossings, open or closed."""
    check_contour_counts(specs, shapes, args)
    for shape in shapes:
        warn_crossing(shape, reporter)
    for (a, sa), (b, sb) in zip(zip(specs, shapes), zip(specs[1:], shapes[1:])):
        if sa.n_contours == 1 and sb.n_contours == 1 and sa.closed[0] != sb.closed[0]:
            raise Failure(f"{a} and {b}: one is an open curve and the other closed; both must be the same kind")
    warn_unused_contour_pairs(args, shapes[0], shapes[1], reporter)


def check_contour_counts(specs: list[str], shapes: list[shapemorph.Shape], args) -> None:
    """Refuse inputs of more contours than ``--max-contours`` (pairing them costs the square of the count)."""
    for spec, shape in zip(specs, shapes):
        if shape.n_contours > args.max_contours:
            raise Failure(f"{spec}: has {shape.n_contours} contours, more than --max-contours "
                          f"{args.max_contours}; raise the limit to try")


def warn_unused_contour_pairs(args, src: shapemorph.Shape, dst: shapemorph.Shape, reporter: Reporter) -> None:
    """Say that ``--contour-pairs`` is ignored on inputs of one contour each."""
    if args.contour_pairs and contour_pairs_of(args, src, dst) is None:
        reporter.warn("--contour-pairs ignored: it needs inputs of several contours")


def contour_pairs_of(args: argparse.Namespace, src: shapemorph.Shape, dst: shapemorph.Shape) -> list | None:
    """``--contour-pairs`` where the inputs have several contours, else None."""
    return args.contour_pairs if max(src.n_contours, dst.n_contours) > 1 else None


def run(args: argparse.Namespace, reporter: Reporter) -> int:
    """Morph two shapes, or a chain of them, and write the frames (and figures)."""
    check_figure(args.figure)
    check_figure(args.filmstrip)
    specs = [args.src, args.dst, *args.more]
    chain = len(specs) > 2
    if not chain and args.key_times is not None:
        raise UsageError("--key-times needs three or more inputs (a chain)")
    if chain and (args.figure or args.contour_pairs):
        raise UsageError(f"{'--figure' if args.figure else '--contour-pairs'} is for two inputs, not a chain "
                         "(pin points on the contours to pair them)")
    pins = pins_by_segment(args, len(specs) - 1)
    shapes = [read_shape(spec, args, reporter) for spec in specs]
    check_inputs(specs, shapes, args, reporter)
    src, dst = shapes[0], shapes[1]
    options = dict(method=args.method, closing=args.closing, size_correction=args.size_correction,
                   frame=args.frame, **match_options(args))
    if chain:
        try:
            m = call_reporting(reporter, shapemorph.sequence, shapes, key_times=args.key_times, timing=args.timing,
                               pins=pins, **options)
        except ValueError as exc:  # the library names its keyword; here it is the option
            if str(exc).startswith("key_times"):
                raise Failure("--key-times" + str(exc)[len("key_times"):]) from None
            raise
    else:
        m = call_reporting(reporter, shapemorph.morph, src, dst, pins=pins.get(0),
                           contour_pairs=contour_pairs_of(args, src, dst), **options)
    save(m, args, reporter)
    if args.figure:
        viz.morph_frame_figure(args.figure, m)
        reporter.wrote(args.figure)
    if args.filmstrip:
        ts = np.linspace(0.0, 1.0, 7)
        lay = m.layout
        viz.filmstrip_figure(args.filmstrip, [lay.contours(f) for f in m.frames(ts)], ts, holes=list(lay.holes),
                             closed=m.closed)
        reporter.wrote(args.filmstrip)
    reporter.wrote(args.output, folder=shapemorph.io.save_format(args.output, args.to_fmt) == "frames")
    if args.report:
        if chain:
            reporter.warn("--report measures one morph of two shapes; not printed for a chain")
        else:
            r = m.report()
            sampling = f"the morph measured on {len(r.ts)} evenly spaced frames of its own, not the frames written"
            print(format_report(r, sampling=sampling), file=sys.stderr)
    return EXIT_OK
