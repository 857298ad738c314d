"""SVG output: a filmstrip of frames in a balanced grid, or SMIL-animated paths.

Each layer of :mod:`~shapemorph.io.style` is one ``<path class="layer">``:
closed parts filled with ``fill-rule="nonzero"`` (outer contours and holes
wound oppositely), open curves stroked with ``fill="none"``; a contour
shrunk to a point is left out of a filmstrip's frame, and kept in an
animation's paths where its butt caps or its layer's style hide it.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from xml.sax.saxutils import quoteattr

import numpy as np
from numpy.typing import ArrayLike

from shapemorph.io.colour import css_colour
from shapemorph.io.frame_writer import frame_writer
from shapemorph.io.render import RenderOptions
from shapemorph.io.style import Layer, Plan, Style, layer_contours, layer_style, plan
from shapemorph.io.view import ViewTransform
from shapemorph.shape import Shape, register_svg_drawing

__all__ = ["filmstrip_grid", "filmstrip_svg", "path_data", "style_attributes", "svg_header", "write_animated_svg",
           "write_svg_filmstrip"]

# A filmstrip wraps into rows of at most this many frames.
_MAX_COLUMNS = 8


def filmstrip_grid(n_frames: int, max_columns: int = _MAX_COLUMNS) -> tuple[int, int]:
    """``(columns, rows)`` of a filmstrip: a near-landscape grid with few empty cells.

    Among the grids of at most ``max_columns`` columns and no empty row, the
    one that minimises ``|log(aspect / 1.5)| + empty / columns`` (aspect:
    columns over rows, for square cells; empty cells only at the end of the
    last row).  So 3 frames are one row, 9 are 3 x 3, 11 are 4 + 4 + 3 and
    8 are 4 x 2, never 8 + 1.
    """
    n = max(1, int(n_frames))
    best = None
    for cols in range(1, min(n, max_columns) + 1):
        rows = math.ceil(n / cols)
        cost = abs(math.log(cols / rows / 1.5)) + (cols * rows - n) / cols
        if best is None or cost < best[0] - 1e-12:
            best = (cost, cols, rows)
    return best[1], best[2]


def _fmt(values: np.ndarray) -> list[str]:
    # Two decimals in pixel units are far below what anyone can see; trailing zeros cost bytes.
    return [s.rstrip("0").rstrip(".") if "." in s else s for s in (f"{v:.2f}" for v in values.tolist())]


def path_data(contours: Sequence[np.ndarray], closed: bool, view: ViewTransform, *,
              dx: float = 0.0, dy: float = 0.0) -> str:
    """SVG path data of some contours: one subpath each.

    Parameters
    ----------
    contours : sequence of (N_c, 2) ndarray
        Contours, y up.
    closed : bool
        Close each subpath (``Z``).
    view : ViewTransform
        Framing to pixel coordinates (y down).
    dx, dy : float, optional
        Extra pixel offset (the frame's cell in a filmstrip).

    Returns
    -------
    str
        ``"M x,y L x,y x,y ... Z"`` per contour; the command structure only
        depends on the vertex counts, so frames with equal counts interpolate.
    """
    parts = []
    for contour in contours:
        uv = view.apply(contour)
        uv[:, 0] += dx
        uv[:, 1] += dy
        pts = [f"{x},{y}" for x, y in zip(_fmt(uv[:, 0]), _fmt(uv[:, 1]))]
        parts.append(f"M{pts[0]}L{' '.join(pts[1:])}{'Z' if closed else ''}")
    return "".join(parts)


def _opacity(a: float) -> str:
    return f"{a:.4g}"


def style_attributes(style: Style, cap: str = "round") -> str:
    """SVG presentation attributes of a layer's :class:`~shapemorph.io.style.Style`.

    Nonzero fill, round joins and the line cap ``cap``
    (:attr:`Layer.cap <shapemorph.io.style.Layer.cap>`: round for open
    curves, butt for closed outlines).
    """
    attrs = []
    if style.fill is None:
        attrs.append('fill="none"')
    else:
        attrs.append(f'fill="{css_colour(style.fill)}" fill-rule="nonzero"')
        if style.fill[3] < 1.0:
            attrs.append(f'fill-opacity="{_opacity(style.fill[3])}"')
    if style.stroke is not None:
        attrs.append(f'stroke="{css_colour(style.stroke)}" stroke-width="{style.stroke_width:.4g}" '
                     f'stroke-linejoin="round" stroke-linecap="{cap}"')
        if style.stroke[3] < 1.0:
            attrs.append(f'stroke-opacity="{_opacity(style.stroke[3])}"')
    return " ".join(attrs)


def svg_header(width: int, height: int, options: RenderOptions) -> list[str]:
    """The opening lines of an SVG document of ``width`` x ``height`` pixels, with its background."""
    lines = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        f'<svg xmlns="http://www.w3.org/2000/svg" version="1.1" width="{width}" height="{height}" '
        f'viewBox="0 0 {width} {height}">',
    ]
    if not options.transparent:
        lines.append(f'<rect id="background" width="{width}" height="{height}" fill={quoteattr(options.background)}/>')
    return lines


def filmstrip_svg(shapes: Sequence[Shape], ts: ArrayLike, options: RenderOptions = RenderOptions(), *,
                  progress: Callable[[int, int], None] | None = None) -> str:
    """The document :func:`write_svg_filmstrip` writes, as a string (e.g. ``Shape._repr_svg_``)."""
    drawing = plan(shapes, ts, options)
    n = drawing.scan.n_frames
    cols, rows = filmstrip_grid(n)
    cw, ch = options.size
    lines = svg_header(cols * cw, rows * ch, options)
    lines.append('<g id="frames">')
    for i, shape in enumerate(shapes):
        dx, dy = (i % cols) * cw, (i // cols) * ch
        lines.append(f'<g class="frame" id="frame-{i:04d}" data-t="{drawing.scan.times[i]:.6g}">')
        for k, layer in enumerate(drawing.layers):
            style = layer_style(layer, shape, options, drawing.view.scale, drawing.scan)
            d = path_data(layer_contours(layer, shape, drawing.scan), layer.filled, drawing.view, dx=dx, dy=dy)
            lines.append(f'<path class="layer" id="frame-{i:04d}-layer-{k}" {style_attributes(style, layer.cap)} '
                         f'd="{d}"/>')
        lines.append("</g>")
        if progress is not None:
            progress(i + 1, n)
    lines += ["</g>", "</svg>", ""]
    return "\n".join(lines)


def _thumbnail(shape: Shape) -> str:
    """The picture of one shape a notebook shows (``Shape._repr_svg_``)."""
    return filmstrip_svg([shape], [0.0], RenderOptions(size=(240, 240), background="transparent"))


register_svg_drawing(_thumbnail)


def _encode_svg_filmstrip(tmp, shapes, ts, options, progress) -> None:  # noqa: ANN001 - an Encoder
    """Write the frames side by side in a balanced grid (:func:`filmstrip_grid`, at most 8 columns) as one SVG.

    Every frame is a ``<g class="frame" id="frame-NNNN">`` with a ``data-t``
    attribute holding one ``<path class="layer" id="frame-NNNN-layer-K">``
    per layer; all frames share one scale, each in a cell of ``options.size``.
    """
    tmp.write_text(filmstrip_svg(shapes, ts, options, progress=progress), encoding="utf-8")


write_svg_filmstrip = frame_writer(_encode_svg_filmstrip)


def _animated_layer(k: int, layer: Layer, values: list[str], styles: list[Style], dur: float, key_times: str) -> list[str]:
    common = f'dur="{dur:.6g}s" repeatCount="indefinite" calcMode="linear" keyTimes="{key_times}"'
    lines = [f'<path class="layer" id="layer-{k}" {style_attributes(styles[0], layer.cap)} d="{values[0]}">',
             f'<animate attributeName="d" {common} values="{";".join(values)}"/>']
    channels = (
        ("fill", lambda s: css_colour(s.fill) if s.fill is not None else "none"),
        ("fill-opacity", lambda s: _opacity(s.fill[3]) if s.fill is not None else "1"),
        ("stroke", lambda s: css_colour(s.stroke) if s.stroke is not None else "none"),
        ("stroke-opacity", lambda s: _opacity(s.stroke[3]) if s.stroke is not None else "1"),
        ("stroke-width", lambda s: f"{s.stroke_width:.4g}"),
    )
    for name, value in channels:
        seq = [value(s) for s in styles]
        if len(set(seq)) > 1:
            lines.append(f'<animate attributeName="{name}" {common} values="{";".join(seq)}"/>')
    lines.append("</path>")
    return lines


def _encode_animated_svg(tmp, shapes, ts, options, progress) -> None:  # noqa: ANN001 - an Encoder
    """Write looping SMIL-animated paths in ``<g id="shape">`` (plays without script).

    Each layer's ``<path>`` has its ``d`` animated through the ``T`` frames
    with ``calcMode="linear"``, so the browser interpolates between frames
    (frames with equal vertex counts have the same command structure);
    colours and widths that change are animated too.  As in a GIF or MP4 of
    the same frames, each frame lasts ``1 / fps`` seconds: frame ``i`` is
    reached at ``keyTimes`` ``i / T``, the last is held until the cycle ends,
    and one cycle lasts ``T / fps`` seconds, repeated indefinitely.
    """
    drawing: Plan = plan(shapes, ts, options)
    n = drawing.scan.n_frames
    width, height = options.size
    values: list[list[str]] = [[] for _ in drawing.layers]
    styles: list[list[Style]] = [[] for _ in drawing.layers]
    for i, shape in enumerate(shapes):
        for k, layer in enumerate(drawing.layers):
            values[k].append(path_data(layer_contours(layer, shape, drawing.scan, points=True), layer.filled,
                                       drawing.view))
            styles[k].append(layer_style(layer, shape, options, drawing.view.scale, drawing.scan))
        if progress is not None:
            progress(i + 1, n)
    key_times = ";".join(f"{k:.6g}" for k in [*(np.arange(n) / n), 1.0])
    dur = n / options.fps
    lines = svg_header(width, height, options)
    lines.append('<g id="shape">')
    for k, layer in enumerate(drawing.layers):  # the last frame once more: held to the end of the cycle
        held_values, held_styles = values[k] + values[k][-1:], styles[k] + styles[k][-1:]
        lines += _animated_layer(k, layer, held_values, held_styles, dur, key_times)
    lines += ["</g>", "</svg>", ""]
    tmp.write_text("\n".join(lines), encoding="utf-8")


write_animated_svg = frame_writer(_encode_animated_svg)
