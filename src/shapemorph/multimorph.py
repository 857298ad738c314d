"""Morphing shapes of several contours: ``morph_shapes(source, target) -> ShapeMorph``.

Pipeline
--------
1. **Contours**: :func:`~shapemorph.correspond.contours.match_contours` pairs
   outer contours with outer contours and holes with the holes of the
   matched outer contour; contours left over vanish into (or appear from) a
   point inside the region that holds them on the other side.
2. **Features**: each contour pair is matched by the single-contour matcher
   (:func:`~shapemorph.correspond.match.match_features`) against the target
   contour brought back by the whole-shape similarity, so that the
   matcher's least-rotation reading of a symmetric part (a dot, a round
   counter) is the least rotation *relative to the whole shape*; holes are
   matched as counter-clockwise copies and turned back at the end.
3. **One frame for the whole shape**: when there is more than one contour,
   each pair's frame polygon gets extra vertices about every
   ``frame_spacing_rel`` (5 %) of the shape's diagonal (long edges are
   split in both aligned contours, which changes neither polygon), and all
   frame vertices, plus one control point per vanishing or appearing group,
   move by *one* as-rigid-as-possible solve (Alexa et al. 2000) on three
   kinds of triangles: each frame polygon's own ``(k - 1, k, k + 1)``
   triangles, as in the single-contour method (Yang & Feng 2009, §3.3.2
   step 1); the Delaunay triangles of the frame points (of the source and
   of the target) that fill the shape, which cover the strokes between a
   hole and its outer contour; and the Delaunay triangles joining different
   contours across empty space (weight ``link_weight``), which keep separate
   parts in place relative to each other.
4. **Features onto the frame**: each pair's features are interpolated
   intrinsically and fitted onto its part of the joint frame
   (:class:`~shapemorph.interpolate.intrinsic.FeatureInterpolator`), exactly
   as a single contour's are.  A vanishing or appearing contour (with its
   holes, if it is an outer one) is its own shape scaled linearly in t to or
   from a point about its control point, turned and scaled with the whole
   shape.

A single contour gets neither extra frame vertices nor Delaunay triangles,
so it morphs as :func:`~shapemorph.morph.morph` does.

Why a joint solve
-----------------
The alternative, one morph per pair composed with a whole-shape motion,
moves each contour *as a whole* with the shape but lets every contour bend
on its own between its few frame vertices: a hole near a thin stroke (the
counters of ``B``, ``8``, ``o``) drifts against the stroke and crosses it.
The joint solve keeps the stroke between a hole and its outer contour
as-rigid-as-possible, because the triangles filling the shape span it.
Measured with 101 frames on the bench pairs of ``../shared/bench/real``
with several contours (2 glyphs, 15 icons) and the 7 pairs of the tests,
frames with a hole outside its outer contour or two parts crossing:

=========================================  ======  =====  =====
variant                                    glyphs  icons  tests
=========================================  ======  =====  =====
each pair's frame on its own               0       325    63
joint frame, paper's frame vertices only   0       331    53
joint frame, extra vertices (the default)  0       100    0
=========================================  ======  =====  =====

The cost: icons whose outer contours differ a lot (a rocket with and
without detached fins) show more self-crossing outer contours (133 frames
against 10) since finer frames follow the poorer correspondences of such
pairs more closely.  The solve is still the paper's step 1 on a bigger
frame: the system matrix does not depend on t (factored once; all t are one
batched back-substitution) and step 2 is reused unchanged.  A small term
pulling every frame vertex toward its linear path (``1e-6`` of the mean
stiffness) fixes the translation ARAP leaves free: the centroid of the
frame vertices moves linearly, and a vertex no triangle reaches follows its
linear path.

The baselines ``method="linear"`` and ``"intrinsic"`` morph each pair on its
own (:class:`~shapemorph.morph.Morph`) and move the control points linearly.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np
import scipy.linalg
import scipy.sparse
import scipy.sparse.linalg
from numpy.typing import ArrayLike
from scipy.spatial import Delaunay

from shapemorph.correspond.contours import (
    ContourCorrespondence,
    ContourMatchParams,
    _centroid,
    
    match_contours,
)
from shapemorph.correspond.match import Correspondence, match_features
from shapemorph.errors import InvalidShapeError
from shapemorph.geometry.nesting import points_in_polygon
from shapemorph.interpolate.intrinsic import FeatureInterpolator
from shapemorph.interpolate.size import area_moments, size_factors
from shapemorph.morph import METHODS, Morph, checked_times
from shapemorph.params import MatchParams
from shapemorph.shape import Shape, as_shape

__all__ = ["ShapeMorph", "morph_shapes"]

_EDGE_SELECT = np.array([[1.0, 0.0], [-1.0, -1.0], [0.0, 1.0]])
_ROT90 = np.array([[0.0, -1.0], [1.0, 0.0]])
_COLLINEAR_REL = 1e-4  # a source triangle flatter than this (sine of its angle) is weighted out
_UNIT_EXPONENT = 64  # inputs beyond 2**64 (or below 2**-64) in size are computed at unit size
_DENSE_JOINT = 400  # joint frames up to this many points are solved with dense matrices
_ANCHOR_REL = 1e-6  # weight of the pull toward the linear path, relative to the mean stiffness


def _wrap(angle: np.ndarray) -> np.ndarray:
    return np.mod(angle + np.pi, 2.0 * np.pi) - np.pi


def _consistent_angles(A: np.ndarray, live: np.ndarray, chains: list[np.ndarray], rho_rad: float) -> np.ndarray:
    """Rotation angles of the polar split ``A = R(theta) S`` of each triangle's map, chosen consistently.

    As in the single-contour frame: for a reflecting map (det A < 0) theta
    and theta + pi both give a symmetric S; take the one nearer the circular
    mean of the chain's orientation-preserving triangles, then unwrap along
    the chain (Baxter et al. 2008).  Each chain is then shifted by whole
    turns to lie within pi of the overall rotation ``rho_rad``, so that all
    contours turn the same way; linking triangles are taken within pi of it.
    """
    theta = np.arctan2(A[:, 1, 0] - A[:, 0, 1], A[:, 0, 0] + A[:, 1, 1])
    det = A[:, 0, 0] * A[:, 1, 1] - A[:, 0, 1] * A[:, 1, 0]
    ref = np.full(theta.shape, rho_rad)
    for chain in chains:
        proper = chain[live[chain] & (det[chain] > 0.0)]
        mean = np.exp(1j * theta[proper]).sum()
        ref[chain] = float(np.angle(mean)) if abs(mean) > 0.0 else rho_rad
    alt = theta + np.pi
    theta = np.where((det < 0.0) & (np.abs(_wrap(alt - ref)) < np.abs(_wrap(theta - ref))), alt, theta)
    theta = ref + _wrap(theta - ref)
    for chain in chains:
        k = chain[live[chain]]
        if k.size:
            th = theta[k[0]] + np.concatenate([[0.0], np.cumsum(_wrap(np.diff(theta[k])))])
            theta[k] = th + 2.0 * np.pi * np.round((rho_rad - th.mean()) / (2.0 * np.pi))
    return np.where(live, theta, 0.0)


class _JointFrame:
    """As-rigid-as-possible interpolation of a set of points on given triangles.

    Parameters
    ----------
    P, Q : (n, 2) ndarray
        Source and target positions.
    triangles : (m, 3) ndarray of int
    weights : (m,) ndarray
    chains : list of (k,) ndarray of int
        Runs of consecutive triangles (one frame polygon each) along which
        rotation angles are unwrapped.
    rho_rad : float
        Overall rotation; every angle is taken within pi of it (least motion).
    """

    def __init__(self, P, Q, triangles, weights, chains, rho_rad: float) -> None:
        self._P, self._Q = P, Q
        n = P.shape[0]
        a, b, c = triangles.T
        M_P = np.stack([P[a] - P[b], P[c] - P[b]], axis=-1)
        M_Q = np.stack([Q[a] - Q[b], Q[c] - Q[b]], axis=-1)
        det = M_P[:, 0, 0] * M_P[:, 1, 1] - M_P[:, 0, 1] * M_P[:, 1, 0]
        arm = np.hypot(*(P[a] - P[b]).T) * np.hypot(*(P[c] - P[b]).T)
        live = np.abs(det) > _COLLINEAR_REL * np.maximum(arm, 1e-300)
        adj = np.stack(
            [np.stack([M_P[:, 1, 1], -M_P[:, 0, 1]], -1), np.stack([-M_P[:, 1, 0], M_P[:, 0, 0]], -1)], -2
        )
        inv = adj / np.where(live, det, 1.0)[:, None, None]
        inv[~live] = 0.0
        G = _EDGE_SELECT @ inv  # (m, 3, 2)
        w = np.where(live, weights, 0.0)
        A = M_Q @ inv
        theta = _consistent_angles(A, live, chains, rho_rad)
        cos, sin = np.cos(theta), np.sin(theta)
        rot_t = np.stack([np.stack([cos, sin], -1), np.stack([-sin, cos], -1)], -2)
        S = rot_t @ A
        S[~live] = np.eye(2)
        self.theta_rad = theta

        m = triangles.shape[0]
        # H = sum_T w_T G_T G_T^T scattered over the triangles' vertices.
        local = w[:, None, None] * (G @ np.swapaxes(G, 1, 2))  # (m, 3, 3)
        rows = np.broadcast_to(triangles[:, :, None], local.shape).ravel()
        cols = np.broadcast_to(triangles[:, None, :], local.shape).ravel()
        H = scipy.sparse.coo_matrix((local.ravel(), (rows, cols)), shape=(n, n)).tocsc()
        self._eps = _ANCHOR_REL * max(float(H.diagonal().sum()) / n, 1e-300)
        H = H + self._eps * scipy.sparse.identity(n, format="csc")
        # B(t) = sum_T w_T G_T A_T(t)^T with A_T(t) = sum_m coef_m(t) basis_m: precompute each term.
        eye = np.broadcast_to(np.eye(2), S.shape)
        basis = np.stack([eye, np.broadcast_to(_ROT90, S.shape), S, _ROT90 @ S], 1)  # (m, 4, 2, 2)
        contrib = np.einsum("tvj,tmkj->tmvk", w[:, None, None] * G, basis)  # (m, 4, 3, 2)
        # As a sparse (4 m, 2 n) map from the coefficients to the right-hand side: a dense
        # one grows with the square of the frame (several GB for a few hundred contours).
        r = (4 * np.arange(m)[:, None, None, None] + np.arange(4)[None, :, None, None]) + np.zeros((1, 1, 3, 2), int)
        c = 2 * triangles[:, None, :, None] + np.arange(2)[None, None, None, :] + np.zeros((1, 4, 1, 1), int)
        rhs_map = scipy.sparse.coo_matrix((contrib.ravel(), (r.ravel(), c.ravel())), shape=(4 * m, 2 * n)).tocsr()
        if n <= _DENSE_JOINT:
            self._cho = scipy.linalg.cho_factor(H.toarray(), lower=True)
            self._lu = None
            self._rhs_basis = rhs_map.toarray()
        else:
            self._cho = None
            self._lu = scipy.sparse.linalg.splu(H)
            self._rhs_basis = rhs_map.T.tocsr()  # (2 n, 4 m): applied to the coefficients' transpose

    def __call__(self, t: np.ndarray) -> np.ndarray:
        n, n_t = self._P.shape[0], t.shape[0]
        ang = t[:, None] * self.theta_rad[None, :]
        u = (1.0 - t)[:, None]
        coef = np.stack([u * np.cos(ang), u * np.sin(ang), t[:, None] * np.cos(ang), t[:, None] * np.sin(ang)], -1)
        lin = (1.0 - t)[:, None, None] * self._P + t[:, None, None] * self._Q
        if self._lu is None:
            rhs = (coef.reshape(n_t, -1) @ self._rhs_basis).reshape(n_t, n, 2) + self._eps * lin
            sol = scipy.linalg.cho_solve(self._cho, rhs.transpose(1, 0, 2).reshape(n, 2 * n_t), check_finite=False)
        else:
            rhs = (self._rhs_basis @ coef.reshape(n_t, -1).T).reshape(n, 2, n_t)  # (n, 2, T)
            rhs += self._eps * lin.transpose(1, 2, 0)
            sol = self._lu.solve(rhs.transpose(0, 2, 1).reshape(n, 2 * n_t))
        out = sol.reshape(n, n_t, 2).transpose(1, 0, 2)
        out[t == 0.0] = self._P
        out[t == 1.0] = self._Q
        return out


def _refine_frame(
    source: np.ndarray, target: np.ndarray, anchors: np.ndarray, spacing: tuple[float, float]
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Aligned contours with extra frame vertices, at most about ``spacing`` apart.

    Edges longer than half the spacing (source or target side) are split
    evenly in both contours, which leaves both polygons unchanged; then, along
    each feature, the vertex where the (mean relative) arc length passes
    each multiple of the spacing becomes a frame vertex too.  The original
    anchors stay frame vertices.
    """
    s_sp, t_sp = spacing
    e_s = np.linalg.norm(np.roll(source, -1, axis=0) - source, axis=1) / s_sp
    e_t = np.linalg.norm(np.roll(target, -1, axis=0) - target, axis=1) / t_sp
    n_split = np.maximum(1, np.ceil(2.0 * np.maximum(e_s, e_t)).astype(np.intp))
    first = np.concatenate([[0], np.cumsum(n_split)[:-1]])
    edge = np.repeat(np.arange(source.shape[0]), n_split)
    frac = (np.arange(edge.size) - first[edge]) / n_split[edge]
    nxt = (edge + 1) % source.shape[0]
    src = source[edge] + frac[:, None] * (source[nxt] - source[edge])
    tgt = target[edge] + frac[:, None] * (target[nxt] - target[edge])
    old = first[np.asarray(anchors)]
    step = 0.5 * (np.linalg.norm(np.roll(src, -1, axis=0) - src, axis=1) / s_sp
                  + np.linalg.norm(np.roll(tgt, -1, axis=0) - tgt, axis=1) / t_sp)
    cum = np.concatenate([[0.0], np.cumsum(step)])  # cum[i]: length up to vertex i; cum[-1] closes the loop
    bounds = np.append(old, src.shape[0])  # anchors[0] == 0: the last feature ends at the loop's end
    keep = [old]
    for a, b in zip(bounds[:-1], bounds[1:]):
        idx = np.arange(a + 1, b)
        level = np.floor(cum[idx] - cum[a])
        new = idx[(level > np.concatenate([[0.0], level[:-1]])) & (cum[b] - cum[idx] > 0.5)]
        keep.append(new)
    frame = np.unique(np.concatenate(keep))
    for arr in (src, tgt, frame):
        arr.setflags(write=False)
    return src, tgt, frame


def _linking_triangles(points: np.ndarray, owner: np.ndarray, shape: Shape) -> tuple[np.ndarray, np.ndarray]:
    """Delaunay triangles of ``points`` that fill the shape or join different contours.

    Returns the triangles and whether each lies inside the shape's filled
    region (its centroid does, by the even-odd rule over all contours);
    triangles with all corners on one contour and outside it are dropped.
    """
    empty = np.zeros((0, 3), dtype=np.intp), np.zeros(0, dtype=bool)
    if points.shape[0] < 3:
        return empty
    # Sorted first: with co-circular points the triangulation then depends on the
    # point set only, not on the order of the contours.
    order = np.lexsort((points[:, 1], points[:, 0]))
    try:
        tri = order[Delaunay(points[order]).simplices].astype(np.intp)
    except Exception:  # all points collinear (qhull refuses): nothing to link
        return empty
    o = owner[tri]
    mixed = ~((o[:, 0] == o[:, 1]) & (o[:, 1] == o[:, 2]))
    centre = points[tri].mean(axis=1)
    filled = np.zeros(len(tri), dtype=bool)
    for ring in shape.contours:
        filled ^= points_in_polygon(centre, ring)
    keep = mixed | filled
    return tri[keep], filled[keep]


def _map_target(corr: Correspondence, sim) -> Correspondence:
    """The correspondence with its target (and aligned target) mapped by ``sim``."""
    al = corr.alignment
    aligned = np.ascontiguousarray(sim.apply(al.target))
    aligned.setflags(write=False)
    target = corr.target.with_points(sim.apply(corr.target.points))
    return replace(corr, target=target, alignment=replace(al, target=aligned))


@dataclass(frozen=True)
class _Group:
    """Contours that vanish or appear together, scaled about one control point."""

    members: tuple[int, ...]  # output contour indices
    vanishes: bool
    centre: np.ndarray  # the group's centroid on its own side
    point: np.ndarray  # where it shrinks into / grows from, on the other side


class ShapeMorph:
    """A morph between two shapes of several contours, evaluated at any t in [0, 1].

    Build it with :func:`morph_shapes`.  ``sm.frames(ts)`` gives, for each t,
    a list of ``(N_c, 2)`` contours in a stable order: contour ``c`` of every
    frame is the same contour, a hole if ``sm.holes[c]``, inside contour
    ``sm.parents[c]``.  Outer contours run counter-clockwise and holes
    clockwise.  At t = 0 the contours with a source contour are that
    contour (with the vertices the alignment inserted) and the ones that
    appear are a single point; at t = 1 likewise with the target.

    Attributes
    ----------
    source, target : Shape
    contours : ContourCorrespondence
        The contour pairs and the whole-shape similarity.
    correspondences : tuple of (Correspondence or None)
        Feature correspondence of each output contour (None if it vanishes
        or appears).
    method : str
    """

    def __init__(
        self,
        source: Shape,
        target: Shape,
        contours: ContourCorrespondence,
        *,
        method: str = "hierarchical",
        closing: str = "similarity",
        params: MatchParams | None = None,
        link_weight: float = 1.0,
        frame_spacing_rel: float | None = 0.05,
        size_correction: float | None = 0.25,
    ) -> None:
        if method not in METHODS:
            raise ValueError(f"method must be one of {', '.join(METHODS)}; got {method!r}")
        if not link_weight >= 0.0:
            raise ValueError(f"link_weight must be >= 0, got {link_weight}")
        if size_correction is not None and not (np.isfinite(size_correction) and size_correction >= 0.0):
            raise ValueError(f"size_correction must be None or a non-negative number; got {size_correction!r}")
        self.size_correction = float(size_correction) if size_correction and method == "hierarchical" else None
        self._end_areas: tuple[float, float] | None = None
        self._exponent = 0  # frames are scaled by 2**_exponent on the way out (see morph_shapes)
        self.source, self.target, self.contours, self.method = source, target, contours, method
        pairs = contours.pairs
        out_of_source = {p.source: k for k, p in enumerate(pairs) if p.source >= 0}
        out_of_target = {p.target: k for k, p in enumerate(pairs) if p.target >= 0}
        holes, parents = [], []
        for p in pairs:
            shape, idx, lookup = (source, p.source, out_of_source) if p.source >= 0 else (target, p.target, out_of_target)
            holes.append(shape.holes[idx])
            parents.append(lookup[shape.parents[idx]] if shape.holes[idx] else -1)
        self.holes: tuple[bool, ...] = tuple(holes)
        self.parents: tuple[int, ...] = tuple(parents)

        corrs: list[Correspondence | None] = []
        sim = contours.similarity
        for p in pairs:
            if p.source >= 0 and p.target >= 0:
                flip = source.holes[p.source]
                P, Q = source.contours[p.source], target.contours[p.target]
                # Matched against the target brought back by the whole-shape similarity, so that
                # the matcher's least-rotation reading of a symmetric part (a dot, a round
                # counter) is the least rotation *relative to the whole shape*.
                corr = match_features(P[::-1] if flip else P, sim.inverse(Q[::-1] if flip else Q), params=params)
                corrs.append(_map_target(corr, sim))
            else:
                corrs.append(None)
        self.correspondences: tuple[Correspondence | None, ...] = tuple(corrs)
        self._groups = self._make_groups()
        self._rotation_rad, self._scale = sim.rotation_rad, sim.scale
        self._aligned: dict[int, tuple[np.ndarray, np.ndarray]] = {
            k: (c.alignment.source, c.alignment.target) for k, c in enumerate(corrs) if c is not None
        }
        if method == "hierarchical":
            self._build_joint(closing, link_weight, frame_spacing_rel)
        else:
            self._morphs = [Morph(c, method=method, closing=closing) if c is not None else None for c in corrs]

    # -- set-up -------------------------------------------------------------------
    def _make_groups(self) -> list[_Group]:
        groups = []
        pairs = self.contours.pairs
        for k, p in enumerate(pairs):
            if p.source >= 0 and p.target >= 0:
                continue
            vanishes = p.target < 0
            shape, idx = (self.source, p.source) if vanishes else (self.target, p.target)
            if shape.holes[idx]:
                parent = pairs[self.parents[k]]
                if (parent.target if vanishes else parent.source) < 0:
                    continue  # vanishes (appears) with its outer contour
                members = (k,)
            else:
                members = (k,) + tuple(q for q in range(len(pairs)) if self.parents[q] == k)
            groups.append(_Group(members, vanishes, _centroid(shape.contours[idx]), np.array(p.point)))
        return groups

    def _contour_points(self, k: int, side: str) -> np.ndarray:
        p = self.contours.pairs[k]
        return self.source.contours[p.source] if side == "source" else self.target.contours[p.target]

    def _build_joint(self, closing: str, link_weight: float, spacing_rel: float | None) -> None:
        P_parts, Q_parts, owner, tris = [], [], [], []
        self._slices: dict[int, slice] = {}
        self._features: dict[int, FeatureInterpolator] = {}
        linked = len(self.contours.pairs) > 1
        spacing = None
        if linked and spacing_rel is not None:
            spacing = (spacing_rel * self.source.diagonal, spacing_rel * self.target.diagonal)
        start = 0
        for k, corr in enumerate(self.correspondences):
            if corr is None:
                continue
            al = corr.alignment
            src, tgt, anchors = al.source, al.target, al.anchors
            if spacing is not None:
                src, tgt, anchors = _refine_frame(src, tgt, anchors, spacing)
            self._aligned[k] = (src, tgt)
            fp, fq = src[anchors], tgt[anchors]
            K = fp.shape[0]
            P_parts.append(fp)
            Q_parts.append(fq)
            owner.append(np.full(K, k))
            i = np.arange(K)
            tris.append(np.column_stack([(i - 1) % K, i, (i + 1) % K]) + start)
            self._slices[k] = slice(start, start + K)
            self._features[k] = FeatureInterpolator(src, tgt, anchors, True, closing=closing)
            start += K
        self._group_vertex: dict[int, int] = {}
        for g_idx, g in enumerate(self._groups):
            src, tgt = (g.centre, g.point) if g.vanishes else (g.point, g.centre)
            P_parts.append(src[None])
            Q_parts.append(tgt[None])
            owner.append(np.array([len(self.contours.pairs) + g_idx]))
            self._group_vertex[g_idx] = start
            start += 1
        P, Q = np.vstack(P_parts), np.vstack(Q_parts)
        owner_arr = np.concatenate(owner)
        own = np.vstack(tris) if tris else np.zeros((0, 3), dtype=np.intp)
        chains, offset = [], 0
        for t in tris:
            chains.append(np.arange(offset, offset + len(t)))
            offset += len(t)
        tri_s, in_s = _linking_triangles(P, owner_arr, self.source)
        tri_t, in_t = _linking_triangles(Q, owner_arr, self.target)
        links, first = np.unique(np.sort(np.vstack([tri_s, tri_t]), axis=1), axis=0, return_index=True)
        filled = np.concatenate([in_s, in_t])[first]
        triangles = np.vstack([own, links]).astype(np.intp)
        weights = np.concatenate([np.ones(len(own)), np.where(filled, 1.0, float(link_weight))])
        self._joint = _JointFrame(P, Q, triangles, weights, chains, self._rotation_rad)

    # -- evaluation ---------------------------------------------------------------
    @property
    def n_contours(self) -> int:
        """Contours per frame."""
        return len(self.contours.pairs)

    @property
    def main_pair(self) -> int:
        """Output index of the matched pair of outer contours with the largest source area (-1: none)."""
        best, best_area = -1, -1.0
        areas = self.source.areas
        for k, corr in enumerate(self.correspondences):
            if corr is not None and not self.holes[k]:
                area = float(areas[self.contours.pairs[k].source])
                if area > best_area:
                    best, best_area = k, area
        return best

    @property
    def contour_pairs(self) -> list[tuple[int, int]]:
        """``(source, target)`` contour index of each output contour, ``-1`` where there is none."""
        return self.contours.index_pairs

    def frames(self, ts: ArrayLike) -> list[list[np.ndarray]]:
        """Frames at many times at once.

        Parameters
        ----------
        ts : (T,) array_like
            Times in [0, 1].

        Returns
        -------
        list of T lists of (N_c, 2) ndarray
        """
        ts = checked_times(ts)
        if ts.size == 0:
            return []
        per_contour = self._contour_frames(ts)
        if self.size_correction is not None and ts.size:
            self._correct_size(per_contour, ts)
        if self._exponent:
            for f in per_contour.values():
                np.ldexp(f, self._exponent, out=f)
        return [[np.ascontiguousarray(per_contour[k][i]) for k in range(self.n_contours)] for i in range(ts.size)]

    def _contour_frames(self, ts: np.ndarray) -> dict[int, np.ndarray]:
        """Frames ``(T, N_c, 2)`` of every output contour, before the size correction."""
        per_contour: dict[int, np.ndarray] = {}
        if self.method == "hierarchical":
            V = self._joint(ts)
            for k, sl in self._slices.items():
                per_contour[k] = self._features[k](ts, V[:, sl])
            paths = {g: V[:, v] for g, v in self._group_vertex.items()}
        else:
            for k, m in enumerate(self._morphs):
                if m is not None:
                    per_contour[k] = m.frames(ts)
            paths = {}
            for g_idx, g in enumerate(self._groups):
                a, b = (g.centre, g.point) if g.vanishes else (g.point, g.centre)
                paths[g_idx] = (1.0 - ts)[:, None] * a + ts[:, None] * b
        for k, (src, tgt) in self._aligned.items():
            f = per_contour[k]
            f[ts == 0.0] = src
            f[ts == 1.0] = tgt
            if self.holes[k]:
                per_contour[k] = f[:, ::-1]
        for g_idx, g in enumerate(self._groups):
            per_contour.update(self._group_frames(g, paths[g_idx], ts))
        return per_contour

    def _correct_size(self, per_contour: dict[int, np.ndarray], ts: np.ndarray) -> None:
        """Scale every frame, all contours together, so its area follows the reference (in place)."""
        if self._end_areas is None:
            ends = self._contour_frames(np.array([0.0, 1.0]))
            totals = sum(area_moments(f)[0] for f in ends.values())
            self._end_areas = (0.5 * float(totals[0]), 0.5 * float(totals[1]))
        twice_area = np.zeros(ts.size)
        moments = np.zeros((ts.size, 2))
        for f in per_contour.values():
            a, m = area_moments(f)
            twice_area += a
            moments += m
        fallback = np.mean([f.mean(axis=1) for f in per_contour.values()], axis=0)
        k, c = size_factors(twice_area, moments, ts, *self._end_areas, self.size_correction, fallback)
        shift = (c * (1.0 - k)[:, None])[:, None, :]
        for f in per_contour.values():
            f *= k[:, None, None]
            f += shift

    def _group_frames(self, g: _Group, path: np.ndarray, ts: np.ndarray) -> dict[int, np.ndarray]:
        """Contours of a vanishing (appearing) group: scaled to (from) zero about the moving control point."""
        phi, s = self._rotation_rad, self._scale
        if g.vanishes:
            grow = 1.0 - ts
            ang = ts * phi
            lam = (1.0 - ts) + ts * s
        else:
            grow = ts.copy()
            ang = -(1.0 - ts) * phi
            lam = ts + (1.0 - ts) / s
        grow[ts == (1.0 if g.vanishes else 0.0)] = 0.0
        factor = (grow * lam)[:, None, None]
        c, sn = np.cos(ang), np.sin(ang)
        R = np.stack([np.stack([c, -sn], -1), np.stack([sn, c], -1)], -2)  # (T, 2, 2)
        out = {}
        side = "source" if g.vanishes else "target"
        at_full_size = ts == (0.0 if g.vanishes else 1.0)
        for k in g.members:
            own = self._contour_points(k, side)
            out[k] = path[:, None, :] + factor * np.einsum("tij,nj->tni", R, own - g.centre)
            out[k][at_full_size] = own  # exactly the input contour at its end, whatever the rounding
        return out

    def __call__(self, t: float) -> list[np.ndarray]:
        """One frame: a list of ``(N_c, 2)`` contours."""
        return self.frames(np.array([float(t)]))[0]

    def __repr__(self) -> str:
        n_h = sum(self.holes)
        return f"ShapeMorph(method={self.method!r}, contours={self.n_contours}, holes={n_h})"


def morph_shapes(
    source: "Shape | ArrayLike | Sequence[ArrayLike]",
    target: "Shape | ArrayLike | Sequence[ArrayLike]",
    *,
    method: str = "hierarchical",
    closing: str = "similarity",
    params: MatchParams | None = None,
    contour_pairs: Sequence[tuple[int, int]] | None = None,
    contour_params: ContourMatchParams | None = None,
    link_weight: float = 1.0,
    frame_spacing_rel: float | None = 0.05,
    size_correction: float | None = 0.25,
    **match_options,
) -> ShapeMorph:
    """Morph one shape of several contours (outer contours and holes) into another.

    Parameters
    ----------
    source, target : Shape, ShapeData, (N, 2) array_like or sequence of them
        Converted with :func:`~shapemorph.shape.as_shape` (holes found by
        the even-odd rule when not given).
    method : {"hierarchical", "intrinsic", "linear"}, optional
        Interpolation; the default is Yang & Feng's hierarchical method on a
        frame joining all contours (see the module notes).
    closing : {"similarity", "paper"}, optional
        How features are fitted onto their frame edges.
    params : MatchParams, optional
        Feature matching settings of each contour pair; ``match_options``
        override single fields as in :func:`~shapemorph.morph.morph`.
    contour_pairs : sequence of (int, int), optional
        Contour pairs fixed by the user (``-1``: no partner); the others
        are found by :func:`~shapemorph.correspond.contours.match_contours`.
    contour_params : ContourMatchParams, optional
        Weights of the contour correspondence.
    link_weight : float, optional
        Weight of the triangles linking different contours in the joint
        frame, relative to a frame polygon's own (0: each pair's frame moves
        on its own).
    size_correction : float or None, optional
        Hierarchical method: each frame, all contours together, is scaled
        about its area centroid by at most this fraction of its size so that
        its area (holes subtracted) follows a morph whose linear size changes
        linearly, as :func:`~shapemorph.morph.morph` does for one contour;
        None leaves the frames as the interpolation makes them.

    Returns
    -------
    ShapeMorph
        Shapes larger than 2**64 or smaller than 2**-64 are computed scaled
        by a power of two (exactly; ``sm.source``, ``sm.target`` and
        ``sm.contours`` hold the scaled shapes); frames come back in the
        inputs' units.

    Raises
    ------
    InvalidShapeError
        If a shape is not valid (see :func:`~shapemorph.shape.as_shape`).
    ValueError
        On an unknown method or closing, or invalid ``contour_pairs``.

    Examples
    --------
    >>> import numpy as np, shapemorph
    >>> t = np.linspace(0, 2 * np.pi, 64, endpoint=False)
    >>> circle = np.column_stack([np.cos(t), np.sin(t)])
    >>> sm = morph_shapes([circle, 0.5 * circle], circle)   # a ring into a disc
    >>> sm.holes, sm.contour_pairs
    ((False, True), [(0, 0), (1, -1)])
    """
    if method not in METHODS:
        raise ValueError(f"method must be one of {', '.join(METHODS)}; got {method!r}")
    src = as_shape(source, name="source")
    tgt = as_shape(target, name="target")
    if match_options:
        from shapemorph.correspond.match import _resolve_params

        params = _resolve_params(params, dict(match_options))
    exponent = _unit_exponent(src, tgt)
    if exponent:
        src, tgt = _scaled(src, -exponent), _scaled(tgt, -exponent)
    cc = match_contours(src, tgt, contour_pairs=contour_pairs, params=contour_params)
    sm = ShapeMorph(src, tgt, cc, method=method, closing=closing, params=params, link_weight=link_weight,
                    frame_spacing_rel=frame_spacing_rel, size_correction=size_correction)
    sm._exponent = exponent
    return sm


def _unit_exponent(*shapes: Shape) -> int:
    """``e`` such that the coordinates over ``2**e`` are near unit size; 0 if they already are.

    Squared lengths, areas and correlation energies of shapes near 1e100 or
    1e-100 would overflow or underflow; scaling by a power of two is exact,
    so frames scaled back keep the inputs' coordinates bit for bit.
    """
    largest = max(float(np.abs(c).max()) for shape in shapes for c in shape.contours)
    e = int(np.frexp(largest)[1]) if np.isfinite(largest) and largest > 0.0 else 0
    return e if abs(e) > _UNIT_EXPONENT else 0


def _scaled(shape: Shape, exponent: int) -> Shape:
    """The shape with every coordinate multiplied by ``2**exponent`` (exact)."""
    contours = []
    for c in shape.contours:
        c = np.ldexp(c, exponent)
        c.setflags(write=False)
        contours.append(c)
    return Shape(tuple(contours), shape.holes, shape.parents)
