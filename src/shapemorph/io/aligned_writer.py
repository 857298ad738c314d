"""The aligned pair (``shapemorph align``): both outlines resampled so that vertex k of one becomes vertex k of the other.

A morph's first and last frames are its source and target drawn on the
same vertices: contour by contour the same vertex counts, vertex ``k`` of
the source moving to vertex ``k`` of the target (contours that appear or
vanish are a point on the other side).  Any tool that blends paths vertex
by vertex -- CSS ``d: path(...)`` transitions, SMIL, GSAP, a game engine --
can then animate between them without turning or twisting.

SVG: ``<path id="source-K">`` and ``<path id="target-K">`` per drawing layer
of :mod:`~shapemorph.io.style` (closed parts filled with the nonzero rule,
open curves stroked), in one pixel frame (``options.size``), the target's
shown to the right of the source; their ``d`` strings have the same
commands in the same order (a contour that is a point on one side is kept
there, and does not show: see :mod:`~shapemorph.io.style`).  JSON::

    {"source": {"contours": [[[x, y], ...], ...]}, "target": {"contours": ...},
     "holes": [...], "parents": [...], "closed": [...], "contour_pairs": [[i, j], ...],
     "size": [w, h], "path_data": {"source": ["M...", ...], "target": [...]}}

with coordinates in the inputs' own units (y up) and ``path_data`` the
SVG's strings (pixels, y down).
"""

from __future__ import annotations

import os
from pathlib import Path

from shapemorph.errors import InputFileError
from shapemorph.io.atomic import atomic_path, check_output_path
from shapemorph.io.json_writer import write_json
from shapemorph.io.render import RenderOptions
from shapemorph.io.style import layer_contours, layer_style, plan
from shapemorph.io.svg_writer import path_data, style_attributes, svg_header
from shapemorph.shape import Shape

__all__ = ["ALIGNED_FORMATS", "aligned_pair", "check_aligned_output", "write_aligned"]

#: Extensions ``shapemorph align -o`` accepts.
ALIGNED_FORMATS = (".json", ".svg")


def aligned_pair(morph) -> tuple[Shape, Shape]:  # noqa: ANN001 - a Morph
    """The source and target of ``morph`` on common vertices (its frames at t = 0 and t = 1)."""
    source, target = morph.shapes([0.0, 1.0])
    return source, target


def check_aligned_output(path: str | os.PathLike[str]) -> str:
    """Fail early unless ``path`` is a writable ``.svg`` or ``.json`` file; returns its extension.

    Raises
    ------
    InputFileError
    """
    ext = check_output_path(path).suffix.lower()
    if ext not in ALIGNED_FORMATS:
        raise InputFileError(f"{path}: the aligned pair is written as {' or '.join(ALIGNED_FORMATS)}, "
                             f"not {ext or '(no extension)'!r}")
    return ext


def _layers(pair: tuple[Shape, Shape], options: RenderOptions):
    drawing = plan(pair, [0.0, 1.0], options)
    out = []
    for layer in drawing.layers:
        ds = [path_data(layer_contours(layer, s, drawing.scan, points=True), layer.filled, drawing.view)
              for s in pair]  # the same commands on both sides, points included (they do not show)
        styles = [layer_style(layer, s, options, drawing.view.scale, drawing.scan) for s in pair]
        out.append((ds, styles, layer.cap))
    return out


def write_aligned(path: str | os.PathLike[str], morph, options: RenderOptions = RenderOptions()) -> Path:  # noqa: ANN001
    """Write the aligned pair of ``morph`` as ``.svg`` or ``.json`` (see the module notes); atomically.

    Parameters
    ----------
    path : str or path-like
        Output file, ``.svg`` or ``.json``.
    morph : Morph
    options : RenderOptions, optional
        Picture size (one side of the SVG), colours and widths.

    Returns
    -------
    Path

    Raises
    ------
    InputFileError
        On another extension or a path that cannot be written.
    """
    ext = check_aligned_output(path)
    pair = aligned_pair(morph)
    layers = _layers(pair, options)
    if ext == ".json":
        lay = morph.layout
        write_json(path, {
            "source": {"contours": [c.tolist() for c in pair[0].contours]},
            "target": {"contours": [c.tolist() for c in pair[1].contours]},
            "holes": [bool(h) for h in lay.holes],
            "parents": [int(p) for p in lay.parents],
            "closed": [bool(c) for c in lay.closed],
            "contour_pairs": [list(p) for p in morph.contour_pairs],
            "size": list(options.size),
            "path_data": {"source": [ds[0] for ds, _, _ in layers], "target": [ds[1] for ds, _, _ in layers]},
        })
        return Path(path)
    width, height = options.size
    lines = svg_header(2 * width, height, options)
    for side, shift in (("source", 0), ("target", width)):
        i = 0 if side == "source" else 1
        lines.append(f'<g id="{side}" transform="translate({shift} 0)">')
        for k, (ds, styles, cap) in enumerate(layers):
            lines.append(f'<path class="aligned" id="{side}-{k}" {style_attributes(styles[i], cap)} d="{ds[i]}"/>')
        lines.append("</g>")
    lines += ["</svg>", ""]
    with atomic_path(path) as tmp:
        tmp.write_text("\n".join(lines), encoding="utf-8")
    return Path(path)

