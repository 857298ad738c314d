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
import signal
import subprocess
import tempfile
import warnings
from collections.abc import Iterator, Sequence
from pathlib import Path

from numpy.typing import ArrayLike

from shapemorph.errors import ShapemorphWarning, import_optional
from shapemorph.io.frame_writer import Progress, frame_writer
from shapemorph.io.raster import import_pil, render_frame
from shapemorph.io.render import RenderOptions
from shapemorph.io.style import plan
from shapemorph.shape import Shape

__all__ = ["write_mp4"]

# x264 constant rate factor: 18 is visually lossless for flat-coloured shapes and still small.
_CRF = 18


def _encode_mp4(tmp: Path, shapes: Sequence[Shape], ts: ArrayLike, options: RenderOptions,
                progress: Progress | None) -> None:
    """Write an H.264 MP4 (yuv420p, plays in browsers and common players).

    yuv420p needs even dimensions, so an odd width or height is rounded up by
    one pixel (with a warning).  MP4 has no alpha: a transparent background
    is drawn white (with a warning).  Frames are rendered and encoded one at
    a time, so memory stays bounded however many there are.

    Warns
    -----
    ShapemorphWarning
        On an odd width or height, or a transparent background.

    Raises
    ------
    MissingDependencyError
        If imageio-ffmpeg or Pillow is missing (extra ``video``).
    """
    imageio_ffmpeg = import_optional("imageio_ffmpeg", "imageio-ffmpeg", "video", "Writing MP4 video")
    import_pil("Writing MP4 video", "video")
    width, height = options.size
    even = dataclasses.replace(options, size=(width + width % 2, height + height % 2))
    if even.size != options.size:
        warnings.warn(f"MP4 (yuv420p) needs an even width and height: {width}x{height} is written as "
                      f"{even.size[0]}x{even.size[1]}; give an even --size to choose", ShapemorphWarning, stacklevel=3)
    if even.transparent:
        warnings.warn("MP4 has no alpha channel: the transparent background is drawn white; "
                      "use .apng, .png frames or .html to keep transparency", ShapemorphWarning, stacklevel=3)
    drawing = plan(shapes, ts, even)
    background = "white" if even.transparent else None
    total = drawing.scan.n_frames
    with tempfile.TemporaryFile() as log:
        cmd = [
            imageio_ffmpeg.get_ffmpeg_exe(), "-y", "-nostdin", "-loglevel", "error",
            "-f", "rawvideo", "-pix_fmt", "rgb24", "-s", f"{even.size[0]}x{even.size[1]}",
            "-r", f"{float(even.fps):g}", "-i", "-",
            "-an", "-vcodec", "libx264", "-pix_fmt", "yuv420p", "-crf", str(_CRF),
            # The temporary name ends in ".part", so ffmpeg is told the container.
            "-movflags", "+faststart", "-f", "mp4", str(tmp),
        ]
        proc = None
        try:
            with _interrupts_held():  # an interrupt while ffmpeg starts would leave it writing the file
                proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.DEVNULL, stderr=log,
                                        start_new_session=True)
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
            if proc is not None:
                proc.kill()
                proc.wait()  # so nothing writes the file after it is removed
            raise
        if code != 0:
            log.seek(0)
            lines = [ln.strip() for ln in log.read().decode(errors="replace").splitlines() if ln.strip()]
            reason = lines[-1] if lines else f"exit status {code}"
            raise OSError(f"the video encoder failed: {reason}")  # the writer names the output


@contextlib.contextmanager
def _interrupts_held() -> Iterator[None]:
    """Ctrl-C and SIGTERM held back for the block, delivered as it ends (in the main thread).

    Starting a process is not atomic: an interrupt between its fork and the
    return of its handle would leave ffmpeg running in its own session,
    writing the temporary file after the clean-up removed it.  Blocking the
    signals is not enough: the kernel may hand one to another thread (a
    numerical library's workers), whose C handler still makes the main
    thread's Python handler run inside ``Popen``.  So the Python handlers
    themselves are swapped for one that only notes the signal, which is
    raised again once the block is done.
    """
    caught: list[int] = []

    def note(signum, frame) -> None:  # noqa: ANN001 - signal handler
        caught.append(signum)

    previous: dict | None = {}
    try:
        for s in (signal.SIGINT, signal.SIGTERM):
            if signal.getsignal(s) is not None:  # None: set outside Python, and could not be put back
                previous[s] = signal.signal(s, note)
    except ValueError:  # not the main thread, where no Python handler runs anyway
        previous = None
    try:
        yield
    finally:
        if previous is not None:
            for s, handler in previous.items():
                signal.signal(s, handler)
            if caught:
                signal.raise_signal(caught[0])


write_mp4 = frame_writer(_encode_mp4)
