"""Writing a morph to a file: its frame times from the options, then the writer of the format."""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path

import numpy as np

from shapemorph.errors import InputFileError
from shapemorph.io.atomic import check_output_path
from shapemorph.io.json_writer import morph_document, write_json
from shapemorph.io.render import RenderOptions, frame_times
from shapemorph.io.writers import output_format, write_frames

__all__ = ["MAX_FRAMES", "MAX_FRAME_VERTICES", "save_format", "save_morph"]

#: Most frames written by default (``max_frames`` raises it).
MAX_FRAMES = 10_000
#: Most frames x vertices held at once by default (16 bytes each).
MAX_FRAME_VERTICES = 50_000_000
_MAX_BUFFERED_PIXELS = 2**28  # pixels of the frames a GIF or APNG is assembled from in memory


def save_format(path: str | os.PathLike[str], fmt: str | None = None) -> str:
    """``"json"`` or the frame format :func:`~shapemorph.io.writers.output_format` gives."""
    text = os.fspath(path)
    if (fmt or "").lower().lstrip(".") == "json" or (fmt is None and Path(text).suffix.lower() == ".json"):
        return "json"
    return output_format(text, fmt)


def save_morph(
    morph,
    path: str | os.PathLike[str],
    *,
    frames: int | None = None,
    duration: float | None = None,
    fmt: str | None = None,
    animate: bool = False,
    easing: str = "linear",
    loop: str = "forward",
    options: RenderOptions | None = None,
    max_frames: int = MAX_FRAMES,
    progress: Callable[[int, int], None] | None = None,
    document: Callable[[np.ndarray], dict] | None = None,
) -> Path:
    """Write ``morph`` to ``path`` in the format of its extension (or ``fmt``).

    Parameters
    ----------
    morph : Morph
    path : str or path-like
        ``.json`` (frames as data), ``.svg`` (a filmstrip, or animated with
        ``animate``), ``.gif``, ``.apng``/``.png``, ``.mp4``, ``.html``, or a
        folder ending in ``/`` for PNG frames.
    frames : int, optional
        Frames, both ends included (default 11 for JSON and SVG filmstrips,
        else 50).
    duration : float, optional
        Seconds of animation instead of ``frames``: ``round(duration * fps)`` frames.
    fmt, animate, easing, loop
        Format override; SVG animation; timing (``"linear"`` or
        ``"ease-in-out"``) and ``"forward"`` or ``"pingpong"`` of animations.
    options : RenderOptions, optional
        Size, fps, colours.
    max_frames : int, optional
        Refuse more frames than this.
    document : callable, optional
        ``document(ts) -> dict``: the JSON document at times ``ts`` (default
        :func:`~shapemorph.io.json_writer.morph_document`; a keyframe chain
        passes its own).

    Returns
    -------
    Path

    Raises
    ------
    ValueError
        On both ``frames`` and ``duration``, or more frames than the limits allow.
    InputFileError
        On an unknown format or an output path that cannot be written.
    """
    options = options or RenderOptions()
    kind = save_format(path, fmt)
    if kind != "frames":
        check_output_path(path)
    still = kind == "json" or (kind == "svg" and not animate)
    if frames is not None and duration is not None:
        raise ValueError("give either frames or duration, not both")
    if duration is not None:
        n = max(2, int(round(duration * options.fps)))
    else:
        n = int(frames) if frames is not None else (11 if still else 50)
    if n < 1:
        raise ValueError(f"frames must be at least 1, got {n}")
    if n > max_frames:
        raise ValueError(f"{n} frames is more than the limit of {max_frames}; use fewer frames or raise the limit")
    if n * morph.n_vertices > MAX_FRAME_VERTICES:
        raise InputFileError(f"{path}: {n} frames of {morph.n_vertices} vertices is more than "
                             f"{MAX_FRAME_VERTICES} vertices in all; use fewer frames")
    width, height = options.size
    if kind in ("gif", "apng") and n * width * height > _MAX_BUFFERED_PIXELS:
        raise ValueError(f"{n} frames of {width}x{height} pixels is more than the {_MAX_BUFFERED_PIXELS} pixels "
                         "a GIF or APNG is built from in memory; lower the size or the frame count")
    ts = np.linspace(0.0, 1.0, n) if still and n > 1 else (np.zeros(1) if still else frame_times(n, easing, loop))
    if kind == "json":
        write_json(path, document(ts) if document is not None else morph_document(morph, ts))
        return Path(path)
    return write_frames(path, morph.shapes(ts), ts, fmt=fmt, options=options, animate=animate, progress=progress)
