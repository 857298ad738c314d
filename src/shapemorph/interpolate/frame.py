"""Step 1: as-rigid-as-possible interpolation of the frame polygon.

The frame polygon is the polygon through the matched feature points (Yang &
Feng 2009, §3.3.1).  Each frame vertex gets the triangle it forms with its
two neighbours; the triangles' affine maps are interpolated and the vertices
solved for as in Alexa, Cohen-Or & Levin 2000, with the rotation-angle
consistency of Baxter, Barla & Anjyo 2008 and the orientation-flip rule of
ALGORITHM §5.  The system matrix does not depend on t, so it is factored once
and every evaluation is one batched back-substitution.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike

from shapemorph.errors import InvalidShapeError

__all__ = ["FrameInterpolator"]

# Maps the vertex matrix V_T = [v_a v_b v_c] to the edge matrix [v_a - v_b, v_c - v_b].
_EDGE_SELECT = np.array([[1.0, 0.0], [-1.0, -1.0], [0.0, 1.0]])
_ROT90 = np.array([[0.0, -1.0], [1.0, 0.0]])
_MAX_COND = 1e12
_FLAT_DET = 1e-9  # |det A| / (|A|_F^2 / 2) below this: a flat target triangle, orientation unknown
_SMALL_FRAME = 96  # frames up to this many vertices use the explicit inverse ...
_INVERSE_COND = 1e6  # ... when it is accurate to ~1e-10
_GRID_MIN_TIMES = 4  # fewer times than this: direct cos / sin is cheaper than rotation products
_GRID_ULPS = 8  # times within this many ulp of an arithmetic progression count as one
_ROTATION_BLOCK = 32  # rows per directly evaluated rotation; products fill the rows in between
_SERIAL_GEMM_MNK = 1 << 18  # multiply-adds per BLAS call that stay on one thread (see _serial_matmul)


def _wrap(angle: np.ndarray | float) -> np.ndarray:
    """Wrap angles to [-pi, pi)."""
    return np.mod(np.asarray(angle) + np.pi, 2.0 * np.pi) - np.pi


def _as_points(points: ArrayLike, name: str, min_points: int) -> np.ndarray:
    """Copy to a C-contiguous (N, 2) float64 array; check shape and finiteness."""
    arr = np.array(points, dtype=np.float64, order="C", copy=True)
    if arr.ndim != 2 or arr.shape[1] != 2:
        raise InvalidShapeError(f"{name} must have shape (N, 2), got {arr.shape}")
    if arr.shape[0] < min_points:
        raise InvalidShapeError(f"{name} needs at least {min_points} points, got {arr.shape[0]}")
    if not np.all(np.isfinite(arr)):
        raise InvalidShapeError(f"{name} contains NaN or infinite coordinates")
    arr.setflags(write=False)
    return arr


def _as_times(ts: ArrayLike) -> tuple[np.ndarray, bool]:
    """Times as a (T,) float64 array and whether a scalar was given."""
    t = np.asarray(ts, dtype=np.float64)
    if t.ndim > 1:
        raise InvalidShapeError(f"ts must be a scalar or a 1-D array, got shape {t.shape}")
    if not np.all(np.isfinite(t)):
        raise InvalidShapeError("ts contains NaN or infinite values")
    return np.atleast_1d(t), t.ndim == 0


def _grid_step(t: np.ndarray) -> float | None:
    """Step ``h`` if ``t[k] == t[0] + k h`` up to rounding (``np.linspace``, ``np.arange``), else None."""
    n = t.shape[0]
    if n < _GRID_MIN_TIMES:
        return None
    h = (t[-1] - t[0]) / (n - 1)
    dev = np.max(np.abs(t - (t[0] + h * np.arange(n))))
    return float(h) if dev <= _GRID_ULPS * np.finfo(np.float64).eps * np.max(np.abs(t)) else None


def _rotation_factors(rate: np.ndarray, t: np.ndarray, rows: int) -> list[np.ndarray] | None:
    """Factors for :func:`_rotations` at times ``t``; None if t is not evenly spaced.

    ``exp(1j * 2^j * h * rate)`` for ``2^j < min(rows, _ROTATION_BLOCK)``, by
    repeated squaring (factor j is within about ``2^j`` ulp): enough for
    blocks of ``rows`` times, fewer products where blocks are short.
    """
    m = min(rows, _ROTATION_BLOCK, t.shape[0])
    h = _grid_step(t) if m > 1 else None
    if h is None:
        return None
    a = h * rate
    out = [np.cos(a) + 1j * np.sin(a)]
    while 2 ** len(out) < m:
        out.append(out[-1] * out[-1])
    return out


def _rotations(
    angle0: np.ndarray | float, rate: np.ndarray, t: np.ndarray, factors: list[np.ndarray] | None, out: np.ndarray
) -> np.ndarray:
    """``out[k] = exp(1j * (angle0 + t[k] * rate))``, (T, M) complex.

    With ``factors`` from :func:`_rotation_factors` (evenly spaced t) the
    first row of every block (``2^len(factors)`` rows, at most
    ``_ROTATION_BLOCK``) is evaluated directly and row ``lo + k`` of a block
    is row ``lo`` times one factor per set bit of k (angle addition):
    complex products instead of a cos and a sin per entry, within a few tens
    of ulp of the direct values.
    """
    if factors is None:
        ang = rate * t[:, None]
        ang += angle0
        np.cos(ang, out=out.real)
        np.sin(ang, out=out.imag)
        return out
    block = min(_ROTATION_BLOCK, 2 ** len(factors))  # rows the factors can fill
    for lo in range(0, t.shape[0], block):
        rows = out[lo : lo + block]
        first = angle0 + t[lo] * rate
        np.cos(first, out=rows[0].real)
        np.sin(first, out=rows[0].imag)
        k = 1
        for w in factors:
            p = min(k, rows.shape[0] - k)
            if p <= 0:
                break
            np.multiply(rows[:p], w, out=rows[k : k + p])
            k += p
    return out


def _serial_matmul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a @ b`` in row blocks of at most ``_SERIAL_GEMM_MNK`` multiply-adds each.

    OpenBLAS runs such a product on one thread (``interface/gemm.c`` threads
    from ``65536 * GEMM_MULTITHREAD_THRESHOLD``, default 4, multiply-adds).
    On a busy 2-core machine a (1000, 120) @ (120, 30) product took 5-16 ms
    in one threaded call, 3 ms by einsum and 0.4 ms in single-threaded blocks.
    """
    out = np.empty((a.shape[0], b.shape[1]))
    rows = max(1, _SERIAL_GEMM_MNK // max(1, a.shape[1] * b.shape[1]))
    for lo in range(0, a.shape[0], rows):
        np.matmul(a[lo : lo + rows], b, out=out[lo : lo + rows])
    return out


def _snap_ends(out: np.ndarray, t: np.ndarray, start: np.ndarray, end: np.ndarray) -> np.ndarray:
    """Make frames at t == 0 and t == 1 bit-identical to the inputs."""
    out[t == 0.0] = start
    out[t == 1.0] = end
    return out


def _triangles(n_vertices: int, closed: bool) -> np.ndarray:
    """(n, 3) vertex indices ``(k - 1, k, k + 1)``: every vertex if closed, interior ones if open."""
    k = np.arange(n_vertices) if closed else np.arange(1, n_vertices - 1)
    return np.column_stack([(k - 1) % n_vertices, k, (k + 1) % n_vertices])


def _consistent_polar(A: np.ndarray, live: np.ndarray, n_chain: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Rotation angles and stretches ``A = R(theta) S`` chosen consistently.

    2D closed form theta = atan2(A21 - A12, A11 + A22).  For det A < 0 both
    theta and theta + pi give a symmetric S; take the one closer to the
    circular mean rho of the orientation-preserving triangles, then unwrap
    along the triangle sequence (Baxter et al. 2008).  A triangle that is
    flat in the target (``|det A|`` below ``_FLAT_DET`` relative to
    ``|A|^2 / 2``) neither counts towards rho nor flips: the sign of its
    determinant is rounding.
    """
    theta = np.arctan2(A[:, 1, 0] - A[:, 0, 1], A[:, 0, 0] + A[:, 1, 1])
    det = A[:, 0, 0] * A[:, 1, 1] - A[:, 0, 1] * A[:, 1, 0]
    # det relative to |A|^2 / 2 (1 for a similarity): a target triangle that is
    # collinear gives 0 +- rounding, and its sign must not decide anything.
    det_rel = det / np.maximum(0.5 * np.einsum("nij,nij->n", A, A), np.finfo(np.float64).tiny)
    ref = np.exp(1j * theta[live & (det_rel > _FLAT_DET)]).sum()
    rho = float(np.angle(ref)) if abs(ref) > 0.0 else 0.0
    alt = theta + np.pi
    take_alt = live & (det_rel < -_FLAT_DET) & (np.abs(_wrap(alt - rho)) < np.abs(_wrap(theta - rho)))
    theta = np.where(take_alt, alt, theta)
    theta = rho + _wrap(theta - rho)
    # The sweep runs along the frame's own triangles; extra (filling) triangles
    # stay within pi of the reference.
    idx = np.flatnonzero(live[:n_chain] if n_chain is not None else live)
    for prev, k in zip(idx[:-1], idx[1:]):  # set-up only; a handful of triangles
        theta[k] += 2.0 * np.pi * np.round((theta[prev] - theta[k]) / (2.0 * np.pi))
    c, s = np.cos(theta), np.sin(theta)
    rot_t = np.stack([np.stack([c, s], -1), np.stack([-s, c], -1)], -2)  # R(theta)^T
    S = rot_t @ A
    theta = np.where(live, theta, 0.0)
    S[~live] = np.eye(2)
    return theta, S


class FrameInterpolator:
    """As-rigid-as-possible interpolation between two frame polygons.

    Each frame vertex ``k`` owns the triangle ``(v[k-1], v[k], v[k+1])``
    (interior vertices only for an open polyline).  Its affine map
    ``A = M_Q M_P^-1`` is split as ``A = R(theta) S`` and interpolated as
    ``A(t) = R(t theta)((1 - t) I + t S)``; the vertices minimise
    ``sum_T w_T ||V_T G_T - A_T(t)||_F^2`` (Alexa et al. 2000) and the vertex
    centroid moves linearly.  An open frame with two vertices is one edge
    whose length and direction are interpolated intrinsically.

    Parameters
    ----------
    P, Q : (K, 2) array_like
        Source and target frame vertices, vertex k of P matching vertex k of Q.
        ``K >= 3`` if closed, ``K >= 2`` if open.
    closed : bool
        Whether the frame is a polygon (True) or a polyline.
    fill_triangles : (m, 3) array_like of int, keyword-only
        Extra triangles over the frame vertices, e.g. a triangulation of the
        source frame polygon's interior.  The paper's per-vertex triangles
        only glue a frame of a few vertices together; triangles spanning the
        interior keep a finer frame rigid as a whole (Alexa et al. 2000 use
        only those).
    collinear_rel : float, keyword-only
        A source triangle with ``|det M_P| <= collinear_rel |Pa - Pb| |Pc - Pb|``
        is weighted out (``w_T = 0``); its inverse would blow up.  If the
        system is still ill-conditioned the threshold is raised step by step
        (1e-4 ... 1e-1) before falling back to the linear blend.

    Attributes
    ----------
    theta_rad : (n_triangles,) ndarray
        Consistent rotation angle of each triangle's map (0 if weighted out).
    weights : (n_triangles,) ndarray
        ``w_T``: 1, or 0 for (nearly) collinear source triangles.
    fallback : bool
        True if the reduced system was not SPD or had condition number above
        1e12 for every threshold (e.g. all frame points collinear, or weighted-out
        triangles leave the frame disconnected); frames are then the linear blend.

    Notes
    -----
    Calling with a (T,) array returns (T, K, 2); a scalar t returns (K, 2).
    t = 0 and t = 1 return P and Q exactly.

    References
    ----------
    Alexa, Cohen-Or & Levin 2000, As-rigid-as-possible shape interpolation.
    Baxter, Barla & Anjyo 2008, Rigid shape interpolation using normal equations.
    Yang & Feng 2009, §3.3.2 Step 1.
    """

    def __init__(
        self,
        P: ArrayLike,
        Q: ArrayLike,
        closed: bool = True,
        *,
        collinear_rel: float = 1e-6,
        fill_triangles: ArrayLike | None = None,
    ) -> None:
        min_k = 3 if closed else 2
        self._P = _as_points(P, "P", min_k)
        self._Q = _as_points(Q, "Q", min_k)
        if self._P.shape != self._Q.shape:
            raise InvalidShapeError(f"P and Q must have the same shape, got {self._P.shape} and {self._Q.shape}")
        self.closed = bool(closed)
        n = self._P.shape[0]
        self._c_P = self._P.mean(axis=0)
        self._c_Q = self._Q.mean(axis=0)
        tri = _triangles(n, self.closed)
        self._n_chain = tri.shape[0]
        if fill_triangles is not None and tri.shape[0]:
            extra = np.asarray(fill_triangles, dtype=np.intp).reshape(-1, 3)
            if extra.size and (extra.min() < 0 or extra.max() >= n):
                raise InvalidShapeError(f"fill_triangles must index the {n} frame vertices")
            tri = np.vstack([tri, extra])
        self._n_vertices = n
        self.fallback = False
        if tri.shape[0] == 0:
            self.theta_rad = np.zeros(0)
            self.weights = np.zeros(0)
            self._init_edge()
        else:
            self._init_arap(tri, collinear_rel)
        self.theta_rad.setflags(write=False)
        self.weights.setflags(write=False)

    def _init_arap(self, tri: np.ndarray, collinear_rel: float) -> None:
        self._h_inv = None
        P, Q, n = self._P, self._Q, self._n_vertices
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
            live = (sine > rel) & (det_P != 0.0)
            M_P_inv = adj / np.where(live, det_P, 1.0)[:, None, None]
            M_P_inv[~live] = 0.0
            G_T = _EDGE_SELECT @ M_P_inv
            w = live.astype(np.float64)
            H = np.zeros((n, n))
            np.add.at(H, (tri[:, :, None], tri[:, None, :]), w[:, None, None] * (G_T @ np.swapaxes(G_T, 1, 2)))
            H_red = H[1:, 1:]  # pin vertex 0; translation is restored from the centroid
            try:
                cond = np.linalg.cond(H_red) if np.isfinite(H_red).all() else np.inf
                if cond > _MAX_COND:
                    raise np.linalg.LinAlgError("ill-conditioned")
                self._cho = scipy.linalg.cho_factor(H_red, lower=True)
                # Small, well-conditioned frames are solved with the explicit inverse,
                # folded into the right-hand side map: one product kept on one BLAS
                # thread (_serial_matmul).  BLAS threads woken for these tiny products
                # cost 8 ms per call against 0.1 ms on a busy 2-core machine.
                self._h_inv = (
                    scipy.linalg.cho_solve(self._cho, np.eye(n - 1))
                    if n - 1 <= _SMALL_FRAME and cond < _INVERSE_COND
                    else None
                )
            except np.linalg.LinAlgError:
                continue
            break
        else:
            self.fallback = True
        A = M_Q @ M_P_inv
        self.theta_rad, S = _consistent_polar(A, live, self._n_chain)
        self.weights = w
        if self.fallback:
            return

        # A_T(t) = (1-t)cos(t th) I + (1-t)sin(t th) J + t cos(t th) S + t sin(t th) J S, so
        # B(t) = sum_T w_T S_T^T G_T A_T(t)^T is a fixed linear map of those four coefficients.
        basis = np.stack([np.broadcast_to(np.eye(2), S.shape), np.broadcast_to(_ROT90, S.shape), S, _ROT90 @ S], 1)
        # contrib[n, m, v, k] = sum_j (w G_T)[n, v, j] basis[n, m, k, j]: (n_tri, 4, 3, 2).
        contrib = np.matmul((w[:, None, None] * G_T)[:, None], np.swapaxes(basis, -1, -2))
        rhs_basis = np.zeros((tri.shape[0], 4, n, 2))
        for v in range(3):  # scatter the 3 corners (for K = 3 all triangles share vertices)
            np.add.at(rhs_basis, (np.arange(tri.shape[0]), slice(None), tri[:, v]), contrib[:, :, v])
        self._rhs_basis = rhs_basis[:, :, 1:, :].reshape(tri.shape[0] * 4, (n - 1) * 2)
        if self._h_inv is not None:
            # The explicit inverse folded into the map: one small product per evaluation
            # gives the vertices, with no back-substitution or transposes.
            sol = np.matmul(self._h_inv, rhs_basis[:, :, 1:, :].reshape(-1, n - 1, 2))
            self._sol_basis = sol.reshape(tri.shape[0] * 4, (n - 1) * 2)

    def _init_edge(self) -> None:
        d_P = complex(*(self._P[1] - self._P[0]))
        d_Q = complex(*(self._Q[1] - self._Q[0]))
        self._len = (abs(d_P), abs(d_Q))
        if d_P != 0 and d_Q != 0:
            self._angle0 = float(np.angle(d_P))
            self._dangle = float(_wrap(np.angle(d_Q) - np.angle(d_P)))
        else:
            self._angle0 = float(np.angle(d_P if d_P != 0 else d_Q))
            self._dangle = 0.0

    def __call__(self, ts: ArrayLike) -> np.ndarray:
        """Frame vertices at times ``ts``.

        Parameters
        ----------
        ts : float or (T,) array_like

        Returns
        -------
        (K, 2) or (T, K, 2) ndarray
        """
        t, scalar = _as_times(ts)
        P, Q = self._P, self._Q
        if self.fallback:
            out = (1.0 - t)[:, None, None] * P + t[:, None, None] * Q
        elif self.weights.size == 0:
            out = self._eval_edge(t)
        else:
            out = self._eval_arap(t)
        out = _snap_ends(out, t, P, Q)
        return out[0] if scalar else out

    def _eval_arap(self, t: np.ndarray) -> np.ndarray:
        n, n_t = self._n_vertices, t.shape[0]
        rot = np.empty((n_t, self.theta_rad.shape[0]), dtype=np.complex128)
        rot = _rotations(0.0, self.theta_rad, t, _rotation_factors(self.theta_rad, t, n_t), out=rot)
        cos, sin = rot.real, rot.imag
        u, tc = (1.0 - t)[:, None], t[:, None]
        coef = np.stack([u * cos, u * sin, tc * cos, tc * sin], axis=-1).reshape(n_t, -1)
        out = np.zeros((n_t, n, 2))
        if self._h_inv is not None:
            out[:, 1:, :] = _serial_matmul(coef, self._sol_basis).reshape(n_t, n - 1, 2)
        else:
            rhs = coef @ self._rhs_basis
            rhs = rhs.reshape(n_t, n - 1, 2).transpose(1, 0, 2).reshape(n - 1, 2 * n_t)
            sol = scipy.linalg.cho_solve(self._cho, rhs, check_finite=False)
            out[:, 1:, :] = sol.reshape(n - 1, n_t, 2).transpose(1, 0, 2)
        centre = (1.0 - t)[:, None] * self._c_P + t[:, None] * self._c_Q
        out += (centre - out.mean(axis=1))[:, None, :]
        return out

    def _eval_edge(self, t: np.ndarray) -> np.ndarray:
        length = (1.0 - t) * self._len[0] + t * self._len[1]
        ang = self._angle0 + t * self._dangle
        half = 0.5 * length[:, None] * np.column_stack([np.cos(ang), np.sin(ang)])
        centre = (1.0 - t)[:, None] * self._c_P + t[:, None] * self._c_Q
        return np.stack([centre - half, centre + half], axis=1)
