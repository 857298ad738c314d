"""The similarity table: every feature of one contour fitted onto every feature of another.

Each entry equals :func:`~shapemorph.correspond.feature_fit.feature_similarity`
of the two extracted features (Eqs. 1-5), computed exactly but without
merging knots: only ``S_zw`` couples a pair.  The compiled kernel
(``src/kernels/similarity.c``) evaluates it pair by pair, one cubic per kink;
without it the numpy sweep of :mod:`~shapemorph.correspond.similarity_moments`
evaluates it for all pairs together.  Both give the same results to rounding;
:func:`_moments` is where the table chooses.
"""

from __future__ import annotations

import ctypes
from typing import NamedTuple

import numpy as np

from shapemorph import native
from shapemorph.correspond.feature_fit import (
    DEGENERATE_REL,
    REFINE_REL,
    Similarity,
    feature_similarity,
    fit_angle,
    fit_terms,
)
from shapemorph.correspond.similarity_moments import Features, checked, cross_moments, features, residual_energy

__all__ = ["Similarity", "feature_similarity", "similarity_table"]


class _Moments(NamedTuple):
    """What the table needs from each feature and from each pair."""

    s_zz: np.ndarray  # (F1,) second central moment of each source feature
    s_ww: np.ndarray  # (F2,) the same for each target feature
    length1: np.ndarray  # (F1,) chord lengths
    length2: np.ndarray  # (F2,)
    s_zw: np.ndarray  # (F1, F2) complex cross moment
    e_res: np.ndarray | None  # (F1, F2) E_min of the near-exact fits, NaN elsewhere (kernel only)


def _native_moments(
    p1: np.ndarray,
    b1: np.ndarray,
    p2: np.ndarray,
    b2: np.ndarray,
    closed: bool,
    need: np.ndarray | None = None,
) -> _Moments | None:
    """:class:`_Moments` from the compiled kernel; None without it or where it declines.

    It declines when out of memory or on non-finite coordinates or lengths,
    which the numpy path then handles as it always has.  With ``need`` (an
    (F1, F2) bool mask) only those pairs are computed; the cross moments of
    the others are NaN.
    """
    i64, f64, F64, I64 = ctypes.c_int64, ctypes.c_double, native.F64, native.I64
    fn = native.kernel(
        "sm_similarity_moments_masked", i64, [F64, i64, I64, i64, F64, i64, I64, i64, i64, f64, f64, ctypes.c_void_p, F64]
    )
    if fn is None:
        return None
    f1, f2 = b1.shape[0], b2.shape[0]
    pairs = f1 * f2
    out = np.empty(3 * pairs + 2 * (f1 + f2))
    mask = None if need is None else np.ascontiguousarray(need, dtype=np.int8)  # alive until the call ends
    status = fn(
        np.ascontiguousarray(p1), p1.shape[0], np.ascontiguousarray(b1), f1,
        np.ascontiguousarray(p2), p2.shape[0], np.ascontiguousarray(b2), f2,
        closed, REFINE_REL, DEGENERATE_REL, None if mask is None else mask.ctypes.data, out,
    )  # fmt: skip
    if status != 0:
        return None
    s_zw = out[: 2 * pairs].view(np.complex128).reshape(f1, f2)
    e_res = out[2 * pairs : 3 * pairs].reshape(f1, f2)
    k = 3 * pairs
    s_zz, length1 = out[k : k + f1], out[k + f1 : k + 2 * f1]
    s_ww, length2 = out[k + 2 * f1 : k + 2 * f1 + f2], out[k + 2 * f1 + f2 :]
    return _Moments(s_zz, s_ww, length1, length2, s_zw, e_res)


def _moments(p1, b1, p2, b2, closed, need) -> tuple[_Moments, tuple[Features, Features] | None]:
    """The moments by the compiled kernel when it is built and takes the input, else numpy.

    Also returns the numpy path's features (None from the kernel), which the
    near-exact fits are refined from.
    """
    m = _native_moments(p1, b1, p2, b2, closed, need)
    if m is not None:
        return m, None
    r1 = features(p1, b1, closed, "points1")
    r2 = features(p2, b2, closed, "points2")
    return _Moments(r1.s_zz, r2.s_zz, r1.length, r2.length, cross_moments(r1, r2), None), (r1, r2)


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
    p1, b1 = checked(points1, bounds1, closed, "points1")
    p2, b2 = checked(points2, bounds2, closed, "points2")
    f1, f2 = b1.shape[0], b2.shape[0]
    if need is not None and np.shape(need) != (f1, f2):
        raise ValueError(f"need must have shape {(f1, f2)}, got {np.shape(need)}")
    if f1 == 0 or f2 == 0:
        empty = {k: np.zeros((f1, f2)) for k in ("v", "r", "s", "theta_rad", "scale")}
        return empty, np.zeros((f1, f2), dtype=bool)
    m, numpy_features = _moments(p1, b1, p2, b2, closed, need)
    s_ww, s_zw = m.s_ww, m.s_zw
    s_zz = m.s_zz[:, None]
    eps = (DEGENERATE_REL * np.maximum(m.length1[:, None], m.length2[None, :])) ** 2
    degenerate = s_zz <= eps
    any_degenerate = bool(degenerate.any())
    safe = np.where(degenerate, 1.0, s_zz) if any_degenerate else s_zz
    a = s_zw / safe
    e_min = s_ww[None, :] - np.abs(s_zw) ** 2 / safe
    theta = fit_angle(a)
    scale = np.abs(a)
    r, s = fit_terms(theta, scale)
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
        pf, pg = np.nonzero(~degenerate & (e_min <= REFINE_REL * s_ww[None, :]))
        if pf.size:
            v[pf, pg] = np.sqrt(np.maximum(residual_energy(*numpy_features, pf, pg, a[pf, pg]), 0.0))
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
    both features of ``(tau - t)_+^3`` (see ``similarity_moments.cross_moments``), evaluated for
    all pairs at once by one sweep over all kinks in parameter order: about
    ``O(K * 32 + F1 * F2 * K / 8)`` work for ``K`` kinks in all.  Both avoid
    the ``O(F1 * F2 * knots)`` of merging every pair.  ``E_min`` from the
    moments, ``S_ww - |S_zw|^2 / S_zz``, cancels to ``~eps * S_ww``; pairs
    that fit almost exactly (``E_min <= 1e-6 S_ww``) get it instead from the
    integral of their residual on the merged knots, as in
    :func:`feature_similarity`.
    """
    return _similarity_table(points1, bounds1, points2, bounds2, closed)[0]
