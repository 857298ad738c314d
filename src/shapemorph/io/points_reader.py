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
"""

from __future__ import annotations

import json
import math
import re
from pathlib import Path
from typing import Any

import numpy as np

from shapemorph.errors import InputFileError
from shapemorph.shape import Shape
from shapemorph.io.base import assemble_shape, check_input_file

__all__ = ["read_csv", "read_json", "read_npy"]

_NUMBER = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?")
_NON_FINITE = re.compile(r"[+-]?(?:nan|inf|infinity)", re.IGNORECASE)


def _read_text(path: Path) -> str:
    check_input_file(path)
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise InputFileError(f"{path}: cannot be read ({exc.strerror or exc})") from None
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise InputFileError(
            f"{path}: is not UTF-8 text (undecodable byte at offset {exc.start})"
        ) from None


def _is_number(v: Any) -> bool:
    return type(v) in (int, float)


def _contour_from_json(path: Path, k: int, raw: Any) -> np.ndarray:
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


def _flags(path: Path, doc: dict, key: str, n: int, default: bool | None) -> list[bool] | None:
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


def read_json(path: str | Path) -> Shape:
    """Read ``{"contours": [...]}`` or a bare ``[[x, y], ...]`` JSON file.

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    Shape

    Raises
    ------
    InputFileError
        If the file cannot be read, is not JSON, or does not have the
        structure described in the module docstring.
    """
    path = Path(path)
    text = _read_text(path)
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as exc:
        raise InputFileError(
            f"{path}: is not valid JSON ({exc.msg} at line {exc.lineno} column {exc.colno})"
        ) from None
    except RecursionError:
        raise InputFileError(f"{path}: is not usable JSON (nested too deeply)") from None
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
    contours = [_contour_from_json(path, k, c) for k, c in enumerate(raw_contours)]
    closed = _flags(path, doc, "closed", len(contours), True)
    holes = _flags(path, doc, "holes", len(contours), None)
    return assemble_shape(contours, closed, source=str(path), holes=holes)


def _parse_field(path: Path, lineno: int, field: str) -> float | None:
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


def read_csv(path: str | Path) -> Shape:
    """Read one closed contour from a two-column ``x, y`` text file.

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    Shape

    Raises
    ------
    InputFileError
        If a line does not hold exactly two numbers (apart from one header
        line before the first point) or there is no point.
    """
    path = Path(path)
    text = _read_text(path)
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
    return assemble_shape([np.array(rows, dtype=np.float64)], [True], source=str(path))


def read_npy(path: str | Path) -> Shape:
    """Read an ``(N, 2)`` or ``(K, N, 2)`` array of closed contours.

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    Shape

    Raises
    ------
    InputFileError
        If the file is not a ``.npy`` array of that shape with integer or
        float values, is truncated, or holds NaN or infinity.
    """
    path = Path(path)
    size = check_input_file(path)
    fmt = np.lib.format
    try:
        with path.open("rb") as f:
            try:
                version = fmt.read_magic(f)
            except ValueError:
                f.seek(0)
                if f.read(4) == b"PK\x03\x04":
                    raise InputFileError(
                        f"{path}: is a zip archive (.npz?), expected a single .npy array"
                    ) from None
                raise InputFileError(f"{path}: is not a NumPy .npy file") from None
            if version == (1, 0):
                shape, _, dtype = fmt.read_array_header_1_0(f)
            else:
                shape, _, dtype = fmt.read_array_header_2_0(f)
            header_end = f.tell()
            if dtype.kind not in "iuf":
                raise InputFileError(
                    f"{path}: holds {dtype} values, expected integers or floats"
                )
            if len(shape) not in (2, 3) or shape[-1] != 2:
                raise InputFileError(
                    f"{path}: expected an (N, 2) or (K, N, 2) array, got shape {tuple(shape)}"
                )
            if math.prod(shape) * dtype.itemsize > size - header_end:
                raise InputFileError(f"{path}: is truncated (the array header promises more data)")
            f.seek(0)
            arr = fmt.read_array(f, allow_pickle=False)
    except InputFileError:
        raise
    except Exception as exc:  # numpy's header parser fails on damaged files in many ways
        raise InputFileError(
            f"{path}: is not a readable .npy array ({type(exc).__name__}: {exc})"
        ) from None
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
    contours = [np.ascontiguousarray(c) for c in stack]
    return assemble_shape(contours, [True] * len(contours), source=str(path))
