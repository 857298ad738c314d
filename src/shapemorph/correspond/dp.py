"""Dynamic programs for sequential feature-point correspondence (Yang & Feng 2009, §3.2.2).

The pair costs sit on the nodes of a grid with moves E, S and SE, as in
Sederberg & Greenwood (1992, §4) whose costs sit on the edges: SE is a
one-to-one step, E maps one source point to consecutive target points and S
maps consecutive source points to one target point.  The cyclic version
enumerates the start pair ``(S_0, T_k)`` over all shifts ``k`` (ALGORITHM §3,
A9); Maes (1990) does it in ``O(N1 N2 log N2)``, but with tens of feature
points the ``O(N1 N2^2)`` enumeration, vectorised over the shifts, is faster.

References
----------
Sederberg T. W., Greenwood E. (1992). A physically based approach to 2-D shape
blending. SIGGRAPH '92.

Maes M. (1990). On a cyclic string-to-string correction problem. Information
Processing Letters 35(2), 73-78.

Yang W., Feng J. (2009). 2D shape morphing via automatic feature matching and
hierarchical interpolation. Computers & Graphics 33(3), 414-423.
"""

from __future__ import annotations

import numpy as np

from shapemorph.errors import InvalidShapeError

__all__ = ["cyclic_dp", "open_dp", "prune_one_to_one"]


def _as_cost(cost: np.ndarray) -> np.ndarray:
    c = np.asarray(cost, dtype=np.float64)
    if c.ndim != 2 or c.shape[0] < 1 or c.shape[1] < 1:
        raise InvalidShapeError(f"cost must be a non-empty 2-D array, got shape {c.shape}")
    if not np.isfinite(c).all():
        raise InvalidShapeError("cost must be finite")
    return c


def _node_tables(c: np.ndarray) -> np.ndarray:
    """Cumulative node costs D for a batch of grids ``c`` (R, C, B), batch last.

    D[0, 0] = c[0, 0] and D[i, j] = c[i, j] + min(D[i-1, j], D[i, j-1],
    D[i-1, j-1]).  Within a row, with a_j = min(D[i-1, j], D[i-1, j-1]) and P
    the prefix sums of the row, D_j = P_j + min_{k <= j}(a_k - P_{k-1}): one
    running minimum per row instead of a loop over j.
    """
    d = np.empty_like(c)
    prefix = np.cumsum(c, axis=1)
    d[0] = prefix[0]
    shifted = np.zeros_like(prefix[0])
    for i in range(1, c.shape[0]):
        prev = d[i - 1]
        a = prev.copy()
        np.minimum(prev[1:], prev[:-1], out=a[1:])
        p = prefix[i]
        shifted[1:] = p[:-1]
        d[i] = p + np.minimum.accumulate(a - shifted, axis=0)
    return d


def _backtrack(d: np.ndarray, i: int, j: int) -> list[tuple[int, int]]:
    """Nodes of an optimal path from (0, 0) to (i, j), in path order.

    Ties prefer SE (one-to-one), then S, then E.
    """
    nodes = [(i, j)]
    while i > 0 or j > 0:
        if i > 0 and j > 0:
            best, step = d[i - 1, j - 1], (i - 1, j - 1)
            if d[i - 1, j] < best:
                best, step = d[i - 1, j], (i - 1, j)
            if d[i, j - 1] < best:
                step = (i, j - 1)
        elif i > 0:
            step = (i - 1, j)
        else:
            step = (i, j - 1)
        i, j = step
        nodes.append(step)
    return nodes[::-1]


def _dedupe(pairs: list[tuple[int, int]]) -> np.ndarray:
    seen: set[tuple[int, int]] = set()
    out = []
    for p in pairs:
        if p not in seen:
            seen.add(p)
            out.append(p)
    return np.array(out, dtype=np.intp).reshape(-1, 2)


def cyclic_dp(cost: np.ndarray) -> tuple[float, np.ndarray]:
    """Best cyclic monotone many-to-one correspondence (ALGORITHM §3, A9).

    For each shift ``k`` the grid ``C_k[i, j] = cost[i mod N1, (j + k) mod N2]``,
    ``0 <= i <= N1``, ``0 <= j <= N2``, is solved from node ``(0, 0)`` to
    ``(N1, N2)`` with moves E, S and SE; node ``(N1, N2)`` is the pair of
    ``(0, 0)`` again and is counted once.  Every cyclic correspondence holds
    some pair ``(0, k)``, so the enumeration is exhaustive (Sederberg &
    Greenwood 1992; Maes 1990).

    Parameters
    ----------
    cost : (N1, N2) array_like
        Node cost of pairing source point ``i`` with target point ``j``.

    Returns
    -------
    total : float
        Sum of the node costs along the optimal closed path.
    path : (K, 2) ndarray of int
        Its distinct ``(i, j)`` pairs in path order, starting at ``(0, k)``.
        A degenerate path that runs along a whole row or column revisits a
        pair; the repeat is dropped here but counted in ``total``.

    Raises
    ------
    InvalidShapeError
        If ``cost`` is not a non-empty, finite 2-D array.
    """
    c = _as_cost(cost)
    n1, n2 = c.shape
    shifts = np.arange(n2)
    rows = np.arange(n1 + 1) % n1
    cols = (np.arange(n2 + 1)[None, :] + shifts[:, None]) % n2
    grid = c[rows[:, None, None], cols.T[None, :, :]]  # (N1 + 1, N2 + 1, N2 shifts)
    d = _node_tables(grid)
    totals = d[n1, n2] - grid[0, 0]
    k = int(np.argmin(totals))
    nodes = _backtrack(d[:, :, k], n1, n2)[:-1]
    return float(totals[k]), _dedupe([(i % n1, (j + k) % n2) for i, j in nodes])


def open_dp(cost: np.ndarray) -> tuple[float, np.ndarray]:
    """Best monotone many-to-one correspondence with pinned endpoints, for open curves.

    The path runs from ``(0, 0)`` to ``(N1 - 1, N2 - 1)`` with moves E, S and
    SE (Sederberg & Greenwood 1992).  Takes ``cost`` and returns
    ``(total, path)`` as :func:`cyclic_dp` does (``path`` from ``(0, 0)``,
    every pair once); raises :class:`InvalidShapeError` on the same inputs.
    """
    c = _as_cost(cost)
    n1, n2 = c.shape
    d = _node_tables(c[:, :, None])[:, :, 0]
    nodes = _backtrack(d, n1 - 1, n2 - 1)
    return float(d[n1 - 1, n2 - 1]), np.array(nodes, dtype=np.intp).reshape(-1, 2)


def prune_one_to_one(path: np.ndarray, cost: np.ndarray) -> np.ndarray:
    """Keep the dominant pairs of a many-to-one path (Fig. 4, ALGORITHM A10).

    The path's pairs are visited by ascending cost (ties in path order); a
    pair is accepted iff neither its source nor its target index is used yet.
    A subset of a monotone path with distinct indices keeps its order, so the
    result is still a (cyclic) monotone correspondence.

    Parameters
    ----------
    path : (K, 2) array_like of int
        ``(i, j)`` pairs, e.g. from :func:`cyclic_dp` or :func:`open_dp`.
    cost : (N1, N2) array_like
        The cost matrix the path was computed from.

    Returns
    -------
    (M, 2) ndarray of int
        The accepted pairs sorted by source index ``i``.
    """
    p = np.asarray(path, dtype=np.intp).reshape(-1, 2)
    c = np.asarray(cost, dtype=np.float64)
    order = np.argsort(c[p[:, 0], p[:, 1]], kind="stable")
    used_i: set[int] = set()
    used_j: set[int] = set()
    keep = []
    for k in order:
        i, j = int(p[k, 0]), int(p[k, 1])
        if i not in used_i and j not in used_j:
            used_i.add(i)
            used_j.add(j)
            keep.append(k)
    kept = p[np.sort(np.array(keep, dtype=np.intp))]
    return kept[np.argsort(kept[:, 0], kind="stable")]
