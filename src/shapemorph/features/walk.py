"""The unrolled walk along a curve that IPAN99's arms follow, and the disc searches on it.

An arm's samples are found by arc length and by distance from its vertex:
:func:`first_hit` finds the first vertex outside a disc without a sequential
walk (jumps over vertices provably inside, then sliding windows), and
:func:`crossing` where an edge leaves it.  See :mod:`shapemorph.features.ipan`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["BUDGET", "Walk", "chunks", "crossing", "first_hit", "make_walk", "point_at", "windows"]

# Elements per padded work array; bounds memory on densely sampled inputs.
BUDGET = 1 << 15
# Turning angles below this count as straight when testing an arm for convexity.
_STRAIGHT_RAD = 1e-12
# Vertex arrays are padded by this many entries for sliding windows.
_PAD = 256
# Vertices a search steps through one at a time before using windows.
_FIRST_STEPS = 8
# Arc-length jumps a search makes over vertices provably inside its disc.
_SKIPS = 4


@dataclass(frozen=True)
class Walk:
    """Both directions of travel along a curve, unrolled so that arms never wrap.

    The vertex arrays hold two blocks, the curve and its reversal, each
    followed by a second lap if closed.  Row ``r < n`` is the forward arm of
    vertex ``r``, row ``n + r`` the forward arm of vertex ``r`` of the
    reversal, i.e. the backward arm of original vertex ``n - 1 - r``.  Row
    ``r`` starts at vertex index ``pos[r]`` and may use the vertices up to
    ``end[r] - 1`` (arc offset at most ``cap[r]``).  ``turn_sum``, ``n_left``
    and ``n_right`` are prefix sums of the turning angle and of the numbers
    of left and right turns.
    """

    x: np.ndarray
    y: np.ndarray
    xp: np.ndarray
    yp: np.ndarray
    s: np.ndarray
    n: int
    closed: bool
    pos: np.ndarray
    cap: np.ndarray
    end: np.ndarray
    turn_sum: np.ndarray
    n_left: np.ndarray
    n_right: np.ndarray


def make_walk(points: np.ndarray, closed: bool) -> Walk:
    """The :class:`Walk` of an (N, 2) polyline, both directions unrolled."""
    n = points.shape[0]
    blocks = np.stack([points, points[::-1]])
    ext = np.concatenate([blocks, blocks, blocks[:, :1]], axis=1) if closed else blocks
    size = ext.shape[1]
    e = np.diff(ext, axis=1)
    s = np.zeros((2, size))
    np.cumsum(np.hypot(e[..., 0], e[..., 1]), axis=1, out=s[:, 1:])
    # One perimeter for both directions keeps their caps identical.
    length = float(s[0, n]) if closed else float(s[0, -1])
    block_end = s[:, -1].copy()
    s[1] += block_end[0] + length  # a gap no arm can bridge
    tau = np.zeros((2, size))
    tau[:, 1:-1] = np.arctan2(
        e[:, :-1, 0] * e[:, 1:, 1] - e[:, :-1, 1] * e[:, 1:, 0],
        e[:, :-1, 0] * e[:, 1:, 0] + e[:, :-1, 1] * e[:, 1:, 1],
    )
    s, tau = s.ravel(), tau.ravel()
    pos = (np.arange(2)[:, None] * size + np.arange(n)).ravel()
    if closed:
        cap = np.full(2 * n, 0.5 * length)
        end = np.minimum(np.searchsorted(s, s[pos] + cap, side="right"), pos + n)
    else:
        cap = np.repeat(block_end, n) - (s[pos] - np.repeat([0.0, s[size]], n))
        end = np.repeat([n, size + n], n)
    zero = np.zeros(1)
    x, y = ext[..., 0].ravel(), ext[..., 1].ravel()
    return Walk(
        x=x,
        y=y,
        xp=np.concatenate([x, np.full(_PAD, x[-1])]),
        yp=np.concatenate([y, np.full(_PAD, y[-1])]),
        s=s,
        n=n,
        closed=bool(closed),
        pos=pos,
        cap=cap,
        end=end,
        turn_sum=np.concatenate([zero, np.cumsum(tau)]),
        n_left=np.concatenate([zero, np.cumsum(tau > _STRAIGHT_RAD)]),
        n_right=np.concatenate([zero, np.cumsum(tau < -_STRAIGHT_RAD)]),
    )


def chunks(width: np.ndarray, rows: np.ndarray):
    """Split ``rows`` into groups of similar ``width`` whose padded size fits the budget.

    Yields ``(rows, w)`` with ``w`` the largest width in the group.
    """
    if rows.size == 0:
        return
    w = np.maximum(width[rows], 1)
    w_max = int(w.max())
    if rows.size * w_max <= BUDGET:
        yield rows, w_max
        return
    order = np.argsort(w, kind="stable")
    rows, w = rows[order], w[order]
    octave = np.floor(np.log2(w)).astype(np.int64)
    cuts = np.flatnonzero(np.diff(octave)) + 1
    for grp_rows, grp_w in zip(np.split(rows, cuts), np.split(w, cuts)):
        step = max(1, BUDGET // int(grp_w[-1]))
        for a in range(0, grp_rows.size, step):
            yield grp_rows[a : a + step], int(grp_w[min(a + step, grp_w.size) - 1])


def point_at(walk: Walk, arc: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Points at arc positions ``arc`` (any shape) of the unrolled walk."""
    seg = np.searchsorted(walk.s, arc, side="right") - 1
    seg = np.minimum(np.maximum(seg, 0), walk.s.size - 2)
    frac = (arc - walk.s[seg]) / (walk.s[seg + 1] - walk.s[seg])
    x = walk.x[seg] + frac * (walk.x[seg + 1] - walk.x[seg])
    y = walk.y[seg] + frac * (walk.y[seg + 1] - walk.y[seg])
    return x, y


def windows(walk: Walk, start: np.ndarray, width: int):
    """Coordinates of vertices ``start .. start + width - 1`` per row, as (n, width) arrays.

    Indices past the end read the last vertex; callers mask them.
    """
    if width <= _PAD:
        view = np.lib.stride_tricks.sliding_window_view
        return view(walk.xp, width)[start], view(walk.yp, width)[start]
    m = np.minimum(start[:, None] + np.arange(width), walk.s.size - 1)
    return walk.x[m], walk.y[m]


def _skip_inside(walk: Walk, p: np.ndarray, start: np.ndarray, end: np.ndarray, radius: float):
    """Advance ``start`` past vertices that are provably inside the ``radius`` disc about ``p``.

    Distance to ``p`` changes no faster than arc length, so from a vertex at
    distance ``d`` the vertices less than ``radius - d`` further along are
    inside.  The margin keeps the proof clear of rounding: the skipped
    vertices are nearer than ``radius (1 - 1e-9)``.
    """
    margin = 1e-9 * radius
    act = np.flatnonzero(start < end)
    for _ in range(_SKIPS):
        if act.size == 0:
            break
        m = start[act]
        d = np.hypot(walk.x[m] - walk.x[p[act]], walk.y[m] - walk.y[p[act]])
        reach = walk.s[m] + (radius - margin - d)
        # Last vertex within reach (m itself only if it is inside by the margin).
        nxt = np.searchsorted(walk.s, reach, side="right")
        moved = nxt > m
        act = act[moved]
        start[act] = np.minimum(nxt[moved], end[act])
        act = act[start[act] < end[act]]
    return start


def first_hit(
    walk: Walk, rows: np.ndarray, start: np.ndarray, radius: float, strict: bool
) -> np.ndarray:
    """First vertex index ``m >= start`` before ``end`` outside the disc about row's vertex.

    Outside means distance greater than ``radius`` (``strict``) or at least
    ``radius``.  Returns ``end`` where there is none.
    """
    r2 = radius * radius
    out = walk.end[rows].copy()
    p = walk.pos[rows]
    start = _skip_inside(walk, p, np.array(start), out, radius)
    # Most searches end within a few vertices: step column by column over the
    # rows still searching, then switch to 2-D windows for the long ones.
    act = np.flatnonzero(start < out)
    for _ in range(_FIRST_STEPS):
        if act.size == 0:
            return out
        m = start[act]
        dx = walk.x[m] - walk.x[p[act]]
        dy = walk.y[m] - walk.y[p[act]]
        d2 = dx * dx + dy * dy
        hit = (d2 > r2) if strict else (d2 >= r2)
        out[act[hit]] = m[hit]
        start[act] += 1
        act = act[~hit]
        act = act[start[act] < out[act]]
    width = 4 * _FIRST_STEPS
    pending = act
    while pending.size:
        again = []
        step = max(1, BUDGET // width)
        for a in range(0, pending.size, step):
            sub = pending[a : a + step]
            wx, wy = windows(walk, start[sub], width)
            dx = wx - walk.x[p[sub], None]
            dy = wy - walk.y[p[sub], None]
            d2 = dx * dx + dy * dy
            hit = (d2 > r2) if strict else (d2 >= r2)
            hit &= np.arange(width) < (out[sub] - start[sub])[:, None]
            has = hit.any(axis=1)
            out[sub[has]] = start[sub[has]] + np.argmax(hit[has], axis=1)
            again.append(sub[~has & (start[sub] + width < out[sub])])
        pending = np.concatenate(again)
        # Continue past the window just searched, with a wider one.
        start[pending] += width
        width = min(4 * width, _PAD)
    return out


def crossing(walk: Walk, p: np.ndarray, b: np.ndarray, radius: float) -> np.ndarray:
    """Arc offset from vertex ``p`` where edge ``(b - 1, b)`` leaves the ``radius`` disc.

    The edge must start inside the disc and end outside it; the distance is
    convex along the edge, so the crossing is unique.
    """
    a = b - 1
    ax, ay = walk.x[a] - walk.x[p], walk.y[a] - walk.y[p]
    ex, ey = walk.x[b] - walk.x[a], walk.y[b] - walk.y[a]
    qa = ex * ex + ey * ey
    qb = ax * ex + ay * ey
    qc = ax * ax + ay * ay - radius * radius
    u = (-qb + np.sqrt(np.maximum(qb * qb - qa * qc, 0.0))) / qa
    return (walk.s[a] - walk.s[p]) + np.minimum(np.maximum(u, 0.0), 1.0) * np.sqrt(qa)
