"""Writing a morph to a file: its frame times from the options, then the writer of the format.

Frames reach the writers as :class:`MorphFrames`, computed chunk by chunk
whenever a writer iterates over them, so MP4, PNG frames and JSON stream:
memory stays bounded however many frames are asked for.  The formats that
hold every frame at once (SVG, HTML, Lottie; GIF and APNG as pixels) are
limited by the number of vertices or pixels kept.
"""

from __future__ import annotations

import dataclasses
import difflib
import inspect
import os
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from shapemorph.errors import InputFileError
from shapemorph.io.atomic import check_output_folder, check_output_path
from shapemorph.io.json_writer import write_json, write_morph_json
from shapemorph.io.lottie_writer import SAMPLES_PER_FRAME, write_morph_lottie
from shapemorph.io.raster_writer import is_frame_file
from shapemorph.io.render import RenderOptions, frame_times
from shapemorph.io.writers import output_format, warn_ignored_options, write_format
from shapemorph.layout import even_times
from shapemorph.shape import Shape

__all__ = ["MAX_FRAMES", "MAX_FRAME_VERTICES", "MorphFrames", "STREAMED", "check_output", "save_format", "save_morph",
           "save_with"]

#: Most frames written by default (``max_frames`` raises it).
MAX_FRAMES = 10_000
#: Most frames x vertices held at once by the formats that keep every frame (16 bytes each).
MAX_FRAME_VERTICES = 50_000_000
#: Formats written frame by frame, in bounded memory.
STREAMED = ("frames", "json", "mp4")
_MAX_BUFFERED_PIXELS = 2**28  # pixels of the frames a GIF or APNG is assembled from in memory
_CHUNK = 64  # frames evaluated at once when streaming


@dataclass(frozen=True, eq=False)
class MorphFrames(Sequence[Shape]):
    """The frames of ``morph`` at times ``ts`` as shapes, computed ``chunk`` at a time when iterated.

    Attributes
    ----------
    morph : Morph
    ts : (T,) ndarray
    chunk : int
    """

    morph: object
    ts: np.ndarray
    chunk: int = _CHUNK

    def __len__(self) -> int:
        return int(self.ts.size)

    def __getitem__(self, index):  # noqa: ANN001, ANN204 - int or slice, as for any sequence
        if isinstance(index, slice):
            return self.morph.shapes(self.ts[index])
        i = range(len(self))[index]
        return self.morph.shapes(self.ts[i : i + 1])[0]

    def __iter__(self) -> Iterator[Shape]:
        for start in range(0, len(self), self.chunk):
            yield from self.morph.shapes(self.ts[start : start + self.chunk])


def save_format(path: str | os.PathLike[str], fmt: str | None = None) -> str:
    """``"json"`` or the frame format :func:`~shapemorph.io.writers.output_format` gives."""
    text = os.fspath(path)
    if fmt is None:
        try:
            return output_format(text)
        except InputFileError:
            if Path(text).suffix.lower() == ".json":
                return "json"
            raise
    if fmt.lower().lstrip(".") == "json":
        return "json"
    return output_format(text, fmt)


def check_output(path: str | os.PathLike[str], fmt: str | None = None) -> str:
    """Check, before any work, that ``path`` can be written in its format; returns the format.

    Raises
    ------
    InputFileError
        On an unknown format, a missing or read-only folder, or a frames
        folder that holds other files than ``frame_NNNN.png``.
    """
    kind = save_format(path, fmt)
    if kind == "frames":
        check_output_folder(os.fspath(path).rstrip("/\\") or ".", is_frame_file)
    else:
        check_output_path(path)
    return kind


def _frame_count(kind: str, animate: bool, frames: int | None, duration: float | None, fps: float) -> int:
    still = kind == "json" or (kind == "svg" and not animate)
    if frames is not None and duration is not None:
        raise ValueError("give either frames or duration, not both")
    if duration is not None:
        return max(2, int(round(duration * fps)))
    return int(frames) if frames is not None else (11 if still else 50)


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
    size: tuple[int, int] | None = None,
    fps: float | None = None,
    fill: str | None = None,
    stroke: str | None = None,
    stroke_width: float | None = None,
    background: str | None = None,
    max_frames: int = MAX_FRAMES,
    progress: Callable[[int, int], None] | None = None,
    document: Callable[[np.ndarray], dict] | None = None,
) -> Path:
    """Write ``morph`` to ``path`` in the format of its extension (or ``fmt``).

    The keywords are the options of ``shapemorph morph`` (``--frames``,
    ``--duration``, ``--to``, ``--animate``, ``--easing``, ``--loop``,
    ``--size``, ``--fps``, ``--fill``, ``--stroke``, ``--stroke-width``,
    ``--background``, ``--max-frames``), with the same defaults.

    Parameters
    ----------
    morph : Morph
    path : str or path-like
        ``.json`` (frames as data), ``.svg`` (a filmstrip, or animated with
        ``animate``), ``.gif``, ``.apng``/``.png``, ``.mp4``, ``.html``,
        ``.lottie.json``, ``.lottie`` (dotLottie), or a folder ending in ``/`` for PNG frames.
    frames : int, optional
        Frames, both ends included (default 11 for JSON and SVG filmstrips,
        else 50).
    duration : float, optional
        Seconds of animation instead of ``frames``: ``round(duration * fps)`` frames.
    fmt, animate, easing, loop
        Format override; SVG animation; timing (``"linear"`` or
        ``"ease-in-out"``) and ``"forward"`` or ``"pingpong"`` of animations.
    options : RenderOptions, optional
        Size, fps, colours (explicit colours override the inputs' paints).
    size, fps, fill, stroke, stroke_width, background : optional
        Fields of :class:`~shapemorph.io.render.RenderOptions`, overriding
        those of ``options`` (``size`` as ``(width, height)``; colours as CSS
        names or hex; ``fill``/``stroke`` left out: the inputs' own paints).
    max_frames : int, optional
        Refuse more frames than this (MP4, PNG frames and JSON are streamed,
        so a higher limit only costs time and disk).
    document : callable, optional
        ``document(ts) -> dict``: the JSON document at times ``ts``, written
        at once (default: :func:`~shapemorph.io.json_writer.morph_document`,
        or ``chain_document`` for a keyframe chain, streamed).

    Returns
    -------
    Path

    Raises
    ------
    ValueError
        On both ``frames`` and ``duration``, or more frames than the limits allow.
    InputFileError
        On an unknown format or an output path that cannot be written.

    Warns
    -----
    ShapemorphWarning
        If ``animate`` is given for another format than SVG, or ``fmt``
        against the format the extension names
        (:func:`~shapemorph.io.writers.warn_ignored_options`).
    """
    given = {"size": size, "fps": fps, "fill": fill, "stroke": stroke, "stroke_width": stroke_width,
             "background": background}
    options = dataclasses.replace(options or RenderOptions(), **{k: v for k, v in given.items() if v is not None})
    kind = check_output(path, fmt)
    warn_ignored_options(path, kind, fmt, animate)
    n = _frame_count(kind, animate, frames, duration, options.fps)
    if n < 1:
        raise ValueError(f"frames must be at least 1, got {n}")
    if n > max_frames:
        raise ValueError(f"{n} frames is more than the limit of {max_frames} frames; "
                         "use fewer frames or raise the limit (--max-frames)")
    held = n * (SAMPLES_PER_FRAME if kind in ("lottie", "dotlottie") else 1)  # Lottie samples between frames too
    if kind not in STREAMED and held * morph.n_vertices > MAX_FRAME_VERTICES:
        raise InputFileError(f"{path}: {held} frames of {morph.n_vertices} vertices is more than "
                             f"{MAX_FRAME_VERTICES} vertices in all, which {kind} output holds at once; "
                             "use fewer frames, or MP4, PNG frames or JSON, which are streamed")
    width, height = options.size
    if kind in ("gif", "apng") and n * width * height > _MAX_BUFFERED_PIXELS:
        raise ValueError(f"{n} frames of {width}x{height} pixels is more than the {_MAX_BUFFERED_PIXELS} pixels "
                         "a GIF or APNG is built from in memory; lower the size or the frame count")
    still = kind == "json" or (kind == "svg" and not animate)
    ts = even_times(n) if still else frame_times(n, easing, loop)
    if kind == "json":
        if document is not None:
            write_json(path, document(ts))
        else:
            write_morph_json(path, morph, ts)
        return Path(path)
    if kind in ("lottie", "dotlottie"):
        return write_morph_lottie(path, morph, n, easing=easing, loop=loop, options=options, progress=progress,
                                  zipped=kind == "dotlottie")
    return write_format(path, MorphFrames(morph, ts), ts, kind, options=options, animate=animate, progress=progress)


def save_with(method: str, morph, path: str | os.PathLike[str], options: dict) -> Path:  # noqa: ANN001
    """:func:`save_morph` for the public method ``method`` (``"Morph.save"``), whose name a wrong keyword's error gives.

    Raises
    ------
    TypeError
        On a keyword :func:`save_morph` does not take, naming ``method``,
        the nearest keyword it takes and all of them.
    """
    known = [name for name in inspect.signature(save_morph).parameters if name not in ("morph", "path")]
    for name in options:
        if name not in known:
            near = difflib.get_close_matches(name, known, n=1)
            hint = f" (did you mean {near[0]!r}?)" if near else ""
            raise TypeError(f"{method}() got an unexpected keyword argument {name!r}{hint}; "
                            f"it takes {', '.join(known)}")
    return save_morph(morph, path, **options)
