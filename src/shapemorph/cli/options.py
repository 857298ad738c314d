"""The option groups the commands share (input, feature points, matching, pins, pictures, rendering)."""

from __future__ import annotations

import argparse

import shapemorph.io
from shapemorph.cli import arguments as arg
from shapemorph.correspond.prior import ROTATION_MODES
from shapemorph.examples import EXAMPLES
from shapemorph.params import MatchParams

__all__ = ["DEFAULT_MAX_CONTOURS", "DEFAULT_MAX_VERTICES", "LIMIT_DEFAULTS", "LIMIT_FLAGS", "MAX_FRAMES",
           "bundled_shapes_help", "common_options", "detection_options", "input_options", "matching_options", "pair_options",
           "picture_options", "pin_options", "render_options", "two_inputs"]

DEFAULT_MAX_VERTICES = 200_000
# Contours per input when every contour is morphed: pairing them costs time growing with
# the square of the count (about 6 s for 400 small contours, 23 s for 1,000; 0.2 GB).
DEFAULT_MAX_CONTOURS = 500
MAX_FRAMES = shapemorph.io.MAX_FRAMES
# The reader limits the command line can raise, and their options.
LIMIT_DEFAULTS = {"max_bytes": shapemorph.io.MAX_INPUT_BYTES, "max_pixels": shapemorph.io.MAX_PIXELS,
                  "max_elements": shapemorph.io.MAX_ELEMENTS}
LIMIT_FLAGS = {"max_bytes": "--max-input-mb", "max_pixels": "--max-pixels", "max_elements": "--max-elements"}


def pin_options(p: argparse.ArgumentParser, chain: bool) -> None:
    """``--pin`` and ``--pins`` (with segments in a chain)."""
    g = p.add_argument_group("pins (points that must correspond)")
    seg = " In a chain, SEG@X0,Y0:X1,Y1 pins segment SEG (0: the first two shapes; default 0)." if chain else ""
    g.add_argument("--pin", dest="pin", type=arg.pin, action="append", default=[], metavar="X0,Y0:X1,Y1",
                   help="the source outline point nearest to X0,Y0 becomes the target outline point nearest to X1,Y1, "
                        "in the coordinates of the inputs as read (y up; those of the JSON output); repeatable. "
                        "SVG inputs also pin <circle id=\"pin-...\"> centres to the circle of the same id in the "
                        f"other file.{seg}")
    g.add_argument("--pins", dest="pins_file", metavar="FILE.json",
                   help="pins from a file: the JSON output of an earlier morph or match (its \"pins\"), or a list "
                        "of [[x0, y0], [x1, y1]]")


def input_options(p: argparse.ArgumentParser) -> None:
    """How inputs are read, and the limits on them."""
    g = p.add_argument_group("input")
    g.add_argument("--from", dest="fmt", choices=["json", "csv", "npy", "svg", "image", "font"],
                   help="format of the input files and of - (standard input); default: from each file's "
                        "extension, or from the first bytes of -. Bundled shapes (star, heart, ...) are read as "
                        "they are, whatever this says")
    g.add_argument("--element", metavar="ID", action="append",
                   help="SVG: read only this element (an id, or TAG:N for the N-th <TAG> counting from 1, e.g. path:1 for "
                        "the first <path>; a group "
                        "stands for its content); repeat it to pick several (default: everything the drawing fills). "
                        "It applies to every SVG input; to pick elements of one input, name them after a # in "
                        "its path (drawing.svg#cat or drawing.svg#path:2,path:3), which then takes precedence")
    g.add_argument("--tolerance", type=arg.number(1e-6, 0.1), metavar="REL",
                   help="SVG/font: curve flattening tolerance as a fraction of the shape's diagonal")
    g.add_argument("--threshold", type=arg.open_unit, metavar="LEVEL",
                   help="images: grey level in (0, 1) separating shape from background (default: Otsu)")
    g.add_argument("--invert", action="store_true",
                   help="images: take as the shape the other class of pixels than the automatic choice, which is "
                        "the class (dark or light; opaque or transparent on an alpha channel) that does not cover "
                        "most of the image border; a warning says which class was taken, unless it is a dark "
                        "shape found automatically on an opaque image")
    g.add_argument("--min-area", type=arg.number(0.0), metavar="PX", help="images: drop specks smaller than this many pixels")
    g.add_argument("--glyph", help="fonts: the glyph (a character, U+XXXX or a glyph name) when not given as FONT:GLYPH")
    g.add_argument("--open", dest="open_curve", action="store_true",
                   help="treat point-list inputs as open curves (JSON inputs may say \"closed\": false)")
    g.add_argument("--repair", action="store_true",
                   help="split closed outlines that cross themselves (a figure eight, a bow tie) into loops that do "
                        "not, by the input's fill rule, instead of refusing them")
    g.add_argument("--max-vertices", type=arg.positive_int, default=DEFAULT_MAX_VERTICES, metavar="N",
                   help=f"refuse inputs with more vertices than this, and SVG files with a path of more points, "
                        f"before they are parsed (default: {DEFAULT_MAX_VERTICES})")
    g.add_argument("--max-input-mb", type=arg.positive_int, default=LIMIT_DEFAULTS["max_bytes"] // 2**20, metavar="MB",
                   help="refuse input files (and .svgz after inflating, and standard input) larger than this "
                        f"(default: {LIMIT_DEFAULTS['max_bytes'] // 2**20})")
    g.add_argument("--max-pixels", type=arg.positive_int, default=LIMIT_DEFAULTS["max_pixels"], metavar="N",
                   help=f"images: refuse more pixels than this, before decoding (default: {LIMIT_DEFAULTS['max_pixels']})")
    g.add_argument("--max-elements", type=arg.positive_int, default=LIMIT_DEFAULTS["max_elements"], metavar="N",
                   help="SVG: refuse files of more elements, drawing more elements (each <use> copy counts) or "
                        f"subpaths than this (default: {LIMIT_DEFAULTS['max_elements']})")


def detection_options(p: argparse.ArgumentParser) -> None:
    """The IPAN99 feature-point settings."""
    g = p.add_argument_group("feature points (IPAN99)")
    g.add_argument("--alpha-max", type=arg.number(0.0, 180.0, strict_low=True), default=165.0, metavar="DEG",
                   help="largest opening angle of a corner, degrees (default: 165)")
    g.add_argument("--dmin", type=arg.number(0.0, 0.5, strict_low=True), default=0.015, metavar="REL",
                   help="shortest corner arm as a fraction of the perimeter (default: 0.015)")
    g.add_argument("--dmax-ratio", type=arg.number(1.0), default=2.0, metavar="X",
                   help="longest corner arm as a multiple of the shortest (default: 2)")
    g.add_argument("--smooth", type=arg.smooth, metavar="auto|SIGMA",
                   help="detect on a Gaussian-smoothed copy: 'auto' (sigma = mean edge length) or sigma in shape units")


def matching_options(p: argparse.ArgumentParser) -> None:
    """The feature points and the correspondence settings."""
    detection_options(p)
    g = p.add_argument_group("correspondence")
    g.add_argument("--matcher", choices=["default", "paper"], default="default",
                   help="'default' (robust: global prior, skips) or 'paper' (Yang & Feng 2009 as published)")
    g.add_argument("--weights", type=arg.weights, default=(1.0, 0.0, 0.0), metavar="WV,WR,WS",
                   help="weights of appearance, orientation and size in the matching cost (default: 1,0,0)")
    g.add_argument("--rotation", choices=list(ROTATION_MODES), default=MatchParams().rotation,
                   help="which reading of the target the matching takes, for every contour, for the contour "
                        "pairing and for the whole shape's turn: 'auto' (default: upright unless the target "
                        "clearly is a turned copy), 'none' (never more than a small turn) or 'free' "
                        "(rotation-invariant); --contour-pairs say which contour goes where, not that the shape "
                        "turns; pins and the ends of open curves may still turn the ends; --matcher paper has no "
                        "reading to choose and ignores it")
    g.add_argument("--no-mirror", dest="mirror", action="store_false",
                   help="do not make the correspondence of two mirror-symmetric outlines mirror-symmetric too "
                        "(by default a shape symmetric about its vertical axis morphing into another such shape "
                        "stays symmetric on the way instead of leaning; --matcher paper never does)")
    g.add_argument("--no-tangent-warp", dest="tangent_warp", action="store_false",
                   help="predict where each point's partner lies at the same share of the perimeter, not by "
                        "aligning the outlines' tangents (by default, of two drawings read upright, an arm low on "
                        "one and high on the other are paired; a figure in two poses is read by arc length "
                        "anyway); --matcher paper has no prediction and ignores it")


def picture_options(g) -> None:  # noqa: ANN001 - an argument group
    g.add_argument("--size", type=arg.size, default=(512, 512), metavar="WxH", help="frame size in pixels (default: 512x512)")
    g.add_argument("--fill", default=None,
                   help="fill colour of closed parts (a CSS colour: name, #rrggbb, #rrggbbaa, rgb(), hsl(); or 'none'); "
                        "default: the inputs' own fills, else #1f77b4")
    g.add_argument("--stroke", default=None,
                   help="outline colour, also the colour of open curves ('none': no outline); "
                        "default: the inputs' own strokes, else no outline (open curves: the fill colour)")
    g.add_argument("--stroke-width", type=arg.number(0.0), default=None, metavar="PX",
                   help="outline and curve width in pixels; default: the inputs' own widths, "
                        "else 0.8%% of the smaller side of --size")
    g.add_argument("--background", default="white",
                   help="background colour, or 'transparent' where the format allows (MP4 has no alpha: drawn on white, with a warning)")


def render_options(p: argparse.ArgumentParser) -> None:
    """Pictures, timing and format of the frames written."""
    g = p.add_argument_group("rendering (GIF, APNG, MP4, PNG frames, HTML, SVG, Lottie)")
    picture_options(g)
    g.add_argument("--fps", type=arg.number(0.0, 240.0, strict_low=True), default=25.0,
                   help="frames per second: every animation shows each frame for 1/FPS, so N frames last N/FPS "
                        "seconds (default: 25)")
    g.add_argument("--duration", type=arg.number(0.0, 3600.0, strict_low=True), metavar="SECONDS",
                   help="length of the animation; sets the frame count from --fps (instead of --frames)")
    g.add_argument("--easing", choices=["linear", "ease-in-out"], default="linear", help="timing of the animation")
    g.add_argument("--loop", choices=["forward", "pingpong"], default="forward", help="play once forward, or forward and back")
    g.add_argument("--animate", action="store_true",
                   help="SVG output: an animated SVG (SMIL) instead of a filmstrip (ignored, with a warning, by the "
                        "other formats, which animate anyway or hold data)")
    g.add_argument("--to", dest="to_fmt", choices=["json", "svg", "gif", "apng", "png", "mp4", "html", "lottie", "dotlottie", "frames"],
                   help="output format (default: from the extension of -o; a warning says when it is not the "
                        "format the extension names)")
    g.add_argument("--max-frames", type=arg.positive_int, default=MAX_FRAMES, metavar="N",
                   help=f"refuse to write more frames than this (default: {MAX_FRAMES}); MP4, PNG frames and JSON "
                        "are written frame by frame, so a higher limit costs only time and disk")


def pair_options(p: argparse.ArgumentParser, limited: str = "morph every contour") -> None:
    """How the contours of shapes of several contours pair, and how many are allowed (to do what ``limited`` says)."""
    p.add_argument("--contour-pairs", type=arg.contour_pairs, metavar="I:J,...",
                   help="shapes of several contours: source contour I becomes target contour J "
                        "(indices in file order, -1: vanishes or appears); other contours are paired automatically")
    p.add_argument("--max-contours", type=arg.positive_int, default=DEFAULT_MAX_CONTOURS, metavar="N",
                   help=f"refuse to {limited} of inputs with more contours than this "
                        f"(default: {DEFAULT_MAX_CONTOURS})")


def bundled_shapes_help() -> str:
    """What the help of an input says of the bundled shapes."""
    return (f"or a bundled shape: {', '.join(EXAMPLES)} (a file of that name in the current folder comes first, "
            "with a warning; a folder of that name does not)")


def two_inputs(p: argparse.ArgumentParser) -> None:
    """The source and target shape of a command on two shapes."""
    p.add_argument("src", metavar="SRC", help=f"source shape file, {bundled_shapes_help()}")
    p.add_argument("dst", metavar="DST", help="target shape file, or a bundled shape, as SRC")


def common_options(p: argparse.ArgumentParser) -> None:
    """``--quiet``, which every command takes."""
    p.add_argument("-q", "--quiet", action="store_true", help="no progress or warnings on standard error")

