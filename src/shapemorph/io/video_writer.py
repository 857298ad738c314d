"""MP4 output: H.264 through the ffmpeg binary that imageio-ffmpeg ships.

ffmpeg is run directly (raw RGB frames on its standard input) so that its
exit status is checked: a video it could not finish (a full disk, the file
size limit) is an error, never a short file renamed into place.  It runs in
its own session, so a Ctrl-C reaches shapemorph, which stops it and removes
the temporary file.
"""

from __future__ import annotations

import contextlib
import dataclasses
import os
import subprocess
import tempfile
import warnings
from collections.abc import Callable, Sequence
from pathlib import Path

from numpy.typing import ArrayLike

from shapemorph.errors import InputFileError, MissingDependencyError, ShapemorphWarning
from shapemorph.io.atomic import atomic_path, check_output_path
from shapemorph.io.raster import _import_pil, render_frame
from shapemorph.io.render import RenderOptions
from shapemorph.io.style import plan
from shapemorph.shape import Shape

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
    shapes: Sequence[Shape],
    ts: ArrayLike,
    *,
    options: RenderOptions = RenderOptions(),
    progress: Callable[[int, int], None] | None = None,
) -> Path:
    """Write an H.264 MP4 (yuv420p, plays in browsers and common players).

    yuv420p needs even dimensions, so an odd width or height is rounded up by
    one pixel (with a warning).  MP4 has no alpha: a transparent background
    is drawn white (with a warning).  Frames are rendered and encoded one at
    a time, so memory stays bounded however many there are.

    Parameters
    ----------
    path : str or path-like
        Output file.
    shapes : sequence of Shape
        ``T`` frames, y up, in display order (may be lazy: it is iterated twice).
    ts : (T,) array_like
        Morph time of each frame.
    options : RenderOptions, optional
    progress : callable, optional
        ``progress(done, total)`` after each encoded frame.

    Returns
    -------
    Path
        The written file.

    Warns
    -----
    ShapemorphWarning
        On an odd width or height, or a transparent background.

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
    width, height = options.size
    even = dataclasses.replace(options, size=(width + width % 2, height + height % 2))
    if even.size != options.size:
        warnings.warn(f"MP4 (yuv420p) needs an even width and height: {width}x{height} is written as "
                      f"{even.size[0]}x{even.size[1]}; give an even --size to choose", ShapemorphWarning, stacklevel=2)
    if even.transparent:
        warnings.warn("MP4 has no alpha channel: the transparent background is drawn white; "
                      "use .apng, .png frames or .html to keep transparency", ShapemorphWarning, stacklevel=2)
    drawing = plan(shapes, ts, even)
    background = "white" if even.transparent else None
    total = drawing.scan.n_frames
    with atomic_path(path) as tmp, tempfile.TemporaryFile() as log:
        cmd = [
            imageio_ffmpeg.get_ffmpeg_exe(), "-y", "-nostdin", "-loglevel", "error",
            "-f", "rawvideo", "-pix_fmt", "rgb24", "-s", f"{even.size[0]}x{even.size[1]}",
            "-r", f"{float(even.fps):g}", "-i", "-",
            "-an", "-vcodec", "libx264", "-pix_fmt", "yuv420p", "-crf", str(_CRF),
            # The temporary name ends in ".part", so ffmpeg is told the container.
            "-movflags", "+faststart", "-f", "mp4", str(tmp),
        ]
        proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.DEVNULL, stderr=log,
                                start_new_session=True)
        try:
            try:
                for i, shape in enumerate(shapes):
                    image = render_frame(shape, drawing, even, background=background)
                    proc.stdin.write(image.convert("RGB").tobytes())
                    if progress is not None:
                        progress(i + 1, total)
            except BrokenPipeError:
                pass  # ffmpeg stopped: its exit status and message tell why
            finally:
                with contextlib.suppress(BrokenPipeError):
                    proc.stdin.close()
            code = proc.wait()
        except BaseException:
            proc.kill()
            proc.wait()  # so nothing writes the file after it is removed
            raise
        if code != 0:
            log.seek(0)
            lines = [ln.strip() for ln in log.read().decode(errors="replace").splitlines() if ln.strip()]
            reason = lines[-1] if lines else f"exit status {code}"
            raise InputFileError(f"{path}: cannot be written (the video encoder failed: {reason})")
    return Path(path)
