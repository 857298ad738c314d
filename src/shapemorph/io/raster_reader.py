"""Raster silhouettes (PNG, JPEG, GIF, BMP, TIFF, WebP, ...).

The image is loaded with Pillow and traced with scikit-image (extra
``raster``).  Nothing is simplified: every crossing of the threshold between
two pixel centres becomes a vertex (subpixel, by linear interpolation).

Intensity
    An opaque image is converted to grey levels in [0, 1].  An image with
    transparency is traced on its alpha channel (opaque is shape, the
    colours are ignored) when its border is mostly transparent: then alpha
    is what separates shape from background.  When its border is mostly
    opaque (a drawing on an opaque background with a few transparent
    pixels), it is traced by brightness, composited over white.  Either way
    a warning says which was used.
Which class is the shape
    The threshold (default: Otsu's) splits the pixels into dark and light
    (transparent and opaque on the alpha channel).  The shape is the class
    that does *not* cover most of the image border, so a dark shape on a
    light background and a light shape on a dark one both work; ties go to
    dark.  ``invert=True`` takes the other class, whichever that is.  One
    warning line says which class was taken, except for the plain case that
    needs none: an opaque image whose dark pixels are the shape, found
    automatically.  A result covering (nearly) the whole image is refused:
    it means nothing told the shape from a background.
Frame
    Pixel ``(row, col)`` has its centre at ``x = col + 0.5``,
    ``y = height - (row + 0.5)``: the image covers ``[0, width] x [0,
    height]``, y up, one unit per pixel.
Specks
    Contours enclosing less than ``min_area`` square pixels are dropped (holes
    as well as parts); the default is :data:`DEFAULT_MIN_AREA_REL` of the
    image area (0.1 %).  The image is padded with background, so shapes that
    touch the border still get closed contours.
Memory
    The image is held as one 8- or 16-bit plane (1 or 2 bytes a pixel) with a
    table of its grey levels; only the bounding box of the shape, plus a
    pixel of margin, is converted to floating point for tracing.  A
    full-frame shape near :data:`MAX_PIXELS` needs about 1.5 GB, a small
    shape on a large background little more than the plane itself.
"""

from __future__ import annotations

import contextlib
import io
import struct
import threading
import warnings as _warnings
from pathlib import Path
from typing import Any

import numpy as np

from shapemorph.errors import InputFileError, InputLimitError, MissingDependencyError, ShapemorphWarning
from shapemorph.geometry.nesting import signed_areas
from shapemorph.shape import Shape
from shapemorph.io.base import MAX_INPUT_BYTES, assemble_shape
from shapemorph.io.streams import input_name, load_input

__all__ = ["DEFAULT_MIN_AREA_REL", "MAX_PIXELS", "WHOLE_CANVAS_REL", "read_image"]

#: Default speck size, as a fraction of the image area.
DEFAULT_MIN_AREA_REL = 1e-3
#: Largest image traced by default, in pixels (Pillow's own decompression-bomb warning level).
MAX_PIXELS = 89_478_485
#: A shape covering this fraction of the image or more is refused (nothing told it from a background).
WHOLE_CANVAS_REL = 0.98
_PILLOW_LOCK = threading.Lock()


def _import_raster() -> tuple[Any, Any, Any]:
    try:
        from PIL import Image
    except ImportError:
        raise MissingDependencyError("pillow", "raster", "Reading images") from None
    try:
        from skimage import filters, measure
    except ImportError:
        raise MissingDependencyError("scikit-image", "raster", "Reading images") from None
    return Image, filters, measure


@contextlib.contextmanager
def _pillow_limit(Image: Any, max_pixels: int):
    """Pillow's own decompression-bomb check off while opening: ``max_pixels`` is checked on the header instead."""
    with _PILLOW_LOCK:
        saved = Image.MAX_IMAGE_PIXELS
        Image.MAX_IMAGE_PIXELS = None
        try:
            yield
        finally:
            Image.MAX_IMAGE_PIXELS = saved


def _planes(name: str, raw: bytes, Image: Any, notes: list[str], max_pixels: int):
    """``(grey, levels, alpha)``: the image as a grey plane with its level table, and its alpha plane or None."""
    try:
        with _warnings.catch_warnings():
            _warnings.simplefilter("error", Image.DecompressionBombWarning)
            with _pillow_limit(Image, max_pixels), Image.open(io.BytesIO(raw)) as img:
                n_frames = getattr(img, "n_frames", 1)
                if img.width * img.height > max_pixels:
                    raise InputLimitError(name, f"is {img.width}x{img.height} pixels", "max_pixels", max_pixels)
                img.load()
                if n_frames > 1:
                    notes.append(f"{name}: has {n_frames} frames; using the first")
                return _to_planes(img)
    except InputFileError:
        raise
    except Image.UnidentifiedImageError:
        raise InputFileError(f"{name}: is not an image Pillow can read") from None
    except (Image.DecompressionBombError, Image.DecompressionBombWarning):
        raise InputLimitError(name, "has too many pixels", "max_pixels", max_pixels) from None
    except (OSError, ValueError, SyntaxError, EOFError, IndexError, TypeError, KeyError,
            MemoryError, ZeroDivisionError, struct.error) as exc:
        # Pillow's decoders report damaged and truncated data with any of these.
        raise InputFileError(f"{name}: is a damaged or truncated image ({exc})") from None


_LEVELS_8 = np.arange(256) / 255.0
# Pixels counted or converted at once.
_COUNT_CHUNK = 1 << 22
_LEVELS_16 = np.arange(65536) / 65535.0


def _to_planes(img: Any) -> tuple[np.ndarray, np.ndarray | None, np.ndarray | None]:
    """``(plane, levels, alpha)``: the grey level in [0, 1] of each pixel is ``levels[plane]``.

    8- and 16-bit images stay integer planes (1 or 2 bytes a pixel); the
    table holds the same float64 values a whole-image conversion would give.
    32-bit images come as float64 grey levels, ``levels`` None.  ``alpha``
    is the 8-bit alpha plane of an image with transparency, else None; its
    grey plane is then composited over white.
    """
    mode = img.mode
    has_alpha = mode in ("RGBA", "LA", "PA", "La", "RGBa") or (
        mode == "P" and "transparency" in img.info
    ) or (mode in ("L", "RGB") and "transparency" in img.info)
    if has_alpha:
        rgba = img if mode in ("RGBA", "LA") else img.convert("RGBA")
        alpha = np.asarray(rgba.getchannel("A"), dtype=np.uint8)
        if alpha.min() < 255:
            grey = np.asarray(rgba.convert("L") if rgba.mode != "LA" else rgba.getchannel("L"), dtype=np.uint16)
            # Over white: grey * a + 255 * (1 - a), rounded, in 8 bits.
            grey = ((grey * alpha + 255 * (255 - alpha.astype(np.uint16)) + 127) // 255).astype(np.uint8)
            return grey, _LEVELS_8, alpha
        del alpha
    if mode in ("I;16", "I;16B", "I;16L", "I;16N"):
        return np.asarray(img, dtype=np.uint16), _LEVELS_16, None
    if mode in ("I", "F"):
        grey = np.asarray(img, dtype=np.float64)
        top = 65535.0 if mode == "I" and grey.min() >= 0 and grey.max() <= 65535 else None
        if top is None:
            lo, hi = float(grey.min()), float(grey.max())
            if mode == "F" and lo >= 0.0 and hi <= 1.0:
                lo, hi = 0.0, 1.0
            grey = (grey - lo) / (hi - lo) if hi > lo else np.zeros_like(grey)
        else:
            grey = grey / top
        return grey, None, None
    return np.asarray(img if mode == "L" else img.convert("L"), dtype=np.uint8), _LEVELS_8, None


def _border(mask: np.ndarray) -> np.ndarray:
    return np.concatenate([mask[0], mask[-1], mask[1:-1, 0], mask[1:-1, -1]])


def _choose_alpha(alpha: np.ndarray, threshold: float | None, filters: Any) -> tuple[bool, str]:
    """Whether alpha separates shape from background (the image's border is mostly transparent), and why."""
    level = float(threshold) if threshold is not None else _otsu(alpha, _LEVELS_8, filters)
    opaque = _where_true(_LEVELS_8 > level, alpha)
    border = _border(opaque)
    if 2 * np.count_nonzero(border) < border.size:
        return True, "traced by its alpha channel"
    return False, (f"traced by brightness, not by its alpha channel: its border is mostly opaque "
                   f"({100 * np.count_nonzero(border) / border.size:.0f} %), so transparency is not what "
                   "separates shape from background")


def _class_note(how: str, is_alpha: bool, shape_is_light: bool, invert: bool, light_border_rel: float) -> str:
    """The one line saying how an image was traced and which class of pixels is the shape."""
    light, dark = ("opaque", "transparent") if is_alpha else ("light", "dark")
    shape, other = (light, dark) if shape_is_light else (dark, light)
    on_border = 100 * (light_border_rel if shape_is_light else 1.0 - light_border_rel)  # the shape's share
    if invert:
        return (f"{how}; the shape is the {shape} pixels, as --invert asks (without it, the {other} ones: "
                f"the {shape} ones cover {on_border:.0f} % of the border)")
    return (f"{how}; the shape is the {shape} pixels, as the {other} ones cover {100 - on_border:.0f} % "
            f"of the border (--invert takes the {other} ones)")


def _where_true(table: np.ndarray, plane: np.ndarray) -> np.ndarray:
    """``table[plane]`` for a boolean table that is all True at one end and all False at the other.

    A single comparison of the plane with the first (or last) True entry, so
    that no pixel-sized index array is made.
    """
    true = np.flatnonzero(table)
    if true.size == 0:
        return np.zeros(plane.shape, dtype=bool)
    if true.size == table.size:
        return np.ones(plane.shape, dtype=bool)
    if table[-1]:
        return plane >= true[0]
    return plane <= true[-1]


def _otsu(plane: np.ndarray, levels: np.ndarray | None, filters: Any) -> float:
    """Otsu's threshold of the grey levels, from the histogram of the plane values.

    The histogram of the distinct levels weighted by their pixel counts has
    the same bins and counts as that of the whole float image, so the
    threshold is the one :func:`skimage.filters.threshold_otsu` finds there.
    """
    if levels is None:
        return float(filters.threshold_otsu(plane))
    flat = plane.reshape(-1)
    counts = np.zeros(levels.size, dtype=np.int64)
    for start in range(0, flat.size, _COUNT_CHUNK):  # bincount makes a pixel-sized index array
        counts += np.bincount(flat[start : start + _COUNT_CHUNK], minlength=levels.size)
    present = np.flatnonzero(counts)
    hist, edges = np.histogram(levels[present], bins=256, weights=counts[present])
    return float(filters.threshold_otsu(hist=(hist, (edges[:-1] + edges[1:]) / 2.0)))


def read_image(
    path: str | Path,
    *,
    threshold: float | None = None,
    invert: bool = False,
    min_area: float | None = None,
    max_pixels: int = MAX_PIXELS,
    max_bytes: int = MAX_INPUT_BYTES,
    repair: bool = False,
    data: bytes | None = None,
) -> Shape:
    """Trace the silhouette in an image.

    Parameters
    ----------
    path : str or Path
    threshold : float, optional
        Level in [0, 1] (grey, or alpha for transparent images) between shape
        and background; default Otsu's threshold.
    invert : bool, optional
        Take as the shape the class the automatic rule would call background.
    min_area : float, optional
        Contours enclosing fewer square pixels are dropped; default 0.1 % of
        the image area.
    max_pixels : int, optional
        Most pixels (width times height), checked before the image is decoded.
    max_bytes : int, optional
        Largest file read.
    repair : bool, optional
        Accepted for the other readers' sake: traced contours never cross themselves.
    data : bytes, optional
        The file's bytes, when they do not come from ``path`` (which then only names it).

    Returns
    -------
    Shape
        In pixel units, y up; outer contours CCW, holes CW.

    Raises
    ------
    InputLimitError
        If the file or the image is larger than ``max_bytes`` or ``max_pixels``.
    InputFileError
        If the file is not a readable image, is all background or all
        foreground at the threshold, traces as the whole image, or holds no
        region larger than ``min_area``.
    MissingDependencyError
        If Pillow or scikit-image is missing.
    ValueError
        If ``threshold`` is not in (0, 1) or ``min_area`` is negative.
    """
    if threshold is not None and not (0.0 < _number(threshold, "threshold") < 1.0):
        raise ValueError(f"threshold must be in (0, 1) (0 black, 1 white), got {threshold}")
    if min_area is not None and not _number(min_area, "min_area") >= 0.0:
        raise ValueError(f"min_area must be >= 0 square pixels, got {min_area}")
    Image, filters, measure = _import_raster()
    raw = load_input(path, data=data, max_bytes=max_bytes)
    path = input_name(path)
    notes: list[str] = []
    plane, levels, alpha = _planes(path, raw, Image, notes, int(max_pixels))
    del raw
    has_alpha = alpha is not None
    is_alpha, how = _choose_alpha(alpha, threshold, filters) if has_alpha else (False, "traced by brightness")
    if is_alpha:
        plane, levels = alpha, _LEVELS_8
    del alpha
    height, width = plane.shape
    lo, hi = plane.min(), plane.max()  # levels increase with the plane values
    lo_level, hi_level = (float(lo), float(hi)) if levels is None else (float(levels[lo]), float(levels[hi]))
    if hi_level - lo_level <= 1e-12:
        raise InputFileError(
            f"{path}: is a single uniform {'alpha' if is_alpha else 'grey'} level; "
            "there is no shape to trace (all background or all foreground)"
        )
    level = float(threshold) if threshold is not None else _otsu(plane, levels, filters)
    light = plane > level if levels is None else _where_true(levels > level, plane)
    if light.all() or not light.any():
        raise InputFileError(
            f"{path}: every pixel is on one side of the threshold {level:.3g}; "
            "there is no shape to trace (all background or all foreground)"
        )
    border = _border(light)
    shape_is_light = 2 * np.count_nonzero(border) < border.size
    if invert:
        shape_is_light = not shape_is_light
    if has_alpha or shape_is_light or invert:  # a dark shape found on an opaque image needs no note
        notes.append(f"{path}: " + _class_note(how, is_alpha, shape_is_light, invert,
                                                np.count_nonzero(border) / border.size))
    del light
    # Trace a field in which the shape is high, padded with background.
    if levels is None:
        def field(values: np.ndarray) -> np.ndarray:
            return values if shape_is_light else 1.0 - values
    else:
        table = levels if shape_is_light else 1.0 - levels
        field = table.__getitem__
    field_level = level if shape_is_light else 1.0 - level
    field_min = min(float(field(np.array([lo, hi])).min()), field_level)
    background = field_min - 1.0
    high = field(plane) > field_level if levels is None else _where_true(table > field_level, plane)
    # Only cells with a corner above the level hold contour points: trace the bounding box of
    # those pixels with a pixel of margin, padded with background as the whole image would be.
    rows, cols = np.flatnonzero(high.any(axis=1)), np.flatnonzero(high.any(axis=0))
    del high
    raw: list[np.ndarray] = []
    r0 = c0 = 0
    if rows.size:
        r0, r1 = max(int(rows[0]) - 1, 0), min(int(rows[-1]) + 2, height)
        c0, c1 = max(int(cols[0]) - 1, 0), min(int(cols[-1]) + 2, width)
        padded = np.full((r1 - r0 + 2, c1 - c0 + 2), background)
        step = max(1, _COUNT_CHUNK // (c1 - c0))
        for r in range(r0, r1, step):  # in bands: no pixel-sized temporaries
            padded[1 + r - r0 : 1 + min(r + step, r1) - r0, 1:-1] = field(plane[r : min(r + step, r1), c0:c1])
        del plane
        raw = measure.find_contours(padded, field_level, fully_connected="high")
        del padded
    speck = DEFAULT_MIN_AREA_REL * width * height if min_area is None else float(min_area)
    traced = []
    for rc in raw:
        # Padding closes every contour; find_contours repeats the first point.
        if len(rc) > 1 and np.all(rc[0] == rc[-1]):
            rc = rc[:-1]
        if len(rc) >= 3:
            # Undo the crop and the padding, then (row, col) of pixel centres -> (x, y) up.
            if r0 or c0:
                rc = rc + np.array([r0, c0], dtype=np.float64)
            traced.append(np.column_stack([rc[:, 1] - 0.5, height - (rc[:, 0] - 0.5)]))
    areas = np.abs(signed_areas(traced))
    contours = [c for c, a in zip(traced, areas) if a >= speck]
    dropped = len(raw) - len(contours)
    if not contours:
        raise InputFileError(
            f"{path}: no region encloses {speck:.4g} square pixels or more "
            "(lower min_area, or check threshold/invert)"
        )
    if dropped:
        notes.append(f"{path}: dropped {dropped} speck(s) smaller than {speck:.4g} square pixels")
    shape = assemble_shape(contours, [True] * len(contours), source=path, fill_rule="evenodd")
    net = sum(abs(float(a)) * (-1 if h else 1) for a, h in zip(signed_areas(list(shape.contours)), shape.holes))
    if net >= WHOLE_CANVAS_REL * width * height:
        raise InputFileError(
            f"{path}: the shape traced covers {100 * net / (width * height):.0f} % of the image: nothing told it "
            "from a background; try --invert or --threshold, or an image with a plain background"
        )
    for message in notes:
        _warnings.warn(message, ShapemorphWarning, stacklevel=2)
    return shape


def _number(value: object, name: str) -> float:
    try:
        return float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number, got {value!r}") from None
