"""All in-between measures of a morph gathered in one :class:`MorphReport`, and its table."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from shapemorph.errors import InvalidShapeError

from shapemorph.measures.crossing import crossing_frames, folded_triangles
from shapemorph.measures.layout import ContourLayout, as_frames, as_layout, as_times
from shapemorph.measures.pacing import step_ratios
from shapemorph.measures.turning import rotation_deg, turning_excess

__all__ = ["MorphReport", "format_report", "report"]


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
    F = as_frames(frames)
    t = as_times(ts, F.shape[0])
    if F.shape[0] < 3:
        raise InvalidShapeError(f"a report needs at least 3 frames, got {F.shape[0]}")
    lay = as_layout(layout, F.shape[1])
    if (mesh_frames is None) != (triangles is None):
        raise InvalidShapeError("mesh_frames and triangles go together")
    folded, n_tri = None, 0
    if mesh_frames is not None:
        V = as_frames(mesh_frames)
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


def _rounded(x: float, digits: int = 1) -> str:
    """``x`` to ``digits`` decimals; whatever rounds to zero shows as 0 (no -0.0, no 1e-14 of noise)."""
    value = round(float(x), digits)
    return "0" if value == 0 else f"{value:.{digits}f}"


def _count(n: int, one: str, many: str) -> str:
    return f"{n} {one if n == 1 else many}"


def format_report(r: MorphReport, *, sampling: str | None = None) -> str:
    """A compact table of a :class:`MorphReport`: one line a measure, with where it peaks.

    Parameters
    ----------
    r : MorphReport
    sampling : str, optional
        What the frames measured are, for the first line; default their
        count and span (``"41 frames, t = 0 .. 1"``).

    Returns
    -------
    str
        Angles in degrees to 0.1, ranges low to high, measures that are
        nowhere present said as "none".
    """
    inner = slice(1, -1)
    t_in = r.ts[inner]
    k_spin = int(np.argmax(np.abs(r.rotation_deg)))
    k_over = int(np.argmax(r.turning_excess[inner]))
    k_step = int(np.argmax(r.step_ratio))
    turn = r.expected_turn_deg
    spin = (f"rotation {_rounded(r.rotation_deg.min())} .. {_rounded(r.rotation_deg.max())} deg, "
            f"allowed {_rounded(min(0.0, turn))} .. {_rounded(max(0.0, turn))}")
    if _rounded(r.rotation_deg[k_spin]) != "0":
        spin += f" (largest at t = {r.ts[k_spin]:.3g})"
    rows = [
        ("spin", f"{_rounded(r.spin_deg)} deg", spin),
        ("turning overshoot", _rounded(r.overshoot, 3), f"largest at t = {t_in[k_over]:.3g}"),
        ("crossing frames", f"{r.n_crossing} of {r.n_inbetween}",
         f"at t = {_times_list(t_in[r.crossing[inner]])}" if r.n_crossing else "none in between"),
        ("jerk ratio", f"{r.jerk_ratio:.2f}", f"largest over t = {r.ts[k_step]:.3g} .. {r.ts[k_step + 1]:.3g}"),
    ]
    if r.folded is not None:
        k_fold = int(np.argmax(r.folded))
        with_any = int(np.count_nonzero(r.folded[inner]))
        rows.append(("folded triangles", f"{r.max_folded} of {r.n_triangles}",
                     f"most at t = {r.ts[k_fold]:.3g}, in {with_any} of {r.n_inbetween} in-between frames"
                     if r.max_folded else "none in any frame"))
    sampling = sampling or f"{len(r.ts)} frames, t = {r.ts[0]:.3g} .. {r.ts[-1]:.3g}"
    head = f"{sampling}; {_count(r.n_contours, 'contour', 'contours')}, {_count(r.n_vertices, 'vertex', 'vertices')}"
    w0 = max(len(a) for a, _, _ in rows)
    w1 = max(len(b) for _, b, _ in rows)
    return "\n".join([head] + [f"  {a:<{w0}}  {b:>{w1}}  {c}" for a, b, c in rows])
