"""The smallest opening angle between the samples of a vertex's two IPAN99 arms.

Two routes besides the O(1) one of monotone arms (see
:mod:`shapemorph.features.ipan`): :func:`hull_alpha` ranks every sample by
direction about a cut opposite the arms' bisector and decides where the two
ranges do not interleave; :func:`exact_alpha` sorts the directions of all
samples, the closest pair of two sets being adjacent in circular order.
"""

from __future__ import annotations

import numpy as np

from shapemorph.features.arms import Arms, arm_samples, ref_dir
from shapemorph.features.walk import Walk, chunks, point_at

__all__ = ["TWO_PI", "cos_angle", "exact_alpha", "hull_alpha", "in_arc"]

# Samples per block of the unpadded (ragged) sample arrays.
_SAMPLES = 1 << 13
TWO_PI = 2.0 * np.pi


def cos_angle(ax, ay, bx, by):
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
    vx, vy, mask = arm_samples(walk, arms, np.concatenate([f_rows, b_rows]), d_min, d_max, h)
    side = np.zeros((k, 2 * vx.shape[1]), dtype=bool)
    side[:, vx.shape[1] :] = True
    return (
        np.hstack([vx[:k], vx[k:]]),
        np.hstack([vy[:k], vy[k:]]),
        np.hstack([mask[:k], mask[k:]]),
        side,
    )


def exact_alpha(walk, arms, f_rows, b_rows, d_min, d_max, h) -> np.ndarray:
    """Smallest opening angle over all sample pairs (NaN if an arm is empty).

    The closest pair of two sets of directions is adjacent in their merged
    circular order, so sorting the directions finds it.
    """
    out = np.full(f_rows.size, np.nan)
    size = arms.n_vert + np.maximum(arms.k1 - arms.k0 + 1, 0)
    width = 2 * np.maximum(size[f_rows], size[b_rows])
    for sub, _ in chunks(width, np.arange(f_rows.size)):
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
        gap[:, -1] = np.where(wrap, theta[:, 0] + TWO_PI - theta[r, last], np.inf)
        j = np.argmin(gap, axis=1)
        found = np.flatnonzero(nonempty & np.isfinite(gap[r, j]))
        j = j[found]
        iu = order[found, np.where(j < w - 1, j, last[found])]
        iw = order[found, np.where(j < w - 1, j + 1, 0)]
        c = cos_angle(vx[found, iu], vy[found, iu], vx[found, iw], vy[found, iw])
        out[sub[found]] = np.arccos(c)
    return out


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


def _ragged_extremes(walk: Walk, arms: Arms, rows, rx, ry, d_min, d_max, h):
    """Clockwise- and counter-clockwise-most admissible samples of ``rows`` about the cut opposite ``r``.

    The samples are those of :func:`arm_samples`, unpadded: vertex samples,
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
        gx, gy = point_at(walk, np.repeat(walk.s[p], ng) + k * h)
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


def hull_alpha(walk, arms, f_rows, b_rows, d_min, d_max, h):
    """Smallest opening angle where the two arms' directions do not interleave.

    Seen from a cut opposite the bisector of the arms' reference directions,
    each arm's directions occupy an interval; if the intervals are disjoint,
    the closest pair is one of the two pairs of facing ends.  Returns the
    angles (NaN if an arm is empty) and a mask of the rows this cannot decide.
    """
    k = f_rows.size
    rows = np.concatenate([f_rows, b_rows])
    ux, uy = ref_dir(walk, rows, d_min)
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
        cos_angle(hi[q, 0], hi[q, 1], lo[k + q, 0], lo[k + q, 1]),
        cos_angle(lo[q, 0], lo[q, 1], hi[k + q, 0], hi[k + q, 1]),
    )
    out[q] = np.arccos(c)
    return out, both & ~ok


def in_arc(x, lo, width):
    """Whether direction ``x`` lies on the counter-clockwise arc from ``lo`` of ``width``."""
    return np.mod(x - lo, TWO_PI) <= width + 1e-12
