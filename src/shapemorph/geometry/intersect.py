"""Whether polylines cross or touch themselves or each other.

A sweep along one axis pairs only the edges whose extents overlap on it
(the axis giving fewer pairs is chosen), and the pairs are tested with exact
orientation signs in chunks of bounded size, stopping at the first hit.
Typical outlines cost O(n log n); an adversarial one (every edge spanning the
whole shape on both axes) costs O(n^2) time but never more than
``chunk_pairs`` pairs of memory.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["contours_cross", "crosses_itself"]


def crosses_itself(points: ArrayLike, closed: bool = True, *, chunk_pairs: int = 1_000_000) -> bool:
    """Whether two edges of the polyline cross, touch or overlap.

    Edges that share a vertex are not counted as touching, except when they
    fold back onto each other (a spike of zero width).

    Parameters
    ----------
    points : (N, 2) array_like
        Vertices without consecutive duplicates (as in a
        :class:`~shapemorph.geometry.contour.Contour`); a closed polyline does
        not repeat its first point.
    closed : bool, optional
        Whether the last vertex connects back to the first.
    chunk_pairs : int, optional
        Largest number of edge pairs tested at once (bounds the memory).

    Returns
    -------
    bool
    """
    p = np.asarray(points, dtype=np.float64)
    if p.shape[0] < 3:
        return False
    return contours_cross([p], [closed], chunk_pairs=chunk_pairs)


def contours_cross(
    contours: Sequence[ArrayLike], closed: bool | Sequence[bool] = True, *, chunk_pairs: int = 1_000_000
) -> bool:
    """Whether any polyline crosses, touches or overlaps itself or another one.

    Within a polyline, edges that share a vertex are not counted as touching,
    except when they fold back onto each other (as in :func:`crosses_itself`);
    edges of different polylines count whenever they meet.

    Parameters
    ----------
    contours : sequence of (N_k, 2) array_like
        Vertices of each polyline without consecutive duplicates; a closed
        polyline does not repeat its first point.  Closed polylines of fewer
        than 3 vertices and open ones of fewer than 2 are left out.
    closed : bool or sequence of bool, optional
        Whether each polyline's last vertex connects back to its first (one
        flag for all, or one per polyline).
    chunk_pairs : int, optional
        Largest number of edge pairs tested at once (bounds the memory).

    Returns
    -------
    bool
    """
    arrays = [np.asarray(c, dtype=np.float64).reshape(-1, 2) for c in contours]
    flags = [bool(closed)] * len(arrays) if isinstance(closed, (bool, np.bool_)) else [bool(c) for c in closed]
    if len(flags) != len(arrays):
        raise ValueError(f"closed has {len(flags)} flags for {len(arrays)} polylines")
    kept = [(c, f) for c, f in zip(arrays, flags) if c.shape[0] >= (3 if f else 2)]
    if not kept:
        return False
    pts = np.concatenate([c for c, _ in kept])
    # A power-of-two scale to unit size is exact, so touching stays touching, and the
    # orientation products neither overflow nor underflow.
    scale = float(np.max(np.abs(pts)))
    exponent = int(np.frexp(scale)[1]) if np.isfinite(scale) and scale > 0 else 0
    a_parts, b_parts, nxt_parts, fold_parts = [], [], [], []
    m = 0
    for c, is_closed in kept:
        c = np.ldexp(c, -exponent)
        a, b = (c, np.roll(c, -1, axis=0)) if is_closed else (c[:-1], c[1:])
        k = a.shape[0]
        # The next edge along the polyline; an open polyline ending where it starts is a
        # loop, so its end edges meet like neighbours.
        nxt = np.arange(m + 1, m + k + 1)
        nxt[-1] = m if is_closed or bool(np.all(c[0] == c[-1])) else -1
        e = b - a
        e1, e2 = (e, np.roll(e, -1, axis=0)) if is_closed else (e[:-1], e[1:])
        turn = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
        fold_parts.append(np.any((turn == 0.0) & ((e1 * e2).sum(axis=1) < 0.0)))
        a_parts.append(a)
        b_parts.append(b)
        nxt_parts.append(nxt)
        m += k
    if any(fold_parts):
        return True
    a, b, nxt = np.concatenate(a_parts), np.concatenate(b_parts), np.concatenate(nxt_parts)
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    order, count = min((_sweep(lo, hi, axis) for axis in (0, 1)), key=lambda oc: int(oc[1].sum()))
    cum = np.cumsum(count)
    k0, done = 0, 0
    while k0 < m:
        k1 = min(m, max(k0 + 1, int(np.searchsorted(cum, done + chunk_pairs, side="right"))))
        cnt = count[k0:k1]
        ks = np.repeat(np.arange(k0, k1), cnt)
        js = ks + 1 + np.arange(ks.size) - np.repeat(np.cumsum(cnt) - cnt, cnt)
        if ks.size and _any_touch(a, b, lo, hi, order[ks], order[js], nxt):
            return True
        done = int(cum[k1 - 1])
        k0 = k1
    return False


def _sweep(lo: np.ndarray, hi: np.ndarray, axis: int) -> tuple[np.ndarray, np.ndarray]:
    """Edges sorted by their low end on ``axis``, and how many later edges start within each."""
    order = np.argsort(lo[:, axis], kind="stable")
    starts = lo[order, axis]
    end = np.searchsorted(starts, hi[order, axis], side="right")
    return order, end - np.arange(order.size) - 1


def _orientation(p: np.ndarray, q: np.ndarray, r: np.ndarray) -> np.ndarray:
    return np.sign((q[:, 0] - p[:, 0]) * (r[:, 1] - p[:, 1]) - (q[:, 1] - p[:, 1]) * (r[:, 0] - p[:, 0]))


def _any_touch(a, b, lo, hi, i, j, nxt) -> bool:
    keep = (nxt[i] != j) & (nxt[j] != i)
    keep &= np.all((lo[i] <= hi[j]) & (lo[j] <= hi[i]), axis=1)
    i, j = i[keep], j[keep]
    if i.size == 0:
        return False
    ai, bi, aj, bj = a[i], b[i], a[j], b[j]
    d1, d2 = _orientation(aj, bj, ai), _orientation(aj, bj, bi)
    d3, d4 = _orientation(ai, bi, aj), _orientation(ai, bi, bj)
    if np.any((d1 * d2 < 0) & (d3 * d4 < 0)):
        return True

    def on(point, k):  # a collinear point inside the other edge's box lies on it
        return np.all((lo[k] <= point) & (point <= hi[k]), axis=1)

    return bool(np.any(((d1 == 0) & on(ai, j)) | ((d2 == 0) & on(bi, j))
                       | ((d3 == 0) & on(aj, i)) | ((d4 == 0) & on(bj, i))))
