"""What every reader shares: the input checks, the size limit, and the assembly of a Shape.

A reader turns one file into a :class:`~shapemorph.shape.Shape` in the
package's single frame (``(x, y)`` float64, y up, closed contours not
repeating their first point, outer contours counter-clockwise and holes
clockwise).  Anything wrong with a file is an
:class:`~shapemorph.errors.InputFileError` whose one-line message starts
with the file's name; what the reader did that the user should know about
is a :class:`~shapemorph.errors.ShapemorphWarning`.
"""

from __future__ import annotations

import os
import warnings as _warnings
from pathlib import Path

import numpy as np

from shapemorph.errors import InputFileError, InvalidShapeError, ShapemorphWarning
from shapemorph.shape import Paint, Shape, as_shape

__all__ = ["MAX_INPUT_BYTES", "assemble_shape", "check_input_file"]

#: Largest input file read, in bytes (200 MiB).
MAX_INPUT_BYTES = 200 * 2**20


def check_input_file(path: str | os.PathLike[str], *, max_bytes: int = MAX_INPUT_BYTES) -> int:
    """Fail with a one-line message unless ``path`` is a readable, non-empty file.

    Returns
    -------
    int
        The file size in bytes.

    Raises
    ------
    InputFileError
        If the file is missing, a folder, not readable, empty or larger
        than ``max_bytes``.
    """
    p = Path(path)
    try:
        st = p.stat()
    except FileNotFoundError:
        raise InputFileError(f"{p}: no such file") from None
    except ValueError:
        raise InputFileError(f"{str(p)!r}: is not a valid file name (it holds a NUL byte)") from None
    except OSError as exc:
        raise InputFileError(f"{p}: cannot be read ({exc.strerror or exc})") from None
    if p.is_dir():
        raise InputFileError(f"{p}: is a folder, expected a file")
    if not p.is_file():
        raise InputFileError(f"{p}: is not a regular file")
    if not os.access(p, os.R_OK):
        raise InputFileError(f"{p}: cannot be read (permission denied)")
    if st.st_size == 0:
        raise InputFileError(f"{p}: is empty")
    if st.st_size > max_bytes:
        raise InputFileError(
            f"{p}: is {st.st_size / 2**20:.0f} MiB, more than the {max_bytes / 2**20:.0f} MiB "
            "an input file may have"
        )
    return int(st.st_size)


def assemble_shape(
    contours: list[np.ndarray],
    closed: list[bool],
    *,
    source: str,
    fill_rule: str = "nonzero",
    holes: list[bool] | None = None,
    warnings: list[str] | tuple[str, ...] = (),
    paints: list[Paint] | None = None,
) -> Shape:
    """Nest, orient and validate the contours a reader found into a :class:`~shapemorph.shape.Shape`.

    ``warnings`` (what the reader did that the user should know) are issued
    as :class:`~shapemorph.errors.ShapemorphWarning`.

    Parameters
    ----------
    contours : list of (N, 2) ndarray
        In the y-up frame, in file order and file orientation.
    closed : list of bool
        Whether each contour is closed; open contours are never holes.
    source : str
        The file as named by the user; starts every error message.
    fill_rule : {"nonzero", "evenodd"}, optional
        Used to find the holes when ``holes`` is not given.
    holes : list of bool, optional
        Holes stated by the file; their parents are still found by containment.
    warnings : sequence of str, optional
    paints : list of Paint, optional
        One per contour, as the file draws it.

    Raises
    ------
    InputFileError
        If a stated hole is open or lies inside no outer contour.
    InvalidShapeError
        If a contour is not usable (too few distinct points, collinear...).
    """
    from shapemorph.geometry.contour import as_contour
    from shapemorph.geometry.nesting import assign_parents, classify_contours, orient_contours

    warnings = list(warnings)
    if len(contours) > 1:
        # A degenerate piece of a drawing (a sliver, a dot) is dropped, not the whole file.
        usable = []
        for k, (c, is_closed) in enumerate(zip(contours, closed)):
            try:
                as_contour(c, closed=is_closed, orient=False, name=f"{source}: contour {k}")
                usable.append(k)
            except InvalidShapeError as exc:
                warnings.append(f"{exc}; dropped")
        if not usable:
            raise InputFileError(f"{source}: holds no usable contour")
        contours = [contours[k] for k in usable]
        closed = [closed[k] for k in usable]
        holes = None if holes is None else [holes[k] for k in usable]
        paints = None if paints is None else [paints[k] for k in usable]
    closed_idx = [k for k, c in enumerate(closed) if c]
    ring = [contours[k] for k in closed_idx]
    if holes is None:
        oriented, ring_holes, ring_parents = classify_contours(ring, fill_rule)
    else:
        for k, (h, c) in enumerate(zip(holes, closed)):
            if h and not c:
                raise InputFileError(f"{source}: contour {k} is marked as a hole but is not closed")
        ring_holes = [bool(holes[k]) for k in closed_idx]
        ring_parents = assign_parents(ring, ring_holes)
        for k, h, p in zip(closed_idx, ring_holes, ring_parents):
            if h and p < 0:
                raise InputFileError(
                    f"{source}: contour {k} is marked as a hole but no outer contour encloses it"
                )
        oriented = orient_contours(ring, ring_holes)
    out = [np.asarray(c, dtype=np.float64) for c in contours]
    hole_flags = [False] * len(contours)
    parents = [-1] * len(contours)
    for pos, k in enumerate(closed_idx):
        out[k] = oriented[pos]
        hole_flags[k] = ring_holes[pos]
        parents[k] = closed_idx[ring_parents[pos]] if ring_parents[pos] >= 0 else -1
    for message in warnings:
        _warnings.warn(message, ShapemorphWarning, stacklevel=3)
    return as_shape(out, closed=list(closed), holes=hole_flags, parents=parents, paints=paints, name=source)
