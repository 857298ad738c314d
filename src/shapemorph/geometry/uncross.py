"""Repairing a closed outline that crosses itself: split it into loops that do not cross.

:func:`split_self_crossing` uncrosses the outline at every crossing that
:func:`~shapemorph.geometry.intersect.find_crossings` finds, the way
Seifert's construction does: at a crossing the curve arriving on one branch
leaves on the other one's continuation.  That turns the curve into loops that
do not cross each other (they may touch at the old crossing points, and may
nest), whose winding numbers add up to the original curve's everywhere.  The
fill rule then says which loops bound the filled region (outer contours or
holes) and which separate two filled regions or two empty ones (dropped).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from shapemorph.geometry.intersect import Crossings, find_crossings

__all__ = ["split_self_crossing"]


def split_self_crossing(points: ArrayLike, fill_rule: str = "nonzero") -> list[np.ndarray]:
    """Split a closed outline that crosses itself into loops that do not cross.

    Parameters
    ----------
    points : (N, 2) array_like
        A closed polyline, first point not repeated, consecutive duplicates removed.
    fill_rule : {"nonzero", "evenodd"}, optional
        Which regions of the self-crossing outline are filled.

    Returns
    -------
    list of (M, 2) ndarray
        The loops that bound the filled region (as outer contours or holes,
        in any orientation: nest and orient them with
        :func:`~shapemorph.geometry.nesting.classify_contours` and the same
        fill rule).  A loop is dropped if it has no area or if the region is
        filled (or unfilled) on both of its sides.  Zero-width spikes are cut
        off first.

    Raises
    ------
    ValueError
        If two edges overlap along a line (the loops would not be defined),
        or ``fill_rule`` is not allowed.
    CrossingCheckTooCostly
        If the outline is too tangled to search (see :func:`find_crossings`).
    """
    if fill_rule not in ("nonzero", "evenodd"):
        raise ValueError(f"fill_rule must be 'nonzero' or 'evenodd', got {fill_rule!r}")
    p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    # An exact power-of-two scale to unit size: no product below over- or underflows.
    scale = float(np.max(np.abs(p))) if p.size else 0.0
    exponent = int(np.frexp(scale)[1]) if np.isfinite(scale) and scale > 0 else 0
    p = _without_spikes(np.ldexp(p, -exponent))
    if p.shape[0] < 3:
        return []
    found = find_crossings(p, True)
    if len(found) == 0:
        return [np.ldexp(p, exponent)]
    if found.overlap.any():
        k = int(np.argmax(found.overlap))
        x, y = found.points[k]
        raise ValueError(f"edges {found.first[k]} and {found.second[k]} overlap along a line near ({x:.6g}, {y:.6g})")
    ring, slots = _insert_crossings(p, found)
    loops = _seifert_loops(ring, slots)
    return [np.ldexp(c, exponent) for c in _boundary_loops(loops, fill_rule)]


def _without_spikes(p: np.ndarray) -> np.ndarray:
    """The polygon with every vertex removed where it turns back on itself or repeats."""
    for _ in range(p.shape[0]):
        if p.shape[0] < 3:
            return p
        prev, nxt = np.roll(p, 1, axis=0), np.roll(p, -1, axis=0)
        e1, e2 = p - prev, nxt - p
        turn = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
        bad = ((turn == 0.0) & ((e1 * e2).sum(axis=1) <= 0.0)) | np.all(e2 == 0.0, axis=1)
        if not bad.any():
            return p
        # Remove one vertex of each run at a time: removing neighbours together could skip a fold.
        bad &= ~np.roll(bad, 1)
        p = p[~bad] if (~bad).sum() >= 1 else p[:0]
    return p


def _insert_crossings(p: np.ndarray, found: Crossings) -> tuple[np.ndarray, list[tuple[int, int]]]:
    """The vertex ring with every crossing point inserted on both of its edges, and the
    two ring positions of each crossing (a crossing at a vertex uses the vertex)."""
    n = p.shape[0]
    per_edge: dict[int, set[float]] = {}
    ends: list[list[tuple[int, float]]] = []  # per crossing: (edge, t) or (vertex, -1)
    for e1, e2, xy in zip(found.first.tolist(), found.second.tolist(), found.points):
        marks = []
        for e in (e1, e2):
            a, b = p[e], p[(e + 1) % n]
            if np.array_equal(xy, a):
                marks.append((e, -1.0))
            elif np.array_equal(xy, b):
                marks.append(((e + 1) % n, -1.0))
            else:
                d = b - a
                t = float(np.clip(np.dot(xy - a, d) / np.dot(d, d), 0.0, 1.0))
                per_edge.setdefault(e, set()).add(t)
                marks.append((e, t))
        ends.append(marks)
    ring: list[np.ndarray] = []
    position: dict[tuple[int, float], int] = {}
    for e in range(n):
        position[(e, -1.0)] = len(ring)
        ring.append(p[e])
        a, d = p[e], p[(e + 1) % n] - p[e]
        for t in sorted(per_edge.get(e, ())):
            position[(e, t)] = len(ring)
            ring.append(a + t * d)
    slots = set()
    for (m1, m2), xy in zip(ends, found.points):
        i, j = position[m1], position[m2]
        ring[i] = ring[j] = xy  # exactly the same point on both branches
        if i != j:
            slots.add((min(i, j), max(i, j)))
    # A position may be in one crossing only: a second one at the same place adds nothing.
    used: set[int] = set()
    unique = []
    for i, j in sorted(slots):
        if i not in used and j not in used:
            used.update((i, j))
            unique.append((i, j))
    return np.array(ring), unique


def _seifert_loops(ring: np.ndarray, slots: list[tuple[int, int]]) -> list[np.ndarray]:
    """Follow the ring, switching branches at every crossing, until every position is used."""
    n = ring.shape[0]
    succ = np.roll(np.arange(n), -1)
    for a, b in slots:
        succ[a], succ[b] = succ[b], succ[a]
    seen = np.zeros(n, dtype=bool)
    loops = []
    for start in range(n):
        if seen[start]:
            continue
        cycle, k = [], start
        while not seen[k]:
            seen[k] = True
            cycle.append(k)
            k = int(succ[k])
        pts = ring[cycle]
        keep = np.concatenate([[True], np.any(np.diff(pts, axis=0) != 0.0, axis=1)])
        pts = pts[keep]
        while pts.shape[0] > 1 and np.array_equal(pts[0], pts[-1]):
            pts = pts[:-1]
        if pts.shape[0] >= 3:
            loops.append(pts)
    return loops


def _boundary_loops(loops: list[np.ndarray], fill_rule: str) -> list[np.ndarray]:
    from shapemorph.geometry.nesting import points_in_polygon, signed_areas

    if not loops:
        return []
    areas = signed_areas(loops)
    keep_area = np.abs(areas) > 1e-24  # the loops are of unit size
    loops = [c for c, k in zip(loops, keep_area) if k]
    direction = np.where(areas[keep_area] > 0, 1, -1)
    # Edge midpoints never lie on another loop: the loops meet only at old crossing points.
    probes = [0.5 * (c + np.roll(c, -1, axis=0)) for c in loops]
    probes = [q[np.linspace(0, len(q) - 1, min(len(q), 7)).astype(int)] for q in probes]
    out = []
    for k, c in enumerate(loops):
        votes = np.zeros(len(probes[k]))
        for j, other in enumerate(loops):
            if j != k:
                votes += direction[j] * points_in_polygon(probes[k], other)
        around = int(np.rint(np.median(votes)))
        inside = around + int(direction[k])
        if fill_rule == "nonzero":
            filled_in, filled_out = inside != 0, around != 0
        else:
            filled_in, filled_out = inside % 2 == 1, around % 2 == 1
        if filled_in != filled_out:
            out.append(c)
    return out
