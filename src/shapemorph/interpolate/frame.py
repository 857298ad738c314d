"""The frame mesh: which aligned vertices are frame vertices, and the triangles between them.

The paper's frame polygon runs through the matched feature points (Yang &
Feng 2009, §3.3.1).  Three matched points on a smooth icon make a triangle
that does not approximate the shape, so features longer than
``max_feature_rel`` of the outline are split by extra frame vertices; a shape
of several contours gets frame vertices about every ``spacing`` along each
contour, so that triangles can span the strokes between contours.  The
triangles of the mesh are each frame polygon's own ``(k - 1, k, k + 1)``
triangles, the Delaunay triangles of the frame vertices that fill the shape
(of the source and of the target, so neither end is favoured), and those
joining different contours across empty space.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.spatial import Delaunay

from shapemorph.geometry.arclength import cumulative_length
from shapemorph.geometry.nesting import points_in_polygon
from shapemorph.interpolate.triangulate import compatible_triangulation

__all__ = ["FramePart", "FrameMesh", "build_frame", "frame_vertices", "refine_edges"]

_FLAT_TRIANGLE = 1e-6  # twice the area over the longest edge squared, below which a triangle is dropped
_GRID = 1e-9  # unit-size grid on which split positions and triangulations are decided


@dataclass(frozen=True)
class FramePart:
    """One matched contour pair as the frame sees it (unit-size coordinates).

    Attributes
    ----------
    source, target : (M, 2) ndarray
        Aligned contours.
    anchors : (K,) ndarray of int
        Frame vertices (indices into the aligned contours), in order.
    closed : bool
    """

    source: np.ndarray
    target: np.ndarray
    anchors: np.ndarray
    closed: bool


@dataclass(frozen=True)
class FrameMesh:
    """Frame vertices of every part (and control points), and the triangles over them.

    Attributes
    ----------
    P, Q : (n, 2) ndarray
        Source and target positions.
    slices : tuple of slice
        Rows of each part's frame vertices, then one row per control point.
    chains : tuple of (start, stop, closed)
        Each part's frame polygon.
    triangles : (m, 3) ndarray of int
        Filling and linking triangles (not the chains').
    weights : (m,) ndarray
    chain_weights : tuple of float
        Weight of each chain's own ``(k - 1, k, k + 1)`` triangles: 0 for a
        closed chain triangulated compatibly at both ends, 1 otherwise.
    """

    P: np.ndarray
    Q: np.ndarray
    slices: tuple[slice, ...]
    chains: tuple[tuple[int, int, bool], ...]
    triangles: np.ndarray
    weights: np.ndarray
    chain_weights: tuple[float, ...] = ()


def _unit_params(points: np.ndarray, closed: bool) -> np.ndarray:
    s = cumulative_length(points, closed)
    return s / s[-1]


def _span(u: np.ndarray, a: int, b: int, n: int) -> float:
    """Normalised arc length from aligned vertex a to b (b may exceed n for the wrap)."""
    ub = 1.0 if b == n else (u[b] if b < n else u[b - n] + 1.0)
    return float(ub - u[a])


def _unwrapped(u: np.ndarray, idx: np.ndarray, n: int) -> np.ndarray:
    wrap = idx >= n
    return np.where(wrap, u[np.minimum(idx - n, n)] + 1.0, u[np.minimum(idx, n)])


def frame_vertices(
    source: np.ndarray, target: np.ndarray, anchors: np.ndarray, closed: bool, max_rel: float | None
) -> np.ndarray:
    """Matched anchors plus even splits of every feature longer than ``max_rel`` of the perimeter.

    A closed frame has at least three vertices: the longest gaps between
    fewer anchors are split at their middle.  ``None`` keeps the anchors
    alone, as in the paper (and the three-vertex rule).
    """
    anchors = np.asarray(anchors, dtype=np.int64)
    n = source.shape[0]
    out = anchors
    if max_rel is not None:
        u = [_unit_params(source, closed), _unit_params(target, closed)]
        u_mean = 0.5 * (u[0] + u[1])
        ends = np.append(anchors[1:], anchors[0] + n) if closed else anchors[1:]
        starts = anchors if closed else anchors[:-1]
        par_all = np.concatenate([u_mean[:n], u_mean[:n] + 1.0]) if closed else u_mean
        grid_all = None
        extra = []
        for a, b in zip(starts, ends):
            span = max(_span(u[0], a, b, n), _span(u[1], a, b, n))
            pieces = int(np.ceil(span / max_rel - 1e-9))
            if pieces <= 1 or b - a < 2:
                continue
            if grid_all is None:
                # Evenly spaced vertices often sit exactly where a split falls: compared on a
                # grid, rounding at 1e-16 does not move the split to the next vertex.
                grid_all = np.round(par_all, 9)
            lo, hi = par_all[a], par_all[b]
            want = lo + (hi - lo) * np.arange(1, pieces) / pieces
            at = np.searchsorted(grid_all[a : b + 1], np.round(want, 9))
            extra.extend(int(a + i) % n for i in np.clip(at, 1, b - a - 1))
        out = np.unique(np.concatenate([anchors, np.asarray(extra, dtype=np.int64)]))
        if closed:
            # The first matched anchor stays first, so features start where the matching put them.
            out = np.roll(out, -int(np.searchsorted(out, anchors[0])))
    out = _at_least_three(source, target, out) if closed else out
    return _untangled(source, target, out, closed)


def _crossing_edges(points: np.ndarray, closed: bool) -> np.ndarray:
    """Indices ``e`` of the edges ``(e, e + 1)`` of a small polyline that cross or touch another, not adjacent, edge."""
    a = points
    b = np.roll(points, -1, axis=0) if closed else points[1:]
    a = a if closed else a[:-1]
    k = a.shape[0]
    if k < 3:
        return np.zeros(0, dtype=np.intp)
    i, j = np.triu_indices(k, 2)
    if closed:
        keep = ~((i == 0) & (j == k - 1))
        i, j = i[keep], j[keep]

    def orient(p, q, r):
        return np.sign((q[:, 0] - p[:, 0]) * (r[:, 1] - p[:, 1]) - (q[:, 1] - p[:, 1]) * (r[:, 0] - p[:, 0]))

    d1, d2 = orient(a[j], b[j], a[i]), orient(a[j], b[j], b[i])
    d3, d4 = orient(a[i], b[i], a[j]), orient(a[i], b[i], b[j])
    hit = (d1 * d2 <= 0) & (d3 * d4 <= 0)
    hit &= np.all((np.minimum(a[i], b[i]) <= np.maximum(a[j], b[j]))
                  & (np.minimum(a[j], b[j]) <= np.maximum(a[i], b[i])), axis=1)
    return np.unique(np.concatenate([i[hit], j[hit]]))


def _untangled(source: np.ndarray, target: np.ndarray, anchors: np.ndarray, closed: bool, rounds: int = 8) -> np.ndarray:
    """Frame vertices added until the frame polygon crosses itself at neither end.

    A coarse frame of a simple outline can cut across itself where the
    outline folds back (a thin limb, a deep notch); ARAP then interpolates a
    polygon that is already tangled.  Each frame edge that crosses another
    at either end gets the aligned vertex nearest the middle of its feature,
    until none crosses (or a feature has no vertex left to split).
    """
    n = source.shape[0]
    out = np.asarray(anchors, dtype=np.int64)
    for _ in range(rounds):
        if out.size < 3:
            return out
        bad = np.union1d(_crossing_edges(source[out], closed), _crossing_edges(target[out], closed))
        if bad.size == 0:
            return out
        starts = out[bad]
        ends = out[(bad + 1) % out.size] if closed else out[bad + 1]
        span = np.where(ends > starts, ends - starts, ends + n - starts)
        split = span >= 2
        if not split.any():
            return out
        middle = (starts[split] + span[split] // 2) % n
        first = out[0]
        out = np.unique(np.concatenate([out, middle]))
        if closed:
            out = np.roll(out, -int(np.searchsorted(out, first)))
    return out


def _at_least_three(source: np.ndarray, target: np.ndarray, anchors: np.ndarray) -> np.ndarray:
    """A closed frame needs three vertices: add the aligned vertex nearest the middle of the longest gap."""
    n = source.shape[0]
    out = [int(a) for a in anchors]
    if len(out) >= 3 or n < 3:
        return anchors
    u = 0.5 * (_unit_params(source, True) + _unit_params(target, True))
    while len(out) < 3:
        starts = np.array(sorted(out) if out else [0])
        ends = np.append(starts[1:], starts[0] + n)
        spans = np.where(ends - starts >= 2, _unwrapped(u, ends, n) - _unwrapped(u, starts, n), -1.0)
        g = int(np.argmax(spans))
        idx = np.arange(starts[g] + 1, ends[g])
        middle = 0.5 * (_unwrapped(u, starts[g : g + 1], n) + _unwrapped(u, ends[g : g + 1], n))
        out.append(int(idx[np.argmin(np.abs(_unwrapped(u, idx, n) - middle))]) % n)
    first = int(anchors[0]) if anchors.size else 0
    arr = np.unique(np.asarray(out, dtype=np.int64))
    return np.roll(arr, -int(np.searchsorted(arr, first)))


def refine_edges(
    source: np.ndarray, target: np.ndarray, anchors: np.ndarray, closed: bool, spacing: tuple[float, float]
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Aligned contours with extra vertices and frame vertices at most about ``spacing`` apart.

    Edges longer than half the spacing (source or target side) are split
    evenly in both contours, which changes neither polygon; then, along each
    feature, the vertex where the (mean relative) arc length passes each
    multiple of the spacing becomes a frame vertex too.  The anchors stay.

    Returns
    -------
    source, target : (M', 2) ndarray
    anchors : (K',) ndarray of int
    origin : (M',) ndarray of int
        For each new vertex, the old vertex it is (-1: inserted).
    """
    s_sp, t_sp = spacing
    n = source.shape[0]
    nxt = (np.arange(n) + 1) % n if closed else np.minimum(np.arange(n) + 1, n - 1)
    e_s = np.linalg.norm(source[nxt] - source, axis=1) / s_sp
    e_t = np.linalg.norm(target[nxt] - target, axis=1) / t_sp
    n_split = np.maximum(1, np.ceil(2.0 * np.maximum(e_s, e_t)).astype(np.intp))
    if not closed:
        n_split[-1] = 1
    first = np.concatenate([[0], np.cumsum(n_split)[:-1]])
    edge = np.repeat(np.arange(n), n_split)
    frac = (np.arange(edge.size) - first[edge]) / n_split[edge]
    src = source[edge] + frac[:, None] * (source[nxt[edge]] - source[edge])
    tgt = target[edge] + frac[:, None] * (target[nxt[edge]] - target[edge])
    origin = np.where(frac == 0.0, edge, -1)
    old = first[np.asarray(anchors)]
    m = src.shape[0]
    step = 0.5 * (np.linalg.norm(np.roll(src, -1, axis=0) - src, axis=1) / s_sp
                  + np.linalg.norm(np.roll(tgt, -1, axis=0) - tgt, axis=1) / t_sp)
    if not closed:
        step[-1] = 0.0
    cum = np.concatenate([[0.0], np.cumsum(step)])  # cum[i]: length up to vertex i; cum[m] closes the loop
    bounds = np.append(old, m) if closed else old  # anchors[0] == 0: the last feature ends at the loop's end
    keep = [old]
    for a, b in zip(bounds[:-1], bounds[1:]):
        idx = np.arange(a + 1, b)
        level = np.floor(cum[idx] - cum[a])
        keep.append(idx[(level > np.concatenate([[0.0], level[:-1]])) & (cum[b] - cum[idx] > 0.5)])
    return src, tgt, np.unique(np.concatenate(keep)), origin


def _delaunay(points: np.ndarray) -> np.ndarray:
    """Delaunay triangles of unit-size points on a fine grid, sorted input (empty if degenerate)."""
    if points.shape[0] < 3:
        return np.zeros((0, 3), dtype=np.intp)
    # On a grid, exactly collinear or cocircular vertices stay exactly so and rounding noise
    # cannot switch qhull to another triangulation; sorted, the result depends on the point
    # set only, not on the order of the contours.
    grid = np.round(points / _GRID) * _GRID
    order = np.lexsort((grid[:, 1], grid[:, 0]))
    try:
        tri = order[Delaunay(grid[order]).simplices].astype(np.intp)
    except Exception:  # qhull refuses collinear or degenerate point sets
        return np.zeros((0, 3), dtype=np.intp)
    corners = points[tri]
    e1, e2 = corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]
    area2 = np.abs(e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0])
    longest = np.max(np.sum((corners - np.roll(corners, 1, axis=1)) ** 2, axis=-1), axis=1)
    return tri[area2 > _FLAT_TRIANGLE * longest]


def _mesh_triangles(points: np.ndarray, owner: np.ndarray, rings: Sequence[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """Delaunay triangles that join different contours, and whether each fills the shape (even-odd over ``rings``).

    A contour's own interior is triangulated compatibly (:func:`_part_triangles`).
    """
    tri = _delaunay(points)
    if tri.shape[0] == 0:
        return tri, np.zeros(0, dtype=bool)
    o = owner[tri]
    mixed = ~((o[:, 0] == o[:, 1]) & (o[:, 1] == o[:, 2]))
    centre = points[tri].mean(axis=1)
    filled = np.zeros(len(tri), dtype=bool)
    for ring in rings:
        filled ^= points_in_polygon(centre, ring)
    return tri[mixed], filled[mixed]


def _part_triangles(P: np.ndarray, Q: np.ndarray) -> np.ndarray:
    """A compatible triangulation of one closed frame polygon's interior at both ends (empty if they wind oppositely)."""
    a_p, a_q = _signed_area(P), _signed_area(Q)
    if P.shape[0] < 3 or a_p * a_q <= 0.0:
        return np.zeros((0, 3), dtype=np.intp)
    order = np.arange(P.shape[0]) if a_p > 0.0 else np.arange(P.shape[0])[::-1]
    tri, _ = compatible_triangulation(P[order], Q[order])
    return order[tri]


def _signed_area(P: np.ndarray) -> float:
    x, y = P[:, 0], P[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def build_frame(
    parts: Sequence[FramePart],
    controls: Sequence[tuple[np.ndarray, np.ndarray]],
    source_rings: Sequence[np.ndarray],
    target_rings: Sequence[np.ndarray],
    link_weight: float,
) -> FrameMesh:
    """The frame mesh of a whole shape.

    Parameters
    ----------
    parts : sequence of FramePart
    controls : sequence of ((2,), (2,)) ndarray
        Source and target positions of control points (where a contour
        appears or vanishes); they join the mesh as vertices of their own.
    source_rings, target_rings : sequence of (N, 2) ndarray
        The closed contours of each shape (unit size), for the inside test.
    link_weight : float
        Weight of triangles joining different contours across empty space,
        relative to the others (1).
    """
    P_parts, Q_parts, owner, slices, chains = [], [], [], [], []
    start = 0
    for k, part in enumerate(parts):
        fp, fq = part.source[part.anchors], part.target[part.anchors]
        P_parts.append(fp)
        Q_parts.append(fq)
        owner.append(np.full(len(fp), k))
        slices.append(slice(start, start + len(fp)))
        chains.append((start, start + len(fp), part.closed))
        start += len(fp)
    for g, (a, b) in enumerate(controls):
        P_parts.append(np.asarray(a, dtype=np.float64)[None])
        Q_parts.append(np.asarray(b, dtype=np.float64)[None])
        owner.append(np.array([len(parts) + g]))
        slices.append(slice(start, start + 1))
        start += 1
    P, Q = np.vstack(P_parts), np.vstack(Q_parts)
    own = np.concatenate(owner)
    tri_s, in_s = _mesh_triangles(P, own, source_rings)
    tri_t, in_t = _mesh_triangles(Q, own, target_rings)
    own_tri = [_part_triangles(P[sl], Q[sl]) + sl.start if part.closed else np.zeros((0, 3), np.intp)
               for sl, part in zip(slices, parts)]
    chain_weights = tuple(0.0 if len(t) else 1.0 for t in own_tri)
    both = np.vstack([tri_s, tri_t, *own_tri])
    filled = np.concatenate([in_s, in_t, np.ones(sum(len(t) for t in own_tri), dtype=bool)])
    if both.shape[0]:
        # One integer per vertex set: both ends' triangles once each, whatever their vertex order.
        corners = np.sort(both, axis=1).astype(np.int64)
        _, first = np.unique((corners[:, 0] * start + corners[:, 1]) * start + corners[:, 2], return_index=True)
        first = np.sort(first)
        both, filled = both[first], filled[first]
    weights = np.where(filled, 1.0, float(link_weight))
    for a in (P, Q, both, weights):
        a.setflags(write=False)
    return FrameMesh(P, Q, tuple(slices), tuple(chains), both.astype(np.intp), weights, chain_weights)
