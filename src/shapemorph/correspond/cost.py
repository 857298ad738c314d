"""Correspondence cost of feature-point pairs (Yang & Feng 2009, Eqs. 6-7).

``CorCost(S_i, T_j) = sum_{p in (v, r, s)} w_p sum_{q in (lt, rt, lrt)}
D_p(f1_{i,q}, f2_{j,q})``: a source point and a target point are alike when
their left, right and combined neighbouring features are alike.  (Eq. 6's
subscript "(l,r,t,lrt)" is read as q in {lt, rt, lrt}; ALGORITHM A8.)

References
----------
Yang W., Feng J. (2009). 2D shape morphing via automatic feature matching and
hierarchical interpolation. Computers & Graphics 33(3), 414-423.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike

from shapemorph.correspond.similarity import _similarity_table
from shapemorph.errors import InvalidShapeError

__all__ = ["correspondence_cost", "feature_bounds"]


def _as_indices(feature_idx: ArrayLike, name: str) -> np.ndarray:
    idx = np.asarray(feature_idx)
    if idx.ndim != 1 or idx.size < 1 or not np.issubdtype(idx.dtype, np.integer):
        raise InvalidShapeError(f"{name}: expected a non-empty 1-D integer array, got {idx.shape} {idx.dtype}")
    if idx[0] < 0 or np.any(np.diff(idx) <= 0):
        raise InvalidShapeError(f"{name}: feature point indices must be non-negative and strictly increasing")
    return idx.astype(np.intp)


def _neighbours(s: np.ndarray, closed: bool) -> tuple[np.ndarray, np.ndarray]:
    """Previous and next feature point of each, clamped at the ends of an open contour."""
    if closed:
        return np.concatenate((s[-1:], s[:-1])), np.concatenate((s[1:], s[:1]))
    return np.concatenate((s[:1], s[:-1])), np.concatenate((s[1:], s[-1:]))


def _columns(start: np.ndarray, end: np.ndarray) -> np.ndarray:
    """(N, 2) array of ``[start, end]`` rows."""
    out = np.empty((start.size, 2), dtype=np.intp)
    out[:, 0] = start
    out[:, 1] = end
    return out


def feature_bounds(feature_idx: np.ndarray, closed: bool) -> dict[str, np.ndarray]:
    """Vertex bounds of the neighbouring features of each feature point.

    Parameters
    ----------
    feature_idx : (N,) array_like of int
        Sorted vertex indices ``S_0 < ... < S_{N-1}`` of the feature points.
    closed : bool
        Whether the contour is closed (indices are then cyclic).

    Returns
    -------
    dict of str to (N, 2) ndarray of int
        ``[start, end]`` vertex pairs in the convention of
        :func:`~shapemorph.correspond.similarity.similarity_table`:
        ``"lt"`` runs ``S_{i-1} -> S_i``, ``"rt"`` runs ``S_i -> S_{i+1}`` and
        ``"lrt"`` runs ``S_{i-1} -> S_{i+1}``.  On a closed contour the
        neighbours wrap around (with ``N = 1`` all three are the whole loop,
        with ``N = 2`` ``lrt`` is the whole loop from ``S_{i+1}``).  On an open
        contour the missing neighbours are clamped, ``S_{-1} = S_0`` and
        ``S_N = S_{N-1}``: the first point's ``lt`` and the last point's
        ``rt`` are the zero-length feature ``[S, S]`` (a single point), and
        their ``lrt`` is their one existing side.

    Raises
    ------
    InvalidShapeError
        If the indices are not a non-empty, strictly increasing integer array.
    """
    s = _as_indices(feature_idx, "feature_idx")
    prev, nxt = _neighbours(s, closed)
    return {"lt": _columns(prev, s), "rt": _columns(s, nxt), "lrt": _columns(prev, nxt)}


def _wrap(a: np.ndarray) -> np.ndarray:
    return np.mod(a + np.pi, 2.0 * np.pi) - np.pi


def _term(table: dict[str, np.ndarray], degenerate: np.ndarray, p: str, theta_ref_rad: float) -> np.ndarray:
    """D_p of Eq. 7, the orientation measured from ``theta_ref_rad``."""
    if p != "r":
        return table[p]
    r = np.abs(_wrap(table["theta_rad"] - theta_ref_rad)) / np.pi
    return np.where(degenerate, 1.0, r)


def _previous_pair(a: np.ndarray) -> np.ndarray:
    """``a[i - 1, j - 1]`` with cyclic indices (``np.roll`` by one on both axes)."""
    out = np.empty_like(a)
    out[1:, 1:] = a[:-1, :-1]
    out[0, 1:] = a[-1, :-1]
    out[1:, 0] = a[:-1, -1]
    out[0, 0] = a[-1, -1]
    return out


def _next_pair(a: np.ndarray) -> np.ndarray:
    """``a[i + 1, j + 1]`` with cyclic indices (the inverse of :func:`_previous_pair`)."""
    return np.roll(np.roll(a, -1, axis=0), -1, axis=1)


def correspondence_cost(
    points1: np.ndarray,
    idx1: np.ndarray,
    points2: np.ndarray,
    idx2: np.ndarray,
    weights: Sequence[float] = (1.0, 0.0, 0.0),
    closed: bool = True,
    *,
    theta_ref_rad: float = 0.0,
    need: np.ndarray | None = None,
) -> np.ndarray:
    """Cost of pairing each source feature point with each target one (Eq. 6).

    Parameters
    ----------
    points1 : (N1v, 2) ndarray
        Source contour, already normalised by the caller (ALGORITHM A4).
    idx1 : (N1,) array_like of int
        Sorted vertex indices of its feature points.
    points2 : (N2v, 2) ndarray
    idx2 : (N2,) array_like of int
        The same for the target.
    weights : (float, float, float), optional
        ``(w_v, w_r, w_s)``; the paper's default is ``(1, 0, 0)``.
    closed : bool, optional
        Whether both contours are closed.
    theta_ref_rad : float, optional
        Global rotation from which the orientation term is measured:
        ``r = |wrap(theta - theta_ref_rad)| / pi``.  ``0`` is the paper's ``r``.
    need : (N1, N2) bool ndarray, optional
        The entries the caller will read; the others may be left uncomputed
        and are ``inf``.  Default: all.

    Returns
    -------
    (N1, N2) ndarray
        ``CorCost[i, j] = sum_p w_p sum_{q in (lt, rt, lrt)} D_p(f1_{i,q}, f2_{j,q})``,
        each ``D_p`` fitting the source feature onto the target feature.

    Raises
    ------
    InvalidShapeError
        On malformed points, indices or weights.

    Notes
    -----
    Left and right features are arcs between consecutive feature points, so
    one table of those arcs serves both (``f_{i,rt} = f_{i+1,lt}``); the
    ``lrt`` features take a second table.  On an open contour a term whose
    feature is missing on either side (the first point's ``lt``, the last
    point's ``rt``; see :func:`feature_bounds`) contributes 0.
    """
    w = np.asarray(weights, dtype=np.float64)
    if w.shape != (3,) or not np.all(w >= 0.0):
        raise InvalidShapeError(f"weights must be three non-negative numbers, got {weights!r}")
    s1, s2 = _as_indices(idx1, "idx1"), _as_indices(idx2, "idx2")
    for name, s, pts in (("idx1", s1, points1), ("idx2", s2, points2)):
        if s[-1] >= np.shape(pts)[0]:
            raise InvalidShapeError(f"{name}: index {s[-1]} out of range for {np.shape(pts)[0]} vertices")
    n1, n2 = s1.size, s2.size
    prev1, next1 = _neighbours(s1, closed)
    prev2, next2 = _neighbours(s2, closed)

    # Arcs between consecutive feature points: rt of point i, lt of point i + 1.
    m1, m2 = (n1, n2) if closed else (n1 - 1, n2 - 1)
    arc_need = None
    if need is not None:
        need = np.asarray(need, dtype=bool)
        if need.shape != (n1, n2):
            raise InvalidShapeError(f"need must have shape {(n1, n2)}, got {need.shape}")
        # Arc (a, b) is the rt feature of pair (a, b) and the lt feature of pair (a + 1, b + 1).
        arc_need = need[:m1, :m2] | (_next_pair(need) if closed else need[1:, 1:])
    arcs, arc_degenerate = _similarity_table(
        points1, _columns(s1[:m1], next1[:m1]), points2, _columns(s2[:m2], next2[:m2]), closed, arc_need
    )
    whole, whole_degenerate = _similarity_table(
        points1, _columns(prev1, next1), points2, _columns(prev2, next2), closed, need
    )
    if not closed:
        # A one-point open curve has no lrt feature either.
        present = (prev1 < next1)[:, None] & (prev2 < next2)[None, :]

    cost = np.zeros((n1, n2))
    for p, wp in zip(("v", "r", "s"), w):
        if wp == 0.0:
            continue
        arc = _term(arcs, arc_degenerate, p, theta_ref_rad)
        lrt = _term(whole, whole_degenerate, p, theta_ref_rad)
        if closed:
            rt = arc
            lt = _previous_pair(arc)  # lt[i, j] = arc[i - 1, j - 1]
        else:
            rt = np.zeros((n1, n2))
            lt = np.zeros((n1, n2))
            rt[:-1, :-1] = arc
            lt[1:, 1:] = arc
            lrt = np.where(present, lrt, 0.0)
        cost += wp * (lt + rt + lrt)
    if need is not None:
        cost[~need] = np.inf
    return cost
