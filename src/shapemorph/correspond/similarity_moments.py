"""The similarity table's moments in numpy: every feature pair of two contours at once.

Only the cross moment ``S_zw`` couples a pair; integrated by parts twice it
is a double sum over the kinks of both features of ``(tau - t)_+^3``,
evaluated for all pairs by one sweep over all kinks in parameter order (see
:func:`cross_moments`).  This is the numpy twin of the compiled kernel
``src/kernels/similarity.c``, and the reference it is tested against.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from shapemorph.errors import InvalidShapeError

__all__ = ["Features", "checked", "cross_moments", "features", "residual_energy"]

# Kinks per block of the merged parameter order in the table (see cross_moments).
_BLOCK_SIZE = 32
# Blocks per sweep step (keeps the temporaries small).
_CHUNK_BLOCKS = 64
# Complex multiply-adds per matrix product.  OpenBLAS runs zgemm on one thread
# up to 2**16 of them; its threads cost 3-4x the whole table on a busy machine.
_MAX_PRODUCT_MADDS = 1 << 16


class Features(NamedTuple):
    """The features of one contour, concatenated ("ragged") knot by knot.

    Knot ``k`` belongs to feature ``fid[k]``; feature ``f`` owns knots
    ``first[f] .. first[f] + n_seg[f]``.  Coordinates are centred on each
    feature's own mean and parameterised by its own chord parameter ``t``,
    so magnitudes stay at the feature's size.
    """

    z: np.ndarray  # (K,) complex knots (contour coordinates, centred on the contour)
    zc: np.ndarray  # (K,) knots minus their feature's mean
    t: np.ndarray  # (K,) chord parameter of each knot in its feature
    fid: np.ndarray  # (K,) feature of each knot
    kink: np.ndarray  # (K,) jump of dz/dt at each knot (slope after minus slope before)
    first: np.ndarray  # (F,) index of each feature's first knot
    n_seg: np.ndarray  # (F,) number of segments (>= 1)
    zc0: np.ndarray  # (F,) first knot minus the feature mean
    zc1: np.ndarray  # (F,) last knot minus the feature mean
    slope0: np.ndarray  # (F,) dz/dt on the first segment
    mean: np.ndarray  # (F,) mean of the centred feature (~0, kept for exactness)
    s_zz: np.ndarray  # (F,) second central moment
    length: np.ndarray  # (F,) chord length


def checked(points: np.ndarray, bounds: np.ndarray, closed: bool, name: str) -> tuple[np.ndarray, np.ndarray]:
    """``points`` as (N, 2) float64 and ``bounds`` as (F, 2) int64, validated."""
    pts = np.asarray(points, dtype=np.float64)
    b = np.asarray(bounds)
    if pts.ndim != 2 or pts.shape[1] != 2 or pts.shape[0] < 2:
        raise InvalidShapeError(f"{name}: expected an (N, 2) array of points, got shape {pts.shape}")
    if b.ndim != 2 or b.shape[1] != 2 or not np.issubdtype(b.dtype, np.integer):
        raise InvalidShapeError(f"bounds of {name}: expected an (F, 2) integer array, got {b.shape} {b.dtype}")
    n = pts.shape[0]
    if b.size and (b.min() < 0 or b.max() >= n):
        raise InvalidShapeError(f"bounds of {name}: vertex indices must lie in [0, {n})")
    b = b.astype(np.int64, copy=False)
    if not closed and np.any(b[:, 1] < b[:, 0]):
        raise InvalidShapeError(f"bounds of {name}: on an open contour a feature needs end >= start")
    return pts, b


def features(points: np.ndarray, bounds: np.ndarray, closed: bool, name: str) -> Features:
    """The features ``bounds`` of one contour, validated and concatenated knot by knot."""
    pts, b = checked(points, bounds, closed, name)
    n = pts.shape[0]
    start = b[:, 0].astype(np.intp)
    end = b[:, 1].astype(np.intp)
    z = pts[:, 0] + 1j * pts[:, 1]
    z = z - z.mean()
    if closed:
        end = np.where(end <= start, end + n, end)
        z = np.concatenate([z, z, z[:1]])
    n_f = start.size
    if n_f == 0:
        e, ec, ei = np.zeros(0), np.zeros(0, dtype=np.complex128), np.zeros(0, dtype=np.intp)
        return Features(ec, ec, e, ei, ec, ei, ei, ec, ec, ec, ec, e, e)
    n_seg = np.maximum(end - start, 1)  # a point becomes a constant on [0, 1]
    first = np.concatenate([[0], np.cumsum(n_seg + 1)[:-1]]).astype(np.intp)
    last = first + n_seg
    fid = np.repeat(np.arange(n_f), n_seg + 1)
    local = np.arange(fid.size) - first[fid]
    zk = z[np.minimum(start[fid] + local, end[fid])]

    # Segments: every knot but the last of its feature.
    seg = np.ones(fid.size, dtype=bool)
    seg[last] = False
    i0 = np.flatnonzero(seg)
    z0, z1 = zk[i0], zk[i0 + 1]
    edge = np.abs(z1 - z0)
    cum = np.zeros(fid.size)
    cum[i0 + 1] = edge
    cum = np.cumsum(cum)
    cum -= cum[first][fid]
    length = cum[last]
    flat = length <= 0.0
    t = cum / np.where(flat, 1.0, length)[fid]
    t[flat[fid] & (local > 0)] = 1.0
    d = t[i0 + 1] - t[i0]
    seg_first = first - np.arange(n_f)  # index of each feature's first segment in i0
    mean = np.add.reduceat(d * (z0 + z1), seg_first) / 2.0
    zc = zk - mean[fid]
    z0, z1 = zc[i0], zc[i0 + 1]
    res_mean = np.add.reduceat(d * (z0 + z1), seg_first) / 2.0
    sq = z0.real**2 + z0.imag**2 + (z0.conj() * z1).real + z1.real**2 + z1.imag**2
    s_zz = np.add.reduceat(d * sq, seg_first) / 3.0
    s_zz -= np.abs(res_mean) ** 2
    pos = d > 0.0
    slope = np.where(pos, (z1 - z0) / np.where(pos, d, 1.0), 0.0)
    kink = np.zeros(fid.size, dtype=np.complex128)
    kink[i0] += slope
    kink[i0 + 1] -= slope
    return Features(zk, zc, t, fid, kink, first, n_seg, zc[first], zc[last], slope[seg_first], res_mean, s_zz, length)


def _kinks(feats: Features) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Knots after the first with a nonzero slope jump: (feature, t, jump)."""
    keep = feats.kink != 0.0
    keep[feats.first] = False
    return feats.fid[keep], feats.t[keep], feats.kink[keep]


def _bincount_complex(index: np.ndarray, weights: np.ndarray, size: int) -> np.ndarray:
    """np.bincount with complex weights."""
    index, weights = index.ravel(), weights.ravel()
    out = np.empty(size, dtype=np.complex128)
    out.real = np.bincount(index, weights.real, size)
    out.imag = np.bincount(index, weights.imag, size)
    return out


def _powers(x: np.ndarray) -> np.ndarray:
    """(len(x), 4) array of x**0 .. x**3 (products, not the slow general pow)."""
    out = np.empty((x.size, 4))
    out[:, 0] = 1.0
    out[:, 1] = x
    np.multiply(x, x, out=out[:, 2])
    np.multiply(out[:, 2], x, out=out[:, 3])
    return out


def _matmul_small(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a @ b`` summed over slices of the inner dimension of at most _MAX_PRODUCT_MADDS each."""
    k = a.shape[1]
    step = max(1, _MAX_PRODUCT_MADDS // max(1, a.shape[0] * b.shape[1]))
    out = a[:, :step] @ b[:step]
    for lo in range(step, k, step):
        out += a[:, lo : lo + step] @ b[lo : lo + step]
    return out


def cross_moments(fa: Features, fb: Features) -> np.ndarray:
    """S_zw between every feature of ``fa`` (z) and every feature of ``fb`` (w).

    Integrating by parts twice, with Z = int z, ZZ = int Z and w' piecewise
    constant,

        int_0^1 conj(z) w dt = conj(Z(1)) w(1) + sum_q conj(ZZ(tau_q)) kappa_q,

    over the kinks tau_q of w (its end included, where w' drops to 0), kappa
    the jumps of w'.  ZZ is a C2 cubic spline: on [0, 1]
    ZZ(t) = z_0 t^2 / 2 + z'_0 t^3 / 6 + sum_j (kappa_j / 6) (t - t_j)_+^3 over
    the kinks of z.  So the pair sum is a polynomial part, separable per pair,
    plus sum_j sum_q conj(kappa_j) kappa_q (tau_q - t_j)_+^3 / 6.  For that
    double sum all kinks of both contours are merged in parameter order and
    cut into blocks: pairs in different blocks are ordered, so their
    contribution factorises into one matrix product of block moments; pairs
    in the same block are summed directly.
    """
    n1, n2 = fa.first.size, fb.first.size
    fj, tj, kj = _kinks(fa)
    gq, tq, kq = _kinks(fb)
    out = np.zeros((n1, n2), dtype=np.complex128)

    # Boundary and polynomial terms (moments of the kinks of w).
    m2 = _bincount_complex(gq, kq * tq**2, n2)
    m3 = _bincount_complex(gq, kq * tq**3, n2)
    out += (fa.zc0.conj() / 2.0)[:, None] * m2[None, :] + (fa.slope0.conj() / 6.0)[:, None] * m3[None, :]
    out += fa.mean.conj()[:, None] * (fb.zc1 - fb.mean)[None, :]
    if fj.size == 0 or gq.size == 0:
        return out

    # Merged parameter order: item k < nj is z kink k, else w kink k - nj.
    nj = tj.size
    # Each feature's kinks are already in parameter order: a stable sort merges those runs.
    order = np.argsort(np.concatenate([tj, tq]), kind="stable")
    # Per item: parameter about 1/2, complex weight, feature, side.
    item_x = np.concatenate([0.5 - tj, tq - 0.5])[order]
    item_t = np.concatenate([tj, tq])[order]
    item_w = np.concatenate([kj.conj() / 6.0, kq])[order]
    item_f = np.concatenate([fj, gq])[order]
    item_g = order >= nj
    binom = np.array([1.0, 3.0, 3.0, 1.0])
    carry = np.zeros((4, n2), dtype=np.complex128)  # w moments of all later chunks
    n_items = order.size
    chunk = _BLOCK_SIZE * _CHUNK_BLOCKS
    for lo in range(((n_items - 1) // chunk) * chunk, -1, -chunk):
        sl = slice(lo, min(lo + chunk, n_items))
        x, t, w, f, g = item_x[sl], item_t[sl], item_w[sl], item_f[sl], item_g[sl]
        blk = np.arange(x.size) // _BLOCK_SIZE
        n_blk = int(blk[-1]) + 1
        jz, qw = np.flatnonzero(~g), np.flatnonzero(g)
        # w side: moments sum kappa (tau - 1/2)^i per (block, g), then the
        # suffix over strictly later blocks (and chunks).
        xq = _powers(x[qw])
        cell = ((blk[qw] * 4)[:, None] + np.arange(4)) * n2 + f[qw, None]
        agg_g = _bincount_complex(cell, w[qw, None] * xq, n_blk * 4 * n2)
        agg_g = agg_g.reshape(n_blk, 4, n2)
        suffix = np.empty_like(agg_g)
        suffix[-1] = carry
        np.cumsum(agg_g[:0:-1], axis=0, out=suffix[-2::-1])
        suffix[:-1] += carry
        carry = suffix[0] + agg_g[0]
        if jz.size == 0:
            continue
        # z side: binomial weights of (tau - t)^3 = sum_i C(3,i) (tau-1/2)^i (1/2-t)^(3-i).
        wz = (w[jz, None] * binom) * _powers(x[jz])[:, ::-1]
        agg_f = _bincount_complex(((f[jz] * n_blk + blk[jz]) * 4)[:, None] + np.arange(4), wz, n1 * n_blk * 4)
        out += _matmul_small(agg_f.reshape(n1, n_blk * 4), suffix.reshape(n_blk * 4, n2))
        # Same block, z kink before w kink: summed directly.
        g_before = np.cumsum(g) - g
        g_end = np.append(g_before[_BLOCK_SIZE::_BLOCK_SIZE], qw.size)
        first_q = g_before[jz]
        rep = g_end[blk[jz]] - first_q
        total = int(rep.sum())
        if total:
            jj = np.repeat(jz, rep)
            qq = qw[np.arange(total) - np.repeat(np.cumsum(rep) - rep - first_q, rep)]
            gap = t[qq] - t[jj]
            out += _bincount_complex(f[jj] * n2 + f[qq], w[jj] * w[qq] * (gap * gap * gap), n1 * n2).reshape(n1, n2)
    return out


def _ranges(first: np.ndarray, count: np.ndarray) -> np.ndarray:
    """Concatenation of arange(first[i], first[i] + count[i])."""
    total = int(count.sum())
    return np.arange(total) - np.repeat(np.cumsum(count) - count - first, count)


def residual_energy(fa: Features, fb: Features, pf: np.ndarray, pg: np.ndarray, a: np.ndarray) -> np.ndarray:
    """E_min of pairs (pf[p], pg[p]) as the integral of the fit residual.

    The residual a (z - mu_z) - (w - mu_w) is linear between the merged knots of
    both features, so the integral is exact, and it does not lose digits to
    cancellation as S_ww - |S_zw|^2 / S_zz does for near-exact fits.  This is
    the merged evaluation of :func:`feature_similarity`, vectorised over pairs.
    """
    n_pairs = pf.size
    cf, cg = fa.n_seg[pf] + 1, fb.n_seg[pg] + 1
    kf, kg = _ranges(fa.first[pf], cf), _ranges(fb.first[pg], cg)
    pid_f, pid_g = np.repeat(np.arange(n_pairs), cf), np.repeat(np.arange(n_pairs), cg)
    tf, tg = fa.t[kf], fb.t[kg]
    # Both lists are sorted by (pair, t); 2 * pair + t keeps that order.
    key_f, key_g = 2.0 * pid_f + tf, 2.0 * pid_g + tg
    g_le_f = np.searchsorted(key_g, key_f, side="right")  # w knots up to each z knot
    f_lt_g = np.searchsorted(key_f, key_g, side="left")  # z knots before each w knot
    off_f = np.concatenate([[0], np.cumsum(cf)[:-1]])
    off_g = np.concatenate([[0], np.cumsum(cg)[:-1]])

    def interp(feats: Features, knots: np.ndarray, seg: np.ndarray, n_seg: np.ndarray, t: np.ndarray) -> np.ndarray:
        """Feature values at ``t``; ``knots`` first knot, ``seg`` segment (clipped)."""
        seg = np.clip(seg, 0, n_seg - 1)
        k0 = knots + seg
        t0, t1 = feats.t[k0], feats.t[k0 + 1]
        dt = t1 - t0
        u = np.where(dt > 0.0, (t - t0) / np.where(dt > 0.0, dt, 1.0), 0.0)
        return feats.zc[k0] + u * (feats.zc[k0 + 1] - feats.zc[k0])

    # w at the z knots, z at the w knots.
    w_at_f = interp(fb, np.repeat(fb.first[pg], cf), g_le_f - off_g[pid_f] - 1, np.repeat(fb.n_seg[pg], cf), tf)
    z_at_g = interp(fa, np.repeat(fa.first[pf], cg), f_lt_g - off_f[pid_g] - 1, np.repeat(fa.n_seg[pf], cg), tg)
    size = kf.size + kg.size
    pos_f = np.arange(kf.size) + g_le_f
    pos_g = np.arange(kg.size) + f_lt_g
    t = np.empty(size)
    z = np.empty(size, dtype=np.complex128)
    w = np.empty(size, dtype=np.complex128)
    pid = np.empty(size, dtype=np.intp)
    t[pos_f], t[pos_g] = tf, tg
    z[pos_f], z[pos_g] = fa.zc[kf], z_at_g
    w[pos_f], w[pos_g] = w_at_f, fb.zc[kg]
    pid[pos_f], pid[pos_g] = pid_f, pid_g
    res = a[pid] * (z - fa.mean[pf][pid]) - (w - fb.mean[pg][pid])
    same = pid[1:] == pid[:-1]
    d = np.where(same, t[1:] - t[:-1], 0.0)
    r0, r1 = res[:-1], res[1:]
    seg_e = d * (r0.real**2 + r0.imag**2 + (r0.conj() * r1).real + r1.real**2 + r1.imag**2) / 3.0
    return np.bincount(pid[:-1], seg_e, n_pairs)
