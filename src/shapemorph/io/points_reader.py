"""Point lists: JSON, CSV and NumPy ``.npy``.

Coordinates are taken as ``(x, y)`` in a y-up frame, as given.  Types are
checked strictly (a string, ``null`` or boolean where a number belongs is an
error, so are NaN and infinity); whether a contour has enough distinct points
is left to :func:`~shapemorph.geometry.contour.as_contour`, except that a
contour with no point at all is refused here.

JSON
    ``{"contours": [[[x, y], ...], ...]}`` with optional ``"closed"`` (a
    boolean for all contours or a list of one per contour, default true) and
    optional ``"holes"`` (one boolean per contour; without it holes are found
    with the nonzero rule).  Other keys are ignored.  A bare ``[[x, y], ...]``
    is one closed contour.
CSV
    One closed contour, two columns ``x, y`` separated by commas, semicolons,
    tabs or spaces; an optional header line; blank lines and lines starting
    with ``#`` are skipped.
NPY
    An ``(N, 2)`` array (one closed contour) or ``(K, N, 2)`` (K closed
    contours) of integers or floats; never unpickled.
Text
    UTF-8, or UTF-16/UTF-32 (told by a byte-order mark or the zero bytes of
    the first characters); anything else is refused with the offset of the
    first bad byte.
Size
    Parsing JSON costs about 130 bytes of memory a vertex (its lists), CSV and
    NPY about 16 (numpy arrays).  With ``max_vertices``, a JSON or CSV file
    over 1 MiB holding more than twice that many numbers, or an NPY file
    whose header promises more vertices, is refused before it is parsed.
"""

from __future__ import annotations

import io
import json
import math
import re
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from shapemorph.errors import InputFileError, VertexLimitError
from shapemorph.shape import Shape
from shapemorph.io.base import MAX_INPUT_BYTES, assemble_shape, with_parameters
from shapemorph.io.number_scan import count_numbers
from shapemorph.io.streams import input_name, load_input

__all__ = ["read_csv", "read_json", "read_npy"]

_NUMBER = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?")
_NON_FINITE = re.compile(r"[+-]?(?:nan|inf|infinity)", re.IGNORECASE)


# Files larger than this are scanned for their numbers before they are parsed.
_PRESCAN_BYTES = 1 << 20


def _text(path: str, raw: bytes, max_vertices: int | None) -> str:
    """The input decoded, refused before decoding if it holds far more numbers than ``max_vertices`` allow."""
    encoding = json.detect_encoding(raw[:4])
    if max_vertices is not None and encoding == "utf-8" and len(raw) > _PRESCAN_BYTES:
        numbers = count_numbers(raw)
        if numbers > 2 * max_vertices:
            raise VertexLimitError(path, numbers // 2, int(max_vertices),
                                   what=f"holds {numbers} numbers, so up to {numbers // 2} vertices")
    try:
        text = raw.decode("utf-8-sig" if encoding == "utf-8" else encoding)
    except UnicodeDecodeError as exc:
        raise InputFileError(
            f"{path}: is not {encoding.upper().replace('-SIG', '')} text (undecodable byte at "
            f"offset {exc.start}); save it as UTF-8"
        ) from None
    return text.lstrip("\ufeff")


def _is_number(v: Any) -> bool:
    return type(v) in (int, float)


def _contour_from_json(path: str, k: int, raw: Any) -> np.ndarray:
    if not isinstance(raw, list):
        raise InputFileError(f"{path}: contour {k} is not a list of [x, y] points")
    if not raw:
        raise InputFileError(f"{path}: contour {k} has no points")
    ok = all(
        type(p) is list and len(p) == 2 and _is_number(p[0]) and _is_number(p[1]) for p in raw
    )
    if not ok:
        i = next(
            i for i, p in enumerate(raw)
            if not (type(p) is list and len(p) == 2 and _is_number(p[0]) and _is_number(p[1]))
        )
        raise InputFileError(f"{path}: contour {k} point {i} is not a pair of numbers")
    try:
        arr = np.array(raw, dtype=np.float64)
    except OverflowError:
        arr = np.array([[_to_float(v) for v in p] for p in raw], dtype=np.float64)
    bad = ~np.isfinite(arr).all(axis=1)
    if bad.any():
        i = int(np.argmax(bad))
        raise InputFileError(f"{path}: contour {k} point {i} is not finite (NaN or infinity)")
    return arr


def _to_float(v: int | float) -> float:
    try:
        return float(v)
    except OverflowError:
        return math.inf


def _flags(path: str, doc: dict, key: str, n: int, default: bool | None) -> list[bool] | None:
    value = doc.get(key)
    if value is None:
        return None if default is None else [default] * n
    if type(value) is bool and key == "closed":
        return [value] * n
    if type(value) is list and len(value) == n and all(type(v) is bool for v in value):
        return list(value)
    allowed = "true, false or a list" if key == "closed" else "a list"
    raise InputFileError(
        f'{path}: "{key}" must be {allowed} of one boolean per contour ({n} contours)'
    )


_PARAMETERS = """
    Parameters
    ----------
    path : str or Path
        The input file.
    data : bytes, optional
        The input's bytes, when they do not come from ``path`` (which then only names it).
    max_bytes : int, optional
        Largest input read.
    max_vertices : int, optional
        Refuse, before parsing, an input that holds more vertices (see the module docstring).
    repair : bool, optional
        Split closed contours that cross themselves into loops that do not,
        instead of refusing them.

    Returns
    -------
    Shape
"""

#: ``parse(name, raw, max_vertices) -> (contours, closed, holes or None)``.
_Parser = Callable[[str, bytes, "int | None"], tuple[list[np.ndarray], list[bool], "list[bool] | None"]]


def _points_reader(parse: _Parser) -> Callable[..., Shape]:
    """The reader of one point-list format from its parser (named ``_parse_FORMAT``, documented as the reader)."""

    def read(
        path: str | Path,
        *,
        data: bytes | None = None,
        max_bytes: int = MAX_INPUT_BYTES,
        max_vertices: int | None = None,
        repair: bool = False,
    ) -> Shape:
        name = input_name(path)
        # The bytes go to the parser alone, which lets go of them once parsed.
        contours, closed, holes = parse(name, load_input(path, data=data, max_bytes=max_bytes), max_vertices)
        return assemble_shape(contours, closed, source=name, holes=holes, repair=repair)

    read.__name__ = read.__qualname__ = "read_" + parse.__name__.removeprefix("_parse_")
    read.__doc__ = with_parameters(parse.__doc__, _PARAMETERS)
    return read


def _parse_json(path: str, raw: bytes, max_vertices: int | None):  # noqa: ANN202 - see _Parser
    """Read ``{"contours": [...]}`` or a bare ``[[x, y], ...]`` JSON file.

    Raises
    ------
    InputFileError
        If the file cannot be read, is not JSON, or does not have the
        structure described in the module docstring.
    """
    text = _text(path, raw, max_vertices)
    del raw
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as exc:
        raise InputFileError(
            f"{path}: is not valid JSON ({exc.msg} at line {exc.lineno} column {exc.colno})"
        ) from None
    except RecursionError:
        raise InputFileError(f"{path}: is not usable JSON (nested too deeply)") from None
    del text
    if isinstance(doc, list):
        raw_contours, doc = [doc], {}
    elif isinstance(doc, dict):
        if "contours" not in doc:
            keys = ", ".join(sorted(map(str, doc))[:8]) or "none"
            raise InputFileError(
                f'{path}: expected an object with a "contours" list or a list of [x, y] '
                f"points; the object has no \"contours\" (keys: {keys})"
            )
        raw_contours = doc["contours"]
        if not isinstance(raw_contours, list):
            raise InputFileError(f'{path}: "contours" must be a list of contours')
        if not raw_contours:
            raise InputFileError(f'{path}: "contours" is empty; there is no shape')
    else:
        raise InputFileError(
            f'{path}: expected an object with a "contours" list or a list of [x, y] points, '
            f"got {type(doc).__name__ if doc is not None else 'null'}"
        )
    contours = []
    for k in range(len(raw_contours)):
        contours.append(_contour_from_json(path, k, raw_contours[k]))
        raw_contours[k] = None  # the lists go as soon as their array exists
    closed = _flags(path, doc, "closed", len(contours), True)
    return contours, closed, _flags(path, doc, "holes", len(contours), None)


def _parse_field(path: str, lineno: int, field: str) -> float | None:
    """The number in ``field``, None if it is not a number."""
    if _NUMBER.fullmatch(field):
        value = float(field)
    elif _NON_FINITE.fullmatch(field):
        value = math.inf
    else:
        return None
    if not math.isfinite(value):
        raise InputFileError(f"{path}: line {lineno}: {field[:40]!r} is not a finite number")
    return value


def _parse_csv(path: str, raw: bytes, max_vertices: int | None):  # noqa: ANN202 - see _Parser
    """Read one closed contour from a two-column ``x, y`` text file.

    Raises
    ------
    InputFileError
        If a line does not hold exactly two numbers (apart from one header
        line before the first point) or there is no point.
    """
    text = _text(path, raw, max_vertices)
    points = _csv_fast(text)
    if points is None:
        points = _csv_lines(path, text)
    return [points], [True], None


_CSV_NUMBER = re.compile(r"[ \t]*[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?[ \t]*([,;\t ])?")
_CSV_FIRST = re.compile(r"(?:[ \t]*(?:#[^\n]*)?\r?\n)*([^\n]*)\n?")


def _csv_fast(text: str) -> np.ndarray | None:
    """The points of a CSV parsed by numpy, or None if it needs the line-by-line reader."""
    first = _CSV_FIRST.match(text)
    if first is None:
        return None
    if _CSV_NUMBER.match(first.group(1)) is None:  # a header line: cut it out
        text = text[: first.start(1)] + text[first.end() :]
        first = _CSV_FIRST.match(text)
    m = _CSV_NUMBER.match(first.group(1)) if first else None
    if m is None or m.group(1) is None:
        return None
    sep = m.group(1)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # numpy warns about empty input; the slow path reports it
            arr = np.loadtxt(io.StringIO(text), delimiter=None if sep in " \t" else sep, dtype=np.float64,
                             ndmin=2, comments="#")
    except (ValueError, TypeError):
        return None
    if arr.ndim != 2 or arr.shape[1] != 2 or arr.shape[0] == 0 or not np.isfinite(arr).all():
        return None
    return arr


def _csv_lines(path: str, text: str) -> np.ndarray:
    """The points of a CSV, line by line, with the number of the first bad line in an error."""
    sep: str | None = None
    rows: list[tuple[float, float]] = []
    seen_header = False
    for lineno, line in enumerate(text.splitlines(), start=1):
        stripped = line.strip()
        if not stripped or stripped.startswith("#"):
            continue
        if sep is None:
            sep = next((s for s in (",", ";", "\t") if s in stripped), " ")
        fields = stripped.split(sep) if sep != " " else stripped.split()
        fields = [f.strip() for f in fields]
        if len(fields) != 2:
            raise InputFileError(
                f"{path}: line {lineno}: expected 2 columns (x, y), got {len(fields)}"
            )
        values = [_parse_field(path, lineno, f) for f in fields]
        if values[0] is None and values[1] is None and not rows and not seen_header:
            seen_header = True
            continue
        for f, v in zip(fields, values):
            if v is None:
                raise InputFileError(f"{path}: line {lineno}: {f[:40]!r} is not a number")
        rows.append((values[0], values[1]))
    if not rows:
        raise InputFileError(f"{path}: holds no points")
    return np.array(rows, dtype=np.float64)


def _parse_npy(path: str, raw: bytes, max_vertices: int | None):  # noqa: ANN202 - see _Parser
    """Read an ``(N, 2)`` or ``(K, N, 2)`` array of closed contours.

    Raises
    ------
    InputFileError
        If the file is not a ``.npy`` array of that shape with integer or
        float values, is truncated, or holds NaN or infinity.
    """
    fmt = np.lib.format
    f = io.BytesIO(raw)
    try:
        try:
            version = fmt.read_magic(f)
        except ValueError:
            if raw[:4] == b"PK\x03\x04":
                raise InputFileError(f"{path}: is a zip archive (.npz?), expected a single .npy array") from None
            raise InputFileError(f"{path}: is not a NumPy .npy file") from None
        if version == (1, 0):
            shape, _, dtype = fmt.read_array_header_1_0(f)
        else:
            shape, _, dtype = fmt.read_array_header_2_0(f)
        header_end = f.tell()
        if dtype.kind not in "iuf":
            raise InputFileError(f"{path}: holds {dtype} values, expected integers or floats")
        if len(shape) not in (2, 3) or shape[-1] != 2:
            raise InputFileError(f"{path}: expected an (N, 2) or (K, N, 2) array, got shape {tuple(shape)}")
        if max_vertices is not None and math.prod(shape[:-1]) > max_vertices:
            raise VertexLimitError(path, math.prod(shape[:-1]), int(max_vertices))
        if math.prod(shape) * dtype.itemsize > len(raw) - header_end:
            raise InputFileError(f"{path}: is truncated (the array header promises more data)")
        f.seek(0)
        arr = fmt.read_array(f, allow_pickle=False)
    except InputFileError:
        raise
    except Exception as exc:  # numpy's header parser fails on damaged files in many ways
        raise InputFileError(
            f"{path}: is not a readable .npy array ({type(exc).__name__}: {exc})"
        ) from None
    del raw, f
    arr = np.asarray(arr, dtype=np.float64)
    stack = arr[None] if arr.ndim == 2 else arr
    if stack.shape[0] == 0:
        raise InputFileError(f"{path}: holds no contours")
    if stack.shape[1] == 0:
        raise InputFileError(f"{path}: contour 0 has no points")
    for k, c in enumerate(stack):
        bad = ~np.isfinite(c).all(axis=1)
        if bad.any():
            raise InputFileError(
                f"{path}: contour {k} point {int(np.argmax(bad))} is not finite (NaN or infinity)"
            )
    return [np.ascontiguousarray(c) for c in stack], [True] * len(stack), None


read_json = _points_reader(_parse_json)
read_csv = _points_reader(_parse_csv)
read_npy = _points_reader(_parse_npy)
