"""``shapemorph demo``: the bundled example morph, written as a filmstrip or any output."""

from __future__ import annotations

import argparse

import shapemorph
import shapemorph.io
from shapemorph.cli import arguments as arg
from shapemorph.cli import options as opt
from shapemorph.cli.morph import save
from shapemorph.cli.session import EXIT_OK, Reporter, shown_path

__all__ = ["DESCRIPTION", "HELP", "NAME", "add_options", "complete_options", "run"]

NAME = "demo"
_STEM = "shapemorph-demo"  # the default output, with the extension of its format
HELP = "morph the bundled example shapes and write a filmstrip"
DESCRIPTION = """\
Morph the bundled figure with its arms down into the same figure with its arms raised, and write the
result (an SVG filmstrip by default).
"""


def add_options(p: argparse.ArgumentParser) -> None:
    """The options of the command."""
    p.add_argument("-o", "--output", metavar="OUT",
                   help="output file (default: shapemorph-demo in the current folder, named for the format of "
                        "--to: shapemorph-demo.svg, shapemorph-demo.html, shapemorph-demo/ for PNG frames, ...)")
    p.add_argument("--frames", type=arg.positive_int, default=None, metavar="N", help="number of frames")
    opt.render_options(p)
    opt.common_options(p)


def complete_options(args: argparse.Namespace) -> None:
    """Name the output for its format when ``-o`` is left out (before the output is checked)."""
    if args.output is None:
        args.output = shapemorph.io.output_name(_STEM, args.to_fmt)


def run(args: argparse.Namespace, reporter: Reporter) -> int:
    """Morph the bundled figure and write it."""
    m = shapemorph.morph(shapemorph.example_shape("person_arms_down"), shapemorph.example_shape("person_arms_up"))
    args.to_fmt = getattr(args, "to_fmt", None)
    kind = shapemorph.io.save_format(args.output, args.to_fmt)
    save(m, args, reporter, default_still=9 if args.frames is None and args.duration is None
          and kind in ("json", "svg") and not args.animate else None)
    print(f"wrote {shown_path(args.output, folder=kind == 'frames')}")  # on standard output, also with -q
    return EXIT_OK
