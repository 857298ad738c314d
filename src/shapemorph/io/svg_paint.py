"""SVG paints as one colour each: plain colours, ``currentColor``, gradients and patterns, and opacities.

A shape carries one fill and one stroke colour (:class:`~shapemorph.shape.Paint`),
so a paint server becomes a single colour: a gradient the mean of its stop
colours (its stops may come from another gradient through ``href``), a
pattern its fallback colour or grey.  A reference to nothing falls back to
the colour given after it, else to no paint, as browsers do.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable

import numpy as np

from shapemorph.io.svg_color import RGBA, parse_color
from shapemorph.io.svg_document import Node
from shapemorph.io.svg_style import parse_declarations

__all__ = ["opacity", "resolve_paint", "rgba_or"]

_BLACK = (0.0, 0.0, 0.0, 1.0)


def resolve_paint(value: str, current: RGBA, ids: dict[str, Node], note: Callable[[str], None]) -> RGBA | None:
    """The colour of a ``fill`` or ``stroke`` value; None for ``none``.

    ``current`` is the ``color`` in force; ``ids`` the document's elements
    by id; ``note`` receives what the user should know (a pattern drawn grey).
    """
    parsed = parse_color(value, current)
    if isinstance(parsed, str) and parsed.lower().startswith("url("):
        ref, _, fallback = parsed.partition(")")
        server = ids.get(ref[4:].strip().strip("'\"").lstrip("#"))
        colour = _server_colour(server, ids) if server is not None else None
        if colour is not None:
            return colour
        if fallback.strip():
            return rgba_or(parse_color(fallback.strip(), current), None)
        if server is not None and server.tag == "pattern":
            ident = server.attrib.get("id", "")
            note(f"the pattern '{ident}' is drawn as grey")
            return (0.5, 0.5, 0.5, 1.0)
        return None
    return rgba_or(parsed, _BLACK)


def _server_colour(server: Node | None, ids: dict[str, Node]) -> RGBA | None:
    """The mean colour of a gradient's stops (following ``href`` to the gradient that holds them)."""
    for _ in range(10):
        if server is None or server.tag not in ("linearGradient", "radialGradient"):
            return None
        stops = [c for c in server.children if c.tag == "stop"]
        if stops:
            colours = [_stop_colour(s) for s in stops]
            return tuple(float(np.mean([c[k] for c in colours])) for k in range(4))
        server = ids.get(server.attrib.get("href", "").strip().lstrip("#"))
    return None


def _stop_colour(stop: Node) -> RGBA:
    values = {k: v for k, v in stop.attrib.items() if k in ("stop-color", "stop-opacity")}
    for name, value, _ in parse_declarations(stop.attrib.get("style", ""), names=("stop-color", "stop-opacity")):
        values[name] = value
    colour = rgba_or(parse_color(values.get("stop-color", "black")), _BLACK)
    return (*colour[:3], colour[3] * opacity(values.get("stop-opacity", "1")))


def rgba_or(parsed, default: RGBA | None) -> RGBA | None:
    """A parsed colour; ``default`` for one that is not a colour; None for ``none``."""
    if parsed is None:
        return None
    return parsed if isinstance(parsed, tuple) else default


@functools.lru_cache(maxsize=256)  # once per distinct text: every element of a drawing asks
def opacity(value: str) -> float:
    """An opacity value (number or percentage) clamped to [0, 1]; 1 if unusable."""
    text = value.strip()
    try:
        x = float(text[:-1]) / 100.0 if text.endswith("%") else float(text)
    except ValueError:
        return 1.0
    return min(max(x, 0.0), 1.0) if math.isfinite(x) else 1.0
