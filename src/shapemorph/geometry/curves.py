"""Curves as polygons: cubic Béziers and elliptical arcs flattened within a tolerance.

Used by the readers of curved outlines (SVG paths, font glyphs).  The
tolerance is relative to the bounding-box diagonal of all the curves of a
shape, so it is the same for a shape at any scale.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = [
    "COARSE_TOLERANCE_REL",
    "DEFAULT_TOLERANCE_REL",
    "EllipticalArc",
    "bbox_diagonal",
    "check_tolerance",
    "flatten_subpaths",
    "line_cubics",
    "quadratic_cubics",
]

#: Default flattening tolerance, as a fraction of the bounding-box diagonal.
#: A shape drawn to fit 1000 px has a diagonal of at most ~1414 px, so its
#: polygon is within 0.35 px of the true curve: below half a pixel.
DEFAULT_TOLERANCE_REL = 2.5e-4
_TOLERANCE_RANGE = (1e-6, 0.1)
# Points per cubic are capped so that a pathological file cannot exhaust memory.
_MAX_POINTS_PER_CUBIC = 100_000
#: Tolerance of a first pass, used only to measure the bounding box and compare areas.
COARSE_TOLERANCE_REL = 1e-2


@dataclass(frozen=True)
class EllipticalArc:
    """The arc ``center + u cos t + v sin t`` for t from ``t0`` to ``t0 + sweep``.

    ``u`` and ``v`` are conjugate semi-diameters, so the form survives any
    affine map exactly.
    """

    center: np.ndarray
    u: np.ndarray
    v: np.ndarray
    t0: float
    sweep: float
    start: np.ndarray
    end: np.ndarray

    def mapped(self, linear: np.ndarray, offset: np.ndarray) -> "EllipticalArc":
        """The arc under ``p -> linear @ p + offset``."""
        return EllipticalArc(
            linear @ self.center + offset, linear @ self.u, linear @ self.v,
            self.t0, self.sweep, linear @ self.start + offset, linear @ self.end + offset,
        )

    def cubics(self, tolerance: float) -> np.ndarray:
        """``(K, 4, 2)`` cubic Béziers within ``tolerance`` of the arc."""
        major = float(np.linalg.svd(np.column_stack([self.u, self.v]), compute_uv=False)[0])
        # Radial error of the k = 4/3 tan(d/4) fit to a unit arc of angle d is
        # (2/27) sin^6(d/4) / cos^2(d/4) <= (2/27) (d/4)^6 / cos^2(pi/8) for d <= pi/2.
        if major > 0 and tolerance > 0:
            d_max = 4.0 * (tolerance / major * 13.5 * math.cos(math.pi / 8) ** 2) ** (1 / 6)
            d_max = min(d_max, math.pi / 2)
        else:
            d_max = math.pi / 2
        m = max(1, math.ceil(abs(self.sweep) / d_max - 1e-9))
        m = min(m, _MAX_POINTS_PER_CUBIC)
        a = self.t0 + self.sweep * np.arange(m) / m
        b = self.t0 + self.sweep * np.arange(1, m + 1) / m
        k = (4.0 / 3.0) * np.tan((b - a) / 4.0)
        ca, sa, cb, sb = np.cos(a), np.sin(a), np.cos(b), np.sin(b)
        unit = np.empty((m, 4, 2))
        unit[:, 0] = np.column_stack([ca, sa])
        unit[:, 1] = np.column_stack([ca - k * sa, sa + k * ca])
        unit[:, 2] = np.column_stack([cb + k * sb, sb - k * cb])
        unit[:, 3] = np.column_stack([cb, sb])
        out = self.center + unit[..., :1] * self.u + unit[..., 1:] * self.v
        out[0, 0] = self.start
        out[-1, 3] = self.end
        return out


def line_cubics(points: np.ndarray) -> np.ndarray:
    """Cubic Béziers ``(K, 4, 2)`` for the polyline through ``(K + 1, 2)`` points."""
    p0, p1 = points[:-1], points[1:]
    third = (p1 - p0) / 3.0
    out = np.empty((len(p0), 4, 2))
    out[:, 0], out[:, 1], out[:, 2], out[:, 3] = p0, p0 + third, p1 - third, p1
    return out


def quadratic_cubics(quads: np.ndarray) -> np.ndarray:
    """Exact degree elevation of ``(K, 3, 2)`` quadratic Béziers to ``(K, 4, 2)`` cubics."""
    q0, q1, q2 = quads[:, 0], quads[:, 1], quads[:, 2]
    return np.stack([q0, q0 + 2.0 / 3.0 * (q1 - q0), q2 + 2.0 / 3.0 * (q1 - q2), q2], axis=1)


def _as_cubics(pieces: Sequence[Any], tolerance: float) -> np.ndarray:
    blocks = [p.cubics(tolerance) if isinstance(p, EllipticalArc) else p for p in pieces]
    blocks = [b for b in blocks if len(b)]
    return np.concatenate(blocks) if blocks else np.zeros((0, 4, 2))


def _sample_cubics(cubics: np.ndarray, tolerance: float, starts: np.ndarray, closed: np.ndarray
                   ) -> tuple[np.ndarray, np.ndarray]:
    """Sample chains of cubics so that every chord is within ``tolerance`` of its arc.

    ``cubics`` holds the chains one after the other, chain ``c`` from index
    ``starts[c]``; an open chain also gets its end point.  Returns the
    points, and the index of the first point of each chain.
    """
    p0, p1, p2, p3 = cubics[:, 0], cubics[:, 1], cubics[:, 2], cubics[:, 3]
    # Wang's bound: chord error <= (1/8) h^2 max|B''|, max|B''| <= 6 max|second differences|.
    second = np.maximum(
        np.hypot(*(p0 - 2 * p1 + p2).T), np.hypot(*(p1 - 2 * p2 + p3).T)
    )
    if tolerance > 0:
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            n = np.ceil(np.sqrt(0.75 * second / tolerance))
        n = np.nan_to_num(n, nan=1.0, posinf=_MAX_POINTS_PER_CUBIC)
        n = np.clip(n, 1, _MAX_POINTS_PER_CUBIC).astype(np.int64)
    else:
        n = np.ones(len(cubics), dtype=np.int64)
    # An open chain's last cubic also samples t = 1.
    ends = np.append(starts[1:], len(cubics)) - 1
    extra = np.zeros(len(cubics), dtype=np.int64)
    extra[ends[~closed]] = 1
    count = n + extra
    seg = np.repeat(np.arange(len(cubics)), count)
    first = np.cumsum(count) - count
    t = (np.arange(int(count.sum())) - first[seg]) / n[seg]
    s = 1.0 - t
    w = np.stack([s**3, 3 * s * s * t, 3 * s * t * t, t**3], axis=1)
    points = np.einsum("mk,mkd->md", w, cubics[seg])
    return points, first[starts]


def _drop_repeats(polylines: list[np.ndarray], closed: list[bool], eps: float) -> list[np.ndarray]:
    """The polylines without consecutive repeated points (nor, if closed, a last point repeating the first)."""
    sizes = np.array([len(p) for p in polylines], dtype=np.int64)
    todo = np.ones(len(polylines), dtype=bool)
    if len(polylines) > 16 and sizes.min() >= 2:
        # All at once; only the polylines that repeat a point go through the loop below.
        pts = np.concatenate(polylines)
        starts = np.concatenate([[0], np.cumsum(sizes)[:-1]])
        ends = starts + sizes - 1
        repeat = np.zeros(len(pts), dtype=bool)
        repeat[1:] = ~(np.abs(np.diff(pts, axis=0)).max(axis=1) > eps)
        repeat[starts] = False
        todo = np.logical_or.reduceat(repeat, starts)
        todo |= np.array(closed, dtype=bool) & (np.abs(pts[ends] - pts[starts]).max(axis=1) <= eps)
    out = []
    for points, is_closed, again in zip(polylines, closed, todo):
        if not again:
            out.append(points)
            continue
        if len(points) >= 2:
            keep = np.empty(len(points), dtype=bool)
            keep[0] = True
            keep[1:] = np.abs(np.diff(points, axis=0)).max(axis=1) > eps
            if not keep.all():
                points = points[keep]
            while is_closed and len(points) > 1 and np.abs(points[-1] - points[0]).max() <= eps:
                points = points[:-1]
        out.append(points)
    return out


def bbox_diagonal(polylines: Sequence[np.ndarray]) -> float:
    pts = [p for p in polylines if len(p)]
    if not pts:
        return 0.0
    allp = np.concatenate(pts)
    return float(np.hypot(*(allp.max(axis=0) - allp.min(axis=0))))


def check_tolerance(tolerance: float | None) -> float:
    """The relative flattening tolerance to use, validated.

    Raises
    ------
    ValueError
        If ``tolerance`` is not a number in [1e-6, 0.1].
    """
    if tolerance is None:
        return DEFAULT_TOLERANCE_REL
    lo, hi = _TOLERANCE_RANGE
    try:
        value = float(tolerance)
    except (TypeError, ValueError):
        raise ValueError(f"tolerance must be a number in [{lo:g}, {hi:g}], got {tolerance!r}") from None
    if not lo <= value <= hi:
        raise ValueError(
            f"tolerance must be in [{lo:g}, {hi:g}] (a fraction of the shape's diagonal), got {value:g}"
        )
    return value


def flatten_subpaths(
    subpaths: Sequence[Sequence[Any]],
    closed: Sequence[bool],
    tolerance_rel: float,
) -> list[np.ndarray]:
    """Polygons within a relative tolerance of curved subpaths.

    All subpaths are sampled together, so thousands of small ones cost
    little more than one long one.

    Parameters
    ----------
    subpaths : sequence of sequence of pieces
        Each subpath is a chain of pieces: ``(K, 4, 2)`` cubic Bézier arrays
        or :class:`EllipticalArc` objects, end to end.
    closed : sequence of bool
        Whether each subpath is closed; a closed one whose last point is not
        its first gets a straight closing edge.
    tolerance_rel : float
        Largest distance between curve and polygon, as a fraction of the
        bounding-box diagonal of all subpaths together.

    Returns
    -------
    list of (N, 2) ndarray
        One polygon per subpath; closed ones do not repeat their first point.
    """
    chains = [(list(pieces), bool(is_closed)) for pieces, is_closed in zip(subpaths, closed)]
    if not chains:
        return []
    coarse_tol = COARSE_TOLERANCE_REL * _control_diagonal(chains)
    coarse = _flatten_chains(chains, coarse_tol)
    # The coarse vertices lie on the curves, so this diagonal never exceeds the true one.
    diag = bbox_diagonal(coarse)
    eps = 1e-12 * max(diag, 1e-300)
    return _drop_repeats(_flatten_chains(chains, tolerance_rel * diag), [c for _, c in chains], eps)


def _control_diagonal(chains: list[tuple[list[Any], bool]]) -> float:
    pts = []
    for pieces, _ in chains:
        for p in pieces:
            if isinstance(p, EllipticalArc):
                r = np.abs(p.u) + np.abs(p.v)
                pts.append(np.stack([p.center - r, p.center + r]))
            elif len(p):
                pts.append(p.reshape(-1, 2))
    return bbox_diagonal(pts)


def _flatten_chains(chains: list[tuple[list[Any], bool]], tolerance: float) -> list[np.ndarray]:
    """Each chain as a polyline, all sampled at once."""
    # A quarter of the budget for fitting arcs with cubics, the rest for chords.
    blocks = [pieces[0] if len(pieces) == 1 and isinstance(pieces[0], np.ndarray)
              else _as_cubics(pieces, 0.25 * tolerance) for pieces, _ in chains]
    flags = [is_closed for _, is_closed in chains]
    lengths = np.array([len(b) for b in blocks], dtype=np.int64)
    # A closed chain that does not end where it starts gets a straight closing edge (all checked at once).
    ring = [k for k in np.flatnonzero(lengths > 0) if flags[k]]
    if ring:
        firsts = np.array([blocks[k][0, 0] for k in ring])
        lasts = np.array([blocks[k][-1, 3] for k in ring])
        for pos in np.flatnonzero((lasts != firsts).any(axis=1)):
            k = ring[pos]
            blocks[k] = np.concatenate([blocks[k], line_cubics(np.stack([lasts[pos], firsts[pos]]))])
            lengths[k] += 1
    present = lengths > 0
    out = [np.zeros((0, 2)) for _ in chains]
    if not present.any():
        return out
    starts = np.cumsum(lengths[present]) - lengths[present]
    points, first = _sample_cubics(np.concatenate([b for b in blocks if len(b)]), 0.75 * tolerance, starts,
                                   np.array(flags)[present])
    bounds = np.append(first, len(points))
    for pos, k in enumerate(np.flatnonzero(present)):
        out[k] = points[bounds[pos] : bounds[pos + 1]]
    return out
