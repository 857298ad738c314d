"""Feature points of a contour: IPAN99 with the paper's settings, optional smoothing.

Detection may run on a Gaussian-smoothed copy (Yang & Feng 2009, §5 and
Fig. 12); the filter keeps the vertex count, so smoothed vertex ``i`` is
original vertex ``i`` and the indices map back exactly (ALGORITHM §7).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from shapemorph.features.decimate import decimation, edges
from shapemorph.features.ipan import _ipan_features, ipan_sharpness
from shapemorph.features.window import arm_window
from shapemorph.geometry.contour import Contour, as_contour
from shapemorph.geometry.normalise import normalise_for_matching
from shapemorph.geometry.smoothing import gaussian_smooth
from shapemorph.params import DetectionParams

__all__ = ["detect_features", "feature_sharpness"]

_DEFAULT = DetectionParams()


def _detection_curve(contour: Contour, params: DetectionParams) -> np.ndarray:
    """The points detection runs on: the contour, or its smoothed copy, at unit size.

    IPAN99 is invariant to translation and scale; at unit size its squared
    lengths stay finite for coordinates near 1e300 or 1e-300.
    """
    pts = normalise_for_matching(np.asarray(contour.points))
    if params.smooth is None:
        return pts
    extent = float(np.max(np.ptp(contour.points, axis=0)))
    if params.smooth == "auto":
        sigma = float(contour.edge_lengths.mean()) / extent
    else:
        sigma = float(params.smooth) / extent
    return gaussian_smooth(pts, contour.closed, sigma, int(params.smooth_iterations))


def feature_sharpness(
    contour: ArrayLike | Contour,
    params: DetectionParams = _DEFAULT,
    *,
    closed: bool = True,
    scale: float = 1.0,
) -> np.ndarray:
    """IPAN99 sharpness of every vertex, with the arm window scaled by ``scale``.

    Runs pass 1 of :func:`detect_features` with ``d_min`` and ``d_max``
    multiplied by ``scale`` (e.g. 2 to test whether a detection persists at a
    coarser scale).

    Parameters
    ----------
    contour : Contour or (N, 2) array_like
    params : DetectionParams, optional
    closed : bool, optional
        Used when ``contour`` is an array.
    scale : float, optional
        Multiplier of the arm window, > 0.

    Returns
    -------
    (N,) ndarray
        ``pi - alpha`` per vertex of the validated contour; NaN where the
        vertex is not a candidate.

    Raises
    ------
    InvalidShapeError
        If the points do not form a valid contour.
    ValueError
        If ``scale`` is not positive.

    References
    ----------
    .. [1] D. Chetverikov and Zs. Szabo, "A simple and efficient algorithm for
       detection of high curvature points in planar curves", 1999.
    """
    if not scale > 0:
        raise ValueError(f"scale must be > 0, got {scale}")
    c = as_contour(contour, closed=closed)
    pts = _detection_curve(c, params)
    d_min, d_max = arm_window(pts, c.closed, edges(pts, c.closed)[1], params, float(scale))
    return ipan_sharpness(pts, c.closed, d_min, d_max, np.deg2rad(params.alpha_max_deg))


def detect_features(
    contour: ArrayLike | Contour,
    params: DetectionParams = _DEFAULT,
    *,
    closed: bool = True,
) -> np.ndarray:
    """Feature points of a contour (IPAN99 with Yang & Feng's settings).

    ``d_min = d_min_rel * L`` and ``d_max = d_max_ratio * d_min``, with ``L``
    the perimeter of the curve detection runs on (the smoothed copy if
    ``params.smooth`` is set; ``"auto"`` uses sigma = mean edge length),
    capped so that noise does not inflate it
    (:func:`~shapemorph.features.window.window_perimeter`: smooth curves keep
    their plain perimeter).

    Parameters
    ----------
    contour : Contour or (N, 2) array_like
        Validated with :func:`as_contour` (closed contours are made CCW).
    params : DetectionParams, optional
    closed : bool, optional
        Used when ``contour`` is an array.

    Returns
    -------
    (K,) ndarray of int64
        Sorted indices into the validated contour's ``points``; for an open
        curve both endpoints are always included.  Use
        ``contour.input_index[result]`` for the caller's numbering.

    Raises
    ------
    InvalidShapeError
        If the points do not form a valid contour.

    References
    ----------
    .. [1] D. Chetverikov and Zs. Szabo, "A simple and efficient algorithm for
       detection of high curvature points in planar curves", 1999.
    .. [2] W. Yang and J. Feng, "2D shape morphing via automatic feature
       matching and hierarchical interpolation", Computers & Graphics, 2009.
    """
    c = as_contour(contour, closed=closed)
    pts = _detection_curve(c, params)
    seg, lengths = edges(pts, c.closed)
    d_min, d_max = arm_window(pts, c.closed, lengths, params, 1.0)
    keep = decimation(pts, c.closed, params.max_detection_vertices, seg, lengths, d_max)
    if keep is None:
        found = _ipan_features(pts, c.closed, d_min, d_max, np.deg2rad(params.alpha_max_deg))
    else:
        found = keep[_ipan_features(pts[keep], c.closed, d_min, d_max, np.deg2rad(params.alpha_max_deg))]
    if not c.closed:
        found = np.union1d(found, [0, c.n_vertices - 1])
    return found.astype(np.int64)
