"""SVG lengths, transforms and viewports, as 3 x 3 matrices acting on column vectors ``(x, y, 1)``.

Lengths are in user units (CSS px); ``em`` and ``ex`` take the CSS default
font size of 16 px, since text is not read.  A malformed transform is
reported as None, for the caller to ignore (as browsers do) and say so.
"""

from __future__ import annotations

import functools
import math
import re
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from shapemorph.io.svg_document import Node

__all__ = ["parse_length", "parse_transform", "parse_viewbox", "root_frame", "viewbox_transform"]

_NUMBER = r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?"
_UNITS = {"": 1.0, "px": 1.0, "pt": 4.0 / 3.0, "pc": 16.0, "mm": 96.0 / 25.4, "cm": 96.0 / 2.54,
          "in": 96.0, "q": 96.0 / 101.6, "em": 16.0, "rem": 16.0, "ex": 8.0}
_LENGTH = re.compile(rf"\s*({_NUMBER})\s*([a-zA-Z]*|%)\s*")


@functools.lru_cache(maxsize=4096)
def parse_length(value: str | None, reference: float = 100.0, default: float | None = None) -> float | None:
    """A length in user units (CSS px); percentages of ``reference``; ``default`` if unusable."""
    if value is None:
        return default
    m = _LENGTH.fullmatch(str(value))
    if not m:
        return default
    x, unit = float(m.group(1)), m.group(2).lower()
    if unit == "%":
        out = x / 100.0 * reference
    elif unit in _UNITS:
        out = x * _UNITS[unit]
    else:
        return default
    return out if math.isfinite(out) else default


_TRANSFORM = re.compile(r"\s*(matrix|translate|scale|rotate|skewX|skewY)\s*\(([^)]*)\)\s*,?", re.I)


def parse_transform(text: str | None) -> np.ndarray | None:
    """The 3x3 matrix of an SVG ``transform`` list; None if it is malformed."""
    out = np.eye(3)
    if text is None or not text.strip():
        return out
    pos = 0
    while pos < len(text):
        m = _TRANSFORM.match(text, pos)
        if m is None:
            return None if text[pos:].strip() else out
        pos = m.end()
        try:
            args = [float(a) for a in re.findall(_NUMBER, m.group(2))]
        except ValueError:
            return None
        op = _transform_op(m.group(1).lower(), args)
        if op is None:
            return None
        with np.errstate(all="ignore"):  # a product out of range is caught where the coordinates are checked
            out = out @ op
    return out


def _transform_op(name: str, a: list[float]) -> np.ndarray | None:
    n = len(a)
    if name == "matrix" and n == 6:
        return np.array([[a[0], a[2], a[4]], [a[1], a[3], a[5]], [0, 0, 1.0]])
    if name == "translate" and n in (1, 2):
        return np.array([[1, 0, a[0]], [0, 1, a[1] if n == 2 else 0.0], [0, 0, 1.0]])
    if name == "scale" and n in (1, 2):
        return np.diag([a[0], a[1] if n == 2 else a[0], 1.0])
    if name == "rotate" and n in (1, 3):
        r = math.radians(a[0])
        c, s = math.cos(r), math.sin(r)
        rot = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])
        if n == 3:
            t, back = np.eye(3), np.eye(3)
            t[:2, 2], back[:2, 2] = a[1:], [-a[1], -a[2]]
            return t @ rot @ back
        return rot
    if name == "skewx" and n == 1:
        return np.array([[1, math.tan(math.radians(a[0])), 0], [0, 1, 0], [0, 0, 1.0]])
    if name == "skewy" and n == 1:
        return np.array([[1, 0, 0], [math.tan(math.radians(a[0])), 1, 0], [0, 0, 1.0]])
    return None


_ALIGN = re.compile(r"\s*(?:defer\s+)?(none|x(Min|Mid|Max)Y(Min|Mid|Max))\s*(meet|slice)?\s*$")


def parse_viewbox(text: str | None) -> tuple[float, float, float, float] | None:
    """``(min_x, min_y, width, height)`` of a ``viewBox``; None if absent or unusable."""
    if not text:
        return None
    try:
        values = [float(v) for v in re.split(r"[\s,]+", text.strip())]
    except ValueError:
        return None
    if len(values) != 4 or not all(map(math.isfinite, values)) or values[2] <= 0 or values[3] <= 0:
        return None
    return values[0], values[1], values[2], values[3]


def viewbox_transform(
    viewbox: tuple[float, float, float, float], x: float, y: float, width: float, height: float,
    aspect: str | None = None,
) -> np.ndarray:
    """The matrix mapping ``viewbox`` into the viewport ``(x, y, width, height)`` by ``preserveAspectRatio``."""
    vx, vy, vw, vh = viewbox
    sx, sy = width / vw, height / vh
    m = _ALIGN.match(aspect or "xMidYMid meet")
    m = m or _ALIGN.match("xMidYMid meet")
    tx, ty = x - vx * sx, y - vy * sy
    if m.group(1) != "none":
        s = max(sx, sy) if m.group(4) == "slice" else min(sx, sy)
        free_x, free_y = width - vw * s, height - vh * s
        fx = {"Min": 0.0, "Mid": 0.5, "Max": 1.0}[m.group(2)]
        fy = {"Min": 0.0, "Mid": 0.5, "Max": 1.0}[m.group(3)]
        sx = sy = s
        tx, ty = x + fx * free_x - vx * s, y + fy * free_y - vy * s
    return np.array([[sx, 0.0, tx], [0.0, sy, ty], [0.0, 0.0, 1.0]])


def root_frame(root: Node) -> tuple[np.ndarray, tuple[float, float]]:
    """The matrix from the root's user units to the output frame (viewport px, y up), and the user-unit size."""
    vb = parse_viewbox(root.attrib.get("viewBox"))

    def size(name: str, k: int) -> float | None:
        value = root.attrib.get(name, "").strip()
        if not value or value.endswith("%"):
            return None
        out = parse_length(value)
        return out if out is not None and out > 0 else None

    w, h = size("width", 2), size("height", 3)
    if vb is not None:
        if w is None and h is None:
            w, h = vb[2], vb[3]
        elif w is None:
            w = h * vb[2] / vb[3]
        elif h is None:
            h = w * vb[3] / vb[2]
        matrix = viewbox_transform(vb, 0.0, 0.0, w, h, root.attrib.get("preserveAspectRatio"))
        ref = (vb[2], vb[3])
    else:
        matrix = np.eye(3)
        ref = (w or 100.0, h or 100.0)
    flip = np.array([[1.0, 0.0, 0.0], [0.0, -1.0, h or 0.0], [0.0, 0.0, 1.0]])
    return flip @ matrix, ref
