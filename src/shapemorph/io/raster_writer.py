"""Raster animation outputs with Pillow: GIF, APNG and a folder of PNG frames."""

from __future__ import annotations

import re
import warnings
from collections.abc import Callable, Iterable, Iterator, Sequence
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike

from shapemorph.errors import ShapemorphWarning
from shapemorph.io.frame_writer import Progress, frame_writer
from shapemorph.io.raster import import_pil, render_frame
from shapemorph.io.render import RenderOptions
from shapemorph.io.style import Plan, plan
from shapemorph.shape import Shape

__all__ = ["is_frame_file", "write_apng", "write_gif", "write_png_frames"]

# GIF stores 1-bit transparency: coverage below half is see-through.
_GIF_ALPHA_CUT = 128
_GIF_TRANSPARENT_INDEX = 255


def _planned(shapes: Sequence[Shape], ts: ArrayLike, options: RenderOptions) -> Plan:
    drawing = plan(shapes, ts, options)
    import_pil()
    return drawing


def _rendered(
    shapes: Iterable[Shape],
    drawing: Plan,
    options: RenderOptions,
    progress: Callable[[int, int], None] | None,
) -> Iterator:
    total = drawing.scan.n_frames
    for i, shape in enumerate(shapes):
        yield render_frame(shape, drawing, options)
        if progress is not None:
            progress(i + 1, total)


def _durations_ms(n_frames: int, fps: float, tick_ms: float) -> list[int]:
    # Round the cumulative clock, not each frame, so the average rate stays exact.
    clock = np.round(np.arange(n_frames + 1) * (1000.0 / fps) / tick_ms) * tick_ms
    return [max(int(tick_ms), int(d)) for d in np.diff(clock)]


def _to_gif_frames(images: Iterable, transparent: bool) -> list:  # PIL images in and out
    """Index RGBA frames for GIF: an exact palette when a frame has at most 255
    colours, else the nearest entries of one median-cut palette (built from the
    first such frame; all frames mix the same few colours)."""
    from PIL import Image

    shared = None
    out = []
    for image in images:
        a = np.array(image)
        if transparent:
            opaque = a[..., 3] >= _GIF_ALPHA_CUT
            a[~opaque] = 0
            a[opaque, 3] = 255
        else:
            a[..., 3] = 255
        packed = a.view("<u4").reshape(a.shape[:2])
        # getcolors counts in C with a hash table; np.unique would sort every pixel.
        counted = Image.frombytes("RGBA", image.size, a.tobytes()).getcolors(maxcolors=packed.size)
        colours = np.sort(np.array([r | g << 8 | b << 16 | al << 24 for _, (r, g, b, al) in counted], dtype="<u4"))
        solid = colours[colours >> 24 == 255]
        rgb = np.stack([solid & 255, (solid >> 8) & 255, (solid >> 16) & 255], axis=1).astype(np.int64)
        if solid.size <= _GIF_TRANSPARENT_INDEX:
            palette, nearest = rgb, np.arange(solid.size)
        else:
            if shared is None:
                q = image.convert("RGB").quantize(colors=255, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE)
                shared = np.array(q.getpalette()[: 3 * 255], dtype=np.int64).reshape(-1, 3)
            palette = shared
            nearest = np.argmin(((rgb[:, None, :] - palette[None, :, :]) ** 2).sum(axis=2), axis=1)
        lut = np.full(colours.size, _GIF_TRANSPARENT_INDEX, dtype=np.uint8)
        lut[colours >> 24 == 255] = nearest
        frame = Image.frombytes("P", image.size, lut[np.searchsorted(colours, packed)].tobytes())
        frame.putpalette(palette.astype(np.uint8).ravel().tolist() or [0, 0, 0])
        if transparent:
            frame.info["transparency"] = _GIF_TRANSPARENT_INDEX
        out.append(frame)
    return out


def _encode_gif(tmp: Path, shapes: Sequence[Shape], ts: ArrayLike, options: RenderOptions,
                progress: Progress | None) -> None:
    """Write a looping animated GIF.

    Frame delays come from ``options.fps`` in GIF's 10 ms ticks, rounded on
    the cumulative clock so the average rate is kept.  A transparent
    background becomes the GIF transparency index (1-bit: edge pixels with
    less than half coverage are transparent).  Pillow merges consecutive
    identical frames into one with the summed delay, so a file can hold fewer
    frames than given while playing for the same time.

    Warns
    -----
    ShapemorphWarning
        If ``options.fps > 50``: browsers slow GIF delays under 20 ms down to 100 ms.
    """
    if options.fps > 50:
        warnings.warn(
            f"fps={options.fps:g}: GIF delays under 20 ms are played at 100 ms by most browsers",
            ShapemorphWarning,
            stacklevel=3,
        )
    gif_frames = _to_gif_frames(_rendered(shapes, _planned(shapes, ts, options), options, progress), options.transparent)
    durations = _durations_ms(len(gif_frames), options.fps, 10.0)
    save = {
        "save_all": True,
        "append_images": gif_frames[1:],
        "duration": durations if len(gif_frames) > 1 else durations[0],
        "loop": 0,
        "optimize": False,
    }
    if options.transparent:
        save.update(transparency=_GIF_TRANSPARENT_INDEX, disposal=2)
    gif_frames[0].save(tmp, format="GIF", **save)


def _encode_apng(tmp: Path, shapes: Sequence[Shape], ts: ArrayLike, options: RenderOptions,
                 progress: Progress | None) -> None:
    """Write a looping animated PNG (APNG, ``.apng`` or ``.png``) with full alpha.

    Viewers without APNG support show the first frame.  As with GIF, Pillow
    merges consecutive identical frames and sums their delays.
    """
    images = list(_rendered(shapes, _planned(shapes, ts, options), options, progress))
    from PIL import PngImagePlugin

    durations = [float(d) for d in _durations_ms(len(images), options.fps, 1.0)]
    images[0].save(
        tmp,
        format="PNG",
        save_all=True,
        append_images=images[1:],
        duration=durations if len(images) > 1 else durations[0],
        loop=0,
        default_image=False,
        # Each frame replaces its region outright, so transparent pixels stay transparent.
        disposal=PngImagePlugin.Disposal.OP_NONE,
        blend=PngImagePlugin.Blend.OP_SOURCE,
    )


write_gif = frame_writer(_encode_gif)
write_apng = frame_writer(_encode_apng)


_FRAME_NAME = re.compile(r"frame_\d{4,}\.png")


def is_frame_file(name: str) -> bool:
    """Whether ``name`` is one of the ``frame_NNNN.png`` files :func:`write_png_frames` writes."""
    return _FRAME_NAME.fullmatch(name) is not None


def _encode_png_frames(tmp: Path, shapes: Sequence[Shape], ts: ArrayLike, options: RenderOptions,
                       progress: Progress | None) -> None:
    """Write one RGBA PNG per frame, ``frame_0000.png``, ``frame_0001.png``, ...

    Frames are rendered one at a time into a fresh hidden sibling folder,
    which then replaces ``path`` as a whole (see
    :func:`~shapemorph.io.atomic.atomic_folder`): readers see the old frames
    or all the new ones.  An existing folder may hold only
    ``frame_NNNN.png`` files, since it is replaced; its parent must exist.

    Raises
    ------
    InputFileError
        If ``path`` is an existing file, a folder holding other files, or its
        parent folder is missing or not writable.
    """
    drawing = _planned(shapes, ts, options)
    digits = max(4, len(str(drawing.scan.n_frames - 1)))
    for i, image in enumerate(_rendered(shapes, drawing, options, progress)):
        image.save(tmp / f"frame_{i:0{digits}d}.png", format="PNG")


write_png_frames = frame_writer(_encode_png_frames, folder_of=is_frame_file)
