"""Raster silhouettes (PNG, JPEG, GIF, BMP, TIFF, WebP, ...).

The image is loaded with Pillow and traced with scikit-image (extra
``raster``).  Nothing is simplified: every crossing of the threshold between
two pixel centres becomes a vertex (subpixel, by linear interpolation).

Intensity
    An image with any transparency is traced on its alpha channel:
    transparent is background, opaque is shape, the colours are ignored.  An
    opaque image is converted to grey levels in [0, 1].
Which class is the shape
    The threshold (default: Otsu's) splits the pixels into dark and light.
    The shape is the class that does *not* cover most of the image border, so
    a dark shape on a light background and a light shape on a dark one both
    work; ties go to dark.  ``invert=True`` takes the other class.
Frame
    Pixel ``(row, col)`` has its centre at ``x = col + 0.5``,
    ``y = height - (row + 0.5)``: the image covers ``[0, width] x [0,
    height]``, y up, one unit per pixel.
Specks
    Contours enclosing less than ``min_area`` square pixels are dropped (holes
    as well as parts); the default is :data:`DEFAULT_MIN_AREA_REL` of the
    image area (0.1 %).  The image is padded with background, so shapes that
    touch the border still get closed contours.
"""

from __future__ import annotations

import struct
import warnings as _warnings
from pathlib import Path
from typing import Any

import numpy as np

from shapemorph.errors import InputFileError, MissingDependencyError
from shapemorph.geometry.nesting import signed_areas
from shapemorph.io.readers import ShapeData, assemble_shape, check_input_file

__all__ = ["DEFAULT_MIN_AREA_REL", "MAX_PIXELS", "read_image"]

#: Default speck size, as a fraction of the image area.
DEFAULT_MIN_AREA_REL = 1e-3
#: Largest image traced, in pixels (Pillow's own decompression-bomb warning level).
MAX_PIXELS = 89_478_485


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


def _intensity(path: Path, Image: Any, notes: list[str]) -> tuple[np.ndarray, bool]:
    """Grey levels in [0, 1] (or alpha), and whether they are alpha."""
    try:
        with _warnings.catch_warnings():
            _warnings.simplefilter("error", Image.DecompressionBombWarning)
            with Image.open(path) as img:
                n_frames = getattr(img, "n_frames", 1)
                if img.width * img.height > MAX_PIXELS:
                    raise InputFileError(
                        f"{path}: is {img.width}x{img.height} pixels, more than the "
                        f"{MAX_PIXELS} an image may have"
                    )
                img.load()
                if n_frames > 1:
                    notes.append(f"{path}: has {n_frames} frames; using the first")
                return _to_array(img)
    except InputFileError:
        raise
    except Image.UnidentifiedImageError:
        raise InputFileError(f"{path}: is not an image Pillow can read") from None
    except (Image.DecompressionBombError, Image.DecompressionBombWarning):
        raise InputFileError(f"{path}: has too many pixels (more than {MAX_PIXELS})") from None
    except (OSError, ValueError, SyntaxError, EOFError, IndexError, TypeError, KeyError,
            MemoryError, ZeroDivisionError, struct.error) as exc:
        # Pillow's decoders report damaged and truncated data with any of these.
        raise InputFileError(f"{path}: is a damaged or truncated image ({exc})") from None


def _to_array(img: Any) -> tuple[np.ndarray, bool]:
    mode = img.mode
    has_alpha = mode in ("RGBA", "LA", "PA", "La", "RGBa") or (
        mode == "P" and "transparency" in img.info
    ) or (mode in ("L", "RGB") and "transparency" in img.info)
    if has_alpha:
        alpha = np.asarray(img.convert("RGBA"), dtype=np.float64)[..., 3] / 255.0
        if alpha.min() < 1.0:
            return alpha, True
    if mode in ("I;16", "I;16B", "I;16L", "I;16N"):
        grey = np.asarray(img, dtype=np.float64) / 65535.0
    elif mode in ("I", "F"):
        grey = np.asarray(img, dtype=np.float64)
        top = 65535.0 if mode == "I" and grey.min() >= 0 and grey.max() <= 65535 else None
        if top is None:
            lo, hi = float(grey.min()), float(grey.max())
            if mode == "F" and lo >= 0.0 and hi <= 1.0:
                lo, hi = 0.0, 1.0
            grey = (grey - lo) / (hi - lo) if hi > lo else np.zeros_like(grey)
        else:
            grey = grey / top
    else:
        grey = np.asarray(img.convert("L"), dtype=np.float64) / 255.0
    return grey, False


def read_image(
    path: str | Path,
    *,
    threshold: float | None = None,
    invert: bool = False,
    min_area: float | None = None,
) -> ShapeData:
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

    Returns
    -------
    ShapeData
        In pixel units, y up; outer contours CCW, holes CW.

    Raises
    ------
    InputFileError
        If the file is not a readable image, is too large, is all
        background or all foreground at the threshold, or holds no region
        larger than ``min_area``.
    MissingDependencyError
        If Pillow or scikit-image is missing.
    ValueError
        If ``threshold`` is not in (0, 1) or ``min_area`` is negative.
    """
    path = Path(path)
    if threshold is not None and not (0.0 < _number(threshold, "threshold") < 1.0):
        raise ValueError(f"threshold must be in (0, 1) (0 black, 1 white), got {threshold}")
    if min_area is not None and not _number(min_area, "min_area") >= 0.0:
        raise ValueError(f"min_area must be >= 0 square pixels, got {min_area}")
    Image, filters, measure = _import_raster()
    check_input_file(path)
    notes: list[str] = []
    values, is_alpha = _intensity(path, Image, notes)
    height, width = values.shape
    if float(values.max() - values.min()) <= 1e-12:
        raise InputFileError(
            f"{path}: is a single uniform {'alpha' if is_alpha else 'grey'} level; "
            "there is no shape to trace (all background or all foreground)"
        )
    level = float(threshold) if threshold is not None else float(filters.threshold_otsu(values))
    light = values > level
    if light.all() or not light.any():
        raise InputFileError(
            f"{path}: every pixel is on one side of the threshold {level:.3g}; "
            "there is no shape to trace (all background or all foreground)"
        )
    if is_alpha:
        shape_is_light = True
    else:
        border = np.concatenate([light[0], light[-1], light[1:-1, 0], light[1:-1, -1]])
        shape_is_light = 2 * np.count_nonzero(border) < border.size
    if invert:
        shape_is_light = not shape_is_light
    # Trace a field in which the shape is high, padded with background.
    field = values if shape_is_light else 1.0 - values
    field_level = level if shape_is_light else 1.0 - level
    background = min(float(field.min()), field_level) - 1.0
    padded = np.pad(field, 1, mode="constant", constant_values=background)
    raw = measure.find_contours(padded, field_level, fully_connected="high")
    speck = DEFAULT_MIN_AREA_REL * width * height if min_area is None else float(min_area)
    traced = []
    for rc in raw:
        # Padding closes every contour; find_contours repeats the first point.
        if len(rc) > 1 and np.all(rc[0] == rc[-1]):
            rc = rc[:-1]
        if len(rc) >= 3:
            # Undo the padding, then (row, col) of pixel centres -> (x, y) up.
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
    return assemble_shape(
        contours, [True] * len(contours), source=str(path), fill_rule="evenodd", warnings=notes
    )


def _number(value: object, name: str) -> float:
    try:
        return float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number, got {value!r}") from None
