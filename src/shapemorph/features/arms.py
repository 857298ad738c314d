"""Where each IPAN99 arm's admissible samples are (pass 1's first step).

An arm's samples are the vertices before the first vertex beyond ``d_max``
and the regular grid steps before the crossing of ``d_max``, all at distance
in ``[d_min, d_max]`` (see :mod:`shapemorph.features.ipan`).  For arms that
turn one way by less than 90 degrees the extreme directions are found here
in O(1).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from shapemorph.features.walk import Walk, crossing, first_hit, point_at, windows

__all__ = ["Arms", "arm_samples", "find_arms", "ref_dir"]


@dataclass(frozen=True)
class Arms:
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


def find_arms(walk: Walk, d_min: float, d_max: float, h: float) -> Arms:
    """Where the admissible samples of every row's arm are; ``h`` is the grid step."""
    rows = np.arange(walk.pos.size)
    pos, end = walk.pos, walk.end
    s0 = walk.s[pos]
    st = np.searchsorted(walk.s, s0 + d_min, side="left") - 1
    st = np.minimum(np.maximum(st, pos + 1), end)
    e0 = np.searchsorted(walk.s, s0 + d_max, side="right") - 1
    vstar = first_hit(walk, rows, np.minimum(np.maximum(e0, st), end), d_max, strict=True)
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
        t_c[i] = crossing(walk, pos[i], vstar[i], d_max)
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
    return Arms(st, vstar, n_vert, k0, k1, simple, nonempty, lo, hi)


def _grid_run_end(walk, p, k, h, radius, outward):
    """Settle grid steps ``k`` whose closed-form value fell on an integer.

    ``outward``: the first of ``k - 1, k, k + 1`` at distance >= ``radius``;
    otherwise the last of them at distance <= ``radius``.  Keeps ``k`` if none
    qualifies.
    """
    ks = k[:, None] + (np.arange(-1, 2) if outward else np.arange(1, -2, -1))
    gx, gy = point_at(walk, walk.s[p, None] + ks * h)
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
    j1 = np.minimum(first_hit(walk, rows, st[rows], d_min, strict=False), vs)
    has_vert = j1 < vs
    if h > 0:
        o_star = walk.s[vs] - walk.s[p]
        # Grid run: from the first step past the d_min crossing to the last
        # before the d_max crossing (and before the vertex beyond it).
        qa = crossing(walk, p, np.maximum(j1, p + 1), d_min) / h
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
    gax, gay = point_at(walk, ga)
    gbx, gby = point_at(walk, gb)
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


def arm_samples(walk: Walk, arms: Arms, rows, d_min, d_max, h):
    """Padded admissible samples of ``rows`` relative to p: ``vx, vy, mask`` (n, w).

    The vertex samples come first, then the grid samples.
    """
    p = walk.pos[rows]
    px, py = walk.x[p, None], walk.y[p, None]
    nv = arms.n_vert[rows]
    wv = max(1, int(nv.max()))
    wx, wy = windows(walk, arms.st[rows], wv)
    vx, vy = wx - px, wy - py
    mask = (np.arange(wv) < nv[:, None]) & (vx * vx + vy * vy >= d_min * d_min)
    wg = int((arms.k1[rows] - arms.k0 + 1).max())
    if h > 0 and wg > 0:
        k = arms.k0 + np.arange(wg)
        gx, gy = point_at(walk, walk.s[p, None] + k * h)
        gx, gy = gx - px, gy - py
        dg2 = gx * gx + gy * gy
        gmask = (k <= arms.k1[rows, None]) & (dg2 >= d_min * d_min) & (dg2 <= d_max * d_max)
        vx, vy, mask = np.hstack([vx, gx]), np.hstack([vy, gy]), np.hstack([mask, gmask])
    return vx, vy, mask


def ref_dir(walk: Walk, rows: np.ndarray, d_min: float):
    """Unit direction from each row's vertex to the point at arc ``d_min`` along its arm."""
    p = walk.pos[rows]
    x, y = point_at(walk, walk.s[p] + np.minimum(d_min, walk.cap[rows]))
    x, y = x - walk.x[p], y - walk.y[p]
    norm = np.hypot(x, y)
    norm[norm == 0] = 1.0
    return x / norm, y / norm
