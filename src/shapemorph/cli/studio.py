"""``shapemorph studio``: the interactive page to pin points, tune the matching and export."""

from __future__ import annotations

import argparse
from pathlib import Path

from shapemorph.cli import options as opt
from shapemorph.cli.session import EXIT_OK, Failure, Reporter, call_reporting, pins_by_segment, read_shape

__all__ = ["DESCRIPTION", "HELP", "NAME", "add_options", "run"]

NAME = "studio"
HELP = "an interactive page to pin points, tune the matching and export"
DESCRIPTION = """\
Serve a local page (on 127.0.0.1 only) that shows SRC and DST with their feature points and
correspondence: click a point on each shape to pin them together, click a pin to remove it, change
the matching, scrub and play the morph, and export it in any format 'morph' writes. Stop with
Ctrl-C.
"""


def add_options(p: argparse.ArgumentParser) -> None:
    """The options of the command."""
    opt.two_inputs(p)
    p.add_argument("--port", type=int, default=0, metavar="N", help="port to listen on (default: any free port)")
    p.add_argument("--no-browser", action="store_true", help="print the address instead of opening a browser")
    p.add_argument("--out-dir", default=".", metavar="DIR", help="folder exports are written to (default: here)")
    opt.input_options(p)
    opt.pin_options(p, chain=False)
    opt.common_options(p)


def run(args: argparse.Namespace, reporter: Reporter) -> int:
    """Serve the studio page until Ctrl-C."""
    from shapemorph.studio import Studio

    shapes = [read_shape(spec, args, reporter) for spec in (args.src, args.dst)]
    pins = pins_by_segment(args, 1).get(0) or []
    out_dir = Path(args.out_dir)
    if not out_dir.is_dir():
        raise Failure(f"{out_dir}: the folder does not exist")
    studio = call_reporting(reporter, Studio, shapes[0], shapes[1], pins=pins, out_dir=out_dir, port=args.port,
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
