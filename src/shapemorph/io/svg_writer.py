"""SVG output: a filmstrip of frames side by side, or one SMIL-animated path."""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Sequence
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np
from numpy.typing import ArrayLike

from shapemorph.io.atomic import atomic_path, check_output_path
from shapemorph.io.render import RenderOptions, ViewTransform, as_frames, as_times, view_transform

__all__ = ["path_data", "write_animated_svg", "write_svg_filmstrip"]

# A filmstrip wraps into rows of at most this many frames.
_MAX_COLUMNS = 8


def _fmt(values: np.ndarray) -> list[str]:
    # Two decimals in pixel units are far below what anyone can see; trailing zeros cost bytes.
    return [s.rstrip("0").rstrip(".") if "." in s else s for s in (f"{v:.2f}" for v in values.tolist())]


def path_data(frame: Sequence[np.ndarray], view: ViewTransform, *, dx: float = 0.0, dy: float = 0.0) -> str:
    """SVG path data for one frame: one closed subpath per contour.

    Parameters
    ----------
    frame : sequence of (N_c, 2) ndarray
        Contours, y up.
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
    for contour in frame:
        uv = view.apply(contour)
        uv[:, 0] += dx
        uv[:, 1] += dy
        xs, ys = _fmt(uv[:, 0]), _fmt(uv[:, 1])
        pts = [f"{x},{y}" for x, y in zip(xs, ys)]
        parts.append(f"M{pts[0]}L{' '.join(pts[1:])}Z")
    return "".join(parts)


def _paint_attrs(options: RenderOptions) -> str:
    attrs = f'fill={quoteattr(options.fill)} fill-rule="evenodd"'
    if options.draws_stroke:
        attrs += f' stroke={quoteattr(options.stroke)} stroke-width="{options.stroke_width:g}" stroke-linejoin="round"'
    return attrs


def _svg_open(width: int, height: int, options: RenderOptions) -> list[str]:
    lines = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        f'<svg xmlns="http://www.w3.org/2000/svg" version="1.1" width="{width}" height="{height}" '
        f'viewBox="0 0 {width} {height}">',
    ]
    if not options.transparent:
        lines.append(f'<rect id="background" width="{width}" height="{height}" fill={quoteattr(options.background)}/>')
    return lines


def write_svg_filmstrip(
    path: str | os.PathLike[str],
    frames: Sequence[Sequence[ArrayLike]],
    holes: Sequence[bool],
    ts: ArrayLike,
    *,
    options: RenderOptions = RenderOptions(),
    progress: Callable[[int, int], None] | None = None,
) -> Path:
    """Write the frames side by side (wrapping into rows of up to 8) as one SVG.

    Every frame is a ``<path class="frame">`` with one subpath per contour,
    ``fill-rule="evenodd"`` and a ``data-t`` attribute; all frames share one
    scale, each in a cell of ``options.size``.

    Parameters
    ----------
    path : str or path-like
        Output file.
    frames : sequence of sequence of (N_c, 2) array_like
        ``T`` frames, y up, in display order.
    holes : sequence of bool
        One flag per contour.
    ts : (T,) array_like
        Morph time of each frame.
    options : RenderOptions, optional
    progress : callable, optional
        ``progress(done, total)`` after each frame.

    Returns
    -------
    Path
        The written file.
    """
    check_output_path(path)
    checked, _ = as_frames(frames, holes)
    times = as_times(ts, len(checked))
    view = view_transform(checked, options)
    n = len(checked)
    cols = min(n, _MAX_COLUMNS)
    rows = math.ceil(n / cols)
    cw, ch = options.size
    with atomic_path(path) as tmp:
        lines = _svg_open(cols * cw, rows * ch, options)
        lines.append(f"<g id=\"frames\" {_paint_attrs(options)}>")
        for i, frame in enumerate(checked):
            d = path_data(frame, view, dx=(i % cols) * cw, dy=(i // cols) * ch)
            lines.append(f'<path class="frame" id="frame-{i:04d}" data-t="{times[i]:.6g}" d="{d}"/>')
            if progress is not None:
                progress(i + 1, n)
        lines += ["</g>", "</svg>", ""]
        tmp.write_text("\n".join(lines), encoding="utf-8")
    return Path(path)


def write_animated_svg(
    path: str | os.PathLike[str],
    frames: Sequence[Sequence[ArrayLike]],
    holes: Sequence[bool],
    ts: ArrayLike,
    *,
    options: RenderOptions = RenderOptions(),
    progress: Callable[[int, int], None] | None = None,
) -> Path:
    """Write one looping SMIL-animated ``<path id="shape">`` (plays without script).

    The path's ``d`` is animated through the ``T`` frames with evenly spaced
    ``keyTimes`` and ``calcMode="linear"``, so the browser interpolates between
    frames (frames with equal vertex counts have the same command structure);
    one cycle lasts ``(T - 1) / fps`` seconds and repeats indefinitely.

    Parameters
    ----------
    path : str or path-like
        Output file.
    frames : sequence of sequence of (N_c, 2) array_like
        ``T`` frames, y up, in display order.
    holes : sequence of bool
        One flag per contour.
    ts : (T,) array_like
        Morph time of each frame.
    options : RenderOptions, optional
    progress : callable, optional
        ``progress(done, total)`` after each frame.

    Returns
    -------
    Path
        The written file.
    """
    check_output_path(path)
    checked, _ = as_frames(frames, holes)
    as_times(ts, len(checked))
    view = view_transform(checked, options)
    n = len(checked)
    width, height = options.size
    with atomic_path(path) as tmp:
        values = []
        for i, frame in enumerate(checked):
            values.append(path_data(frame, view))
            if progress is not None:
                progress(i + 1, n)
        key_times = ";".join(f"{k:.6g}" for k in np.linspace(0.0, 1.0, n)) if n > 1 else "0"
        dur = (n - 1) / options.fps if n > 1 else 1.0 / options.fps
        lines = _svg_open(width, height, options)
        lines += [
            f'<path id="shape" {_paint_attrs(options)} d="{values[0]}">',
            f'<animate attributeName="d" dur="{dur:.6g}s" repeatCount="indefinite" calcMode="linear" '
            f'keyTimes="{key_times}" values="{";".join(values)}"/>',
            "</path>",
            "</svg>",
            "",
        ]
        tmp.write_text("\n".join(lines), encoding="utf-8")
    return Path(path)

