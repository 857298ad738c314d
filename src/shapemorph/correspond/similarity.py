"""Feature similarity: the closed-form similarity fit of Eqs. 1-5 (Yang & Feng 2009).

A feature is an open polyline parameterised by chord length on ``[0, 1]``.
The fit ``a z + c`` (``a = lambda e^{i theta}``, no reflection) of feature 1
onto feature 2 minimising ``int_0^1 |a z(t) + c - w(t)|^2 dt`` has the
closed form ``a = S_zw / S_zz``, ``c = mu_w - a mu_z`` (the continuous analogue
of the 2D similarity solution of Schaefer et al. 2006, Yang & Feng 2009
Appendix A).  From it come the appearance term ``v``, the orientation term
``r`` and the size term ``s`` of Eq. 3.

:func:`feature_similarity` fits one pair on the merged parameters, as the
paper does.  :func:`similarity_table` fits every pair between two sets of arcs
of two contours at once, exactly but without merging: only ``S_zw`` couples a
pair, and integrating it by parts twice turns it into a sum over the kinks
(slope jumps) of one feature of the other's twice-integrated coordinates.
The compiled kernel (``src/kernels/similarity.c``, see
:mod:`shapemorph.native`) evaluates that pair by pair, one cubic per kink;
without it a numpy sweep over all kinks of both contours in parameter order
evaluates it for all pairs together.  Both give the same results to rounding.

References
----------
Yang W., Feng J. (2009). 2D shape morphing via automatic feature matching and
hierarchical interpolation. Computers & Graphics 33(3), 414-423.

Schaefer S., McPhail T., Warren J. (2006). Image deformation using moving
least squares. ACM SIGGRAPH 2006.
"""

from __future__ import annotations

import ctypes
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from shapemorph import native
from shapemorph.errors import InvalidShapeError

__all__ = ["Similarity", "feature_similarity", "similarity_table"]

# Merged chord parameters closer than this are one knot (ALGORITHM §2).
_MERGE_TOL = 1e-12
# Relative size below which feature 1 counts as collapsed to a point.
_DEGENERATE_REL = 1e-12
# Pairs fitting this well (E_min <= tau * S_ww) lose most digits of v to the
# cancellation in S_ww - |S_zw|^2 / S_zz; the table integrates their residual.
_REFINE_REL = 1e-6
# Kinks per block of the merged parameter order in the table (see _cross_moments).
_BLOCK_SIZE = 32
# Blocks per sweep step (keeps the temporaries small).
_CHUNK_BLOCKS = 64
# Complex multiply-adds per matrix product.  OpenBLAS runs zgemm on one thread
# up to 2**16 of them; its threads cost 3-4x the whole table on a busy machine.
_MAX_PRODUCT_MADDS = 1 << 16


class Similarity(NamedTuple):
    """Result of fitting feature 1 onto feature 2 by a similarity.

    Attributes
    ----------
    v : float
        Appearance term, ``sqrt(E_min)``, in the units of feature 2 (Eq. 2).
    r : float
        Orientation term ``|theta| / pi`` in ``[0, 1]``.
    s : float
        Size term ``1 - min(scale, 1 / scale)`` in ``[0, 1]``.
    theta_rad : float
        Rotation angle of the fit, in ``(-pi, pi]``.
    scale : float
        Scale factor of the fit.
    """

    v: float
    r: float
    s: float
    theta_rad: float
    scale: float


def _as_feature(f: ArrayLike, name: str) -> np.ndarray:
    arr = np.asarray(f, dtype=np.float64)
    if arr.ndim != 2 or arr.shape[1] != 2 or arr.shape[0] < 1:
        raise InvalidShapeError(f"{name}: expected an (M, 2) array of points, got shape {arr.shape}")
    if not np.isfinite(arr).all():
        raise InvalidShapeError(f"{name}: coordinates must be finite")
    return arr[:, 0] + 1j * arr[:, 1]


def _chord_params(z: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    """Chord-length knots of a polyline; a zero-length one becomes a constant on [0, 1]."""
    cum = np.concatenate([[0.0], np.cumsum(np.abs(np.diff(z)))])
    length = float(cum[-1])
    if length > 0.0:
        return cum / length, z, length
    return np.array([0.0, 1.0]), np.array([z[0], z[0]]), 0.0


def _merge_params(t1: np.ndarray, t2: np.ndarray) -> np.ndarray:
    t = np.sort(np.concatenate([t1, t2]))
    keep = np.concatenate([[True], np.diff(t) > _MERGE_TOL])
    t = t[keep]
    t[-1] = 1.0
    return t


def _interp(t: np.ndarray, knots: np.ndarray, z: np.ndarray) -> np.ndarray:
    return np.interp(t, knots, z.real) + 1j * np.interp(t, knots, z.imag)


def _seg_mean(d: np.ndarray, p: np.ndarray) -> complex:
    return complex(np.sum(d * (p[:-1] + p[1:])) / 2.0)


def _seg_inner(d: np.ndarray, p: np.ndarray, q: np.ndarray) -> complex:
    """Sum over segments of d_k * int_0^1 conj(p) q du (both linear on the segment)."""
    p0, p1, q0, q1 = p[:-1].conj(), p[1:].conj(), q[:-1], q[1:]
    return complex(np.sum(d * (2 * p0 * q0 + p0 * q1 + p1 * q0 + 2 * p1 * q1)) / 6.0)


def _terms(theta: np.ndarray, scale: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """r and s of Eq. 3 from the angle and scale of the fit."""
    r = np.abs(theta) / np.pi
    positive = scale > 0.0
    if positive.all():
        return r, 1.0 - np.minimum(scale, 1.0 / scale)
    safe = np.where(positive, scale, 1.0)
    s = np.where(positive, 1.0 - np.minimum(scale, 1.0 / safe), 1.0)  # a = 0: s = 1
    return r, s


def _angle(a: np.ndarray) -> np.ndarray:
    theta = np.angle(a)
    # np.angle gives -pi for a negative real with a -0.0 imaginary part.
    return np.where(theta <= -np.pi, np.pi, theta)


def _fit_pair(z: np.ndarray, w: np.ndarray) -> Similarity:
    """Closed-form fit of complex polyline ``z`` onto ``w`` on merged chord params."""
    t1, z, len1 = _chord_params(z)
    t2, w, len2 = _chord_params(w)
    t = _merge_params(t1, t2)
    zk, wk = _interp(t, t1, z), _interp(t, t2, w)
    d = np.diff(t)
    # Centre first: S_zz and S_zw are moments about the means, and
    # subtracting the means up front keeps the cancellation small.
    zk = zk - _seg_mean(d, zk)
    wk = wk - _seg_mean(d, wk)
    mz, mw = _seg_mean(d, zk), _seg_mean(d, wk)
    s_zz = _seg_inner(d, zk, zk).real - abs(mz) ** 2
    s_ww = _seg_inner(d, wk, wk).real - abs(mw) ** 2
    s_zw = _seg_inner(d, zk, wk) - mz.conjugate() * mw
    if len2 == 0.0:
        # A point target: a = 0 exactly, not a rounding-noise angle.
        wk, mw, s_ww, s_zw = np.zeros_like(wk), 0j, 0.0, 0j
    if s_zz <= (_DEGENERATE_REL * max(len1, len2)) ** 2:
        return Similarity(float(np.sqrt(max(s_ww, 0.0))), 1.0, 1.0, 0.0, 1.0)
    a = s_zw / s_zz
    # E_min as the integral of the residual rather than S_ww - |S_zw|^2/S_zz:
    # the latter cancels to ~eps*S_ww and would put v at ~1e-8 for exact copies.
    res = a * (zk - mz) - (wk - mw)
    e_min = _seg_inner(d, res, res).real
    theta = float(_angle(np.array(a)))
    scale = abs(a)
    r, s = _terms(np.array(theta), np.array(scale))
    return Similarity(float(np.sqrt(max(e_min, 0.0))), float(r), float(s), theta, float(scale))


def feature_similarity(f1: ArrayLike, f2: ArrayLike) -> Similarity:
    """Fit feature ``f1`` onto feature ``f2`` by a similarity (Eqs. 1-5).

    Each open polyline is parameterised by chord length on ``[0, 1]``; the two
    parameter sets are merged (unique within 1e-12) and both polylines are
    evaluated there, so that the integral of Eq. 4 is exact.  The fit
    ``a z + c`` with ``a = S_zw / S_zz``, ``c = mu_w - a mu_z`` (Yang & Feng
    2009, Appendix A; Schaefer et al. 2006) excludes reflections.

    Parameters
    ----------
    f1, f2 : (M, 2) array_like
        Source and destination features, in order along the curve.

    Returns
    -------
    Similarity
        ``v = sqrt(E_min)`` (in ``f2`` units: the metric is asymmetric),
        ``r = |theta| / pi``, ``s = 1 - min(scale, 1/scale)``, and
        ``theta_rad`` in ``(-pi, pi]``, ``scale = |a|``.  If ``f1`` has
        collapsed to a point (``S_zz <= (1e-12 * max(length1, length2))^2``),
        ``v = sqrt(S_ww)``, ``r = s = 1``, ``theta_rad = 0``, ``scale = 1``.

    Raises
    ------
    InvalidShapeError
        If a feature is not an ``(M, 2)`` array with ``M >= 1`` of finite values.
    """
    return _fit_pair(_as_feature(f1, "f1"), _as_feature(f2, "f2"))


class _Features(NamedTuple):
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


def _checked(points: np.ndarray, bounds: np.ndarray, closed: bool, name: str) -> tuple[np.ndarray, np.ndarray]:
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


def _features(points: np.ndarray, bounds: np.ndarray, closed: bool, name: str) -> _Features:
    pts, b = _checked(points, bounds, closed, name)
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
        return _Features(ec, ec, e, ei, ec, ei, ei, ec, ec, ec, ec, e, e)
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
    return _Features(zk, zc, t, fid, kink, first, n_seg, zc[first], zc[last], slope[seg_first], res_mean, s_zz, length)


def _kinks(feats: _Features) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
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


def _cross_moments(fa: _Features, fb: _Features) -> np.ndarray:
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


def _residual_energy(fa: _Features, fb: _Features, pf: np.ndarray, pg: np.ndarray, a: np.ndarray) -> np.ndarray:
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

    def interp(feats: _Features, knots: np.ndarray, seg: np.ndarray, n_seg: np.ndarray, t: np.ndarray) -> np.ndarray:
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


class _Moments(NamedTuple):
    """What the table needs from each feature and from each pair."""

    s_zz: np.ndarray  # (F1,) second central moment of each source feature
    s_ww: np.ndarray  # (F2,) the same for each target feature
    length1: np.ndarray  # (F1,) chord lengths
    length2: np.ndarray  # (F2,)
    s_zw: np.ndarray  # (F1, F2) complex cross moment
    e_res: np.ndarray | None  # (F1, F2) E_min of the near-exact fits, NaN elsewhere (kernel only)


def _native_moments(
    lib: ctypes.CDLL,
    p1: np.ndarray,
    b1: np.ndarray,
    p2: np.ndarray,
    b2: np.ndarray,
    closed: bool,
    need: np.ndarray | None = None,
) -> _Moments | None:
    """:class:`_Moments` from the compiled kernel; None where it declines.

    It declines when out of memory or on non-finite coordinates or lengths,
    which the numpy path then handles as it always has.  With ``need`` (an
    (F1, F2) bool mask) only those pairs are computed; the cross moments of
    the others are NaN.
    """
    fn = getattr(lib, "sm_similarity_moments_masked", None)
    masked = fn is not None
    if not masked:  # a build that predates the mask: every pair
        fn = lib.sm_similarity_moments
        if fn.restype is not ctypes.c_int64:
            i64, f64 = ctypes.c_int64, ctypes.c_double
            fn.argtypes = [native.F64, i64, native.I64, i64, native.F64, i64, native.I64, i64, i64, f64, f64, native.F64]
            fn.restype = ctypes.c_int64
    elif fn.restype is not ctypes.c_int64:
        i64, f64 = ctypes.c_int64, ctypes.c_double
        fn.argtypes = [
            native.F64, i64, native.I64, i64, native.F64, i64, native.I64, i64, i64, f64, f64, ctypes.c_void_p,
            native.F64,
        ]  # fmt: skip
        fn.restype = ctypes.c_int64  # last: the attribute tested above
    f1, f2 = b1.shape[0], b2.shape[0]
    pairs = f1 * f2
    out = np.empty(3 * pairs + 2 * (f1 + f2))
    args = [
        np.ascontiguousarray(p1), p1.shape[0], np.ascontiguousarray(b1), f1,
        np.ascontiguousarray(p2), p2.shape[0], np.ascontiguousarray(b2), f2,
        closed, _REFINE_REL, _DEGENERATE_REL,
    ]  # fmt: skip
    if masked:
        mask = None if need is None else np.ascontiguousarray(need, dtype=np.int8)  # alive until the call ends
        args.append(None if mask is None else mask.ctypes.data)
    status = fn(*args, out)
    if status != 0:
        return None
    s_zw = out[: 2 * pairs].view(np.complex128).reshape(f1, f2)
    e_res = out[2 * pairs : 3 * pairs].reshape(f1, f2)
    k = 3 * pairs
    s_zz, length1 = out[k : k + f1], out[k + f1 : k + 2 * f1]
    s_ww, length2 = out[k + 2 * f1 : k + 2 * f1 + f2], out[k + 2 * f1 + f2 :]
    return _Moments(s_zz, s_ww, length1, length2, s_zw, e_res)


def _similarity_table(
    points1: np.ndarray,
    bounds1: np.ndarray,
    points2: np.ndarray,
    bounds2: np.ndarray,
    closed: bool,
    need: np.ndarray | None = None,
) -> tuple[dict[str, np.ndarray], np.ndarray]:
    """:func:`similarity_table` plus the (F1, F2) mask of pairs hit by the degeneracy guard.

    ``need``, an (F1, F2) bool mask, marks the pairs the caller reads; the
    compiled kernel skips the others, whose entries are then NaN (the numpy
    path computes them all).
    """
    p1, b1 = _checked(points1, bounds1, closed, "points1")
    p2, b2 = _checked(points2, bounds2, closed, "points2")
    f1, f2 = b1.shape[0], b2.shape[0]
    if need is not None and np.shape(need) != (f1, f2):
        raise ValueError(f"need must have shape {(f1, f2)}, got {np.shape(need)}")
    if f1 == 0 or f2 == 0:
        empty = {k: np.zeros((f1, f2)) for k in ("v", "r", "s", "theta_rad", "scale")}
        return empty, np.zeros((f1, f2), dtype=bool)
    lib = native.library()
    m = None if lib is None else _native_moments(lib, p1, b1, p2, b2, closed, need)
    if m is None:
        r1 = _features(p1, b1, closed, "points1")
        r2 = _features(p2, b2, closed, "points2")
        m = _Moments(r1.s_zz, r2.s_zz, r1.length, r2.length, _cross_moments(r1, r2), None)
    s_ww, s_zw = m.s_ww, m.s_zw
    s_zz = m.s_zz[:, None]
    eps = (_DEGENERATE_REL * np.maximum(m.length1[:, None], m.length2[None, :])) ** 2
    degenerate = s_zz <= eps
    any_degenerate = bool(degenerate.any())
    safe = np.where(degenerate, 1.0, s_zz) if any_degenerate else s_zz
    a = s_zw / safe
    e_min = s_ww[None, :] - np.abs(s_zw) ** 2 / safe
    theta = _angle(a)
    scale = np.abs(a)
    r, s = _terms(theta, scale)
    v = np.sqrt(np.maximum(e_min, 0.0))
    if any_degenerate:
        v = np.where(degenerate, np.sqrt(np.maximum(s_ww, 0.0))[None, :], v)
        theta = np.where(degenerate, 0.0, theta)
        scale = np.where(degenerate, 1.0, scale)
        r = np.where(degenerate, 1.0, r)
        s = np.where(degenerate, 1.0, s)
    if m.e_res is not None:
        # The kernel picked the near-exact fits by the same rule.
        refined = ~np.isnan(m.e_res)
        if refined.any():
            refined &= ~degenerate
            v[refined] = np.sqrt(np.maximum(m.e_res[refined], 0.0))
    else:
        pf, pg = np.nonzero(~degenerate & (e_min <= _REFINE_REL * s_ww[None, :]))
        if pf.size:
            v[pf, pg] = np.sqrt(np.maximum(_residual_energy(r1, r2, pf, pg, a[pf, pg]), 0.0))
    return {"v": v, "r": r, "s": s, "theta_rad": theta, "scale": scale}, degenerate


def similarity_table(
    points1: np.ndarray,
    bounds1: np.ndarray,
    points2: np.ndarray,
    bounds2: np.ndarray,
    closed: bool = True,
) -> dict[str, np.ndarray]:
    """Fit every feature of contour 1 onto every feature of contour 2 (Eqs. 1-5).

    Exact (no resampling) and vectorised over pairs.  Each entry equals
    :func:`feature_similarity` of the two extracted features.

    Parameters
    ----------
    points1 : (N1, 2) ndarray
        Contour 1, already normalised by the caller (ALGORITHM A4).
    bounds1 : (F1, 2) int ndarray
        ``[start_vertex, end_vertex]`` of each feature.  A feature runs from
        start to end in increasing index order, wrapping around if ``closed``
        and ``end <= start``; ``end == start`` on a closed contour is the
        whole loop from ``start`` back to ``start``.  On an open contour
        ``end >= start`` is required and ``end == start`` is a single point.
    points2 : (N2, 2) ndarray
    bounds2 : (F2, 2) int ndarray
        The same for contour 2.
    closed : bool, optional
        Whether both contours are closed.

    Returns
    -------
    dict of str to (F1, F2) ndarray
        ``"v"``, ``"r"``, ``"s"``, ``"theta_rad"``, ``"scale"``, each entry as
        in :class:`Similarity` for feature 1 fitted onto feature 2.

    Raises
    ------
    InvalidShapeError
        On malformed points or bounds.

    Notes
    -----
    The moments ``mu`` and ``S_zz`` are per feature (refining knots does not
    change integrals of piecewise-linear functions), so only ``S_zw`` couples
    a pair.  Integrated by parts twice it becomes a sum over the kinks of one
    feature of the other's twice-integrated coordinates, a cubic on each of
    its segments.  The compiled kernel evaluates it pair by pair, one cubic
    per kink found through a bucket table: ``O(F2 * K1)`` work (or
    ``O(F1 * K2)``, whichever is less) for ``K1`` knots in all the features
    of contour 1.  The numpy path writes it as a double sum over the kinks of
    both features of ``(tau - t)_+^3`` (see ``_cross_moments``), evaluated for
    all pairs at once by one sweep over all kinks in parameter order: about
    ``O(K * 32 + F1 * F2 * K / 8)`` work for ``K`` kinks in all.  Both avoid
    the ``O(F1 * F2 * knots)`` of merging every pair.  ``E_min`` from the
    moments, ``S_ww - |S_zw|^2 / S_zz``, cancels to ``~eps * S_ww``; pairs
    that fit almost exactly (``E_min <= 1e-6 S_ww``) get it instead from the
    integral of their residual on the merged knots, as in
    :func:`feature_similarity`.
    """
    return _similarity_table(points1, bounds1, points2, bounds2, closed)[0]
