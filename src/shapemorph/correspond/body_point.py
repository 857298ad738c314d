"""A point deep inside a body (an outer contour minus its holes), where a contour appears or vanishes.

The point of the body nearest to a wanted one, among those at least half the
body's largest clearance from its boundary; the clearance is measured on a
grid over the body (:func:`body_point_finder`).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
from scipy.spatial import cKDTree

from shapemorph.geometry.arclength import resample_uniform
from shapemorph.geometry.nesting import points_in_polygon
from shapemorph.shape import Shape

__all__ = ["body_point_finder", "body_rings", "point_inside_body"]

_GRID = 96  # grid cells per side when searching a point inside a body
_MAX_BOUNDARY = 512  # boundary vertices used for clearance
# Clearance: (point, edge) pairs measured all at once below this, else via a k-d tree
# and the _NEAREST tree points nearest to each point.
_DISTANCE_CHUNK = 1 << 20
_NEAREST = 16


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


def body_rings(shape: Shape, outer: int, holes: Sequence[int]) -> list[np.ndarray]:
    """The outline and holes of a body, each at most ``_MAX_BOUNDARY`` vertices."""
    rings = [shape.contours[outer]] + [shape.contours[h] for h in holes]
    return [r if len(r) <= _MAX_BOUNDARY else resample_uniform(r, True, _MAX_BOUNDARY) for r in rings]


def body_point_finder(rings: list[np.ndarray]) -> Callable[[np.ndarray], np.ndarray]:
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
    return body_point_finder(body_rings(shape, outer, holes))(near)
