"""Steps 2-3: intrinsic interpolation of the features and gap-free reconstruction.

Each feature (the contour between two consecutive anchors) is written in the
local frame of its frame-polygon edge (origin at the edge start, x along the
edge) as edge lengths, the angle of its first edge and its turning angles
(Sederberg et al. 1993).  These are blended linearly (Yang & Feng 2009,
Eq. 8), the feature is closed onto the intermediate frame edge and mapped
back to global coordinates.

All features share one flat edge axis (feature after feature), so evaluation
is vectorised over features and t at once, with per-feature sums as
``np.add.reduceat`` over that axis.  Unlike a padded ``(K, M_max)`` layout its
cost and memory are ``T x N`` however unequal the features are; t is
processed in chunks to bound memory.  Once every edge carries its feature's
closing, one running sum along that axis places all vertices; for evenly
spaced t the edge directions come from complex products (angle addition)
rather than a cos and a sin per (t, edge).

Where the kernels are built, the evaluation with the default closing runs
in compiled code (``src/kernels/frames.c``): one pass per frame instead of a
dozen over (T, E) arrays, the same results to rounding, and each feature
starting exactly on its frame vertex.  (The per-edge set-up had a kernel
too; ``benchmarks/kernel_speed.py`` found it no faster than numpy.)
"""

from __future__ import annotations

import ctypes

import numpy as np
from numpy.typing import ArrayLike

from shapemorph import native
from shapemorph.errors import InvalidShapeError
from shapemorph.interpolate.timegrid import (
    GRID_MIN_TIMES,
    as_points,
    as_times,
    grid_step,
    rotation_factors,
    rotations,
    wrap,
)

__all__ = ["FeatureInterpolator"]

_CLOSINGS = ("paper", "similarity")
_DEGENERATE_REL = 1e-9  # frame edge shorter than this times the feature's arc length
_LOOP_REL = 1e-6  # reconstructed end closer to the start than this times the arc length
_CHUNK_ELEMENTS = 1 << 17  # (frames x edges) per evaluation chunk: bounded memory
_MIN_CHUNK_ROWS = 4  # frames per chunk however long the contour: per-chunk costs amortised ...
_MAX_SCRATCH_ELEMENTS = 1 << 20  # ... unless that makes a chunk's scratch larger than this


_BLEND_CHORD_REL = (0.1, 0.3)  # chord / arc below which the similarity closing fades out


def _similarity_weight(chord_rel: np.ndarray) -> np.ndarray:
    """Weight of the similarity closing against the additive one, by chord / arc length.

    1 above ``_BLEND_CHORD_REL[1]``, 0 below ``_BLEND_CHORD_REL[0]``, a smoothstep
    between: continuous in t because the reconstructed chord is.
    """
    lo, hi = _BLEND_CHORD_REL
    x = np.clip((chord_rel - lo) / (hi - lo), 0.0, 1.0)
    return x * x * (3.0 - 2.0 * x)


def _unit_complex(angle: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """``exp(1j * angle)``, written into ``out`` if given.

    Separate cos and sin are about twice as fast as complex exp.
    """
    if out is None:
        out = np.empty(angle.shape, dtype=np.complex128)
    np.cos(angle, out=out.real)
    np.sin(angle, out=out.imag)
    return out


def _segment_cumsum(values: np.ndarray, starts: np.ndarray, seg: np.ndarray, inclusive: bool) -> np.ndarray:
    """Cumulative sum along the last axis restarting at every segment start."""
    cs = np.cumsum(values, axis=-1)
    base = cs[..., starts] - values[..., starts]
    out = cs - base[..., seg]
    return out if inclusive else out - values


def _edge_scale(lengths: np.ndarray) -> float:
    """The power of two that brings the longest edge into [0.5, 1).

    Scaling by it is exact, and keeps the products of two edges (the turning
    vectors) clear of overflow and underflow whatever the shape's scale.
    """
    return float(np.ldexp(1.0, -np.frexp(lengths.max())[1]))


def _edge_angles(
    edges: np.ndarray,
    starts: np.ndarray,
    seg: np.ndarray,
    tol: np.ndarray,
    lengths: np.ndarray | None = None,
    axes: np.ndarray | None = None,
) -> np.ndarray:
    """Absolute edge angles, unwrapped along each segment.

    ``beta_0 = atan2(e_0)`` and ``beta_i = beta_{i-1} + tau_i`` with the
    turning angle ``tau_i = atan2(e_{i-1} x e_i, e_{i-1} . e_i)`` in (-pi, pi]
    (Sederberg et al. 1993).  Blending these betas linearly is blending the
    turning angles linearly without wrapping.

    A zero edge (length <= ``tol``) repeats the previous non-zero edge of its
    segment, or else the next one, or else the segment's axis: it turns by
    zero.  ``lengths`` defaults to ``np.abs(edges)``; ``axes`` (S,) complex
    are unit x axes, one per segment, that ``beta_0`` is measured from
    (default 1).  Everything is real arithmetic, elementwise, in an order the
    compiled kernel repeats exactly (numpy's complex multiply uses a fused
    multiply-add on some CPUs only).
    """
    if lengths is None:
        lengths = np.abs(edges)
    scale = _edge_scale(lengths)
    x, y = edges.real * scale, edges.imag * scale
    nz = lengths > tol
    if not nz.all():
        n = edges.shape[0]
        pos = np.arange(n)
        prev = np.maximum.accumulate(np.where(nz, pos, -1))
        nxt = np.minimum.accumulate(np.where(nz, pos, n)[::-1])[::-1]
        ok_prev = prev >= starts[seg]
        seg_end = np.append(starts[1:], n)[seg]
        src = np.where(ok_prev, prev, np.where(nxt < seg_end, nxt, -1))
        fx, fy = (1.0, 0.0) if axes is None else (axes.real[seg], axes.imag[seg])
        x = np.where(src >= 0, x[np.maximum(src, 0)], fx)
        y = np.where(src >= 0, y[np.maximum(src, 0)], fy)
    px, py = np.roll(x, 1), np.roll(y, 1)
    turn_x = x * px + y * py
    turn_y = y * px - x * py
    x0, y0 = x[starts], y[starts]
    if axes is None:
        turn_x[starts], turn_y[starts] = x0, y0
    else:
        turn_x[starts] = x0 * axes.real + y0 * axes.imag
        turn_y[starts] = y0 * axes.real - x0 * axes.imag
    return _segment_cumsum(np.arctan2(turn_y, turn_x), starts, seg, inclusive=True)


def _tweak_weights(L1: np.ndarray, L2: np.ndarray, starts: np.ndarray, counts: np.ndarray, seg: np.ndarray) -> np.ndarray:
    """Sederberg et al. 1993 weights ``W_i = max(|L1_i - L2_i|, L_tol)^2`` per segment."""
    diff = np.abs(L1 - L2)
    mean_len = np.add.reduceat(0.5 * (L1 + L2), starts) / counts
    l_tol = np.maximum(1e-4 * np.maximum.reduceat(diff, starts), 1e-6 * mean_len)
    return np.maximum(diff, l_tol[seg]) ** 2


def _length_tweak(
    lengths: np.ndarray,
    unit: np.ndarray,
    weights: np.ndarray,
    target: np.ndarray,
    starts: np.ndarray,
    seg: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Edge-length tweak that closes each segment onto ``target`` (Sederberg et al. 1993).

    Minimises ``sum S_i^2 / W_i`` subject to ``sum (L_i + S_i) e^{i beta_i} = target``;
    the Lagrange solution is ``S_i = W_i (l1 cos beta_i + l2 sin beta_i)`` with
    ``[[sum W c^2, sum W c s], [sum W c s, sum W s^2]] l = E``.  A singular
    2x2 system gets the minimum-norm solution.

    Parameters
    ----------
    lengths, unit : (T, E) ndarrays
        Edge lengths and unit directions ``e^{i beta}`` (complex).
    weights : (E,) ndarray
    target : (T, F) complex ndarray
        Required end point of each segment relative to its start.
    starts, seg : (F,), (E,) int ndarrays
        Segment starts on the edge axis and the segment of each edge.

    Returns
    -------
    new_lengths : (T, E) ndarray
    ok : (T, F) bool ndarray
        False where a length became non-positive or the constraint is not met
        to 1e-9 of the segment size; the caller must close those otherwise.
    """
    c, s = unit.real, unit.imag
    err = target - np.add.reduceat(lengths * unit, starts, axis=-1)
    a = np.add.reduceat(weights * c * c, starts, axis=-1)
    b = np.add.reduceat(weights * c * s, starts, axis=-1)
    d = np.add.reduceat(weights * s * s, starts, axis=-1)
    det = a * d - b * b
    tr = a + d
    regular = det > 1e-12 * tr * tr
    safe_det = np.where(regular, det, 1.0)
    lam_reg = ((d * err.real - b * err.imag) + 1j * (a * err.imag - b * err.real)) / safe_det
    # Rank <= 1: M ~ tr v v^T with v the leading eigenvector; pinv(M) E = v (v . E) / tr.
    v = np.exp(0.5j * np.arctan2(2.0 * b, a - d))
    lam_low = v * (v.real * err.real + v.imag * err.imag) / np.where(tr > 0.0, tr, 1.0)
    lam = np.where(regular, lam_reg, np.where(tr > 0.0, lam_low, 0.0))
    lam_e = lam[..., seg]
    new_lengths = lengths + weights * (lam_e.real * c + lam_e.imag * s)
    size = np.maximum(np.abs(target), np.add.reduceat(lengths, starts, axis=-1))
    resid = np.abs(target - np.add.reduceat(new_lengths * unit, starts, axis=-1))
    ok = (np.minimum.reduceat(new_lengths, starts, axis=-1) > 0.0) & (resid <= 1e-9 * size)
    return new_lengths, ok


class FeatureInterpolator:
    """Intrinsic feature interpolation attached to intermediate frame polygons.

    Parameters
    ----------
    P, Q : (N, 2) array_like
        Aligned source and target contours (vertex k of P matches vertex k of Q).
    anchors : (K,) array_like of int
        Strictly increasing indices of the matched feature points.  Closed:
        feature k runs ``anchors[k] -> anchors[k+1]``, the last one wrapping to
        ``anchors[0]``.  Open: ``anchors[0] == 0`` and ``anchors[-1] == N - 1``.
    closed : bool
    closing : {"similarity", "paper"}
        How an intermediate feature is made to end exactly at its frame edge's
        end ``(l(t), 0)``:

        - ``"similarity"`` (default): apply the similarity about the feature
          start that maps the intrinsic end point onto ``(l(t), 0)``.  Exact
          and continuous in t.  Where the reconstructed chord is short against
          the feature's arc (below 0.3 of it; a frond that goes out and comes
          back), the similarity's ratio swings fast and the closing blends
          smoothly into spreading the end-point error along the arc length
          (fully below 0.1): on the tree -> palm bench pair this took the
          largest frame-to-frame step from 37x to a few times the median.
        - ``"paper"``: Yang & Feng's use of the Sederberg et al. 1993
          edge-length tweak (closed-form Lagrange solution), falling back to
          the similarity for a (t, feature) where a length would turn
          non-positive or the constraint cannot be met.  That switch makes
          features pop between frames: on real pairs a prototype needed the
          fallback in about 9% of (t, feature) cases, which is why it is not
          the default.

    Notes
    -----
    Lengths and turning angles are blended linearly, turning angles without
    wrapping (a sharp left spike blends into a sharp right spike through a
    straight edge, never through a fold); only the first-edge angle takes the
    shortest difference.  A feature whose frame edge is degenerate (its ends
    coincide, e.g. a loop) in P or Q uses the direction of a nearby
    non-degenerate pair of frame vertices as its axis and is closed by
    spreading the end-point error along its arc length; the same additive
    closing is used at any t where a reconstructed end collapses onto its
    start, so no NaN or infinity is produced.

    References
    ----------
    Sederberg, Gao, Wang & Mu 1993, 2-D shape blending: an intrinsic solution
    to the vertex path problem.  Yang & Feng 2009, §3.3.2 Steps 2-3.
    """

    def __init__(
        self,
        P: ArrayLike,
        Q: ArrayLike,
        anchors: ArrayLike,
        closed: bool = True,
        closing: str = "similarity",
    ) -> None:
        if closing not in _CLOSINGS:
            raise InvalidShapeError(f"closing must be one of {_CLOSINGS}, got {closing!r}")
        self.closed = bool(closed)
        self.closing = closing
        P = as_points(P, "P", 3 if closed else 2)
        Q = as_points(Q, "Q", 3 if closed else 2)
        if P.shape != Q.shape:
            raise InvalidShapeError(f"P and Q must have the same shape, got {P.shape} and {Q.shape}")
        n = P.shape[0]
        anchors = self._check_anchors(anchors, n)
        k = anchors.shape[0]
        self._n, self._k = n, k
        self._a0 = int(anchors[0])

        if closed:
            n_edges = n  # edge e runs from vertex anchors[0] + e to the next, mod n
            starts = anchors - anchors[0]
            ia, ib = np.arange(k), (np.arange(k) + 1) % k
        else:
            n_edges = n - 1
            starts = anchors[:-1].copy()
            ia, ib = np.arange(k - 1), np.arange(1, k)
        self._starts = starts
        self._counts = np.diff(np.append(starts, n_edges))
        self._ia, self._ib = ia, ib

        arrays = self._edge_arrays(P, Q, anchors)
        (self._seg, self._L1, self._dL, self._arc1, self._darc, self._w_tweak, self._inc1, self._dinc,
         self._beta1, self._dbeta) = arrays
        for arr in (self._beta1, self._dbeta, self._L1, self._dL, self._arc1, self._darc, self._w_tweak,
                    self._inc1, self._dinc):
            arr.setflags(write=False)
        self._packed: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None  # for the frames kernel

    def _edge_arrays(self, P: np.ndarray, Q: np.ndarray, anchors: np.ndarray) -> tuple[np.ndarray, ...]:
        """Per-edge (and per-feature arc) arrays of ``__init__``; sets the frame axes.

        Returns ``seg, L1, dL, arc1, darc, w_tweak, inc1, dinc, beta1, dbeta``.
        """
        starts, counts = self._starts, self._counts
        seg = np.repeat(np.arange(starts.shape[0]), counts)
        zP = P.view(np.complex128)[:, 0]  # P and Q are C-contiguous copies
        zQ = Q.view(np.complex128)[:, 0]
        if self.closed:
            # order and nxt are rotations: contiguous copies, not gathers.
            rP, rQ = np.roll(zP, -self._a0), np.roll(zQ, -self._a0)
            eP, eQ = np.roll(rP, -1) - rP, np.roll(rQ, -1) - rQ
        else:
            eP, eQ = zP[1:] - zP[:-1], zQ[1:] - zQ[:-1]
        L1, L2 = np.abs(eP), np.abs(eQ)
        arcs = np.stack([np.add.reduceat(L1, starts), np.add.reduceat(L2, starts)])
        uP, uQ = self._set_axes(np.stack([zP[anchors], zQ[anchors]]), arcs)
        arc1, arc2 = arcs
        tol1 = 1e-12 * (arc1 / counts)[seg]
        tol2 = 1e-12 * (arc2 / counts)[seg]
        beta1 = _edge_angles(eP, starts, seg, tol1, L1, uP)
        beta2 = _edge_angles(eQ, starts, seg, tol2, L2, uQ)
        alpha1, alpha2 = beta1[starts], beta2[starts]
        # beta(t) = alpha0(t) + cumsum tau(t), with tau blended unwrapped and alpha0 by shortest difference.
        dbeta = (wrap(alpha2 - alpha1) - alpha2 + alpha1)[seg] + beta2 - beta1
        w_tweak = _tweak_weights(L1, L2, starts, counts, seg)
        # Each edge's share of its feature's arc length (by index if the arc is zero): the
        # additive closing spreads the end-point error along the arc by these increments.
        inc1 = np.where((arc1 > 0)[seg], L1 / np.where(arc1 > 0, arc1, 1.0)[seg], 1.0 / counts[seg])
        inc2 = np.where((arc2 > 0)[seg], L2 / np.where(arc2 > 0, arc2, 1.0)[seg], 1.0 / counts[seg])
        return seg, L1, L2 - L1, arc1, arc2 - arc1, w_tweak, inc1, inc2 - inc1, beta1, dbeta

    def _set_axes(self, frame: np.ndarray, arcs: np.ndarray) -> np.ndarray:
        """Set the features' degenerate flags and frame axes; return their (2, F) unit x axes.

        ``frame`` (2, K) complex holds the frame vertices and ``arcs`` (2, F)
        the features' arc lengths, P's row then Q's.
        """
        ia, ib = self._ia, self._ib
        chords = np.abs(frame[:, ib] - frame[:, ia])
        self._degenerate = np.any(chords <= _DEGENERATE_REL * arcs, axis=0)
        self._axis_i, self._axis_j, self._axis_fixed = self._choose_axes(
            frame[0], frame[1], ia, ib, arcs[0], arcs[1]
        )
        return self._unit_axis(frame)

    def _check_anchors(self, anchors: ArrayLike, n: int) -> np.ndarray:
        a = np.asarray(anchors)
        if a.ndim != 1 or a.size == 0 or not (np.issubdtype(a.dtype, np.integer) or np.all(a == np.round(a))):
            raise InvalidShapeError("anchors must be a non-empty 1-D array of integer indices")
        a = a.astype(np.int64)
        if a[0] < 0 or a[-1] >= n or np.any(np.diff(a) <= 0):
            raise InvalidShapeError(f"anchors must be strictly increasing indices in [0, {n - 1}]")
        if not self.closed and (a.size < 2 or a[0] != 0 or a[-1] != n - 1):
            raise InvalidShapeError("open contours need anchors[0] == 0 and anchors[-1] == N - 1")
        a.setflags(write=False)
        return a

    def _choose_axes(
        self, fP: np.ndarray, fQ: np.ndarray, ia: np.ndarray, ib: np.ndarray, arc1: np.ndarray, arc2: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Frame-vertex pair whose direction is each feature's x axis.

        Normally the feature's own frame edge; for a degenerate edge the
        nearest wider pair ``(a - r, b + s)`` that is non-degenerate in both
        shapes, or a fixed global axis if there is none.
        """
        k = self._k
        ai, aj = ia.copy(), ib.copy()
        fixed = np.zeros(ia.shape[0], dtype=bool)
        for f in np.flatnonzero(self._degenerate):  # set-up only, degenerate features are rare
            best = None
            for spread in range(1, k):
                for r in range(spread + 1):
                    i, j = ia[f] - r, ib[f] + (spread - r)
                    if self.closed:
                        i, j = i % k, j % k
                    elif i < 0 or j >= k:
                        continue
                    tol1 = _DEGENERATE_REL * max(arc1[f], abs(fP[j] - fP[i]))
                    tol2 = _DEGENERATE_REL * max(arc2[f], abs(fQ[j] - fQ[i]))
                    if abs(fP[j] - fP[i]) > tol1 and abs(fQ[j] - fQ[i]) > tol2:
                        best = (i, j)
                        break
                if best is not None:
                    break
            if best is None:
                fixed[f] = True
            else:
                ai[f], aj[f] = best
        return ai, aj, fixed

    def _unit_axis(self, frames: np.ndarray) -> np.ndarray:
        """(T, F) unit complex x axis of each feature's local frame."""
        d = frames[:, self._axis_j] - frames[:, self._axis_i]
        mag = np.abs(d)
        u = np.where(mag > 0.0, d / np.where(mag > 0.0, mag, 1.0), 1.0)
        u[:, self._axis_fixed] = 1.0
        return u

    def __call__(self, ts: ArrayLike, frames: ArrayLike) -> np.ndarray:
        """Reconstructed contours at times ``ts`` on the given frame polygons.

        Parameters
        ----------
        ts : float or (T,) array_like
        frames : (K, 2) or (T, K, 2) array_like
            Intermediate frame vertices, e.g. from ``FrameInterpolator(...)(ts)``.

        Returns
        -------
        (N, 2) or (T, N, 2) ndarray
            Vertex k corresponds to ``P[k]`` / ``Q[k]``; ``out[anchors] == frames``.
        """
        return self._evaluate(ts, frames)[0]

    def _evaluate(self, ts: ArrayLike, frames: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """Contours and, for checking gap-freeness, each feature's reconstructed end point."""
        return self.evaluate_with_areas(ts, frames, areas=False)[:2]

    def evaluate_with_areas(
        self, ts: ArrayLike, frames: ArrayLike, areas: bool = True
    ) -> tuple[np.ndarray, np.ndarray, tuple[np.ndarray, np.ndarray] | None]:
        """Contours, each feature's reconstructed end point and, if asked, the contours' area moments.

        Parameters
        ----------
        ts : float or (T,) array_like
        frames : (K, 2) or (T, K, 2) array_like
            Intermediate frame vertices, as for ``__call__``.
        areas : bool, optional
            Also return the area moments (closed contours only).

        Returns
        -------
        contours : (N, 2) or (T, N, 2) ndarray
            As ``__call__`` returns them.
        ends : (F, 2) or (T, F, 2) ndarray
            Each feature's reconstructed end point (the next frame vertex,
            up to rounding, where the closing succeeded).
        moments : tuple of (T,) and (T, 2) ndarray, or None
            :func:`shapemorph.geometry.contour.area_moments` of the contours,
            summed by the compiled kernel while each frame is in cache; None
            where that kernel does not run (then the caller computes them),
            for open contours, or if ``areas`` is False.
        """
        t, scalar = as_times(ts)
        fr = np.asarray(frames, dtype=np.float64)
        if scalar and fr.ndim == 2:
            fr = fr[None]
        if fr.shape != (t.shape[0], self._k, 2):
            raise InvalidShapeError(f"frames must have shape {(t.shape[0], self._k, 2)}, got {fr.shape}")
        if not np.all(np.isfinite(fr)):
            raise InvalidShapeError("frames contains NaN or infinite coordinates")
        if t.shape[0] == 0:
            empty = (np.zeros(0), np.zeros((0, 2))) if areas and self.closed else None
            return np.empty((0, self._n, 2)), np.empty((0, self._starts.shape[0], 2)), empty
        lib = native.library()
        got = self._evaluate_native(lib, t, fr, areas and self.closed) if lib is not None else None
        if got is not None:
            res, ends_xy, moments = got
            return (res[0], ends_xy[0], moments) if scalar else (res, ends_xy, moments)
        fz = fr[..., 0] + 1j * fr[..., 1]
        n, n_t = self._n, t.shape[0]
        n_edges = self._seg.shape[0]
        out = np.empty((n_t, n), dtype=np.complex128)
        ends = np.empty((n_t, self._starts.shape[0]), dtype=np.complex128)
        # Several frames per chunk amortise per-chunk costs, but not for huge contours,
        # where one frame's scratch is already large.
        floor = _MIN_CHUNK_ROWS if _MIN_CHUNK_ROWS * n_edges <= _MAX_SCRATCH_ELEMENTS else 1
        step = min(n_t, max(floor, _CHUNK_ELEMENTS // n_edges))
        # Scratch well below the output's size: glibc hands larger freed scratch back to the
        # system, and page-faulting it in again on every call cost half the run time.
        step = min(step, max(floor, n_t // 4, _CHUNK_ELEMENTS // (8 * n_edges)))
        # Evenly spaced times (the usual linspace): edge directions by complex products
        # instead of a cos and a sin per (t, edge).
        factors = rotation_factors(self._dbeta, t, step)
        # Scratch reused by every chunk (chunk-sized temporaries allocated afresh cost page
        # faults once the allocator returns them to the system): the [start, edges...] rows
        # and a complex work array whose float view first holds the edge lengths.
        buf = np.empty((step, n_edges + 1), dtype=np.complex128)
        work = np.empty((step, n_edges), dtype=np.complex128)
        for lo in range(0, n_t, step):  # chunks bound memory; each chunk is fully vectorised
            hi = min(lo + step, n_t)
            m = hi - lo
            rotations(self._beta1, self._dbeta, t[lo:hi], factors, out=buf[:m, 1:])
            lengths = work[:m].view(np.float64)[:, :n_edges]
            ends[lo:hi] = self._reconstruct(t[lo:hi], fz[lo:hi], buf[:m], out[lo:hi], lengths, work[:m])
        res = out.view(np.float64).reshape(n_t, n, 2)
        ends_xy = ends.view(np.float64).reshape(n_t, -1, 2)
        return (res[0], ends_xy[0], None) if scalar else (res, ends_xy, None)

    def _evaluate_native(
        self, lib: ctypes.CDLL, t: np.ndarray, fr: np.ndarray, areas: bool
    ) -> tuple[np.ndarray, np.ndarray, tuple[np.ndarray, np.ndarray] | None] | None:
        """Contours ``(T, N, 2)``, ends ``(T, F, 2)`` and area moments from the compiled kernel.

        None where it does not apply: the paper's closing (its length tweak
        stays in numpy), or a build without the kernel.
        """
        fn = getattr(lib, "sm_feature_frames", None)
        if fn is None or self.closing != "similarity":
            return None
        if fn.argtypes is None:
            fn.restype = ctypes.c_int64
            fn.argtypes = [ctypes.c_void_p] * 11  # addresses of arrays checked here
        packed = self._packed
        if packed is None:
            packed = self._packed = self._pack_for_kernel()
        feat, feat_f, edge = packed
        n, n_t, n_feat, n_edges = self._n, t.shape[0], self._starts.shape[0], self._seg.shape[0]
        t = np.ascontiguousarray(t)
        fr = np.ascontiguousarray(fr)
        h = grid_step(t) if n_t >= GRID_MIN_TIMES else None
        if h is not None:
            a = h * self._dbeta
            step_rot = np.empty((n_edges, 2))
            np.cos(a, out=step_rot[:, 0])
            np.sin(a, out=step_rot[:, 1])
        else:
            step_rot = np.empty((1, 2))
        dims = np.array(
            [n, self._k, n_feat, n_edges, self._a0, int(self.closed), n_t, int(h is not None), int(areas)],
            dtype=np.int64,
        )
        out = np.empty((n_t, n, 2))
        ends = np.empty((n_t, n_feat, 2))
        moments = np.empty((n_t, 3)) if areas else np.empty((1, 3))
        scratch = np.empty(4 * n_edges)
        arrays = (dims, feat, feat_f, edge, step_rot, t, fr, out, ends, moments, scratch)
        if fn(*(a.ctypes.data for a in arrays)):
            return None
        return out, ends, ((moments[:, 0], moments[:, 1:]) if areas else None)

    def _pack_for_kernel(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The per-feature and per-edge arrays in the blocks ``sm_feature_frames`` reads."""
        flags = self._axis_fixed.astype(np.int64) | (self._degenerate.astype(np.int64) << 1)
        feat = np.stack([self._starts, self._counts, self._ia, self._ib, self._axis_i, self._axis_j, flags])
        feat = np.ascontiguousarray(feat, dtype=np.int64)
        feat_f = np.ascontiguousarray(np.stack([self._arc1, self._darc]), dtype=np.float64)
        edge = np.ascontiguousarray(
            np.stack([self._L1, self._dL, self._beta1, self._dbeta, self._inc1, self._dinc]), dtype=np.float64
        )
        return feat, feat_f, edge

    def _reconstruct(
        self, t: np.ndarray, fz: np.ndarray, buf: np.ndarray, out: np.ndarray, lengths: np.ndarray, gathered: np.ndarray
    ) -> np.ndarray:
        """Write one chunk of contours into ``out`` (T, N); return each feature's end point (T, F).

        Each edge is mapped by its feature's closing (the similarity times the
        edge, plus the edge's share of the additive shift) before a single
        running sum over all features.  Every closed feature ends on the next
        one's start, so that sum walks from frame vertex to frame vertex and
        needs no per-feature offsets.

        ``buf`` (T, E + 1) holds the unit edge directions in ``[:, 1:]`` on
        entry; it, ``lengths`` (T, E) and ``gathered`` (T, E, complex) are
        overwritten.  ``lengths`` may share memory with ``gathered``: it is
        last read before ``gathered`` is written.
        """
        starts, seg, counts = self._starts, self._seg, self._counts
        tc = t[:, None]
        unit = buf[:, 1:]
        np.multiply(tc, self._dL, out=lengths)
        lengths += self._L1
        v_a, v_b = fz[:, self._ia], fz[:, self._ib]
        axis = self._unit_axis(fz)
        target = np.conj(axis) * (v_b - v_a)  # frame edge end in the local frame: (l(t), 0) normally
        if self.closing == "paper":
            tweaked, ok = _length_tweak(lengths, unit, self._w_tweak, target, starts, seg)
            lengths = np.where(ok[:, seg], tweaked, lengths)
            arc = np.add.reduceat(lengths, starts, axis=-1)
        else:
            arc = self._arc1 + tc * self._darc
        edges = np.multiply(unit, lengths, out=unit)
        end = np.add.reduceat(edges, starts, axis=-1)
        additive = self._degenerate[None, :] | (np.abs(end) <= _LOOP_REL * arc)
        # Similarity about the local origin (exact; ~identity after a successful tweak),
        # or, for loops, the end-point error spread along the arc length.
        ratio = np.where(additive, 1.0, target / np.where(additive, 1.0, end))
        if self.closing == "similarity":
            # A feature whose chord is short against its arc (a frond that goes out and
            # comes back) makes the similarity's ratio swing fast near the ends of the
            # morph; there the closing blends smoothly into the additive spread.
            w = _similarity_weight(np.abs(end) / np.maximum(arc, 1e-300))
            w = np.where(additive, 0.0, w)
        else:
            w = np.where(additive, 0.0, 1.0)
        scale = w * ratio + (1.0 - w)
        shift = (1.0 - w) * (target - end)
        edges *= np.take(axis * scale, seg, axis=1, out=gathered, mode="clip")  # seg is in range
        spread = axis * shift
        for f in np.flatnonzero(np.any(w < 1.0, axis=0)):  # rare: short-chord features and loops
            e0, e1 = starts[f], starts[f] + counts[f]
            edges[:, e0:e1] += spread[:, f, None] * (self._inc1[e0:e1] + tc * self._dinc[e0:e1])
        # Exclusive running sum from the first feature's start: column e of the sum is the
        # start of flat edge e, i.e. contour vertex (anchors[0] + e) % N.
        n, a0 = self._n, self._a0
        buf[:, 0] = v_a[:, 0]
        if self.closed:
            np.cumsum(buf[:, : n - a0], axis=1, out=out[:, a0:])
            if a0:
                buf[:, n - a0] += out[:, n - 1]
                np.cumsum(buf[:, n - a0 : n], axis=1, out=out[:, :a0])
        else:
            np.cumsum(buf[:, : n - 1], axis=1, out=out[:, : n - 1])
            out[:, n - 1] = fz[:, -1]
        return v_a + axis * (scale * end + shift)
