"""Normalisation used for matching only (ALGORITHM A4), and a rotation-invariant variant."""

from __future__ import annotations

import numpy as np

from shapemorph.geometry.contour import bounding_box

__all__ = ["normalise_for_matching", "normalise_invariant"]


def normalise_for_matching(points: np.ndarray) -> np.ndarray:
    """Translate and scale so the bounding box is centred and its longer side is 1.

    Each shape is normalised independently, which bounds the appearance
    term ``v`` of the feature similarity by 0.817.  The bounding box turns
    with the shape, so the scale (and with it ``v``) changes by up to a
    factor sqrt(2) under rotation; :func:`normalise_invariant` does not.
    """
    lo, hi = bounding_box(points)
    return (points - 0.5 * (lo + hi)) / float(np.max(hi - lo))


def normalise_invariant(points: np.ndarray, closed: bool = True) -> np.ndarray:
    """Centre on the outline's centroid and scale to twice its largest radius.

    The centroid ``c`` is that of the polyline as a curve (edge midpoints
    weighted by edge length) and the scale is ``2 max_i |p_i - c|``.  Both
    are unchanged by rotation, translation, the choice of start vertex and
    extra vertices on the edges (a distance to ``c`` is largest at an
    edge's end), which the bounding box of :func:`normalise_for_matching`
    is not under rotation.  The shape fits in a box of side 1 and its
    diameter lies between 1/2 and 1, so the bound on ``v`` holds.

    Parameters
    ----------
    points : (N, 2) ndarray
        Vertices, without a repeated closing point.
    closed : bool, optional
        Whether the last vertex connects back to the first.
    """
    # At unit size first (any similarity: it cancels below), so that coordinates near
    # 1e300 or 1e-300 neither overflow nor underflow the lengths and moments.
    pts = normalise_for_matching(np.asarray(points, dtype=np.float64))
    # Column by column: numpy's reductions along the first axis of an (N, 2) array run
    # two-element inner loops and are several times slower.
    x, y = pts[:, 0], pts[:, 1]
    if closed:
        x_next, y_next, x_prev, y_prev = np.roll(x, -1), np.roll(y, -1), x, y
    else:
        x_next, y_next, x_prev, y_prev = x[1:], y[1:], x[:-1], y[:-1]
    length = np.hypot(x_next - x_prev, y_next - y_prev)
    total = float(length.sum())
    if total > 0:
        centre = np.array([np.dot(x_prev + x_next, length), np.dot(y_prev + y_next, length)]) * (0.5 / total)
    else:
        centre = np.array([x.mean(), y.mean()])
    shifted = pts - centre
    radius = float(np.sqrt(np.max(np.einsum("ij,ij->i", shifted, shifted))))
    return shifted / (2.0 * radius)
