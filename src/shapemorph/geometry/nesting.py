"""Which closed contours are holes, and which outer contour each hole belongs to.

Readers hand over the contours of one shape as they are stored in the file:
in file order, each in the orientation the file gives it.  This module decides
the nesting from the fill rule and from containment alone, so the result does
not depend on the order of the contours or on how each one was drawn except
where the fill rule says it matters (nonzero winding).

Containment is tested with one vectorised point-in-polygon test per candidate
container: a few vertices of the inner contour are tested and the majority
decides, so contours that touch at a vertex are still nested correctly.
Contours are assumed not to cross each other (true for level sets, fonts and
well-formed icons); for crossing contours the result is a reasonable guess.
"""

from __future__ import annotations

import ctypes
from collections.abc import Sequence

import numpy as np

from shapemorph import native
from shapemorph.geometry.contour import signed_area

__all__ = [
    "FILL_RULES", "assign_parents", "classify_contours", "classify_groups", "nest_contours", "orient_contours",
    "points_in_polygon", "signed_areas",
]

FILL_RULES = ("nonzero", "evenodd")

# Vertices of the inner contour tested against each candidate container.
_N_SAMPLES = 7
# Upper bound on the (points x edges) matrix built by one point-in-polygon call.
_PIP_CHUNK = 4_000_000
_PIP_DIRECT = 1 << 17  # point-edge pairs up to which all edges are tested (strips win above, measured)
_PIP_DIRECT_NATIVE = 1 << 21  # the same with the compiled test (about 1 ns a pair)


def signed_areas(contours: Sequence[np.ndarray]) -> np.ndarray:
    """Signed areas of many closed contours at once (positive if counter-clockwise).

    Parameters
    ----------
    contours : sequence of (N, 2) ndarray
        Closed contours, first point not repeated.

    Returns
    -------
    (K,) ndarray
        The same values as :func:`~shapemorph.geometry.contour.signed_area`.
    """
    if len(contours) == 0:
        return np.zeros(0)
    sizes = np.array([len(c) for c in contours], dtype=np.intp)
    if np.any(sizes == 0):
        return np.array([signed_area(c) if len(c) else 0.0 for c in contours])
    pts = np.concatenate([np.asarray(c, dtype=np.float64) for c in contours])
    starts = np.cumsum(sizes) - sizes
    owner = np.repeat(np.arange(len(sizes)), sizes)
    # Centre each contour on its mean, as signed_area does, to keep precision.
    centre = np.add.reduceat(pts, starts, axis=0) / sizes[:, None]
    pts = pts - centre[owner]
    nxt = np.arange(len(pts)) + 1
    nxt[starts + sizes - 1] = starts
    cross = pts[:, 0] * pts[nxt, 1] - pts[nxt, 0] * pts[:, 1]
    return 0.5 * np.add.reduceat(cross, starts)


def _signed_areas(contours: Sequence[np.ndarray]) -> np.ndarray:
    return signed_areas(contours)


def _normalised(contours: Sequence[np.ndarray]) -> list[np.ndarray]:
    """Copies centred and scaled to unit size, so that no product over- or underflows."""
    arrays = [np.asarray(c, dtype=np.float64) for c in contours]
    lo = np.min([c.min(axis=0) for c in arrays], axis=0)
    hi = np.max([c.max(axis=0) for c in arrays], axis=0)
    centre = 0.5 * lo + 0.5 * hi
    scale = float(np.max(0.5 * hi - 0.5 * lo))
    if not np.isfinite(scale) or scale <= 0.0:
        scale = 1.0
    return [(c - centre) / scale for c in arrays]


def points_in_polygon(points: np.ndarray, polygon: np.ndarray) -> np.ndarray:
    """Crossing-number test of ``(M, 2)`` points against a closed ``(N, 2)`` polygon.

    Large problems are cut into horizontal strips so that each point is only
    tested against the edges that reach its strip: about ``M sqrt(N)`` work
    instead of ``M N``.
    """
    m, n = len(points), len(polygon)
    if m * n <= _PIP_DIRECT_NATIVE or n < 64:
        inside = _in_ring_native(points, polygon)
        if inside is not None:
            return inside
    x0, y0 = polygon[:, 0], polygon[:, 1]
    x1, y1 = np.roll(x0, -1), np.roll(y0, -1)
    if m * n <= _PIP_DIRECT or n < 64:
        return _crossings_odd(points, x0, y0, x1, y1)
    y_lo = min(float(points[:, 1].min()), float(polygon[:, 1].min()))
    y_hi = max(float(points[:, 1].max()), float(polygon[:, 1].max()))
    n_strips = int(min(4096, max(1, np.sqrt(n))))
    height = (y_hi - y_lo) / n_strips or 1.0

    def strip(y: np.ndarray) -> np.ndarray:
        return np.clip(((y - y_lo) / height).astype(np.intp), 0, n_strips - 1)

    first, last = strip(np.minimum(y0, y1)), strip(np.maximum(y0, y1))
    span = last - first + 1
    edge = np.repeat(np.arange(n), span)
    edge_strip = first[edge] + np.arange(edge.size) - np.repeat(np.cumsum(span) - span, span)
    order = np.argsort(edge_strip, kind="stable")
    edge, edge_strip = edge[order], edge_strip[order]
    edge_bounds = np.searchsorted(edge_strip, np.arange(n_strips + 1))
    point_strip = strip(points[:, 1])
    point_order = np.argsort(point_strip, kind="stable")
    point_bounds = np.searchsorted(point_strip[point_order], np.arange(n_strips + 1))
    inside = np.zeros(m, dtype=bool)
    for b in np.flatnonzero(np.diff(point_bounds)):
        e = edge[edge_bounds[b] : edge_bounds[b + 1]]
        p = point_order[point_bounds[b] : point_bounds[b + 1]]
        if e.size:
            inside[p] = _crossings_odd(points[p], x0[e], y0[e], x1[e], y1[e])
    return inside


def _crossings_odd(
    points: np.ndarray, x0: np.ndarray, y0: np.ndarray, x1: np.ndarray, y1: np.ndarray
) -> np.ndarray:
    """Whether a rightward ray from each point crosses the edges an odd number of times."""
    inside = _crossings_odd_native(points, x0, y0, x1, y1)
    if inside is not None:
        return inside
    inside = np.zeros(len(points), dtype=bool)
    step = max(1, _PIP_CHUNK // max(1, len(x0)))
    with np.errstate(all="ignore"):  # only degenerate (non-finite) input gets here with NaN
        dy = np.where(y1 == y0, 1.0, y1 - y0)
        slope = (x1 - x0) / dy
        for start in range(0, len(points), step):
            px = points[start : start + step, 0:1]
            py = points[start : start + step, 1:2]
            straddles = (y0 > py) != (y1 > py)
            x_cross = x0 + (py - y0) * slope
            crossings = np.count_nonzero(straddles & (px < x_cross), axis=1)
            inside[start : start + step] = crossings % 2 == 1
    return inside


_U8 = np.ctypeslib.ndpointer(dtype=np.uint8, flags="C_CONTIGUOUS")


def _crossings_odd_native(points, x0, y0, x1, y1) -> np.ndarray | None:
    """:func:`_crossings_odd` in C: the same arithmetic, no (points x edges) temporaries; None without it."""
    i64, f64 = ctypes.c_int64, native.F64
    fn = native.kernel("sm_crossings_odd", None, [f64, f64, i64, f64, f64, f64, f64, i64, _U8])
    if fn is None:
        return None
    pts = np.asarray(points, dtype=np.float64)
    px, py = np.ascontiguousarray(pts[:, 0]), np.ascontiguousarray(pts[:, 1])
    edges = [np.ascontiguousarray(a, dtype=np.float64) for a in (x0, y0, x1, y1)]
    out = np.zeros(px.size, dtype=np.uint8)
    fn(px, py, px.size, *edges, edges[0].size, out)
    return out.view(bool)


def _in_ring_native(points, polygon) -> np.ndarray | None:
    """All edges of the ring tested in C, its vertices read in place; None without the kernel or for
    input that is not two (n, 2) arrays."""
    if not (np.ndim(points) == 2 and np.shape(points)[1] == 2 and np.ndim(polygon) == 2 and np.shape(polygon)[1] == 2):
        return None
    fn = native.kernel("sm_points_in_ring", None, [native.F64, ctypes.c_int64, native.F64, ctypes.c_int64, _U8])
    if fn is None:
        return None
    pts = np.ascontiguousarray(points, dtype=np.float64).reshape(-1, 2)
    ring = np.ascontiguousarray(polygon, dtype=np.float64)
    out = np.zeros(pts.shape[0], dtype=np.uint8)
    fn(pts, pts.shape[0], ring, ring.shape[0], out)
    return out.view(bool)


def _containment(
    contours: Sequence[np.ndarray], abs_area: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """All pairs ``(inner, outer)`` such that contour ``outer`` encloses contour ``inner``.

    Memory stays linear in the number of contours: candidates for each
    container come from a range of contours sorted by their left edge.
    """
    k = len(contours)
    lo = np.array([c.min(axis=0) for c in contours]).reshape(k, 2)
    hi = np.array([c.max(axis=0) for c in contours]).reshape(k, 2)
    slack = 1e-9 * float(np.hypot(*(hi.max(axis=0) - lo.min(axis=0)))) if k else 0.0
    samples = np.empty((k, _N_SAMPLES, 2))
    for i, c in enumerate(contours):
        samples[i] = c[np.floor(np.arange(_N_SAMPLES) * (len(c) / _N_SAMPLES)).astype(int)]
    by_left = np.argsort(lo[:, 0], kind="stable")
    left_sorted = lo[by_left, 0]
    inner_parts, outer_parts = [], []
    for j in range(k):
        first = np.searchsorted(left_sorted, lo[j, 0] - slack, side="left")
        last = np.searchsorted(left_sorted, hi[j, 0] + slack, side="right")
        cand = by_left[first:last]
        # A container has a strictly larger area and a bounding box around the inner one.
        cand = cand[
            (abs_area[cand] < abs_area[j])
            & (hi[cand, 0] <= hi[j, 0] + slack)
            & (lo[cand, 1] >= lo[j, 1] - slack)
            & (hi[cand, 1] <= hi[j, 1] + slack)
        ]
        if cand.size == 0:
            continue
        hits = points_in_polygon(samples[cand].reshape(-1, 2), contours[j])
        votes = hits.reshape(cand.size, _N_SAMPLES).sum(axis=1)
        inside = cand[2 * votes > _N_SAMPLES]
        inner_parts.append(inside)
        outer_parts.append(np.full(inside.size, j))
    if not inner_parts:
        return np.zeros(0, dtype=np.intp), np.zeros(0, dtype=np.intp)
    return np.concatenate(inner_parts), np.concatenate(outer_parts)


def _smallest_container(
    pairs: tuple[np.ndarray, np.ndarray], eligible: np.ndarray, abs_area: np.ndarray
) -> np.ndarray:
    """For each contour, the index of the smallest eligible contour enclosing it, or -1."""
    inner, outer = pairs
    keep = eligible[outer]
    inner, outer = inner[keep], outer[keep]
    parent = np.full(len(abs_area), -1, dtype=np.intp)
    if inner.size:
        # Sort by inner contour, then by decreasing container area: the last write wins.
        order = np.lexsort((-abs_area[outer], inner))
        parent[inner[order]] = outer[order]
    return parent


def orient_contours(contours: Sequence[np.ndarray], holes: Sequence[bool]) -> list[np.ndarray]:
    """Copies of closed contours turned counter-clockwise (outer) or clockwise (holes).

    Parameters
    ----------
    contours : sequence of (N, 2) ndarray
        Closed contours, first point not repeated.
    holes : sequence of bool
        Whether each contour is a hole.

    Returns
    -------
    list of (N, 2) ndarray
        New C-contiguous float64 arrays; the inputs are not modified.
    """
    if not contours:
        return []
    return _oriented(contours, _signed_areas(_normalised(contours)), holes)


def _oriented(
    contours: Sequence[np.ndarray], signed: np.ndarray, holes: Sequence[bool]
) -> list[np.ndarray]:
    out = []
    for c, a, hole in zip(contours, signed, holes):
        flip = (a > 0) if hole else (a < 0)
        out.append(np.ascontiguousarray(c[::-1] if flip else c, dtype=np.float64).copy())
    return out


def assign_parents(contours: Sequence[np.ndarray], holes: Sequence[bool]) -> list[int]:
    """The enclosing outer contour of each hole, when the holes are already known.

    Parameters
    ----------
    contours : sequence of (N, 2) ndarray
        Closed contours, any orientation.
    holes : sequence of bool
        Whether each contour is a hole.

    Returns
    -------
    list of int
        For each hole, the index of the smallest non-hole contour enclosing
        it, or -1 if none does; -1 for every outer contour.
    """
    if len(contours) != len(holes):
        raise ValueError(f"got {len(contours)} contours but {len(holes)} hole flags")
    if not contours:
        return []
    unit = _normalised(contours)
    abs_area = np.abs(_signed_areas(unit))
    is_hole = np.asarray(holes, dtype=bool)
    pairs = _containment(unit, abs_area)
    parent = _smallest_container(pairs, ~is_hole, abs_area)
    return [int(p) if h else -1 for p, h in zip(parent, is_hole)]


def classify_contours(
    contours: Sequence[np.ndarray], fill_rule: str = "nonzero"
) -> tuple[list[np.ndarray], list[bool], list[int]]:
    """Decide which closed contours are holes, orient them and find their parents.

    A contour is a hole when the region just inside it is not filled:

    - ``"evenodd"``: when it lies inside an odd number of other contours;
    - ``"nonzero"``: when the winding number just inside it is zero.  That
      number is the sum of the orientations (+1 counter-clockwise, -1
      clockwise) of the contours enclosing it, plus its own.

    A contour that is filled on both sides (nonzero rule, e.g. a square
    inside a square of the same direction) is not a boundary of the filled
    region; it is reported as an outer contour.

    Parameters
    ----------
    contours : sequence of (N, 2) ndarray
        Closed contours ``(x, y)`` in a y-up frame, each in its file
        orientation, first point not repeated.
    fill_rule : {"nonzero", "evenodd"}, optional
        How the file fills overlapping contours.

    Returns
    -------
    oriented : list of (N, 2) ndarray
        Copies, outer contours counter-clockwise and holes clockwise.
    holes : list of bool
        Whether each contour is a hole.
    parents : list of int
        For a hole, the index of the smallest outer contour enclosing it;
        -1 for outer contours.

    Raises
    ------
    ValueError
        If ``fill_rule`` is not one of ``"nonzero"``, ``"evenodd"``.

    Notes
    -----
    The result does not depend on the order of ``contours``; with the
    even-odd rule it does not depend on their orientations either.
    """
    if fill_rule not in FILL_RULES:
        raise ValueError(f"fill_rule must be one of {', '.join(FILL_RULES)}; got {fill_rule!r}")
    if not contours:
        return [], [], []
    contours = [np.asarray(c, dtype=np.float64) for c in contours]
    unit = _normalised(contours)
    signed = _signed_areas(unit)
    abs_area = np.abs(signed)
    pairs = _containment(unit, abs_area)
    inner, outer = pairs
    if fill_rule == "evenodd":
        depth = np.bincount(inner, minlength=len(unit))
        is_hole = depth % 2 == 1
    else:
        direction = np.where(signed >= 0, 1, -1)
        winding_inside = np.bincount(inner, weights=direction[outer], minlength=len(unit)) + direction
        is_hole = np.rint(winding_inside) == 0
    parent = _smallest_container(pairs, ~is_hole, abs_area)
    # Only crossing contours can leave a hole without an enclosing outer one.
    is_hole &= parent >= 0
    holes = [bool(h) for h in is_hole]
    parents = [int(p) if h else -1 for p, h in zip(parent, holes)]
    return _oriented(contours, signed, holes), holes, parents


def classify_groups(
    contours: Sequence[np.ndarray], groups: Sequence[tuple[Sequence[int], str]]
) -> tuple[list[bool], list[int]]:
    """Holes and parents found within each group of closed contours, each by its own fill rule.

    A drawing element (an SVG ``<path>``, a manim ``VMobject``) cuts holes
    only into itself: a contour of one element inside another element is a
    part of its own, drawn over it.

    Parameters
    ----------
    contours : sequence of (N, 2) ndarray
        All contours of the shape; only those named in ``groups`` are read.
    groups : sequence of (indices, fill_rule)
        The closed contours of each element and its fill rule (see
        :func:`classify_contours`).

    Returns
    -------
    holes : list of bool
        Per contour of ``contours`` (False outside every group).
    parents : list of int
        Index into ``contours`` of each hole's outer contour; -1 otherwise.
    """
    holes, parents = [False] * len(contours), [-1] * len(contours)
    for ring, fill_rule in groups:
        ring = list(ring)
        if len(ring) > 1:
            _, ring_holes, ring_parents = classify_contours([contours[k] for k in ring], fill_rule)
            for k, h, p in zip(ring, ring_holes, ring_parents):
                holes[k], parents[k] = h, (ring[p] if h else -1)
    return holes, parents


def nest_contours(
    contours: Sequence[np.ndarray],
    closed: Sequence[bool],
    holes: Sequence[bool] | None = None,
    parents: Sequence[int] | None = None,
    fill_rule: str = "evenodd",
) -> tuple[list[bool], list[int]]:
    """The hole flags and parents of a shape's contours, from what is known of them.

    Without ``holes`` the closed contours are classified by ``fill_rule``
    (:func:`classify_contours`); with ``holes`` but no ``parents`` each hole
    gets its smallest enclosing outer contour (:func:`assign_parents`, -1 if
    none); with both they are taken as given.  Open curves are never holes.

    Returns
    -------
    holes : list of bool
    parents : list of int
        Indices into ``contours``; -1 for an outer contour or an open curve.
    """
    ring = [k for k, c in enumerate(closed) if c]
    hole_flags, parent_idx = [False] * len(contours), [-1] * len(contours)
    if holes is None:
        if len(ring) > 1:
            _, ring_holes, ring_parents = classify_contours([contours[k] for k in ring], fill_rule)
            for k, h, p in zip(ring, ring_holes, ring_parents):
                hole_flags[k], parent_idx[k] = bool(h), (ring[p] if h else -1)
        return hole_flags, parent_idx
    hole_flags = [bool(h) for h in holes]
    if parents is not None:
        return hole_flags, [int(p) for p in parents]
    found = assign_parents([contours[k] for k in ring], [hole_flags[k] for k in ring])
    for k, p in zip(ring, found):
        parent_idx[k] = ring[p] if p >= 0 else -1
    return hole_flags, parent_idx
