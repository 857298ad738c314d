"""What every reader shares: loading the bytes, the size limits, and the assembly of a Shape.

A reader turns one input into a :class:`~shapemorph.shape.Shape` in the
package's single frame (``(x, y)`` float64, y up, closed contours not
repeating their first point, outer contours counter-clockwise and holes
clockwise).  Anything wrong with an input is an
:class:`~shapemorph.errors.InputFileError` whose one-line message starts
with the input's name; what the reader did that the user should know about
is a :class:`~shapemorph.errors.ShapemorphWarning`.

Outlines that cross themselves
    are refused with the place of a crossing, or split into loops that do not
    cross when ``repair`` is asked for
    (:func:`~shapemorph.geometry.uncross.split_self_crossing`, by the
    reader's fill rule).  Open curves may cross themselves.
"""

from __future__ import annotations

import os
import re
import stat
import warnings as _warnings
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

from shapemorph.errors import InputFileError, InputLimitError, InvalidShapeError, ShapemorphWarning
from shapemorph.geometry.contour import as_contour
from shapemorph.geometry.nesting import nest_contours
from shapemorph.shape import Paint, Shape, as_shape

__all__ = ["MAX_INPUT_BYTES", "assemble_shape", "check_crossings", "check_input_file", "open_error", "stat_input",
           "with_parameters"]

#: Largest input read, in bytes (200 MiB), from a file or a stream.
MAX_INPUT_BYTES = 200 * 2**20


_SECTION = re.compile(r"\n\s*(Raises|Warns|Notes)\n\s*-+\n")


def with_parameters(doc: str | None, parameters: str) -> str:
    """``doc`` with the numpydoc ``parameters`` (and returns) block put before its Raises/Warns/Notes.

    The readers and writers of several formats share a signature; it is
    documented once and added to each format's own docstring.
    """
    doc = (doc or "").rstrip() + "\n"
    found = _SECTION.search(doc)
    cut = found.start() if found else len(doc)
    return doc[:cut].rstrip() + "\n" + parameters.rstrip() + doc[cut:]


def check_input_file(path: str | os.PathLike[str], *, max_bytes: int = MAX_INPUT_BYTES) -> int:
    """Fail with a one-line message unless ``path`` is a readable, non-empty regular file.

    Returns
    -------
    int
        The file size in bytes.

    Raises
    ------
    InputFileError
        If the file is missing, a folder, not a regular file, not readable
        or empty.
    InputLimitError
        If it is larger than ``max_bytes``.
    """
    p = Path(path)
    st = stat_input(p)
    if stat.S_ISDIR(st.st_mode):
        raise InputFileError(f"{p}: is a folder, expected a file")
    if not stat.S_ISREG(st.st_mode):
        raise InputFileError(f"{p}: is not a regular file")
    if not os.access(p, os.R_OK):
        raise InputFileError(f"{p}: cannot be read (permission denied)")
    if st.st_size == 0:
        raise InputFileError(f"{p}: is empty")
    if st.st_size > max_bytes:
        raise InputLimitError(str(p), f"is {st.st_size} bytes", "max_bytes", max_bytes)
    return int(st.st_size)


def stat_input(p: Path) -> os.stat_result:
    """``os.stat`` of an input, its failures as one-line errors."""
    try:
        return p.stat()
    except ValueError:
        raise InputFileError(f"{str(p)!r}: is not a valid file name (it holds a NUL byte)") from None
    except OSError as exc:
        raise open_error(p, exc) from None


def open_error(path: str | os.PathLike[str], exc: OSError) -> InputFileError:
    """The one-line error of an input that cannot be opened, in the words every input's errors use."""
    if isinstance(exc, FileNotFoundError):
        return InputFileError(f"{path}: no such file")
    if isinstance(exc, IsADirectoryError):
        return InputFileError(f"{path}: is a folder, expected a file")
    return InputFileError(f"{path}: cannot be read ({exc.strerror or exc})")


# --------------------------------------------------------------------------- outlines that cross themselves
def check_crossings(
    contours: Sequence[np.ndarray],
    closed: Sequence[bool],
    *,
    source: str,
    fill_rule: str | Sequence[str] = "nonzero",
    repair: bool = False,
    labels: Sequence[str] | None = None,
    to_file: Callable[[float, float], tuple[float, float]] | None = None,
) -> tuple[list, list[bool], list[int], list[str]]:
    """Refuse closed contours that cross themselves, or split them into loops that do not.

    ``fill_rule`` (one for all contours, or one each) says which loops of a
    repaired contour bound its filled region.  ``to_file`` maps a point back
    to the file's own coordinates for the messages (an SVG's user units,
    y down).  All contours are checked in one sweep
    (:func:`~shapemorph.geometry.intersect.self_crossing`); only those that
    cross are searched for where.

    Returns
    -------
    contours, closed, origin, notes
        The contours (validated :class:`~shapemorph.geometry.contour.Contour`
        objects, unoriented, or the input arrays of those not usable, left
        for the caller to report; a repaired one replaced by its loops),
        their flags, the index of the input contour each came from, and what
        the user should know (a repair done, a check skipped).

    Raises
    ------
    InputFileError
        If a closed contour crosses itself (naming where) and ``repair`` is
        False, or it cannot be repaired.
    """
    from shapemorph.geometry.contour import as_contours
    from shapemorph.geometry.intersect import CrossingCheckTooCostly, find_crossings, self_crossing
    from shapemorph.geometry.uncross import split_self_crossing

    def what(k: int) -> str:
        return labels[k] if labels is not None else ("the outline" if len(contours) == 1 else f"contour {k}")

    checked = as_contours(list(contours), list(closed), names=[f"{source}: {what(k)}" for k in range(len(contours))])
    # A contour that is not usable is passed on as it is: reported where it is validated.
    valid: list = [v if not isinstance(v, InvalidShapeError) else c for c, v in zip(contours, checked)]
    checkable = [k for k, v in enumerate(valid) if closed[k] and not isinstance(v, np.ndarray)]
    flagged = self_crossing([valid[k].points for k in checkable], True) if checkable else np.zeros(0, bool)
    crossing = {checkable[pos] for pos in np.flatnonzero(flagged)}
    out, flags, origin, notes = [], [], [], []
    for k, v in enumerate(valid):
        if k not in crossing:
            out.append(v), flags.append(bool(closed[k])), origin.append(k)
            continue
        try:
            found = find_crossings(v.points, True, first_only=not repair)
        except CrossingCheckTooCostly as exc:
            notes.append(f"{source}: {what(k)} crosses itself; where was not searched "
                         f"({exc.pairs} edge pairs to test, more than {exc.limit})")
            found = None
        x, y = found.points[0] if found is not None and len(found) else (float("nan"),) * 2
        if to_file is not None and found is not None and len(found):
            x, y = to_file(float(x), float(y))
        if not repair:
            where = ""
            if found is not None and len(found):
                p1, p2 = (int(v.input_index[e]) for e in (found.first[0], found.second[0]))
                where = f" at ({x:.6g}, {y:.6g}) (its edges from point {p1} and from point {p2})"
            how = "overlaps itself" if found is not None and len(found) and found.overlap[0] else "crosses itself"
            raise InputFileError(f"{source}: {what(k)} {how}{where}; fix the outline, or repair it (--repair) "
                                 "to split it into loops that do not cross")
        rule = fill_rule if isinstance(fill_rule, str) else fill_rule[k]
        try:
            loops = split_self_crossing(v.points, rule)
        except (ValueError, CrossingCheckTooCostly) as exc:
            raise InputFileError(f"{source}: {what(k)} crosses itself and cannot be repaired ({exc})") from None
        if not loops:
            notes.append(f"{source}: {what(k)} crosses itself and encloses no area; dropped")
            continue
        notes.append(f"{source}: {what(k)} crossed itself {len(found)} time(s), first at ({x:.6g}, {y:.6g}); "
                     f"repaired into {len(loops)} loop(s) by the {rule} rule")
        out.extend(loops)
        flags.extend([True] * len(loops))
        origin.extend([k] * len(loops))
    return out, flags, origin, notes


def assemble_shape(
    contours: list,
    closed: list[bool],
    *,
    source: str,
    fill_rule: str = "nonzero",
    holes: list[bool] | None = None,
    parents: list[int] | None = None,
    warnings: list[str] | tuple[str, ...] = (),
    paints: list[Paint] | None = None,
    repair: bool = False,
    labels: list[str] | None = None,
    checked: bool = False,
) -> Shape:
    """Check, nest, orient and validate the contours a reader found into a :class:`~shapemorph.shape.Shape`.

    ``warnings`` (what the reader did that the user should know) are issued
    as :class:`~shapemorph.errors.ShapemorphWarning`.

    Parameters
    ----------
    contours : list of (N, 2) ndarray or Contour
        In the y-up frame, in file order and file orientation.
    closed : list of bool
        Whether each contour is closed; open contours are never holes.
    source : str
        The input as named by the user; starts every error message.
    fill_rule : {"nonzero", "evenodd"}, optional
        Used to find the holes when ``holes`` is not given, and to repair.
    holes : list of bool, optional
        Holes stated by the file; their parents are found by containment
        unless ``parents`` gives them.
    parents : list of int, optional
        With ``holes``: the outer contour of each hole (-1 for the others).
    warnings : sequence of str, optional
    paints : list of Paint, optional
        One per contour, as the file draws it; a hole takes its outer contour's.
    repair : bool, optional
        Split closed contours that cross themselves into loops that do not
        cross instead of refusing them.
    labels : list of str, optional
        How each contour is named in messages (default ``contour K``).
    checked : bool, optional
        The caller has already run :func:`check_crossings`.

    Raises
    ------
    InputFileError
        If a closed contour crosses itself (and ``repair`` is False), or a
        stated hole is open or lies inside no outer contour.
    InvalidShapeError
        If the only contour is not usable (too few distinct points,
        collinear...); unusable contours of a shape of several are dropped
        with a warning.
    """
    warnings = list(warnings)
    if not checked:
        contours, closed, origin, notes = check_crossings(
            contours, closed, source=source, fill_rule=fill_rule, repair=repair, labels=labels)
        warnings.extend(notes)
        if parents is not None and origin != list(range(len(origin))):
            raise InputFileError(f"{source}: a contour with a stated parent crosses itself; it cannot be repaired")
        holes = None if holes is None else [holes[k] for k in origin]
        paints = None if paints is None else [paints[k] for k in origin]
        labels = None if labels is None else [labels[k] for k in origin]
        if not contours:
            raise InputFileError(f"{source}: holds no usable contour")
    # Validate once; a degenerate piece of a drawing (a sliver, a dot) is dropped, not the whole file.
    valid, usable = [], []
    for k, (c, is_closed) in enumerate(zip(contours, closed)):
        name = f"{source}: {labels[k]}" if labels is not None else f"{source}: contour {k}"
        try:
            valid.append(as_contour(c, closed=bool(is_closed), orient=False, name=name))
            usable.append(k)
        except InvalidShapeError as exc:
            if len(contours) == 1:
                raise
            warnings.append(f"{exc}; dropped")
    if not usable:
        raise InputFileError(f"{source}: holds no usable contour")
    if len(usable) < len(contours):
        if parents is not None:
            renumber = {k: pos for pos, k in enumerate(usable)}
            parents = [renumber.get(parents[k], -2) if parents[k] >= 0 else -1 for k in usable]
            holes = [h and p != -2 for h, p in zip((holes[k] for k in usable), parents)]
            parents = [p if p >= 0 else -1 for p in parents]
        elif holes is not None:
            holes = [holes[k] for k in usable]
        paints = None if paints is None else [paints[k] for k in usable]
    closed = [v.closed for v in valid]
    if holes is not None:
        for k, (h, c) in enumerate(zip(holes, closed)):
            if h and not c:
                raise InputFileError(f"{source}: contour {k} is marked as a hole but is not closed")
        if parents is not None:
            parents = [int(p) if h else -1 for p, h in zip(parents, holes)]
    hole_flags, parent_idx = nest_contours([v.points for v in valid], closed, holes, parents, fill_rule)
    if holes is not None:
        for k in range(len(valid)):
            if hole_flags[k] and parent_idx[k] < 0:
                raise InputFileError(
                    f"{source}: contour {k} is marked as a hole but lies inside no outer contour")
    if paints is not None:
        # A hole is drawn with its outer contour's paint.
        paints = [paints[parent_idx[k]] if hole_flags[k] else p for k, p in enumerate(paints)]
    for message in warnings:
        _warnings.warn(message, ShapemorphWarning, stacklevel=3)
    return as_shape(valid, holes=hole_flags, parents=parent_idx, paints=paints, name=source)
