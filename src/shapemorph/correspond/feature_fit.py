"""The closed-form similarity fit of one feature onto another (Eqs. 1-5, Yang & Feng 2009).

A feature is an open polyline parameterised by chord length on ``[0, 1]``.
The fit ``a z + c`` (``a = lambda e^{i theta}``, no reflection) of feature 1
onto feature 2 minimising ``int_0^1 |a z(t) + c - w(t)|^2 dt`` has the
closed form ``a = S_zw / S_zz``, ``c = mu_w - a mu_z`` (the continuous analogue
of the 2D similarity solution of Schaefer et al. 2006, Yang & Feng 2009
Appendix A).  From it come the appearance term ``v``, the orientation term
``r`` and the size term ``s`` of Eq. 3.  :func:`feature_similarity` fits one
pair on the merged parameters, as the paper does; the table of all pairs is
:func:`shapemorph.correspond.similarity.similarity_table`.

References
----------
Yang W., Feng J. (2009). 2D shape morphing via automatic feature matching and
hierarchical interpolation. Computers & Graphics 33(3), 414-423.

Schaefer S., McPhail T., Warren J. (2006). Image deformation using moving
least squares. ACM SIGGRAPH 2006.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from shapemorph.errors import InvalidShapeError

__all__ = ["DEGENERATE_REL", "REFINE_REL", "Similarity", "feature_similarity", "fit_angle", "fit_terms"]

# Merged chord parameters closer than this are one knot (ALGORITHM §2).
_MERGE_TOL = 1e-12
# Relative size below which feature 1 counts as collapsed to a point.
DEGENERATE_REL = 1e-12
# Pairs fitting this well (E_min <= tau * S_ww) lose most digits of v to the
# cancellation in S_ww - |S_zw|^2 / S_zz; the table integrates their residual.
REFINE_REL = 1e-6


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


def fit_terms(theta: np.ndarray, scale: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """r and s of Eq. 3 from the angle and scale of the fit."""
    r = np.abs(theta) / np.pi
    positive = scale > 0.0
    if positive.all():
        return r, 1.0 - np.minimum(scale, 1.0 / scale)
    safe = np.where(positive, scale, 1.0)
    s = np.where(positive, 1.0 - np.minimum(scale, 1.0 / safe), 1.0)  # a = 0: s = 1
    return r, s


def fit_angle(a: np.ndarray) -> np.ndarray:
    """The fit's rotation ``arg a`` in ``(-pi, pi]``."""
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
    if s_zz <= (DEGENERATE_REL * max(len1, len2)) ** 2:
        return Similarity(float(np.sqrt(max(s_ww, 0.0))), 1.0, 1.0, 0.0, 1.0)
    a = s_zw / s_zz
    # E_min as the integral of the residual rather than S_ww - |S_zw|^2/S_zz:
    # the latter cancels to ~eps*S_ww and would put v at ~1e-8 for exact copies.
    res = a * (zk - mz) - (wk - mw)
    e_min = _seg_inner(d, res, res).real
    theta = float(fit_angle(np.array(a)))
    scale = abs(a)
    r, s = fit_terms(np.array(theta), np.array(scale))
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
