"""Size correction: in-between frames whose linear size changes linearly in t.

As-rigid-as-possible interpolation blends each triangle's stretch linearly,
``(1 - t) I + t S``, and the determinant of that blend exceeds the straight
blend of the end sizes wherever S is anisotropic (arithmetic against
geometric mean): a tall thin shape turning into a short wide one bulges in
between.  Sharply bent parts, rotated by the frame, do the opposite.  This
module measures the enclosed area ``A(t)`` of each frame and the area of a
morph whose linear size changes linearly,
``A_ref(t) = ((1 - t) sqrt(A(0)) + t sqrt(A(1)))**2``, and gives the uniform
scale about the frame's own area centroid that turns one into the other.
A uniform scale keeps each frame's shape, so it cannot add a fold or a
self-crossing; the factor is clipped so it only corrects, never remakes, a
frame.
"""

from __future__ import annotations

import numpy as np

from shapemorph.geometry.contour import area_moments

__all__ = ["area_moments", "size_correction", "size_factors"]

def size_factors(
    twice_area: np.ndarray,
    moments: np.ndarray,
    ts: np.ndarray,
    start_area: float,
    end_area: float,
    max_rel: float,
    fallback_centres: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Uniform scale factors and centres that give each frame the reference area.

    Parameters
    ----------
    twice_area, moments : (T,) and (T, 2) ndarray
        From :func:`area_moments` (summed over contours for a shape).
    ts : (T,) ndarray
        Times in [0, 1].
    start_area, end_area : float
        Signed areas of the source and the target (same sign: both run the
        same way once aligned).
    max_rel : float
        Largest relative change of linear size: factors are clipped to
        ``[1 / (1 + max_rel), 1 + max_rel]``.
    fallback_centres : (T, 2) ndarray, optional
        Centres for frames of zero area (default: the origin).

    Returns
    -------
    factors : (T,) ndarray
        ``k(t)``; scaling frame t by ``k`` about ``centres[t]`` gives it the
        area ``A_ref(t)`` (up to the clip).  ``k = 1`` at t = 0 and t = 1.
    centres : (T, 2) ndarray
        Area centroids of the frames.
    """
    flat = ~(np.abs(twice_area) > 0.0)
    safe = np.where(flat, 1.0, twice_area)
    centres = moments / (3.0 * safe)[:, None]
    if flat.any():
        centres[flat] = 0.0 if fallback_centres is None else fallback_centres[flat]
    sign = 1.0 if start_area + end_area >= 0.0 else -1.0
    ref = ((1.0 - ts) * np.sqrt(abs(start_area)) + ts * np.sqrt(abs(end_area))) ** 2
    oriented = 0.5 * sign * twice_area
    hi = 1.0 + float(max_rel)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        factors = np.sqrt(ref / oriented)
    # A frame turned inside out (or of zero area) gets the largest correction, continuously.
    factors = np.where(oriented > 0.0, factors, hi)
    factors = np.clip(factors, 1.0 / hi, hi)
    keep = (ts == 0.0) | (ts == 1.0) | ~np.isfinite(factors) | ~np.isfinite(centres).all(axis=1)
    factors[keep] = 1.0
    centres[keep] = 0.0
    return factors, centres


def size_correction(
    frames: np.ndarray,
    ts: np.ndarray,
    start_area: float,
    end_area: float,
    max_rel: float,
    moments: tuple[np.ndarray, np.ndarray] | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`size_factors` of the closed frames ``(T, M, 2)`` of one contour.

    Frames of zero area are scaled about their vertex mean.  ``moments``,
    if given, is :func:`area_moments` of ``frames``, already computed.
    """
    twice_area, moments = area_moments(frames) if moments is None else moments
    flat = ~(np.abs(twice_area) > 0.0)
    fallback = frames[flat].mean(axis=1) if flat.any() else None
    centres_flat = None
    if fallback is not None:
        centres_flat = np.zeros((frames.shape[0], 2))
        centres_flat[flat] = fallback
    return size_factors(twice_area, moments, ts, start_area, end_area, max_rel, centres_flat)
