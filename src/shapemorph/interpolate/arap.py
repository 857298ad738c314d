"""As-rigid-as-possible interpolation of a frame mesh (Alexa, Cohen-Or & Levin 2000).

Every triangle's affine map ``A = M_Q M_P^-1`` is split as ``A = R(theta) S``
and interpolated as ``A(t) = R(t theta)((1 - t) I + t S)``; the vertices
minimise ``sum_T w_T ||V_T G_T - A_T(t)||_F^2``; the translation the energy
leaves free is fixed by moving each connected piece's vertex centroid
linearly, and a vertex that no triangle reaches follows its linear path.  The rotation angles are chosen consistently (Baxter,
Barla & Anjyo 2008; ALGORITHM §5).  The system matrix does not depend on t:
it is factored once and every evaluation is one batched solve.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import scipy.linalg
import scipy.sparse
import scipy.sparse.csgraph
import scipy.sparse.linalg
from numpy.typing import ArrayLike

from shapemorph.errors import InvalidShapeError
from shapemorph.interpolate.timegrid import (
    as_points,
    as_times,
    rotation_factors,
    rotations,
    serial_matmul,
    snap_ends,
    wrap,
)

__all__ = ["FrameInterpolator", "chain_triangles"]

# Maps the vertex matrix V_T = [v_a v_b v_c] to the edge matrix [v_a - v_b, v_c - v_b].
_EDGE_SELECT = np.array([[1.0, 0.0], [-1.0, -1.0], [0.0, 1.0]])
_ROT90 = np.array([[0.0, -1.0], [1.0, 0.0]])
_MAX_COND = 1e12
_FLAT_DET = 1e-9  # |det A| / (|A|_F^2 / 2) below this: a flat target triangle, orientation unknown
_DENSE_MAX = 400  # systems up to this many free vertices are solved with dense matrices ...
_INVERSE_MAX = 96  # ... and up to this many with the explicit inverse folded into the right-hand side ...
_INVERSE_COND = 1e6  # ... when it is accurate to ~1e-10


def chain_triangles(start: int, stop: int, closed: bool) -> np.ndarray:
    """Triangles ``(k - 1, k, k + 1)`` of the polygon (or polyline) of vertices ``start .. stop - 1``."""
    n = stop - start
    k = np.arange(n) if closed else np.arange(1, n - 1)
    if n < 3:
        k = k[:0]
    return np.column_stack([(k - 1) % n, k, (k + 1) % n]).astype(np.intp).reshape(-1, 3) + start


def _consistent_polar(
    A: np.ndarray, live: np.ndarray, chains: Sequence[np.ndarray], reference_rad: float | None
) -> tuple[np.ndarray, np.ndarray]:
    """Rotation angles and stretches ``A = R(theta) S`` chosen consistently.

    2D closed form theta = atan2(A21 - A12, A11 + A22).  For det A < 0 both
    theta and theta + pi give a symmetric S; take the one closer to the
    circular mean of the chain's orientation-preserving triangles, then
    unwrap along the chain (Baxter et al. 2008) and shift the chain by whole
    turns to within pi of the reference (the whole mesh's turn), so that all
    chains turn the same way; other triangles are taken within pi of it.  A
    triangle that is flat in the target neither votes nor flips: the sign of
    its determinant is rounding.
    """
    theta = np.arctan2(A[:, 1, 0] - A[:, 0, 1], A[:, 0, 0] + A[:, 1, 1])
    det = A[:, 0, 0] * A[:, 1, 1] - A[:, 0, 1] * A[:, 1, 0]
    det_rel = det / np.maximum(0.5 * np.einsum("nij,nij->n", A, A), np.finfo(np.float64).tiny)
    proper = live & (det_rel > _FLAT_DET)
    if reference_rad is None:
        total = np.exp(1j * theta[proper]).sum()
        reference_rad = float(np.angle(total)) if abs(total) > 0.0 else 0.0
    ref = np.full(theta.shape, reference_rad)
    for chain in chains:
        mean = np.exp(1j * theta[chain[proper[chain]]]).sum()
        if abs(mean) > 0.0:
            ref[chain] = float(np.angle(mean))
    alt = theta + np.pi
    take_alt = live & (det_rel < -_FLAT_DET) & (np.abs(wrap(alt - ref)) < np.abs(wrap(theta - ref)))
    theta = np.where(take_alt, alt, theta)
    theta = ref + wrap(theta - ref)
    for chain in chains:
        k = chain[live[chain]]
        if k.size:
            th = theta[k[0]] + np.concatenate([[0.0], np.cumsum(wrap(np.diff(theta[k])))])
            theta[k] = th + 2.0 * np.pi * np.round((reference_rad - th.mean()) / (2.0 * np.pi))
    c, s = np.cos(theta), np.sin(theta)
    rot_t = np.stack([np.stack([c, s], -1), np.stack([-s, c], -1)], -2)  # R(theta)^T
    S = rot_t @ A
    S[~live] = np.eye(2)
    return np.where(live, theta, 0.0), S


class FrameInterpolator:
    """As-rigid-as-possible interpolation between two frame meshes.

    Parameters
    ----------
    P, Q : (K, 2) array_like
        Source and target frame vertices, vertex k of P matching vertex k of Q.
    closed : bool, optional
        Whether the default chain (all vertices, one polygon) is closed.
    chains : sequence of (start, stop, closed), keyword-only
        Frame polygons (or polylines) as ranges of vertices, each giving the
        paper's per-vertex triangles ``(k - 1, k, k + 1)``; default one chain
        of all vertices.  Rotation angles are unwrapped along each chain.
    fill_triangles : (m, 3) array_like of int, keyword-only
        Further triangles over the vertices: those spanning a shape's interior
        keep a fine frame rigid as a whole, those joining separate contours
        keep them in place relative to each other.
    fill_weights : (m,) array_like, keyword-only
        Their weights (default 1, like the chains' triangles).
    chain_weights : sequence of float, keyword-only
        Weight of each chain's own triangles (default 1).  A closed chain
        whose interior ``fill_triangles`` triangulate at both ends needs none:
        its ``(k - 1, k, k + 1)`` triangles lie partly outside the shape and
        flip where a corner turns from convex to concave, pulling the frame
        into folds.
    reference_rad : float, keyword-only
        The mesh's overall turn; every chain is taken within half a turn of it
        (default: the circular mean of the triangles' rotations).
    collinear_rel : float, keyword-only
        A source triangle with ``|det M_P| <= collinear_rel |Pa - Pb| |Pc - Pb|``
        is weighted out; if the system is still ill-conditioned the threshold is
        raised step by step (1e-4 ... 1e-1) before falling back to the linear blend.

    Attributes
    ----------
    theta_rad : (n_triangles,) ndarray
        Consistent rotation angle of each triangle's map (0 if weighted out).
    weights : (n_triangles,) ndarray
        ``w_T``, 0 for (nearly) collinear source triangles.
    triangles : (n_triangles, 3) ndarray of int
        The chains' triangles, then ``fill_triangles``.
    fallback : bool
        True if the system was ill-conditioned for every threshold; frames are
        then the linear blend.

    Notes
    -----
    A mesh of two vertices and no triangle is one edge whose length and
    direction are interpolated intrinsically.  Calling with a ``(T,)`` array
    returns ``(T, K, 2)``, a scalar ``(K, 2)``; t = 0 and 1 return P and Q exactly.

    References
    ----------
    Alexa, Cohen-Or & Levin 2000; Baxter, Barla & Anjyo 2008; Yang & Feng 2009, §3.3.2 Step 1.
    """

    def __init__(
        self,
        P: ArrayLike,
        Q: ArrayLike,
        closed: bool = True,
        *,
        chains: Sequence[tuple[int, int, bool]] | None = None,
        fill_triangles: ArrayLike | None = None,
        fill_weights: ArrayLike | None = None,
        reference_rad: float | None = None,
        collinear_rel: float = 1e-6,
        chain_weights: Sequence[float] | None = None,
    ) -> None:
        self._P = as_points(P, "P", 1 if chains is not None else (3 if closed else 2))
        self._Q = as_points(Q, "Q", 1)
        if self._P.shape != self._Q.shape:
            raise InvalidShapeError(f"P and Q must have the same shape, got {self._P.shape} and {self._Q.shape}")
        n = self._P.shape[0]
        self.closed = bool(closed)
        chains = [(0, n, self.closed)] if chains is None else [(int(a), int(b), bool(c)) for a, b, c in chains]
        own = [chain_triangles(a, b, c) for a, b, c in chains]
        counts = np.cumsum([0] + [len(t) for t in own])
        self._chains = [np.arange(counts[i], counts[i + 1]) for i in range(len(own))]
        tri = np.vstack(own) if own else np.zeros((0, 3), np.intp)
        cw = np.ones(len(own)) if chain_weights is None else np.asarray(chain_weights, dtype=np.float64).reshape(-1)
        if cw.shape != (len(own),) or not np.all(cw >= 0.0):
            raise InvalidShapeError("chain_weights must be one non-negative number per chain")
        weights = np.repeat(cw, [len(t) for t in own])
        if fill_triangles is not None:
            extra = np.asarray(fill_triangles, dtype=np.intp).reshape(-1, 3)
            if extra.size and (extra.min() < 0 or extra.max() >= n):
                raise InvalidShapeError(f"fill_triangles must index the {n} frame vertices")
            w = np.ones(len(extra)) if fill_weights is None else np.asarray(fill_weights, dtype=np.float64).reshape(-1)
            if w.shape != (len(extra),) or not np.all(w >= 0.0):
                raise InvalidShapeError("fill_weights must be one non-negative number per fill triangle")
            tri, weights = np.vstack([tri, extra]), np.concatenate([weights, w])
        self.triangles = tri
        self._n = n
        self._reference = reference_rad
        self.fallback = False
        if tri.shape[0] == 0 and n == 2:
            self.theta_rad, self.weights = np.zeros(0), np.zeros(0)
            self._init_edge()
        else:
            self._init_arap(tri, weights, collinear_rel)
        for a in (self.theta_rad, self.weights, self.triangles):
            a.setflags(write=False)

    # -- set-up -------------------------------------------------------------------
    def _init_arap(self, tri: np.ndarray, weights: np.ndarray, collinear_rel: float) -> None:
        P, Q, n = self._P, self._Q, self._n
        self._inverse = self._lu = self._cho = None
        a, b, c = tri.T
        M_P = np.stack([P[a] - P[b], P[c] - P[b]], axis=-1)  # columns are edge vectors
        M_Q = np.stack([Q[a] - Q[b], Q[c] - Q[b]], axis=-1)
        det_P = M_P[:, 0, 0] * M_P[:, 1, 1] - M_P[:, 0, 1] * M_P[:, 1, 0]
        sine = np.abs(det_P) / np.maximum(np.hypot(*(P[a] - P[b]).T) * np.hypot(*(P[c] - P[b]).T), 1e-300)
        adj = np.stack(
            [np.stack([M_P[:, 1, 1], -M_P[:, 0, 1]], -1), np.stack([-M_P[:, 1, 0], M_P[:, 0, 0]], -1)], -2
        )
        # A nearly collinear source triangle with a short arm can make H too ill-conditioned
        # even above collinear_rel; weight out more of the flattest ones before giving up.
        for rel in [collinear_rel] + [r for r in (1e-4, 1e-3, 1e-2, 1e-1) if r > collinear_rel]:
            live = (sine > rel) & (det_P != 0.0) & (weights > 0.0)
            M_P_inv = adj / np.where(live, det_P, 1.0)[:, None, None]
            M_P_inv[~live] = 0.0
            G = _EDGE_SELECT @ M_P_inv  # (m, 3, 2)
            w = np.where(live, weights, 0.0)
            local = w[:, None, None] * (G @ np.swapaxes(G, 1, 2))  # (m, 3, 3)
            if live.any() and np.isfinite(local).all() and self._factor(tri, live, local):
                break
        else:
            self.fallback = True
            live = np.zeros(len(tri), dtype=bool)
            M_P_inv = np.zeros_like(adj)
            G = _EDGE_SELECT @ M_P_inv
            w = np.zeros(len(tri))
        A = M_Q @ M_P_inv
        self.theta_rad, S = _consistent_polar(A, live, self._chains, self._reference)
        self.weights = w
        if self.fallback or self._free.size == 0:
            return
        # A_T(t) = (1-t)cos(t th) I + (1-t)sin(t th) J + t cos(t th) S + t sin(t th) J S, so the
        # right-hand side sum_T w_T S_T^T G_T A_T(t)^T is a fixed linear map of those four coefficients.
        m, k = tri.shape[0], self._free.size
        basis = np.stack([np.broadcast_to(np.eye(2), S.shape), np.broadcast_to(_ROT90, S.shape), S, _ROT90 @ S], 1)
        contrib = np.matmul((w[:, None, None] * G)[:, None], np.swapaxes(basis, -1, -2))  # (m, 4, 3, 2)
        # Rows: the four coefficients of each triangle; columns: the free vertices' x and y.
        position = np.full(n, -1)
        position[self._free] = np.arange(k)
        col = position[tri]  # (m, 3)
        r = np.broadcast_to((4 * np.arange(m)[:, None, None, None] + np.arange(4)[None, :, None, None]), contrib.shape)
        c = np.broadcast_to(2 * col[:, None, :, None] + np.arange(2), contrib.shape)
        keep = c >= 0
        r, c, vals = r[keep], c[keep], contrib[keep]
        if self._cho is None:
            # (2 k, 4 m), applied to the coefficients' transpose.
            self._rhs = scipy.sparse.coo_matrix((vals, (c, r)), shape=(2 * k, 4 * m)).tocsr()
            return
        rhs = np.zeros((4 * m, 2 * k))
        np.add.at(rhs, (r, c), vals)
        if self._inverse is not None:
            # The inverse folded into the map: one small product per evaluation (kept on one
            # BLAS thread, see serial_matmul) gives the vertices.
            folded = self._inverse @ rhs.reshape(4 * m, k, 2).transpose(1, 0, 2).reshape(k, 8 * m)
            self._inverse = folded.reshape(k, 4 * m, 2).transpose(1, 0, 2).reshape(4 * m, 2 * k)
        else:
            self._rhs = rhs

    def _factor(self, tri: np.ndarray, live: np.ndarray, local: np.ndarray) -> bool:
        """Factor the system with one vertex of every connected piece pinned; False if ill-conditioned.

        The energy leaves each piece's translation free: its first vertex is
        pinned, and the piece is moved afterwards so that its vertex centroid
        follows the linear blend.  A vertex no triangle reaches follows its
        linear path.
        """
        n = self._n
        t_live = tri[live]
        reached = np.zeros(n, dtype=bool)
        reached[t_live.ravel()] = True
        if reached.all() and len(self._chains) == 1 and live[self._chains[0]].all() and self.closed:
            label = np.zeros(n, dtype=np.intp)  # one closed frame polygon, all its triangles live: one piece
        else:
            graph = scipy.sparse.coo_matrix(
                (np.ones(2 * len(t_live)), (np.r_[t_live[:, 0], t_live[:, 1]], np.r_[t_live[:, 1], t_live[:, 2]])),
                shape=(n, n),
            )
            label = scipy.sparse.csgraph.connected_components(graph, directed=False)[1]
        pieces = [np.flatnonzero((label == c) & reached) for c in np.unique(label[reached])]
        pinned = np.zeros(n, dtype=bool)
        pinned[[p[0] for p in pieces]] = True
        self._free = np.flatnonzero(reached & ~pinned)
        self._pieces = pieces
        self._loose = np.flatnonzero(~reached)
        self._cho = self._lu = self._inverse = None
        k = self._free.size
        if k == 0:
            return True
        # Entries between free vertices only (a pinned vertex's are dropped).
        position = np.full(n, -1)
        position[self._free] = np.arange(k)
        r = position[np.broadcast_to(tri[:, :, None], local.shape)].ravel()
        c = position[np.broadcast_to(tri[:, None, :], local.shape)].ravel()
        keep = (r >= 0) & (c >= 0)
        r, c, vals = r[keep], c[keep], local.ravel()[keep]
        if k <= _DENSE_MAX:
            H = np.zeros((k, k))
            np.add.at(H, (r, c), vals)
            try:
                cond = np.linalg.cond(H)
                if not cond <= _MAX_COND:
                    return False
                self._cho = scipy.linalg.cho_factor(H, lower=True)
            except np.linalg.LinAlgError:
                return False
            if k <= _INVERSE_MAX and cond < _INVERSE_COND:
                self._inverse = scipy.linalg.cho_solve(self._cho, np.eye(k))
            return True
        try:
            self._lu = scipy.sparse.linalg.splu(scipy.sparse.coo_matrix((vals, (r, c)), shape=(k, k)).tocsc())
        except RuntimeError:  # exactly singular
            return False
        return bool(np.isfinite(self._lu.U.diagonal()).all())

    def _init_edge(self) -> None:
        d_P = complex(*(self._P[1] - self._P[0]))
        d_Q = complex(*(self._Q[1] - self._Q[0]))
        self._len = (abs(d_P), abs(d_Q))
        if d_P != 0 and d_Q != 0:
            self._angle0 = float(np.angle(d_P))
            self._dangle = float(wrap(np.angle(d_Q) - np.angle(d_P)))
        else:
            self._angle0 = float(np.angle(d_P if d_P != 0 else d_Q))
            self._dangle = 0.0

    # -- evaluation ---------------------------------------------------------------
    def __call__(self, ts: ArrayLike) -> np.ndarray:
        """Frame vertices at times ``ts``: ``(T, K, 2)``, or ``(K, 2)`` for a scalar."""
        t, scalar = as_times(ts)
        P, Q = self._P, self._Q
        if self.fallback:
            out = (1.0 - t)[:, None, None] * P + t[:, None, None] * Q
        elif self.weights.size == 0 and self._n == 2:
            out = self._eval_edge(t)
        else:
            out = self._eval_arap(t)
        out = snap_ends(out, t, P, Q)
        return out[0] if scalar else out

    def _eval_arap(self, t: np.ndarray) -> np.ndarray:
        n, n_t, k = self._n, t.shape[0], self._free.size
        out = np.zeros((n_t, n, 2))
        if k:
            rot = np.empty((n_t, self.theta_rad.shape[0]), dtype=np.complex128)
            rot = rotations(0.0, self.theta_rad, t, rotation_factors(self.theta_rad, t, n_t), out=rot)
            u, tc = (1.0 - t)[:, None], t[:, None]
            coef = np.stack([u * rot.real, u * rot.imag, tc * rot.real, tc * rot.imag], axis=-1).reshape(n_t, -1)
            if self._inverse is not None:
                sol = serial_matmul(coef, self._inverse).reshape(n_t, k, 2)
            elif self._cho is not None:
                rhs = (coef @ self._rhs).reshape(n_t, k, 2).transpose(1, 0, 2).reshape(k, 2 * n_t)
                sol = scipy.linalg.cho_solve(self._cho, rhs, check_finite=False).reshape(k, n_t, 2).transpose(1, 0, 2)
            else:
                rhs = (self._rhs @ coef.T).reshape(k, 2, n_t).transpose(0, 2, 1).reshape(k, 2 * n_t)
                sol = self._lu.solve(rhs).reshape(k, n_t, 2).transpose(1, 0, 2)
            out[:, self._free] = sol
        for piece in self._pieces:
            centre = (1.0 - t)[:, None] * self._P[piece].mean(axis=0) + t[:, None] * self._Q[piece].mean(axis=0)
            out[:, piece] += (centre - out[:, piece].mean(axis=1))[:, None, :]
        if self._loose.size:
            out[:, self._loose] = (1.0 - t)[:, None, None] * self._P[self._loose] + t[:, None, None] * self._Q[self._loose]
        return out

    def _eval_edge(self, t: np.ndarray) -> np.ndarray:
        length = (1.0 - t) * self._len[0] + t * self._len[1]
        ang = self._angle0 + t * self._dangle
        half = 0.5 * length[:, None] * np.column_stack([np.cos(ang), np.sin(ang)])
        centre = (1.0 - t)[:, None] * self._P.mean(axis=0) + t[:, None] * self._Q.mean(axis=0)
        return np.stack([centre - half, centre + half], axis=1)
