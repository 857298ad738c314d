"""One entry point for every input format: :func:`read_shape`.

The format is chosen by the file extension, or explicitly with ``fmt``
(the optional extra each needs in brackets):

- ``json``: ``.json``; ``csv``: ``.csv``, ``.txt``; ``npy``: ``.npy``
  (:mod:`~shapemorph.io.points_reader`);
- ``svg``: ``.svg``, ``.svgz`` [svg] (:mod:`~shapemorph.io.svg_reader`);
- ``image``: ``.png``, ``.apng``, ``.jpg``, ``.jpeg``, ``.gif``, ``.bmp``,
  ``.tif``, ``.tiff``, ``.webp``, ``.pbm``, ``.pgm``, ``.ppm`` [raster]
  (:mod:`~shapemorph.io.raster_reader`);
- ``font``: ``.ttf``, ``.otf``, ``.ttc``, ``.otc``, ``.woff``, ``.woff2``
  [fonts], always with a glyph (:mod:`~shapemorph.io.font_reader`).

Every reader returns a :class:`ShapeData` in the package's single frame: ``(x,
y)`` float64, y up, closed contours not repeating their first point, outer
contours counter-clockwise and holes clockwise.  Anything wrong with a file is
an :class:`~shapemorph.errors.InputFileError` whose one-line message starts
with the file path.  Options that do not apply to a format are ignored, so one
set of command-line options can be passed to a source and a target of
different kinds.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from shapemorph.errors import InputFileError, VertexLimitError
from shapemorph.geometry.contour import signed_area

__all__ = [
    "FORMATS",
    "MAX_INPUT_BYTES",
    "ShapeData",
    "assemble_shape",
    "check_input_file",
    "format_for_path",
    "main_contour",
    "read_shape",
]

FORMATS = ("json", "csv", "npy", "svg", "image", "font")

#: Largest input file read, in bytes (200 MiB).
MAX_INPUT_BYTES = 200 * 2**20

_EXTENSIONS = {
    ".json": "json",
    ".csv": "csv",
    ".txt": "csv",
    ".npy": "npy",
    ".svg": "svg",
    ".svgz": "svg",
    **dict.fromkeys(
        (".png", ".apng", ".jpg", ".jpeg", ".gif", ".bmp", ".tif", ".tiff", ".webp",
         ".pbm", ".pgm", ".ppm"),
        "image",
    ),
    **dict.fromkeys((".ttf", ".otf", ".ttc", ".otc", ".woff", ".woff2"), "font"),
}
_FONT_EXTENSIONS = frozenset(ext for ext, fmt in _EXTENSIONS.items() if fmt == "font")




@dataclass(frozen=True)
class ShapeData:
    """The contours read from one file, in the package's frame.

    Attributes
    ----------
    contours : tuple of (N, 2) ndarray
        Read-only C-contiguous float64 ``(x, y)``, y up; closed contours do
        not repeat their first point.
    closed : tuple of bool
        Whether each contour is closed.
    holes : tuple of bool
        Whether each contour is a hole (from the fill rule and containment).
        Outer contours run counter-clockwise, holes clockwise.
    parents : tuple of int
        For a hole, the index of its enclosing outer contour; -1 otherwise.
    source : str
        The file (or font and glyph) as named by the user, for messages.
    warnings : tuple of str
        Things the reader did that the user should know about.
    """

    contours: tuple[np.ndarray, ...]
    closed: tuple[bool, ...]
    holes: tuple[bool, ...]
    parents: tuple[int, ...]
    source: str
    warnings: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        n = len(self.contours)
        if not (len(self.closed) == len(self.holes) == len(self.parents) == n):
            raise ValueError(
                f"ShapeData needs one closed/hole/parent entry per contour: got {n} contours, "
                f"{len(self.closed)} closed, {len(self.holes)} holes, {len(self.parents)} parents"
            )
        frozen = []
        for c in self.contours:
            arr = np.array(c, dtype=np.float64, order="C", copy=True)
            if arr.ndim != 2 or arr.shape[1] != 2:
                raise ValueError(f"ShapeData contours must be (N, 2) arrays, got shape {arr.shape}")
            arr.setflags(write=False)
            frozen.append(arr)
        object.__setattr__(self, "contours", tuple(frozen))
        object.__setattr__(self, "closed", tuple(bool(c) for c in self.closed))
        object.__setattr__(self, "holes", tuple(bool(h) for h in self.holes))
        object.__setattr__(self, "parents", tuple(int(p) for p in self.parents))
        object.__setattr__(self, "warnings", tuple(str(w) for w in self.warnings))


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


def format_for_path(path: str | os.PathLike[str]) -> str | None:
    """The format implied by a file's extension (one of :data:`FORMATS`), or None."""
    return _EXTENSIONS.get(Path(path).suffix.lower())


def _exists(path: Path) -> bool:
    try:
        return path.exists()
    except (OSError, ValueError):  # ValueError: embedded NUL byte
        return False


def _split_font_spec(
    spec: str, fmt: str | None, glyph: str | None
) -> tuple[Path, int, str | None] | None:
    """``(font_file, face_index, glyph)`` if ``spec`` names a font, else None."""
    from shapemorph.io import font_reader

    if fmt not in (None, "font"):
        return None
    whole = Path(spec)
    if _exists(whole):
        if fmt == "font" or whole.suffix.lower() in _FONT_EXTENSIONS:
            return whole, 0, glyph
        return None
    if ":" in spec:
        left, right = spec.rsplit(":", 1)
        if left and Path(left).suffix.lower() in _FONT_EXTENSIONS:
            return Path(left), 0, right
        if left and _exists(Path(left)):
            return (Path(left), 0, right) if fmt == "font" else None
        if left:
            found = font_reader.resolve_font_name(left)
            if found is not None:
                return found[0], found[1], right
    if fmt == "font" or glyph is not None:
        found = font_reader.resolve_font_name(spec)
        if found is not None:
            return found[0], found[1], glyph
    return None


def read_shape(
    spec: str | os.PathLike[str],
    *,
    fmt: str | None = None,
    element: str | None = None,
    tolerance: float | None = None,
    threshold: float | None = None,
    invert: bool = False,
    min_area: float | None = None,
    glyph: str | None = None,
    max_vertices: int | None = None,
) -> ShapeData:
    """Read the contours of one shape from a file.

    Parameters
    ----------
    spec : str or path
        A file path, or a font glyph ``FONT.ttf:A``, ``FONT.otf:U+0042``,
        ``FONT.ttf:glyphname`` or ``Family Name:A`` (a system font resolved by
        fontconfig ``fc-match``).  The spec is split on its last ``:`` only if
        the part before it is a font file or a font name fontconfig knows.
    fmt : {"json", "csv", "npy", "svg", "image", "font"}, optional
        Overrides the format implied by the extension.
    element : str, optional
        SVG: the id of the element to read (default: the largest filled shape).
    tolerance : float, optional
        SVG and fonts: largest distance between a curve and its polygon, as a
        fraction of the shape's bounding-box diagonal (default
        :data:`~shapemorph.io.svg_reader.DEFAULT_TOLERANCE_REL`).
    threshold : float, optional
        Images: the grey level (0 black to 1 white; alpha for transparent
        images) separating shape from background (default: Otsu).
    invert : bool, optional
        Images: take the other class as the shape than the automatic choice.
    min_area : float, optional
        Images: contours enclosing fewer square pixels are dropped (default
        0.1 % of the image area).
    glyph : str, optional
        Fonts: the glyph (character, ``U+XXXX`` or glyph name) when ``spec``
        does not name one; a glyph named in ``spec`` takes precedence.
    max_vertices : int, optional
        Refuse a shape of more vertices (all contours together).  SVG files
        whose path data alone already exceeds it are refused before they are
        parsed.

    Returns
    -------
    ShapeData

    Raises
    ------
    VertexLimitError
        If the shape has more than ``max_vertices`` vertices (an
        :class:`~shapemorph.errors.InputFileError`).
    InputFileError
        If the file is missing, a folder, empty, too large, of an unknown
        format, or does not hold a usable shape; the message starts with the
        file path.
    MissingDependencyError
        If the format needs an optional package that is not installed.
    ValueError
        If ``fmt`` or an option value is not allowed.
    """
    if fmt is not None and fmt not in FORMATS:
        raise ValueError(f"fmt must be one of {', '.join(FORMATS)}; got {fmt!r}")
    if max_vertices is not None and not (isinstance(max_vertices, (int, np.integer)) and max_vertices >= 1):
        raise ValueError(f"max_vertices must be a whole number >= 1, got {max_vertices!r}")
    shape = _read(os.fspath(spec), fmt, element, tolerance, threshold, invert, min_area, glyph, max_vertices)
    n = sum(len(c) for c in shape.contours)
    if max_vertices is not None and n > max_vertices:
        raise VertexLimitError(shape.source, n, int(max_vertices))
    return shape


def _read(spec, fmt, element, tolerance, threshold, invert, min_area, glyph, max_vertices) -> ShapeData:
    font = _split_font_spec(spec, fmt, glyph)
    if font is not None:
        from shapemorph.io import font_reader

        font_path, face_index, glyph_spec = font
        return font_reader.read_font_glyph(
            font_path, glyph_spec, face_index=face_index, tolerance=tolerance, source=spec
        )
    path = Path(spec)
    check_input_file(path)
    kind = fmt or format_for_path(path)
    if kind is None:
        known = ", ".join(sorted(_EXTENSIONS))
        raise InputFileError(
            f"{path}: unknown input format {path.suffix or '(no extension)'!r}; "
            f"expected one of {known} (or choose the format explicitly)"
        )
    if kind in ("json", "csv", "npy"):
        from shapemorph.io import points_reader

        return {"json": points_reader.read_json, "csv": points_reader.read_csv,
                "npy": points_reader.read_npy}[kind](path)
    if kind == "svg":
        from shapemorph.io import svg_reader

        return svg_reader.read_svg(path, element=element, tolerance=tolerance, max_vertices=max_vertices)
    if kind == "image":
        from shapemorph.io import raster_reader

        return raster_reader.read_image(path, threshold=threshold, invert=invert, min_area=min_area)
    from shapemorph.io import font_reader

    return font_reader.read_font_glyph(path, glyph, tolerance=tolerance, source=spec)


def assemble_shape(
    contours: list[np.ndarray],
    closed: list[bool],
    *,
    source: str,
    fill_rule: str = "nonzero",
    holes: list[bool] | None = None,
    warnings: list[str] | tuple[str, ...] = (),
) -> ShapeData:
    """Nest and orient the contours a reader found, and wrap them up.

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

    Raises
    ------
    InputFileError
        If a stated hole is open or lies inside no outer contour.
    """
    from shapemorph.geometry.nesting import assign_parents, classify_contours, orient_contours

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
    return ShapeData(
        contours=tuple(out),
        closed=tuple(closed),
        holes=tuple(hole_flags),
        parents=tuple(parents),
        source=source,
        warnings=tuple(warnings),
    )


def main_contour(shape: ShapeData) -> tuple[np.ndarray, bool, list[str]]:
    """The one contour a single-contour morph uses.

    That is the outer contour of the largest part, a part being an outer
    contour minus its holes.  A shape with no closed contour gives its open
    contour with the largest bounding box.

    Parameters
    ----------
    shape : ShapeData

    Returns
    -------
    points : (N, 2) ndarray
        Read-only; counter-clockwise if closed.
    closed : bool
    warnings : list of str
        One warning if other contours were dropped.  ``shape.warnings`` are
        not repeated here.

    Raises
    ------
    InputFileError
        If the shape has no contour.
    """
    n = len(shape.contours)
    if n == 0:
        raise InputFileError(f"{shape.source}: holds no contour")
    net = np.zeros(n)
    outer = [k for k in range(n) if shape.closed[k] and not shape.holes[k]]
    for k in outer:
        net[k] = abs(signed_area(shape.contours[k]))
    for k in range(n):
        if shape.holes[k] and shape.parents[k] >= 0:
            net[shape.parents[k]] -= abs(signed_area(shape.contours[k]))
    if outer:
        best = max(outer, key=lambda k: (net[k], -k))
    else:
        extent = [float(np.hypot(*np.ptp(c, axis=0))) if len(c) else 0.0 for c in shape.contours]
        best = max(range(n), key=lambda k: (extent[k], -k))
    warnings = []
    if n > 1:
        warnings.append(
            f"{shape.source}: has {n} contours; using the outer contour of the largest part "
            "(multi-contour morphing not used)"
        )
    return shape.contours[best], shape.closed[best], warnings
