"""The rasteriser behind the GIF, APNG, MP4 and PNG outputs: exact-area antialiased scanlines.

Each layer of :mod:`~shapemorph.io.style` is filled with the nonzero rule
and its outline (or, for open curves, the curve itself) stroked with round
joins and caps, composited in drawing order over the background; contours
that have shrunk to a point are not drawn.
"""

from __future__ import annotations

import dataclasses
from types import ModuleType
from collections.abc import Callable, Sequence

import numpy as np

from shapemorph.errors import import_optional
from shapemorph.io.colour import as_rgba
from shapemorph.io.render import RenderOptions
from shapemorph.io.style import Plan, layer_contours, layer_style, plan
from shapemorph.io.view import ViewTransform
from shapemorph.shape import Shape

__all__ = ["render_frame", "render_frames"]

# Antialiasing: coverage is exact along each scanline and sampled on this many
# scanlines per pixel row, so near-horizontal edges get 17 grey levels.
_SUBSCANLINES = 16


def import_pil(purpose: str = "Rendering frames to images", extra: str = "raster") -> ModuleType:
    """Pillow's ``PIL.Image``, or a one-line error naming the extra that brings it."""
    return import_optional("PIL.Image", "pillow", extra, purpose)


def _polygon_edges(polygons: Sequence[np.ndarray]) -> np.ndarray:
    """``(E, 4)`` edges ``(x0, y0, x1, y1)`` of closed polygons in pixel coordinates."""
    return np.concatenate([np.hstack([p, np.roll(p, -1, axis=0)]) for p in polygons])


def _coverage(edges: np.ndarray, width: int, height: int, rule: str) -> np.ndarray:
    """Fraction of each pixel inside the closed edge set, as a ``(height, width)`` array.

    A scanline rasteriser: every sub-scanline (``_SUBSCANLINES`` per row,
    sampled at their centres) is cut at its crossings with the edges, the
    inside spans follow from the fill rule (``"evenodd"`` or ``"nonzero"``),
    and each span adds its exact horizontal overlap with every pixel it
    touches (a difference array integrated by a cumulative sum).  Vectorised
    over all edges and scanlines of a frame.
    """
    s = _SUBSCANLINES
    x0, y0, x1, y1 = edges.T
    lo, hi = np.minimum(y0, y1), np.maximum(y0, y1)
    # Sub-scanline k sits at y = (k + 0.5) / s; an edge owns those in [lo, hi).
    k_first = np.clip(np.ceil(lo * s - 0.5), 0, height * s).astype(np.int64)
    k_stop = np.clip(np.ceil(hi * s - 0.5), 0, height * s).astype(np.int64)
    counts = k_stop - k_first
    total = int(counts.sum())
    if total == 0:
        return np.zeros((height, width))
    edge = np.repeat(np.arange(edges.shape[0]), counts)
    k = k_first[edge] + (np.arange(total) - np.repeat(np.cumsum(counts) - counts, counts))
    y = (k + 0.5) / s
    xa, ya, xb, yb = x0[edge], y0[edge], x1[edge], y1[edge]
    x = xa + (y - ya) * (xb - xa) / (yb - ya)
    order = np.lexsort((x, k))
    k, x = k[order], x[order]
    if rule == "evenodd":
        start, stop = x[0::2], x[1::2]
        rows = k[0::2] // s
    else:
        winding = np.cumsum(np.where(yb > ya, 1, -1)[order])
        inside = np.flatnonzero(winding[:-1] != 0)  # every row ends at winding 0
        start, stop, rows = x[inside], x[inside + 1], k[inside] // s
    start = np.clip(start, 0.0, width)
    stop = np.clip(stop, 0.0, width)
    flat = np.zeros(height * (width + 2))
    stride = width + 2
    for xs, sign in ((start, 1.0), (stop, -1.0)):
        col = np.floor(xs).astype(np.int64)
        frac = xs - col
        base = rows * stride + col
        flat += np.bincount(base, sign * (1.0 - frac), minlength=flat.size)
        flat += np.bincount(base + 1, sign * frac, minlength=flat.size)
    cover = np.cumsum(flat.reshape(height, stride), axis=1) / s
    return np.clip(cover[:, :width], 0.0, 1.0)


def _stroke_edges(lines: Sequence[np.ndarray], closed: bool, width_px: float) -> np.ndarray:
    """Edges of a round-joined, round-capped band of width ``width_px`` along polylines (fill with nonzero)."""
    hw = 0.5 * width_px
    n_join = int(np.clip(np.ceil(np.pi * width_px), 8, 64))
    ang = np.linspace(0.0, 2.0 * np.pi, n_join, endpoint=False)
    disc = hw * np.c_[np.cos(ang), np.sin(ang)]
    parts = []
    for p in lines:
        q = np.roll(p, -1, axis=0)
        if not closed:
            p, q = p[:-1], q[:-1]
        d = q - p
        length = np.hypot(d[:, 0], d[:, 1])
        keep = length > 0
        p, q, d, length = p[keep], q[keep], d[keep], length[keep]
        n = np.c_[-d[:, 1], d[:, 0]] * (hw / length)[:, None]
        # Same orientation as the join discs, so the nonzero rule unites them instead of cancelling.
        quad = np.stack([p - n, q - n, q + n, p + n], axis=1)
        parts.append(np.concatenate([quad, np.roll(quad, -1, axis=1)], axis=2).reshape(-1, 4))
    for p in lines:  # a disc at every vertex: the joins, and the caps of open curves
        joins = p[:, None, :] + disc[None, :, :]
        parts.append(np.concatenate([joins, np.roll(joins, -1, axis=1)], axis=2).reshape(-1, 4))
    return np.concatenate(parts)


def _over(dst_rgb: np.ndarray, dst_a: np.ndarray, colour: tuple[float, float, float, float], cover: np.ndarray):
    """Composite a flat RGBA colour (floats) with coverage ``cover`` over premultiplied ``dst`` (float32)."""
    a = cover.astype(np.float32) * np.float32(colour[3])
    keep = 1.0 - a
    rgb = np.asarray(colour[:3], dtype=np.float32)
    return dst_rgb * keep[..., None] + a[..., None] * rgb, dst_a * keep + a


def render_frame(
    shape: Shape,
    drawing: Plan,
    options: RenderOptions,
    *,
    background: str | None = None,
):  # noqa: ANN201 - PIL.Image.Image, imported lazily
    """Rasterise one frame, antialiased, into an RGBA image.

    Every layer is filled with the nonzero rule (holes stay empty, parts
    that overlap stay filled) and stroked with round joins and caps.
    Coverage is exact along scanlines and averaged over 16 scanlines per
    pixel row.

    Parameters
    ----------
    shape : Shape
        The frame, y up (one of the frames ``drawing`` was planned for).
    drawing : Plan
        Framing and layers, normally shared by all frames of the animation
        (:func:`~shapemorph.io.style.plan`).
    options : RenderOptions
    background : str, optional
        Override ``options.background`` (e.g. ``"white"`` for formats without alpha).

    Returns
    -------
    PIL.Image.Image
        Mode ``"RGBA"``, size ``drawing.view.size``.
    """
    Image = import_pil()
    view = drawing.view
    width, height = view.size
    bg = as_rgba(background or options.background, name="background", allow_transparent=True)
    alpha = np.full((height, width), bg[3], dtype=np.float32)
    rgb = np.broadcast_to(np.asarray(bg[:3], dtype=np.float32) * np.float32(bg[3]), (height, width, 3))
    for layer in drawing.layers:
        style = layer_style(layer, shape, options, view.scale, drawing.scan)
        polys = [view.apply(c) for c in layer_contours(layer, shape, drawing.scan)]  # points left out
        if not polys:
            continue
        if style.fill is not None:
            rgb, alpha = _over(rgb, alpha, style.fill, _coverage(_polygon_edges(polys), width, height, "nonzero"))
        if style.stroke is not None:
            band = _stroke_edges(polys, layer.filled, style.stroke_width)
            rgb, alpha = _over(rgb, alpha, style.stroke, _coverage(band, width, height, "nonzero"))
    if bg[3] == 1.0:
        straight = rgb  # opaque everywhere: premultiplied is straight
    else:
        straight = np.zeros((height, width, 3), dtype=np.float32)
        np.divide(rgb, alpha[..., None], out=straight, where=alpha[..., None] > 0)
    out = np.empty((height, width, 4), dtype=np.uint8)
    out[..., :3] = np.rint(np.clip(straight, 0.0, 1.0) * 255.0)
    out[..., 3] = np.rint(np.clip(alpha, 0.0, 1.0) * 255.0)
    return Image.frombytes("RGBA", (width, height), out.tobytes())


def render_frames(
    shapes: Sequence[Shape],
    options: RenderOptions = RenderOptions(),
    *,
    view: ViewTransform | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> list:
    """Rasterise all frames with the same framing.

    Parameters
    ----------
    shapes : sequence of Shape
        ``T`` frames, y up.
    options : RenderOptions, optional
    view : ViewTransform, optional
        The framing; by default the one that fits all ``shapes``.  Pass the
        animation's framing to render a single frame exactly as it appears in it.
    progress : callable, optional
        Called as ``progress(done, total)`` after each frame.

    Returns
    -------
    list of PIL.Image.Image
        ``T`` RGBA images of ``options.size``.

    Raises
    ------
    InvalidShapeError
        See :func:`~shapemorph.io.frames.scan_frames`.
    """
    drawing = plan(shapes, np.zeros(len(shapes)), options)
    if view is not None:
        drawing = dataclasses.replace(drawing, view=view)
    images = []
    for i, shape in enumerate(shapes):
        images.append(render_frame(shape, drawing, options))
        if progress is not None:
            progress(i + 1, len(shapes))
    return images
