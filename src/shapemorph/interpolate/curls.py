"""Small loops cut out of in-between outlines.

Straight vertex paths flatten a detailed stretch of outline (a coast, a
river border) into a plain one by shrinking its wiggles, and on the way a
wiggle can curl over into a loop a fraction of a pixel to a few pixels
across.  Such a curl is no part of either end; where a frame's outline
crosses itself so that the stretch between the two crossing edges is at
most :data:`CURL_SHARE` of the outline's length, the loop is cut at the
crossing.  Folds of whole parts (a limb across the body) are far longer and
are left to the untangling blend (:mod:`shapemorph.interpolate.untangle`).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from shapemorph.geometry.arclength import cumulative_length
from shapemorph.geometry.intersect import CrossingCheckTooCostly, _orientation, find_crossings

__all__ = ["CURL_SHARE", "cut_curls", "cut_frame_curls"]

CURL_SHARE = 0.01  # longest loop, as a share of the outline's length, that is cut whole
_FADE = 2.0  # loops up to this many times as long are cut less the longer they are
_ROUNDS = 16  # cuts can uncover a loop that an outer one hid, and overlapping loops wait their turn


def cut_curls(points: np.ndarray, closed: bool = True, share: float = CURL_SHARE) -> np.ndarray | None:
    """One polyline with its small loops cut at their crossings, or None where it has none.

    Where edge ``i`` crosses edge ``j`` at ``X`` and the loop between them
    (from ``X`` along edge ``i``, through vertices ``i + 1 .. j``, back to
    ``X`` along edge ``j``; or round the other way on a closed outline) is at
    most ``share`` of the polyline's length, the loop's vertices move towards
    a short chord across the crossing, from edge ``i`` to edge ``j``, only as
    far as parts the two edges (to 1/1024 of the way).
    The chord is no longer than the loop is wide, so a loop growing from a
    point is cut by a chord as small as itself, and one whose crossing slides
    off the end of an edge moves back as it opens; a loop that a far tip
    closes by poking through an edge is cut whole at once, and where the
    crossing moves onto the next edge the chord changes (jumps of at most
    the loop's width).  A cut that would make a moved edge cross the outline
    in a longer loop is not made.  Loops longer than ``share`` move less the longer they are,
    and not at all from twice ``share``, so a loop that grows past the
    limit is not dropped back in whole.  Best effort: up to 16 rounds, each
    judged on the two crossing edges; a crossing that remains is left.
    Every vertex is kept, so vertex k still matches vertex k of every frame.

    Parameters
    ----------
    points : (N, 2) ndarray
    closed : bool, optional
    share : float, optional

    Returns
    -------
    (N, 2) ndarray or None
        A new array, or None where nothing was cut.
    """
    p = np.asarray(points, dtype=np.float64)
    if p.shape[0] < 4:
        return None
    # The crossing search takes no repeated consecutive vertices: work on the distinct ones; a
    # repeated vertex follows the distinct one before it (on a closed outline, a run at the end
    # that repeats the first vertex follows the first).
    repeat = np.concatenate([[False], np.all(p[1:] == p[:-1], axis=1)])
    owner = np.cumsum(~repeat) - 1
    if closed:
        tail = p.shape[0]
        while tail > 1 and np.array_equal(p[tail - 1], p[0]):
            tail -= 1
        repeat[tail:], owner[tail:] = True, 0
    keep = np.flatnonzero(~repeat)
    if keep.size < 4:
        return None
    # At unit size, by a power of two (exact): the turn signs of coordinates near 1e-300 or
    # 1e300 would underflow or overflow, and a morph and its scaled copy would cut differently.
    largest = float(np.abs(p).max())
    if not (largest > 0.0 and np.isfinite(largest)):
        return None
    exponent = int(np.frexp(largest)[1])
    g0 = np.ldexp(p[keep], -exponent)
    g, changed, frozen = g0, False, np.zeros(keep.size, dtype=bool)
    try:
        for _ in range(_ROUNDS):
            cut = _cut_once(g, closed, share, frozen)
            if cut is None:
                break
            g, changed = cut, True
        if not changed or _new_long_crossing(g0, g, closed, share):
            return None
    except CrossingCheckTooCostly:  # too tangled to search: left as it is
        return None
    return np.ldexp(g, exponent)[owner]


def _new_long_crossing(before: np.ndarray, after: np.ndarray, closed: bool, share: float) -> bool:
    """Whether the cuts made an edge they moved cross the outline in a loop too long to be a curl
    (a thin spit of the outline passing close by a cut, say): then the polyline is left uncut."""
    found = find_crossings(after, closed)
    if not len(found):
        return False
    n = after.shape[0]
    moved = np.any(after != before, axis=1)
    edge_moved = moved | np.roll(moved, -1) if closed else moved | np.append(moved[1:], False)
    s = cumulative_length(after, closed)
    i, j = found.first, found.second
    inner = (s[j] - s[i + 1]) / s[-1]
    longest = np.minimum(inner, 1.0 - inner) if closed else inner
    return bool(np.any((edge_moved[i] | edge_moved[j % n]) & (longest > _FADE * share)))


def _cut_once(g: np.ndarray, closed: bool, share: float, frozen: np.ndarray) -> np.ndarray | None:
    """One round of cuts on distinct consecutive vertices; None where no small loop crosses.

    A loop that overlaps one cut in this round is left to the next, and so is
    one that was too long until the loops inside it were cut.  ``frozen``
    marks the vertices of loops moved part of the way because of their
    length (they would look shorter in the next round): they are not moved
    again (updated in place)."""
    n = g.shape[0]
    s = cumulative_length(g, closed)
    total = s[-1]
    if not total > 0.0 or not np.isfinite(total):
        return None
    reach_out = _FADE * share
    found = find_crossings(g, closed, within=reach_out * total * (1.0 + 1e-9))
    loops = []
    for i, j, x in zip(found.first, found.second, found.points):
        # The loop: from x along edge i, the stretch between the edges, back along edge j to x.
        inner = (np.hypot(*(g[i + 1] - x)) + s[j] - s[i + 1] + np.hypot(*(g[j] - x))) / total
        if inner <= reach_out:
            loops.append((inner, int(i), int(j), x, False))
        elif closed:  # round the other way: vertices j + 1 .. n - 1, 0 .. i
            outer = (np.hypot(*(g[(j + 1) % n] - x)) + total - (s[j + 1] - s[i]) + np.hypot(*(g[i] - x))) / total
            if outer <= reach_out:
                loops.append((outer, int(j), int(i), x, True))
    if not loops:
        return None
    out, taken, changed = g.copy(), np.zeros(n, dtype=bool), False
    for size, i, j, x, wraps in sorted(loops, key=lambda lp: -lp[0]):  # an outer loop holds the inner ones
        width = float(np.ptp(np.vstack([g[np.arange(i + 1, j + 1 + (n if wraps else 0)) % n], x]), axis=0).max())
        # A crossing on a vertex of a crossing edge: the loop takes that vertex in, and the
        # chord starts on the edge before it (a chord of no length could not be laid out).
        if float(np.hypot(*(g[i % n] - x))) <= _AT_VERTEX * width and (closed or i > 0):
            i -= 1
        if float(np.hypot(*(g[(j + 1) % n] - x))) <= _AT_VERTEX * width and (closed or j + 2 < n):
            j += 1
        rows = np.arange(i + 1, j + 1 + (n if wraps else 0)) % n
        if rows.size >= n - 1:
            continue
        before, after = g[i % n], g[(j + 1) % n]
        if taken[rows].any() or taken[i % n] or taken[(j + 1) % n] or frozen[rows].any():
            continue
        to_before, to_after = before - x, after - x
        la, lb = float(np.hypot(*to_before)), float(np.hypot(*to_after))
        reach = 0.5 * min(la, lb, width)
        if not reach > 0.0:
            continue
        a, b = x + to_before * (reach / la), x + to_after * (reach / lb)
        w = np.linspace(0.0, 1.0, rows.size) if rows.size > 1 else np.array([0.5])
        chord = a + w[:, None] * (b - a)
        # Only as far towards the chord as parts the two crossing edges: a loop that a tip
        # poking through an edge makes, or that opens up again, moves as little as it crosses.
        loop = g[rows]
        alpha = _least_parting(before, loop[0], chord[0], loop[-1], chord[-1], after)
        if size > share:  # fading out towards twice the share
            alpha *= (reach_out - size) / (reach_out - share)
            frozen[rows] = True
        moved = loop + alpha * (chord - loop)
        if not alpha > 0.0 or np.any(np.all(np.diff(np.vstack([before, moved, after]), axis=0) == 0.0, axis=1)):
            continue  # nothing to move, or too small to lay out distinctly in floating point
        out[rows] = moved
        taken[rows] = True
        changed = True
    return out if changed else None


_COARSE = np.linspace(0.0, 1.0, 33)[1:]  # shares of the way to the chord tried first ...
_FINE = np.linspace(0.0, 1.0, 33)[1:]  # ... then within the step where the edges part
_AT_VERTEX = 1e-9  # a crossing this close to a vertex (over the loop's width) is on it


def _least_parting(before, first, first_to, last, last_to, after) -> float:
    """The least share of the way to the chord that parts edge ``before -> first`` from edge
    ``last -> after``, to 1/1024 (the whole way always does).  Points at unit size."""

    def meet(a):
        a = a[:, None]
        p, q = first + a * (first_to - first), last + a * (last_to - last)
        return ((_orientation(before, p, q) * _orientation(before, p, after) <= 0)
                & (_orientation(q, after, before) * _orientation(q, after, p) <= 0))

    coarse = meet(_COARSE)
    if coarse.all():
        return 1.0
    k = int(np.argmin(coarse))
    low = _COARSE[k - 1] if k > 0 else 0.0
    fine = low + (_COARSE[k] - low) * _FINE
    return float(fine[int(np.argmin(meet(fine)))])


def cut_frame_curls(
    frames: np.ndarray, splits: Sequence[int], closed: Sequence[bool], contours: Sequence[int] | None = None
) -> np.ndarray:
    """Frames ``(T, M, 2)`` with the small loops of their contours cut (in place; returned).

    ``contours`` limits the search to those contour indices (default: all).
    """
    which = range(len(closed)) if contours is None else contours
    for frame in frames.reshape(-1, frames.shape[-2], 2):
        for k in which:
            rows = slice(splits[k], splits[k + 1])
            cut = cut_curls(frame[rows], bool(closed[k]))
            if cut is not None:
                frame[rows] = cut
    return frames
