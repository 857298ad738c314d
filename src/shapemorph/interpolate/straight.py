"""Straight paths in a frame that turns and grows with the shape.

Every vertex travels in a straight line to its counterpart, but in a frame
of reference that turns steadily by the rotation between the two ends and
grows steadily from one size to the other:

    F(t) = c(t) + s(t) R(t Phi) [(1 - t) P~ + t R(-Phi) Q~]

with ``P~``, ``Q~`` the ends centred and brought to unit size (root mean
square radius) about their area centroids, ``c(t)`` the linear blend of
those centroids, ``s(t)`` the linear blend of the ends' sizes and ``Phi`` the
least-squares rotation between them (taken within half a turn of the whole
shape's rotation).  Turning about the area centroid rather than the vertex
mean keeps the motion the same however densely each outline is sampled.  Two shapes drawn
upright morph with no turn of their own, a turned copy turns as one piece,
and a small shape becoming a large one changes shape evenly rather than
taking the large one's proportions at once.  Corners and straight runs that
both ends have stay crisp, which viewers prefer to any blend of angles.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from shapemorph.geometry.similarity import rms_radius
from shapemorph.interpolate.timegrid import as_times, wrap

__all__ = ["StraightPaths"]


class StraightPaths:
    """Straight vertex paths in a turning, growing frame.

    Parameters
    ----------
    P, Q : (M, 2) array_like
        The two ends, vertex k of P matching vertex k of Q.
    reference_rad : float, optional
        The whole shape's rotation; the turn is taken within half a turn of it.
    centres : pair of (2,) array_like, optional
        The points of P and Q it turns and scales about, and whose blend it
        follows (default: the vertex means; :class:`~shapemorph.Morph` gives
        the shapes' area centroids).
    max_turn_rad : float, optional
        If given, the turn is clipped to ``[-max_turn_rad, max_turn_rad]``
        (``rotation="none"``: the ends are read upright, so the frame must not
        turn by the vertices' own rotation, as when two contours swap places).

    Attributes
    ----------
    turn_rad : float
        ``Phi``, the turn from P to Q.
    scale : float
        Size of Q over size of P.

    Notes
    -----
    Calling with a ``(T,)`` array returns ``(T, M, 2)``, a scalar ``(M, 2)``;
    t = 0 and 1 return P and Q exactly.
    """

    def __init__(
        self,
        P: ArrayLike,
        Q: ArrayLike,
        reference_rad: float = 0.0,
        centres: tuple[ArrayLike, ArrayLike] | None = None,
        max_turn_rad: float | None = None,
    ) -> None:
        self._P = np.asarray(P, dtype=np.float64)
        self._Q = np.asarray(Q, dtype=np.float64)
        if centres is None:
            self._cp, self._cq = self._P.mean(axis=0), self._Q.mean(axis=0)
        else:
            self._cp, self._cq = (np.asarray(c, dtype=np.float64) for c in centres)
        self._rp, self._rq = rms_radius(self._P), rms_radius(self._Q)
        unit = np.array([1.0, 1.0j])
        zp = (self._P - self._cp) @ unit / (self._rp if self._rp > 0.0 else 1.0)
        zq = (self._Q - self._cq) @ unit / (self._rq if self._rq > 0.0 else 1.0)
        # The turn is the least-squares rotation, which does not depend on the pivot.
        cross = np.vdot(zp - zp.mean(), zq - zq.mean())
        turn = float(np.angle(cross)) if abs(cross) > 0.0 else float(reference_rad)
        self.turn_rad = float(reference_rad) + float(wrap(turn - reference_rad))
        if max_turn_rad is not None:
            self.turn_rad = float(np.clip(self.turn_rad, -max_turn_rad, max_turn_rad))
        self.scale = self._rq / self._rp if self._rp > 0.0 else float("inf")
        self._zp, self._zq = zp, zq * np.exp(-1j * self.turn_rad)

    def __call__(self, ts: ArrayLike) -> np.ndarray:
        """Frames at times ``ts``."""
        t, scalar = as_times(ts)
        tc = t[:, None]
        z = (1.0 - tc) * self._zp + tc * self._zq
        z *= (np.exp(1j * t * self.turn_rad) * ((1.0 - t) * self._rp + t * self._rq))[:, None]
        z += ((1.0 - t) * complex(*self._cp) + t * complex(*self._cq))[:, None]
        out = np.stack([z.real, z.imag], axis=-1)
        out[t == 0.0] = self._P
        out[t == 1.0] = self._Q
        return out[0] if scalar else out
