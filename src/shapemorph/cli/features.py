"""``shapemorph features``: the feature points of one shape, as JSON (and a figure)."""

from __future__ import annotations

import argparse
from pathlib import Path

import shapemorph
from shapemorph import viz
from shapemorph.cli import options as opt
from shapemorph.cli.session import EXIT_OK, Reporter, check_figure, emit_json, one_contour, read_shape

__all__ = ["DESCRIPTION", "HELP", "NAME", "add_options", "run"]

NAME = "features"
HELP = "detect the feature points of one shape"
DESCRIPTION = """\
Detect high-curvature feature points (IPAN99) and print them as JSON.
"""


def add_options(p: argparse.ArgumentParser) -> None:
    """The options of the command."""
    p.add_argument("src", metavar="SRC",
                   help=f"shape file (JSON, CSV, NPY, SVG, image, or FONT:GLYPH), {opt.bundled_shapes_help()}")
    p.add_argument("-o", "--output", metavar="OUT.json", help="write the JSON here instead of standard output")
    p.add_argument("--figure", metavar="OUT.png", help="also draw the shape with numbered feature points (PNG/SVG/PDF)")
    opt.input_options(p)
    opt.detection_options(p)
    opt.common_options(p)


def run(args: argparse.Namespace, reporter: Reporter) -> int:
    """Detect the feature points of one shape and write them as JSON."""
    check_figure(args.figure)
    contour = one_contour(read_shape(args.src, args, reporter), reporter)
    det = shapemorph.DetectionParams(alpha_max_deg=args.alpha_max, d_min_rel=args.dmin,
                                     d_max_ratio=args.dmax_ratio, smooth=args.smooth)
    idx = shapemorph.detect_features(contour, det)
    doc = {
        "features": contour.input_index[idx].tolist(),
        "points": contour.points[idx].tolist(),
        "closed": contour.closed,
        "n_vertices": contour.n_vertices,
    }
    emit_json(args.output, doc, reporter)
    if args.figure:
        viz.features_figure(args.figure, contour.points, idx, closed=contour.closed, title=Path(args.src).name)
        reporter.wrote(args.figure)
    return EXIT_OK
