"""The public entry point: ``morph(source, target) -> Morph``, a callable in t.

The pipeline, for shapes of any number of contours (a single contour is the
one-part case):

1. **Contours**: which contour becomes which
   (:func:`~shapemorph.correspond.contours.match_contours`), and the
   whole-shape similarity.
2. **Features**: each contour pair is matched
   (:func:`~shapemorph.correspond.match.match_features`) against its target
   brought back by the whole-shape similarity, and aligned by chord length.
3. **Frame**: one mesh over the frame vertices of every pair
   (:func:`~shapemorph.interpolate.frame.build_frame`), moved
   as-rigid-as-possible (:class:`~shapemorph.interpolate.arap.FrameInterpolator`).
4. **Features onto the frame**: each feature interpolated intrinsically and
   fitted gap-free onto its moving frame edge
   (:class:`~shapemorph.interpolate.intrinsic.FeatureInterpolator`).
5. Contours with no partner grow from or shrink into a point
   (:mod:`~shapemorph.interpolate.appear`); each frame is scaled toward a
   size that changes linearly (:mod:`~shapemorph.interpolate.size`).

The baselines ``"linear"`` (vertex-wise) and ``"intrinsic"`` (Sederberg et
al. 1993 on each whole contour) use the same correspondence.

Why this module is long: it holds :class:`Morph`, the one object a user
keeps, whose set-up joins the steps above and whose ``frames`` chooses
between them; each step's algorithm lives in its own module, and what stays
here is the bookkeeping of rows, units and lazily built parts that they share.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace

import numpy as np
from numpy.typing import ArrayLike

from shapemorph import measures
from shapemorph.correspond.contours import ContourCorrespondence, ContourMatchParams, ContourPair, match_contours
from shapemorph.correspond.match import Correspondence, match_features, prior_width
from shapemorph.correspond.pairs import aligned_parts, aligned_similarity, match_pairs, nesting
from shapemorph.correspond.pins import Pin, merge_contour_pairs, place_pins
from shapemorph.errors import MatchingError
from shapemorph.geometry.contour import Contour, area_centroid, shape_centroid, signed_area
from shapemorph.geometry.intersect import self_crossing
from shapemorph.geometry.unit_frame import UnitFrame
from shapemorph.interpolate.apart import frame_tangles, members_meet
from shapemorph.interpolate.appear import (
    HASTE_PROBES, GroupRows, group_frames, group_rows, least_haste, placed_groups, resized_groups, unmatched_groups,
)
from shapemorph.interpolate.arap import FrameInterpolator
from shapemorph.interpolate.baselines import IntrinsicContourInterpolator, linear_frames
from shapemorph.interpolate.curls import cut_frame_curls
from shapemorph.interpolate.frame import FramePart, build_frame
from shapemorph.interpolate.intrinsic import FeatureInterpolator
from shapemorph.interpolate.placed_frame import PlacedFrame
from shapemorph.interpolate.size import area_moments, size_factors
from shapemorph.interpolate.straight import StraightPaths
from shapemorph.interpolate.untangle import UNTANGLE_PROBES, least_untangling_weight, limbs_shorten, reads_as_poses
from shapemorph.layout import FrameLayout, checked_times
from shapemorph.params import MatchParams, match_params
from shapemorph.shape import Paint, Shape, as_shape

__all__ = ["CLOSINGS", "DEFAULT_METHOD", "METHODS", "REPORT_FRAMES", "FrameLayout", "Morph", "checked_times", "morph"]

METHODS = ("straight", "hierarchical", "intrinsic", "linear")
#: The interpolation :func:`morph` uses when none is named.
DEFAULT_METHOD = "straight"
#: Frames :meth:`Morph.report` measures when not given times: evenly spaced, both ends included.
REPORT_FRAMES = 41
CLOSINGS = ("similarity", "paper")
FRAMES = ("intrinsic", "rigid")


def _affine_in_place(out: np.ndarray, scale: float | np.ndarray, shift: complex | np.ndarray) -> None:
    """``out = scale * out + shift`` on C-contiguous ``(T, M, 2)`` frames; ``scale`` real, ``shift`` complex.

    ``scale`` and ``shift`` are scalars or ``(T, 1)`` arrays (one per frame).
    Frames are large and memory-bound: one pass each, over rows of ``2 M``
    floats and of ``M`` complex numbers.
    """
    out.reshape(out.shape[0], -1)[...] *= scale
    z = out.view(np.complex128)[..., 0]
    z += shift


def _in_frame(shape: Shape, frame: UnitFrame) -> Shape:
    return shape if frame.identity else shape.with_contours([frame.to_unit(c) for c in shape.contours])


def _blend(a: tuple | None, b: tuple | None, t: float) -> tuple | None:
    """Linear blend of two colours; the one given where the other is not."""
    if a is None or b is None:
        return a if b is None else b
    return tuple(float((1.0 - t) * x + t * y) for x, y in zip(a, b))


def _blend_width(a: float | None, b: float | None, t: float) -> float | None:
    if a is None or b is None:
        return a if b is None else b
    return float((1.0 - t) * a + t * b)


class Morph:
    """A morph between two shapes, evaluated at any t in [0, 1].

    Build it with :func:`morph`.  ``m.frames(ts)`` gives ``(T, M, 2)``: every
    contour of every frame, vertex k the same point of the shape in every
    frame; ``m.layout`` says which rows are which contour, and
    ``m.shapes(ts)`` gives each frame as a :class:`~shapemorph.shape.Shape`.
    ``m(0)`` is the aligned source and ``m(1)`` the aligned target; a contour
    that appears is a point at t = 0, one that vanishes a point at t = 1.

    Attributes
    ----------
    source_shape, target_shape : Shape
        The validated inputs.
    contours : ContourCorrespondence
        The contour pairs and the whole-shape similarity.
    correspondences : tuple of (Correspondence or None)
        Feature correspondence of each output contour (None if it appears or vanishes).
    layout : FrameLayout
    method, closing : str
    size_correction : float or None
    frame_anchors : ndarray of int
        Frame vertices, as rows of a frame.
    pins : tuple of Pin
        The pins used, each with the frame row that holds it: ``m(t)[pin.row]``
        is ``pin.source`` at t = 0, ``pin.target`` at t = 1.
    """

    def __init__(
        self,
        source: Shape,
        target: Shape,
        *,
        method: str = DEFAULT_METHOD,
        closing: str = "similarity",
        params: MatchParams | None = None,
        contour_pairs: Sequence[tuple[int, int]] | None = None,
        contour_params: ContourMatchParams | None = None,
        max_feature_rel: float | None = 0.1,
        frame_spacing_rel: float | None = 0.05,
        link_weight: float = 1.0,
        size_correction: float | None = 0.25,
        pins: Sequence | None = None,
        frame: str = "intrinsic",
    ) -> None:
        if frame not in FRAMES:
            raise ValueError(f"frame must be one of {', '.join(FRAMES)}; got {frame!r}")
        if method not in METHODS:
            raise ValueError(f"method must be one of {', '.join(METHODS)}; got {method!r}")
        if closing not in CLOSINGS:
            raise ValueError(f"closing must be one of {', '.join(CLOSINGS)}; got {closing!r}")
        if not link_weight >= 0.0:
            raise ValueError(f"link_weight must be >= 0, got {link_weight}")
        if size_correction is not None and not (np.isfinite(size_correction) and size_correction >= 0.0):
            raise ValueError(f"size_correction must be None or a non-negative number; got {size_correction!r}")
        if max_feature_rel is not None and not max_feature_rel > 0.0:
            raise ValueError(f"max_feature_rel must be None or positive; got {max_feature_rel!r}")
        self.source_shape, self.target_shape = source, target
        self.method, self.closing, self.frame = method, closing, frame
        self.size_correction = (
            float(size_correction) if size_correction and method in ("straight", "hierarchical") else None
        )
        params = params or MatchParams()
        # Pin points become vertices of both shapes; pins on different contours pair them.
        placed = place_pins(source, target, pins)
        if max(source.n_contours, target.n_contours) > 1:
            contour_pairs = merge_contour_pairs(contour_pairs, placed)
        # Matched near the origin and at a size where squares and areas stay finite (an exact
        # shift and power of two, undone on every output): results as precise far off as at 0.
        self._unit_frame = uf = UnitFrame.of(*placed.source.contours, *placed.target.contours)
        self._exponent = uf.exponent
        src, tgt = _in_frame(placed.source, uf), _in_frame(placed.target, uf)
        pin_points = lambda i, j: uf.to_unit(placed.points_on(i, j))  # noqa: E731
        if src.n_contours == tgt.n_contours == 1 and src.closed == tgt.closed and not contour_pairs:
            # One contour each: nothing to pair, and the whole-shape similarity is fitted on the
            # contours' own correspondence.
            corr = match_features(src.contour(0), tgt.contour(0), params=params, pins=pin_points(0, 0))
            self.correspondences = (corr,)
            self.contours = cc = ContourCorrespondence(
                src, tgt, (ContourPair(0, 0),), aligned_similarity(corr, params.rotation)
            )
            self._sides = sides = cc.index_pairs
        else:
            if contour_params is None or contour_params.rotation is None:  # one rotation rule for every stage
                contour_params = replace(contour_params or ContourMatchParams(), rotation=params.rotation)
            self.contours = cc = match_contours(src, tgt, contour_pairs=contour_pairs, params=contour_params)
            self._sides = sides = cc.index_pairs
            self.correspondences = tuple(match_pairs(src, tgt, sides, cc.similarity, params, pin_points))
        holes, parents, closed = nesting(src, tgt, sides)
        spacing = None
        if len(sides) > 1 and frame_spacing_rel is not None:
            spacing = (frame_spacing_rel * self.source_shape.diagonal * 2.0 ** -self._exponent,
                       frame_spacing_rel * self.target_shape.diagonal * 2.0 ** -self._exponent)
        self._aligned, self._matched = aligned_parts(self.correspondences, spacing, max_feature_rel)
        centres = [None if i >= 0 and j >= 0 else
                   (area_centroid if closed[k] else lambda c: c.mean(axis=0))(self._own(k, src, tgt))
                   for k, (i, j) in enumerate(sides)]
        self._groups = unmatched_groups(sides, holes, parents, [p.point for p in cc.pairs], centres)
        self._own_contours = {k: self._own(k, src, tgt) for g in self._groups for k in g.members}
        counts = [self._aligned[k][0].shape[0] if k in self._aligned else len(self._own_contours[k])
                  for k in range(len(sides))]
        self.layout = FrameLayout(tuple(int(x) for x in np.cumsum([0] + counts)), closed, holes, parents)
        self._paints = [
            (src.paints[i] if i >= 0 else tgt.paints[j], tgt.paints[j] if j >= 0 else src.paints[i]) for i, j in sides
        ]
        self._build_interpolators(src, tgt, link_weight)
        self._end_areas = None
        self._ends = self._exact_ends()
        for a in self._ends:
            a.setflags(write=False)
        self.pins = tuple(replace(p, row=self._pin_row(p)) for p in placed.pins)
        if self.size_correction is not None:
            self._end_areas = self._total_areas()

    # -- set-up -------------------------------------------------------------------
    def _own(self, k: int, src: Shape, tgt: Shape) -> np.ndarray:
        i, j = self._sides[k]
        return src.contours[i] if i >= 0 else tgt.contours[j]

    def _exact_ends(self) -> tuple[np.ndarray, np.ndarray]:
        """The frames at t = 0 and 1 in the inputs' units: the aligned contours, points where none."""
        ends = (np.empty((self.n_vertices, 2)), np.empty((self.n_vertices, 2)))
        splits = self.layout.splits
        for k in range(self.n_contours):
            rows = slice(splits[k], splits[k + 1])
            if k in self._aligned:
                s, t, _ = self._aligned[k]
                flip = slice(None, None, -1) if self.layout.holes[k] else slice(None)
                ends[0][rows], ends[1][rows] = s[flip], t[flip]
        for g in self._groups:
            full, empty = (0, 1) if g.vanishes else (1, 0)
            for k in g.members:
                rows = slice(splits[k], splits[k + 1])
                ends[full][rows] = self._own_contours[k]
                ends[empty][rows] = g.point
        return tuple(self._unit_frame.from_unit(e, out=e) for e in ends)

    def _pin_row(self, pin: Pin) -> int:
        """The frame row whose ends are the pin's two points (both are vertices of the aligned contours)."""
        rows = np.flatnonzero((self._ends[0] == pin.source).all(axis=1) & (self._ends[1] == pin.target).all(axis=1))
        if rows.size == 0:
            raise MatchingError(f"{pin.name}: the morph lost it; please report this with the two shapes")
        return int(rows[0])

    def _build_interpolators(self, src: Shape, tgt: Shape, link_weight: float) -> None:
        # At unit size: one similarity for both shapes, undone in frames(), so that the
        # interpolators' squared lengths stay finite.
        pts = np.vstack([np.vstack([s, t]) for s, t, _ in self._aligned.values()]
                        + list(self._own_contours.values()))
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        self._centre = 0.5 * lo + 0.5 * hi
        self._scale = float(np.max(hi - lo)) or 1.0
        unit = lambda p: (np.asarray(p) - self._centre) / self._scale  # noqa: E731
        self._unit = {k: (unit(s), unit(t), a) for k, (s, t, a) in self._aligned.items()}
        self._unit_own = {k: unit(c) for k, c in self._own_contours.items()}
        self._unit_groups = [replace(g, centre=unit(g.centre), point=unit(g.point)) for g in self._groups]
        self._unit_controls = [g.ends for g in self._unit_groups]
        closed = self.layout.closed
        self._hierarchy: tuple | None = None
        self._untangle: float | None = None
        self._curly = False  # whether an untangling probe crossed, so that the frames shown are cut
        self._curlable: list[int] | None = None
        self._haste: int | None = None
        self._group_rows_cache: list[GroupRows] | None = None
        self._straight_paths: StraightPaths | None = None
        self._slice_of: dict[int, slice] = {}
        self._features: dict[int, FeatureInterpolator] = {}
        self._baseline: dict[int, IntrinsicContourInterpolator] = {}
        if self.method in ("straight", "hierarchical"):
            parts = [FramePart(s, t, a, closed[k]) for k, (s, t, a) in self._unit.items()]
            rings = [[unit(c) for c, c_closed in zip(shape.contours, shape.closed) if c_closed] for shape in (src, tgt)]
            self._hierarchy_inputs = (parts, rings, link_weight)
            if self.method == "hierarchical":
                self._build_hierarchy()
        elif self.method == "intrinsic":
            for k, (s, t, _) in self._unit.items():
                self._baseline[k] = IntrinsicContourInterpolator(s, t, closed[k])

    def _build_hierarchy(self) -> tuple:
        """The frame mesh, the frame interpolator and the feature interpolators (built once, on first use
        by the straight method, which needs them only to untangle)."""
        if self._hierarchy is None:
            parts, rings, link_weight = self._hierarchy_inputs
            closed = self.layout.closed
            mesh = build_frame(parts, self._unit_controls, rings[0], rings[1], link_weight)
            frame = FrameInterpolator(
                mesh.P, mesh.Q, chains=mesh.chains, fill_triangles=mesh.triangles,
                fill_weights=mesh.weights, reference_rad=self.contours.similarity.rotation_rad,
                chain_weights=mesh.chain_weights,
            )
            if self.frame == "intrinsic":
                frame = PlacedFrame(mesh.P, mesh.Q, frame, mesh.chains, self.contours.similarity.rotation_rad)
            for i, (k, (s, t, a)) in enumerate(self._unit.items()):
                self._features[k] = FeatureInterpolator(s, t, a, closed[k], closing=self.closing)
                self._slice_of[k] = mesh.slices[i]
            self._hierarchy = (mesh, frame)
        return self._hierarchy

    @property
    def _mesh(self):
        return self._build_hierarchy()[0] if self.method in ("straight", "hierarchical") else None

    @property
    def _frame(self):
        return self._build_hierarchy()[1] if self.method in ("straight", "hierarchical") else None

    # -- what the morph exposes -------------------------------------------------
    @property
    def holes(self) -> tuple[bool, ...]:
        """Whether each output contour is a hole."""
        return self.layout.holes

    @property
    def parents(self) -> tuple[int, ...]:
        """The outer contour of each hole (-1 otherwise)."""
        return self.layout.parents

    @property
    def contour_pairs(self) -> list[tuple[int, int]]:
        """``(source, target)`` contour index of each output contour, ``-1`` where there is none."""
        return list(self._sides)

    @property
    def n_contours(self) -> int:
        """Contours per frame."""
        return self.layout.n_contours

    @property
    def n_vertices(self) -> int:
        """Vertices per frame (all contours)."""
        return self.layout.splits[-1]

    @property
    def closed(self) -> bool:
        """Whether every contour is closed."""
        return all(self.layout.closed)

    @property
    def source(self) -> np.ndarray:
        """The frame at t = 0, ``(M, 2)``: the source with the vertices the alignment inserted."""
        return self._ends[0].copy()

    @property
    def target(self) -> np.ndarray:
        """The frame at t = 1, ``(M, 2)``."""
        return self._ends[1].copy()

    @property
    def main_pair(self) -> int:
        """Output index of the matched pair that stands for the shape (largest source area; -1: none)."""
        best, best_area = -1, -1.0
        for k, corr in enumerate(self.correspondences):
            if corr is not None and not self.holes[k]:
                i = self._sides[k][0]
                area = float(self.source_shape.areas[i]) if self.source_shape.closed[i] else 0.0
                if area > best_area:
                    best, best_area = k, area
        return best

    @property
    def correspondence(self) -> Correspondence | None:
        """The feature correspondence of :attr:`main_pair`."""
        k = self.main_pair
        return self.correspondences[k] if k >= 0 else None

    @property
    def anchors(self) -> np.ndarray:
        """Rows of the matched feature points of :attr:`main_pair` in a frame."""
        k = self.main_pair
        return self._rows(k, self._matched[k]) if k >= 0 else np.zeros(0, dtype=np.int64)

    def _rows(self, k: int, idx: np.ndarray) -> np.ndarray:
        """Rows of a frame holding vertices ``idx`` of part k's aligned contours (holes run backwards)."""
        lo, hi = self.layout.splits[k], self.layout.splits[k + 1]
        return (hi - 1 - idx if self.layout.holes[k] else lo + idx).astype(np.int64)

    @property
    def frame_anchors(self) -> np.ndarray:
        """Rows of all frame vertices in a frame (every contour pair's, in order)."""
        rows = [self._rows(k, a) for k, (_, _, a) in self._aligned.items()]
        return np.concatenate(rows).astype(np.int64) if rows else np.zeros(0, dtype=np.int64)

    @property
    def source_features(self) -> np.ndarray:
        """Detected source feature points of :attr:`main_pair` (indices into the caller's points)."""
        corr = self.correspondence
        return corr.input_features()[0] if corr is not None else np.zeros(0, dtype=np.int64)

    @property
    def target_features(self) -> np.ndarray:
        """Detected target feature points of :attr:`main_pair` (indices into the caller's points)."""
        corr = self.correspondence
        return corr.input_features()[1] if corr is not None else np.zeros(0, dtype=np.int64)

    @property
    def pairs(self) -> np.ndarray:
        """Matched pairs ``(i, j)`` of :attr:`main_pair` as indices into the caller's points."""
        corr = self.correspondence
        return corr.input_pairs() if corr is not None else np.zeros((0, 2), dtype=np.int64)

    def frame_polygons(self, ts: ArrayLike) -> np.ndarray:
        """Frame vertices ``(T, K, 2)`` at times ``ts``, in the order of :attr:`frame_anchors`.

        For the baselines, the linear blend of the same vertices.
        """
        ts = checked_times(ts)
        rows = self.frame_anchors
        if self._frame is not None:
            V = self._frame(ts)
            return self._unit_frame.from_unit(V[:, : len(rows)] * self._scale + self._centre)
        return linear_frames(self._ends[0][rows], self._ends[1][rows], ts)

    # -- evaluation ---------------------------------------------------------------
    def frames(self, ts: ArrayLike) -> np.ndarray:
        """Frames at many times at once.

        Parameters
        ----------
        ts : (T,) array_like
            Times in [0, 1].

        Returns
        -------
        (T, M, 2) ndarray
            Rows ``layout.splits[c]:layout.splits[c + 1]`` are contour c.
        """
        ts = checked_times(ts)
        if self.method in ("straight", "hierarchical"):
            out = placed_groups(self._shown(ts), ts, self._group_rows, self.haste_power)
        else:
            out = self._evaluate(ts)
        out[ts == 0.0] = self._ends[0]
        out[ts == 1.0] = self._ends[1]
        return out

    def report(self, ts: ArrayLike | None = None) -> "measures.MorphReport":
        """In-between measures of this morph: spin, turning overshoot, crossings, folds, jerk.

        Parameters
        ----------
        ts : (T,) array_like, optional
            Times to measure at, both ends included (default :data:`REPORT_FRAMES`
            evenly spaced, 41, whatever frames are written).

        Returns
        -------
        shapemorph.measures.MorphReport
            :func:`shapemorph.measures.format_report` prints it as a table.
        """
        ts = np.linspace(0.0, 1.0, REPORT_FRAMES) if ts is None else checked_times(ts)
        layout = self._measure_layout()
        mesh = {}
        if self._frame is not None and self._mesh.triangles.size:
            mesh = dict(mesh_frames=self._frame(ts), triangles=self._mesh.triangles)
        turn = measures.end_turn_deg(*self._ends, near_deg=np.degrees(self.contours.similarity.rotation_rad))
        return measures.report(self.frames(ts), ts, layout=layout, expected_turn_deg=float(turn), **mesh)

    @property
    def untangle_weight(self) -> float:
        """How far the straight paths are blended towards the hierarchical frames (0 .. 1).

        The least of 0, 1/4, ... 1 whose frames have the fewest outlines
        crossing themselves or each other (probed at 11 times), once their
        small loops are cut (:mod:`shapemorph.interpolate.curls`; once a
        probe crosses, every frame shown is cut too, except contours that
        cross themselves at an end): where the straight
        paths fold an outline (a limb sweeping across the body, a hole
        crossing its parent), the fold-free frame mesh untangles it, and only
        as far as needed.  0 for the other methods.
        """
        if self.method != "straight":
            return 0.0
        if self._untangle is None and self._is_pose():
            self._untangle = 1.0
        if self._untangle is None:
            probe = np.linspace(0.0, 1.0, UNTANGLE_PROBES + 2)[1:-1]
            # Judged with the groups hastened as the straight paths alone need.
            rows = self._group_rows
            p = self._least_haste(self._straight(probe), probe) if self._groups else 1
            self._untangle = least_untangling_weight(
                placed_groups(self._straight(probe), probe, rows, p),
                lambda: placed_groups(self._evaluate(probe), probe, rows, p),
                self._crosses_uncurled,
            )
        return self._untangle

    @property
    def haste_power(self) -> int:
        """How early contours with no partner close (open): their size goes as ``(1 - t) ** p`` (``t ** p``).

        The least of 1, 2, 4, 8 with the fewest frames (of 63 probed) in which
        such a contour meets another or leaves its parent: a vanishing hole
        that would poke out through its parent closes early instead.  Judged
        on the frames as shown (for the default method, the straight paths
        blended by :attr:`untangle_weight`).  1 for the baselines and where
        every contour has a partner.
        """
        if self._haste is None:
            self._haste = 1
            if self._groups and self.method in ("straight", "hierarchical"):
                # The untangling probes first; densely only where they find a group meeting something.
                for n in (UNTANGLE_PROBES, HASTE_PROBES):
                    probe = np.linspace(0.0, 1.0, n + 2)[1:-1]
                    self._haste = self._least_haste(self._shown(probe), probe)
                    if self._haste == 1:
                        break
        return self._haste

    def _shown(self, ts: np.ndarray) -> np.ndarray:
        """The frames as shown, before the groups are placed and the exact ends put in."""
        if self.method != "straight":
            return self._evaluate(ts)
        straight, w = self._straight(ts), self.untangle_weight
        shown = straight if w == 0.0 or ts.size == 0 else straight + w * (self._evaluate(ts) - straight)
        if self._curly:
            lay = self.layout
            cut_frame_curls(shown, lay.splits, lay.closed, self._curl_contours)
        return shown

    def _groups_cross(self, frame: np.ndarray) -> bool:
        """Whether a contour with no partner meets another one, or leaves its parent, in this frame."""
        lay = self.layout
        return members_meet(frame, lay.splits, lay.closed, lay.parents, [k for g in self._groups for k in g.members])

    def _least_haste(self, frames: np.ndarray, ts: np.ndarray) -> int:
        return least_haste(frames, ts, self._group_rows, self._groups_cross)

    @property
    def _group_rows(self) -> list[GroupRows]:
        """Frame rows of each contour group with no partner, with what carries it (computed once)."""
        if self._group_rows_cache is None:
            self._group_rows_cache = group_rows(self._groups, self.layout.splits, self.layout.parents, self._ends)
        return self._group_rows_cache

    def _measure_layout(self) -> "measures.ContourLayout":
        """The contour layout in the form :mod:`shapemorph.measures` takes."""
        lay = self.layout
        return measures.contour_layout(
            self.n_vertices, [(lay.splits[k], lay.splits[k + 1]) for k in range(lay.n_contours)],
            closed=list(lay.closed), parents=list(lay.parents),
        )

    def _is_pose(self) -> bool:
        """Whether the two ends read as one figure in two poses whose straight paths would shorten a limb.

        See :func:`reads_as_poses` and :func:`limbs_shorten` (judged on the
        frame mesh's triangles between frame vertices of contour pairs).
        """
        mesh = self._mesh
        if not reads_as_poses(mesh.P, mesh.Q, mesh.triangles):
            return False
        rows = self.frame_anchors
        tri = np.asarray(mesh.triangles)
        tri = tri[(tri < rows.size).all(axis=1)]
        middle = self._straight(np.array([0.5]))[0][rows]
        return limbs_shorten(self._ends[0][rows], self._ends[1][rows], middle, tri)

    def _straight(self, ts: np.ndarray) -> np.ndarray:
        if self._straight_paths is None:
            # Pivots from the contours present at both ends: one that vanishes (or appears)
            # would move the pivot of the others.
            lay = self.layout
            alone = {k for g in self._groups for k in g.members}
            closed = [c and k not in alone for k, c in enumerate(lay.closed)]
            centres = tuple(shape_centroid(e, lay.splits, closed, lay.holes) for e in self._ends)
            fit = np.ones(self.n_vertices, dtype=bool)
            for k in alone:
                fit[lay.splits[k] : lay.splits[k + 1]] = False
            self._straight_paths = StraightPaths(*self._ends, self.contours.similarity.rotation_rad, centres, fit)
        frames = self._straight_paths(ts)
        if self._groups:
            frames = resized_groups(frames, ts, self._group_rows, self._straight_paths.scale, self.contours.similarity.scale)
        return frames

    def _crosses_uncurled(self, frame: np.ndarray) -> bool:
        """:meth:`_crosses` once the frame's small loops are cut (noting that some were)."""
        if not self._crosses(frame):
            return False
        self._curly = True
        lay = self.layout
        return self._crosses(cut_frame_curls(frame.copy(), lay.splits, lay.closed, self._curl_contours))

    @property
    def _curl_contours(self) -> list[int]:
        """The contours whose in-between loops may be cut: those crossing themselves at neither end
        (a loop drawn into an input, such as a curl in a stroke, is kept all the way)."""
        if self._curlable is None:
            lay = self.layout
            crossed = np.zeros(lay.n_contours, dtype=bool)
            for end in self._ends:
                crossed |= self_crossing(lay.contours(end), list(lay.closed))
            self._curlable = [k for k in range(lay.n_contours) if not crossed[k]]
        return self._curlable

    def _crosses(self, frame: np.ndarray) -> bool:
        """Whether any contour of a frame crosses itself or another one, or a hole is out of its parent."""
        return frame_tangles(frame, self.layout.splits, self.layout.closed, self.layout.parents)

    def _evaluate(self, ts: np.ndarray) -> np.ndarray:
        """Frames in the inputs' units, before the exact ends are put in."""
        n_t = ts.size
        if n_t == 0:
            return np.empty((0, self.n_vertices, 2))
        # One contour pair and nothing else (the usual case): its interpolator's frames are the
        # output, with no copy; otherwise the pairs fill their rows of one array.
        single = len(self._unit) == 1 and not self._groups and not self.layout.holes[0]
        out = None if single else np.empty((n_t, self.n_vertices, 2))
        splits = self.layout.splits
        correct = self._end_areas is not None
        twice_area, moments = np.zeros(n_t), np.zeros((n_t, 2))
        paths = {}
        if self._frame is not None:
            V = self._frame(ts)
            for k, feat in self._features.items():
                f, _, mom = feat.evaluate_with_areas(ts, V[:, self._slice_of[k]], areas=correct and self.layout.closed[k])
                # Holes were matched counter-clockwise: turned back here.
                if single:
                    out = f
                else:
                    out[:, splits[k] : splits[k + 1]] = f[:, ::-1] if self.layout.holes[k] else f
                if correct and self.layout.closed[k]:
                    mom = area_moments(f) if mom is None else mom
                    sign = -1.0 if self.layout.holes[k] else 1.0
                    twice_area += sign * mom[0]
                    moments += sign * mom[1]
            offset = len(self._features)
            for g_idx in range(len(self._groups)):
                paths[g_idx] = V[:, self._mesh.slices[offset + g_idx].start]
        else:
            for k, (s, t, _) in self._unit.items():
                f = self._baseline[k](ts) if self.method == "intrinsic" else linear_frames(s, t, ts)
                if single:
                    out = f
                else:
                    out[:, splits[k] : splits[k + 1]] = f[:, ::-1] if self.layout.holes[k] else f
            for g_idx, (a, b) in enumerate(self._unit_controls):
                paths[g_idx] = (1.0 - ts)[:, None] * a + ts[:, None] * b
        sim = self.contours.similarity
        for g_idx, g in enumerate(self._unit_groups):
            own = {k: self._unit_own[k] for k in g.members}
            for k, f in group_frames(g, own, paths[g_idx], ts, sim.rotation_rad, sim.scale).items():
                out[:, splits[k] : splits[k + 1]] = f
                if correct and self.layout.closed[k]:
                    a, m = area_moments(f)
                    twice_area += a
                    moments += m
        if correct:
            flat = ~(np.abs(twice_area) > 0.0)
            fallback = None
            if flat.any():  # a frame of zero area is scaled about its vertex mean
                fallback = np.zeros((n_t, 2))
                fallback[flat] = out[flat].mean(axis=1)
            k_fac, c = size_factors(twice_area, moments, ts, *self._end_areas, self.size_correction, fallback)
            # Scale about the centroid c by k, folded into the unit -> input mapping.
            shift = self._centre + c * ((1.0 - k_fac) * self._scale)[:, None]
            _affine_in_place(out, (k_fac * self._scale)[:, None], (shift[:, 0] + 1j * shift[:, 1])[:, None])
        else:
            _affine_in_place(out, self._scale, complex(self._centre[0], self._centre[1]))
        return self._unit_frame.from_unit(out, out=out)

    def _total_areas(self) -> tuple[float, float]:
        """Signed areas (holes subtracted) of the two ends at unit size."""
        ends = np.stack(self._ends)
        unit = (self._unit_frame.to_unit(ends) - self._centre) / self._scale
        splits = self.layout.splits
        total = np.zeros(2)
        for k in range(self.n_contours):
            if self.layout.closed[k]:
                total += area_moments(np.ascontiguousarray(unit[:, splits[k] : splits[k + 1]]))[0]
        return 0.5 * float(total[0]), 0.5 * float(total[1])

    def __call__(self, t: float) -> np.ndarray:
        """One frame, ``(M, 2)``."""
        return self.frames(np.array([float(t)]))[0]

    def paints(self, t: float) -> tuple[Paint, ...]:
        """Each contour's paint at time t: the source's blended into the target's."""
        t = float(t)
        return tuple(
            Paint(_blend(a.fill, b.fill, t), _blend(a.stroke, b.stroke, t), _blend_width(a.stroke_width, b.stroke_width, t))
            for a, b in self._paints
        )

    def shapes(self, ts: ArrayLike) -> list[Shape]:
        """Each frame as a :class:`~shapemorph.shape.Shape` (paints blended; trusted, not re-validated)."""
        ts = checked_times(ts)
        frames = self.frames(ts)
        lay = self.layout
        return [
            Shape(tuple(lay.contours(f)), lay.holes, lay.parents, lay.closed, paints=self.paints(t), name=f"t={t:g}")
            for f, t in zip(frames, ts)
        ]

    def save(self, path, **options):
        """Write the morph to ``path``, in the format of its extension; returns the path written.

        ``.json`` (frames as data), ``.svg`` (filmstrip; ``animate=True``:
        SMIL), ``.gif``, ``.apng``/``.png``, ``.mp4``, ``.html`` (player),
        ``.lottie.json``, ``.lottie`` (dotLottie) or a folder ending in ``/`` (PNG frames).  The
        options are those of ``shapemorph morph``, by the same names
        (:func:`~shapemorph.io.save.save_morph`): ``frames``, ``duration``,
        ``fmt`` (``--to``), ``animate``, ``easing``, ``loop``, ``size``,
        ``fps``, ``fill``, ``stroke``, ``stroke_width``, ``background``,
        ``max_frames``.  Every output is written atomically.

        Examples
        --------
        >>> m.save("morph.gif", frames=40, size=(256, 256), fill="tomato")  # doctest: +SKIP
        """
        from shapemorph.io.save import save_with

        return save_with("Morph.save", self, path, options)

    def _repr_html_(self) -> str:
        """The self-contained HTML player, inline in a notebook (:func:`~shapemorph.io.notebook.morph_html`)."""
        from shapemorph.io.notebook import morph_html

        return morph_html(self)

    def __repr__(self) -> str:
        return (f"Morph(method={self.method!r}, contours={self.n_contours}, holes={sum(self.holes)}, "
                f"vertices={self.n_vertices})")


def morph(
    source: "Shape | Contour | ArrayLike | Sequence[ArrayLike]",
    target: "Shape | Contour | ArrayLike | Sequence[ArrayLike]",
    *,
    method: str = DEFAULT_METHOD,
    closing: str = "similarity",
    closed: bool = True,
    contour_pairs: Sequence[tuple[int, int]] | None = None,
    contour_params: ContourMatchParams | None = None,
    max_feature_rel: float | None = 0.1,
    frame_spacing_rel: float | None = 0.05,
    link_weight: float = 1.0,
    size_correction: float | None = 0.25,
    pins: Sequence | None = None,
    frame: str = "intrinsic",
    params: MatchParams | None = None,
    **match_options,
) -> Morph:
    """Morph one shape into another.

    Parameters
    ----------
    source, target : Shape, (N, 2) array_like, or a sequence of (N, 2) array_like
        One contour, or several (outer contours and holes, found by the
        even-odd rule when not given as a :class:`~shapemorph.shape.Shape`);
        closed ones need not share orientation or start.
    method : {"straight", "hierarchical", "intrinsic", "linear"}, optional
        Interpolation.  ``"straight"`` (default): every vertex travels
        straight to its counterpart in a frame that turns and grows with the
        shape, blended towards the hierarchical frames where it would fold or
        shorten a swinging limb.  ``"hierarchical"``: Yang & Feng's two
        levels (frame polygon and intrinsic features).  ``"intrinsic"``:
        Sederberg et al. 1993 on the whole contour.  ``"linear"``: the
        vertex-wise blend.
    closing : {"similarity", "paper"}, optional
        How the hierarchical method fits each feature onto its frame edge.
    closed : bool, optional
        Whether array inputs are closed.
    contour_pairs : sequence of (int, int), optional
        Contour pairs fixed by the user (``-1``: no partner); the others are
        found by :func:`~shapemorph.correspond.contours.match_contours`.
    contour_params : ContourMatchParams, optional
        Weights of the contour correspondence.
    pins : sequence of ((x0, y0), (x1, y1)) or Pin, optional
        Source points that must become target points
        (:mod:`~shapemorph.correspond.pins`): each snaps onto its outline,
        and in every frame the two are one vertex, ``m.pins[k].row``.  Pins
        on other contours pair those contours.  Named pin points of the
        shapes (SVG ``<circle id="pin-...">``) pair by name and are added.
    max_feature_rel : float or None, optional
        Longest feature, as a fraction of its contour's length, before the
        frame gets extra vertices to split it; None uses the matched feature
        points alone, as the paper does.
    frame_spacing_rel : float or None, optional
        Shapes of several contours: frame vertices about this fraction of the
        shape's diagonal apart, so the frame's triangles span the strokes
        between contours.
    link_weight : float, optional
        Weight of the frame triangles joining different contours across
        empty space, relative to the others.
    size_correction : float or None, optional
        Largest relative change of linear size by which a hierarchical frame
        is scaled about its area centroid so that its area follows
        ``((1 - t) sqrt(A0) + t sqrt(A1))**2``; None keeps the frames as the
        interpolation makes them.
    frame : {"intrinsic", "rigid"}, optional
        How the hierarchical method moves its frame polygons: ``"intrinsic"``
        blends each polygon's edge lengths and turning angles and turns it
        steadily by its own rotation (corners stay, nothing tumbles);
        ``"rigid"`` is the paper's as-rigid-as-possible frame, every triangle
        turning by its own rotation.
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
    src = as_shape(source, closed=closed, name="source")
    tgt = as_shape(target, closed=closed, name="target")
    params = match_params(params, **match_options)

    def build(params: MatchParams, method: str = method) -> Morph:
        return Morph(
            src, tgt, method=method, closing=closing, params=params,
            contour_pairs=contour_pairs, contour_params=contour_params, max_feature_rel=max_feature_rel,
            frame_spacing_rel=frame_spacing_rel, link_weight=link_weight, size_correction=size_correction, pins=pins,
            frame=frame,
        )

    return _parts_kept_apart(_poses_kept(build(params), params, build), params, build)


def _warped(m: Morph) -> bool:
    return any(c is not None and c.prior is not None and c.prior.warp is not None for c in m.correspondences)


# A figure in two poses keeps its outline's length and its area (up to scale), so the two ends' length^2
# over area agree; on the articulated bench pairs within 11%, between two different drawings mostly not.
_POSE_SHAPE_FACTOR = 1.25


def _length_over_area(contour: Contour) -> float:
    """Perimeter squared over enclosed area (at unit diagonal, so at any scale); inf where flat."""
    size = contour.diagonal
    area = abs(signed_area(contour.points / size)) if size > 0.0 else 0.0
    return (contour.perimeter / size) ** 2 / area if area > 0.0 else np.inf


def _may_be_poses(m: Morph) -> bool:
    """Whether some warped contour pair could be one outline in two poses (length^2 / area alike)."""
    for c in m.correspondences:
        if c is None or c.prior is None or c.prior.warp is None:
            continue
        a, b = _length_over_area(c.source), _length_over_area(c.target)
        if np.isfinite(a) and np.isfinite(b) and max(a, b) <= _POSE_SHAPE_FACTOR * min(a, b):
            return True
    return False


def _poses_kept(m: Morph, params: MatchParams, build) -> Morph:
    """``m``, or the morph matched without the tangent warp if that one reads as one figure in two poses.

    A figure in two poses shares its arc length, which the uniform
    prediction follows, while a limb it swings turns its tangents, which the
    warp would then pair with another part (raised arms with the torso).
    The pose test is the interpolation's own (:meth:`Morph._is_pose`), made
    only where the warped outlines' length^2 / area agree, as two poses' do.
    """
    if not _may_be_poses(m):
        return m
    plain = replace(params, tangent_warp=False)
    uniform = build(plain)
    # The test needs the frame mesh, which only these methods build.
    judged = uniform if uniform.method in ("straight", "hierarchical") else build(plain, "straight")
    return uniform if judged._is_pose() else m


# In-between times at which a morph whose prior was widened is checked for parts that meet.
_PARTS_PROBES = 21


def _parts_meeting(m: Morph, ts: np.ndarray) -> int:
    """How many frames at ``ts`` have a contour meeting another one or a hole outside its parent."""
    lay = m.layout
    every = range(lay.n_contours)
    return sum(members_meet(f, lay.splits, lay.closed, lay.parents, every) for f in m.frames(ts))


def _parts_kept_apart(m: Morph, params: MatchParams, build) -> Morph:
    """``m``, or the morph matched with the prior at ``prior_sigma``, uniform, if that keeps its parts apart where ``m``'s meet.

    The prior widened for outlines its reading fits poorly (``misfit_sigma``),
    and the tangent warp, pair more of what two different outlines share, but on a shape of
    several contours the new pairs can carry a hole out of its parent on
    the way (a butterfly's wing spot crossing its outline); then the
    tighter matching is taken if fewer of its frames (of 21) let parts meet.
    """
    widened = _warped(m) or any(
        c is not None and c.prior is not None and prior_width(params, c.prior) > params.prior_sigma
        for c in m.correspondences
    )
    if m.n_contours < 2 or not widened:
        return m
    probe = np.linspace(0.0, 1.0, _PARTS_PROBES + 2)[1:-1]
    meeting = _parts_meeting(m, probe)
    if meeting == 0:
        return m
    tight = build(replace(params, misfit_sigma=0.0, tangent_warp=False))
    return tight if _parts_meeting(tight, probe) < meeting else m
