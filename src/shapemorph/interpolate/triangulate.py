"""Compatible triangulation of two polygons with the same vertex count (no Steiner points).

The as-rigid-as-possible frame (Alexa, Cohen-Or & Levin 2000) needs one
triangulation of the interior that is valid at both ends: a triangle that is
inside one polygon but folded over in the other turns the morph inside out.
Among the triangulations of the vertex set whose diagonals lie inside both
polygons, dynamic programming over the sub-polygons ``i .. j`` (O(K^3),
vectorised over ``i``) picks the one with the best-shaped triangles at both
ends that change least in shape between them.  Where no such triangulation
exists (two very different outlines), a diagonal valid at one end only is
allowed at a high cost, so the result is always a triangulation of the
source's or the target's interior.
"""

from __future__ import annotations

import numpy as np

__all__ = ["compatible_triangulation", "inside_diagonals"]

_INVALID = 1e3  # cost of a triangle that is folded or outside at one end
_EPS = 1e-12
_CHUNK = 1 << 20
_TIE_DIGITS = 9  # chord-edge pairs tested at once


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def inside_diagonals(polygon: np.ndarray) -> np.ndarray:
    """``(K, K)`` bool: whether the chord ``i -> j`` of a counter-clockwise polygon lies inside it.

    A chord is inside if it leaves vertex ``i`` into the interior angle there
    and crosses no edge (touching a vertex counts as crossing).  The polygon's
    own edges count as inside.
    """
    P = np.asarray(polygon, dtype=np.float64)
    K = P.shape[0]
    prev, nxt = np.roll(P, 1, axis=0), np.roll(P, -1, axis=0)
    d = P[None, :, :] - P[:, None, :]  # d[i, j] = P[j] - P[i]
    scale = float(np.abs(P).max()) or 1.0
    tol = _EPS * scale * scale
    # Interior cone at i: between the edge to i + 1 and the edge back to i - 1 (counter-clockwise).
    a, b = (nxt - P)[:, None, :], (prev - P)[:, None, :]
    convex = (_cross(nxt - P, prev - P) > 0.0)[:, None]
    in_a, in_b = _cross(a, d) > tol, _cross(d, b) > tol
    cone = np.where(convex, in_a & in_b, in_a | in_b)
    # Proper or touching crossings with every edge (e, e + 1) not incident to i or j,
    # in chunks of pairs so that memory stays near _CHUNK elements.
    ok = cone.copy()
    ii, jj = np.nonzero(np.triu(cone & cone.T, 1))
    step = max(1, _CHUNK // K)
    e = np.arange(K)[None, :]
    for lo in range(0, ii.size, step):
        i, j = ii[lo : lo + step], jj[lo : lo + step]
        p, q = P[i][:, None, :], P[j][:, None, :]
        r, s = P[None], nxt[None]
        hit = (_cross(q - p, r - p) * _cross(q - p, s - p) <= tol * tol)
        hit &= (_cross(s - r, p - r) * _cross(s - r, q - r) <= tol * tol)
        # Bounding-box overlap, so that collinear far-apart segments do not count.
        hit &= np.all((np.minimum(r, s) <= np.maximum(p, q) + 1e-9 * scale)
                      & (np.maximum(r, s) >= np.minimum(p, q) - 1e-9 * scale), axis=-1)
        hit &= ~((e == i[:, None]) | (e == j[:, None]) | ((e + 1) % K == i[:, None]) | ((e + 1) % K == j[:, None]))
        bad = hit.any(axis=1)
        ok[i[bad], j[bad]] = False
        ok[j[bad], i[bad]] = False
    ok &= ok.T
    idx = np.arange(K)
    ok[idx, (idx + 1) % K] = ok[(idx + 1) % K, idx] = True
    ok[idx, idx] = False
    return ok


def _shape_cost(P: np.ndarray, i: np.ndarray, k: np.ndarray, j: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Badness of triangles ``(i, k, j)``: edge lengths squared over area (1 for equilateral), and signed area."""
    a, b, c = P[i], P[k], P[j]
    area = 0.5 * _cross(b - a, c - a)
    edges = np.sum((b - a) ** 2, -1) + np.sum((c - b) ** 2, -1) + np.sum((a - c) ** 2, -1)
    with np.errstate(divide="ignore", invalid="ignore"):
        bad = edges / (4.0 * np.sqrt(3.0) * np.maximum(area, 1e-300))
    return np.where(area > 0.0, bad, np.inf), area


def compatible_triangulation(P: np.ndarray, Q: np.ndarray) -> tuple[np.ndarray, int]:
    """Triangles ``(K - 2, 3)`` over the vertices of two counter-clockwise polygons, valid at both ends if possible.

    Parameters
    ----------
    P, Q : (K, 2) ndarray
        Source and target polygons, vertex k matching vertex k, both
        counter-clockwise, K >= 3.

    Returns
    -------
    triangles : (K - 2, 3) ndarray of int
        Counter-clockwise in P (and in Q where valid).
    invalid : int
        How many triangles are folded or outside at one end (0: a compatible triangulation).
    """
    P, Q = np.asarray(P, dtype=np.float64), np.asarray(Q, dtype=np.float64)
    K = P.shape[0]
    if K < 3:
        return np.zeros((0, 3), dtype=np.intp), 0
    if K == 3:
        return np.array([[0, 1, 2]], dtype=np.intp), int(_cross(Q[1] - Q[0], Q[2] - Q[0]) <= 0.0)
    in_p, in_q = inside_diagonals(P), inside_diagonals(Q)
    usable = in_p | in_q
    pen = np.where(in_p & in_q, 0.0, _INVALID)
    cost = np.full((K, K), np.inf)
    split = np.full((K, K), -1, dtype=np.intp)
    idx = np.arange(K - 1)
    cost[idx, idx + 1] = 0.0
    for g in range(2, K):
        i = np.arange(0, K - g)
        j = i + g
        live = usable[i, j] | (g == K - 1)
        if not live.any():
            continue
        i, j = i[live], j[live]
        k = i[:, None] + np.arange(1, g)[None, :]
        bp, ap = _shape_cost(P, i[:, None], k, j[:, None])
        bq, aq = _shape_cost(Q, i[:, None], k, j[:, None])
        # A triangle folded at one end costs like an invalid diagonal; its shape there does not count.
        folded = ~np.isfinite(bp) | ~np.isfinite(bq)
        tri = np.where(np.isfinite(bp), bp, 0.0) + np.where(np.isfinite(bq), bq, 0.0)
        tri = tri + np.where(folded, _INVALID, 0.0)
        tri = np.where(np.isfinite(bp) | np.isfinite(bq), tri, np.inf)
        total = cost[i[:, None], k] + cost[k, j[:, None]] + tri + pen[i, j][:, None]
        # Ties (a rectangle's cocircular corners, even runs) decided on a grid: rounding
        # noise does not pick another triangulation.
        best = np.argmin(np.round(total, _TIE_DIGITS), axis=1)
        cost[i, j] = total[np.arange(i.size), best]
        split[i, j] = k[np.arange(i.size), best]
    tris = []
    stack = [(0, K - 1)]
    while stack:
        i, j = stack.pop()
        if j - i < 2:
            continue
        k = int(split[i, j])
        if k < 0:  # no triangulation through usable chords: fan from vertex 0 (never reached for a simple P)
            return np.column_stack([np.zeros(K - 2, np.intp), np.arange(1, K - 1), np.arange(2, K)]), K - 2
        tris.append((i, k, j))
        stack.extend([(i, k), (k, j)])
    tri = np.asarray(tris, dtype=np.intp)
    _, aq = _shape_cost(Q, tri[:, 0], tri[:, 1], tri[:, 2])
    _, ap = _shape_cost(P, tri[:, 0], tri[:, 1], tri[:, 2])
    invalid = int(np.sum((ap <= 0.0) | (aq <= 0.0)) + np.sum(~(in_p & in_q)[tri[:, 0], tri[:, 2]]))
    return tri, invalid
