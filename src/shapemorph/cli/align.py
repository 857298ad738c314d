"""``shapemorph align``: both shapes written on common vertices, for tools that blend paths vertex by vertex."""

from __future__ import annotations

import argparse

import shapemorph
import shapemorph.io
from shapemorph.cli import options as opt
from shapemorph.cli.morph import check_inputs, contour_pairs_of
from shapemorph.cli.session import EXIT_OK, Reporter, call_reporting, match_options, pins_by_segment, read_shape

__all__ = ["DESCRIPTION", "HELP", "NAME", "add_options", "run"]

NAME = "align"
HELP = "write both shapes resampled so that vertex k of one matches vertex k of the other"
DESCRIPTION = """\
Match SRC and DST as morph does and write both outlines on common vertices (contour by contour the
same vertex counts, vertex k of SRC becoming vertex k of DST), ready for any tool that blends paths
vertex by vertex, such as CSS d: path() transitions. -o .svg: the two paths side by side (ids
source-K and target-K, the same commands); -o .json: their coordinates and path data.
"""


def add_options(p: argparse.ArgumentParser) -> None:
    """The options of the command."""
    opt.two_inputs(p)
    p.add_argument("-o", "--output", metavar="OUT.svg|OUT.json", required=True, help="output file")
    opt.pair_options(p)
    opt.input_options(p)
    opt.matching_options(p)
    opt.pin_options(p, chain=False)
    opt.picture_options(p.add_argument_group("drawing (SVG)"))
    opt.common_options(p)


def run(args: argparse.Namespace, reporter: Reporter) -> int:
    """Match two shapes as morph does and write them on common vertices."""
    specs = [args.src, args.dst]
    shapes = [read_shape(spec, args, reporter) for spec in specs]
    check_inputs(specs, shapes, args, reporter)
    m = call_reporting(reporter, shapemorph.morph, shapes[0], shapes[1], pins=pins_by_segment(args, 1).get(0),
                       contour_pairs=contour_pairs_of(args, shapes[0], shapes[1]), **match_options(args))
    options = shapemorph.io.RenderOptions(size=args.size, fill=args.fill, stroke=args.stroke,
                                          stroke_width=args.stroke_width, background=args.background)
    shapemorph.io.write_aligned(args.output, m, options)
    reporter.wrote(args.output)
    return EXIT_OK
