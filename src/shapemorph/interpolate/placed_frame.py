"""Frame polygons blended intrinsically and placed without tumbling.

Each frame polygon (chain) takes its shape from intrinsic blending of edge
lengths and turning angles (Sederberg et al. 1993), which keeps corners
and straight runs that both ends have and never folds a triangle, because
there are none.  Where it sits is decided apart from its shape: the chain
turns steadily by ``t Phi``, ``Phi`` being its least-squares rotation from
source to target (taken within half a turn of the whole shape's rotation),
and its size (root mean square radius) is the linear blend of the ends',
both about its area centroid, which follows the as-rigid-as-possible mesh, which keeps holes
and parts where they belong relative to each other.  An intrinsic blend
alone would orient the polygon by its first edge, and a mesh alone turns
each triangle by its own rotation: on two different outlines drawn upright
both read as the shape tumbling on its way.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike

from shapemorph.geometry.contour import area_centroids
from shapemorph.geometry.similarity import rms_radius
from shapemorph.interpolate.arap import FrameInterpolator
from shapemorph.interpolate.baselines import IntrinsicContourInterpolator
from shapemorph.interpolate.timegrid import as_times, snap_ends, wrap

__all__ = ["PlacedFrame"]


class PlacedFrame:
    """Intrinsic frame polygons with steady rotation, placed by a rigid mesh.

    Parameters
    ----------
    P, Q : (K, 2) array_like
        Source and target frame vertices (those of ``mesh``).
    mesh : FrameInterpolator
        The as-rigid-as-possible frame over the same vertices; it places
        each chain's centroid and moves every vertex outside the chains.
    chains : sequence of (start, stop, closed)
        Frame polygons as ranges of the mesh's vertices.
    reference_rad : float
        The whole shape's rotation from source to target.

    Notes
    -----
    Calling with a ``(T,)`` array returns ``(T, K, 2)``, a scalar ``(K, 2)``;
    t = 0 and 1 return the mesh's ends exactly.
    """

    def __init__(
        self,
        P: ArrayLike,
        Q: ArrayLike,
        mesh: FrameInterpolator,
        chains: Sequence[tuple[int, int, bool]],
        reference_rad: float,
    ) -> None:
        self.mesh = mesh
        P, Q = np.asarray(P, dtype=np.float64), np.asarray(Q, dtype=np.float64)
        self._P, self._Q = P, Q
        self._parts = []
        covered = np.zeros(P.shape[0], dtype=bool)
        for a, b, closed in chains:
            if b - a < 3:
                continue
            r_p, r_q = rms_radius(P[a:b]), rms_radius(Q[a:b])
            if not (r_p > 0.0 and r_q > 0.0 and np.isfinite(r_q / r_p)):
                continue
            k = r_q / r_p
            # At unit size, so that the products neither underflow nor overflow.
            zp = (P[a:b] - P[a:b].mean(axis=0)) @ np.array([1.0, 1.0j]) / r_p
            zq = (Q[a:b] - Q[a:b].mean(axis=0)) @ np.array([1.0, 1.0j]) / r_q
            cross = np.vdot(zp, zq)
            if not abs(cross) > 0.0:
                continue
            phi = reference_rad + float(wrap(np.angle(cross) - reference_rad))
            # Blended at one size, then scaled steadily: two ends of different sizes would
            # otherwise give the larger one's proportions almost at once.
            q_same = Q[a:b].mean(axis=0) + (Q[a:b] - Q[a:b].mean(axis=0)) / k
            self._parts.append((a, b, closed, IntrinsicContourInterpolator(P[a:b], q_same, closed), zp, phi, k, r_p))
            covered[a:b] = True
        # One closed chain over every vertex: its centroid moves linearly, no mesh needed.
        self._alone = bool(covered.all()) and len(self._parts) == 1

    @property
    def theta_rad(self) -> np.ndarray:
        """The mesh's triangle rotations."""
        return self.mesh.theta_rad

    @property
    def weights(self) -> np.ndarray:
        """The mesh's triangle weights."""
        return self.mesh.weights

    def __call__(self, ts: ArrayLike) -> np.ndarray:
        """Frame vertices at times ``ts``: ``(T, K, 2)``, or ``(K, 2)`` for a scalar."""
        t, scalar = as_times(ts)
        if self._alone:
            out = np.empty((t.shape[0],) + self._P.shape)
            closed = self._parts[0][2]
            ends = np.stack([self._P, self._Q])
            cp, cq = area_centroids(ends)[0] if closed else ends.mean(axis=1)
            centres = ((1.0 - t)[:, None] * cp + t[:, None] * cq) @ np.array([1.0, 1.0j])
        else:
            out = self.mesh(t)
            centres = None
        for a, b, closed, shape, zp, phi, k, r_p in self._parts:
            f = shape(t) @ np.array([1.0, 1.0j])
            d = f - f.mean(axis=1, keepdims=True)
            # The chain's own rotation from the source, continued from t * phi.
            own = t * phi + wrap(np.angle(d @ np.conj(zp)) - t * phi)
            # Sized exactly: its root mean square radius is the blend of the ends'.
            size = (1.0 - t) * r_p + t * r_p * k
            radius = np.sqrt(np.mean(np.abs(d / r_p) ** 2, axis=1)) * r_p
            factor = np.exp(1j * (t * phi - own)) * size / np.where(radius > 0.0, radius, 1.0)
            # Turned and scaled about its area centroid (the vertex mean of an open chain),
            # which sits where the mesh's chain has its own.
            f = (f - _pivots(f, closed)) * factor[:, None]
            c = centres if centres is not None else _pivots(out[:, a:b] @ np.array([1.0, 1.0j]), closed)[:, 0]
            f += c[:, None]
            out[:, a:b] = np.stack([f.real, f.imag], axis=-1)
        out = snap_ends(out, t, self._P, self._Q)
        return out[0] if scalar else out


def _pivots(z: np.ndarray, closed: bool) -> np.ndarray:
    """``(T, 1)`` area centroids of the closed chains ``z`` (complex ``(T, n)``), vertex means of open ones."""
    if not closed:
        return z.mean(axis=1, keepdims=True)
    c = area_centroids(np.stack([z.real, z.imag], axis=-1))[0]
    return (c[:, 0] + 1j * c[:, 1])[:, None]
