"""Feature correspondence between two contours: the published matcher and the default one.

``matcher="paper"`` is Yang & Feng 2009, Sec. 3.2, transcribed: CorCost of
Eq. 6 from each point's neighbouring *detected* points, the cyclic DP over
many-to-one correspondences, and one-to-one pruning by ascending cost
(Fig. 4), then at least 3 pairs (ALGORITHM A11).

``matcher="default"`` keeps the paper's similarity metric and dynamic
programming at its heart and removes the two ways the published method
fails on real shapes (ALGORITHM §1 and §3, "Measured weakness"):

1. A **global prior**: the closed-form similarity fit of the whole contours at
   every cyclic offset (:func:`~shapemorph.correspond.prior.global_alignment`,
   FFT, O(n log n)) gives the overall rotation, scale and start offset.
   Which reading it takes follows ``rotation``: by default the upright one
   (turning by at most 5 degrees) unless a turned reading both fits better
   and agrees in detail once turned, as a posed copy does; two different
   outlines drawn upright often fit better turned, by their proportions
   alone.  Near-ties resolve to the least rotation.  The orientation term
   ``r`` is measured relative to the prior's rotation, and a pair far from
   its prediction pays ``prior_weight * (deviation / sigma)**2``, ``sigma``
   being ``prior_sigma`` or, for two outlines the reading fits poorly,
   up to ``MAX_MISFIT_SIGMA`` wider with the misfit (``misfit_sigma``): the prediction is
   only as good as the fit, and a tight prior would skip the corners and
   fingers two different outlines share (:func:`prior_width`).  On an
   upright reading the prediction follows the tangent warp
   (:mod:`~shapemorph.correspond.tangent_warp`, ``tangent_warp``) rather
   than the same share of the perimeter, so that parts sitting at different
   places along two drawings are paired (:func:`warped_prior`).
   This resolves symmetric shapes to the least-motion reading, and
   featureless shapes (circles, ovals) are anchored on the prior instead of
   on arbitrary vertices.
2. **Skips instead of many-to-one**: the DP
   (:func:`~shapemorph.correspond.skip_dp.cyclic_skip_dp`) may leave a
   feature point unmatched at ``skip_cost``, so one-to-one pairs come out
   of the optimisation itself rather than from pruning.
3. **Mirror symmetry kept** (``mirror``, closed contours): where both
   outlines are their own mirror image, the pairs are averaged with their
   mirror image (:mod:`~shapemorph.correspond.mirror`), so that the two
   halves of a symmetric shape do not pair unevenly.

It also normalises each shape by its outline's centroid and largest radius
(:func:`~shapemorph.geometry.normalise.normalise_invariant`) instead of the
paper's bounding box (ALGORITHM A4), which turns with the shape: the
correspondence then does not change when both shapes are turned by any
angle (same figures on both benchmarks to the precision below).

Optional, off by default because it did not pay: a persistence filter on
detections (``persistence_scale``: keep a candidate only if it is still one
with arms twice as long).

Measured with ``benchmarks/match_quality.py`` and ``benchmarks/synthetic_pairs.py``:
``benchmarks/MATCHING.md``; the orientation rule's margin: ``benchmarks/ROTATION.md``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import numpy as np
from numpy.typing import ArrayLike

from shapemorph import concurrency, native
from shapemorph.correspond.align import Alignment, align_vertices
from shapemorph.correspond.completion import complete_pairs, cyclic_sorted, ensure_points
from shapemorph.correspond.cost import correspondence_cost
from shapemorph.correspond.dp import cyclic_dp, open_dp, prune_one_to_one
from shapemorph.correspond.mirror import mirror_axes, mirrored_pairs
from shapemorph.correspond.pins import place_pins
from shapemorph.correspond.prior import GlobalAlignment, global_alignment, held_rotation, open_alignment
from shapemorph.correspond.segments import pin_prediction, segment_of, segment_pairs
from shapemorph.correspond.skip_dp import cyclic_skip_dp, open_skip_dp
from shapemorph.correspond.tangent_warp import mirrored_warp, tangent_warp
from shapemorph.features.detect import detect_features, feature_sharpness
from shapemorph.geometry.arclength import vertex_params
from shapemorph.geometry.contour import Contour, as_contour
from shapemorph.geometry.normalise import normalise_for_matching, normalise_invariant
from shapemorph.params import MatchParams, match_params
from shapemorph.shape import Shape

__all__ = ["MAX_MISFIT_SIGMA", "Correspondence", "match_features", "prior_width"]

# The widest the prior gets for a poorly fitting reading (MatchParams.misfit_sigma), as a fraction of
# the perimeter.  Measured in blind reviews of the real pairs it changes (benchmarks/MATCHING.md).
MAX_MISFIT_SIGMA = 0.15


@dataclass(frozen=True, eq=False)
class Correspondence:
    """Matched feature points and the aligned contours.

    Attributes
    ----------
    source, target : Contour
        The validated inputs.
    source_features, target_features : ndarray of int
        Detected feature points (vertex indices of the validated contours).
    pairs : (K, 2) ndarray of int
        Matched vertex indices ``(i, j)`` in order along the source: source
        vertex ``i`` becomes target vertex ``j``, and the vertex alignment
        holds these pairs together.  Most pair two detected feature points,
        but a pair may sit on other vertices: where both outlines are their
        own mirror image (``mirror``), the pairs averaged with their mirror
        image are snapped to the nearest vertices; where the matching finds
        fewer than 3 pairs (2 on open curves), pairs are added in the middle
        of the longest stretch until there are; and pins pair their own vertices.
    alignment : Alignment
        Aligned contours; ``alignment.anchors`` are the pairs' positions.
    matcher : str
        ``"default"`` or ``"paper"``.
    prior : GlobalAlignment or None
        The global alignment used by the default matcher (the unconstrained
        reading, also when pins constrain the matching).
    pins : (P, 2) ndarray of int
        Pinned vertex pairs ``(i, j)`` (also rows of ``pairs``), in order
        along the source; empty without pins.
    """

    source: Contour
    target: Contour
    source_features: np.ndarray
    target_features: np.ndarray
    pairs: np.ndarray
    alignment: Alignment
    matcher: str
    prior: GlobalAlignment | None
    pins: np.ndarray = field(default_factory=lambda: np.zeros((0, 2), dtype=np.int64))

    @property
    def closed(self) -> bool:
        """Whether the contours are closed."""
        return self.source.closed

    def input_features(self) -> tuple[np.ndarray, np.ndarray]:
        """Feature points as indices into the caller's original point lists.

        A pin point between two input vertices is no input vertex, and is
        left out here (:attr:`pins` holds it).
        """
        i, j = self.source.input_index[self.source_features], self.target.input_index[self.target_features]
        return i[i >= 0], j[j >= 0]

    def input_pairs(self) -> np.ndarray:
        """Pairs as indices into the caller's original point lists (pairs with a pin point
        between input vertices left out, as in :meth:`input_features`)."""
        out = np.column_stack(
            [self.source.input_index[self.pairs[:, 0]], self.target.input_index[self.pairs[:, 1]]]
        )
        return out[(out >= 0).all(axis=1)]


def match_features(
    source: ArrayLike | Contour,
    target: ArrayLike | Contour,
    *,
    closed: bool = True,
    params: MatchParams | None = None,
    pins: "Sequence | None" = None,
    **overrides,
) -> Correspondence:
    """Match feature points of two contours and align their vertices.

    Parameters
    ----------
    source, target : (N, 2) array_like or Contour
    closed : bool, optional
        Whether array inputs are closed (ignored for Contours).
    pins : sequence of ((x0, y0), (x1, y1)), optional
        Points that must correspond (:mod:`~shapemorph.correspond.pins`):
        each snaps onto its outline and becomes a vertex there (the returned
        ``source`` and ``target`` hold it), and the dynamic program runs
        between consecutive pins, so that every pin is a matched pair.
    params : MatchParams, optional
        Settings; keyword ``overrides`` replace single fields, e.g.
        ``matcher="paper"``, ``weights=(1, 0.5, 0)``, ``rotation="none"``, or detection fields
        ``alpha_max_deg``, ``d_min_rel``, ``d_max_ratio``, ``smooth``.

    Returns
    -------
    Correspondence

    References
    ----------
    Yang W., Feng J. 2D shape morphing via automatic feature matching and
    hierarchical interpolation. Computers & Graphics 33 (2009).
    """
    params = match_params(params, **overrides)
    src = as_contour(source, closed=closed, name="source")
    tgt = as_contour(target, closed=closed, name="target")
    if src.closed != tgt.closed:
        raise ValueError("source and target must both be closed or both be open")
    pinned = np.zeros((0, 2), dtype=np.int64)
    if pins is not None and len(pins):
        src, tgt, pinned = _pinned_contours(src, tgt, pins)

    def prepare(contour: Contour) -> tuple[np.ndarray, np.ndarray]:
        idx = detect_features(contour, params.detection)
        if params.matcher == "paper":
            return idx, normalise_for_matching(contour.points)
        # Rotation-invariant, unlike the paper's bounding box (whose side, and with it the
        # appearance term, changes as a shape turns).
        return idx, normalise_invariant(contour.points, contour.closed)

    # The two shapes at once where that pays for the hand-over to the other thread: large
    # shapes, detected by the compiled kernel (which releases the GIL; the numpy path
    # mostly holds it, and ran slower in two threads).
    parallel = native.available() and min(src.n_vertices, tgt.n_vertices) >= _PARALLEL_MIN_VERTICES
    (idx1, P), (idx2, Q) = concurrency.both(prepare, src, tgt, parallel)
    if pinned.size:
        pairs, prior, predict, idx1, idx2 = _match_pinned(src, tgt, P, idx1, Q, idx2, params, pinned)
    elif params.matcher == "paper":
        pairs = _match_paper(P, idx1, Q, idx2, params, src.closed)
        prior, predict = None, None
    else:
        pairs, prior, idx1, idx2 = _match_default(src, tgt, P, idx1, Q, idx2, params)
        predict = prior.target_param if src.closed else None
    start = 0.0 if prior is None else float(prior.target_param(np.zeros(1))[0]) if src.closed else prior.offset
    pairs = complete_pairs(pairs, P, Q, src.closed, start, predict)
    alignment = align_vertices(src.points, tgt.points, pairs, closed=src.closed)
    for a in (idx1, idx2, pairs, pinned):
        a.setflags(write=False)
    return Correspondence(src, tgt, idx1, idx2, pairs, alignment, params.matcher, prior, pinned)


def _pinned_contours(src: Contour, tgt: Contour, pins) -> tuple[Contour, Contour, np.ndarray]:
    """The contours with a vertex at every pin point, and the pins' vertex pairs sorted along the source."""
    one = lambda c: Shape((c.points,), (False,), (-1,), (c.closed,), (c.input_index,))  # noqa: E731
    placed = place_pins(one(src), one(tgt), pins)
    pinned = np.array(sorted(placed.vertices), dtype=np.int64).reshape(-1, 2)
    return placed.source.contour(0), placed.target.contour(0), pinned


# Vertices (of the smaller shape) from which the two shapes are prepared at once.
_PARALLEL_MIN_VERTICES = 1000


def _match_paper(P, idx1, Q, idx2, params: MatchParams, closed: bool) -> np.ndarray:
    idx1 = ensure_points(idx1, P, closed)
    idx2 = ensure_points(idx2, Q, closed)
    cost = correspondence_cost(P, idx1, Q, idx2, params.weights, closed)
    _, path = (cyclic_dp if closed else open_dp)(cost)
    kept = prune_one_to_one(path, cost)
    pairs = np.column_stack([idx1[kept[:, 0]], idx2[kept[:, 1]]])
    if not closed:
        # Endpoints always correspond on open curves.
        n1, n2 = P.shape[0], Q.shape[0]
        inner = pairs[(pairs[:, 0] != 0) & (pairs[:, 0] != n1 - 1) & (pairs[:, 1] != 0) & (pairs[:, 1] != n2 - 1)]
        pairs = np.vstack([[[0, 0]], inner, [[n1 - 1, n2 - 1]]])
    return cyclic_sorted(pairs, closed)


def _persistent(contour: Contour, idx: np.ndarray, params: MatchParams) -> np.ndarray:
    if params.persistence_scale is None or idx.size == 0:
        return idx
    sharp = feature_sharpness(contour, params.detection, scale=params.persistence_scale)
    keep = np.isfinite(sharp[idx])
    if not contour.closed:
        keep[[0, -1]] = True
    return idx[keep]


def prior_width(params: MatchParams, prior: GlobalAlignment) -> float:
    """The prior penalty's width (a fraction of the perimeter): ``prior_sigma``, wider where the reading fits poorly.

    ``max(prior_sigma, min(MAX_MISFIT_SIGMA, misfit_sigma * sqrt(residual)))``:
    a reading whose whole-outline fit leaves a relative residual
    ``residual`` places points only to about ``sqrt(residual)`` of the
    outline's size, so its arc-length prediction is that much less certain.
    Close copies (residual below ``(prior_sigma / misfit_sigma)**2``, 0.028
    by default) keep ``prior_sigma``.  The cap keeps the features from
    carrying the correspondence round the outline into a turn the reading
    rejected (a quarter of the perimeter turned Maine into Maryland by 25
    degrees).  ``rotation="none"`` keeps ``prior_sigma``: there the reading
    is held upright whatever the fit, and a wider prior would let the
    features turn a turned copy after all.
    """
    if params.rotation == "none":
        return float(params.prior_sigma)
    widened = min(MAX_MISFIT_SIGMA, float(params.misfit_sigma) * float(np.sqrt(max(prior.residual, 0.0))))
    return max(float(params.prior_sigma), widened)


def warped_prior(P: np.ndarray, Q: np.ndarray, prior: GlobalAlignment, params: MatchParams, closed: bool) -> GlobalAlignment:
    """The reading, predicting along the tangent warp (``tangent_warp``, default) where it is upright.

    Two drawings of one thing drawn upright place their parts at different
    shares of the perimeter; the partner of a source point is then predicted
    by the tangent warp (:func:`~shapemorph.correspond.tangent_warp.tangent_warp`).
    A turned reading, kept only for a credible turned copy, keeps the
    uniform prediction: a copy shares its arc length.  Not under
    ``rotation="none"``, where the warp could turn a turned copy after all.
    Where both outlines are their own mirror image (and ``mirror``), the
    warp is averaged with its mirror image.
    """
    if not params.tangent_warp or not closed or not prior.upright or params.rotation == "none":
        return prior
    warp = tangent_warp(P, Q, prior.offset, prior.rotation_rad)
    if params.mirror:
        axes = mirror_axes(P, Q, prior.rotation_rad, prior.upright)
        if axes is not None:
            warp = mirrored_warp(warp, *axes)
    return replace(prior, warp=warp)


def _param_deviation(u_tgt: np.ndarray, u_pred: np.ndarray, closed: bool) -> np.ndarray:
    d = u_tgt[None, :] - u_pred[:, None]
    return (d + 0.5) % 1.0 - 0.5 if closed else d


# Margin, relative to the largest DP table entry, by which a pair's prior penalty must exceed
# the price of skipping both points before its feature similarity is left uncomputed: far
# above the DP's relative tie tolerance (1e-12) and the rounding of its tables.
_SKIP_MARGIN = 1e-6


def _worth_computing(penalty: np.ndarray, skip_cost: float, closed: bool) -> np.ndarray:
    """The pairs whose feature similarity can matter to the skip DP (one skip price for all points).

    Similarity costs are non-negative, so a pair whose prior penalty alone
    exceeds ``2 * skip_cost`` costs more than leaving both of its points
    unmatched.  Replacing it in any matching by those two skips is cheaper,
    so it is on no optimal path, nor does it set any entry of the DP's
    tables: leaving its cost at ``inf`` changes neither the tables nor the
    matching.  The margin is relative to the all-skips cost, which bounds
    every table entry, so the DP's tie tolerance cannot reach across it.
    On an open curve the forced end pairs are always computed.
    """
    largest = max(1.0, float(sum(penalty.shape)) * skip_cost)
    need = penalty <= 2.0 * skip_cost + _SKIP_MARGIN * largest
    if not closed:
        need[0, 0] = need[-1, -1] = True
    return need


def _match_default(src, tgt, P, idx1, Q, idx2, params: MatchParams):
    closed = src.closed
    idx1 = _persistent(src, idx1, params)
    idx2 = _persistent(tgt, idx2, params)
    prior = global_alignment(P, Q, rotation=params.rotation) if closed else open_alignment(P, Q, rotation=params.rotation)
    prior = warped_prior(P, Q, prior, params, closed)
    if idx1.size == 0 or idx2.size == 0:
        return np.zeros((0, 2), np.int64), prior, idx1, idx2
    u1 = vertex_params(P, closed)[idx1]
    u2 = vertex_params(Q, closed)[idx2]
    dev = _param_deviation(u2, prior.target_param(u1) if closed else u1, closed)
    penalty = params.prior_weight * (dev / prior_width(params, prior)) ** 2
    need = _worth_computing(penalty, params.skip_cost, closed)
    cost = correspondence_cost(
        P, idx1, Q, idx2, params.weights, closed, theta_ref_rad=prior.rotation_rad, need=need
    )
    cost = cost + penalty
    if closed:
        _, kept = cyclic_skip_dp(cost, params.skip_cost, params.skip_cost)
    else:
        _, kept = open_skip_dp(cost, params.skip_cost, params.skip_cost)
    pairs = np.column_stack([idx1[kept[:, 0]], idx2[kept[:, 1]]]) if kept.size else np.zeros((0, 2), np.int64)
    pairs = cyclic_sorted(pairs, closed)
    if closed and params.mirror:
        pairs = cyclic_sorted(mirrored_pairs(pairs, P, Q, prior.rotation_rad, prior.upright), closed)
    return pairs, prior, idx1, idx2


def _match_pinned(src, tgt, P, idx1, Q, idx2, params: MatchParams, pinned: np.ndarray):
    """Either matcher with its dynamic program run between consecutive pins (:mod:`.segments`).

    The pins join the feature points (the features between them and their
    neighbours enter the costs); the default matcher's prior predicts along
    the pins; a single pin on a closed contour, farther than ``PIN_REACH``
    from it, predicts by the global fit's reading within 5% of the perimeter
    of its offset, if there is one (so that a pin where the matcher was
    already right leaves the rest alone); the orientation term is measured
    from the global fit's rotation at the pins' mean offset.  The prediction
    is the pins' and the reading's, never the tangent warp: pins say
    themselves which point goes where (a pin added where the warped matching
    was right can move pairs the warp had placed).
    """
    closed = src.closed
    if not closed:  # the ends of open curves are pins too
        pinned = np.unique(np.vstack([[[0, 0]], pinned, [[P.shape[0] - 1, Q.shape[0] - 1]]]), axis=0)
    if params.matcher == "default":
        idx1, idx2 = _persistent(src, idx1, params), _persistent(tgt, idx2, params)
    idx1, idx2 = np.union1d(idx1, pinned[:, 0]), np.union1d(idx2, pinned[:, 1])
    rows, cols = np.searchsorted(idx1, pinned[:, 0]), np.searchsorted(idx2, pinned[:, 1])
    vp1, vp2 = vertex_params(P, closed), vertex_params(Q, closed)
    if params.matcher == "paper":
        cost = correspondence_cost(P, idx1, Q, idx2, params.weights, closed)

        def solve(sub):
            kept = prune_one_to_one(open_dp(sub)[1], sub)
            last = np.array(sub.shape) - 1
            return kept[((kept > 0) & (kept < last)).all(axis=1)]

        prior = None
        predict = pin_prediction(vp1[pinned[:, 0]], vp2[pinned[:, 1]], closed)
    else:
        prior = global_alignment(P, Q, rotation=params.rotation) if closed else open_alignment(P, Q, rotation=params.rotation)
        reading = None
        if closed:
            # A reading that agrees with the pins also predicts the stretches far from them.
            shift = np.angle(np.mean(np.exp(2j * np.pi * (vp2[pinned[:, 1]] - vp1[pinned[:, 0]]))))
            reading = prior.reading_near(shift / (2 * np.pi))
        predict = pin_prediction(vp1[pinned[:, 0]], vp2[pinned[:, 1]], closed, reading)
        dev = _param_deviation(vp2[idx2], predict(vp1[idx1]), closed)
        penalty = params.prior_weight * (dev / params.prior_sigma) ** 2
        seg1, seg2 = segment_of(idx1.size, rows, closed), segment_of(idx2.size, cols, closed)
        need = _worth_computing(penalty, params.skip_cost, closed) & (seg1[:, None] == seg2[None, :])
        need &= (seg1 >= 0)[:, None]
        need[rows, cols] = True
        theta = prior.rotation_rad
        if closed:
            theta = float(prior.rotations_rad[int(round(shift / (2 * np.pi) * prior.residuals.size)) % prior.residuals.size])
            if params.rotation == "none":  # the fit at the pins' offset, held upright
                theta = float(np.angle(held_rotation(theta)))
        cost = correspondence_cost(P, idx1, Q, idx2, params.weights, closed, theta_ref_rad=theta, need=need) + penalty
        solve = lambda sub: open_skip_dp(sub, params.skip_cost, params.skip_cost)[1]  # noqa: E731
    kept = segment_pairs(cost, rows, cols, closed, solve)
    pairs = np.column_stack([idx1[kept[:, 0]], idx2[kept[:, 1]]])
    return cyclic_sorted(pairs, closed), prior, predict, idx1, idx2


def _nearest_vertex(u: np.ndarray, target: float, closed: bool) -> int:
    d = np.abs(u - (target % 1.0 if closed else target))
    if closed:
        d = np.minimum(d, 1.0 - d)
    return int(np.argmin(d))
