"""IPAN99 high-curvature points on polylines (ALGORITHM §1).

Pass 1 (:func:`ipan_sharpness`) inscribes triangles ``(p-, p, p+)`` at every
original vertex, with the arms walked along the continuous curve; pass 2
(:func:`suppress_non_maxima`) keeps the candidates that have no sharper
candidate nearby.

How pass 1 avoids walking.  An arm's samples are the regular grid ``k h``
(``h = (d_max - d_min) / 6``) and the original vertices, in arc-length order
from ``p``.  The distance to ``p`` never exceeds the arc length, so nothing
before arc ``d_min`` counts and no vertex within arc ``d_max`` can stop the
walk.  The distance is convex along each edge, so the first sample beyond
``d_max`` lies on the edge that ends at the first *vertex* beyond ``d_max``,
and on that edge the grid samples inside the disc are those before the
crossing.  An arm's admissible set is therefore "vertices before the first
vertex beyond ``d_max`` and grid steps before it, all with distance in
``[d_min, d_max]``": padded 2-D arrays, no sequential walk.

The smallest opening angle over all pairs of samples of the two arms is the
smallest angular gap between the two sets of directions, found in one of
three ways:

- Most arms turn one way by less than 90 degrees up to the stop.  Along such
  an arm distance and direction from ``p`` both grow monotonically, so its
  directions span the interval between its first and last admissible
  samples, found in O(1); when the two intervals are disjoint the closest
  pair is a pair of their ends.
- Otherwise all samples are ranked by direction about a cut opposite the
  bisector of the two arms; if the two arms' ranges do not interleave, the
  closest pair is again a pair of facing ends.
- The rest (hair-pins, arms curling past the cut) sort the directions of all
  their samples: the closest pair of two sets is adjacent in circular order.

When the compiled kernels are built (:mod:`shapemorph.native`), both passes
run in ``src/kernels/ipan.c``: it finds the same samples with the same
floating-point tests and takes the same three routes, so the results agree
to rounding (bit for bit on most inputs).  The numpy code below is the
fallback and the reference the kernel is tested against.

References
----------
.. [1] D. Chetverikov and Zs. Szabo, "A simple and efficient algorithm for
   detection of high curvature points in planar curves", Proc. 23rd Workshop
   of the Austrian Pattern Recognition Group, 1999, pp. 175-184.
"""

from __future__ import annotations

import ctypes
from dataclasses import dataclass

import numpy as np

from shapemorph import native

__all__ = ["ipan_sharpness", "suppress_non_maxima"]

# Elements per padded work array; bounds memory on densely sampled inputs.
_BUDGET = 1 << 15
# Samples per block of the unpadded (ragged) sample arrays.
_SAMPLES = 1 << 13
# Sharpness values are compared after rounding to this many radians.
_TIE_RAD = 1e-9
# Turning angles below this count as straight when testing an arm for convexity.
_STRAIGHT_RAD = 1e-12
_TWO_PI = 2.0 * np.pi
# Vertex arrays are padded by this many entries for sliding windows.
_PAD = 256
# Vertices a search steps through one at a time before using windows.
_FIRST_STEPS = 8
# Arc-length jumps a search makes over vertices provably inside its disc.
_SKIPS = 4
# Fewer vertices take the numpy path, which handles them (and warns) its own way.
_NATIVE_MIN_VERTICES = 2


@dataclass(frozen=True)
class _Walk:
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


def _make_walk(points: np.ndarray, closed: bool) -> _Walk:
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
    return _Walk(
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


def _chunks(width: np.ndarray, rows: np.ndarray):
    """Split ``rows`` into groups of similar ``width`` whose padded size fits the budget.

    Yields ``(rows, w)`` with ``w`` the largest width in the group.
    """
    if rows.size == 0:
        return
    w = np.maximum(width[rows], 1)
    w_max = int(w.max())
    if rows.size * w_max <= _BUDGET:
        yield rows, w_max
        return
    order = np.argsort(w, kind="stable")
    rows, w = rows[order], w[order]
    octave = np.floor(np.log2(w)).astype(np.int64)
    cuts = np.flatnonzero(np.diff(octave)) + 1
    for grp_rows, grp_w in zip(np.split(rows, cuts), np.split(w, cuts)):
        step = max(1, _BUDGET // int(grp_w[-1]))
        for a in range(0, grp_rows.size, step):
            yield grp_rows[a : a + step], int(grp_w[min(a + step, grp_w.size) - 1])


def _point_at(walk: _Walk, arc: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Points at arc positions ``arc`` (any shape) of the unrolled walk."""
    seg = np.searchsorted(walk.s, arc, side="right") - 1
    seg = np.minimum(np.maximum(seg, 0), walk.s.size - 2)
    frac = (arc - walk.s[seg]) / (walk.s[seg + 1] - walk.s[seg])
    x = walk.x[seg] + frac * (walk.x[seg + 1] - walk.x[seg])
    y = walk.y[seg] + frac * (walk.y[seg + 1] - walk.y[seg])
    return x, y


def _windows(walk: _Walk, start: np.ndarray, width: int):
    """Coordinates of vertices ``start .. start + width - 1`` per row, as (n, width) arrays.

    Indices past the end read the last vertex; callers mask them.
    """
    if width <= _PAD:
        view = np.lib.stride_tricks.sliding_window_view
        return view(walk.xp, width)[start], view(walk.yp, width)[start]
    m = np.minimum(start[:, None] + np.arange(width), walk.s.size - 1)
    return walk.x[m], walk.y[m]


def _skip_inside(walk: _Walk, p: np.ndarray, start: np.ndarray, end: np.ndarray, radius: float):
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


def _first_hit(
    walk: _Walk, rows: np.ndarray, start: np.ndarray, radius: float, strict: bool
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
        step = max(1, _BUDGET // width)
        for a in range(0, pending.size, step):
            sub = pending[a : a + step]
            wx, wy = _windows(walk, start[sub], width)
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


def _crossing(walk: _Walk, p: np.ndarray, b: np.ndarray, radius: float) -> np.ndarray:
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


@dataclass(frozen=True)
class _Arms:
    """Where every row's admissible samples are.

    ``vstar`` is the first vertex outside the d_max disc (or ``end``).
    Vertex samples: indices ``st .. st + n_vert - 1`` with distance >= d_min.
    Grid samples: steps ``k0 .. k1`` with distance in ``[d_min, d_max]``.
    For ``simple`` rows (monotone arms) ``nonempty`` and the extreme
    directions ``lo`` (clockwise-most) and ``hi`` (relative to p) are known.
    """

    st: np.ndarray
    vstar: np.ndarray
    n_vert: np.ndarray
    k0: int
    k1: np.ndarray
    simple: np.ndarray
    nonempty: np.ndarray
    lo: np.ndarray
    hi: np.ndarray


def _arms(walk: _Walk, d_min: float, d_max: float, h: float) -> _Arms:
    rows = np.arange(walk.pos.size)
    pos, end = walk.pos, walk.end
    s0 = walk.s[pos]
    st = np.searchsorted(walk.s, s0 + d_min, side="left") - 1
    st = np.minimum(np.maximum(st, pos + 1), end)
    e0 = np.searchsorted(walk.s, s0 + d_max, side="right") - 1
    vstar = _first_hit(walk, rows, np.minimum(np.maximum(e0, st), end), d_max, strict=True)
    has = vstar < end
    n_vert = vstar - st
    k0 = max(1, int(np.floor(d_min / h * (1.0 - 1e-12)))) if h > 0 else 1
    if h > 0:
        # Last step within the cap, exactly as ``k * h <= cap`` evaluates.
        k_cap = np.floor(walk.cap / h).astype(np.int64)
        k_cap += (k_cap + 1) * h <= walk.cap
        k_cap -= k_cap * h > walk.cap
        # Past the d_max crossing, grid samples on that edge fail the distance
        # test; none may lie at or beyond the vertex that ends it.
        k1 = k_cap
        i = np.flatnonzero(has)
        o_star = walk.s[vstar[i]] - s0[i]
        k_o = np.floor(o_star / h).astype(np.int64)
        k_o -= k_o * h >= o_star
        t_c = np.zeros(rows.size)
        t_c[i] = _crossing(walk, pos[i], vstar[i], d_max)
        k1[i] = np.minimum(np.minimum(np.floor(t_c[i] / h).astype(np.int64) + 1, k_o), k_cap[i])
        k1 = np.maximum(k1, k0 - 1)
    else:
        k1 = np.full(rows.size, k0 - 1, dtype=np.int64)
        t_c = np.zeros(rows.size)

    # Arms that turn one way by at most 90 degrees up to the stop.
    a, b = pos + 1, np.maximum(vstar, pos + 1)
    one_way = ((walk.n_left[b] - walk.n_left[a]) == 0) | (
        (walk.n_right[b] - walk.n_right[a]) == 0
    )
    turn = np.abs(walk.turn_sum[b] - walk.turn_sum[a])
    simple = has & one_way & (turn <= 0.5 * np.pi - 1e-9)
    nonempty = np.zeros(rows.size, dtype=bool)
    lo = np.zeros((rows.size, 2))
    hi = np.zeros((rows.size, 2))
    r = np.flatnonzero(simple)
    if r.size:
        k1[r] = _monotone_ends(walk, r, st, vstar, t_c, k0, d_min, d_max, h, nonempty, lo, hi)
    return _Arms(st, vstar, n_vert, k0, k1, simple, nonempty, lo, hi)


def _grid_run_end(walk, p, k, h, radius, outward):
    """Settle grid steps ``k`` whose closed-form value fell on an integer.

    ``outward``: the first of ``k - 1, k, k + 1`` at distance >= ``radius``;
    otherwise the last of them at distance <= ``radius``.  Keeps ``k`` if none
    qualifies.
    """
    ks = k[:, None] + (np.arange(-1, 2) if outward else np.arange(1, -2, -1))
    gx, gy = _point_at(walk, walk.s[p, None] + ks * h)
    dx, dy = gx - walk.x[p, None], gy - walk.y[p, None]
    d2 = dx * dx + dy * dy
    ok = ((d2 >= radius * radius) if outward else (d2 <= radius * radius)) & (ks >= 0)
    return np.where(ok.any(1), ks[np.arange(k.size), np.argmax(ok, 1)], k)


def _monotone_ends(walk, rows, st, vstar, t_c, k0, d_min, d_max, h, nonempty, lo, hi):
    """First and last admissible samples of monotone arms; returns their last grid step.

    Distance grows strictly along these arms, so the admissible samples run
    from the d_min crossing to the stop, and the direction turns one way.
    """
    p = walk.pos[rows]
    px, py = walk.x[p], walk.y[p]
    vs = vstar[rows]
    j1 = np.minimum(_first_hit(walk, rows, st[rows], d_min, strict=False), vs)
    has_vert = j1 < vs
    if h > 0:
        o_star = walk.s[vs] - walk.s[p]
        # Grid run: from the first step past the d_min crossing to the last
        # before the d_max crossing (and before the vertex beyond it).
        qa = _crossing(walk, p, np.maximum(j1, p + 1), d_min) / h
        qb = t_c[rows] / h
        ka = np.maximum(np.ceil(qa).astype(np.int64), k0)
        kb = np.floor(qb).astype(np.int64)
        k_o = np.floor(o_star / h).astype(np.int64)
        k_o -= k_o * h >= o_star
        # Where a crossing falls on a grid step, rounding decides: test the samples.
        near = np.flatnonzero(np.abs(qa - np.round(qa)) < 1e-9)
        if near.size:
            ka[near] = _grid_run_end(walk, p[near], ka[near], h, d_min, outward=True)
            ka[near] = np.maximum(ka[near], k0)
        near = np.flatnonzero(np.abs(qb - np.round(qb)) < 1e-9)
        if near.size:
            kb[near] = _grid_run_end(walk, p[near], kb[near], h, d_max, outward=False)
        kb = np.minimum(kb, k_o)
        has_grid = ka <= kb
    else:
        ka = kb = np.zeros(rows.size, dtype=np.int64)
        has_grid = np.zeros(rows.size, dtype=bool)
    ga = walk.s[p] + np.where(has_grid, ka, 0) * h
    gb = walk.s[p] + np.where(has_grid, kb, 0) * h
    gax, gay = _point_at(walk, ga)
    gbx, gby = _point_at(walk, gb)
    va, vb = j1, np.maximum(vs - 1, 0)
    v_first = has_vert & (~has_grid | (walk.s[va] <= ga))
    v_last = has_vert & (~has_grid | (walk.s[vb] >= gb))
    fx = np.where(v_first, walk.x[va], gax) - px
    fy = np.where(v_first, walk.y[va], gay) - py
    lx = np.where(v_last, walk.x[vb], gbx) - px
    ly = np.where(v_last, walk.y[vb], gby) - py
    ccw = fx * ly - fy * lx >= 0
    nonempty[rows] = has_vert | has_grid
    lo[rows, 0], lo[rows, 1] = np.where(ccw, fx, lx), np.where(ccw, fy, ly)
    hi[rows, 0], hi[rows, 1] = np.where(ccw, lx, fx), np.where(ccw, ly, fy)
    return np.where(has_grid, kb, k0 - 1)


def _arm_samples(walk: _Walk, arms: _Arms, rows, d_min, d_max, h):
    """Padded admissible samples of ``rows`` relative to p: ``vx, vy, mask`` (n, w).

    The vertex samples come first, then the grid samples.
    """
    p = walk.pos[rows]
    px, py = walk.x[p, None], walk.y[p, None]
    nv = arms.n_vert[rows]
    wv = max(1, int(nv.max()))
    wx, wy = _windows(walk, arms.st[rows], wv)
    vx, vy = wx - px, wy - py
    mask = (np.arange(wv) < nv[:, None]) & (vx * vx + vy * vy >= d_min * d_min)
    wg = int((arms.k1[rows] - arms.k0 + 1).max())
    if h > 0 and wg > 0:
        k = arms.k0 + np.arange(wg)
        gx, gy = _point_at(walk, walk.s[p, None] + k * h)
        gx, gy = gx - px, gy - py
        dg2 = gx * gx + gy * gy
        gmask = (k <= arms.k1[rows, None]) & (dg2 >= d_min * d_min) & (dg2 <= d_max * d_max)
        vx, vy, mask = np.hstack([vx, gx]), np.hstack([vy, gy]), np.hstack([mask, gmask])
    return vx, vy, mask


def _cos_angle(ax, ay, bx, by):
    """Cosine of the angle at p of triangle (p + a, p, p + b), by the law of cosines."""
    a2 = ax * ax + ay * ay
    b2 = bx * bx + by * by
    c2 = (ax - bx) ** 2 + (ay - by) ** 2
    cos = (a2 + b2 - c2) / (2.0 * np.sqrt(a2 * b2))
    return np.minimum(np.maximum(cos, -1.0), 1.0)


def _pair_samples(walk, arms, f_rows, b_rows, d_min, d_max, h):
    """Samples of the forward and backward arms of the same vertices, side by side.

    Returns ``vx, vy, mask, side`` of shape (n, A + B); ``side`` is True for
    the backward arm.
    """
    k = f_rows.size
    vx, vy, mask = _arm_samples(walk, arms, np.concatenate([f_rows, b_rows]), d_min, d_max, h)
    side = np.zeros((k, 2 * vx.shape[1]), dtype=bool)
    side[:, vx.shape[1] :] = True
    return (
        np.hstack([vx[:k], vx[k:]]),
        np.hstack([vy[:k], vy[k:]]),
        np.hstack([mask[:k], mask[k:]]),
        side,
    )


def _exact_alpha(walk, arms, f_rows, b_rows, d_min, d_max, h) -> np.ndarray:
    """Smallest opening angle over all sample pairs (NaN if an arm is empty).

    The closest pair of two sets of directions is adjacent in their merged
    circular order, so sorting the directions finds it.
    """
    out = np.full(f_rows.size, np.nan)
    size = arms.n_vert + np.maximum(arms.k1 - arms.k0 + 1, 0)
    width = 2 * np.maximum(size[f_rows], size[b_rows])
    for sub, _ in _chunks(width, np.arange(f_rows.size)):
        vx, vy, valid, side = _pair_samples(walk, arms, f_rows[sub], b_rows[sub], d_min, d_max, h)
        nonempty = (valid & ~side).any(axis=1) & (valid & side).any(axis=1)
        theta = np.where(valid, np.arctan2(vy, vx), 4.0 * np.pi)  # invalid sort last
        order = np.argsort(theta, axis=1)
        theta = np.take_along_axis(theta, order, axis=1)
        side = np.take_along_axis(side, order, axis=1)
        count = valid.sum(axis=1)
        r = np.arange(sub.size)
        last = np.maximum(count - 1, 0)
        w = theta.shape[1]
        gap = np.empty((sub.size, w))
        inner = (side[:, 1:] != side[:, :-1]) & (np.arange(1, w) < count[:, None])
        gap[:, :-1] = np.where(inner, theta[:, 1:] - theta[:, :-1], np.inf)
        wrap = side[r, last] != side[:, 0]
        gap[:, -1] = np.where(wrap, theta[:, 0] + _TWO_PI - theta[r, last], np.inf)
        j = np.argmin(gap, axis=1)
        found = np.flatnonzero(nonempty & np.isfinite(gap[r, j]))
        j = j[found]
        iu = order[found, np.where(j < w - 1, j, last[found])]
        iw = order[found, np.where(j < w - 1, j + 1, 0)]
        c = _cos_angle(vx[found, iu], vy[found, iu], vx[found, iw], vy[found, iw])
        out[sub[found]] = np.arccos(c)
    return out


def _ref_dir(walk: _Walk, rows: np.ndarray, d_min: float):
    """Unit direction from each row's vertex to the point at arc ``d_min`` along its arm."""
    p = walk.pos[rows]
    x, y = _point_at(walk, walk.s[p] + np.minimum(d_min, walk.cap[rows]))
    x, y = x - walk.x[p], y - walk.y[p]
    norm = np.hypot(x, y)
    norm[norm == 0] = 1.0
    return x / norm, y / norm


def _ranges(first: np.ndarray, count: np.ndarray) -> np.ndarray:
    """Concatenation of ``arange(first[i], first[i] + count[i])``."""
    total = int(count.sum())
    return np.arange(total) - np.repeat(np.cumsum(count) - count - first, count)


def _row_blocks(count: np.ndarray, budget: int):
    """Consecutive slices of rows whose ``count`` sums to at most ``budget`` (or one row)."""
    ends = np.cumsum(count)
    a = 0
    while a < count.size:
        b = max(a + 1, int(np.searchsorted(ends, ends[a] - count[a] + budget, side="right")))
        yield slice(a, b)
        a = b


def _part_extremes(vx, vy, d2, ok, count, rx, ry):
    """Extreme samples of ragged rows (``count`` samples each, ``ok`` admissible, ``d2 = |v|^2``).

    Directions are ranked by ``tan(psi / 2) = (r x v) / (|v| + r . v)`` with
    ``psi`` the angle from ``r``, monotone on ``(-pi, pi)``.  Returns the
    minimum and maximum rank per row (``inf`` and ``-inf`` without an
    admissible sample), the samples holding them (the first of a tie),
    and whether an admissible sample sits on the cut.
    """
    n_rows = count.size
    rxs, rys = np.repeat(rx, count), np.repeat(ry, count)
    d = np.sqrt(d2)
    den = d + rxs * vx + rys * vy
    tan = (rxs * vy - rys * vx) / np.where(den > 0, den, 1.0)
    on_cut = np.zeros(n_rows, dtype=bool)
    on_cut[np.repeat(np.arange(n_rows), count)[ok & (den <= 1e-9 * d)]] = True
    t_lo, t_hi = np.full(n_rows, np.inf), np.full(n_rows, -np.inf)
    j_lo, j_hi = np.zeros(n_rows, dtype=np.int64), np.zeros(n_rows, dtype=np.int64)
    has = np.flatnonzero(count)
    if has.size:
        starts = (np.cumsum(count) - count)[has]
        lo_v = np.where(ok, tan, np.inf)
        hi_v = np.where(ok, tan, -np.inf)
        t_lo[has] = np.minimum.reduceat(lo_v, starts)
        t_hi[has] = np.maximum.reduceat(hi_v, starts)
        j_lo[has] = _first_equal(lo_v, t_lo[has], count[has], starts)
        j_hi[has] = _first_equal(hi_v, t_hi[has], count[has], starts)
    return t_lo, t_hi, j_lo, j_hi, on_cut


def _first_equal(values, best, count, starts):
    """Index of the first of each row's ``values`` equal to its ``best`` (rows contiguous)."""
    hit = np.flatnonzero(values == np.repeat(best, count))
    return hit[np.searchsorted(hit, starts)]


def _ragged_extremes(walk: _Walk, arms: _Arms, rows, rx, ry, d_min, d_max, h):
    """Clockwise- and counter-clockwise-most admissible samples of ``rows`` about the cut opposite ``r``.

    The samples are those of :func:`_arm_samples`, unpadded: vertex samples,
    then grid samples, so ties go to the vertex as in a row of that array.
    Returns ``t_lo, t_hi, lo, hi, on_cut, nonempty`` (``lo``, ``hi`` the
    samples relative to p as (n, 2) arrays).
    """
    n_rows = rows.size
    p = walk.pos[rows]
    px, py = walk.x[p], walk.y[p]
    nv = arms.n_vert[rows]
    iv = _ranges(arms.st[rows], nv)
    vx, vy = walk.x[iv] - np.repeat(px, nv), walk.y[iv] - np.repeat(py, nv)
    d2 = vx * vx + vy * vy
    ok = d2 >= d_min * d_min
    ng = np.maximum(arms.k1[rows] - arms.k0 + 1, 0) if h > 0 else np.zeros(n_rows, dtype=np.int64)
    if ng.any():
        # Grid samples as rows of their own, after the vertex rows.
        k = arms.k0 + _ranges(np.zeros(n_rows, dtype=np.int64), ng)
        gx, gy = _point_at(walk, np.repeat(walk.s[p], ng) + k * h)
        gx, gy = gx - np.repeat(px, ng), gy - np.repeat(py, ng)
        g2 = gx * gx + gy * gy
        vx, vy = np.concatenate([vx, gx]), np.concatenate([vy, gy])
        ok = np.concatenate([ok, (g2 >= d_min * d_min) & (g2 <= d_max * d_max)])
        d2 = np.concatenate([d2, g2])
        count, rx, ry = np.concatenate([nv, ng]), np.tile(rx, 2), np.tile(ry, 2)
    else:
        count = nv
    t_lo, t_hi, j_lo, j_hi, on_cut = _part_extremes(vx, vy, d2, ok, count, rx, ry)
    if vx.size:
        lo, hi = np.column_stack([vx[j_lo], vy[j_lo]]), np.column_stack([vx[j_hi], vy[j_hi]])
    else:
        lo, hi = np.zeros((count.size, 2)), np.zeros((count.size, 2))
    if count.size > n_rows:
        # Vertex samples precede grid samples: the grid wins strict improvements only.
        g = np.arange(n_rows, 2 * n_rows)
        a = np.flatnonzero(t_lo[g] < t_lo[:n_rows])
        t_lo[a], lo[a] = t_lo[g[a]], lo[g[a]]
        a = np.flatnonzero(t_hi[g] > t_hi[:n_rows])
        t_hi[a], hi[a] = t_hi[g[a]], hi[g[a]]
        on_cut = on_cut[:n_rows] | on_cut[n_rows:]
        t_lo, t_hi, lo, hi = t_lo[:n_rows], t_hi[:n_rows], lo[:n_rows], hi[:n_rows]
    # Ranks are finite, so a row has an admissible sample iff its minimum is finite.
    return t_lo, t_hi, lo, hi, on_cut, t_lo < np.inf


def _hull_alpha(walk, arms, f_rows, b_rows, d_min, d_max, h):
    """Smallest opening angle where the two arms' directions do not interleave.

    Seen from a cut opposite the bisector of the arms' reference directions,
    each arm's directions occupy an interval; if the intervals are disjoint,
    the closest pair is one of the two pairs of facing ends.  Returns the
    angles (NaN if an arm is empty) and a mask of the rows this cannot decide.
    """
    k = f_rows.size
    rows = np.concatenate([f_rows, b_rows])
    ux, uy = _ref_dir(walk, rows, d_min)
    fx, fy, bx, by = ux[:k], uy[:k], ux[k:], uy[k:]
    rx, ry = fx + bx, fy + by
    norm = np.hypot(rx, ry)
    flat = norm < 1e-6
    rx, ry = np.where(flat, -fy, rx), np.where(flat, fx, ry)
    norm = np.where(flat, 1.0, norm)
    rx, ry = np.tile(rx / norm, 2), np.tile(ry / norm, 2)
    t_lo, t_hi = np.empty(2 * k), np.empty(2 * k)
    lo, hi = np.empty((2 * k, 2)), np.empty((2 * k, 2))
    on_cut, nonempty = np.empty(2 * k, dtype=bool), np.empty(2 * k, dtype=bool)
    size = arms.n_vert[rows] + np.maximum(arms.k1[rows] - arms.k0 + 1, 0)
    for sl in _row_blocks(size, _SAMPLES):
        ext = _ragged_extremes(walk, arms, rows[sl], rx[sl], ry[sl], d_min, d_max, h)
        t_lo[sl], t_hi[sl], lo[sl], hi[sl], on_cut[sl], nonempty[sl] = ext
    out = np.full(k, np.nan)
    both = nonempty[:k] & nonempty[k:]
    ok = both & ~on_cut[:k] & ~on_cut[k:] & ((t_lo[k:] > t_hi[:k]) | (t_hi[k:] < t_lo[:k]))
    q = np.flatnonzero(ok)
    # Facing ends: forward max with backward min, forward min with backward max.
    c = np.maximum(
        _cos_angle(hi[q, 0], hi[q, 1], lo[k + q, 0], lo[k + q, 1]),
        _cos_angle(lo[q, 0], lo[q, 1], hi[k + q, 0], hi[k + q, 1]),
    )
    out[q] = np.arccos(c)
    return out, both & ~ok


def _in_arc(x, lo, width):
    """Whether direction ``x`` lies on the counter-clockwise arc from ``lo`` of ``width``."""
    return np.mod(x - lo, _TWO_PI) <= width + 1e-12


def ipan_sharpness(
    points: np.ndarray, closed: bool, d_min: float, d_max: float, alpha_max_rad: float
) -> np.ndarray:
    """IPAN99 pass 1: sharpness of the sharpest admissible triangle at each vertex.

    Triangles ``(p-, p, p+)`` are inscribed at every original vertex ``p``.
    Each arm is walked along the continuous curve, sampled every
    ``h = (d_max - d_min) / 6`` of arc length and at every vertex, up to half
    the perimeter (closed) or the curve's end (open).  The walk stops at the
    first sample farther than ``d_max`` from ``p``; samples nearer than
    ``d_min`` are skipped.  The opening angle ``alpha(p)`` is the smallest
    angle ``arccos((a^2 + b^2 - c^2) / 2ab)`` over all pairs of samples of
    the two arms, and ``p`` is a candidate iff ``alpha(p) <= alpha_max``.

    Parameters
    ----------
    points : (N, 2) ndarray
        Vertices without consecutive duplicates (as from :func:`as_contour`).
    closed : bool
    d_min, d_max : float
        Arm length window, ``0 < d_min <= d_max``, in the units of ``points``.
        If they are equal there are no regular samples, only vertices.
    alpha_max_rad : float
        Largest admissible opening angle, radians.

    Returns
    -------
    (N,) ndarray
        ``pi - alpha(p)``; NaN where ``p`` is not a candidate (always at the
        endpoints of an open curve).

    Raises
    ------
    ValueError
        If the window is not ``0 < d_min <= d_max``.

    References
    ----------
    .. [1] D. Chetverikov and Zs. Szabo, "A simple and efficient algorithm for
       detection of high curvature points in planar curves", 1999.
    """
    pts = np.ascontiguousarray(points, dtype=np.float64)
    if not 0.0 < d_min <= d_max:
        raise ValueError(f"need 0 < d_min <= d_max, got d_min={d_min}, d_max={d_max}")
    lib = _kernels()
    if lib is not None and _native_ok(pts, closed, d_min, d_max):
        got = _native_sharpness(lib, pts, closed, d_min, d_max, alpha_max_rad)
        if got is not None:
            return got[0]
    return _sharpness(_make_walk(pts, closed), d_min, d_max, alpha_max_rad)[0]


def _sharpness(walk: _Walk, d_min: float, d_max: float, alpha_max_rad: float):
    """Pass 1 on a walk; also returns each row's first vertex outside the d_max disc."""
    n = walk.n
    h = (d_max - d_min) / 6.0
    arms = _arms(walk, d_min, d_max, h)
    f = np.arange(n)
    b = 2 * n - 1 - f  # backward arm of vertex i: reversed vertex n - 1 - i

    simple = arms.simple[f] & arms.simple[b]
    both = arms.nonempty[f] & arms.nonempty[b]
    a1 = np.arctan2(arms.lo[f, 1], arms.lo[f, 0])
    a2 = np.arctan2(arms.hi[f, 1], arms.hi[f, 0])
    b1 = np.arctan2(arms.lo[b, 1], arms.lo[b, 0])
    b2 = np.arctan2(arms.hi[b, 1], arms.hi[b, 0])
    wa = np.mod(a2 - a1, _TWO_PI)
    wb = np.mod(b2 - b1, _TWO_PI)
    wa = np.where(wa > np.pi, 0.0, wa)  # both ends in one direction, up to rounding
    wb = np.where(wb > np.pi, 0.0, wb)
    overlap = _in_arc(b1, a1, wa) | _in_arc(b2, a1, wa) | _in_arc(a1, b1, wb)
    quick = np.flatnonzero(simple & both & ~overlap)
    hull = np.flatnonzero(~simple)
    exact = simple & both & overlap

    alpha = np.full(n, np.nan)
    cos_best = np.full(quick.size, -1.0)
    for u in (arms.lo[f[quick]], arms.hi[f[quick]]):
        for w in (arms.lo[b[quick]], arms.hi[b[quick]]):
            cos_best = np.maximum(cos_best, _cos_angle(u[:, 0], u[:, 1], w[:, 0], w[:, 1]))
    alpha[quick] = np.arccos(cos_best)
    if hull.size:
        alpha[hull], undecided = _hull_alpha(walk, arms, f[hull], b[hull], d_min, d_max, h)
        exact[hull[undecided]] = True
    exact = np.flatnonzero(exact)
    if exact.size:
        alpha[exact] = _exact_alpha(walk, arms, f[exact], b[exact], d_min, d_max, h)

    sharp = np.pi - alpha
    sharp[~(alpha <= alpha_max_rad)] = np.nan
    return sharp, arms.vstar


def _range_max(values: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """``max(values[lo[k] : hi[k] + 1])`` for every k (sparse table; ``lo <= hi``)."""
    table = [values]
    span = int((hi - lo).max()) + 1
    size = 1
    while 2 * size <= span:
        prev = table[-1]
        nxt = prev.copy()
        nxt[: prev.size - size] = np.maximum(prev[: prev.size - size], prev[size:])
        table.append(nxt)
        size *= 2
    level = np.floor(np.log2(hi - lo + 1)).astype(np.int64)
    out = np.empty(lo.size, dtype=values.dtype)
    for k in np.unique(level):
        sel = level == k
        t = table[k]
        out[sel] = np.maximum(t[lo[sel]], t[hi[sel] - (1 << int(k)) + 1])
    return out


def suppress_non_maxima(
    points: np.ndarray, closed: bool, sharpness: np.ndarray, d_max: float
) -> np.ndarray:
    """IPAN99 pass 2: keep the candidates with no sharper candidate nearby.

    The neighbours of a vertex are the vertices met walking along the curve
    in each direction while their distance to it is at most ``d_max`` (up to
    half the perimeter, or the curve's end).  A candidate is dropped if any
    neighbouring candidate is sharper, even one that is itself dropped.
    Sharpness is compared as ``(round(sigma, 1e-9 rad), -index)``, so exactly
    one vertex of a plateau survives.

    Parameters
    ----------
    points : (N, 2) ndarray
    closed : bool
    sharpness : (N,) ndarray
        From :func:`ipan_sharpness`; NaN marks non-candidates.
    d_max : float

    Returns
    -------
    (K,) ndarray of int64
        Sorted indices of the surviving candidates.

    References
    ----------
    .. [1] D. Chetverikov and Zs. Szabo, "A simple and efficient algorithm for
       detection of high curvature points in planar curves", 1999.
    """
    pts = np.ascontiguousarray(points, dtype=np.float64)
    sigma = np.asarray(sharpness, dtype=np.float64)
    return _suppress(_make_walk(pts, closed), sigma, d_max)


def _suppress(walk: _Walk, sigma: np.ndarray, d_max: float, vstar=None) -> np.ndarray:
    """Pass 2 on a walk; ``vstar`` from pass 1 (same ``d_max``) saves the walks."""
    n = walk.n
    cand = np.flatnonzero(~np.isnan(sigma))
    if cand.size == 0:
        return cand.astype(np.int64)
    order = np.lexsort((-cand, np.round(sigma[cand] / _TIE_RAD)))
    rank = np.full(n, -1, dtype=np.int64)
    rank[cand[order]] = np.arange(cand.size)

    rows = np.concatenate([cand, 2 * n - 1 - cand])
    pos = walk.pos[rows]
    if vstar is None:
        # Vertices within arc d_max are inside the disc; only the last may be borderline.
        e0 = np.searchsorted(walk.s, walk.s[pos] + d_max, side="right") - 1
        start = np.minimum(np.maximum(e0, pos + 1), walk.end[rows])
        run = _first_hit(walk, rows, start, d_max, strict=True) - (pos + 1)
    else:
        run = vstar[rows] - (pos + 1)
    fwd, bwd = run[: cand.size], run[cand.size :]
    if walk.closed:
        best = _range_max(np.tile(rank, 3), n + cand - bwd, n + cand + fwd)
    else:
        best = _range_max(rank, cand - bwd, cand + fwd)
    return np.sort(cand[best <= rank[cand]]).astype(np.int64)


def _ipan_features(
    points: np.ndarray, closed: bool, d_min: float, d_max: float, alpha_max_rad: float
) -> np.ndarray:
    """Both IPAN99 passes on one shared walk (what :func:`detect_features` runs)."""
    pts = np.ascontiguousarray(points, dtype=np.float64)
    if not 0.0 < d_min <= d_max:
        raise ValueError(f"need 0 < d_min <= d_max, got d_min={d_min}, d_max={d_max}")
    lib = _kernels()
    if lib is not None and _native_ok(pts, closed, d_min, d_max):
        got = _native_sharpness(lib, pts, closed, d_min, d_max, alpha_max_rad)
        if got is not None:
            n = pts.shape[0]
            kept = np.empty(n, dtype=np.int64)
            count = np.zeros(1, dtype=np.int64)
            if lib.sm_ipan_suppress(n, int(bool(closed)), got[0], got[1], kept, count) == 0:
                return kept[: int(count[0])].copy()
    walk = _make_walk(pts, closed)
    sharp, vstar = _sharpness(walk, d_min, d_max, alpha_max_rad)
    return _suppress(walk, sharp, d_max, vstar)


def _kernels() -> ctypes.CDLL | None:
    """The compiled kernels with the IPAN prototypes set, or None to use numpy.

    None also for a library built before ``ipan.c`` existed.
    """
    lib = native.library()
    if lib is None:
        return None
    try:
        cos_fn, suppress_fn = lib.sm_ipan_cos, lib.sm_ipan_suppress
    except AttributeError:
        return None
    if suppress_fn.argtypes is None:
        # argtypes last: another thread seeing them set finds restype set too.
        cos_fn.restype = suppress_fn.restype = ctypes.c_int64
        cos_fn.argtypes = [
            native.F64, ctypes.c_int64, ctypes.c_int64, ctypes.c_double, ctypes.c_double,
            native.F64, native.I64,
        ]
        suppress_fn.argtypes = [
            ctypes.c_int64, ctypes.c_int64, native.F64, native.I64, native.I64, native.I64,
        ]
    return lib


def _native_shape(pts: np.ndarray) -> bool:
    """Whether the kernel reads ``pts`` as the numpy path does: (N, 2), N large enough."""
    return pts.ndim == 2 and pts.shape[1] == 2 and pts.shape[0] >= _NATIVE_MIN_VERTICES


# Regular arm samples per curve length beyond which the kernel is not asked: its sample
# buffers are sized from the step count (a window with d_max a hair above d_min has
# astronomically many), and the numpy path then fails cleanly with MemoryError.
_NATIVE_MAX_STEPS = 1 << 24


def _native_ok(pts: np.ndarray, closed: bool, d_min: float, d_max: float) -> bool:
    """Whether the kernel may run: (N, 2) finite points and a window of bounded step count."""
    if not _native_shape(pts) or not np.isfinite(pts).all():
        return False
    h = (d_max - d_min) / 6.0
    if h <= 0.0:
        return True
    e = np.diff(pts, axis=0)
    length = float(np.hypot(e[:, 0], e[:, 1]).sum()) + (float(np.hypot(*(pts[0] - pts[-1]))) if closed else 0.0)
    return length / h <= _NATIVE_MAX_STEPS


def _native_sharpness(lib, pts, closed, d_min, d_max, alpha_max_rad):
    """Pass 1 in C: ``(sharpness, runs)``, or None if the kernel ran out of memory.

    ``runs[i]`` and ``runs[n + i]`` count the vertices after and before
    vertex ``i`` up to the first one beyond ``d_max`` (pass 2's neighbours).
    The kernel returns cosines; taking numpy's arccos here rounds the angle
    as the numpy path does.
    """
    n = pts.shape[0]
    cos = np.empty(n)
    runs = np.empty(2 * n, dtype=np.int64)
    if lib.sm_ipan_cos(pts, n, int(bool(closed)), float(d_min), float(d_max), cos, runs) != 0:
        return None
    alpha = np.arccos(cos)
    sharp = np.pi - alpha
    sharp[~(alpha <= alpha_max_rad)] = np.nan
    return sharp, runs
