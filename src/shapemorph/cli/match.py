"""``shapemorph match``: the correspondence of two shapes, as JSON (and a figure)."""

from __future__ import annotations

import argparse

import shapemorph
import shapemorph.io
from shapemorph import viz
from shapemorph.cli import options as opt
from shapemorph.cli.morph import check_contour_counts, contour_pairs_of, warn_unused_contour_pairs
from shapemorph.cli.session import (EXIT_OK, Failure, Reporter, call_reporting, check_figure, emit_json, match_options,
                                    one_contour, pins_by_segment, read_shape)

__all__ = ["DESCRIPTION", "HELP", "NAME", "add_options", "run"]

NAME = "match"
HELP = "match feature points of two shapes and align their vertices"
DESCRIPTION = """\
Match two shapes and write the correspondence as JSON. Of shapes of several contours, the outer
contour of each one's largest part is matched; with --contour-pairs, the contours are paired as
morph pairs them and the source's is matched with its partner (the JSON's "contour_pairs" lists
every pair).
"""


def add_options(p: argparse.ArgumentParser) -> None:
    """The options of the command."""
    opt.two_inputs(p)
    p.add_argument("-o", "--output", metavar="OUT.json", help="write the JSON here instead of standard output")
    p.add_argument("--figure", metavar="OUT.png",
                   help="also draw both shapes with their matched pairs, labelled p0, p1, ... in colour (their "
                        "order in \"pairs\"), and the feature points no pair sits on, labelled f0, f1, ... in grey "
                        "(their position in \"source_features\" / \"target_features\")")
    opt.pair_options(p, limited="pair the contours (--contour-pairs)")
    opt.input_options(p)
    opt.matching_options(p)
    opt.pin_options(p, chain=False)
    opt.common_options(p)


def _paired_contours(args: argparse.Namespace, src: shapemorph.Shape, dst: shapemorph.Shape,
                     reporter: Reporter) -> tuple[int, int, list | None]:
    """The contour of each shape to match, and every contour's pair when ``--contour-pairs`` pairs them.

    With ``--contour-pairs`` on shapes of several contours, the contours are
    paired as ``morph`` pairs them (:func:`shapemorph.match_contours` with the
    same pairs and rotation) and the source's main contour is matched with
    its partner; otherwise each shape's main contour stands for it.
    """
    given = contour_pairs_of(args, src, dst)
    if given is None:
        warn_unused_contour_pairs(args, src, dst, reporter)
        for shape in (src, dst):
            one_contour(shape, reporter)  # for its warning where other contours are left out
        return src.main_contour(), dst.main_contour(), [[0, 0]] if args.contour_pairs else None
    check_contour_counts([args.src, args.dst], [src, dst], args)
    params = shapemorph.ContourMatchParams(rotation=args.rotation)
    pairs = call_reporting(reporter, shapemorph.match_contours, src, dst, contour_pairs=given, params=params).index_pairs
    i = src.main_contour()
    j = dict(p for p in pairs if p[0] >= 0)[i]
    if j < 0:
        raise Failure(f"{args.src}: contour {i}, the outer contour of its largest part, which match describes, "
                      f"has no partner in {args.dst} by --contour-pairs; pair it with one")
    reporter.warn(f"{src.name}: matching contour {i}, the outer contour of the largest part, with contour {j} of "
                  f"{dst.name}, its partner by --contour-pairs (\"contour_pairs\" lists every pair)")
    return i, j, [list(p) for p in pairs]


def run(args: argparse.Namespace, reporter: Reporter) -> int:
    """Match two shapes and write the correspondence as JSON."""
    check_figure(args.figure)
    src_shape, dst_shape = read_shape(args.src, args, reporter), read_shape(args.dst, args, reporter)
    i, j, pairs = _paired_contours(args, src_shape, dst_shape, reporter)
    src, dst = src_shape.contour(i), dst_shape.contour(j)
    if src.closed != dst.closed:
        raise Failure(f"{args.src} and {args.dst}: one is an open curve and the other closed; both must be the same kind")
    pins = pins_by_segment(args, 1).get(0)
    corr = call_reporting(reporter, shapemorph.match_features, src, dst, pins=pins, **match_options(args))
    emit_json(args.output, shapemorph.io.match_document(corr, contours=(i, j), contour_pairs=pairs), reporter)
    if args.figure:
        viz.match_figure(args.figure, src.points, dst.points, corr.source_features, corr.target_features,
                         corr.pairs, closed=src.closed)
        reporter.wrote(args.figure)
    return EXIT_OK
