"""The public entry point: ``morph(source, target) -> Morph``, a callable in t.

The default method is Yang & Feng's two-level hierarchical interpolation:
the frame polygon through the matched feature points moves as-rigid-as-
possible (:class:`~shapemorph.interpolate.frame.FrameInterpolator`), each
feature is interpolated intrinsically in its frame edge's local frame and
fitted gap-free onto the intermediate frame
(:class:`~shapemorph.interpolate.intrinsic.FeatureInterpolator`).  The
baselines ``"linear"`` (vertex-wise) and ``"intrinsic"`` (Sederberg et al.
1993 on the whole contour) use the same alignment, for comparison.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike
from scipy.spatial import Delaunay

from shapemorph.correspond.match import Correspondence, match_features
from shapemorph.geometry.arclength import cumulative_length
from shapemorph.geometry.nesting import points_in_polygon
from shapemorph.geometry.contour import Contour, bounding_box
from shapemorph.interpolate.baselines import IntrinsicContourInterpolator, linear_frames
from shapemorph.interpolate.frame import FrameInterpolator
from shapemorph.interpolate.intrinsic import FeatureInterpolator
from shapemorph.interpolate.size import size_correction as _size_factors
from shapemorph.params import MatchParams

__all__ = ["METHODS", "Morph", "morph"]

METHODS = ("hierarchical", "intrinsic", "linear")
_CLOSINGS = ("similarity", "paper")
_FLAT_TRIANGLE = 1e-6  # twice the area over the longest edge squared, below which a filling triangle is dropped


class Morph:
    """A morph between two aligned contours, evaluated at any t in [0, 1].

    Build it with :func:`morph`.  ``m(t)`` gives one frame as an ``(M, 2)``
    array; ``m.frames(ts)`` gives ``(T, M, 2)`` for many t at once.  Vertex k
    corresponds across all frames; ``m(0)`` is the aligned source and
    ``m(1)`` the aligned target.

    Attributes
    ----------
    correspondence : Correspondence
        Feature points, pairs and the alignment.
    method : str
        ``"hierarchical"``, ``"intrinsic"`` or ``"linear"``.
    closing : str
        Gap closing of the hierarchical method: ``"similarity"`` (default) or
        ``"paper"``.
    frame_anchors : ndarray of int
        Vertices of the frame polygon (indices into the aligned contours): the
        matched feature points, plus, where a feature is longer than
        ``max_feature_rel`` of its contour's length in either shape, aligned
        vertices that split it evenly.  The paper's argument for the frame
        polygon is that it approximates the overall shape; three matched
        points on a smooth icon make a triangle that does not, and the
        features' intrinsic blend then drifts (on the bench's real pairs the
        median area deviation was 0.089 with the matched points alone).
        ``None`` keeps the matched points only, as in the paper.  The frame's
        interior is also triangulated (the Delaunay triangles of the source
        frame inside the source contour, and those of the target frame
        inside the target, so neither end is favoured) and those triangles
        join the as-rigid-as-possible solve, so a finer frame stays rigid as
        a whole: with both, the median area deviation on those pairs is
        0.042 before the size correction and 3.8% of in-between frames
        self-intersect (8.5% with the matched points alone; source
        triangles only: 0.046 and 4.2%).
    size_correction : float or None
        Hierarchical method, closed contours: the largest relative change of
        a frame's linear size by which it is scaled, about its area
        centroid, so that its area follows a morph whose linear size
        changes linearly, ``A_ref(t) = ((1 - t) sqrt(A0) + t sqrt(A1))**2``
        (see :mod:`shapemorph.interpolate.size`).  ``None`` (or 0) leaves the
        frames as the paper's interpolation makes them.
    """

    def __init__(
        self,
        correspondence: Correspondence,
        method: str = "hierarchical",
        closing: str = "similarity",
        max_feature_rel: float | None = 0.1,
        size_correction: float | None = 0.25,
    ):
        if method not in METHODS:
            raise ValueError(f"method must be one of {', '.join(METHODS)}; got {method!r}")
        if closing not in _CLOSINGS:
            raise ValueError(f"closing must be one of {', '.join(_CLOSINGS)}; got {closing!r}")
        self.correspondence = correspondence
        self.method = method
        self.closing = closing
        if size_correction is not None and not (np.isfinite(size_correction) and size_correction >= 0.0):
            raise ValueError(f"size_correction must be None or a non-negative number; got {size_correction!r}")
        self.size_correction = float(size_correction) if size_correction else None
        al = correspondence.alignment
        closed = correspondence.closed
        self._frame = None
        self._features = None
        self._intrinsic = None
        # The interpolators square lengths: they run at unit size (one similarity for both
        # contours, undone in frames()) so coordinates near 1e300 or 1e-300 stay finite.
        (lo_s, hi_s), (lo_t, hi_t) = bounding_box(al.source), bounding_box(al.target)
        lo, hi = np.minimum(lo_s, lo_t), np.maximum(hi_s, hi_t)
        self._centre = 0.5 * lo + 0.5 * hi
        self._scale = float(np.max(hi - lo))
        src, tgt = (al.source - self._centre) / self._scale, (al.target - self._centre) / self._scale
        self._unit = (src, tgt)
        self._end_areas = (_signed_area(src), _signed_area(tgt)) if closed else None
        self.frame_anchors = _frame_anchors(src, tgt, al.anchors, closed, max_feature_rel)
        self.frame_anchors.setflags(write=False)
        if method == "hierarchical":
            fa = self.frame_anchors
            # Inside tests against the input outlines: the same polygons with fewer vertices
            # (aligning only inserts vertices on their edges).
            outline_s = (correspondence.source.points - self._centre) / self._scale
            outline_t = (correspondence.target.points - self._centre) / self._scale
            fill = (
                _union_of_triangles(_filling_triangles(src[fa], outline_s), _filling_triangles(tgt[fa], outline_t))
                if closed
                else None
            )
            self._frame = FrameInterpolator(src[fa], tgt[fa], closed, fill_triangles=fill)
            self._features = FeatureInterpolator(src, tgt, fa, closed, closing=closing)
        elif method == "intrinsic":
            self._intrinsic = IntrinsicContourInterpolator(src, tgt, closed)

    # -- what the morph exposes -------------------------------------------------
    @property
    def closed(self) -> bool:
        """Whether the contours are closed."""
        return self.correspondence.closed

    @property
    def source(self) -> np.ndarray:
        """Aligned source contour, ``(M, 2)``."""
        return self.correspondence.alignment.source

    @property
    def target(self) -> np.ndarray:
        """Aligned target contour, ``(M, 2)``."""
        return self.correspondence.alignment.target

    @property
    def anchors(self) -> np.ndarray:
        """Indices of the matched feature points in the aligned contours."""
        return self.correspondence.alignment.anchors

    @property
    def source_features(self) -> np.ndarray:
        """Detected source feature points (indices into the caller's source points)."""
        return self.correspondence.input_features()[0]

    @property
    def target_features(self) -> np.ndarray:
        """Detected target feature points (indices into the caller's target points)."""
        return self.correspondence.input_features()[1]

    @property
    def pairs(self) -> np.ndarray:
        """Matched pairs ``(i, j)`` as indices into the caller's points."""
        return self.correspondence.input_pairs()

    @property
    def n_vertices(self) -> int:
        """Vertices per frame."""
        return int(self.source.shape[0])

    def frame_polygons(self, ts: ArrayLike) -> np.ndarray:
        """Intermediate frame polygons ``(T, K, 2)`` (linear for the baselines)."""
        ts = np.atleast_1d(np.asarray(ts, dtype=np.float64))
        if self._frame is not None:
            return self._frame(ts) * self._scale + self._centre
        a = self.frame_anchors
        return linear_frames(self._unit[0][a], self._unit[1][a], ts) * self._scale + self._centre

    # -- evaluation -------------------------------------------------------------
    def frames(self, ts: ArrayLike) -> np.ndarray:
        """Frames at many times at once.

        Parameters
        ----------
        ts : (T,) array_like
            Times in [0, 1].

        Returns
        -------
        (T, M, 2) ndarray
        """
        ts = checked_times(ts)
        if ts.size == 0:
            return np.empty((0, self.n_vertices, 2))
        correct = self._frame is not None and self.size_correction is not None and self._end_areas is not None
        moments = None
        if self.method == "linear":
            out = linear_frames(*self._unit, ts)
        elif self.method == "intrinsic":
            out = self._intrinsic(ts)
        else:
            out, _, moments = self._features.evaluate_with_areas(ts, self._frame(ts), areas=correct)
        if correct:
            # Scale about the centroid c by k, folded into the unit -> input mapping.
            k, c = _size_factors(out, ts, *self._end_areas, self.size_correction, moments=moments)
            shift = self._centre + c * ((1.0 - k) * self._scale)[:, None]
            _affine_in_place(out, (k * self._scale)[:, None], (shift[:, 0] + 1j * shift[:, 1])[:, None])
        else:
            _affine_in_place(out, self._scale, complex(self._centre[0], self._centre[1]))
        # Exact ends, whatever rounding the methods do.
        out[ts == 0.0] = self.source
        out[ts == 1.0] = self.target
        return out

    def __call__(self, t: float) -> np.ndarray:
        """One frame, ``(M, 2)``."""
        return self.frames(np.array([float(t)]))[0]

    def __repr__(self) -> str:
        k = self.anchors.size
        return f"Morph(method={self.method!r}, vertices={self.n_vertices}, pairs={k})"


def checked_times(ts: ArrayLike) -> np.ndarray:
    """Times as a ``(T,)`` float64 array; ValueError unless one-dimensional and within [0, 1]."""
    ts = np.atleast_1d(np.asarray(ts, dtype=np.float64))
    if ts.ndim != 1:
        raise ValueError("ts must be a one-dimensional sequence of times")
    if not np.all(np.isfinite(ts)) or ts.size and (ts.min() < 0.0 or ts.max() > 1.0):
        raise ValueError("times must lie in [0, 1]")
    return ts


def _affine_in_place(out: np.ndarray, scale: float | np.ndarray, shift: complex | np.ndarray) -> None:
    """``out = scale * out + shift`` on ``(T, M, 2)`` frames; ``scale`` real, ``shift`` complex (x + iy).

    ``scale`` and ``shift`` are scalars or ``(T, 1)`` arrays (one per frame).
    Frames are large and memory-bound: in place, one pass each, over rows of
    ``2 M`` floats and ``M`` complex numbers rather than with a ``(2,)`` shift
    broadcast over the last axis.
    """
    n_t = out.shape[0]
    if out.flags.c_contiguous:
        rows = out.reshape(n_t, -1)  # a view: the frames are contiguous
        rows *= scale
        z = out.view(np.complex128)[..., 0]
        z += shift
    else:
        out *= np.asarray(scale)[..., None]
        out += np.stack([np.real(shift), np.imag(shift)], axis=-1)


def _signed_area(points: np.ndarray) -> float:
    """Signed shoelace area of a closed contour ``(M, 2)``."""
    x, y = points[:, 0], points[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def _frame_anchors(
    source: np.ndarray, target: np.ndarray, anchors: np.ndarray, closed: bool, max_rel: float | None
) -> np.ndarray:
    """Matched anchors plus even splits of every feature longer than ``max_rel`` of the perimeter."""
    anchors = np.asarray(anchors, dtype=np.int64)
    if max_rel is None:
        return _at_least_three(source, target, anchors) if closed else anchors
    n = source.shape[0]
    u = []
    for P in (source, target):
        s = cumulative_length(P, closed)
        u.append(s / s[-1])
    u_mean = 0.5 * (u[0] + u[1])  # (n + 1,) if closed, else (n,)
    ends = np.append(anchors[1:], anchors[0] + n) if closed else anchors[1:]
    starts = anchors if closed else anchors[:-1]
    # Every feature's unwrapped parameters are a slice of one array (two laps if closed).
    par_all = np.concatenate([u_mean[:n], u_mean[:n] + 1.0]) if closed else u_mean
    # Compared on a 1e-9 grid: evenly spaced vertices often sit exactly where a split
    # falls, and rounding at 1e-16 must not move the split to the next vertex.
    grid_all = None
    extra = []
    for a, b in zip(starts, ends):
        span = max(_span(u[0], a, b, n), _span(u[1], a, b, n))
        pieces = int(np.ceil(span / max_rel - 1e-9))
        if pieces <= 1 or b - a < 2:
            continue
        if grid_all is None:
            grid_all = np.round(par_all, 9)
        lo, hi = par_all[a], par_all[b]
        want = lo + (hi - lo) * np.arange(1, pieces) / pieces
        at = np.searchsorted(grid_all[a : b + 1], np.round(want, 9))
        extra.extend(int(a + i) % n for i in np.clip(at, 1, b - a - 1))
    out = np.unique(np.concatenate([anchors, np.asarray(extra, dtype=np.int64)]))
    if closed:
        # Keep the first matched anchor first so features start where the matching put them.
        out = np.roll(out, -int(np.searchsorted(out, anchors[0])))
        out = _at_least_three(source, target, out)  # two anchors and no split (max_rel >= 0.5)
    return out


def _at_least_three(source: np.ndarray, target: np.ndarray, anchors: np.ndarray) -> np.ndarray:
    """A closed frame needs three vertices: split the longest gaps between fewer anchors.

    Two matched points (two triangles can match so) make a frame of one edge
    traversed twice; the aligned vertex nearest the middle, in arc length, of
    the longest gap is added until there are three.
    """
    n = source.shape[0]
    out = [int(a) for a in anchors]
    if len(out) >= 3 or n < 3:
        return anchors
    u = 0.5 * (cumulative_length(source, True) / cumulative_length(source, True)[-1]
               + cumulative_length(target, True) / cumulative_length(target, True)[-1])
    while len(out) < 3:
        ring = sorted(out) if out else [0]
        starts = np.array(ring)
        ends = np.append(starts[1:], starts[0] + n)
        spans = np.where(ends - starts >= 2, _unwrapped(u, ends, n) - _unwrapped(u, starts, n), -1.0)
        g = int(np.argmax(spans))
        idx = np.arange(starts[g] + 1, ends[g])
        middle = 0.5 * (_unwrapped(u, starts[g : g + 1], n) + _unwrapped(u, ends[g : g + 1], n))
        out.append(int(idx[np.argmin(np.abs(_unwrapped(u, idx, n) - middle))]) % n)
    first = int(anchors[0]) if anchors.size else 0
    out = np.unique(np.asarray(out, dtype=np.int64))
    return np.roll(out, -int(np.searchsorted(out, first)))


def _filling_triangles(frame: np.ndarray, contour: np.ndarray) -> np.ndarray | None:
    """Delaunay triangles of the frame vertices that lie inside the source contour."""
    if frame.shape[0] < 4:
        return None
    try:
        # On a 1e-9 grid (the frame is at unit size): exactly collinear or cocircular frame
        # vertices, common on straight runs, then stay exactly so, and rounding noise in the
        # input cannot switch qhull to another triangulation.
        tri = Delaunay(np.round(frame, 9)).simplices
    except Exception:  # qhull refuses collinear or degenerate point sets
        return None
    # Flat triangles (collinear vertices on a straight run) carry no weight in the solve,
    # and their centroid lies on the outline, where the inside test is a coin toss.
    corners = frame[tri]
    e1, e2 = corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]
    area2 = np.abs(e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0])
    longest = np.max(np.sum((corners - np.roll(corners, 1, axis=1)) ** 2, axis=-1), axis=1)
    tri = tri[area2 > _FLAT_TRIANGLE * longest]
    inside = points_in_polygon(frame[tri].mean(axis=1), contour)
    return tri[inside]


def _union_of_triangles(a: np.ndarray | None, b: np.ndarray | None) -> np.ndarray | None:
    """Triangles of ``a`` and then those of ``b`` not already in ``a`` (whatever their vertex order)."""
    if a is None or b is None or b.size == 0:
        return a if a is not None else b
    both = np.vstack([a, b])
    corners = np.sort(both, axis=1).astype(np.int64)
    n = int(corners.max()) + 1
    # One integer per vertex set: 1-D unique is far faster than unique rows.
    _, first = np.unique((corners[:, 0] * n + corners[:, 1]) * n + corners[:, 2], return_index=True)
    return both[np.sort(first)]


def _span(u: np.ndarray, a: int, b: int, n: int) -> float:
    """Normalised arc length from aligned vertex a to b (b may exceed n for the wrap)."""
    ua = u[a]
    ub = u[b] if b <= n else u[b - n] + 1.0
    if b == n:
        ub = 1.0
    return float(ub - ua)


def _unwrapped(u: np.ndarray, idx: np.ndarray, n: int) -> np.ndarray:
    wrap = idx >= n
    return np.where(wrap, u[np.minimum(idx - n, n)] + 1.0, u[np.minimum(idx, n)])


def morph(
    source: ArrayLike | Contour,
    target: ArrayLike | Contour,
    *,
    method: str = "hierarchical",
    closing: str = "similarity",
    closed: bool = True,
    max_feature_rel: float | None = 0.1,
    size_correction: float | None = 0.25,
    params: MatchParams | None = None,
    **match_options,
) -> Morph:
    """Morph one contour into another.

    Parameters
    ----------
    source, target : (N, 2) array_like or Contour
        Polylines ``(x, y)``; closed ones need not share orientation or start.
    method : {"hierarchical", "intrinsic", "linear"}, optional
        Interpolation; the default is Yang & Feng's hierarchical method.
    closing : {"similarity", "paper"}, optional
        How the hierarchical method fits each feature onto its frame edge.
    closed : bool, optional
        Whether array inputs are closed.
    max_feature_rel : float or None, optional
        Longest feature, as a fraction of the contour length, before the frame
        polygon gets extra vertices to split it (see :class:`Morph`); None
        uses the matched feature points alone, as the paper does.
    size_correction : float or None, optional
        Largest relative change of linear size by which a hierarchical frame
        is scaled so that its area follows the straight blend of the end
        sizes (see :class:`Morph`); None keeps the paper's frames.
    params : MatchParams, optional
        Matching settings; ``match_options`` override single fields
        (``matcher``, ``weights``, ``alpha_max_deg``, ``d_min_rel``, ``smooth``...).

    Returns
    -------
    Morph

    Examples
    --------
    >>> import numpy as np, shapemorph
    >>> square = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)
    >>> m = shapemorph.morph(square, 2 * square[::-1])
    >>> m.frames(np.linspace(0, 1, 5)).shape[0]
    5
    """
    if method not in METHODS:
        raise ValueError(f"method must be one of {', '.join(METHODS)}; got {method!r}")
    corr = match_features(source, target, closed=closed, params=params, **match_options)
    return Morph(
        corr, method=method, closing=closing, max_feature_rel=max_feature_rel, size_correction=size_correction
    )
