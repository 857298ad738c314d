"""The input registry: :func:`read` picks a reader by explicit format or by extension.

Each format is one module with one reader function, registered here by one
line of :data:`READERS` (its function and the options it takes) and its
extensions in ``_EXTENSIONS``; readers are imported when first used, so a
missing optional dependency only matters for its own format.  Options that
do not apply to a format are ignored, so one set of command-line options can
be passed to a source and a target of different kinds.
"""

from __future__ import annotations

import importlib
import os
from pathlib import Path

import numpy as np

from shapemorph.errors import InputFileError, VertexLimitError
from shapemorph.io.base import check_input_file
from shapemorph.shape import Shape

__all__ = ["FORMATS", "READERS", "format_for_path", "read"]

#: Format -> ("module:function", the options the function takes).
READERS: dict[str, tuple[str, tuple[str, ...]]] = {
    "json": ("shapemorph.io.points_reader:read_json", ()),
    "csv": ("shapemorph.io.points_reader:read_csv", ()),
    "npy": ("shapemorph.io.points_reader:read_npy", ()),
    "svg": ("shapemorph.io.svg_reader:read_svg", ("element", "tolerance", "max_vertices")),
    "image": ("shapemorph.io.raster_reader:read_image", ("threshold", "invert", "min_area")),
    "font": ("shapemorph.io.font_reader:read_font_glyph", ("glyph", "tolerance", "source")),
}
FORMATS = tuple(READERS)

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


def read(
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
) -> Shape:
    """Read a shape from a file.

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
        :data:`~shapemorph.geometry.curves.DEFAULT_TOLERANCE_REL`).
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
    Shape
        Named after ``spec`` (``shape.name``); what the reader did that the
        user should know about (a contour dropped...) is issued as a
        :class:`~shapemorph.errors.ShapemorphWarning`.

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
    if max_vertices is not None and shape.n_vertices > max_vertices:
        raise VertexLimitError(shape.name, shape.n_vertices, int(max_vertices))
    return shape


def _read(spec, fmt, element, tolerance, threshold, invert, min_area, glyph, max_vertices) -> Shape:
    font = _split_font_spec(spec, fmt, glyph)
    if font is not None:
        font_path, face_index, glyph_spec = font
        return _reader("font")(font_path, glyph_spec, face_index=face_index, tolerance=tolerance, source=spec)
    path = Path(spec)
    check_input_file(path)
    kind = fmt or format_for_path(path)
    if kind is None:
        known = ", ".join(sorted(_EXTENSIONS))
        raise InputFileError(
            f"{path}: unknown input format {path.suffix or '(no extension)'!r}; "
            f"expected one of {known} (or choose the format explicitly)"
        )
    options = {"element": element, "tolerance": tolerance, "max_vertices": max_vertices, "threshold": threshold,
               "invert": invert, "min_area": min_area, "glyph": glyph, "source": spec}
    reader = _reader(kind)
    wanted = READERS[kind][1]
    return reader(path, **{k: options[k] for k in wanted})


def _reader(kind: str):
    """The reader function of a format, imported when first used."""
    module, _ = READERS[kind][0].split(":")
    return getattr(importlib.import_module(module), READERS[kind][0].split(":")[1])
