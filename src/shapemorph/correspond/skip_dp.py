"""Order-preserving one-to-one matching with skips: the default matcher's dynamic program.

The paper's DP (:mod:`shapemorph.correspond.dp`) must pair every feature
point, many-to-one, and prunes afterwards.  Here a feature point may instead
stay unmatched at a price, so a spurious detection on one shape costs its
skip price rather than pulling its neighbours' pairs out of place.  It is
the classic alignment recurrence (Needleman-Wunsch) with node costs; the
cyclic case enumerates the target's start point, which is exhaustive because
any cyclic matching with at least one pair ``(S_a, T_b)`` is a linear one
for the target order starting at ``T_b``.  Each row is solved in closed form
with a running minimum, vectorised over all start points.
"""

from __future__ import annotations

import numpy as np

__all__ = ["cyclic_skip_dp", "open_skip_dp"]


def _linear_tables(cost: np.ndarray, skip_src: np.ndarray, skip_tgt: np.ndarray) -> np.ndarray:
    """DP tables for a batch of linear alignments.

    cost : (B, N1, N2), skip_src : (N1,), skip_tgt : (B, N2).
    Returns D : (B, N1 + 1, N2 + 1), D[b, i, j] = best cost of aligning the
    first i sources with the first j targets.
    """
    b, n1, n2 = cost.shape
    g_prefix = np.concatenate([np.zeros((b, 1)), np.cumsum(skip_tgt, axis=1)], axis=1)
    d = np.empty((b, n1 + 1, n2 + 1))
    d[:, 0, :] = g_prefix
    for i in range(1, n1 + 1):
        prev = d[:, i - 1, :]
        a = np.empty((b, n2 + 1))
        a[:, 0] = prev[:, 0] + skip_src[i - 1]
        a[:, 1:] = np.minimum(prev[:, :-1] + cost[:, i - 1, :], prev[:, 1:] + skip_src[i - 1])
        # D_j = min(a_j, D_{j-1} + g_j)  ==  G_j + min_{k <= j} (a_k - G_k)
        d[:, i, :] = g_prefix + np.minimum.accumulate(a - g_prefix, axis=1)
    return d


def _backtrack(d: np.ndarray, cost: np.ndarray, skip_src: np.ndarray, skip_tgt: np.ndarray) -> list[tuple[int, int]]:
    i, j = cost.shape
    pairs: list[tuple[int, int]] = []
    while i > 0 and j > 0:
        here = d[i, j]
        tol = 1e-12 * max(1.0, abs(here))
        if abs(here - (d[i - 1, j - 1] + cost[i - 1, j - 1])) <= tol:
            pairs.append((i - 1, j - 1))
            i, j = i - 1, j - 1
        elif abs(here - (d[i - 1, j] + skip_src[i - 1])) <= tol:
            i -= 1
        else:
            j -= 1
    return pairs[::-1]


def _as_vector(skip: float | np.ndarray, n: int) -> np.ndarray:
    out = np.broadcast_to(np.asarray(skip, dtype=np.float64), (n,)).copy()
    return out


def cyclic_skip_dp(
    cost: np.ndarray, skip_source: float | np.ndarray, skip_target: float | np.ndarray
) -> tuple[float, np.ndarray]:
    """Best cyclic order-preserving one-to-one matching with unmatched points allowed.

    Parameters
    ----------
    cost : (N1, N2) ndarray
        Cost of pairing source point i with target point j (``inf`` forbids).
    skip_source, skip_target : float or (N1,), (N2,) ndarray
        Price of leaving a source / target point unmatched.

    Returns
    -------
    total : float
        Sum of the chosen pair costs and skip prices.
    pairs : (K, 2) ndarray of int
        Matched ``(i, j)``, sorted by ``i``; the ``j`` are cyclically increasing.
    """
    cost = np.asarray(cost, dtype=np.float64)
    n1, n2 = cost.shape
    g1 = _as_vector(skip_source, n1)
    g2 = _as_vector(skip_target, n2)
    shifts = (np.arange(n2)[:, None] + np.arange(n2)[None, :]) % n2  # (B, N2)
    batch_cost = cost[:, shifts].transpose(1, 0, 2)  # (B, N1, N2)
    d = _linear_tables(batch_cost, g1, g2[shifts])
    totals = d[:, n1, n2]
    k = int(np.argmin(totals))
    path = _backtrack(d[k], batch_cost[k], g1, g2[shifts[k]])
    pairs = np.array([(i, (j + k) % n2) for i, j in path], dtype=np.int64).reshape(-1, 2)
    return float(totals[k]), pairs


def open_skip_dp(
    cost: np.ndarray, skip_source: float | np.ndarray, skip_target: float | np.ndarray
) -> tuple[float, np.ndarray]:
    """Linear version with both end pairs ``(0, 0)`` and ``(N1-1, N2-1)`` forced.

    Used for open curves, whose endpoints always correspond.  Needs
    ``N1, N2 >= 2``.
    """
    cost = np.asarray(cost, dtype=np.float64)
    n1, n2 = cost.shape
    g1 = _as_vector(skip_source, n1)
    g2 = _as_vector(skip_target, n2)
    inner = cost[1:-1, 1:-1][None]
    d = _linear_tables(inner, g1[1:-1], g2[None, 1:-1])
    path = _backtrack(d[0], inner[0], g1[1:-1], g2[1:-1])
    pairs = [(0, 0)] + [(i + 1, j + 1) for i, j in path] + [(n1 - 1, n2 - 1)]
    total = float(d[0, -1, -1] + cost[0, 0] + cost[-1, -1])
    return total, np.array(pairs, dtype=np.int64)
