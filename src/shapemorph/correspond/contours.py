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
``ContourMatchParams.rotation``; 0 for similar contours, 1 at most).  Every quantity is independent of the order of the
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
held upright unless the contours that read turned hold most of the length.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from scipy.optimize import linear_sum_assignment
from scipy.spatial import cKDTree

from shapemorph.correspond.prior import check_rotation, choose_offsets, cone_projection, global_alignment
from shapemorph.errors import InvalidShapeError
from shapemorph.geometry.nesting import points_in_polygon
from shapemorph.geometry.arclength import resample_uniform
from shapemorph.geometry.contour import area_centroid, orientation, signed_area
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

_N_SAMPLES = 256  # arc-length samples per contour for the shape similarity
_GRID = 96  # grid cells per side when searching a point inside a body
_MAX_BOUNDARY = 512  # boundary vertices used for clearance
# Contour pairs whose shape similarity is evaluated at once: 2,048 x _N_SAMPLES complex
# values (8 MiB) per array.
_PAIR_CHUNK = 2048
# Clearance: (point, edge) pairs measured all at once below this, else via a k-d tree
# and the _NEAREST tree points nearest to each point.
_DISTANCE_CHUNK = 1 << 20
_NEAREST = 16


@dataclass(frozen=True)
class ContourMatchParams:
    """Weights of the contour correspondence cost.

    Attributes
    ----------
    position_weight : float
        Weight of the centroid distance (normalised frame: bounding-box
        diagonal 1).
    size_weight : float
        Weight of ``|log(s_i / s_j)|``, ``s`` the square root of the area.
    shape_weight : float
        Weight of the shape dissimilarity (global-alignment residual, in [0, 1]).
    unmatched_cost : float
        Cost of leaving one contour without a partner (it then vanishes or
        appears).  A pair costing more than twice this is never made.
    rotation : {"auto", "none", "free"}
        Which reading of each contour pair the global alignment takes (see
        :func:`~shapemorph.correspond.prior.global_alignment`), for the
        shape term and for the whole-shape similarity; the same setting as
        :attr:`~shapemorph.params.MatchParams.rotation`.
    """

    position_weight: float = 1.0
    size_weight: float = 0.5
    shape_weight: float = 1.0
    unmatched_cost: float = 1.0
    rotation: str = "auto"

    def __post_init__(self) -> None:
        for name in ("position_weight", "size_weight", "shape_weight"):
            if not getattr(self, name) >= 0.0:
                raise InvalidShapeError(f"{name} must be >= 0, got {getattr(self, name)}")
        if not self.unmatched_cost > 0.0:
            raise InvalidShapeError(f"unmatched_cost must be positive, got {self.unmatched_cost}")
        check_rotation(self.rotation)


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


# --------------------------------------------------------------------------- geometry
def _ccw(points: np.ndarray) -> np.ndarray:
    return points if orientation(points) >= 0 else points[::-1]


def _descriptors(shape: Shape) -> tuple[np.ndarray, np.ndarray]:
    """Normalised centroids ``(n, 2)`` and sizes ``(n,)`` of the contours of a shape."""
    lo, hi = shape.bounds
    diag = float(np.hypot(*(hi - lo)))
    centre = 0.5 * (lo + hi)
    # In the normalised frame first: areas of a shape near 1e-200 in size would underflow.
    unit = [(c - centre) / diag for c in shape.contours]
    cents = np.array([area_centroid(u) for u in unit]).reshape(-1, 2)
    sizes = np.sqrt(np.maximum([abs(signed_area(u)) for u in unit], 1e-300))
    return cents, sizes


@dataclass(frozen=True)
class _ContourFeatures:
    """What the pair cost needs of every contour of one shape, computed once.

    ``spectra`` are the FFTs of the centred complex arc-length samples of each
    contour (counter-clockwise) and ``energy`` their squared norms, exactly as
    :func:`~shapemorph.correspond.prior.global_alignment` computes them; None
    when the shape term is not used.
    """

    centroids: np.ndarray
    sizes: np.ndarray
    spectra: np.ndarray | None
    energy: np.ndarray | None


def _features(shape: Shape, with_shape: bool) -> _ContourFeatures:
    cents, sizes = _descriptors(shape)
    if not with_shape:
        return _ContourFeatures(cents, sizes, None, None)
    spectra = np.empty((shape.n_contours, _N_SAMPLES), dtype=np.complex128)
    energy = np.empty(shape.n_contours)
    # At the shape's unit size, by a power of two (exact, so the residuals are the same
    # to the bit): squared norms of contours near 1e100 or 1e-100 would overflow or underflow.
    lo, hi = shape.bounds
    size = float(np.max(hi - lo))
    exponent = -int(np.frexp(size)[1]) if np.isfinite(size) and size > 0.0 else 0
    for k, c in enumerate(shape.contours):  # one resampling per contour, not per pair
        z = resample_uniform(_ccw(c), True, _N_SAMPLES) @ np.array([1.0, 1.0j])
        z = np.ldexp(z.real, exponent) + 1j * np.ldexp(z.imag, exponent)
        z = z - z.mean()
        energy[k] = float(np.vdot(z, z).real)
        spectra[k] = np.fft.fft(z)
    return _ContourFeatures(cents, sizes, spectra, energy)


def _alignment_residuals(
    fs: _ContourFeatures, ft: _ContourFeatures, i: np.ndarray, j: np.ndarray, rotation: str
) -> np.ndarray:
    """``global_alignment(..., rotation=rotation).residual`` of the contour pairs ``(i[k], j[k])``, vectorised.

    The same readings (:func:`~shapemorph.correspond.prior.choose_offsets`)
    on the same samples, so the values agree bit for bit.
    """
    out = np.empty(i.size)
    for s in range(0, i.size, _PAIR_CHUNK):
        a, b = i[s : s + _PAIR_CHUNK], j[s : s + _PAIR_CHUNK]
        _, _, _, residual, _ = choose_offsets(fs.spectra[a], ft.spectra[b], fs.energy[a], ft.energy[b], rotation)
        out[s : s + _PAIR_CHUNK] = residual
    return out


def _pair_cost(
    fs: _ContourFeatures, ft: _ContourFeatures, i: np.ndarray, j: np.ndarray, params: ContourMatchParams
) -> np.ndarray:
    pos = np.linalg.norm(fs.centroids[i][:, None, :] - ft.centroids[j][None, :, :], axis=-1)
    size = np.abs(np.log(fs.sizes[i][:, None] / ft.sizes[j][None, :]))
    shape_term = np.zeros((i.size, j.size))
    if params.shape_weight > 0.0 and i.size and j.size:
        pairs = _alignment_residuals(fs, ft, np.repeat(i, j.size), np.tile(j, i.size), params.rotation)
        shape_term = pairs.reshape(i.size, j.size)
    return params.position_weight * pos + params.size_weight * size + params.shape_weight * shape_term


def contour_cost(
    source: Shape,
    target: Shape,
    source_idx: Sequence[int],
    target_idx: Sequence[int],
    params: ContourMatchParams | None = None,
) -> np.ndarray:
    """Pair costs between some contours of two shapes.

    Parameters
    ----------
    source, target : Shape
    source_idx, target_idx : sequence of int
        The contours compared.
    params : ContourMatchParams, optional

    Returns
    -------
    (len(source_idx), len(target_idx)) ndarray
    """
    params = params or ContourMatchParams()
    with_shape = params.shape_weight > 0.0
    i = np.asarray(source_idx, dtype=np.intp).reshape(-1)
    j = np.asarray(target_idx, dtype=np.intp).reshape(-1)
    return _pair_cost(_features(source, with_shape), _features(target, with_shape), i, j, params)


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
        p, q = _ccw(source.contours[i]), _ccw(target.contours[j])
        g = global_alignment(p, q, n_samples=_N_SAMPLES, rotation=rotation)
        z = resample_uniform(p, True, _N_SAMPLES) @ np.array([1.0, 1.0j])
        w = resample_uniform(q, True, _N_SAMPLES, offset=g.offset) @ np.array([1.0, 1.0j])
        perim = float(np.abs(np.diff(np.append(z, z[0]))).sum())
        zs.append(z)
        ws.append(w)
        wts.append(np.full(_N_SAMPLES, perim / _N_SAMPLES))
        turned += 0.0 if g.upright else perim
    if zs:
        wt = np.concatenate(wts)
        upright = rotation == "none" or (rotation == "auto" and turned <= 0.5 * float(wt.sum()))
        fit = fit_similarity(np.concatenate(zs), np.concatenate(ws), wt)
        if fit is not None and upright:
            fit = complex(cone_projection(fit[0])), fit[1]
        if fit is not None:
            return ShapeSimilarity.from_complex(*fit)
    (lo_s, hi_s), (lo_t, hi_t) = source.bounds, target.bounds
    scale = float(np.hypot(*(hi_t - lo_t)) / np.hypot(*(hi_s - lo_s)))
    shift = 0.5 * (lo_t + hi_t) - scale * 0.5 * (lo_s + hi_s)
    return ShapeSimilarity(scale, 0.0, (float(shift[0]), float(shift[1])))


def _distance_to_boundary(points: np.ndarray, rings: list[np.ndarray]) -> np.ndarray:
    """Distance from each point to the nearest edge of any ring.

    Small problems measure every (point, edge) pair.  Larger ones use a k-d
    tree over points spaced at most ``h`` (the mean edge length) along the
    edges: the edge of a point's nearest tree point gives an upper bound
    ``d``, and only edges with a tree point within ``d + h / 2`` can be
    nearer; only those are measured.  Both give the minimum over all edges,
    computed with the same arithmetic: about ``M log N`` work instead of ``M N``.
    """
    a = np.vstack(rings)
    b = np.vstack([np.roll(r, -1, axis=0) for r in rings])
    d = b - a
    dd = np.maximum((d * d).sum(axis=1), 1e-300)
    points = np.asarray(points, dtype=np.float64).reshape(-1, 2)

    def exact(p: np.ndarray, e: np.ndarray) -> np.ndarray:
        u = np.clip(((p - a[e]) * d[e]).sum(axis=-1) / dd[e], 0.0, 1.0)
        return np.linalg.norm(p - (a[e] + u[..., None] * d[e]), axis=-1)

    if len(points) * len(a) <= _DISTANCE_CHUNK:
        return exact(points[:, None, :], np.arange(len(a))[None, :]).min(axis=1)
    length = np.sqrt((d * d).sum(axis=1))
    spacing = max(float(length.sum()) / len(a), 1e-300)
    per_edge = np.maximum(1, np.ceil(length / spacing)).astype(np.intp)
    owner = np.repeat(np.arange(len(a)), per_edge)
    step = np.arange(owner.size) - np.repeat(np.cumsum(per_edge) - per_edge, per_edge)
    tree = cKDTree(a[owner] + ((step + 0.5) / per_edge[owner])[:, None] * d[owner])
    k = min(_NEAREST, owner.size)
    reach, nearest = tree.query(points, k=k)
    reach, nearest = reach.reshape(len(points), k), nearest.reshape(len(points), k)
    out = exact(points[:, None, :], owner[nearest]).min(axis=1)
    extent = float(np.abs(a).max()) + float(np.abs(points).max())
    radius = (exact(points, owner[nearest[:, 0]]) + 0.5 * spacing) * (1.0 + 1e-9) + 1e-12 * extent
    # Where the k-th nearest tree point is still within the radius, more edges may be nearer.
    for i in np.flatnonzero((reach[:, -1] <= radius) & (k < owner.size)):
        e = owner[np.asarray(tree.query_ball_point(points[i], radius[i]), dtype=np.intp)]
        out[i] = min(out[i], float(exact(points[i], e).min()))
    return out


def _inside_body(points: np.ndarray, rings: list[np.ndarray]) -> np.ndarray:
    """Whether each point lies inside ``rings[0]`` and outside every other ring.

    Only points within (a slightly padded) bounding box of a hole are tested
    against it; outside the box the crossing test cannot find it odd.
    """
    inside = points_in_polygon(points, rings[0])
    for r in rings[1:]:
        lo, hi = r.min(axis=0), r.max(axis=0)
        pad = 1e-6 * float(np.max(hi - lo)) + 1e-9 * float(np.abs(r).max())
        test = inside & np.all((points >= lo - pad) & (points <= hi + pad), axis=1)
        if test.any():
            inside[test] = ~points_in_polygon(points[test], r)
    return inside


def _body_rings(shape: Shape, outer: int, holes: Sequence[int]) -> list[np.ndarray]:
    rings = [shape.contours[outer]] + [shape.contours[h] for h in holes]
    return [r if len(r) <= _MAX_BOUNDARY else resample_uniform(r, True, _MAX_BOUNDARY) for r in rings]


def _body_point_finder(rings: list[np.ndarray]) -> Callable[[np.ndarray], np.ndarray]:
    """A function ``near -> point`` for :func:`point_inside_body` on one body.

    The grid, its inside test and its clearances are computed once, so that
    many holes shrinking into one body cost one grid between them.
    """
    lo, hi = rings[0].min(axis=0), rings[0].max(axis=0)
    u = (np.arange(_GRID) + 0.5) / _GRID
    gx, gy = np.meshgrid(lo[0] + u * (hi[0] - lo[0]), lo[1] + u * (hi[1] - lo[1]))
    grid = np.column_stack([gx.ravel(), gy.ravel()])
    grid = grid[_inside_body(grid, rings)]
    grid_clearance = _distance_to_boundary(grid, rings) if len(grid) else np.zeros(0)

    def find(near: np.ndarray) -> np.ndarray:
        near = np.asarray(near, dtype=np.float64)
        if _inside_body(near[None], rings)[0]:
            cand = np.vstack([grid, near[None]])
            clearance = np.append(grid_clearance, _distance_to_boundary(near[None], rings))
        else:
            cand, clearance = grid, grid_clearance
        if cand.shape[0] == 0:  # a sliver thinner than the grid: its vertex mean
            return rings[0].mean(axis=0)
        ok = clearance >= 0.5 * clearance.max()
        if ok[-1] and np.allclose(cand[-1], near):
            return cand[-1].copy()
        good = cand[ok]
        return good[np.argmin(np.linalg.norm(good - near, axis=1))].copy()

    return find


def point_inside_body(shape: Shape, outer: int, near: np.ndarray, exclude: Sequence[int] = ()) -> np.ndarray:
    """A point well inside one body of ``shape``, near ``near``.

    The body is outer contour ``outer`` minus its holes (except those in
    ``exclude``).  Among grid points whose distance to the body's boundary is
    at least half the largest such distance, the one nearest to ``near`` is
    returned; ``near`` itself if it qualifies.
    """
    holes = [h for h in shape.holes_of(outer) if h not in exclude]
    return _body_point_finder(_body_rings(shape, outer, holes))(near)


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
        sim = _fit_similarity(source, target, [(0, 0)] if source.closed[0] else [], params.rotation)
        return ContourCorrespondence(source, target, (ContourPair(0, 0),), sim)
    fixed_s = {i for i, _ in given}
    fixed_t = {j for _, j in given}
    pair_of: dict[int, tuple[int, float]] = {i: (j, 0.0) for i, j in given if i >= 0}
    with_shape = params.shape_weight > 0.0
    feat_s, feat_t = _features(source, with_shape), _features(target, with_shape)
    holes_s, holes_t = _holes_by_outer(source), _holes_by_outer(target)

    def assign(idx_s: list[int], idx_t: list[int]) -> None:
        cost = _pair_cost(feat_s, feat_t, np.asarray(idx_s, np.intp), np.asarray(idx_t, np.intp), params)
        for a, b, c in _assign(cost, params.unmatched_cost):
            pair_of[idx_s[a]] = (idx_t[b], c)

    # Outer contours; two shapes with outer contours keep at least one pair (the cheapest), so
    # that a shape never morphs by vanishing whole while another appears.
    free_s = [i for i in source.outers if i not in fixed_s]
    free_t = [j for j in target.outers if j not in fixed_t]
    assign(free_s, free_t)
    if free_s and free_t and not any(source.closed[i] and not source.holes[i] for i in pair_of):
        cost = _pair_cost(feat_s, feat_t, np.asarray(free_s, np.intp), np.asarray(free_t, np.intp), params)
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
        cost = _open_curve_cost(source, target, open_s, open_t, params)
        for a, b, c in _assign(cost, params.unmatched_cost):
            pair_of[open_s[a]] = (open_t[b], c)
    matched = [(i, j) for i, (j, _) in pair_of.items() if j >= 0]
    sim = _fit_similarity(source, target, [(i, j) for i, j in matched if source.closed[i]], params.rotation)
    matched_t = {j: i for i, j in matched}
    outer_back = {j: i for i, j in outer_match.items()}
    # One grid per body, however many holes shrink into it.
    finders: dict[tuple[str, int], Callable[[np.ndarray], np.ndarray]] = {}

    def inside_body(side: str, shape: Shape, outer: int, holes: dict[int, list[int]], near: np.ndarray):
        if (side, outer) not in finders:
            finders[side, outer] = _body_point_finder(_body_rings(shape, outer, holes.get(outer, ())))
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
        return to_other(_centre(shape, owner))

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


def _centre(shape: Shape, k: int) -> np.ndarray:
    """Area centroid of a closed contour, vertex mean of an open curve."""
    c = shape.contours[k]
    return area_centroid(c) if shape.closed[k] else c.mean(axis=0)


def _open_curve_cost(
    source: Shape, target: Shape, idx_s: list[int], idx_t: list[int], params: ContourMatchParams
) -> np.ndarray:
    """Pair costs of open curves: centroid distance and log length ratio, in each shape's normalised frame."""

    def describe(shape: Shape, idx: list[int]) -> tuple[np.ndarray, np.ndarray]:
        lo, hi = shape.bounds
        diag = float(np.hypot(*(hi - lo))) or 1.0
        centres = np.array([(_centre(shape, k) - 0.5 * (lo + hi)) / diag for k in idx])
        lengths = np.array([np.linalg.norm(np.diff(shape.contours[k], axis=0), axis=1).sum() / diag for k in idx])
        return centres, np.maximum(lengths, 1e-300)

    cs, ls = describe(source, idx_s)
    ct, lt = describe(target, idx_t)
    pos = np.linalg.norm(cs[:, None, :] - ct[None, :, :], axis=-1)
    size = np.abs(np.log(ls[:, None] / lt[None, :]))
    return params.position_weight * pos + params.size_weight * size
