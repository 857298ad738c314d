"""What every frame writer shares: its signature, the early output check and the atomic write.

A format module writes its file with one *encoder*,
``encode(tmp, shapes, ts, options, progress)``, which fills the temporary
file (or folder) ``tmp``, and exposes ``write_FORMAT = frame_writer(encode)``;
one line of :data:`~shapemorph.io.writers.WRITERS` registers it.  The writer
checks the output path before any work, and renames the temporary file into
place only once the encoder has finished (:mod:`~shapemorph.io.atomic`), so a
failure or Ctrl-C leaves ``path`` as it was.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from pathlib import Path

from numpy.typing import ArrayLike

from shapemorph.io.base import with_parameters
from shapemorph.io.atomic import atomic_folder, atomic_path, check_output_folder, check_output_path
from shapemorph.io.render import RenderOptions
from shapemorph.shape import Shape

__all__ = ["Encoder", "FrameWriter", "Progress", "frame_writer"]

#: ``progress(done, total)``, called as frames are done.
Progress = Callable[[int, int], None]
#: Fills the temporary output ``tmp`` with the frames ``shapes`` at times ``ts``.
Encoder = Callable[[Path, Sequence[Shape], ArrayLike, RenderOptions, "Progress | None"], None]
#: ``write(path, shapes, ts, *, options=RenderOptions(), progress=None) -> Path``.
FrameWriter = Callable[..., Path]

_PARAMETERS = """
    Parameters
    ----------
    path : str or path-like
        Output {what}.
    shapes : sequence of Shape
        ``T`` frames, y up, in display order, with fixed vertex counts (may be
        lazy: it is iterated twice).
    ts : (T,) array_like
        Morph time of each frame.
    options : RenderOptions, optional
        Size, fps, colours, widths, background and margin.
    progress : callable, optional
        ``progress(done, total)`` as frames are done.

    Returns
    -------
    Path
        The written {what}.
"""
def frame_writer(encode: Encoder, *, folder_of: Callable[[str], bool] | None = None) -> FrameWriter:
    """The writer of a format from its encoder (see the module notes).

    Parameters
    ----------
    encode : callable
        ``encode(tmp, shapes, ts, options, progress)``; its name without a
        leading ``_encode_`` names the writer ``write_...``, its docstring
        becomes the writer's, with the shared parameters added.
    folder_of : callable, optional
        For an output folder: tells the names of the files it may hold
        (:func:`~shapemorph.io.atomic.check_output_folder`); ``tmp`` is then a
        fresh folder that replaces ``path`` as a whole.

    Returns
    -------
    callable
        ``write(path, shapes, ts, *, options=RenderOptions(), progress=None) -> Path``.
    """

    def write(
        path: str | os.PathLike[str],
        shapes: Sequence[Shape],
        ts: ArrayLike,
        *,
        options: RenderOptions = RenderOptions(),
        progress: Progress | None = None,
    ) -> Path:
        if folder_of is not None:
            target = check_output_folder(path, folder_of)
            with atomic_folder(target, folder_of) as tmp:
                encode(tmp, shapes, ts, options, progress)
            return target
        check_output_path(path)
        with atomic_path(path) as tmp:
            encode(tmp, shapes, ts, options, progress)
        return Path(path)

    write.__name__ = write.__qualname__ = "write_" + encode.__name__.removeprefix("_encode_")
    write.__module__ = encode.__module__
    write.__doc__ = with_parameters(encode.__doc__, _PARAMETERS.format(what="folder" if folder_of else "file"))
    return write

