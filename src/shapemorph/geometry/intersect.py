"""Whether, and where, polylines cross or touch themselves or each other.

A sweep along one axis pairs only the edges whose extents overlap on it
(the axis giving fewer pairs is chosen), and the pairs are tested with exact
orientation signs in chunks of bounded size.  Typical outlines cost
O(n log n); an adversarial one (every edge spanning the whole shape on both
axes) costs O(n^2) time but never more than ``chunk_pairs`` pairs of memory.
:func:`contours_cross` and :func:`crosses_itself` stop at the first hit;
:func:`find_crossings` says where every crossing is.

The points are first scaled by a power of two to unit size: that is exact,
so touching stays touching, and the orientation products neither overflow
nor underflow for coordinates near 1e308 or 1e-300.
"""

from __future__ import annotations

import ctypes
from collections.abc import Iterator, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from shapemorph import native
from shapemorph.geometry.arclength import cumulative_length

__all__ = [
    "MAX_CROSSING_PAIRS",
    "CrossingCheckTooCostly",
    "Crossings",
    "contours_cross",
    "meets_others",
    "crosses_itself",
    "find_crossings",
    "self_crossing",
]

#: Edge pairs with overlapping extents that :func:`find_crossings` tests at most (about 3 s).
#: Typical outlines need a few per edge; only outlines of long, tangled edges need more.
MAX_CROSSING_PAIRS = 50_000_000


class CrossingCheckTooCostly(Exception):
    """The polyline has more candidate edge pairs than the check may test."""

    def __init__(self, pairs: int, limit: int) -> None:
        super().__init__(f"{pairs} edge pairs to test, more than {limit}")
        self.pairs = pairs
        self.limit = limit


@dataclass(frozen=True)
class Crossings:
    """Pairs of edges of one polyline that meet.

    Attributes
    ----------
    first, second : (K,) ndarray of int
        Edge indices, ``first < second``; edge ``k`` runs from vertex ``k``
        to vertex ``k + 1`` (``0`` after the last for a closed polyline).
    points : (K, 2) ndarray
        Where they meet (for overlapping collinear edges, one point of the overlap).
    overlap : (K,) ndarray of bool
        Whether the two edges are collinear and share more than a point
        (or fold back onto each other).
    """

    first: np.ndarray
    second: np.ndarray
    points: np.ndarray
    overlap: np.ndarray

    def __len__(self) -> int:
        return int(self.first.size)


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
    edges = _Edges(arrays, flags)
    if edges.m == 0:
        return False
    if edges.folds()[0].size:
        return True
    for i, j in edges.candidates(chunk_pairs):
        if edges.meetings(i, j, first_hit=True)[0].size:
            return True
    return False


def meets_others(
    contours: Sequence[ArrayLike],
    closed: Sequence[bool],
    subjects: Sequence[int],
    *,
    chunk_pairs: int = 1_000_000,
) -> bool:
    """Whether a subject polyline crosses, touches or overlaps another polyline (whatever each does to itself).

    Parameters
    ----------
    contours : sequence of (N_k, 2) array_like
        As for :func:`contours_cross`.
    closed : sequence of bool
        Whether each is closed.
    subjects : sequence of int
        The polylines whose meetings with the others count.
    chunk_pairs : int, optional
        Largest number of edge pairs tested at once.

    Returns
    -------
    bool
    """
    arrays = [np.asarray(c, dtype=np.float64).reshape(-1, 2) for c in contours]
    edges = _Edges(arrays, [bool(c) for c in closed])
    if edges.m == 0:
        return False
    subject = np.zeros(len(arrays), dtype=bool)
    subject[list(subjects)] = True
    for i, j in edges.candidates(chunk_pairs):
        oi, oj = edges.owner[i], edges.owner[j]
        keep = (oi != oj) & (subject[oi] | subject[oj])
        if keep.any() and edges.meetings(i[keep], j[keep], first_hit=True)[0].size:
            return True
    return False


def self_crossing(
    contours: Sequence[ArrayLike], closed: bool | Sequence[bool] = True, *, chunk_pairs: int = 1_000_000
) -> np.ndarray:
    """Which polylines cross, touch or overlap themselves (as :func:`crosses_itself`), all in one sweep.

    Edges of different polylines are never paired, so many small contours
    cost about as much as one contour of all their edges.

    Returns
    -------
    (K,) ndarray of bool
    """
    arrays = [np.asarray(c, dtype=np.float64).reshape(-1, 2) for c in contours]
    flags = [bool(closed)] * len(arrays) if isinstance(closed, (bool, np.bool_)) else [bool(c) for c in closed]
    edges = _Edges(arrays, flags, separate=True)
    out = np.zeros(len(arrays), dtype=bool)
    if edges.m == 0:
        return out
    out[edges.owner[edges.folds()[0]]] = True
    for i, j in edges.candidates(chunk_pairs):
        keep = ~out[edges.owner[i]]
        hit = edges.meetings(i[keep], j[keep], where=False)[0]
        out[edges.owner[hit]] = True
    return out


def find_crossings(
    points: ArrayLike,
    closed: bool = True,
    *,
    first_only: bool = False,
    within: float | None = None,
    max_pairs: int = MAX_CROSSING_PAIRS,
    chunk_pairs: int = 1_000_000,
) -> Crossings:
    """The places where a polyline crosses, touches or overlaps itself.

    The same pairs count as in :func:`crosses_itself`.

    Parameters
    ----------
    points : (N, 2) array_like
        Vertices without consecutive duplicates; a closed polyline does not
        repeat its first point.
    closed : bool, optional
    first_only : bool, optional
        Stop at the first chunk of edge pairs that holds a crossing.
    within : float, optional
        Only pairs of edges with at most this length of the polyline
        between them (round the shorter way on a closed one): the small
        loops.  The pairs far apart along it are still counted against
        ``max_pairs``, but not tested.
    max_pairs : int, optional
        Most edge pairs with overlapping extents that may be tested.
    chunk_pairs : int, optional
        Largest number of edge pairs tested at once (bounds the memory).

    Returns
    -------
    Crossings
        Sorted by edge indices.

    Raises
    ------
    CrossingCheckTooCostly
        If more than ``max_pairs`` pairs would have to be tested.
    """
    p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    edges = _Edges([p], [bool(closed)])
    found = [edges.folds()]
    if edges.m and not (first_only and found[0][0].size):
        total = edges.pair_count()
        if total > max_pairs:
            raise CrossingCheckTooCostly(total, max_pairs)
        near = None if within is None else _Along(p, bool(closed), float(within))
        native_found = None if first_only else _meetings_native(edges, near)
        if native_found is not None:
            found.append(native_found)
        else:
            for i, j in edges.candidates(chunk_pairs):
                if near is not None:
                    keep = near(i, j)
                    i, j = i[keep], j[keep]
                found.append(edges.meetings(i, j))
                if first_only and found[-1][0].size:
                    break
    i = np.concatenate([f[0] for f in found]).astype(np.intp)
    j = np.concatenate([f[1] for f in found]).astype(np.intp)
    pts = np.concatenate([f[2] for f in found]).reshape(-1, 2)
    over = np.concatenate([f[3] for f in found]).astype(bool)
    first, second = np.minimum(i, j), np.maximum(i, j)
    order = np.lexsort((second, first))
    return Crossings(first[order], second[order], np.ldexp(pts[order], edges.exponent), over[order])


def _meetings_native(edges: "_Edges", near: "_Along | None") -> tuple[np.ndarray, ...] | None:
    """Every pair of the sweep that meets, as :meth:`_Edges.meetings` gives them, in one compiled
    pass; None without the kernel."""
    f64, i64, cap_t = native.F64, native.I64, ctypes.c_int64
    fn = native.kernel("sm_edge_meetings", ctypes.c_int64, [
        f64, f64, f64, f64, i64, i64, i64, cap_t, ctypes.c_int32, f64, f64, ctypes.c_double, ctypes.c_double,
        cap_t, i64, i64, f64, np.ctypeslib.ndpointer(dtype=np.uint8, flags="C_CONTIGUOUS")])
    if fn is None:
        return None
    order, count = (np.ascontiguousarray(x, dtype=np.int64) for x in edges.sweep())
    a, b, lo, hi = (np.ascontiguousarray(x, dtype=np.float64) for x in (edges.a, edges.b, edges.lo, edges.hi))
    nxt = np.ascontiguousarray(edges.nxt, dtype=np.int64)
    if near is None:
        start = step = np.zeros(1)
        total, within = float("inf"), float("inf")
    else:
        start, step = (np.ascontiguousarray(x, dtype=np.float64) for x in (near.start, near.step))
        total, within = near.total, near.within
    cap = max(64, edges.m)
    while True:
        i, j = np.empty(cap, np.int64), np.empty(cap, np.int64)
        point, overlap = np.empty((cap, 2)), np.empty(cap, np.uint8)
        hits = int(fn(a, b, lo, hi, nxt, order, count, edges.m, int(near is not None), start, step, total,
                      within, cap, i, j, point, overlap))
        if hits <= cap:
            return i[:hits], j[:hits], point[:hits], overlap[:hits].astype(bool)
        cap = hits


class _Along:
    """Which edge pairs have at most ``within`` of the polyline between them (the shorter way if closed)."""

    def __init__(self, points: np.ndarray, closed: bool, within: float) -> None:
        s = cumulative_length(points, closed)
        self.start, self.step = s[:-1], np.diff(s)
        self.total = float(s[-1]) if closed else float("inf")
        self.within = within

    def __call__(self, i: np.ndarray, j: np.ndarray) -> np.ndarray:
        lo, hi = np.minimum(i, j), np.maximum(i, j)
        inner = self.start[hi] - self.start[lo] - self.step[lo]
        outer = self.total - (self.start[hi] + self.step[hi] - self.start[lo])
        return np.minimum(inner, outer) <= self.within


class _Edges:
    """The edges of some polylines, scaled to unit size, with the sweep that pairs them."""

    def __init__(self, arrays: list[np.ndarray], flags: list[bool], *, separate: bool = False) -> None:
        kept = [(k, c, f) for k, (c, f) in enumerate(zip(arrays, flags)) if c.shape[0] >= (3 if f else 2)]
        self.separate = separate
        pts = np.concatenate([c for _, c, _ in kept]) if kept else np.zeros((0, 2))
        scale = float(np.max(np.abs(pts))) if pts.size else 0.0
        self.exponent = int(np.frexp(scale)[1]) if np.isfinite(scale) and scale > 0 else 0
        # Every polyline's edges at once (a drawing may hold 100,000 small contours).
        sizes = np.array([c.shape[0] for _, c, _ in kept], dtype=np.int64)
        is_closed = np.array([f for _, _, f in kept], dtype=bool)
        unit = np.ldexp(pts, -self.exponent)
        starts = np.cumsum(sizes) - sizes
        count = sizes - ~is_closed  # edges of each polyline
        self.m = m = int(count.sum())
        first_edge = np.cumsum(count) - count
        of = np.repeat(np.arange(len(kept)), count)
        j = np.arange(m) - first_edge[of]
        self.a = unit[starts[of] + j]
        self.b = unit[starts[of] + (j + 1) % np.maximum(sizes[of], 1)]
        # The next edge along the polyline; an open polyline ending where it starts is a
        # loop, so its end edges meet like neighbours.
        last = first_edge + count - 1
        loop = is_closed | (unit[starts] == unit[starts + sizes - 1]).all(axis=1) if len(kept) else is_closed
        self.nxt = np.arange(1, m + 1)
        self.nxt[last] = np.where(loop, first_edge, -1)
        turning = np.ones(m, dtype=bool)
        turning[last[~is_closed]] = False  # an open polyline's last edge has no next
        first = np.flatnonzero(turning)
        self.owner = np.array([k for k, _, _ in kept], dtype=np.int64)[of] if len(kept) else np.zeros(0, np.intp)
        self._fold_pairs = [(first, self.nxt[first])] if m else []
        self.lo, self.hi = np.minimum(self.a, self.b), np.maximum(self.a, self.b)
        self._sweep: tuple[np.ndarray, np.ndarray] | None = None

    def folds(self) -> tuple[np.ndarray, ...]:
        """Consecutive edges that turn back onto each other (zero-width spikes)."""
        if not self._fold_pairs:
            return np.zeros(0, np.intp), np.zeros(0, np.intp), np.zeros((0, 2)), np.zeros(0, bool)
        i = np.concatenate([f[0] for f in self._fold_pairs])
        j = np.concatenate([f[1] for f in self._fold_pairs])
        e = self.b - self.a
        e1, e2 = e[i], e[j]
        turn = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
        fold = (turn == 0.0) & ((e1 * e2).sum(axis=1) < 0.0)
        return i[fold], j[fold], self.b[i[fold]], np.ones(int(fold.sum()), dtype=bool)

    def sweep(self) -> tuple[np.ndarray, np.ndarray]:
        """Edges sorted by their low end on the better axis, and how many later edges start within each."""
        if self._sweep is None:
            lo, hi = self.lo, self.hi
            if self.separate and self.m:
                # Each polyline moved along the sweep axis clear of the others (for the pairing only: the
                # tests use the true points).  Adding the same shift keeps the order of any two values.
                shift = (3.0 * self.owner)[:, None]
                lo, hi = lo + shift, hi + shift
            self._sweep = min((_sweep(lo, hi, axis) for axis in (0, 1)), key=lambda oc: int(oc[1].sum()))
        return self._sweep

    def pair_count(self) -> int:
        return int(self.sweep()[1].sum())

    def candidates(self, chunk_pairs: int) -> Iterator[tuple[np.ndarray, np.ndarray]]:
        """Edge pairs whose extents overlap on the sweep axis, about ``chunk_pairs`` at a time."""
        order, count = self.sweep()
        cum = np.cumsum(count)
        k0, done = 0, 0
        while k0 < self.m:
            k1 = min(self.m, max(k0 + 1, int(np.searchsorted(cum, done + chunk_pairs, side="right"))))
            cnt = count[k0:k1]
            ks = np.repeat(np.arange(k0, k1), cnt)
            js = ks + 1 + np.arange(ks.size) - np.repeat(np.cumsum(cnt) - cnt, cnt)
            if ks.size:
                yield order[ks], order[js]
            done = int(cum[k1 - 1])
            k0 = k1

    def meetings(self, i: np.ndarray, j: np.ndarray, *, first_hit: bool = False, where: bool = True
                 ) -> tuple[np.ndarray, ...]:
        """``(i, j, point, overlap)`` of the pairs that meet (not neighbours along a polyline).

        Without ``where``, the points (and overlaps) are not computed; with
        ``first_hit`` neither, and proper crossings alone end the test early
        when there are some.
        """
        a, b, lo, hi, nxt = self.a, self.b, self.lo, self.hi, self.nxt
        keep = (nxt[i] != j) & (nxt[j] != i)
        keep &= np.all((lo[i] <= hi[j]) & (lo[j] <= hi[i]), axis=1)
        i, j = i[keep], j[keep]
        none = (i[:0], j[:0], np.zeros((0, 2)), np.zeros(0, bool))
        if i.size == 0:
            return none
        ai, bi, aj, bj = a[i], b[i], a[j], b[j]
        d1, d2 = _orientation(aj, bj, ai), _orientation(aj, bj, bi)
        d3, d4 = _orientation(ai, bi, aj), _orientation(ai, bi, bj)
        proper = (d1 * d2 < 0) & (d3 * d4 < 0)
        if first_hit and proper.any():
            return i[proper], j[proper], np.zeros((int(proper.sum()), 2)), np.zeros(int(proper.sum()), bool)

        def on(point, k):  # a collinear point inside the other edge's box lies on it
            return np.all((lo[k] <= point) & (point <= hi[k]), axis=1)

        t_ai, t_bi = (d1 == 0) & on(ai, j), (d2 == 0) & on(bi, j)
        t_aj, t_bj = (d3 == 0) & on(aj, i), (d4 == 0) & on(bj, i)
        hit = proper | t_ai | t_bi | t_aj | t_bj
        if first_hit or not where or not hit.any():
            return (i[hit], j[hit], np.zeros((int(hit.sum()), 2)), np.zeros(int(hit.sum()), bool)) if hit.any() else none
        ei, ej = bi - ai, bj - aj
        # Collinear edges sharing more than one point: their ranges along edge i overlap.
        collinear = (d1 == 0) & (d2 == 0) & hit
        with np.errstate(divide="ignore", invalid="ignore"):
            length2 = (ei * ei).sum(axis=1)
            s1, s2 = ((aj - ai) * ei).sum(axis=1) / length2, ((bj - ai) * ei).sum(axis=1) / length2
        overlap = collinear & (np.maximum(np.minimum(s1, s2), 0.0) < np.minimum(np.maximum(s1, s2), 1.0))
        denom = ei[:, 0] * ej[:, 1] - ei[:, 1] * ej[:, 0]
        w = aj - ai
        with np.errstate(divide="ignore", invalid="ignore"):
            t = np.clip((w[:, 0] * ej[:, 1] - w[:, 1] * ej[:, 0]) / denom, 0.0, 1.0)
        point = ai + np.nan_to_num(t)[:, None] * ei
        # Touching: the touching vertex itself, exactly.
        for mask, vertex in ((t_bj, bj), (t_aj, aj), (t_bi, bi), (t_ai, ai)):
            point = np.where((mask & ~proper)[:, None], vertex, point)
        return i[hit], j[hit], point[hit], overlap[hit]


def _sweep(lo: np.ndarray, hi: np.ndarray, axis: int) -> tuple[np.ndarray, np.ndarray]:
    """Edges sorted by their low end on ``axis``, and how many later edges start within each."""
    order = np.argsort(lo[:, axis], kind="stable")
    starts = lo[order, axis]
    end = np.searchsorted(starts, hi[order, axis], side="right")
    return order, end - np.arange(order.size) - 1


def _orientation(p: np.ndarray, q: np.ndarray, r: np.ndarray) -> np.ndarray:
    """Sign of the turn p -> q -> r, over the leading axes (broadcast)."""
    return np.sign((q[..., 0] - p[..., 0]) * (r[..., 1] - p[..., 1]) - (q[..., 1] - p[..., 1]) * (r[..., 0] - p[..., 0]))
