"""SVG input, and the curve flattening shared with the font reader.

The file is parsed with svgelements (extra ``svg``), which resolves nested
``transform`` attributes, ``viewBox``/viewport scaling, ``<use>`` and the
basic shapes (``rect`` with rounded corners, ``circle``, ``ellipse``,
``polygon``, ``polyline``, ``line``).  Geometry is taken in each element's
local frame and mapped through its full transform here, so arcs stay exact
under skews and non-uniform scales.

Frame
    The result is in viewport units (CSS px after ``viewBox`` scaling), y up:
    ``y_up = viewport_height - y_svg``.  Nothing else in the package knows
    that SVG is y-down.

Curves
    Every segment becomes one or more cubic Béziers (lines and quadratics
    exactly; elliptical arcs within a quarter of the tolerance), and each
    cubic is sampled uniformly in its parameter with as many points as Wang's
    bound requires for the chord error to stay below the rest of the
    tolerance.  The tolerance is a fraction of the bounding-box diagonal of
    the element (default :data:`~shapemorph.geometry.curves.DEFAULT_TOLERANCE_REL`).

Which element
    By default the filled shape element of largest area (holes subtracted);
    elements filled with pure white count only if nothing else is filled
    (they are usually a background), unfilled ones only if nothing is filled.
    ``element`` picks one by id.  Every subpath of the element becomes a
    contour; subpaths of a filled element are closed (filling closes them),
    those of an unfilled one only where the data says ``Z``.  Holes follow the
    element's ``fill-rule`` (default nonzero).

Pins
    ``<circle>`` elements whose id starts with ``pin-`` are not shapes: their
    centres become the shape's named :attr:`~shapemorph.shape.Shape.pin_points`,
    which a morph pairs by id with those of the other file.

Safety
    Files that declare XML entities (``<!ENTITY``: external entities, the
    "billion laughs") are refused before parsing; nothing is fetched.
    Malformed ``d`` or ``points`` data is an error rather than being cut
    short silently as browsers do.  With ``max_vertices``, a file whose
    ``d`` or ``points`` attribute alone already holds more vertices (segment
    end points, before any curve is flattened) is refused before parsing, in
    time linear in the file size.
"""

from __future__ import annotations

import io
import math
import re
import zlib

from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any
from xml.etree.ElementTree import ParseError

import numpy as np

from shapemorph.errors import InputFileError, MissingDependencyError, VertexLimitError
from shapemorph.geometry.curves import (
    COARSE_TOLERANCE_REL,
    EllipticalArc,
    bbox_diagonal,
    check_tolerance,
    flatten_subpaths,
    line_cubics,
    quadratic_cubics,
)
from shapemorph.shape import Shape
from shapemorph.io.base import MAX_INPUT_BYTES, assemble_shape, check_input_file

__all__ = ["MAX_SUBPATHS", "min_path_vertices", "read_svg"]

#: Most subpaths read from one file (all shape elements together); each costs a few
#: milliseconds to flatten and rank, so this bounds the time at about half a minute.
MAX_SUBPATHS = 10_000
# --------------------------------------------------------------------------
# Path data validation (svgelements silently stops at the first error)
# --------------------------------------------------------------------------

_ARGS = {"M": 2, "L": 2, "H": 1, "V": 1, "C": 6, "S": 4, "Q": 4, "T": 2, "A": 7, "Z": 0}
_NUM = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?")
_WSP = re.compile(r"[ \t\r\n\f]*,?[ \t\r\n\f]*")
_LEAD = re.compile(r"[ \t\r\n\f]*")


def _path_data_error(d: str) -> str | None:
    """What is wrong with SVG path data ``d``, or None if it is well-formed."""
    n = len(d)
    pos = _LEAD.match(d).end()
    if pos == n:
        return None
    if d[pos] not in "Mm":
        return f"it must start with a moveto (M), found {d[pos]!r}"
    while pos < n:
        cmd = d[pos].upper()
        if cmd not in _ARGS:
            return f"unexpected {d[pos]!r} at character {pos}"
        pos = _LEAD.match(d, pos + 1).end()
        if _ARGS[cmd] == 0:
            continue
        # One argument group is required; more may follow without repeating the letter.
        while True:
            if pos < n and d[pos].isalpha() and d[pos] not in "eE":
                return f"unexpected {d[pos]!r} at character {pos}"
            pos, problem = _read_group(d, pos, cmd)
            if problem:
                return problem
            if pos >= n or d[pos].upper() in _ARGS:
                break
    return None


def _read_group(d: str, pos: int, cmd: str) -> tuple[int, str | None]:
    for i in range(_ARGS[cmd]):
        if cmd == "A" and i in (3, 4):
            if pos < len(d) and d[pos] in "01":
                pos += 1
            else:
                return pos, f"bad arc flag at character {pos} (expected 0 or 1)"
        else:
            m = _NUM.match(d, pos)
            if m is None:
                found = repr(d[pos]) if pos < len(d) else "the end of the data"
                return pos, f"expected a number for {cmd} at character {pos}, found {found}"
            if not math.isfinite(float(m.group())):
                return pos, f"number out of range at character {pos}"
            pos = m.end()
        pos = _WSP.match(d, pos).end()
    return pos, None


def _points_error(points: str) -> str | None:
    tokens = [t for t in re.split(r"[\s,]+", points.strip()) if t]
    for t in tokens:
        if not _NUM.fullmatch(t):
            return f"{t[:20]!r} is not a number"
        if not math.isfinite(float(t)):
            return f"{t[:20]!r} is out of range"
    if len(tokens) % 2:
        return "it holds an odd number of coordinates"
    return None


# --------------------------------------------------------------------------
# Reading
# --------------------------------------------------------------------------

def _load_bytes(path: Path) -> bytes:
    check_input_file(path)
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise InputFileError(f"{path}: cannot be read ({exc.strerror or exc})") from None
    if data[:2] == b"\x1f\x8b":
        inflater = zlib.decompressobj(16 + zlib.MAX_WBITS)
        try:
            data = inflater.decompress(data, MAX_INPUT_BYTES + 1)
        except zlib.error as exc:
            raise InputFileError(f"{path}: is a damaged gzip (.svgz) file ({exc})") from None
        if len(data) > MAX_INPUT_BYTES:
            raise InputFileError(f"{path}: decompresses to more than {MAX_INPUT_BYTES // 2**20} MiB")
        if not inflater.eof:
            raise InputFileError(f"{path}: is a truncated gzip (.svgz) file")
    return data


def _decoded(data: bytes) -> bytes | str:
    """The file as ASCII-compatible bytes, or as text if it is UTF-16 or UTF-32."""
    head = data[:4]
    if not (head.startswith((b"\xff\xfe", b"\xfe\xff")) or b"\x00" in head):
        return data
    for codec in ("utf-32", "utf-16") if b"\x00\x00" in head else ("utf-16", "utf-32"):
        try:
            return data.decode(codec)
        except UnicodeDecodeError:
            continue
    return data.decode("utf-16-le", errors="replace")


def _refuse_entities(path: Path, data: bytes | str) -> None:
    found = ("<!ENTITY" if isinstance(data, str) else b"<!ENTITY") in data
    if found:
        raise InputFileError(
            f"{path}: declares XML entities (<!ENTITY ...>); refused for safety "
            "(external entities and entity expansion are not supported)"
        )


_GEOMETRY_ATTRIBUTE = re.compile(rb"""\s(d|points)\s*=\s*(?:"([^"]*)"|'([^']*)')""")


def _byte_table(chars: bytes) -> np.ndarray:
    table = np.zeros(256, dtype=bool)
    table[np.frombuffer(chars, np.uint8)] = True
    table.setflags(write=False)
    return table


_BYTE = {"digit": _byte_table(b"0123456789."), "sign": _byte_table(b"+-"), "exp": _byte_table(b"eE"),
         "command": _byte_table(b"MmLlHhVvCcSsQqTtAaZz")}
# Numbers per segment of each command; a moveto's first pair starts a subpath, no segment.
_COMMAND_ARGS = np.zeros(256, dtype=np.int64)
for _letter, _n in _ARGS.items():
    _COMMAND_ARGS[ord(_letter)] = _COMMAND_ARGS[ord(_letter.lower())] = _n
_COMMAND_ARGS.setflags(write=False)


# Bytes of path data scanned at once: the scan's memory stays a small multiple of this.
_SCAN_CHUNK = 1 << 22


def _number_starts(text: np.ndarray, before: int) -> np.ndarray:
    """Positions where a number starts in path or points data (never more than there are).

    A number starts with a sign not preceded by an exponent letter, or with a
    digit or point not preceded by a digit, point, sign or exponent letter.
    Run-together numbers such as ``1.5.5`` count once, so the count never
    exceeds the true one.  ``before`` is the byte preceding ``text``.
    """
    prev = np.empty_like(text)
    prev[0] = before
    prev[1:] = text[:-1]
    after_exp = _BYTE["exp"][prev]
    in_number = _BYTE["digit"][prev] | _BYTE["sign"][prev] | after_exp
    return np.flatnonzero((_BYTE["sign"][text] & ~after_exp) | (_BYTE["digit"][text] & ~in_number))


def _chunks(raw: bytes, lo: int, hi: int):
    """``(text, preceding byte)`` for consecutive pieces of ``raw[lo:hi]``, without copying."""
    for start in range(lo, hi, _SCAN_CHUNK):
        stop = min(start + _SCAN_CHUNK, hi)
        before = raw[start - 1] if start > lo else ord(" ")
        yield np.frombuffer(raw, dtype=np.uint8, count=stop - start, offset=start), before


def _segment_count(args: int, numbers: int, moveto: bool) -> int:
    if args == 0:
        return 0
    return max(numbers // args - (1 if moveto else 0), 0)


def _segments_in_path_data(raw: bytes, lo: int, hi: int) -> int:
    """Segments of the path data ``raw[lo:hi]``: argument groups, less each moveto's first pair."""
    total = 0
    args, numbers, moveto = 0, 0, False  # the command whose arguments are being counted
    for text, before in _chunks(raw, lo, hi):
        starts = _number_starts(text, before)
        commands = np.flatnonzero(_BYTE["command"][text])
        # Numbers per command of this piece; slot 0 holds those that continue the previous command.
        per = np.bincount(np.searchsorted(commands, starts, side="right"), minlength=commands.size + 1)
        numbers += int(per[0])
        if commands.size == 0:
            continue
        total += _segment_count(args, numbers, moveto)
        kinds = text[commands]
        group = _COMMAND_ARGS[kinds]
        is_move = (kinds | 0x20) == ord("m")
        done = np.where(group > 0, per[1:] // np.maximum(group, 1) - is_move, 0)
        total += int(np.maximum(done[:-1], 0).sum())
        args, numbers, moveto = int(group[-1]), int(per[-1]), bool(is_move[-1])
    return total + _segment_count(args, numbers, moveto)


def _numbers_in(raw: bytes, lo: int, hi: int) -> int:
    return sum(_number_starts(text, before).size for text, before in _chunks(raw, lo, hi))


def min_path_vertices(data: bytes | str) -> int:
    """A lower bound on the vertices of the largest ``d`` or ``points`` attribute of an SVG document.

    Each segment of path data ends at a vertex of its polygon, and each
    coordinate pair of a ``points`` list is one, before any curve is
    flattened into more; the bound is read from the raw text without parsing
    the document, in time linear in its size.

    Parameters
    ----------
    data : bytes or str
        The document.

    Returns
    -------
    int
        The largest such count over the attributes (0 if there are none).
        Consecutive repeated points are counted as vertices too.
    """
    raw = data.encode("utf-8", errors="replace") if isinstance(data, str) else bytes(data)
    best = 0
    for m in _GEOMETRY_ATTRIBUTE.finditer(raw):
        group = 2 if m.start(2) >= 0 else 3
        lo, hi = m.span(group)
        if m.group(1) == b"d":
            count = _segments_in_path_data(raw, lo, hi)
        else:
            count = max(_numbers_in(raw, lo, hi) // 2 - 1, 0)
        best = max(best, count)
    return best


def _import_svgelements() -> Any:
    try:
        import svgelements
    except ImportError:
        raise MissingDependencyError("svgelements", "svg", "Reading SVG files") from None
    return svgelements


@dataclass
class _Candidate:
    element: Any
    label: str
    subpaths: list[list[Any]]
    closed: list[bool]
    fill_rule: str
    filled: bool
    white: bool


def _pt(p: Any) -> np.ndarray:
    return np.array([float(p[0]), float(p[1])])


def _local_subpaths(se: Any, element: Any) -> tuple[list[list[Any]], list[bool]]:
    """Subpaths of ``element`` in its local frame, and whether each ends with Z."""
    subpaths: list[list[Any]] = []
    closed: list[bool] = []
    current: list[Any] | None = None

    def begin() -> list[Any]:
        subpaths.append([])
        closed.append(False)
        return subpaths[-1]

    for seg in element.segments(transformed=False):
        if isinstance(seg, se.Move):
            current = begin()
            continue
        if seg.start is None or seg.end is None:
            continue
        if current is None:
            current = begin()
        start, end = _pt(seg.start), _pt(seg.end)
        if isinstance(seg, (se.Line, se.Close)):
            if isinstance(seg, se.Close):
                closed[-1] = True
            if np.any(start != end):
                current.append(line_cubics(np.stack([start, end])))
            if isinstance(seg, se.Close):
                current = None
        elif isinstance(seg, se.QuadraticBezier):
            current.append(quadratic_cubics(np.stack([start, _pt(seg.control), end])[None]))
        elif isinstance(seg, se.CubicBezier):
            current.append(
                np.stack([start, _pt(seg.control1), _pt(seg.control2), end])[None]
            )
        elif isinstance(seg, se.Arc):
            current.append(_local_arc(seg, start, end))
    keep = [k for k, s in enumerate(subpaths) if s]
    return [subpaths[k] for k in keep], [closed[k] for k in keep]


def _local_arc(seg: Any, start: np.ndarray, end: np.ndarray) -> Any:
    center = _pt(seg.center)
    u, v = _pt(seg.prx) - center, _pt(seg.pry) - center
    cross = u[0] * v[1] - u[1] * v[0]
    sweep = float(seg.sweep or 0.0)
    if cross == 0 or sweep == 0 or not np.all(np.isfinite([*u, *v, cross])):
        # Zero radius: SVG draws a straight line.
        return line_cubics(np.stack([start, end]))
    # svgelements measures t against the axis +90 degrees from u; ours against v.
    sweep *= math.copysign(1.0, cross)
    cos_t0, sin_t0 = np.linalg.solve(np.column_stack([u, v]), start - center)
    return EllipticalArc(center, u, v, math.atan2(sin_t0, cos_t0), sweep, start, end)


def _map_pieces(pieces: list[Any], linear: np.ndarray, offset: np.ndarray) -> list[Any]:
    out = []
    for p in pieces:
        if isinstance(p, EllipticalArc):
            out.append(p.mapped(linear, offset))
        else:
            out.append(p @ linear.T + offset)
    return out


def _label(element: Any, index: int) -> str:
    return f"'{element.id}'" if element.id else f"{type(element).__name__.lower()} #{index}"


def _net_area(polys: list[np.ndarray], closed: list[bool], fill_rule: str) -> float:
    from shapemorph.geometry.contour import signed_area
    from shapemorph.geometry.nesting import classify_contours

    ring = [p for p, c in zip(polys, closed) if c and len(p) >= 3]
    oriented, _, _ = classify_contours(ring, fill_rule)
    return float(sum(signed_area(p) for p in oriented))


def _raise_for_bad_path_data(path: Path, data: bytes) -> None:
    """Name the malformed path that made svgelements fail, if there is one."""
    from xml.etree import ElementTree

    try:
        root = ElementTree.fromstring(data)
    except (ParseError, ValueError, RecursionError):
        return
    for index, node in enumerate(root.iter()):
        if isinstance(node.tag, str) and node.tag.rsplit("}", 1)[-1] == "path":
            problem = _path_data_error(node.get("d", ""))
            if problem:
                label = f"'{node.get('id')}'" if node.get("id") else f"path #{index}"
                raise InputFileError(f"{path}: malformed path data in element {label}: {problem}")


def read_svg(
    path: str | Path,
    *,
    element: str | None = None,
    tolerance: float | None = None,
    max_vertices: int | None = None,
) -> Shape:
    """Read the contours of one SVG element.

    Parameters
    ----------
    path : str or Path
        An ``.svg`` or gzip-compressed ``.svgz`` file.
    element : str, optional
        The id of the element to read; by default the largest filled shape.
    tolerance : float, optional
        Flattening tolerance as a fraction of the element's bounding-box
        diagonal (default :data:`~shapemorph.geometry.curves.DEFAULT_TOLERANCE_REL`).
    max_vertices : int, optional
        Refuse, before parsing, a file one of whose ``d`` or ``points``
        attributes already holds more vertices than this
        (:func:`min_path_vertices`).  The flattened result may still have
        more; the caller checks that.

    Returns
    -------
    Shape

    Raises
    ------
    VertexLimitError
        If ``max_vertices`` is given and one ``d`` or ``points`` attribute of
        the file holds more points (checked before parsing, whichever shape
        would then be read: parsing alone costs time and memory in proportion).
    InputFileError
        If the file declares entities, is not well-formed XML, has malformed
        path or points data, has no drawable shape, or has no shape with the
        id ``element``.
    MissingDependencyError
        If svgelements is not installed.
    ValueError
        If ``tolerance`` is out of range.
    """
    path = Path(path)
    tol_rel = check_tolerance(tolerance)
    se = _import_svgelements()
    data = _load_bytes(path)
    text = _decoded(data)
    _refuse_entities(path, text)
    if max_vertices is not None:
        found = min_path_vertices(text)
        if found > max_vertices:
            raise VertexLimitError(str(path), found, int(max_vertices), in_path_data=True)
    try:
        svg = se.SVG.parse(io.BytesIO(data), reify=False)
    except ParseError as exc:
        line, col = getattr(exc, "position", (0, 0))
        raise InputFileError(f"{path}: is not well-formed XML (line {line}, column {col})") from None
    except RecursionError:
        raise InputFileError(f"{path}: is nested too deeply to be read") from None
    except Exception as exc:  # svgelements raises arbitrary errors on bad attribute values
        _raise_for_bad_path_data(path, data)
        raise InputFileError(f"{path}: could not be read as SVG ({type(exc).__name__}: {exc})") from None
    if not hasattr(svg, "elements"):
        raise InputFileError(f"{path}: has no <svg> root element")
    height = getattr(svg, "height", None)
    height = float(height) if isinstance(height, (int, float)) and math.isfinite(height) else 0.0
    flip = np.array([[1.0, 0.0], [0.0, -1.0]])

    candidates: list[_Candidate] = []
    pin_points: dict[str, tuple[float, float]] = {}
    other_ids: dict[str, str] = {}
    n_subpaths = 0
    try:
        elements = list(svg.elements())
    except Exception as exc:  # see above
        raise InputFileError(f"{path}: could not be read as SVG ({type(exc).__name__}: {exc})") from None
    for index, el in enumerate(elements):
        if not isinstance(el, se.Shape):
            if getattr(el, "id", None):
                other_ids.setdefault(el.id, type(el).__name__)
            continue
        label = _label(el, index)
        values = getattr(el, "values", {}) or {}
        if isinstance(el, se.Circle) and str(el.id or "").startswith("pin-"):
            pin_points[str(el.id)] = _pin_centre(path, el, flip, height)
            continue
        if isinstance(el, se.Path):
            problem = _path_data_error(str(values.get("d", "")))
            if problem:
                raise InputFileError(f"{path}: malformed path data in element {label}: {problem}")
        if isinstance(el, (se.Polygon, se.Polyline)) and values.get("points") is not None:
            problem = _points_error(str(values.get("points")))
            if problem:
                raise InputFileError(f"{path}: malformed points in element {label}: {problem}")
        try:
            subpaths, closed = _local_subpaths(se, el)
            m = el.transform
            linear = flip @ np.array([[m.a, m.c], [m.b, m.d]], dtype=np.float64)
            offset = flip @ np.array([m.e, m.f], dtype=np.float64) + np.array([0.0, height])
        except Exception as exc:  # see above
            raise InputFileError(
                f"{path}: could not read element {label} ({type(exc).__name__}: {exc})"
            ) from None
        if not subpaths:
            continue
        n_subpaths += len(subpaths)
        if n_subpaths > MAX_SUBPATHS:
            raise InputFileError(
                f"{path}: has more than {MAX_SUBPATHS} subpaths (counted over all shape elements); "
                "too many to read"
            )
        fill = getattr(el, "fill", None)
        opacity = _float_or(values.get("fill-opacity"), 1.0)
        filled = (
            not isinstance(el, se.SimpleLine)
            and fill is not None and fill.value is not None and fill.alpha > 0 and opacity > 0
        )
        white = filled and fill.red == fill.green == fill.blue == 255
        if filled:
            closed = [True] * len(closed)
        rule = str(values.get("fill-rule", "nonzero")).strip().lower()
        pieces = [_map_pieces(s, linear, offset) for s in subpaths]
        for s in pieces:
            for p in s:
                arrays = [p.center, p.u, p.v] if isinstance(p, EllipticalArc) else [p]
                if not all(np.isfinite(a).all() for a in arrays):
                    raise InputFileError(f"{path}: element {label} has coordinates that are not finite")
        candidates.append(
            _Candidate(el, label, pieces, closed, rule if rule == "evenodd" else "nonzero", filled, white)
        )

    if element is not None:
        chosen = [c for c in candidates if c.element.id == element]
        if not chosen:
            ids = sorted({c.element.id for c in candidates if c.element.id})
            listing = ", ".join(ids[:20]) + (", ..." if len(ids) > 20 else "") if ids else "none"
            if element in other_ids:
                raise InputFileError(
                    f"{path}: element {element!r} is a {other_ids[element]}, not a drawable shape; "
                    f"shape ids: {listing}"
                )
            raise InputFileError(f"{path}: has no shape with id {element!r}; shape ids: {listing}")
        pick = chosen[0]
        warnings: list[str] = []
    else:
        if not candidates:
            raise InputFileError(f"{path}: has no drawable shape (path, polygon, rect, circle, ...)")

        def rank(c: _Candidate) -> tuple:
            polys = flatten_subpaths(c.subpaths, c.closed, COARSE_TOLERANCE_REL)
            return (c.filled, not c.white, _net_area(polys, c.closed, c.fill_rule),
                    bbox_diagonal(polys))

        ranks = [rank(c) for c in candidates]
        pick = candidates[max(range(len(candidates)), key=lambda k: (ranks[k], -k))]
        warnings = []
        if len(candidates) > 1:
            warnings.append(
                f"{path}: has {len(candidates)} shape elements; using the largest filled one, "
                f"{pick.label} (choose another by its id)"
            )
    polys = flatten_subpaths(pick.subpaths, pick.closed, tol_rel)
    keep = [k for k, p in enumerate(polys) if len(p)]
    if not keep:
        raise InputFileError(f"{path}: element {pick.label} has no drawable geometry")
    shape = assemble_shape(
        [polys[k] for k in keep], [pick.closed[k] for k in keep],
        source=str(path), fill_rule=pick.fill_rule, warnings=warnings,
    )
    return replace(shape, pin_points=tuple(pin_points.items())) if pin_points else shape


def _pin_centre(path: Path, el: Any, flip: np.ndarray, height: float) -> tuple[float, float]:
    """The centre of a pin circle in the shape's frame (y up), through the circle's transform."""
    m = el.transform
    try:
        centre = np.array([float(el.cx), float(el.cy)])
    except (TypeError, ValueError):
        centre = np.array([np.nan, np.nan])
    xy = flip @ (np.array([[m.a, m.c], [m.b, m.d]], dtype=np.float64) @ centre + np.array([m.e, m.f])) \
        + np.array([0.0, height])
    if not np.isfinite(xy).all():
        raise InputFileError(f"{path}: pin {el.id!r} has no finite centre")
    return float(xy[0]), float(xy[1])


def _float_or(value: Any, default: float) -> float:
    try:
        out = float(value)
    except (TypeError, ValueError):
        return default
    return out if math.isfinite(out) else default
