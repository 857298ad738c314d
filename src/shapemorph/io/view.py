"""Framing: the map from the shapes' y-up coordinates to picture pixels.

This is where frames are mapped to image coordinates (x right, y down,
origin at the top-left corner of the picture); no other part of the package
sees a y-down axis.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from shapemorph.io.render import RenderOptions
from shapemorph.shape import Shape

__all__ = ["ViewTransform", "view_for_bounds", "view_transform"]


@dataclass(frozen=True)
class ViewTransform:
    """A y-flipping similarity from shape coordinates to pixel coordinates.

    ``u = scale * x + offset_x``, ``v = offset_y - scale * y``: ``(u, v)`` in
    pixels, x to the right, y down, ``(0, 0)`` at the top-left corner of the
    picture (pixel ``(i, j)`` covers ``[i, i+1) x [j, j+1)``).

    Attributes
    ----------
    scale : float
        Pixels per shape unit.
    offset_x, offset_y : float
        Pixel position of the shape-space origin.
    size : (int, int)
        Picture width and height in pixels.
    """

    scale: float
    offset_x: float
    offset_y: float
    size: tuple[int, int]

    def apply(self, points: np.ndarray) -> np.ndarray:
        """Map ``(N, 2)`` shape points to ``(N, 2)`` pixel coordinates."""
        points = np.asarray(points, dtype=np.float64)
        uv = np.empty_like(points)
        uv[..., 0] = self.scale * points[..., 0] + self.offset_x
        uv[..., 1] = self.offset_y - self.scale * points[..., 1]
        return uv


def view_for_bounds(lo: np.ndarray, hi: np.ndarray, options: RenderOptions) -> ViewTransform:
    """The framing that fits the box ``[lo, hi]`` (y up) into the picture, centred, aspect kept.

    Parameters
    ----------
    lo, hi : (2,) array_like
        Lower-left and upper-right corners of everything drawn.
    options : RenderOptions
        ``size`` and ``margin_rel`` are used.
    """
    lo, hi = np.asarray(lo, dtype=np.float64), np.asarray(hi, dtype=np.float64)
    extent = hi - lo
    width, height = options.size
    avail = np.array([width, height], dtype=np.float64) * (1.0 - 2.0 * options.margin_rel)
    with np.errstate(divide="ignore"):
        ratios = np.where(extent > 0, avail / np.where(extent > 0, extent, 1.0), np.inf)
    scale = float(ratios.min()) if np.isfinite(ratios.min()) else 1.0
    centre = 0.5 * (lo + hi)
    return ViewTransform(
        scale=scale,
        offset_x=0.5 * width - scale * float(centre[0]),
        offset_y=0.5 * height + scale * float(centre[1]),
        size=(width, height),
    )


def view_transform(shapes: Iterable[Shape], options: RenderOptions) -> ViewTransform:
    """The framing shared by every frame: the union of all bounds, fit and centred.

    Parameters
    ----------
    shapes : iterable of Shape
        All frames of the animation (pass a single frame to frame it alone).
    options : RenderOptions
        ``size`` and ``margin_rel`` are used.
    """
    boxes = np.array([s.bounds for s in shapes])
    return view_for_bounds(boxes[:, 0].min(axis=0), boxes[:, 1].max(axis=0), options)
