"""The output registry: pick a writer by explicit format or by the path's extension.

Each format is one module with one writer function, registered here by one
line of :data:`WRITERS`; writers are imported when first used, so a missing
optional dependency only matters for its own format.
"""

from __future__ import annotations

import importlib
import os
import warnings
from collections.abc import Callable, Sequence
from pathlib import Path

from numpy.typing import ArrayLike

from shapemorph.errors import InputFileError, ShapemorphWarning
from shapemorph.io.render import RenderOptions
from shapemorph.shape import Shape

__all__ = ["SUPPORTED_OUTPUTS", "WRITERS", "is_lottie_name", "output_format", "output_name", "warn_ignored_options",
           "write_format", "write_frames"]

#: Format -> "module:function" of its writer.
WRITERS: dict[str, str] = {
    "svg": "shapemorph.io.svg_writer:write_svg_filmstrip",
    "svg-animated": "shapemorph.io.svg_writer:write_animated_svg",
    "gif": "shapemorph.io.raster_writer:write_gif",
    "apng": "shapemorph.io.raster_writer:write_apng",
    "frames": "shapemorph.io.raster_writer:write_png_frames",
    "mp4": "shapemorph.io.video_writer:write_mp4",
    "html": "shapemorph.io.html_writer:write_html",
    "lottie": "shapemorph.io.lottie_writer:write_lottie",
    "dotlottie": "shapemorph.io.lottie_writer:write_dotlottie",
}

#: Everything ``-o`` accepts, for messages and help text.  ``".json"`` is
#: written by the caller (it stores the morph, not frames); ``"folder/"``
#: stands for a folder of PNG frames (a path ending in ``/`` or an existing folder).
SUPPORTED_OUTPUTS: tuple[str, ...] = (
    ".apng", ".gif", ".html", ".json", ".lottie", ".lottie.json", ".mp4", ".png", ".svg", "folder/",
)

# Format name -> extensions that select it.
_FORMATS: dict[str, tuple[str, ...]] = {
    "svg": (".svg",),
    "gif": (".gif",),
    "apng": (".apng", ".png"),
    "mp4": (".mp4",),
    "html": (".html", ".htm"),
    "lottie": (".lottie.json",),
    "dotlottie": (".lottie",),
    "frames": (),
}
_ALIASES = {"png": "apng", "folder": "frames", "png-frames": "frames", "htm": "html", "lottie.json": "lottie"}
# Format -> its name in messages.
_NAMES = {"json": "JSON", "svg": "SVG", "gif": "GIF", "apng": "APNG", "mp4": "MP4", "html": "HTML",
          "lottie": "Lottie", "dotlottie": "dotLottie", "frames": "PNG frames"}


def is_lottie_name(path: str | os.PathLike[str]) -> bool:
    """Whether ``path`` ends in ``.lottie.json`` (any case)."""
    return os.fspath(path).lower().endswith(".lottie.json")


def _supported() -> str:
    return ", ".join(SUPPORTED_OUTPUTS)


def output_format(path: str | os.PathLike[str], fmt: str | None = None) -> str:
    """The output format for ``path``: ``"svg"``, ``"gif"``, ``"apng"``, ``"mp4"``, ``"html"``, ``"lottie"``,
    ``"dotlottie"`` or ``"frames"``.

    Parameters
    ----------
    path : str or path-like
        Output path.  A string ending in ``/`` (or ``os.sep``), or an existing
        folder, means a folder of PNG frames.
    fmt : str, optional
        Explicit format (a name above, ``"png"``, ``"folder"``, or an
        extension such as ``".gif"``); overrides the extension.

    Returns
    -------
    str

    Raises
    ------
    InputFileError
        On an unknown format or extension, or ``.json`` (written by the caller).
    """
    if fmt is not None:
        key = str(fmt).strip().lower().lstrip(".")
        key = _ALIASES.get(key, key)
        if key == "json":
            raise InputFileError(f"{path}: JSON output stores the morph itself and is not written from frames")
        if key not in _FORMATS:
            raise InputFileError(f"{path}: unknown output format {fmt!r}; supported: {_supported()}")
        return key
    text = os.fspath(path)
    if text.endswith(("/", os.sep)) or Path(text).is_dir():
        return "frames"
    if is_lottie_name(text):
        return "lottie"
    ext = Path(text).suffix.lower()
    if ext == ".json":
        raise InputFileError(f"{path}: JSON output stores the morph itself and is not written from frames")
    for key, extensions in _FORMATS.items():
        if ext in extensions:
            return key
    shown = f"extension {ext!r}" if ext else "no extension"
    raise InputFileError(f"{path}: unsupported output ({shown}); supported: {_supported()}")


def output_name(stem: str, fmt: str | None = None) -> str:
    """The name of an output of format ``fmt`` called ``stem``: ``stem.svg``, ``stem.html``, ``stem/`` (PNG frames)...

    Parameters
    ----------
    stem : str
        The name without extension.
    fmt : str, optional
        A format name as :func:`output_format` takes it, or ``"json"``; an
        extension given as the format is kept (``"png"``: ``stem.png``).
        None: an SVG filmstrip.

    Raises
    ------
    InputFileError
        On an unknown format.
    """
    if fmt is None:
        return f"{stem}.svg"
    asked = str(fmt).strip().lower().lstrip(".")
    if asked == "json":
        return f"{stem}.json"
    kind = output_format(stem, fmt)
    if kind == "frames":
        return f"{stem}/"
    extensions = _FORMATS[kind]
    return stem + (f".{asked}" if f".{asked}" in extensions else extensions[0])


def _named_format(path: str | os.PathLike[str]) -> str | None:
    """The format the path's extension names (``"json"`` included), or None."""
    try:
        return output_format(path)
    except InputFileError:
        return "json" if Path(os.fspath(path)).suffix.lower() == ".json" else None


def warn_ignored_options(path: str | os.PathLike[str], kind: str, fmt: str | None, animate: bool) -> None:
    """Warn, in one line each, about what the output of format ``kind`` at ``path`` will not do as asked.

    ``animate`` only changes SVG output (every other format but JSON always
    animates, and JSON holds the frames as data); ``fmt`` chosen against the
    format the path's extension names writes the file in another format than
    its name says.

    Warns
    -----
    ShapemorphWarning
        For each of the two.
    """
    if animate and kind != "svg":
        warnings.warn(f"{path}: animate (--animate) only applies to SVG output; ignored for {_NAMES[kind]}",
                      ShapemorphWarning, stacklevel=3)
    named = _named_format(path) if fmt is not None else None
    if named is not None and named != kind:
        warnings.warn(f"{path}: written as {_NAMES[kind]} (--to {fmt}), though its extension says {_NAMES[named]}",
                      ShapemorphWarning, stacklevel=3)


def write_frames(
    path: str | os.PathLike[str],
    shapes: Sequence[Shape],
    ts: ArrayLike,
    *,
    fmt: str | None = None,
    options: RenderOptions = RenderOptions(),
    animate: bool = False,
    progress: Callable[[int, int], None] | None = None,
) -> Path:
    """Write frames in the format chosen by ``fmt`` or the path.

    ``.svg`` gives a filmstrip, or SMIL-animated paths with ``animate=True``
    (``animate`` does not affect the other formats, which always animate);
    ``.gif``; ``.apng`` or ``.png`` (APNG); ``.mp4``; ``.html`` (player);
    ``.lottie.json`` (Lottie animation); ``.lottie`` (the same, zipped as
    dotLottie); a path ending in ``/`` or an
    existing folder: ``frame_0000.png``, ...  Every output is written
    atomically: on failure nothing at ``path`` changes.  Closed parts are
    filled with the nonzero rule, open curves stroked; colours follow
    :mod:`~shapemorph.io.style` (explicit option > input paint > default).

    Parameters
    ----------
    path : str or path-like
        Output path.
    shapes : sequence of Shape
        ``T`` frames in display order, each with the same contours (e.g. from
        :meth:`~shapemorph.morph.Morph.shapes`); may be lazy, writers only
        iterate over it.
    ts : (T,) array_like
        Morph time of each frame (e.g. from :func:`~shapemorph.io.render.frame_times`).
    fmt : str, optional
        Explicit format, see :func:`output_format`.
    options : RenderOptions, optional
        Size, fps, colours, margin.
    animate : bool, optional
        SVG only: animated SVG instead of a filmstrip.
    progress : callable, optional
        Called as ``progress(done, total)`` after each frame.

    Returns
    -------
    Path
        The file or folder written.

    Raises
    ------
    InputFileError
        On an unsupported format or an output path that cannot be written.
    InvalidShapeError
        On inconsistent frames or times.
    MissingDependencyError
        If the format needs an optional package that is missing.

    Warns
    -----
    ShapemorphWarning
        If ``animate`` is given for another format than SVG, or ``fmt``
        against the format the extension names (:func:`warn_ignored_options`).
    """
    kind = output_format(path, fmt)
    warn_ignored_options(path, kind, fmt, animate)
    return write_format(path, shapes, ts, kind, options=options, animate=animate, progress=progress)


def write_format(
    path: str | os.PathLike[str],
    shapes: Sequence[Shape],
    ts: ArrayLike,
    kind: str,
    *,
    options: RenderOptions = RenderOptions(),
    animate: bool = False,
    progress: Callable[[int, int], None] | None = None,
) -> Path:
    """:func:`write_frames` in the format ``kind`` (of :func:`output_format`), the options already checked."""
    if kind == "svg" and animate:
        kind = "svg-animated"
    module, name = WRITERS[kind].split(":")
    writer = getattr(importlib.import_module(module), name)
    return writer(path, shapes, ts, options=options, progress=progress)
