"""The contour value object and its validation at the public boundary.

A contour is a C-contiguous ``(N, 2)`` float64 array of ``(x, y)`` in a y-up
frame plus an explicit ``closed`` flag.  Closed contours do not repeat their
first point and run counter-clockwise.  Validation happens once, in
:func:`as_contour`; everything inside the package trusts a :class:`Contour`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from shapemorph.errors import InvalidShapeError

__all__ = ["Contour", "area_centroid", "area_centroids", "area_moments", "as_contour", "as_contours", "bounding_box",
           "orientation", "orientations", "shape_centroid", "signed_area"]

_BLOCK_ELEMENTS = 1 << 15  # vertices per block of frames in area_moments

# Coordinates beyond these overflow sums of many points, or come near the subnormal
# floats that hold fewer digits; inside them the package computes at unit size.
_MAX_COORDINATE = 1e302
_MIN_EXTENT = 1e-302


def bounding_box(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper corners ``(2,)`` of the bounding box of ``(N, 2)`` points.

    Column by column: numpy's ``min(axis=0)`` on an ``(N, 2)`` array runs
    two-element inner loops and is about 20 times slower.
    """
    lo = np.array([points[:, 0].min(), points[:, 1].min()])
    hi = np.array([points[:, 0].max(), points[:, 1].max()])
    return lo, hi


def _unit_area(points: np.ndarray) -> tuple[float, float]:
    """Signed area of the polygon scaled to unit extent, and that extent."""
    lo, hi = bounding_box(points)
    centre = 0.5 * lo + 0.5 * hi  # a mean could overflow
    # Column by column (see bounding_box); scaled before the products so that
    # coordinates near 1e300 do not overflow them.
    x = points[:, 0] - centre[0]
    y = points[:, 1] - centre[1]
    extent = max(float(np.abs(x).max()), float(np.abs(y).max())) or 1.0
    x /= extent
    y /= extent
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y)), extent


def signed_area(points: np.ndarray) -> float:
    """Signed area of the closed polygon through ``points`` (positive if CCW).

    Parameters
    ----------
    points : (N, 2) ndarray
        Vertices, first point not repeated.

    Notes
    -----
    The area of a shape near 1e-200 in size underflows to 0 (and one near
    1e200 overflows): test the orientation with :func:`orientation`.
    """
    area, extent = _unit_area(points)
    with np.errstate(over="ignore", under="ignore"):
        return area * extent * extent


def orientation(points: np.ndarray) -> float:
    """+1 if the closed polygon through ``points`` runs counter-clockwise, -1 if clockwise, 0 if flat.

    From the area at unit size, so it holds at any scale.
    """
    return float(np.sign(_unit_area(points)[0]))


def area_moments(frames: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Twice the signed areas ``(T,)`` and first moments ``(T, 2)`` of closed frames ``(T, M, 2)``.

    ``moments / (3 * twice_area)`` is the area centroid; both sum over the
    contours of a shape (holes running the other way subtract).
    """
    n_t, n_v = frames.shape[:2]
    twice_area = np.empty(n_t)
    moments = np.empty((n_t, 2))
    # Blocks of rows with scratch reused: full-size (T, M) temporaries cost more in page
    # faults (memory handed back to the system after every call) than the arithmetic.
    rows = max(1, _BLOCK_ELEMENTS // max(1, n_v))
    cross = np.empty((min(rows, n_t), n_v))
    spare = np.empty((min(rows, n_t), max(0, n_v - 1)))
    for lo in range(0, n_t, rows):
        f = frames[lo : lo + rows]
        c, e = cross[: f.shape[0]], spare[: f.shape[0]]
        x, y = f[..., 0], f[..., 1]
        np.multiply(x[:, :-1], y[:, 1:], out=c[:, :-1])
        np.multiply(x[:, 1:], y[:, :-1], out=e)
        c[:, :-1] -= e
        c[:, -1] = x[:, -1] * y[:, 0] - x[:, 0] * y[:, -1]
        twice_area[lo : lo + rows] = c.sum(axis=1)
        # sum_i (p_i + p_{i+1}) cross_i, as batched (1, M) @ (M, 2) products (einsum is slower).
        m = np.matmul(c[:, None, :], f)[:, 0, :]
        m += np.matmul(c[:, None, :-1], f[:, 1:])[:, 0, :]
        m += c[:, -1:] * f[:, 0]
        moments[lo : lo + rows] = m
    return twice_area, moments


def area_centroids(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Area centroids ``(T, 2)`` and signed areas ``(T,)`` of the closed polygons ``(T, N, 2)``.

    A polygon with no area gets its vertex mean.  Unlike the vertex mean,
    the area centroid does not move when an outline is sampled more densely
    on one side.  Computed at unit size, so that coordinates near 1e-300 or
    1e300 neither underflow nor overflow (the areas returned may).
    """
    mean = points.mean(axis=-2)
    d = points - mean[..., None, :]
    m = np.max(np.abs(d), axis=(-2, -1))
    m = np.where((m > 0.0) & np.isfinite(m), m, 1.0)
    twice, moments = area_moments(np.ascontiguousarray(d / m[..., None, None]))
    flat = ~(np.abs(twice) > 1e-12 * np.sum((d / m[..., None, None]) ** 2, axis=(-2, -1)))
    offset = moments / np.where(flat, 1.0, 3.0 * twice)[..., None]
    return mean + np.where(flat[..., None], 0.0, offset * m[..., None]), 0.5 * twice * m * m


def area_centroid(points: np.ndarray) -> np.ndarray:
    """Area centroid ``(2,)`` of the closed polygon through ``points`` (the vertex mean if it has no area)."""
    return area_centroids(np.asarray(points, dtype=np.float64)[None])[0][0]


def shape_centroid(points: np.ndarray, splits: Sequence[int], closed: Sequence[bool], holes: Sequence[bool]) -> np.ndarray:
    """Area centroid ``(2,)`` of a shape whose contour c is ``points[splits[c]:splits[c + 1]]``.

    Holes count negatively and open curves not at all; a shape with no area
    gets the vertex mean of all its points.
    """
    mean = points.mean(axis=0)
    extent = float(np.max(np.abs(points - mean))) if points.size else 0.0
    if not (extent > 0.0 and np.isfinite(extent)):
        return mean
    unit = (points - mean) / extent
    total, moment, gross = 0.0, np.zeros(2), 0.0
    for c in range(len(splits) - 1):
        rows = unit[splits[c] : splits[c + 1]]
        if not closed[c] or rows.shape[0] < 3:
            continue
        centre, area = area_centroids(rows[None])
        weight = -abs(float(area[0])) if holes[c] else abs(float(area[0]))
        total += weight
        gross += abs(weight)
        moment += weight * centre[0]
    if not (gross > 0.0 and abs(total) > 1e-12 * gross):
        return mean
    return mean + extent * (moment / total)


@dataclass(frozen=True, eq=False)
class Contour:
    """A validated polyline.

    Attributes
    ----------
    points : (N, 2) ndarray
        Read-only float64 vertices; CCW if closed; no consecutive duplicates.
    closed : bool
        Whether the last vertex connects back to the first.
    input_index : (N,) ndarray of int
        For each vertex, its index in the caller's original point list
        (duplicates dropped and orientation reversal undone), so results can
        be reported in the caller's numbering.
    """

    points: np.ndarray
    closed: bool
    input_index: np.ndarray

    @property
    def n_vertices(self) -> int:
        """Number of vertices."""
        return int(self.points.shape[0])

    @property
    def edge_lengths(self) -> np.ndarray:
        """Lengths of the ``N`` (closed) or ``N - 1`` (open) edges."""
        p = self.points
        if self.closed:
            d = np.roll(p, -1, axis=0) - p
        else:
            d = np.diff(p, axis=0)
        return np.hypot(d[:, 0], d[:, 1])

    @property
    def perimeter(self) -> float:
        """Total edge length (including the closing edge if closed)."""
        return float(self.edge_lengths.sum())

    @property
    def diagonal(self) -> float:
        """Length of the bounding-box diagonal."""
        lo, hi = bounding_box(self.points)
        return float(np.hypot(*(hi - lo)))

    def with_points(self, points: np.ndarray) -> "Contour":
        """A contour with the same flag and numbering but moved vertices.

        The caller guarantees that ``points`` has the same length and stays a
        valid contour (used for similarity-transformed or smoothed copies).
        """
        pts = np.ascontiguousarray(points, dtype=np.float64).copy()
        pts.setflags(write=False)
        return Contour(pts, self.closed, self.input_index)


def as_contour(
    points: ArrayLike | Contour,
    *,
    closed: bool = True,
    orient: bool = True,
    name: str = "contour",
) -> Contour:
    """Validate points into a :class:`Contour`.

    Parameters
    ----------
    points : (N, 2) array_like or Contour
        Vertices ``(x, y)``.  A closed contour must not repeat its first
        point; if it does, the repeat is dropped as a duplicate.
    closed : bool, optional
        Whether the polyline is closed.  Ignored for a :class:`Contour`.
    orient : bool, optional
        Reverse closed contours that run clockwise (default).  Set to False
        for holes, which keep their clockwise order.
    name : str, optional
        Used in error messages.

    Returns
    -------
    Contour

    Raises
    ------
    InvalidShapeError
        If the array is not ``(N, 2)``, holds non-finite values, has fewer
        than 3 (closed) or 2 (open) distinct points, has zero length, or is a
        closed contour whose points are all collinear.
    """
    if isinstance(points, Contour):
        return points
    try:
        arr = np.array(points, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InvalidShapeError(f"{name}: coordinates are not numbers ({exc})") from None
    if arr.ndim != 2 or arr.shape[1] != 2:
        raise InvalidShapeError(
            f"{name}: expected a list of [x, y] points, got an array of shape {arr.shape}"
        )
    if not np.isfinite(arr).all():
        raise InvalidShapeError(f"{name}: coordinates must be finite (found NaN or inf)")
    n_min = 3 if closed else 2
    if arr.shape[0] < n_min:
        raise InvalidShapeError(
            f"{name}: needs at least {n_min} distinct points, got {arr.shape[0]}"
        )
    scale = float(np.abs(arr).max())
    if scale > _MAX_COORDINATE:
        raise InvalidShapeError(
            f"{name}: coordinates as large as {scale:.3g} are out of range "
            f"(at most {_MAX_COORDINATE:g}); scale the shape down"
        )
    lo, hi = bounding_box(arr)
    extent = float(np.max(hi - lo))
    if extent == 0.0 or not np.isfinite(extent):
        raise InvalidShapeError(f"{name}: all points are equal (zero perimeter)")
    if extent < _MIN_EXTENT:
        raise InvalidShapeError(
            f"{name}: the shape is only {extent:.3g} across, too small to compute with "
            f"(at least {_MIN_EXTENT:g}); scale it up"
        )
    tol = max(extent, scale * 1e-15) * 1e-12
    index = np.arange(arr.shape[0])
    step = np.maximum(np.abs(np.diff(arr[:, 0])), np.abs(np.diff(arr[:, 1])))
    keep = np.concatenate([[True], step > tol])
    if not keep.all():
        arr, index = arr[keep], index[keep]
    if closed and arr.shape[0] > 1 and np.abs(arr[-1] - arr[0]).max() <= tol:
        arr, index = arr[:-1], index[:-1]
    if arr.shape[0] < n_min:
        raise InvalidShapeError(
            f"{name}: needs at least {n_min} distinct points, got {arr.shape[0]}"
        )
    if closed:
        # Column means: numpy's mean(axis=0) of an (N, 2) array runs two-element loops.
        centred = (arr - np.array([arr[:, 0].mean(), arr[:, 1].mean()])) / extent
        # Collinear iff the second singular value vanishes.
        sv = np.linalg.svd(centred, compute_uv=False)
        if sv[1] <= 1e-10 * sv[0]:
            raise InvalidShapeError(f"{name}: all points are collinear (the shape has no area)")
        if orient and orientation(arr) < 0:
            arr, index = arr[::-1], index[::-1]
    arr = np.ascontiguousarray(arr)
    index = np.ascontiguousarray(index)
    arr.setflags(write=False)
    index.setflags(write=False)
    return Contour(arr, bool(closed), index)


# -- many small contours at once ------------------------------------------------------------
# A drawing of 100,000 small elements: per-contour numpy calls would dominate reading it, so the
# checks and orientations run over all contours in one pass.  Every contour the pass cannot
# settle beyond doubt (a repeated point to drop, a near-collinear or near-flat one, anything
# unusual) goes through the one-contour function, so the results are the same.
def _segments(arrays: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """All points stacked, the start of each contour's rows, and the contour of each row."""
    sizes = np.array([len(a) for a in arrays], dtype=np.int64)
    starts = np.concatenate([[0], np.cumsum(sizes)[:-1]]).astype(np.int64)
    pts = np.concatenate(arrays) if arrays else np.zeros((0, 2))
    return pts, starts, np.repeat(np.arange(len(arrays)), sizes)


def _unit_areas(pts: np.ndarray, starts: np.ndarray, owner: np.ndarray) -> np.ndarray:
    """:func:`_unit_area` of every contour (closed polygons at unit extent), in one pass."""
    lo = np.column_stack([np.minimum.reduceat(pts[:, 0], starts), np.minimum.reduceat(pts[:, 1], starts)])
    hi = np.column_stack([np.maximum.reduceat(pts[:, 0], starts), np.maximum.reduceat(pts[:, 1], starts)])
    centre = 0.5 * lo + 0.5 * hi
    rel = pts - centre[owner]
    extent = np.maximum(np.maximum.reduceat(np.abs(rel[:, 0]), starts), np.maximum.reduceat(np.abs(rel[:, 1]), starts))
    rel /= np.where(extent > 0, extent, 1.0)[owner][:, None]
    nxt = np.arange(1, len(pts) + 1)
    ends = np.append(starts[1:], len(pts)) - 1
    nxt[ends] = starts  # the closing edge
    cross = rel[:, 0] * rel[nxt, 1] - rel[nxt, 0] * rel[:, 1]
    return 0.5 * np.add.reduceat(cross, starts)


def orientations(contours: list[np.ndarray]) -> np.ndarray:
    """:func:`orientation` of each closed polygon (+1, -1 or 0), for many at once."""
    arrays = [np.asarray(c, dtype=np.float64) for c in contours]
    if not arrays:
        return np.zeros(0)
    if min(len(a) for a in arrays) == 0:
        return np.array([orientation(a) for a in arrays])
    area = _unit_areas(*_segments(arrays))
    out = np.sign(area)
    # Areas at the level of rounding: the one-contour function decides.
    for k in np.flatnonzero(~(np.abs(area) > 1e-9)):
        out[k] = orientation(arrays[k])
    return out


def as_contours(
    items: list[ArrayLike | Contour],
    closed: list[bool],
    *,
    names: list[str],
) -> list[Contour | InvalidShapeError]:
    """:func:`as_contour` (``orient=False``) of many contours at once: each Contour, or the error it raised.

    Plain ``(N, 2)`` float arrays of small contours are checked together;
    everything else (a Contour, a list, a contour the joint checks cannot
    settle) goes through :func:`as_contour` itself.
    """
    out: list = [None] * len(items)
    fast = [k for k, c in enumerate(items) if isinstance(c, np.ndarray) and c.ndim == 2 and c.shape[1:] == (2,)
            and c.dtype == np.float64 and len(c) >= 3 and len(c) <= 64]
    if len(fast) > 16:
        arrays = [items[k] for k in fast]
        pts, starts, owner = _segments(arrays)
        ends = np.append(starts[1:], len(pts)) - 1
        finite = np.logical_and.reduceat(np.isfinite(pts).all(axis=1), starts)
        with np.errstate(invalid="ignore", over="ignore"):
            scale = np.maximum.reduceat(np.abs(pts).max(axis=1), starts)
            lo = np.column_stack([np.minimum.reduceat(pts[:, 0], starts), np.minimum.reduceat(pts[:, 1], starts)])
            hi = np.column_stack([np.maximum.reduceat(pts[:, 0], starts), np.maximum.reduceat(pts[:, 1], starts)])
            extent = (hi - lo).max(axis=1)
            tol = np.maximum(extent, scale * 1e-15) * 1e-12
            step = np.abs(np.diff(pts, axis=0, append=pts[-1:])).max(axis=1)
            step[ends] = np.inf  # no step from one contour into the next
            steps_ok = np.logical_and.reduceat(step > tol[owner], starts)
            closing = np.abs(pts[ends] - pts[starts]).max(axis=1)
            mean = np.column_stack([np.add.reduceat(pts[:, 0], starts), np.add.reduceat(pts[:, 1], starts)])
            mean /= np.diff(np.append(starts, len(pts)))[:, None]
            c = (pts - mean[owner]) / np.where(extent > 0, extent, 1.0)[owner][:, None]
            sxx = np.add.reduceat(c[:, 0] * c[:, 0], starts)
            syy = np.add.reduceat(c[:, 1] * c[:, 1], starts)
            sxy = np.add.reduceat(c[:, 0] * c[:, 1], starts)
            half = 0.5 * (sxx + syy)
            root = np.sqrt(np.maximum(0.25 * (sxx - syy) ** 2 + sxy * sxy, 0.0))
            flat_ok = half - root > 1e-12 * (half + root)  # far from collinear (eigenvalues of the scatter)
            ok = finite & (scale <= _MAX_COORDINATE) & (extent >= _MIN_EXTENT) & (extent > 0) & steps_ok
        flags = np.array([bool(closed[k]) for k in fast])
        ok &= (flat_ok & (closing > tol)) | ~flags
        for pos in np.flatnonzero(ok):
            k = fast[pos]
            arr = np.array(items[k], dtype=np.float64)
            index = np.arange(len(arr))
            arr.setflags(write=False)
            index.setflags(write=False)
            out[k] = Contour(arr, bool(flags[pos]), index)
    for k, c in enumerate(items):
        if out[k] is None:
            try:
                out[k] = as_contour(c, closed=bool(closed[k]), orient=False, name=names[k])
            except InvalidShapeError as exc:
                out[k] = exc
    return out
