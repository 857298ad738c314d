"""Which contour of one shape becomes which contour of the other.

Outer contours are paired with outer contours, then the holes of each
matched pair of outer contours with each other, each by an optimal
assignment (:func:`scipy.optimize.linear_sum_assignment`) on the cost

``position_weight * |c_i - c_j| + size_weight * |log(s_i / s_j)| + shape_weight * r_ij``

where ``c`` is a contour's area centroid and ``s`` the square root of its
area, both in its shape's normalised frame (the *whole* shape translated and
scaled so that its bounding box is centred and has diagonal 1), and ``r_ij``
is the paper's shape similarity on whole contours: the relative residual of
the similarity fit at the reading the global alignment takes
(:func:`~shapemorph.correspond.prior.global_alignment` under
``ContourMatchParams.rotation``, the morph's ``rotation`` by default; 0 for similar contours, 1 at most).  Every quantity is independent of the order of the
contours in the file and of their start vertices.  A contour may also stay
unmatched at ``unmatched_cost``, and then vanishes (or appears) at a point:

- a hole grows from / shrinks into a point *inside the body that holds it*
  on the other side: the whole-shape similarity maps the hole's centroid
  there, and the point of the matched outer contour's body (its inside minus
  its holes) nearest to that image, among those at least half the body's
  largest clearance from its boundary, is taken;
- an outer contour (with its holes) grows from / shrinks into the image of
  its centroid under the whole-shape similarity.

The whole-shape similarity is the least-squares similarity between all
matched contours, sampled uniformly in arc length and put in
correspondence by their global alignments; with ``rotation="auto"`` it is
held upright unless the contours that read turned hold most of the length,
with ``"none"`` always (:func:`~shapemorph.correspond.prior.held_similarity`).
Contour pairs the user gives say which contour goes where, not that the
shape turns: two contours that swap places read upright, each of them
upright, unless ``rotation="free"``.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from shapemorph.correspond.body_point import body_point_finder, body_rings, point_inside_body
from shapemorph.correspond.contour_cost import (
    N_SAMPLES,
    ContourMatchParams,
    ccw,
    centre,
    contour_cost,
    contour_features,
    open_curve_cost,
    pair_cost,
)
from shapemorph.correspond.prior import global_alignment, held_similarity
from shapemorph.geometry.arclength import resample_uniform
from shapemorph.geometry.contour import area_centroid
from shapemorph.geometry.similarity import ShapeSimilarity, fit_similarity
from shapemorph.shape import Shape

__all__ = [
    "ContourCorrespondence",
    "ContourMatchParams",
    "ContourPair",
    "ShapeSimilarity",
    "contour_cost",
    "match_contours",
    "point_inside_body",
]


@dataclass(frozen=True)
class ContourPair:
    """One entry of a contour correspondence.

    Attributes
    ----------
    source, target : int
        Contour indices in the source and target shapes; ``-1`` where the
        contour has no partner (``target == -1``: it vanishes; ``source ==
        -1``: it appears).
    point : tuple of float or None
        For an unmatched contour, the point it shrinks into (in the target's
        coordinates) or grows from (in the source's); None for a pair.
    cost : float
        The assignment cost of the pair (``unmatched_cost`` if unmatched,
        0 for a user-given pair).
    """

    source: int
    target: int
    point: tuple[float, float] | None = None
    cost: float = 0.0


@dataclass(frozen=True, eq=False)
class ContourCorrespondence:
    """Contour pairs of two shapes.

    Attributes
    ----------
    source, target : Shape
    pairs : tuple of ContourPair
        Every contour of both shapes appears exactly once.  Pairs with a
        source contour come first in source order, then the contours that
        appear, in target order.
    similarity : ShapeSimilarity
        The whole-shape similarity (source onto target).
    """

    source: Shape
    target: Shape
    pairs: tuple[ContourPair, ...]
    similarity: ShapeSimilarity

    @property
    def index_pairs(self) -> list[tuple[int, int]]:
        """``[(i, j), ...]`` with ``-1`` for a missing partner."""
        return [(p.source, p.target) for p in self.pairs]


def _assign(cost: np.ndarray, unmatched_cost: float) -> list[tuple[int, int, float]]:
    """Optimal assignment where each row or column may stay unmatched at ``unmatched_cost``."""
    n, m = cost.shape
    if n == 0 or m == 0:
        return []
    big = 1e6 * (1.0 + float(np.abs(cost).max()) + unmatched_cost)
    full = np.full((n + m, m + n), big)
    full[:n, :m] = cost
    full[np.arange(n), m + np.arange(n)] = unmatched_cost
    full[n + np.arange(m), np.arange(m)] = unmatched_cost
    full[n:, m:] = 0.0
    from scipy.optimize import linear_sum_assignment  # scipy.optimize takes half a second to import

    rows, cols = linear_sum_assignment(full)
    return [(int(r), int(c), float(cost[r, c])) for r, c in zip(rows, cols) if r < n and c < m]


def _fit_similarity(
    source: Shape, target: Shape, pairs: list[tuple[int, int]], rotation: str
) -> ShapeSimilarity:
    """Least-squares similarity from the matched contours (bounding boxes if none).

    Each pair is put in correspondence by its global alignment under
    ``rotation``; the similarity is held upright (its rotation within the
    cone) unless the pairs that read turned hold most of the length.
    """
    zs, ws, wts = [], [], []
    turned = 0.0
    # A canonical order (by position): the sums, hence every later tie-break, do not
    # depend on the order of the contours in the files.
    key = {i: tuple(area_centroid(source.contours[i])) for i, _ in pairs}
    for i, j in sorted(pairs, key=lambda p: key[p[0]]):
        p, q = ccw(source.contours[i]), ccw(target.contours[j])
        g = global_alignment(p, q, n_samples=N_SAMPLES, rotation=rotation)
        z = resample_uniform(p, True, N_SAMPLES) @ np.array([1.0, 1.0j])
        w = resample_uniform(q, True, N_SAMPLES, offset=g.offset) @ np.array([1.0, 1.0j])
        perim = float(np.abs(np.diff(np.append(z, z[0]))).sum())
        zs.append(z)
        ws.append(w)
        wts.append(np.full(N_SAMPLES, perim / N_SAMPLES))
        turned += 0.0 if g.upright else perim
    if zs:
        wt = np.concatenate(wts)
        upright = rotation == "none" or (rotation == "auto" and turned <= 0.5 * float(wt.sum()))
        fit = (held_similarity if upright else fit_similarity)(np.concatenate(zs), np.concatenate(ws), wt)
        if fit is not None:
            return ShapeSimilarity.from_complex(*fit)
    (lo_s, hi_s), (lo_t, hi_t) = source.bounds, target.bounds
    scale = float(np.hypot(*(hi_t - lo_t)) / np.hypot(*(hi_s - lo_s)))
    shift = 0.5 * (lo_t + hi_t) - scale * 0.5 * (lo_s + hi_s)
    return ShapeSimilarity(scale, 0.0, (float(shift[0]), float(shift[1])))


# --------------------------------------------------------------------------- matching
def _check_pairs(source: Shape, target: Shape, contour_pairs) -> list[tuple[int, int]]:
    out, seen_s, seen_t = [], set(), set()
    for item in contour_pairs:
        try:
            i, j = (int(v) for v in item)
        except (TypeError, ValueError):
            raise ValueError(f"contour_pairs: expected pairs of contour indices, got {item!r}") from None
        if i == -1 and j == -1 or not (-1 <= i < source.n_contours) or not (-1 <= j < target.n_contours):
            raise ValueError(
                f"contour_pairs: ({i}, {j}) is out of range: the source has contours 0..{source.n_contours - 1}, "
                f"the target 0..{target.n_contours - 1} (-1: no partner)"
            )
        if i in seen_s and i >= 0 or j in seen_t and j >= 0:
            raise ValueError(f"contour_pairs: contour in ({i}, {j}) is paired twice")
        if i >= 0 and j >= 0 and source.holes[i] != target.holes[j]:
            raise ValueError(f"contour_pairs: ({i}, {j}) pairs a hole with an outer contour")
        if i >= 0 and j >= 0 and source.closed[i] != target.closed[j]:
            raise ValueError(f"contour_pairs: ({i}, {j}) pairs an open curve with a closed contour")
        seen_s.add(i)
        seen_t.add(j)
        out.append((i, j))
    return out


def match_contours(
    source: Shape,
    target: Shape,
    *,
    contour_pairs: Sequence[tuple[int, int]] | None = None,
    params: ContourMatchParams | None = None,
) -> ContourCorrespondence:
    """Pair the contours of two shapes.

    Parameters
    ----------
    source, target : Shape
    contour_pairs : sequence of (int, int), optional
        Pairs the user fixes, ``(i, j)`` = source contour ``i`` becomes
        target contour ``j`` (``-1``: no partner).  Holes may only be paired
        when their outer contours are paired (given or found).  The contours
        not named are paired automatically.
    params : ContourMatchParams, optional

    Returns
    -------
    ContourCorrespondence

    Raises
    ------
    ValueError
        If ``contour_pairs`` names a contour out of range or twice, pairs a
        hole with an outer contour, or pairs holes whose outers are not paired.
    """
    params = params or ContourMatchParams()
    given = _check_pairs(source, target, contour_pairs or ())
    if source.n_contours == target.n_contours == 1 and source.closed == target.closed and not given:
        # One contour each: they pair, and their similarity is the shape's.
        sim = _fit_similarity(source, target, [(0, 0)] if source.closed[0] else [], params.rotation_mode)
        return ContourCorrespondence(source, target, (ContourPair(0, 0),), sim)
    fixed_s = {i for i, _ in given}
    fixed_t = {j for _, j in given}
    pair_of: dict[int, tuple[int, float]] = {i: (j, 0.0) for i, j in given if i >= 0}
    with_shape = params.shape_weight > 0.0
    feat_s, feat_t = contour_features(source, with_shape), contour_features(target, with_shape)
    holes_s, holes_t = _holes_by_outer(source), _holes_by_outer(target)

    def assign(idx_s: list[int], idx_t: list[int]) -> None:
        cost = pair_cost(feat_s, feat_t, np.asarray(idx_s, np.intp), np.asarray(idx_t, np.intp), params)
        for a, b, c in _assign(cost, params.unmatched_cost):
            pair_of[idx_s[a]] = (idx_t[b], c)

    # Outer contours; two shapes with outer contours keep at least one pair (the cheapest), so
    # that a shape never morphs by vanishing whole while another appears.
    free_s = [i for i in source.outers if i not in fixed_s]
    free_t = [j for j in target.outers if j not in fixed_t]
    assign(free_s, free_t)
    if free_s and free_t and not any(source.closed[i] and not source.holes[i] for i in pair_of):
        cost = pair_cost(feat_s, feat_t, np.asarray(free_s, np.intp), np.asarray(free_t, np.intp), params)
        a, b = np.unravel_index(int(np.argmin(cost)), cost.shape)
        pair_of[free_s[a]] = (free_t[b], float(cost[a, b]))
    outer_match = {i: j for i, (j, _) in pair_of.items() if j >= 0 and not source.holes[i]}
    for i, j in given:
        if i >= 0 and j >= 0 and source.holes[i] and outer_match.get(source.parents[i]) != target.parents[j]:
            raise ValueError(f"contour_pairs: holes ({i}, {j}) belong to outer contours that are not paired")
    # Holes: only between matched outer contours, after the user's hole pairs.
    for i, j in outer_match.items():
        assign([h for h in holes_s.get(i, ()) if h not in fixed_s],
               [h for h in holes_t.get(j, ()) if h not in fixed_t])
    # Open curves (strokes): among themselves, by position and length.
    open_s = [i for i in source.open_curves if i not in fixed_s]
    open_t = [j for j in target.open_curves if j not in fixed_t]
    if open_s and open_t:
        cost = open_curve_cost(source, target, open_s, open_t, params)
        for a, b, c in _assign(cost, params.unmatched_cost):
            pair_of[open_s[a]] = (open_t[b], c)
    matched = [(i, j) for i, (j, _) in pair_of.items() if j >= 0]
    sim = _fit_similarity(source, target, [(i, j) for i, j in matched if source.closed[i]], params.rotation_mode)
    matched_t = {j: i for i, j in matched}
    outer_back = {j: i for i, j in outer_match.items()}
    # One grid per body, however many holes shrink into it.
    finders: dict[tuple[str, int], Callable[[np.ndarray], np.ndarray]] = {}

    def inside_body(side: str, shape: Shape, outer: int, holes: dict[int, list[int]], near: np.ndarray):
        if (side, outer) not in finders:
            finders[side, outer] = body_point_finder(body_rings(shape, outer, holes.get(outer, ())))
        return finders[side, outer](near)

    def vanishing_point(shape: Shape, k: int, matched_outer: dict[int, int], other: Shape,
                        other_side: str, other_holes: dict[int, list[int]], to_other) -> np.ndarray:
        """Where contour k of ``shape``, with no partner, shrinks to (on the other side)."""
        parent = shape.parents[k]
        if shape.holes[k] and parent in matched_outer:
            # Shrinks into the matched body, clear of the other side's holes.
            near = to_other(area_centroid(shape.contours[k]))
            return inside_body(other_side, other, matched_outer[parent], other_holes, near)
        # An outer contour or an open curve, or a hole going with its unmatched outer contour.
        owner = parent if shape.holes[k] else k
        return to_other(centre(shape, owner))

    pairs = []
    for i in range(source.n_contours):
        j, c = pair_of.get(i, (-1, params.unmatched_cost))
        if j >= 0:
            pairs.append(ContourPair(i, j, None, c))
            continue
        pt = vanishing_point(source, i, outer_match, target, "target", holes_t, sim.apply)
        pairs.append(ContourPair(i, -1, (float(pt[0]), float(pt[1])), params.unmatched_cost))
    for j in range(target.n_contours):
        if j in matched_t:
            continue
        pt = vanishing_point(target, j, outer_back, source, "source", holes_s, sim.inverse)
        pairs.append(ContourPair(-1, j, (float(pt[0]), float(pt[1])), params.unmatched_cost))
    return ContourCorrespondence(source, target, tuple(pairs), sim)


def _holes_by_outer(shape: Shape) -> dict[int, list[int]]:
    """``{outer: [its holes in index order]}``, as :meth:`Shape.holes_of` gives them."""
    out: dict[int, list[int]] = {}
    for k, p in enumerate(shape.parents):
        if p >= 0:
            out.setdefault(p, []).append(k)
    return out
