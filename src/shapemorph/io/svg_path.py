"""SVG geometry in an element's own frame: path data and the basic shapes, as chains of curves.

Every outline comes back as subpaths, each a chain of pieces end to end
(``(K, 4, 2)`` arrays of cubic Béziers, or
:class:`~shapemorph.geometry.curves.EllipticalArc` for arcs), with whether
the data closed it (``Z``; basic shapes other than ``line`` and
``polyline`` are closed).  Lines and quadratics become cubics exactly.

Path data is parsed in full, by the grammar of SVG 2; anything malformed is
an error (:class:`PathDataError`, naming the character) rather than being
cut short silently as browsers do.  An arc whose radii are zero is a line;
radii too small for the end points are scaled up, as the specification says.
"""

from __future__ import annotations

import math
import re

import numpy as np

from shapemorph.geometry.curves import EllipticalArc, line_cubics
from shapemorph.io.number_scan import PATH_ARGS

__all__ = ["PathDataError", "arc_piece", "basic_shape", "parse_path", "parse_points", "points_shape"]

_NUM = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?")
_WSP = re.compile(r"[ \t\r\n\f]*,?[ \t\r\n\f]*")
_LEAD = re.compile(r"[ \t\r\n\f]*")
_COMMANDS = frozenset("MmLlHhVvCcSsQqTtAaZz")
_N = r"((?>[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?))[ \t\r\n\f]*,?[ \t\r\n\f]*"
_F = r"([01])[ \t\r\n\f]*,?[ \t\r\n\f]*"
# One argument group of each command in one match (the arc's flags are single characters).
_GROUP = {cmd: re.compile(_N * k if cmd != "A" else _N * 3 + _F * 2 + _N * 2) for cmd, k in PATH_ARGS.items() if k}

Subpaths = tuple[list[list[object]], list[bool]]


class PathDataError(ValueError):
    """Malformed path or points data; the message says what and where."""


class _Builder:
    """Collects subpaths, keeping consecutive cubic segments in one list until an arc or the end."""

    def __init__(self) -> None:
        self.subpaths: list[list[object]] = []
        self.closed: list[bool] = []
        self.run: list[tuple[float, ...]] = []

    def begin(self) -> None:
        self.flush()
        self.subpaths.append([])
        self.closed.append(False)

    def flush(self) -> None:
        if self.run:
            self.subpaths[-1].append(np.array(self.run, dtype=np.float64).reshape(-1, 4, 2))
            self.run = []

    def cubic(self, *xy: float) -> None:
        self.run.append(xy)

    def line(self, x0: float, y0: float, x1: float, y1: float) -> None:
        if x0 != x1 or y0 != y1:
            dx, dy = (x1 - x0) / 3.0, (y1 - y0) / 3.0
            self.run.append((x0, y0, x0 + dx, y0 + dy, x1 - dx, y1 - dy, x1, y1))

    def arc(self, piece: object) -> None:
        self.flush()
        self.subpaths[-1].append(piece)

    def result(self) -> Subpaths:
        self.flush()
        keep = [k for k, s in enumerate(self.subpaths) if s]
        return [self.subpaths[k] for k in keep], [self.closed[k] for k in keep]


def parse_path(d: str) -> Subpaths:
    """The subpaths of SVG path data ``d``, and whether each is closed with ``Z``.

    Raises
    ------
    PathDataError
        If the data is malformed or holds a number out of the float range.
    """
    n = len(d)
    pos = _LEAD.match(d).end()
    out = _Builder()
    if pos == n:
        return out.result()
    if d[pos] not in "Mm":
        raise PathDataError(f"it must start with a moveto (M), found {d[pos]!r}")
    x = y = sx = sy = 0.0
    cx = cy = 0.0  # the last control point, for S and T
    last = ""
    started = False
    while pos < n:
        letter = d[pos]
        if letter not in _COMMANDS:
            raise PathDataError(f"unexpected {letter!r} at character {pos}")
        cmd, rel = letter.upper(), letter.islower()
        pos = _LEAD.match(d, pos + 1).end()
        if cmd == "Z":
            if started:
                out.line(x, y, sx, sy)
                out.closed[-1] = True
            x, y, last, started = sx, sy, "Z", False
            continue
        first = True
        while True:
            if pos < n and d[pos].isalpha() and d[pos] not in "eE":
                raise PathDataError(f"unexpected {d[pos]!r} at character {pos}")
            m = _GROUP[cmd].match(d, pos)
            if m is None:
                _group(d, pos, cmd)  # raises, saying where
            args, pos = [float(v) for v in m.groups()], m.end()
            if not all(map(math.isfinite, args)):
                _group(d, pos - (m.end() - m.start()), cmd)
            ox, oy = (x, y) if rel else (0.0, 0.0)
            if cmd == "M" and first:
                x, y = args[0] + ox, args[1] + oy
                sx, sy = x, y
                out.begin()
                started = True
                last = "M"
            else:
                if not started:  # a drawing command after Z starts a subpath where the last one began
                    out.begin()
                    started = True
                kind = "L" if cmd == "M" else cmd
                x, y, cx, cy = _segment(out, kind, args, x, y, ox, oy, cx, cy, last)
                last = kind
            first = False
            if pos >= n or d[pos] in _COMMANDS:
                break
    return out.result()


def _group(d: str, pos: int, cmd: str) -> tuple[list[float], int]:
    """One group of arguments of ``cmd`` from ``pos``, and the position after it."""
    args = []
    for i in range(PATH_ARGS[cmd]):
        if cmd == "A" and i in (3, 4):
            if pos < len(d) and d[pos] in "01":
                args.append(float(d[pos]))
                pos += 1
            else:
                raise PathDataError(f"bad arc flag at character {pos} (expected 0 or 1)")
        else:
            m = _NUM.match(d, pos)
            if m is None:
                found = repr(d[pos]) if pos < len(d) else "the end of the data"
                raise PathDataError(f"expected a number for {cmd} at character {pos}, found {found}")
            value = float(m.group())
            if not math.isfinite(value):
                raise PathDataError(f"number out of range at character {pos}")
            args.append(value)
            pos = m.end()
        pos = _WSP.match(d, pos).end()
    return args, pos


def _segment(out: _Builder, cmd: str, a: list[float], x: float, y: float, ox: float, oy: float,
             cx: float, cy: float, last: str) -> tuple[float, float, float, float]:
    """Append one segment; the new current point and last control point."""
    if cmd == "L":
        nx, ny = a[0] + ox, a[1] + oy
        out.line(x, y, nx, ny)
        return nx, ny, nx, ny
    if cmd == "H":
        nx = a[0] + ox
        out.line(x, y, nx, y)
        return nx, y, nx, y
    if cmd == "V":
        ny = a[0] + oy
        out.line(x, y, x, ny)
        return x, ny, x, ny
    if cmd in ("C", "S"):
        if cmd == "C":
            x1, y1, rest = a[0] + ox, a[1] + oy, a[2:]
        else:
            x1, y1 = (2 * x - cx, 2 * y - cy) if last in ("C", "S") else (x, y)
            rest = a
        x2, y2, nx, ny = rest[0] + ox, rest[1] + oy, rest[2] + ox, rest[3] + oy
        out.cubic(x, y, x1, y1, x2, y2, nx, ny)
        return nx, ny, x2, y2
    if cmd in ("Q", "T"):
        if cmd == "Q":
            qx, qy, nx, ny = a[0] + ox, a[1] + oy, a[2] + ox, a[3] + oy
        else:
            qx, qy = (2 * x - cx, 2 * y - cy) if last in ("Q", "T") else (x, y)
            nx, ny = a[0] + ox, a[1] + oy
        out.cubic(x, y, x + 2 / 3 * (qx - x), y + 2 / 3 * (qy - y), nx + 2 / 3 * (qx - nx),
                  ny + 2 / 3 * (qy - ny), nx, ny)
        return nx, ny, qx, qy
    # "A"
    nx, ny = a[5] + ox, a[6] + oy
    piece = arc_piece(x, y, a[0], a[1], a[2], bool(a[3]), bool(a[4]), nx, ny)
    if piece is None:
        out.line(x, y, nx, ny)
    elif piece is not _SKIP:
        out.arc(piece)
    return nx, ny, nx, ny


_SKIP = object()


def arc_piece(x1: float, y1: float, rx: float, ry: float, angle_deg: float, large: bool, sweep: bool,
              x2: float, y2: float) -> EllipticalArc | None | object:
    """The arc of an SVG ``A`` command in centre form (SVG 2, appendix B.2.4).

    Returns None when the arc is a straight line (a zero radius), and a
    sentinel to skip it when its ends coincide.
    """
    if x1 == x2 and y1 == y2:
        return _SKIP
    rx, ry = abs(rx), abs(ry)
    if rx == 0 or ry == 0:
        return None
    try:
        return _centre_form(x1, y1, rx, ry, angle_deg, large, sweep, x2, y2)
    except (OverflowError, ZeroDivisionError, ValueError):  # radii out of all proportion: a straight line
        return None


def _centre_form(x1, y1, rx, ry, angle_deg, large, sweep, x2, y2) -> EllipticalArc | None:
    """:func:`arc_piece` for nonzero radii and distinct ends."""
    # Work in units of the largest length, so that no square over- or underflows.
    unit = max(rx, ry, abs(x1 - x2), abs(y1 - y2))
    phi = math.radians(angle_deg % 360.0)
    cos, sin = math.cos(phi), math.sin(phi)
    dx, dy = (x1 - x2) / 2 / unit, (y1 - y2) / 2 / unit
    x1p, y1p = cos * dx + sin * dy, -sin * dx + cos * dy
    rxu, ryu = rx / unit, ry / unit
    root = math.hypot(x1p / rxu, y1p / ryu)  # the square root of lambda: too-small radii grow by it
    if root > 1:
        rxu, ryu = rxu * root, ryu * root
    num = (rxu * ryu) ** 2 - (rxu * y1p) ** 2 - (ryu * x1p) ** 2
    den = (rxu * y1p) ** 2 + (ryu * x1p) ** 2
    coef = math.sqrt(max(0.0, num / den)) if den > 0 else 0.0
    if large == sweep:
        coef = -coef
    cxp, cyp = coef * rxu * y1p / ryu, -coef * ryu * x1p / rxu
    center = np.array([cos * cxp - sin * cyp, sin * cxp + cos * cyp]) * unit + [(x1 + x2) / 2, (y1 + y2) / 2]
    t0 = math.atan2((y1p - cyp) / ryu, (x1p - cxp) / rxu)
    t1 = math.atan2((-y1p - cyp) / ryu, (-x1p - cxp) / rxu)
    delta = t1 - t0
    if sweep and delta <= 0:
        delta += 2 * math.pi
    elif not sweep and delta >= 0:
        delta -= 2 * math.pi
    rx_, ry_ = rxu * unit, ryu * unit
    u = np.array([rx_ * cos, rx_ * sin])
    v = np.array([-ry_ * sin, ry_ * cos])
    if not (np.isfinite(center).all() and np.isfinite(u).all() and np.isfinite(v).all()):
        return None
    return EllipticalArc(center, u, v, t0, delta, np.array([x1, y1]), np.array([x2, y2]))


def parse_points(text: str) -> np.ndarray:
    """The ``(N, 2)`` points of a ``points`` attribute.

    Raises
    ------
    PathDataError
        If a token is not a number, is out of range, or the count is odd.
    """
    tokens = [t for t in re.split(r"[\s,]+", text.strip()) if t]
    for t in tokens:
        if not _NUM.fullmatch(t):
            raise PathDataError(f"{t[:20]!r} is not a number")
    values = np.array([float(t) for t in tokens], dtype=np.float64)
    if not np.isfinite(values).all():
        bad = tokens[int(np.argmax(~np.isfinite(values)))]
        raise PathDataError(f"{bad[:20]!r} is out of range")
    if len(tokens) % 2:
        raise PathDataError("it holds an odd number of coordinates")
    return values.reshape(-1, 2)


def points_shape(points: np.ndarray, closed: bool) -> Subpaths | None:
    """The outline of a ``polygon`` (closed) or ``polyline`` through ``points``; None if under 2 points."""
    if len(points) < 2:
        return None
    if closed and np.any(points[-1] != points[0]):
        points = np.concatenate([points, points[:1]])
    keep = np.concatenate([[True], np.any(np.diff(points, axis=0) != 0, axis=1)])
    points = points[keep]
    if len(points) < 2:
        return None
    return [[line_cubics(points)]], [closed]


def basic_shape(tag: str, get) -> Subpaths | None:
    """The outline of a ``rect``, ``circle``, ``ellipse``, ``line``, ``polyline`` or ``polygon``.

    ``get(name, axis)`` gives an attribute as a length in user units (None
    if absent or unusable); ``axis`` is ``"x"``, ``"y"`` or ``"xy"`` for
    percentages.  Returns None if the shape draws nothing (a zero size).
    """
    if tag == "rect":
        x, y = get("x", "x") or 0.0, get("y", "y") or 0.0
        w, h = get("width", "x") or 0.0, get("height", "y") or 0.0
        if w <= 0 or h <= 0:
            return None
        rx, ry = get("rx", "x"), get("ry", "y")
        rx = None if rx is not None and rx < 0 else rx
        ry = None if ry is not None and ry < 0 else ry
        rx, ry = (rx if rx is not None else ry) or 0.0, (ry if ry is not None else rx) or 0.0
        rx, ry = min(rx, w / 2), min(ry, h / 2)
        if rx == 0 or ry == 0:
            # As line_cubics(corners), in plain floats (a drawing may hold 100,000 rectangles),
            # made into one array from a flat list (a nested one costs numpy several times more).
            corners = [(x, y), (x + w, y), (x + w, y + h), (x, y + h), (x, y)]
            flat: list[float] = []
            for (x0, y0), (x1, y1) in zip(corners, corners[1:]):
                tx, ty = (x1 - x0) / 3.0, (y1 - y0) / 3.0
                flat += (x0, y0, x0 + tx, y0 + ty, x1 - tx, y1 - ty, x1, y1)
            return [[np.array(flat, dtype=np.float64).reshape(4, 4, 2)]], [True]
        return parse_path(f"M{x + rx!r},{y!r} H{x + w - rx!r} A{rx!r},{ry!r} 0 0 1 {x + w!r},{y + ry!r} "
                          f"V{y + h - ry!r} A{rx!r},{ry!r} 0 0 1 {x + w - rx!r},{y + h!r} H{x + rx!r} "
                          f"A{rx!r},{ry!r} 0 0 1 {x!r},{y + h - ry!r} V{y + ry!r} "
                          f"A{rx!r},{ry!r} 0 0 1 {x + rx!r},{y!r} Z")
    if tag in ("circle", "ellipse"):
        cx, cy = get("cx", "x") or 0.0, get("cy", "y") or 0.0
        if tag == "circle":
            rx = ry = get("r", "xy") or 0.0
        else:
            rx, ry = get("rx", "x"), get("ry", "y")
            rx, ry = (rx if rx is not None else ry) or 0.0, (ry if ry is not None else rx) or 0.0
        if rx <= 0 or ry <= 0:
            return None
        # As SVG 2 draws them: four quarter arcs from (cx + rx, cy), their ends exact.
        centre, u, v = np.array([cx, cy]), np.array([rx, 0.0]), np.array([0.0, ry])
        ends = [np.array(p) for p in ((cx + rx, cy), (cx, cy + ry), (cx - rx, cy), (cx, cy - ry), (cx + rx, cy))]
        arcs = [EllipticalArc(centre, u, v, k * math.pi / 2, math.pi / 2, ends[k], ends[k + 1]) for k in range(4)]
        return [arcs], [True]
    if tag == "line":
        pts = np.array([[get("x1", "x") or 0.0, get("y1", "y") or 0.0],
                        [get("x2", "x") or 0.0, get("y2", "y") or 0.0]])
        if np.all(pts[0] == pts[1]):
            return None
        return [[line_cubics(pts)]], [False]
    return None
