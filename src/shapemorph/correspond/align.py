"""Proportional chord-length vertex alignment between matched feature points (ALGORITHM §6)."""

from __future__ import annotations

from dataclasses import dataclass

import ctypes

import numpy as np

from shapemorph import native

__all__ = ["Alignment", "align_vertices"]

_MERGE_TOL = 1e-9


@dataclass(frozen=True)
class Alignment:
    """Two contours with equal vertex counts, vertex k of one matching vertex k of the other.

    Attributes
    ----------
    source, target : (M, 2) ndarray
        Aligned contours (read-only).  Every original vertex of each input
        appears in its aligned contour.
    anchors : (K,) ndarray of int
        Indices into the aligned contours of the matched feature points, in
        order; ``anchors[0] == 0``.
    source_vertex, target_vertex : (M,) ndarray of int
        For each aligned vertex, the input vertex it reproduces, or -1 where
        the vertex was inserted to match the other contour.
    """

    source: np.ndarray
    target: np.ndarray
    anchors: np.ndarray
    source_vertex: np.ndarray
    target_vertex: np.ndarray


def _feature_params(points: np.ndarray, anchor_idx: np.ndarray, closed: bool):
    """Global parameter g = k + u of every vertex, walking from the first anchor.

    Returns the vertex order used (indices into ``points``), g for each, and
    the points with the closing copy of the first anchor appended (closed).
    """
    n = points.shape[0]
    if closed:
        order = (anchor_idx[0] + np.arange(n + 1)) % n
        pos = (anchor_idx - anchor_idx[0]) % n
        pos = np.append(pos, n)
    else:
        order = np.arange(n)
        pos = np.asarray(anchor_idx)
    pts = points[order]
    d = np.diff(pts, axis=0)
    s = np.concatenate([[0.0], np.cumsum(np.hypot(d[:, 0], d[:, 1]))])
    k = np.clip(np.searchsorted(pos, np.arange(order.size), side="right") - 1, 0, pos.size - 2)
    span = s[pos[k + 1]] - s[pos[k]]
    u = np.where(span > 0, (s - s[pos[k]]) / np.where(span > 0, span, 1.0), 0.0)
    g = k + u
    g[pos] = np.arange(pos.size)  # anchors exactly on integers
    return order, g, pts


def _native_ok(source, target, pairs, closed) -> bool:
    """Whether the kernel reads the inputs as the numpy path does: (N, 2) finite points,
    (K, 2) pairs indexing them (K >= 1 closed, >= 2 open)."""
    src, tgt = np.asarray(source), np.asarray(target)
    if src.ndim != 2 or tgt.ndim != 2 or src.shape[1] != 2 or tgt.shape[1] != 2 or pairs.ndim != 2:
        return False
    if pairs.shape[1] != 2 or pairs.shape[0] < (1 if closed else 2):
        return False
    if pairs.min() < 0 or pairs[:, 0].max() >= src.shape[0] or pairs[:, 1].max() >= tgt.shape[0]:
        return False
    return bool(np.isfinite(src).all() and np.isfinite(tgt).all())


def _align_native(source, target, pairs, closed) -> Alignment | None:
    """:func:`align_vertices` in one compiled pass; None without the kernel, for input it
    does not take, or where it declines (pairs out of order)."""
    i64, f64, idx = ctypes.c_int64, native.F64, native.I64
    fn = native.kernel("sm_align_vertices", i64, [f64, i64, f64, i64, idx, i64, ctypes.c_int32, f64, f64, idx, idx, f64])
    if fn is None or not _native_ok(source, target, pairs, closed):
        return None
    src = np.ascontiguousarray(source, dtype=np.float64)
    tgt = np.ascontiguousarray(target, dtype=np.float64)
    cap = src.shape[0] + tgt.shape[0]
    out1, out2 = np.empty((cap, 2)), np.empty((cap, 2))
    src_vertex, tgt_vertex = np.empty(cap, np.int64), np.empty(cap, np.int64)
    g_out = np.empty(cap)
    m = fn(src, src.shape[0], tgt, tgt.shape[0], pairs, pairs.shape[0], int(closed), out1, out2,
           src_vertex, tgt_vertex, g_out)
    if m == -2:
        raise MemoryError("align_vertices: out of memory")
    if m < 0:
        return None
    anchors = np.searchsorted(g_out[:m], np.arange(pairs.shape[0]) - 0.5 * _MERGE_TOL)
    out = (out1[:m].copy(), out2[:m].copy(), anchors, src_vertex[:m].copy(), tgt_vertex[:m].copy())
    for a in out:
        a.setflags(write=False)
    return Alignment(*out)


def align_vertices(
    source: np.ndarray, target: np.ndarray, pairs: np.ndarray, *, closed: bool = True
) -> Alignment:
    """Insert vertices so both contours have the same proportional chord-length parameters.

    Parameters
    ----------
    source, target : (N1, 2), (N2, 2) ndarray
        Validated contours.
    pairs : (K, 2) array of int
        Matched vertex indices ``(i, j)``, in cyclic order along both contours
        (open curves: ``(0, 0)`` first and ``(N1-1, N2-1)`` last).  Between
        consecutive pairs the parameter of each vertex is its chord length
        from the feature start divided by the feature length.
    closed : bool, optional

    Returns
    -------
    Alignment
    """
    pairs = np.ascontiguousarray(pairs, dtype=np.int64)
    aligned = _align_native(source, target, pairs, closed)
    if aligned is not None:
        return aligned
    order1, g1, pts1 = _feature_params(source, pairs[:, 0], closed)
    order2, g2, pts2 = _feature_params(target, pairs[:, 1], closed)
    if closed:
        # Drop the closing copy of the first anchor (g = K).
        order1, g1, pts1 = order1[:-1], g1[:-1], pts1
        order2, g2, pts2 = order2[:-1], g2[:-1], pts2
    tag = np.concatenate([np.zeros(g1.size, np.int8), np.ones(g2.size, np.int8)])
    g_all = np.concatenate([g1, g2])
    vert = np.concatenate([order1, order2])
    sort = np.lexsort((tag, g_all))
    g_sorted, tag_sorted, vert_sorted = g_all[sort], tag[sort], vert[sort]
    # Merge parameters closer than the tolerance (relative to one feature's span of 1).
    new_group = np.concatenate([[True], np.diff(g_sorted) > _MERGE_TOL])
    group = np.cumsum(new_group) - 1
    n_out = int(group[-1]) + 1
    g_out = g_sorted[new_group]
    src_vertex = np.full(n_out, -1, np.int64)
    tgt_vertex = np.full(n_out, -1, np.int64)
    is_src = tag_sorted == 0
    src_vertex[group[is_src]] = vert_sorted[is_src]
    tgt_vertex[group[~is_src]] = vert_sorted[~is_src]
    # Closed: the closing copy of the first anchor ends the last feature, at g = K.
    n_pairs = float(pairs.shape[0])
    g1_knots = np.append(g1, n_pairs) if closed else g1
    g2_knots = np.append(g2, n_pairs) if closed else g2
    p1 = pts1[: g1_knots.size]
    p2 = pts2[: g2_knots.size]
    out1 = np.column_stack([np.interp(g_out, g1_knots, p1[:, 0]), np.interp(g_out, g1_knots, p1[:, 1])])
    out2 = np.column_stack([np.interp(g_out, g2_knots, p2[:, 0]), np.interp(g_out, g2_knots, p2[:, 1])])
    # Original vertices are reproduced exactly, not up to the merge tolerance.
    has1, has2 = src_vertex >= 0, tgt_vertex >= 0
    out1[has1] = source[src_vertex[has1]]
    out2[has2] = target[tgt_vertex[has2]]
    anchors = np.searchsorted(g_out, np.arange(pairs.shape[0]) - 0.5 * _MERGE_TOL)
    for a in (out1, out2, anchors, src_vertex, tgt_vertex):
        a.setflags(write=False)
    return Alignment(out1, out2, anchors, src_vertex, tgt_vertex)
