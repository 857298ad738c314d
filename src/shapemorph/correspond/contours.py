"""Which contour of one shape becomes which contour of the other.

Outer contours are paired with outer contours, then the holes of each
matched pair of outer contours with each other, each by an optimal
assignment (:func:`scipy.optimize.linear_sum_assignment`) on the cost

``position_weight * |c_i - c_j| + size_weight * |log(s_i / s_j)| + shape_weight * r_ij``

where ``c`` is a contour's area centroid and ``s`` the square root of its
area, both in its shape's normalised frame (the *whole* shape translated and
scaled so that its bounding box is centred and has diagonal 1), and ``r_ij``
is the paper's shape similarity on whole contours: the relative residual of
the best similarity fit over all cyclic offsets
(:func:`~shapemorph.correspond.prior.global_alignment`; 0 for similar
contours, 1 at most).  Every quantity is independent of the order of the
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
correspondence by their global alignments.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.optimize import linear_sum_assignment

from shapemorph.correspond.prior import global_alignment
from shapemorph.errors import InvalidShapeError
from shapemorph.geometry.nesting import points_in_polygon
from shapemorph.geometry.arclength import resample_uniform
from shapemorph.geometry.contour import signed_area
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
    """

    position_weight: float = 1.0
    size_weight: float = 0.5
    shape_weight: float = 1.0
    unmatched_cost: float = 1.0

    def __post_init__(self) -> None:
        for name in ("position_weight", "size_weight", "shape_weight"):
            if not getattr(self, name) >= 0.0:
                raise InvalidShapeError(f"{name} must be >= 0, got {getattr(self, name)}")
        if not self.unmatched_cost > 0.0:
            raise InvalidShapeError(f"unmatched_cost must be positive, got {self.unmatched_cost}")


@dataclass(frozen=True)
class ShapeSimilarity:
    """A similarity ``x -> scale * R(rotation_rad) x + translation`` (source onto target)."""

    scale: float
    rotation_rad: float
    translation: tuple[float, float]

    @property
    def _a(self) -> complex:
        return self.scale * complex(np.cos(self.rotation_rad), np.sin(self.rotation_rad))

    def apply(self, points: np.ndarray) -> np.ndarray:
        """Map ``(..., 2)`` source points onto the target."""
        z = np.asarray(points, dtype=np.float64) @ np.array([1.0, 1.0j])
        w = self._a * z + complex(*self.translation)
        return np.stack([w.real, w.imag], axis=-1)

    def inverse(self, points: np.ndarray) -> np.ndarray:
        """Map ``(..., 2)`` target points back onto the source."""
        w = np.asarray(points, dtype=np.float64) @ np.array([1.0, 1.0j])
        z = (w - complex(*self.translation)) / self._a
        return np.stack([z.real, z.imag], axis=-1)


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
def _centroid(points: np.ndarray) -> np.ndarray:
    """Area centroid of a closed polygon (vertex mean if it has no area)."""
    x, y = (points - points.mean(axis=0)).T
    x1, y1 = np.roll(x, -1), np.roll(y, -1)
    cross = x * y1 - x1 * y
    a = cross.sum()
    if abs(a) <= 1e-12 * float(np.sum(x * x + y * y)):
        return points.mean(axis=0)
    return points.mean(axis=0) + np.array([((x + x1) * cross).sum(), ((y + y1) * cross).sum()]) / (3.0 * a)


def _ccw(points: np.ndarray) -> np.ndarray:
    return points if signed_area(points) >= 0 else points[::-1]


def _descriptors(shape: Shape) -> tuple[np.ndarray, np.ndarray]:
    """Normalised centroids ``(n, 2)`` and sizes ``(n,)`` of the contours of a shape."""
    lo, hi = shape.bounds
    diag = float(np.hypot(*(hi - lo)))
    centre = 0.5 * (lo + hi)
    cents = np.array([(_centroid(c) - centre) / diag for c in shape.contours])
    sizes = np.sqrt(np.maximum(shape.areas, 1e-300)) / diag
    return cents, sizes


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
    cs, ss = _descriptors(source)
    ct, st = _descriptors(target)
    i = np.asarray(source_idx, dtype=np.intp)
    j = np.asarray(target_idx, dtype=np.intp)
    pos = np.linalg.norm(cs[i][:, None, :] - ct[j][None, :, :], axis=-1)
    size = np.abs(np.log(ss[i][:, None] / st[j][None, :]))
    shape_term = np.zeros((i.size, j.size))
    if params.shape_weight > 0.0:
        for a, ia in enumerate(i):  # few contours; each fit is one FFT
            for b, jb in enumerate(j):
                shape_term[a, b] = global_alignment(
                    _ccw(source.contours[ia]), _ccw(target.contours[jb]), n_samples=_N_SAMPLES
                ).residual
    return params.position_weight * pos + params.size_weight * size + params.shape_weight * shape_term


def _assign(cost: np.ndarray, unmatched_cost: float) -> list[tuple[int, int, float]]:
    """Optimal assignment where each row or column may stay unmatched at ``unmatched_cost``."""
    n, m = cost.shape
    if n == 0 or m == 0:
        return []
    big = 1e6 * (1.0 + float(np.abs(cost).max()) + unmatched_cost)
    full = np.full((n + m, m + n), big)
    full[:n, :m] = cost
    full[:n, m:] = np.where(np.eye(n, dtype=bool), unmatched_cost, big)
    full[n:, :m] = np.where(np.eye(m, dtype=bool), unmatched_cost, big)
    full[n:, m:] = 0.0
    rows, cols = linear_sum_assignment(full)
    return [(int(r), int(c), float(cost[r, c])) for r, c in zip(rows, cols) if r < n and c < m]


def _fit_similarity(source: Shape, target: Shape, pairs: list[tuple[int, int]]) -> ShapeSimilarity:
    """Least-squares similarity from the matched contours (bounding boxes if none)."""
    zs, ws, wts = [], [], []
    # A canonical order (by position): the sums, hence every later tie-break, do not
    # depend on the order of the contours in the files.
    key = {i: tuple(_centroid(source.contours[i])) for i, _ in pairs}
    for i, j in sorted(pairs, key=lambda p: key[p[0]]):
        p, q = _ccw(source.contours[i]), _ccw(target.contours[j])
        g = global_alignment(p, q, n_samples=_N_SAMPLES)
        z = resample_uniform(p, True, _N_SAMPLES) @ np.array([1.0, 1.0j])
        w = resample_uniform(q, True, _N_SAMPLES, offset=g.offset) @ np.array([1.0, 1.0j])
        perim = float(np.abs(np.diff(np.append(z, z[0]))).sum())
        zs.append(z)
        ws.append(w)
        wts.append(np.full(_N_SAMPLES, perim / _N_SAMPLES))
    if zs:
        z, w, wt = np.concatenate(zs), np.concatenate(ws), np.concatenate(wts)
        zm, wm = np.average(z, weights=wt), np.average(w, weights=wt)
        den = float(np.sum(wt * np.abs(z - zm) ** 2))
        if den > 0.0:
            a = np.sum(wt * np.conj(z - zm) * (w - wm)) / den
            if abs(a) > 0.0:
                b = wm - a * zm
                return ShapeSimilarity(float(abs(a)), float(np.angle(a)), (float(b.real), float(b.imag)))
    (lo_s, hi_s), (lo_t, hi_t) = source.bounds, target.bounds
    scale = float(np.hypot(*(hi_t - lo_t)) / np.hypot(*(hi_s - lo_s)))
    shift = 0.5 * (lo_t + hi_t) - scale * 0.5 * (lo_s + hi_s)
    return ShapeSimilarity(scale, 0.0, (float(shift[0]), float(shift[1])))


def _distance_to_boundary(points: np.ndarray, rings: list[np.ndarray]) -> np.ndarray:
    """Distance from each point to the nearest edge of any ring."""
    a = np.vstack(rings)
    b = np.vstack([np.roll(r, -1, axis=0) for r in rings])
    d = b - a
    dd = np.maximum((d * d).sum(axis=1), 1e-300)
    out = np.empty(len(points))
    step = max(1, (1 << 20) // max(1, len(a)))
    for s in range(0, len(points), step):
        p = points[s : s + step, None, :]
        u = np.clip(((p - a) * d).sum(axis=-1) / dd, 0.0, 1.0)
        out[s : s + step] = np.linalg.norm(p - (a + u[..., None] * d), axis=-1).min(axis=1)
    return out


def point_inside_body(shape: Shape, outer: int, near: np.ndarray, exclude: Sequence[int] = ()) -> np.ndarray:
    """A point well inside one body of ``shape``, near ``near``.

    The body is outer contour ``outer`` minus its holes (except those in
    ``exclude``).  Among grid points whose distance to the body's boundary is
    at least half the largest such distance, the one nearest to ``near`` is
    returned; ``near`` itself if it qualifies.
    """
    rings = [shape.contours[outer]] + [shape.contours[h] for h in shape.holes_of(outer) if h not in exclude]
    rings = [r if len(r) <= _MAX_BOUNDARY else resample_uniform(r, True, _MAX_BOUNDARY) for r in rings]
    lo, hi = rings[0].min(axis=0), rings[0].max(axis=0)
    u = (np.arange(_GRID) + 0.5) / _GRID
    gx, gy = np.meshgrid(lo[0] + u * (hi[0] - lo[0]), lo[1] + u * (hi[1] - lo[1]))
    cand = np.vstack([np.column_stack([gx.ravel(), gy.ravel()]), np.asarray(near, dtype=np.float64)[None]])
    inside = points_in_polygon(cand, rings[0])
    for r in rings[1:]:
        inside &= ~points_in_polygon(cand, r)
    cand = cand[inside]
    if cand.shape[0] == 0:  # a sliver thinner than the grid: its vertex mean
        return rings[0].mean(axis=0)
    clearance = _distance_to_boundary(cand, rings)
    ok = clearance >= 0.5 * clearance.max()
    if ok[-1] and np.allclose(cand[-1], near):
        return cand[-1].copy()
    good = cand[ok]
    return good[np.argmin(np.linalg.norm(good - near, axis=1))].copy()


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
    fixed_s = {i for i, _ in given}
    fixed_t = {j for _, j in given}
    pair_of: dict[int, tuple[int, float]] = {i: (j, 0.0) for i, j in given if i >= 0}

    # Outer contours.
    free_s = [i for i in source.outers if i not in fixed_s]
    free_t = [j for j in target.outers if j not in fixed_t]
    for a, b, c in _assign(contour_cost(source, target, free_s, free_t, params), params.unmatched_cost):
        pair_of[free_s[a]] = (free_t[b], c)
    outer_match = {i: j for i, (j, _) in pair_of.items() if j >= 0 and not source.holes[i]}
    for i, j in given:
        if i >= 0 and j >= 0 and source.holes[i] and outer_match.get(source.parents[i]) != target.parents[j]:
            raise ValueError(f"contour_pairs: holes ({i}, {j}) belong to outer contours that are not paired")
    # Holes: only between matched outer contours, after the user's hole pairs.
    for i, j in outer_match.items():
        hs = [h for h in source.holes_of(i) if h not in fixed_s]
        ht = [h for h in target.holes_of(j) if h not in fixed_t]
        for a, b, c in _assign(contour_cost(source, target, hs, ht, params), params.unmatched_cost):
            pair_of[hs[a]] = (ht[b], c)
    matched = [(i, j) for i, (j, _) in pair_of.items() if j >= 0]
    sim = _fit_similarity(source, target, matched)
    matched_t = {j: i for i, j in matched}
    outer_back = {j: i for i, j in outer_match.items()}

    pairs = []
    for i in range(source.n_contours):
        j, c = pair_of.get(i, (-1, params.unmatched_cost))
        if j >= 0:
            pairs.append(ContourPair(i, j, None, c))
            continue
        parent = source.parents[i]
        if source.holes[i] and parent in outer_match:
            # Shrinks into the matched body, clear of the target's holes.
            near = sim.apply(_centroid(source.contours[i]))
            pt = point_inside_body(target, outer_match[parent], near)
        else:
            # An outer contour, or a hole going with its unmatched outer contour.
            owner = parent if source.holes[i] else i
            pt = sim.apply(_centroid(source.contours[owner]))
        pairs.append(ContourPair(i, -1, (float(pt[0]), float(pt[1])), params.unmatched_cost))
    for j in range(target.n_contours):
        if j in matched_t:
            continue
        parent = target.parents[j]
        if target.holes[j] and parent in outer_back:
            near = sim.inverse(_centroid(target.contours[j]))
            pt = point_inside_body(source, outer_back[parent], near)
        else:
            owner = parent if target.holes[j] else j
            pt = sim.inverse(_centroid(target.contours[owner]))
        pairs.append(ContourPair(-1, j, (float(pt[0]), float(pt[1])), params.unmatched_cost))
    return ContourCorrespondence(source, target, tuple(pairs), sim)
