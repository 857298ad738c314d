"""IPAN99 high-curvature points on polylines (ALGORITHM §1).

Pass 1 (:func:`ipan_sharpness`) inscribes triangles ``(p-, p, p+)`` at every
original vertex, with the arms walked along the continuous curve; pass 2
(:func:`suppress_non_maxima`) keeps the candidates that have no sharper
candidate nearby.

How pass 1 avoids walking.  An arm's samples are the regular grid ``k h``
(``h = (d_max - d_min) / 6``) and the original vertices, in arc-length order
from ``p``.  The distance to ``p`` never exceeds the arc length, so nothing
before arc ``d_min`` counts and no vertex within arc ``d_max`` can stop the
walk.  The distance is convex along each edge, so the first sample beyond
``d_max`` lies on the edge that ends at the first *vertex* beyond ``d_max``,
and on that edge the grid samples inside the disc are those before the
crossing.  An arm's admissible set is therefore "vertices before the first
vertex beyond ``d_max`` and grid steps before it, all with distance in
``[d_min, d_max]``": padded 2-D arrays, no sequential walk.

The smallest opening angle over all pairs of samples of the two arms is the
smallest angular gap between the two sets of directions, found in one of
three ways:

- Most arms turn one way by less than 90 degrees up to the stop.  Along such
  an arm distance and direction from ``p`` both grow monotonically, so its
  directions span the interval between its first and last admissible
  samples, found in O(1); when the two intervals are disjoint the closest
  pair is a pair of their ends.
- Otherwise all samples are ranked by direction about a cut opposite the
  bisector of the two arms; if the two arms' ranges do not interleave, the
  closest pair is again a pair of facing ends.
- The rest (hair-pins, arms curling past the cut) sort the directions of all
  their samples: the closest pair of two sets is adjacent in circular order.

The walk and its disc searches are in :mod:`~shapemorph.features.walk`, the
arms in :mod:`~shapemorph.features.arms`, the two sorting routes in
:mod:`~shapemorph.features.opening`.  When the compiled kernels are built,
both passes run in C (:mod:`~shapemorph.features.ipan_native`); ``_pass_one``
and ``_pass_two`` below are where each pass chooses.

References
----------
.. [1] D. Chetverikov and Zs. Szabo, "A simple and efficient algorithm for
   detection of high curvature points in planar curves", Proc. 23rd Workshop
   of the Austrian Pattern Recognition Group, 1999, pp. 175-184.
"""

from __future__ import annotations

import numpy as np

from shapemorph.features import ipan_native
from shapemorph.features.arms import find_arms
from shapemorph.features.opening import TWO_PI, cos_angle, exact_alpha, hull_alpha, in_arc
from shapemorph.features.walk import Walk, first_hit, make_walk

__all__ = ["ipan_sharpness", "suppress_non_maxima"]

# Sharpness values are compared after rounding to this many radians.
_TIE_RAD = 1e-9


def ipan_sharpness(
    points: np.ndarray, closed: bool, d_min: float, d_max: float, alpha_max_rad: float
) -> np.ndarray:
    """IPAN99 pass 1: sharpness of the sharpest admissible triangle at each vertex.

    Triangles ``(p-, p, p+)`` are inscribed at every original vertex ``p``.
    Each arm is walked along the continuous curve, sampled every
    ``h = (d_max - d_min) / 6`` of arc length and at every vertex, up to half
    the perimeter (closed) or the curve's end (open).  The walk stops at the
    first sample farther than ``d_max`` from ``p``; samples nearer than
    ``d_min`` are skipped.  The opening angle ``alpha(p)`` is the smallest
    angle ``arccos((a^2 + b^2 - c^2) / 2ab)`` over all pairs of samples of
    the two arms, and ``p`` is a candidate iff ``alpha(p) <= alpha_max``.

    Parameters
    ----------
    points : (N, 2) ndarray
        Vertices without consecutive duplicates (as from :func:`as_contour`).
    closed : bool
    d_min, d_max : float
        Arm length window, ``0 < d_min <= d_max``, in the units of ``points``.
        If they are equal there are no regular samples, only vertices.
    alpha_max_rad : float
        Largest admissible opening angle, radians.

    Returns
    -------
    (N,) ndarray
        ``pi - alpha(p)``; NaN where ``p`` is not a candidate (always at the
        endpoints of an open curve).

    Raises
    ------
    ValueError
        If the window is not ``0 < d_min <= d_max``.

    References
    ----------
    .. [1] D. Chetverikov and Zs. Szabo, "A simple and efficient algorithm for
       detection of high curvature points in planar curves", 1999.
    """
    pts = np.ascontiguousarray(points, dtype=np.float64)
    if not 0.0 < d_min <= d_max:
        raise ValueError(f"need 0 < d_min <= d_max, got d_min={d_min}, d_max={d_max}")
    return _pass_one(pts, closed, d_min, d_max, alpha_max_rad)[0]


def _pass_one(pts: np.ndarray, closed: bool, d_min: float, d_max: float, alpha_max_rad: float):
    """Pass 1 by the compiled kernel when it is built and takes the input, else numpy.

    Returns ``(sharpness, runs)``: ``runs[i]`` and ``runs[n + i]`` count the
    vertices after and before vertex ``i`` up to the first one beyond ``d_max``.
    """
    got = ipan_native.sharpness(pts, closed, d_min, d_max, alpha_max_rad)
    if got is not None:
        return got
    walk = make_walk(pts, closed)
    sharp, vstar = _sharpness(walk, d_min, d_max, alpha_max_rad)
    rows = np.concatenate([np.arange(walk.n), 2 * walk.n - 1 - np.arange(walk.n)])
    return sharp, vstar[rows] - (walk.pos[rows] + 1)


def _sharpness(walk: Walk, d_min: float, d_max: float, alpha_max_rad: float):
    """Pass 1 on a walk; also returns each row's first vertex outside the d_max disc."""
    n = walk.n
    h = (d_max - d_min) / 6.0
    arms = find_arms(walk, d_min, d_max, h)
    f = np.arange(n)
    b = 2 * n - 1 - f  # backward arm of vertex i: reversed vertex n - 1 - i

    simple = arms.simple[f] & arms.simple[b]
    both = arms.nonempty[f] & arms.nonempty[b]
    a1 = np.arctan2(arms.lo[f, 1], arms.lo[f, 0])
    a2 = np.arctan2(arms.hi[f, 1], arms.hi[f, 0])
    b1 = np.arctan2(arms.lo[b, 1], arms.lo[b, 0])
    b2 = np.arctan2(arms.hi[b, 1], arms.hi[b, 0])
    wa = np.mod(a2 - a1, TWO_PI)
    wb = np.mod(b2 - b1, TWO_PI)
    wa = np.where(wa > np.pi, 0.0, wa)  # both ends in one direction, up to rounding
    wb = np.where(wb > np.pi, 0.0, wb)
    overlap = in_arc(b1, a1, wa) | in_arc(b2, a1, wa) | in_arc(a1, b1, wb)
    quick = np.flatnonzero(simple & both & ~overlap)
    hull = np.flatnonzero(~simple)
    exact = simple & both & overlap

    alpha = np.full(n, np.nan)
    cos_best = np.full(quick.size, -1.0)
    for u in (arms.lo[f[quick]], arms.hi[f[quick]]):
        for w in (arms.lo[b[quick]], arms.hi[b[quick]]):
            cos_best = np.maximum(cos_best, cos_angle(u[:, 0], u[:, 1], w[:, 0], w[:, 1]))
    alpha[quick] = np.arccos(cos_best)
    if hull.size:
        alpha[hull], undecided = hull_alpha(walk, arms, f[hull], b[hull], d_min, d_max, h)
        exact[hull[undecided]] = True
    exact = np.flatnonzero(exact)
    if exact.size:
        alpha[exact] = exact_alpha(walk, arms, f[exact], b[exact], d_min, d_max, h)

    sharp = np.pi - alpha
    sharp[~(alpha <= alpha_max_rad)] = np.nan
    return sharp, arms.vstar


def _range_max(values: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """``max(values[lo[k] : hi[k] + 1])`` for every k (sparse table; ``lo <= hi``)."""
    table = [values]
    span = int((hi - lo).max()) + 1
    size = 1
    while 2 * size <= span:
        prev = table[-1]
        nxt = prev.copy()
        nxt[: prev.size - size] = np.maximum(prev[: prev.size - size], prev[size:])
        table.append(nxt)
        size *= 2
    level = np.floor(np.log2(hi - lo + 1)).astype(np.int64)
    out = np.empty(lo.size, dtype=values.dtype)
    for k in np.unique(level):
        sel = level == k
        t = table[k]
        out[sel] = np.maximum(t[lo[sel]], t[hi[sel] - (1 << int(k)) + 1])
    return out


def suppress_non_maxima(
    points: np.ndarray, closed: bool, sharpness: np.ndarray, d_max: float
) -> np.ndarray:
    """IPAN99 pass 2: keep the candidates with no sharper candidate nearby.

    The neighbours of a vertex are the vertices met walking along the curve
    in each direction while their distance to it is at most ``d_max`` (up to
    half the perimeter, or the curve's end).  A candidate is dropped if any
    neighbouring candidate is sharper, even one that is itself dropped.
    Sharpness is compared as ``(round(sigma, 1e-9 rad), -index)``, so exactly
    one vertex of a plateau survives.

    Parameters
    ----------
    points : (N, 2) ndarray
    closed : bool
    sharpness : (N,) ndarray
        From :func:`ipan_sharpness`; NaN marks non-candidates.
    d_max : float

    Returns
    -------
    (K,) ndarray of int64
        Sorted indices of the surviving candidates.

    References
    ----------
    .. [1] D. Chetverikov and Zs. Szabo, "A simple and efficient algorithm for
       detection of high curvature points in planar curves", 1999.
    """
    pts = np.ascontiguousarray(points, dtype=np.float64)
    sigma = np.asarray(sharpness, dtype=np.float64)
    return _suppress(make_walk(pts, closed), sigma, d_max)


def _suppress(walk: Walk, sigma: np.ndarray, d_max: float, runs: np.ndarray | None = None) -> np.ndarray:
    """Pass 2 on a walk; ``runs`` from pass 1 (same ``d_max``) saves the walks."""
    n = walk.n
    cand = np.flatnonzero(~np.isnan(sigma))
    if cand.size == 0:
        return cand.astype(np.int64)
    order = np.lexsort((-cand, np.round(sigma[cand] / _TIE_RAD)))
    rank = np.full(n, -1, dtype=np.int64)
    rank[cand[order]] = np.arange(cand.size)

    if runs is None:
        rows = np.concatenate([cand, 2 * n - 1 - cand])
        pos = walk.pos[rows]
        # Vertices within arc d_max are inside the disc; only the last may be borderline.
        e0 = np.searchsorted(walk.s, walk.s[pos] + d_max, side="right") - 1
        start = np.minimum(np.maximum(e0, pos + 1), walk.end[rows])
        run = first_hit(walk, rows, start, d_max, strict=True) - (pos + 1)
        fwd, bwd = run[: cand.size], run[cand.size :]
    else:
        fwd, bwd = runs[cand], runs[n + cand]
    if walk.closed:
        best = _range_max(np.tile(rank, 3), n + cand - bwd, n + cand + fwd)
    else:
        best = _range_max(rank, cand - bwd, cand + fwd)
    return np.sort(cand[best <= rank[cand]]).astype(np.int64)


def _pass_two(pts: np.ndarray, closed: bool, sharp: np.ndarray, d_max: float, runs: np.ndarray) -> np.ndarray:
    """Pass 2 by the compiled kernel when it is built, else numpy (``runs`` from :func:`_pass_one`)."""
    got = ipan_native.suppress(pts.shape[0], closed, sharp, runs)
    if got is not None:
        return got
    return _suppress(make_walk(pts, closed), sharp, d_max, runs)


def _ipan_features(
    points: np.ndarray, closed: bool, d_min: float, d_max: float, alpha_max_rad: float
) -> np.ndarray:
    """Both IPAN99 passes on one shared walk (what :func:`detect_features` runs)."""
    pts = np.ascontiguousarray(points, dtype=np.float64)
    if not 0.0 < d_min <= d_max:
        raise ValueError(f"need 0 < d_min <= d_max, got d_min={d_min}, d_max={d_max}")
    sharp, runs = _pass_one(pts, closed, d_min, d_max, alpha_max_rad)
    return _pass_two(pts, closed, sharp, d_max, runs)
