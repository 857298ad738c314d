"""A keyframe chain's keys and pins in one exact unit frame, and its pins back in the keys' coordinates.

A chain's segment starts on the vertices the previous segment inserted.  Far
off the origin those would keep only the last bits of their positions in the
keys' coordinates and no longer meet the next key's vertices, so the chain
builds every segment in one :class:`~shapemorph.geometry.unit_frame.UnitFrame`
of all its keys (exact both ways on the keys' vertices) and maps its frames
and pins back.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from shapemorph.correspond.pins import Pin
from shapemorph.geometry.unit_frame import UnitFrame
from shapemorph.shape import Shape

__all__ = ["unit_key", "unit_pins", "world_pin"]


def _point(xy: np.ndarray) -> tuple[float, float]:
    return float(xy[0]), float(xy[1])


def unit_key(key: Shape, uf: UnitFrame) -> Shape:
    """A key in the unit frame: its contours and named pin points."""
    if uf.identity:
        return key
    return replace(key.with_contours([uf.to_unit(c) for c in key.contours]),
                   pin_points=tuple((n, _point(uf.to_unit(np.asarray(p)))) for n, p in key.pin_points))


def unit_pins(pins, uf: UnitFrame):
    """One segment's pins in the unit frame; anything that is not a pin is passed on for the morph to refuse."""
    if pins is None or uf.identity:
        return pins
    out = []
    for item in pins:
        if isinstance(item, Pin):
            item = replace(item, source=_point(uf.to_unit(np.asarray(item.source))),
                           target=_point(uf.to_unit(np.asarray(item.target))))
        else:
            try:
                pq = np.array(item, dtype=np.float64)
            except (TypeError, ValueError):
                pq = None
            if pq is not None and pq.shape == (2, 2) and np.isfinite(pq).all():
                item = uf.to_unit(pq)
        out.append(item)
    return out


def world_pin(pin: Pin, uf: UnitFrame) -> Pin:
    """A pin placed in the unit frame, in the keys' coordinates."""
    if uf.identity:
        return pin
    back = lambda xy: _point(uf.from_unit(np.asarray(xy, dtype=np.float64)))  # noqa: E731
    return replace(pin, source=back(pin.source), target=back(pin.target), given_source=back(pin.given_source),
                   given_target=back(pin.given_target))
