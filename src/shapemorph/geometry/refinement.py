"""Where the vertices of a refined polyline lie on the polyline it refines.

A morph's aligned outline holds every vertex of its input bit for bit plus
vertices inserted on its edges.  Written as *vertex parameters* ``p`` on the
coarser polyline (vertex ``floor(p)``, then the fraction ``p - floor(p)`` of
the way along the next edge), the refined vertices can be placed on any
moved copy of the coarse polyline: original vertices exactly (integer ``p``),
inserted ones on the same edge at the same fraction.  Keyframe chains use
this to give every segment's frames one vertex set.
"""

from __future__ import annotations

import numpy as np

from shapemorph.errors import MatchingError

__all__ = ["compose_params", "refined_params", "rows_at"]


def _keys(points: np.ndarray) -> np.ndarray:
    """Each ``(x, y)`` row as one opaque 16-byte value (exact comparison, sortable)."""
    return np.ascontiguousarray(points, dtype=np.float64).view(np.dtype((np.void, 16))).ravel()


def refined_params(coarse: np.ndarray, refined: np.ndarray, closed: bool) -> np.ndarray:
    """Vertex parameter on ``coarse`` of every vertex of ``refined``.

    Parameters
    ----------
    coarse : (N, 2) ndarray
    refined : (M, 2) ndarray
        A polyline through points of ``coarse``: some of its vertices equal
        vertices of ``coarse`` exactly, the others lie on the coarse edges
        between them (in either direction of travel).
    closed : bool

    Returns
    -------
    (M,) ndarray
        In ``[0, N)`` if closed, ``[0, N - 1]`` if open; integers where a
        vertex is a coarse vertex.

    Raises
    ------
    MatchingError
        If no vertex of ``refined`` is a vertex of ``coarse``.
    """
    n = coarse.shape[0]
    kc, kr = _keys(coarse), _keys(refined)
    order = np.argsort(kc, kind="stable")
    pos = np.clip(np.searchsorted(kc[order], kr), 0, n - 1)
    hit = kc[order][pos] == kr
    if not hit.any():
        raise MatchingError("a key shape of the chain shares no vertex with the frames that reach it")
    p = np.where(hit, order[pos], -1).astype(np.float64)
    hits = np.flatnonzero(hit)
    miss = np.flatnonzero(~hit)
    if miss.size == 0:
        return p
    before = np.searchsorted(hits, miss, side="right") - 1
    after = np.searchsorted(hits, miss, side="left")
    lo = p[hits[before % hits.size]].astype(np.int64)
    hi = p[hits[after % hits.size]].astype(np.int64)
    # Most inserted vertices lie between two neighbouring coarse vertices: one edge, at once.
    step = (lambda v: (v + 1) % n) if closed else (lambda v: v + 1)  # noqa: E731
    forward, backward = hi == step(lo), lo == step(hi)
    for mask, edge in ((forward, lo), (backward, hi)):
        e = edge[mask]
        start, d = coarse[e], coarse[step(e) % n] - coarse[e]
        g = ((refined[miss[mask]] - start) * d).sum(axis=1) / np.maximum((d * d).sum(axis=1), 1e-300)
        p[miss[mask]] = e + np.clip(g, 0.0, 1.0)
    for r, a, b in zip(miss[~(forward | backward)], lo[~(forward | backward)], hi[~(forward | backward)]):
        p[r] = _on_edges(coarse, refined[r], int(a), int(b), closed)
    return np.mod(p, n) if closed else p


def _on_edges(coarse: np.ndarray, x: np.ndarray, a: int, b: int, closed: bool) -> float:
    """Parameter of the point of the coarse polyline between vertices a and b (the shorter way) nearest to x."""
    n = coarse.shape[0]
    if closed:
        fwd, back = (b - a) % n, (a - b) % n
        start, count = (a, max(fwd, 1)) if fwd <= back else (b, max(back, 1))
        edges = (start + np.arange(count)) % n
    else:
        lo, hi = min(a, b), max(a, b)
        edges = np.arange(lo, max(hi, lo + 1))
        edges = edges[edges < n - 1]
    start, end = coarse[edges], coarse[(edges + 1) % n]
    d = end - start
    g = np.clip(((x - start) * d).sum(axis=1) / np.maximum((d * d).sum(axis=1), 1e-300), 0.0, 1.0)
    best = int(np.argmin(np.hypot(*(start + g[:, None] * d - x).T)))
    return float(edges[best] + g[best]) % n if closed else float(edges[best] + g[best])


def compose_params(p_a: np.ndarray, p_b: np.ndarray, frac: np.ndarray, n: int, closed: bool) -> np.ndarray:
    """Parameter of the points a fraction ``frac`` of the way from parameters ``p_a`` to ``p_b`` (one edge apart).

    ``frac == 0`` gives ``p_a`` itself, exactly; a closed polyline is walked
    the short way round.
    """
    p_b = np.asarray(p_b, dtype=np.float64)
    if closed:
        p_b = np.where(p_b - p_a > 0.5 * n, p_b - n, np.where(p_a - p_b > 0.5 * n, p_b + n, p_b))
    out = np.where(frac == 0.0, p_a, (1.0 - frac) * p_a + frac * p_b)
    return np.mod(out, n) if closed else out


def rows_at(params: np.ndarray, n: int, closed: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The two vertices ``(a, b)`` and the fraction ``f`` that place each parameter: ``x = v_a + f (v_b - v_a)``."""
    a = np.floor(params).astype(np.int64)
    if not closed:
        a = np.minimum(a, n - 1)
    f = params - a
    b = (a + 1) % n if closed else np.minimum(a + 1, n - 1)
    return a, b, np.where(b == a, 0.0, f)
