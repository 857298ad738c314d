"""MP4 output: H.264 through imageio-ffmpeg, which ships its own ffmpeg binary.

``imageio_ffmpeg.write_frames`` (the backend of imageio's ffmpeg plugin) is
used directly because ``imageio.v2.get_writer`` picks its plugin by file
extension and refuses the ``.part`` name of the atomic temporary file.
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Callable, Sequence
from pathlib import Path

from numpy.typing import ArrayLike

from shapemorph.errors import MissingDependencyError
from shapemorph.io.atomic import atomic_path, check_output_path
from shapemorph.io.render import RenderOptions, _import_pil, as_frames, as_times, render_frame, view_transform

__all__ = ["write_mp4"]

# x264 constant rate factor: 18 is visually lossless for flat-coloured shapes and still small.
_CRF = 18


def _import_ffmpeg():  # noqa: ANN202 - returns a module
    try:
        import imageio_ffmpeg
    except ImportError as exc:
        raise MissingDependencyError("imageio-ffmpeg", "video", "Writing MP4 video") from exc
    return imageio_ffmpeg


def write_mp4(
    path: str | os.PathLike[str],
    frames: Sequence[Sequence[ArrayLike]],
    holes: Sequence[bool],
    ts: ArrayLike,
    *,
    options: RenderOptions = RenderOptions(),
    progress: Callable[[int, int], None] | None = None,
) -> Path:
    """Write an H.264 MP4 (yuv420p, plays in browsers and common players).

    yuv420p needs even dimensions, so an odd width or height is rounded up by
    one pixel.  MP4 has no alpha: a transparent background is drawn white.
    Frames are rendered and encoded one at a time.

    Parameters
    ----------
    path : str or path-like
        Output file.
    frames : sequence of sequence of (N_c, 2) array_like
        ``T`` frames, y up, in display order.
    holes : sequence of bool
        One flag per contour.
    ts : (T,) array_like
        Morph time of each frame.
    options : RenderOptions, optional
    progress : callable, optional
        ``progress(done, total)`` after each encoded frame.

    Returns
    -------
    Path
        The written file.

    Raises
    ------
    MissingDependencyError
        If imageio-ffmpeg or Pillow is missing (extra ``video``).
    """
    check_output_path(path)
    imageio_ffmpeg = _import_ffmpeg()
    try:
        _import_pil()
    except MissingDependencyError as exc:
        raise MissingDependencyError("pillow", "video", "Writing MP4 video") from exc
    checked, flags = as_frames(frames, holes)
    as_times(ts, len(checked))
    width, height = options.size
    even = dataclasses.replace(options, size=(width + width % 2, height + height % 2))
    view = view_transform(checked, even)
    background = "white" if even.transparent else None
    with atomic_path(path) as tmp:
        encoder = imageio_ffmpeg.write_frames(
            str(tmp),
            even.size,
            fps=float(even.fps),
            codec="libx264",
            pix_fmt_out="yuv420p",
            quality=None,
            macro_block_size=2,
            ffmpeg_log_level="error",
            # The temporary name ends in ".part", so ffmpeg is told the container.
            output_params=["-crf", str(_CRF), "-movflags", "+faststart", "-f", "mp4"],
        )
        try:
            encoder.send(None)
            for i, frame in enumerate(checked):
                image = render_frame(frame, flags, view, even, background=background)
                encoder.send(image.convert("RGB").tobytes())
                if progress is not None:
                    progress(i + 1, len(checked))
        finally:
            encoder.close()  # waits for ffmpeg, so nothing writes the file after it is removed
    return Path(path)
