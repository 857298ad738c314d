"""``shapemorph match``: the correspondence of two shapes, as JSON (and a figure)."""

from __future__ import annotations

import argparse

import shapemorph
import shapemorph.io
from shapemorph import viz
from shapemorph.cli import options as opt
from shapemorph.cli.session import (EXIT_OK, Failure, Reporter, call_reporting, check_figure, emit_json, match_options,
                                    one_contour, pins_by_segment, read_shape)

__all__ = ["DESCRIPTION", "HELP", "NAME", "add_options", "run"]

NAME = "match"
HELP = "match feature points of two shapes and align their vertices"
DESCRIPTION = """\
Match two shapes and write the correspondence as JSON.
"""


def add_options(p: argparse.ArgumentParser) -> None:
    """The options of the command."""
    opt.two_inputs(p)
    p.add_argument("-o", "--output", metavar="OUT.json", help="write the JSON here instead of standard output")
    p.add_argument("--figure", metavar="OUT.png",
                   help="also draw both shapes with their matched pairs, labelled p0, p1, ... in colour (their "
                        "order in \"pairs\"), and the feature points no pair sits on, labelled f0, f1, ... in grey "
                        "(their position in \"source_features\" / \"target_features\")")
    opt.input_options(p)
    opt.matching_options(p)
    opt.pin_options(p, chain=False)
    opt.common_options(p)


def run(args: argparse.Namespace, reporter: Reporter) -> int:
    """Match two shapes and write the correspondence as JSON."""
    check_figure(args.figure)
    src = one_contour(read_shape(args.src, args, reporter), reporter)
    dst = one_contour(read_shape(args.dst, args, reporter), reporter)
    if src.closed != dst.closed:
        raise Failure(f"{args.src} and {args.dst}: one is an open curve and the other closed; both must be the same kind")
    pins = pins_by_segment(args, 1).get(0)
    corr = call_reporting(reporter, shapemorph.match_features, src, dst, pins=pins, **match_options(args))
    emit_json(args.output, shapemorph.io.match_document(corr), reporter)
    if args.figure:
        viz.match_figure(args.figure, src.points, dst.points, corr.source_features, corr.target_features,
                         corr.pairs, closed=src.closed)
        reporter.wrote(args.figure)
    return EXIT_OK
