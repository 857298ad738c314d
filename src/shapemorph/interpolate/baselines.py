"""Reference interpolators to compare the hierarchical method against.

``linear_frames`` is the vertex-wise linear blend (shrinks under rotation);
``IntrinsicContourInterpolator`` is Sederberg et al. 1993 on the whole
contour, with no frame polygon.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from shapemorph.errors import InvalidShapeError
from shapemorph.interpolate.timegrid import as_points, as_times, snap_ends, wrap
from shapemorph.interpolate.intrinsic import _edge_angles, _length_tweak, _tweak_weights, _unit_complex

__all__ = ["IntrinsicContourInterpolator", "linear_frames"]

_CHUNK_ELEMENTS = 1 << 15
_MIN_TWEAKED = 0.05  # shortest tweaked edge, as a fraction of its blended length


def linear_frames(P: ArrayLike, Q: ArrayLike, ts: ArrayLike) -> np.ndarray:
    """Vertex-wise linear interpolation ``(1 - t) P + t Q``.

    Parameters
    ----------
    P, Q : (N, 2) array_like
        Aligned contours.
    ts : float or (T,) array_like

    Returns
    -------
    (N, 2) or (T, N, 2) ndarray
        Exactly P at t = 0 and Q at t = 1.
    """
    P = as_points(P, "P", 1)
    Q = as_points(Q, "Q", 1)
    if P.shape != Q.shape:
        raise InvalidShapeError(f"P and Q must have the same shape, got {P.shape} and {Q.shape}")
    t, scalar = as_times(ts)
    out = (1.0 - t)[:, None, None] * P + t[:, None, None] * Q
    return out[0] if scalar else out


class IntrinsicContourInterpolator:
    """Intrinsic shape blending of a whole contour (Sederberg et al. 1993).

    Edge lengths and turning angles are blended linearly (turning angles
    unwrapped), the first edge's absolute angle by the shortest difference,
    and the vertex centroid linearly.  A closed contour is closed with the
    edge-length tweak of Sederberg et al. (closed-form Lagrange solution);
    a tweaked length is kept at 5% or more of its blended length, and the
    closing error that this clip leaves is spread linearly in arc length
    along the contour, so frames stay continuous in t.

    Parameters
    ----------
    P, Q : (N, 2) array_like
        Aligned contours.
    closed : bool

    Notes
    -----
    Calling with a (T,) array returns (T, N, 2); a scalar t returns (N, 2).
    t = 0 and t = 1 return P and Q exactly.

    References
    ----------
    Sederberg, Gao, Wang & Mu 1993, 2-D shape blending: an intrinsic solution
    to the vertex path problem.
    """

    def __init__(self, P: ArrayLike, Q: ArrayLike, closed: bool = True) -> None:
        self.closed = bool(closed)
        self._P = as_points(P, "P", 3 if closed else 2)
        self._Q = as_points(Q, "Q", 3 if closed else 2)
        if self._P.shape != self._Q.shape:
            raise InvalidShapeError(f"P and Q must have the same shape, got {self._P.shape} and {self._Q.shape}")
        zP = self._P[:, 0] + 1j * self._P[:, 1]
        zQ = self._Q[:, 0] + 1j * self._Q[:, 1]
        eP = np.roll(zP, -1) - zP if closed else np.diff(zP)
        eQ = np.roll(zQ, -1) - zQ if closed else np.diff(zQ)
        starts = np.zeros(1, dtype=np.int64)
        seg = np.zeros(eP.shape[0], dtype=np.int64)
        L1, L2 = np.abs(eP), np.abs(eQ)
        beta1 = _edge_angles(eP, starts, seg, 1e-12 * np.full_like(L1, L1.mean()))
        beta2 = _edge_angles(eQ, starts, seg, 1e-12 * np.full_like(L2, L2.mean()))
        self._beta1 = beta1
        self._dbeta = wrap(beta2[0] - beta1[0]) - beta2[0] + beta1[0] + beta2 - beta1
        self._L1, self._dL = L1, L2 - L1
        self._starts, self._seg = starts, seg
        self._w_tweak = _tweak_weights(L1, L2, starts, np.array([L1.shape[0]]), seg)
        c1, c2 = np.cumsum(L1) - L1, np.cumsum(L2) - L2
        self._frac1 = c1 / L1.sum() if L1.sum() > 0 else np.arange(L1.shape[0]) / L1.shape[0]
        frac2 = c2 / L2.sum() if L2.sum() > 0 else np.arange(L2.shape[0]) / L2.shape[0]
        self._dfrac = frac2 - self._frac1
        self._c_P = zP.mean()
        self._c_Q = zQ.mean()

    def __call__(self, ts: ArrayLike) -> np.ndarray:
        """Contours at times ``ts``.

        Parameters
        ----------
        ts : float or (T,) array_like

        Returns
        -------
        (N, 2) or (T, N, 2) ndarray
        """
        t, scalar = as_times(ts)
        n = self._P.shape[0]
        out = np.empty((t.shape[0], n), dtype=np.complex128)
        step = max(1, _CHUNK_ELEMENTS // n)
        for lo in range(0, t.shape[0], step):  # memory-bounded chunks, each fully vectorised
            out[lo : lo + step] = self._reconstruct(t[lo : lo + step])
        res = out.view(np.float64).reshape(t.shape[0], n, 2)
        res = snap_ends(res, t, self._P, self._Q)
        return res[0] if scalar else res

    def _reconstruct(self, t: np.ndarray) -> np.ndarray:
        tc = t[:, None]
        unit = _unit_complex(self._beta1 + tc * self._dbeta)
        lengths = self._L1 + tc * self._dL
        if self.closed:
            target = np.zeros((t.shape[0], 1), dtype=np.complex128)
            tweaked, _ = _length_tweak(lengths, unit, self._w_tweak, target, self._starts, self._seg)
            # Where the tweak would make a length too short, clip it: the clip starts
            # continuously in t, and the gap it leaves is spread along the contour below.
            # (Switching to the untweaked lengths there made the contour jump between frames.)
            lengths = np.where(np.isfinite(tweaked), np.maximum(tweaked, _MIN_TWEAKED * lengths), lengths)
        edges = lengths * unit
        reach = np.cumsum(edges, axis=1)
        if self.closed:
            pts = reach - edges  # vertex i = sum of the edges before it
            gap = reach[:, -1:]  # where vertex 0 is reached again: ~0 after a successful tweak
            pts = pts - (self._frac1 + tc * self._dfrac) * gap
        else:
            pts = np.concatenate([np.zeros((t.shape[0], 1), dtype=np.complex128), reach], axis=1)
        centre = (1.0 - tc) * self._c_P + tc * self._c_Q
        return pts + (centre - pts.mean(axis=1, keepdims=True))
