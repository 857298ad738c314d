"""Frames that cross themselves, and mesh triangles turned inside out."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from shapemorph.errors import InvalidShapeError
from shapemorph.geometry.intersect import contours_cross
from shapemorph.geometry.nesting import points_in_polygon
from shapemorph.measures.layout import SAME_POINT_REL, ContourLayout, as_frames, as_layout, as_ragged, diagonals, no_layout

__all__ = ["crossing_frames", "folded_triangles"]


def _distinct(P: np.ndarray, closed: bool, tol: float) -> np.ndarray:
    """``P`` without the points that repeat the previous one (within ``tol``)."""
    gap = np.hypot(*(P - np.roll(P, 1, axis=0)).T)
    keep = gap > tol
    if not closed:
        keep[0] = True
    return P[keep] if keep.sum() >= (3 if closed else 2) else P


def _frame_crosses(F: np.ndarray, lay: ContourLayout, tol: float) -> bool:
    parts = [_distinct(F[a:b], c, tol) for (a, b), c in zip(lay.ranges, lay.closed)]
    if contours_cross(parts, list(lay.closed)):
        return True
    if lay.parents is None or lay.n_contours < 2:
        return False
    # No boundary meets another, so each closed contour lies wholly inside or outside each
    # other one; one vertex tells which.  The smallest closed contour around a hole must be
    # its parent; the one around an outer contour, if any, a hole.
    ring = [k for k, c in enumerate(lay.closed) if c]
    firsts = np.array([parts[k][0] for k in ring])
    areas = np.array([abs(_shoelace(parts[k])) for k in ring])
    inside = np.array([points_in_polygon(firsts, parts[k]) for k in ring]).T  # [i, j]: i inside j
    np.fill_diagonal(inside, False)
    for i, k in enumerate(ring):
        around = np.flatnonzero(inside[i])
        box = ring[around[np.argmin(areas[around])]] if around.size else -1
        want_hole_parent = lay.parents[k]
        if want_hole_parent >= 0 and box != want_hole_parent:
            return True
        if want_hole_parent < 0 and box >= 0 and lay.parents[box] < 0:
            return True
    return False


def _shoelace(P: np.ndarray) -> float:
    x, y = P[:, 0] - P[:, 0].mean(), P[:, 1] - P[:, 1].mean()
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def crossing_frames(frames: ArrayLike, layout: ContourLayout | None = None) -> np.ndarray:
    """Which frames are not a clean outline: a contour crosses or touches itself or another one,
    or (with parents in the layout) a hole has left its parent or an outer contour lies inside
    another's fill.

    Consecutive vertices closer than a 1e-12 fraction of the frame's diagonal
    count as one.  Each frame costs one sweep over its edges
    (:func:`~shapemorph.geometry.intersect.contours_cross`).

    Parameters
    ----------
    frames : (T, M, 2) array_like, or sequence of (M_t, 2) array_like
        As for :func:`total_turning`.
    layout : ContourLayout, optional
        By default one closed contour.

    Returns
    -------
    (T,) ndarray of bool
    """
    F = as_ragged(frames)
    if isinstance(F, list):
        no_layout(layout)
        return np.array([crossing_frames(f[None])[0] for f in F], dtype=bool)
    lay = as_layout(layout, F.shape[1])
    tol = SAME_POINT_REL * diagonals(F)
    return np.array([_frame_crosses(F[f], lay, float(tol[f])) for f in range(F.shape[0])], dtype=bool)


def folded_triangles(mesh_frames: ArrayLike, triangles: ArrayLike) -> np.ndarray:
    """How many triangles of a deforming mesh are turned over, per frame.

    A triangle counts at a frame where its signed area has the opposite sign
    to the one it has at frame 0, or is degenerate (below a 1e-12 fraction of
    the squared diagonal of the frame); a triangle degenerate at frame 0 has
    no orientation and counts at every frame.

    Parameters
    ----------
    mesh_frames : (T, K, 2) array_like
        Mesh vertices at each time.
    triangles : (m, 3) array_like of int
        Vertex indices.

    Returns
    -------
    (T,) ndarray of int
    """
    V = as_frames(mesh_frames)
    tri = np.asarray(triangles)
    if tri.ndim != 2 or tri.shape[1] != 3 or not np.issubdtype(tri.dtype, np.integer):
        raise InvalidShapeError(f"triangles must be an (m, 3) integer array, got {tri.dtype} {tri.shape}")
    if tri.size and (tri.min() < 0 or tri.max() >= V.shape[1]):
        raise InvalidShapeError(f"triangle indices must lie in [0, {V.shape[1]})")
    A, B, C = V[:, tri[:, 0]], V[:, tri[:, 1]], V[:, tri[:, 2]]
    u, w = B - A, C - A
    area2 = u[..., 0] * w[..., 1] - u[..., 1] * w[..., 0]  # (T, m)
    tol = SAME_POINT_REL * diagonals(V)[:, None] ** 2
    sign = np.where(np.abs(area2) > tol, np.sign(area2), 0.0)
    return np.count_nonzero(sign * sign[:1] <= 0, axis=1)
