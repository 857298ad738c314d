"""``shapemorph demo``: the bundled example morph, written as a filmstrip or any output."""

from __future__ import annotations

import argparse
from pathlib import Path

import shapemorph
import shapemorph.io
from shapemorph.cli import arguments as arg
from shapemorph.cli import options as opt
from shapemorph.cli.morph import save
from shapemorph.cli.session import EXIT_OK, Reporter

__all__ = ["DESCRIPTION", "HELP", "NAME", "add_options", "run"]

NAME = "demo"
HELP = "morph the bundled example shapes and write a filmstrip"
DESCRIPTION = """\
Morph the bundled figure with its arms down into the same figure with its arms raised, and write the
result (an SVG filmstrip by default).
"""


def add_options(p: argparse.ArgumentParser) -> None:
    """The options of the command."""
    p.add_argument("-o", "--output", metavar="OUT", default="shapemorph-demo.svg",
                   help="output file (default: shapemorph-demo.svg in the current folder)")
    p.add_argument("--frames", type=arg.positive_int, default=None, metavar="N", help="number of frames")
    opt.render_options(p)
    opt.common_options(p)


def run(args: argparse.Namespace, reporter: Reporter) -> int:
    """Morph the bundled figure and write it."""
    m = shapemorph.morph(shapemorph.example_shape("person_arms_down"), shapemorph.example_shape("person_arms_up"))
    args.to_fmt = getattr(args, "to_fmt", None)
    save(m, args, reporter, default_still=9 if args.frames is None and args.duration is None
          and shapemorph.io.save_format(args.output, args.to_fmt) in ("json", "svg") and not args.animate else None)
    print(f"wrote {Path(args.output).resolve()}")
    return EXIT_OK
