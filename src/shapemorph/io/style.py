"""What is drawn, and with which paint: layers of contours and their per-frame style.

Every writer draws the same thing:

* each closed outer contour with its holes is a *part*, filled with the
  nonzero rule (outer contours counter-clockwise, holes clockwise, see
  :attr:`FrameScan.reverse <shapemorph.io.frames.FrameScan.reverse>`), so
  that two overlapping parts never show their overlap as a hole; parts
  painted alike in every frame are one compound path (one *layer*);
* open curves are stroked, never filled, with round caps and joins;
* a contour that has shrunk to a point in a frame (an appearing or
  vanishing part at its end time, see :meth:`FrameScan.is_point
  <shapemorph.io.frames.FrameScan.is_point>`) is not drawn in it: writers
  of single frames leave it out (:func:`layer_contours`), and animated
  writers, whose paths keep one structure, keep it where nothing shows:
  closed outlines are stroked with butt caps (a closed subpath has no
  ends, so only a point is affected: round caps would show it as a dot),
  and an open curve that becomes a point is a layer of its own, not drawn
  in those frames (:func:`layer_style`).

Paint precedence, for every colour and width: an explicit option of
:class:`~shapemorph.io.render.RenderOptions` > the input's own
:class:`~shapemorph.shape.Paint` (blended from source to target by the
morph) > the default.  Open curves take their colour from the stroke
chain, then the fill chain (``stroke`` option, the curve's stroke, the
curve's fill, ``fill`` option, :data:`~shapemorph.io.render.DEFAULT_FILL`:
``fill`` is the colour of closed parts, so a curve's own colour beats it), and
are always drawn, at :attr:`RenderOptions.default_stroke_width
<shapemorph.io.render.RenderOptions.default_stroke_width>` when no positive
width is given.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from shapemorph.io.colour import as_rgba
from shapemorph.io.frames import FrameScan, scan_frames
from shapemorph.io.render import DEFAULT_FILL, RenderOptions
from shapemorph.io.view import ViewTransform, view_for_bounds
from shapemorph.shape import Shape

__all__ = ["Layer", "Plan", "Style", "layer_contours", "layer_style", "plan", "plan_layers"]

RGBA = tuple[float, float, float, float]


@dataclass(frozen=True)
class Layer:
    """Contours drawn together as one path with one style.

    Attributes
    ----------
    contours : tuple of int
        Contour indices, in drawing order.
    filled : bool
        A fill layer (closed parts, nonzero) or a line layer (open curves).
    lead : int
        The contour whose paint the layer uses (the first outer contour or curve).
    """

    contours: tuple[int, ...]
    filled: bool
    lead: int

    @property
    def cap(self) -> str:
        """The stroke's line cap: ``"round"`` for open curves, ``"butt"`` for closed outlines.

        Closed subpaths have no ends, so their cap only shows where one has
        shrunk to a point, which butt caps do not draw (round caps draw a dot).
        """
        return "butt" if self.filled else "round"


@dataclass(frozen=True)
class Style:
    """How one layer looks in one frame.

    Attributes
    ----------
    fill, stroke : (r, g, b, a) tuple of float in [0, 1], or None
        ``None``: not drawn.
    stroke_width : float
        In pixels; 0 when there is no stroke.
    """

    fill: RGBA | None
    stroke: RGBA | None
    stroke_width: float


@dataclass(frozen=True)
class Plan:
    """Everything a writer needs besides the frames themselves."""

    scan: FrameScan
    view: ViewTransform
    layers: tuple[Layer, ...]


def _option(value: str | None, name: str) -> RGBA | None | bool:
    """The colour of an option: RGBA, ``None`` for ``"none"``, ``False`` when not given."""
    if value is None:
        return False
    if value.strip().lower() == "none":
        return None
    return as_rgba(value, name=name)


def plan_layers(scan: FrameScan, options: RenderOptions) -> tuple[Layer, ...]:
    """Group the contours into layers (neighbouring parts painted alike become one compound path).

    Parameters
    ----------
    scan : FrameScan
    options : RenderOptions
        Options that override the inputs' paints make those paints irrelevant
        to the grouping.

    Returns
    -------
    tuple of Layer
        In drawing order (the order of the contours; neighbouring parts
        painted alike share a layer; an open curve that shrinks to a point
        in some frame is a layer of its own, so that it can be left out of
        those frames).
    """
    fill_fixed = options.fill is not None
    stroke_fixed = options.stroke is not None and options.stroke_width is not None
    runs: list[tuple[tuple, list[int]]] = []
    for k, (hole, closed) in enumerate(zip(scan.holes, scan.closed)):
        if hole:
            continue
        label = scan.paint_class[k]
        key = (closed, None if (fill_fixed or not closed) else label, None if stroke_fixed else label)
        if not closed and scan.points[k]:
            key += (k,)  # merges with nothing
        if runs and runs[-1][0] == key:  # only neighbours merge, so the drawing order is the contours' order
            runs[-1][1].append(k)
        else:
            runs.append((key, [k]))
    layers = []
    for (closed, *_), members in runs:
        contours = []
        for k in members:
            contours.append(k)
            if closed:
                contours += [h for h, p in enumerate(scan.parents) if p == k and scan.holes[h]]
        layers.append(Layer(tuple(contours), closed, members[0]))
    return tuple(layers)


def layer_style(layer: Layer, shape: Shape, options: RenderOptions, scale: float,
                scan: FrameScan | None = None) -> Style:
    """The style of ``layer`` in the frame ``shape`` (precedence: option > input paint > default).

    Parameters
    ----------
    layer : Layer
    shape : Shape
        The frame (its paints).
    options : RenderOptions
    scale : float
        Pixels per shape unit (the inputs' stroke widths are in shape units).
    scan : FrameScan, optional
        The frames' scan: given, a layer of open curves that have all shrunk
        to a point in ``shape`` is not drawn (no stroke, width 0).
    """
    if (scan is not None and not layer.filled
            and all(scan.is_point(shape.contours[k]) for k in layer.contours)):
        return Style(None, None, 0.0)
    paint = shape.paints[layer.lead]
    fill_opt, stroke_opt = _option(options.fill, "fill"), _option(options.stroke, "stroke")
    if options.stroke_width is not None:
        width = float(options.stroke_width)
    elif paint.stroke_width is not None:
        width = float(paint.stroke_width) * scale
    else:
        width = options.default_stroke_width
    if not layer.filled:
        chain = (stroke_opt, paint.stroke, paint.fill, fill_opt, as_rgba(DEFAULT_FILL))
        colour = next(c for c in chain if c is not False and c is not None)
        return Style(None, colour, width if width > 0 else options.default_stroke_width)
    fill = paint.fill if fill_opt is False else fill_opt
    if fill_opt is False and fill is None:
        fill = as_rgba(DEFAULT_FILL)
    stroke = paint.stroke if stroke_opt is False else stroke_opt
    if stroke is None or width <= 0:
        return Style(fill, None, 0.0)
    return Style(fill, stroke, width)


def layer_contours(layer: Layer, shape: Shape, scan: FrameScan, *, points: bool = False) -> list[np.ndarray]:
    """The contours of ``layer`` in ``shape`` that are drawn, each oriented for nonzero filling (y up).

    Contours that have shrunk to a point in ``shape`` are left out, unless
    ``points`` keeps them (animated outputs, which blend one path structure
    from frame to frame; see the module notes for why they do not show).
    """
    return [shape.contours[k][::-1] if scan.reverse[k] else shape.contours[k] for k in layer.contours
            if points or not scan.is_point(shape.contours[k])]


def plan(shapes: Iterable[Shape], ts: ArrayLike, options: RenderOptions) -> Plan:
    """Check the frames (one pass) and decide framing and layers.

    Raises
    ------
    InvalidShapeError
        See :func:`~shapemorph.io.frames.scan_frames`.
    """
    scan = scan_frames(shapes, ts)
    return Plan(scan, view_for_bounds(scan.lo, scan.hi, options), plan_layers(scan, options))
