"""What a viewer sees between the ends of a morph, measured on its frames.

A morph is given as plain arrays: ``frames`` ``(T, M, 2)`` with vertex k
corresponding across all frames, their times ``ts`` ``(T,)`` (the first and
last frames are the ends), and a :class:`ContourLayout` saying which rows form
which contour (by default the whole array is one closed contour).  Nothing
here depends on how the frames were made, so the same figures can be taken
of any morphing method.

- :func:`spin_deg`: how far the shape turns beyond the turn its ends ask for;
- :func:`turning_overshoot`: wobbles, kinks and curls that neither end has;
- :func:`crossing_frames`: frames whose outline crosses itself, whose
  contours meet, or whose holes have left their parents;
- :func:`folded_triangles`: triangles of a deforming mesh turned inside out;
- :func:`jerk_ratio`: vertices that jump rather than move;
- :func:`report` gathers them into a :class:`MorphReport`, and
  :func:`format_report` prints one.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from shapemorph.errors import InvalidShapeError
from shapemorph.geometry.intersect import contours_cross
from shapemorph.geometry.nesting import points_in_polygon

__all__ = [
    "ContourLayout",
    "MorphReport",
    "contour_layout",
    "crossing_frames",
    "folded_triangles",
    "format_report",
    "jerk_ratio",
    "report",
    "rotation_deg",
    "spin_deg",
    "step_ratios",
    "total_turning",
    "turning_excess",
    "turning_overshoot",
]

# Points closer than this fraction of the frame's bounding-box diagonal are one point
# (a zero-length edge has no direction and would touch both its neighbours).
_SAME_POINT_REL = 1e-12


# ----------------------------------------------------------------------------- layout
@dataclass(frozen=True)
class ContourLayout:
    """Which rows of a frame form which contour.

    Build it with :func:`contour_layout`.

    Attributes
    ----------
    n_vertices : int
        Rows of a frame.
    ranges : tuple of (int, int)
        ``(start, stop)`` rows of each contour, in order, not overlapping.
    closed : tuple of bool
        Whether each contour is closed.
    parents : tuple of int or None
        For each contour, the index of the outer contour it is a hole of, or
        -1 for an outer contour; ``None`` if not known (holes are then not
        checked).
    """

    n_vertices: int
    ranges: tuple[tuple[int, int], ...]
    closed: tuple[bool, ...]
    parents: tuple[int, ...] | None = None

    @property
    def n_contours(self) -> int:
        """Number of contours."""
        return len(self.ranges)


def contour_layout(
    n_vertices: int,
    contours: ArrayLike | None = None,
    *,
    closed: bool | Sequence[bool] = True,
    parents: Sequence[int] | None = None,
) -> ContourLayout:
    """The layout of frames of ``n_vertices`` rows.

    Parameters
    ----------
    n_vertices : int
        Rows of a frame.
    contours : (K, 2) or (K - 1,) array_like of int, optional
        ``(start, stop)`` row ranges of the contours, or the split offsets
        of consecutive contours covering all rows (as for ``numpy.split``).
        By default the whole array is one contour.
    closed : bool or sequence of bool, optional
        Whether the contours are closed (one flag for all, or one each).
    parents : sequence of int, optional
        For each contour, -1 for an outer contour or the index of the outer
        contour it is a hole of (as ``ShapeMorph.parents``).

    Returns
    -------
    ContourLayout

    Raises
    ------
    InvalidShapeError
        If the ranges overlap or leave the rows, a contour is too short (3
        vertices closed, 2 open), or the flags or parents do not fit.
    """
    n = int(n_vertices)
    if contours is None:
        ranges = [(0, n)]
    else:
        spec = np.asarray(contours, dtype=np.int64)
        if spec.ndim == 2 and spec.shape[1] == 2:
            ranges = [(int(a), int(b)) for a, b in spec]
        elif spec.ndim == 1:
            cuts = np.concatenate([[0], spec, [n]])
            ranges = [(int(a), int(b)) for a, b in zip(cuts[:-1], cuts[1:])]
        else:
            raise InvalidShapeError(f"contours must be (K, 2) row ranges or (K - 1,) split offsets, got shape {spec.shape}")
    flags = (bool(closed),) * len(ranges) if isinstance(closed, (bool, np.bool_)) else tuple(bool(c) for c in closed)
    if len(flags) != len(ranges):
        raise InvalidShapeError(f"closed has {len(flags)} flags for {len(ranges)} contours")
    previous = 0
    for (a, b), c in zip(ranges, flags):
        if a < previous or b > n:
            raise InvalidShapeError(f"contour rows {a}:{b} overlap another or leave the {n} rows")
        if b - a < (3 if c else 2):
            raise InvalidShapeError(f"contour rows {a}:{b} are too few for a {'closed' if c else 'open'} contour")
        previous = b
    par = None
    if parents is not None:
        par = tuple(int(p) for p in parents)
        if len(par) != len(ranges):
            raise InvalidShapeError(f"parents has {len(par)} entries for {len(ranges)} contours")
        for k, p in enumerate(par):
            if p != -1 and not (0 <= p < len(par) and par[p] == -1 and p != k and flags[k] and flags[p]):
                raise InvalidShapeError(f"contour {k}: parent {p} is not a closed outer contour")
    return ContourLayout(n, tuple(ranges), flags, par)


def _layout(layout: ContourLayout | None, n_vertices: int) -> ContourLayout:
    if layout is None:
        return contour_layout(n_vertices)
    if layout.n_vertices != n_vertices:
        raise InvalidShapeError(f"the layout is for {layout.n_vertices} rows, the frames have {n_vertices}")
    return layout


def _frames(frames: ArrayLike) -> np.ndarray:
    F = np.asarray(frames, dtype=np.float64)
    if F.ndim != 3 or F.shape[2] != 2 or F.shape[0] < 1 or F.shape[1] < 1:
        raise InvalidShapeError(f"frames must be a (T, M, 2) array, got shape {F.shape}")
    if not np.all(np.isfinite(F)):
        raise InvalidShapeError("frames hold non-finite coordinates")
    return F


def _ragged(frames: ArrayLike) -> np.ndarray | list[np.ndarray]:
    """A ``(T, M, 2)`` array, or a list of ``(M_t, 2)`` arrays if the vertex count changes."""
    if not isinstance(frames, np.ndarray) and isinstance(frames, Sequence) and len({np.shape(f) for f in frames}) > 1:
        return [_frames(np.asarray(f, dtype=np.float64)[None])[0] for f in frames]
    return _frames(frames)


def _no_layout(layout: ContourLayout | None) -> None:
    if layout is not None:
        raise InvalidShapeError("frames whose vertex count changes must be one closed contour each (no layout)")


def _times(ts: ArrayLike, n_frames: int) -> np.ndarray:
    t = np.asarray(ts, dtype=np.float64)
    if t.shape != (n_frames,) or not np.all(np.isfinite(t)):
        raise InvalidShapeError(f"ts must be {n_frames} finite times, got shape {t.shape}")
    if n_frames > 1 and not np.all(np.diff(t) > 0):
        raise InvalidShapeError("ts must increase")
    return t


def _diagonals(F: np.ndarray) -> np.ndarray:
    """Bounding-box diagonal of each frame ``(T,)``."""
    return np.hypot(np.ptp(F[..., 0], axis=1), np.ptp(F[..., 1], axis=1))


# ----------------------------------------------------------------------------- spin
def rotation_deg(frames: ArrayLike) -> np.ndarray:
    """Least-squares rotation of each frame onto frame 0, unwrapped along the frames.

    Through the vertex correspondence, both centred on their vertex means:
    the angle of ``sum_k conj(p_k) q_k`` (the Procrustes rotation).

    Parameters
    ----------
    frames : (T, M, 2) array_like

    Returns
    -------
    (T,) ndarray
        Degrees, counter-clockwise positive, 0 for frame 0.
    """
    F = _frames(frames)
    C = F - F.mean(axis=1, keepdims=True)
    P = C[0]
    cross = (P[:, 0] * C[..., 1] - P[:, 1] * C[..., 0]).sum(axis=1)
    dot = (P[:, 0] * C[..., 0] + P[:, 1] * C[..., 1]).sum(axis=1)
    return np.degrees(np.unwrap(np.arctan2(cross, dot)))


def spin_deg(frames: ArrayLike, *, expected_turn_deg: float = 0.0) -> float:
    """How far the frames' rotation leaves the range between 0 and the expected turn.

    Parameters
    ----------
    frames : (T, M, 2) array_like
    expected_turn_deg : float, optional
        The turn the ends ask for (0 for two shapes drawn in the same
        orientation); a morph may turn up to that far, the right way.

    Returns
    -------
    float
        Degrees beyond ``[min(0, e), max(0, e)]`` (0 if it stays inside);
        see :func:`rotation_deg`.
    """
    ang = rotation_deg(frames)
    lo, hi = min(0.0, float(expected_turn_deg)), max(0.0, float(expected_turn_deg))
    return float(max(0.0, ang.max() - hi, lo - ang.min()))


# ----------------------------------------------------------------------------- turning
def _edge_turns(E: np.ndarray, valid: np.ndarray, closed: bool) -> np.ndarray:
    """Sum of absolute turns between consecutive valid edges ``E`` ``(T, n, 2)``, per frame."""
    ang = np.arctan2(E[..., 1], E[..., 0])
    need = 3 if closed else 2

    def turns(a: np.ndarray) -> np.ndarray:
        d = np.roll(a, -1, axis=-1) - a if closed else np.diff(a, axis=-1)
        return np.abs(np.angle(np.exp(1j * d))).sum(axis=-1)

    full = valid.all(axis=1)
    out = turns(ang) if ang.shape[1] >= need else np.zeros(ang.shape[0])
    out[~full] = 0.0
    for f in np.flatnonzero(~full):  # frames with repeated points: skip their zero-length edges
        a = ang[f][valid[f]]
        out[f] = turns(a) if a.size >= need else 0.0
    return out


def total_turning(frames: ArrayLike, layout: ContourLayout | None = None) -> np.ndarray:
    """Total absolute turning of each frame: the sum over contours of the absolute turning angles.

    A closed contour turns at every vertex (2 pi for a convex one); an open
    one at its interior vertices.  Edges shorter than a 1e-12 fraction of the
    frame's diagonal are skipped.

    Parameters
    ----------
    frames : (T, M, 2) array_like, or sequence of (M_t, 2) array_like
        A sequence of arrays may change its vertex count from frame to frame
        (one closed contour each, no layout).
    layout : ContourLayout, optional
        By default one closed contour.

    Returns
    -------
    (T,) ndarray
        Radians.
    """
    F = _ragged(frames)
    if isinstance(F, list):
        _no_layout(layout)
        return np.array([total_turning(f[None])[0] for f in F])
    lay = _layout(layout, F.shape[1])
    tol = _SAME_POINT_REL * _diagonals(F)[:, None]
    out = np.zeros(F.shape[0])
    for (a, b), closed in zip(lay.ranges, lay.closed):
        P = F[:, a:b]
        E = (np.roll(P, -1, axis=1) - P) if closed else np.diff(P, axis=1)
        out += _edge_turns(E, np.hypot(E[..., 0], E[..., 1]) > tol, closed)
    return out


def turning_excess(frames: ArrayLike, ts: ArrayLike, layout: ContourLayout | None = None) -> np.ndarray:
    """Relative excess of each frame's total turning over the blend of the ends'.

    ``(TAT(t) - ref(t)) / ref(t)`` with ``ref(t) = (1 - s) TAT(0) + s TAT(1)``
    and ``s`` the time as a fraction of the way from the first frame to the
    last; 0 at the ends.  Where ``ref`` is 0 (straight open lines) the excess
    is 0 if the frame is straight too, else infinite.

    Parameters
    ----------
    frames : (T, M, 2) array_like, or sequence of (M_t, 2) array_like
        As for :func:`total_turning`.
    ts : (T,) array_like
        Increasing times.
    layout : ContourLayout, optional

    Returns
    -------
    (T,) ndarray
    """
    tat = total_turning(frames, layout)
    t = _times(ts, tat.shape[0])
    s = (t - t[0]) / (t[-1] - t[0]) if t.shape[0] > 1 else np.zeros(1)
    ref = (1 - s) * tat[0] + s * tat[-1]
    with np.errstate(divide="ignore", invalid="ignore"):
        out = np.where(ref > 0, (tat - ref) / np.where(ref > 0, ref, 1.0), np.where(tat > 0, np.inf, 0.0))
    return out


def turning_overshoot(frames: ArrayLike, ts: ArrayLike, layout: ContourLayout | None = None) -> float:
    """Largest :func:`turning_excess` over the in-between frames (NaN if there are none).

    Positive: some frame wobbles, kinks or curls more than both ends; a
    morph that only moves, turns and scales the shape scores 0.
    """
    ex = turning_excess(frames, ts, layout)
    return float(ex[1:-1].max()) if ex.size > 2 else float("nan")


# ----------------------------------------------------------------------------- crossings
def _distinct(P: np.ndarray, closed: bool, tol: float) -> np.ndarray:
    """``P`` without the points that repeat the previous one (within ``tol``)."""
    gap = np.hypot(*(P - np.roll(P, 1, axis=0)).T)
    keep = gap > tol
    if not closed:
        keep[0] = True
    return P[keep] if keep.sum() >= (3 if closed else 2) else P


def _frame_crosses(F: np.ndarray, lay: ContourLayout, tol: float) -> bool:
    parts = [_distinct(F[a:b], c, tol) for (a, b), c in zip(lay.ranges, lay.closed)]
    if contours_cross(parts, list(lay.closed)):
        return True
    if lay.parents is None or lay.n_contours < 2:
        return False
    # No boundary meets another, so each closed contour lies wholly inside or outside each
    # other one; one vertex tells which.  The smallest closed contour around a hole must be
    # its parent; the one around an outer contour, if any, a hole.
    ring = [k for k, c in enumerate(lay.closed) if c]
    firsts = np.array([parts[k][0] for k in ring])
    areas = np.array([abs(_shoelace(parts[k])) for k in ring])
    inside = np.array([points_in_polygon(firsts, parts[k]) for k in ring]).T  # [i, j]: i inside j
    np.fill_diagonal(inside, False)
    for i, k in enumerate(ring):
        around = np.flatnonzero(inside[i])
        box = ring[around[np.argmin(areas[around])]] if around.size else -1
        want_hole_parent = lay.parents[k]
        if want_hole_parent >= 0 and box != want_hole_parent:
            return True
        if want_hole_parent < 0 and box >= 0 and lay.parents[box] < 0:
            return True
    return False


def _shoelace(P: np.ndarray) -> float:
    x, y = P[:, 0] - P[:, 0].mean(), P[:, 1] - P[:, 1].mean()
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def crossing_frames(frames: ArrayLike, layout: ContourLayout | None = None) -> np.ndarray:
    """Which frames are not a clean outline: a contour crosses or touches itself or another one,
    or (with parents in the layout) a hole has left its parent or an outer contour lies inside
    another's fill.

    Consecutive vertices closer than a 1e-12 fraction of the frame's diagonal
    count as one.  Each frame costs one sweep over its edges
    (:func:`~shapemorph.geometry.intersect.contours_cross`).

    Parameters
    ----------
    frames : (T, M, 2) array_like, or sequence of (M_t, 2) array_like
        As for :func:`total_turning`.
    layout : ContourLayout, optional
        By default one closed contour.

    Returns
    -------
    (T,) ndarray of bool
    """
    F = _ragged(frames)
    if isinstance(F, list):
        _no_layout(layout)
        return np.array([crossing_frames(f[None])[0] for f in F], dtype=bool)
    lay = _layout(layout, F.shape[1])
    tol = _SAME_POINT_REL * _diagonals(F)
    return np.array([_frame_crosses(F[f], lay, float(tol[f])) for f in range(F.shape[0])], dtype=bool)


# ----------------------------------------------------------------------------- meshes
def folded_triangles(mesh_frames: ArrayLike, triangles: ArrayLike) -> np.ndarray:
    """How many triangles of a deforming mesh are turned over, per frame.

    A triangle counts at a frame where its signed area has the opposite sign
    to the one it has at frame 0, or is degenerate (below a 1e-12 fraction of
    the squared diagonal of the frame); a triangle degenerate at frame 0 has
    no orientation and counts at every frame.

    Parameters
    ----------
    mesh_frames : (T, K, 2) array_like
        Mesh vertices at each time.
    triangles : (m, 3) array_like of int
        Vertex indices.

    Returns
    -------
    (T,) ndarray of int
    """
    V = _frames(mesh_frames)
    tri = np.asarray(triangles)
    if tri.ndim != 2 or tri.shape[1] != 3 or not np.issubdtype(tri.dtype, np.integer):
        raise InvalidShapeError(f"triangles must be an (m, 3) integer array, got {tri.dtype} {tri.shape}")
    if tri.size and (tri.min() < 0 or tri.max() >= V.shape[1]):
        raise InvalidShapeError(f"triangle indices must lie in [0, {V.shape[1]})")
    A, B, C = V[:, tri[:, 0]], V[:, tri[:, 1]], V[:, tri[:, 2]]
    u, w = B - A, C - A
    area2 = u[..., 0] * w[..., 1] - u[..., 1] * w[..., 0]  # (T, m)
    tol = _SAME_POINT_REL * _diagonals(V)[:, None] ** 2
    sign = np.where(np.abs(area2) > tol, np.sign(area2), 0.0)
    return np.count_nonzero(sign * sign[:1] <= 0, axis=1)


# ----------------------------------------------------------------------------- pacing
def step_ratios(frames: ArrayLike, ts: ArrayLike) -> np.ndarray:
    """For each step between consecutive frames, the largest vertex speed over that vertex's usual speed.

    A vertex's speed over a step is its displacement over the time step; its
    usual speed is the median of its speeds over all steps, raised to the
    median over vertices of those medians (so that a vertex that mostly
    rests but then jumps is compared with how the shape moves).  An evenly
    paced morph scores 1 at every step; a frame that jumps shows as a large
    ratio at the steps into and out of it.  (Second differences of the
    positions are 0 all along a linear morph, so ratios of them say
    nothing; speeds do.)

    Parameters
    ----------
    frames : (T, M, 2) array_like
        At least 2 frames.
    ts : (T,) array_like
        Increasing times.

    Returns
    -------
    (T - 1,) ndarray
        Scale-free; all ones when nothing moves.
    """
    F = _frames(frames)
    t = _times(ts, F.shape[0])
    if F.shape[0] < 2:
        raise InvalidShapeError("step ratios need at least 2 frames")
    D = np.diff(F, axis=0)
    speed = np.hypot(D[..., 0], D[..., 1]) / np.diff(t)[:, None]  # (T - 1, M)
    usual = np.median(speed, axis=0)
    floor = float(np.median(usual))
    if floor <= 0:
        floor = float(speed.mean())
    if floor <= 0:
        return np.ones(speed.shape[0])
    return (speed / np.maximum(usual, floor)).max(axis=1)


def jerk_ratio(frames: ArrayLike, ts: ArrayLike) -> float:
    """The largest of :func:`step_ratios`: about 1 for a smooth, evenly paced morph, large where a frame jumps."""
    return float(step_ratios(frames, ts).max())


# ----------------------------------------------------------------------------- report
@dataclass(frozen=True)
class MorphReport:
    """The in-between measures of one morph (see :func:`report`).

    Attributes
    ----------
    ts : (T,) ndarray
        Times of the frames.
    n_contours : int
    n_vertices : int
        Rows of a frame.
    expected_turn_deg : float
        The turn the ends ask for.
    rotation_deg : (T,) ndarray
        Rotation of each frame onto frame 0 (:func:`rotation_deg`).
    spin_deg : float
        Turn beyond ``[0, expected_turn_deg]`` (:func:`spin_deg`).
    turning_excess : (T,) ndarray
        :func:`turning_excess` of each frame.
    overshoot : float
        Largest turning excess of an in-between frame.
    crossing : (T,) ndarray of bool
        :func:`crossing_frames`.
    n_crossing : int
        In-between frames that cross.
    step_ratio : (T - 1,) ndarray
        :func:`step_ratios`.
    jerk_ratio : float
        Largest step ratio.
    folded : (T,) ndarray of int or None
        :func:`folded_triangles` of the mesh, if one was given.
    n_triangles : int
        Triangles of that mesh (0 without one).
    """

    ts: np.ndarray
    n_contours: int
    n_vertices: int
    expected_turn_deg: float
    rotation_deg: np.ndarray
    spin_deg: float
    turning_excess: np.ndarray
    overshoot: float
    crossing: np.ndarray
    n_crossing: int
    step_ratio: np.ndarray
    jerk_ratio: float
    folded: np.ndarray | None = None
    n_triangles: int = 0

    @property
    def n_inbetween(self) -> int:
        """Frames strictly between the ends."""
        return max(0, len(self.ts) - 2)

    @property
    def max_folded(self) -> int:
        """Most triangles folded in one frame (0 without a mesh)."""
        return int(self.folded.max()) if self.folded is not None and self.folded.size else 0


def _frozen(a: np.ndarray) -> np.ndarray:
    a = np.array(a)
    a.setflags(write=False)
    return a


def report(
    frames: ArrayLike,
    ts: ArrayLike,
    *,
    layout: ContourLayout | None = None,
    expected_turn_deg: float = 0.0,
    mesh_frames: ArrayLike | None = None,
    triangles: ArrayLike | None = None,
) -> MorphReport:
    """All in-between measures of a morph's frames.

    Parameters
    ----------
    frames : (T, M, 2) array_like
        At least 3 frames (the ends and one in between), vertex k
        corresponding across them.
    ts : (T,) array_like
        Increasing times; the first and last frames are the ends.
    layout : ContourLayout, optional
        Contours of a frame (:func:`contour_layout`); by default one closed
        contour.
    expected_turn_deg : float, optional
        The turn the ends ask for (see :func:`spin_deg`).
    mesh_frames : (T, K, 2) array_like, optional
        Vertices of a mesh deformed along with the frames, with
    triangles : (m, 3) array_like of int, optional
        its triangles, for :func:`folded_triangles`.

    Returns
    -------
    MorphReport
    """
    F = _frames(frames)
    t = _times(ts, F.shape[0])
    if F.shape[0] < 3:
        raise InvalidShapeError(f"a report needs at least 3 frames, got {F.shape[0]}")
    lay = _layout(layout, F.shape[1])
    if (mesh_frames is None) != (triangles is None):
        raise InvalidShapeError("mesh_frames and triangles go together")
    folded, n_tri = None, 0
    if mesh_frames is not None:
        V = _frames(mesh_frames)
        if V.shape[0] != F.shape[0]:
            raise InvalidShapeError(f"{V.shape[0]} mesh frames for {F.shape[0]} frames")
        folded = folded_triangles(V, triangles)
        n_tri = int(np.shape(triangles)[0])
    rot = rotation_deg(F)
    lo, hi = min(0.0, float(expected_turn_deg)), max(0.0, float(expected_turn_deg))
    excess = turning_excess(F, t, lay)
    crossing = crossing_frames(F, lay)
    steps = step_ratios(F, t)
    return MorphReport(
        ts=_frozen(t),
        n_contours=lay.n_contours,
        n_vertices=F.shape[1],
        expected_turn_deg=float(expected_turn_deg),
        rotation_deg=_frozen(rot),
        spin_deg=float(max(0.0, rot.max() - hi, lo - rot.min())),
        turning_excess=_frozen(excess),
        overshoot=float(excess[1:-1].max()),
        crossing=_frozen(crossing),
        n_crossing=int(crossing[1:-1].sum()),
        step_ratio=_frozen(steps),
        jerk_ratio=float(steps.max()),
        folded=None if folded is None else _frozen(folded),
        n_triangles=n_tri,
    )


def _times_list(ts: np.ndarray, limit: int = 4) -> str:
    shown = ", ".join(f"{t:.3g}" for t in ts[:limit])
    return shown + (f", ... ({len(ts)} in all)" if len(ts) > limit else "")


def format_report(r: MorphReport) -> str:
    """A compact table of a :class:`MorphReport`: one line a measure, with where it peaks.

    Parameters
    ----------
    r : MorphReport

    Returns
    -------
    str
    """
    inner = slice(1, -1)
    t_in = r.ts[inner]
    k_spin = int(np.argmax(np.abs(r.rotation_deg)))
    k_over = int(np.argmax(r.turning_excess[inner]))
    k_step = int(np.argmax(r.step_ratio))
    rows = [
        ("spin", f"{r.spin_deg:.1f} deg",
         f"rotation {r.rotation_deg.min():.1f} .. {r.rotation_deg.max():.1f} deg, allowed 0 .. {r.expected_turn_deg:g}"
         f" (largest at t = {r.ts[k_spin]:.3g})"),
        ("turning overshoot", f"{r.overshoot:.3f}", f"largest at t = {t_in[k_over]:.3g}"),
        ("crossing frames", f"{r.n_crossing} of {r.n_inbetween}",
         f"at t = {_times_list(t_in[r.crossing[inner]])}" if r.n_crossing else "none in between"),
        ("jerk ratio", f"{r.jerk_ratio:.2f}", f"largest over t = {r.ts[k_step]:.3g} .. {r.ts[k_step + 1]:.3g}"),
    ]
    if r.folded is not None:
        k_fold = int(np.argmax(r.folded))
        rows.append(("folded triangles", f"{r.max_folded} of {r.n_triangles}",
                     f"most at t = {r.ts[k_fold]:.3g}, {int(np.count_nonzero(r.folded[inner]))} frames with any"))
    head = (f"{len(r.ts)} frames, t = {r.ts[0]:.3g} .. {r.ts[-1]:.3g}; {r.n_contours} contour(s), "
            f"{r.n_vertices} vertices")
    w0 = max(len(a) for a, _, _ in rows)
    w1 = max(len(b) for _, b, _ in rows)
    return "\n".join([head] + [f"  {a:<{w0}}  {b:>{w1}}  {c}" for a, b, c in rows])
