"""The input registry: :func:`read` picks a reader by explicit format, by extension or by content.

Standard input (``-``) and other streams (pipes, FIFOs, devices) are read
first, within the byte limit and a silence timeout
(:mod:`~shapemorph.io.streams`); their format comes from ``fmt`` or from
their first bytes (:func:`sniff_format`).  Each format is one module with one reader function, registered here by one
line of :data:`READERS` (its function and the options it takes) and its
extensions in ``_EXTENSIONS``; readers are imported when first used, so a
missing optional dependency only matters for its own format.  Options that
do not apply to a format are ignored, so one set of command-line options can
be passed to a source and a target of different kinds.
"""

from __future__ import annotations

import importlib
import os
import warnings
from pathlib import Path

import numpy as np

from shapemorph.errors import InputFileError, ShapemorphWarning, VertexLimitError
from shapemorph.io.base import MAX_INPUT_BYTES, check_input_file
from shapemorph.io.raster_reader import MAX_PIXELS
from shapemorph.io.streams import input_name, is_stream, read_stream
from shapemorph.io.svg_document import MAX_ELEMENTS
from shapemorph.shape import Shape

__all__ = ["FORMATS", "MAX_ELEMENTS", "MAX_PIXELS", "READERS", "format_for_path", "read", "sniff_format"]

_COMMON = ("data", "max_bytes", "repair")
#: Format -> ("module:function", the options the function takes).
READERS: dict[str, tuple[str, tuple[str, ...]]] = {
    "json": ("shapemorph.io.points_reader:read_json", (*_COMMON, "max_vertices")),
    "csv": ("shapemorph.io.points_reader:read_csv", (*_COMMON, "max_vertices")),
    "npy": ("shapemorph.io.points_reader:read_npy", (*_COMMON, "max_vertices")),
    "svg": ("shapemorph.io.svg_reader:read_svg", (*_COMMON, "element", "tolerance", "max_vertices", "max_elements")),
    "image": ("shapemorph.io.raster_reader:read_image", (*_COMMON, "threshold", "invert", "min_area", "max_pixels")),
    "font": ("shapemorph.io.font_reader:read_font_glyph", (*_COMMON, "glyph", "tolerance", "source")),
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


_MAGIC = (
    (b"\x93NUMPY", "npy"), (b"\x1f\x8b", "svg"), (b"\x89PNG", "image"), (b"\xff\xd8\xff", "image"),
    (b"GIF8", "image"), (b"BM", "image"), (b"II*\x00", "image"), (b"MM\x00*", "image"), (b"RIFF", "image"),
    (b"\x00\x01\x00\x00", "font"), (b"OTTO", "font"), (b"true", "font"), (b"ttcf", "font"),
    (b"wOFF", "font"), (b"wOF2", "font"),
)


def sniff_format(data: bytes) -> str | None:
    """The format of an input told by its first bytes (for standard input and pipes), or None."""
    for magic, kind in _MAGIC:
        if data.startswith(magic):
            return kind
    if data[:2] in (b"P1", b"P2", b"P3", b"P4", b"P5", b"P6") and data[2:3].isspace():
        return "image"
    head = data[:4096]
    for bom, codec in ((b"\xef\xbb\xbf", "utf-8"), (b"\xff\xfe", "utf-16"), (b"\xfe\xff", "utf-16")):
        if head.startswith(bom):
            head = head.decode(codec, errors="ignore").lstrip("\ufeff").encode("utf-8")
            break
    text = head.lstrip()
    if text.startswith(b"<"):
        return "svg"
    if text.startswith((b"{", b"[")):
        return "json"
    if text[:1].isdigit() or text[:1] in (b"+", b"-", b".", b"#") or text[:1].isalpha():
        return "csv"
    return None


def _bundled_example(spec: str) -> str | None:
    """The file of a bundled example named by ``spec`` (``star``, ``heart``...), unless a file of that name exists.

    Such a file comes first, as any path given, with a warning naming both
    (a folder of that name hides nothing: :func:`~shapemorph.examples.hidden_by_a_file`).
    """
    from shapemorph.examples import example_path, hidden_by_a_file, names_example

    if names_example(spec):
        return example_path(spec)
    if hidden_by_a_file(spec):
        warnings.warn(f"{spec}: read the file {spec} of the current folder, not the bundled shape of that name; "
                      f"give ./{spec} to read the file without this warning, or {example_path(spec)} for the "
                      "bundled shape", ShapemorphWarning, stacklevel=4)
    return None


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
    if whole.suffix.lower() in _FONT_EXTENSIONS:
        found_file = font_reader.find_font_file(spec)
        if found_file is not None:
            return found_file, 0, glyph
    if ":" in spec:
        left, right = spec.rsplit(":", 1)
        if left and Path(left).suffix.lower() in _FONT_EXTENSIONS:
            if not _exists(Path(left)):
                found_file = font_reader.find_font_file(left)
                if found_file is not None:
                    return found_file, 0, right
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


def _split_svg_spec(spec: str, fmt: str | None) -> tuple[Path, list[str]] | None:
    """``(svg_file, elements)`` if ``spec`` is ``FILE.svg#ID`` (ids or ``TAG:N``, comma-separated), else None.

    A file whose own name holds the ``#`` is read as it is.

    Raises
    ------
    InputFileError
        If the part before the ``#`` is a file but not an SVG, or no element follows the ``#``.
    """
    if "#" not in spec or _exists(Path(spec)):
        return None
    left, right = spec.rsplit("#", 1)
    if not left or not _exists(Path(left)):
        return None
    if (fmt or format_for_path(Path(left))) != "svg":
        raise InputFileError(f"{spec}: '#' picks elements of an SVG file, and {left} is not one")
    picked = [e.strip() for e in right.split(",") if e.strip()]
    if not picked:
        raise InputFileError(f"{spec}: no element named after '#' (an id, or TAG:N such as path:2)")
    return Path(left), picked


def _refuse_missing_font(spec: str, fmt: str | None, glyph: str | None) -> None:
    """Say that no installed font has the name in ``spec`` (``Family:GLYPH``, or a family with a glyph asked for).

    Called when ``spec`` is no file and no font was found for it; a spec
    that looks like a file path is left to the missing file's error.
    """
    family, sep, glyph_part = spec.rpartition(":")
    if not sep and (fmt == "font" or glyph is not None):
        family = spec
    elif not (sep and family and glyph_part):
        return
    if (any(c in family for c in "/\\") or any(c in glyph_part for c in "/\\") or _exists(Path(family))
            or format_for_path(family) is not None):  # a file name: the missing file's error says it
        return
    from shapemorph.io.font_reader import fontconfig_available

    why = f"no installed font is named {family!r}" if fontconfig_available() else (
        f"fontconfig (fc-match) is not installed to find a font named {family!r}")
    raise InputFileError(f"{spec}: no such file, and {why}")


def read(
    spec: str | os.PathLike[str],
    *,
    fmt: str | None = None,
    element: str | list[str] | tuple[str, ...] | None = None,
    tolerance: float | None = None,
    threshold: float | None = None,
    invert: bool = False,
    min_area: float | None = None,
    glyph: str | None = None,
    max_vertices: int | None = None,
    repair: bool = False,
    max_bytes: int = MAX_INPUT_BYTES,
    max_pixels: int = MAX_PIXELS,
    max_elements: int = MAX_ELEMENTS,
) -> Shape:
    """Read a shape from a file, a pipe or standard input.

    Parameters
    ----------
    spec : str or path
        A file path; the name of a bundled example (``star``, ``heart``,
        ``person_arms_down``, ``person_arms_up``) where no file of that name
        exists (a file of that name comes first, with a warning naming the
        bundled shape's path; a folder of that name does not); ``-`` for standard input (or a pipe, FIFO or device),
        its format told by ``fmt`` or its first bytes; or a font glyph
        ``FONT.ttf:A``, ``FONT.otf:U+0042``, ``FONT.ttf:glyphname`` (a font
        file not found as given is looked up by its file name among the
        installed fonts) or ``Family Name:A`` (a system font resolved by
        fontconfig ``fc-match``).  The spec is split on its last ``:`` only
        if the part before it is a font file or a font name fontconfig knows.
        An SVG file may name the elements to read after a ``#``
        (``drawing.svg#cat``, ``drawing.svg#path:2,path:3``), which then
        take precedence over ``element``: each input of a morph its own.
    fmt : {"json", "csv", "npy", "svg", "image", "font"}, optional
        The format of a file or of standard input, overriding the one its
        extension (or first bytes) implies.  A bundled example named by
        ``spec`` is always read as the example it is.
    element : str or list of str, optional
        SVG: the elements to read, each an id or ``TAG:N`` (the N-th
        ``<TAG>`` of the file, counting from 1: ``path:1`` is the first
        ``<path>``); default: everything the drawing fills.
    tolerance : float, optional
        SVG and fonts: largest distance between a curve and its polygon, as a
        fraction of the shape's bounding-box diagonal (default
        :data:`~shapemorph.geometry.curves.DEFAULT_TOLERANCE_REL`).
    threshold : float, optional
        Images: the level (0 black to 1 white, or of alpha) separating shape
        from background (default: Otsu).
    invert : bool, optional
        Images: take the other class as the shape than the automatic choice.
    min_area : float, optional
        Images: contours enclosing fewer square pixels are dropped (default
        0.1 % of the image area).
    glyph : str, optional
        Fonts: the glyph (character, ``U+XXXX`` or glyph name) when ``spec``
        does not name one; a glyph named in ``spec`` takes precedence.
    max_vertices : int, optional
        Refuse a shape of more vertices (all contours together).  Inputs
        whose raw data already shows more (SVG path data, NPY headers, large
        JSON and CSV files) are refused before they are parsed.
    repair : bool, optional
        Split closed outlines that cross themselves (a figure eight, a bow
        tie) into loops that do not, by the input's fill rule, instead of
        refusing them.
    max_bytes : int, optional
        Largest input read, in bytes (an ``.svgz`` after inflating it).
    max_pixels : int, optional
        Images: most pixels (width times height), checked before decoding.
    max_elements : int, optional
        SVG: most elements in the file, elements drawn (``<use>`` copies
        included) and subpaths read.

    Returns
    -------
    Shape
        Named after ``spec`` (``shape.name``); what the reader did that the
        user should know about (a contour dropped...) is issued as a
        :class:`~shapemorph.errors.ShapemorphWarning`.

    Raises
    ------
    VertexLimitError, InputLimitError
        If the input exceeds ``max_vertices`` or one of the other limits (an
        :class:`~shapemorph.errors.InputFileError`, naming the limit).
    InputFileError
        If the file is missing, a folder, empty, of an unknown format, or
        does not hold a usable shape; the message starts with the input's name.
    MissingDependencyError
        If the format needs an optional package that is not installed.
    ValueError
        If ``fmt`` or an option value is not allowed.
    """
    if fmt is not None and fmt not in FORMATS:
        raise ValueError(f"fmt must be one of {', '.join(FORMATS)}; got {fmt!r}")
    for name, value in (("max_vertices", max_vertices), ("max_bytes", max_bytes), ("max_pixels", max_pixels),
                        ("max_elements", max_elements)):
        if value is not None and not (isinstance(value, (int, np.integer)) and not isinstance(value, bool)
                                      and value >= 1):
            raise ValueError(f"{name} must be a whole number >= 1, got {value!r}")
    options = {"element": element, "tolerance": tolerance, "max_vertices": max_vertices, "threshold": threshold,
               "invert": invert, "min_area": min_area, "glyph": glyph, "repair": bool(repair),
               "max_bytes": int(max_bytes), "max_pixels": int(max_pixels), "max_elements": int(max_elements),
               "data": None}
    shape = _read(os.fspath(spec), fmt, options)
    if max_vertices is not None and shape.n_vertices > max_vertices:
        raise VertexLimitError(shape.name, shape.n_vertices, int(max_vertices))
    return shape


def _read(spec: str, fmt: str | None, options: dict) -> Shape:
    if is_stream(spec):
        name = input_name(spec)
        options["data"] = read_stream(spec, max_bytes=options["max_bytes"])
        kind = fmt or format_for_path(spec) or sniff_format(options["data"])
        if kind is None:
            raise InputFileError(f"{name}: the format cannot be told from the data; choose it with --from FORMAT (fmt= in Python)")
        options["source"] = name
        return _call(kind, spec, options)
    bundled = _bundled_example(spec)
    if bundled is not None:  # read as what it is: ``fmt`` tells the format of the user's own inputs
        return _read(bundled, None, options)
    font = _split_font_spec(spec, fmt, options["glyph"])
    if font is not None:
        font_path, face_index, glyph_spec = font
        wanted = {k: options[k] for k in ("tolerance", "max_bytes", "repair")}
        return _reader("font")(font_path, glyph_spec, face_index=face_index, source=spec, **wanted)
    path = Path(spec)
    svg_element = _split_svg_spec(spec, fmt)
    if svg_element is not None:
        path, options["element"] = svg_element
    elif fmt in (None, "font") and not _exists(path):
        _refuse_missing_font(spec, fmt, options["glyph"])
    check_input_file(path, max_bytes=options["max_bytes"])
    kind = fmt or format_for_path(path)
    if kind is None:
        known = ", ".join(sorted(_EXTENSIONS))
        raise InputFileError(
            f"{path}: unknown input format {path.suffix or '(no extension)'!r}; "
            f"expected one of {known} (or choose the format with --from FORMAT, fmt= in Python)"
        )
    options["source"] = spec
    return _call(kind, path, options)


def _call(kind: str, path, options: dict) -> Shape:
    wanted = READERS[kind][1]
    if kind == "font":
        return _reader(kind)(path, options["glyph"], **{k: options[k] for k in wanted if k != "glyph"})
    return _reader(kind)(path, **{k: options[k] for k in wanted})


def _reader(kind: str):
    """The reader function of a format, imported when first used."""
    module, function = READERS[kind][0].split(":")
    return getattr(importlib.import_module(module), function)
