"""Rule A11: every matching has at least three pairs (two on an open curve).

A shape with no detected feature point gets its vertex of largest turning
(:func:`ensure_points`, the paper's matcher), and a matching with too few
pairs is completed by splitting its longest feature pair
(:func:`complete_pairs`, both matchers and the pins).  Pairs are kept in
cyclic order along the source, each vertex at most once (:func:`cyclic_sorted`).
"""

from __future__ import annotations

import numpy as np

from shapemorph.geometry.arclength import vertex_params

__all__ = ["complete_pairs", "cyclic_sorted", "ensure_points"]


def ensure_points(idx: np.ndarray, points: np.ndarray, closed: bool) -> np.ndarray:
    """A11: a shape with no detected point gets the vertex of largest turning angle."""
    if idx.size or not closed:
        return idx
    e = np.roll(points, -1, axis=0) - points
    e_prev = np.roll(e, 1, axis=0)
    turn = np.abs(np.arctan2(e_prev[:, 0] * e[:, 1] - e_prev[:, 1] * e[:, 0], (e_prev * e).sum(1)))
    return np.array([int(np.argmax(turn))], dtype=np.int64)


def cyclic_sorted(pairs: np.ndarray, closed: bool) -> np.ndarray:
    """``(K, 2)`` pairs sorted along the source, the first of repeated source or target vertices kept."""
    pairs = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
    if pairs.shape[0] == 0:
        return pairs
    pairs = pairs[np.argsort(pairs[:, 0], kind="stable")]
    # Drop repeated source or target vertices (degenerate paths), keeping the first.
    _, first1 = np.unique(pairs[:, 0], return_index=True)
    pairs = pairs[np.sort(first1)]
    _, first2 = np.unique(pairs[:, 1], return_index=True)
    pairs = pairs[np.sort(first2)]
    return pairs


def complete_pairs(
    pairs: np.ndarray, P: np.ndarray, Q: np.ndarray, closed: bool, offset: float, predict=None
) -> np.ndarray:
    """Ensure at least 3 pairs (closed) or 2 (open).

    The longest corresponding feature pair is split at the middle of its
    source chord length; the target point is the prediction ``predict(u)``
    (the prior's, or the pins') when it falls inside the target feature,
    else the feature's own midpoint.  With no pair at all, the prior's
    ``offset`` places the first pair.
    """
    n_min = 3 if closed else 2
    if np.shape(pairs)[0] >= n_min:
        return cyclic_sorted(pairs, closed) if closed else np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
    u1 = vertex_params(P, closed)
    u2 = vertex_params(Q, closed)
    pairs = [tuple(p) for p in np.asarray(pairs, dtype=np.int64).reshape(-1, 2)]
    if not pairs:
        if not closed:
            pairs = [(0, 0), (P.shape[0] - 1, Q.shape[0] - 1)]
        else:
            pairs = [(0, _nearest_vertex(u2, offset, closed))]
    guard = 0
    while len(pairs) < n_min and guard < 8:
        guard += 1
        spans = []
        for k in range(len(pairs) if closed else len(pairs) - 1):
            a, b = pairs[k], pairs[(k + 1) % len(pairs)]
            span1 = (u1[b[0]] - u1[a[0]]) % 1.0 if closed else u1[b[0]] - u1[a[0]]
            if closed and len(pairs) == 1:
                span1 = 1.0
            spans.append((span1, k))
        # The longest feature first; where it holds no free vertex (a triangle), the next one.
        for span1, k_best in sorted(spans, key=lambda sk: -sk[0]):
            a, b = pairs[k_best], pairs[(k_best + 1) % len(pairs)]
            span2 = (u2[b[1]] - u2[a[1]]) % 1.0 if closed else u2[b[1]] - u2[a[1]]
            if closed and len(pairs) == 1:
                span2 = 1.0
            mid1 = u1[a[0]] + 0.5 * span1
            frac = 0.5
            if predict is not None and closed and span2 > 0:
                pred = (predict(np.array([mid1 % 1.0]))[0] - u2[a[1]]) % 1.0
                if 0.1 * span2 < pred < 0.9 * span2:
                    frac = pred / span2
            i_new = _nearest_vertex(u1, mid1, closed)
            j_new = _nearest_vertex(u2, u2[a[1]] + frac * span2, closed)
            if i_new in {p[0] for p in pairs}:
                i_new = _free_vertex(u1, a[0], span1, mid1, {p[0] for p in pairs}, closed)
            if j_new in {p[1] for p in pairs}:
                j_new = _free_vertex(u2, a[1], span2, u2[a[1]] + frac * span2, {p[1] for p in pairs}, closed)
            if i_new is not None and j_new is not None:
                break
        else:
            break
        pairs.insert(k_best + 1, (i_new, j_new))
    return cyclic_sorted(np.array(pairs, dtype=np.int64), closed) if closed else np.array(pairs, dtype=np.int64)


def _free_vertex(u: np.ndarray, first: int, span: float, target: float, used: set, closed: bool) -> int | None:
    """The vertex not in ``used`` strictly inside the span of parameter ``span`` after vertex
    ``first`` that is nearest to parameter ``target``; None if there is none."""
    rel = (u - u[first]) % 1.0 if closed else u - u[first]
    goal = (target - u[first]) % 1.0 if closed else target - u[first]
    free = [k for k in np.flatnonzero((rel > 0.0) & (rel < span)) if int(k) not in used]
    return int(min(free, key=lambda k: abs(rel[k] - goal))) if free else None


def _nearest_vertex(u: np.ndarray, target: float, closed: bool) -> int:
    d = np.abs(u - (target % 1.0 if closed else target))
    if closed:
        d = np.minimum(d, 1.0 - d)
    return int(np.argmin(d))
