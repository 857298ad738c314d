"""How a morph turns: the shape's rotation through the frames, and the turning of its outlines.

:func:`spin_deg` is how far the shape turns beyond the turn its ends ask for;
:func:`turning_overshoot`, the wobbles, kinks and curls that neither end has.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from shapemorph.measures.layout import SAME_POINT_REL, ContourLayout, as_frames, as_layout, as_ragged, as_times, diagonals, no_layout

__all__ = ["end_turn_deg", "rotation_deg", "spin_deg", "total_turning", "turning_excess", "turning_overshoot"]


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
    F = as_frames(frames)
    C = F - F.mean(axis=1, keepdims=True)
    P = C[0]
    cross = (P[:, 0] * C[..., 1] - P[:, 1] * C[..., 0]).sum(axis=1)
    dot = (P[:, 0] * C[..., 0] + P[:, 1] * C[..., 1]).sum(axis=1)
    return np.degrees(np.unwrap(np.arctan2(cross, dot)))


def end_turn_deg(first: ArrayLike, last: ArrayLike, *, near_deg: float = 0.0) -> float:
    """The turn the two ends ask for: the least-squares rotation of ``last`` onto ``first``.

    Measured as :func:`rotation_deg` measures the frames, so a morph that
    turns no further than its ends has a spin of 0 against it; taken within
    half a turn of ``near_deg`` (the whole-shape similarity's rotation), which
    settles ends exactly half a turn apart.  It differs from that rotation
    where the ends turn by what their correspondence fixes: contours the
    user pairs across the shape (two that swap places turn the arrangement
    by half a turn, each upright), pins, the ends of open curves.

    Parameters
    ----------
    first, last : (M, 2) array_like
        The two end frames, vertex k corresponding.
    near_deg : float, optional

    Returns
    -------
    float
        Degrees, counter-clockwise positive.
    """
    turn = float(rotation_deg(np.stack([np.asarray(first, float), np.asarray(last, float)]))[-1])
    return float(near_deg + (turn - near_deg + 180.0) % 360.0 - 180.0)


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
    F = as_ragged(frames)
    if isinstance(F, list):
        no_layout(layout)
        return np.array([total_turning(f[None])[0] for f in F])
    lay = as_layout(layout, F.shape[1])
    tol = SAME_POINT_REL * diagonals(F)[:, None]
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
    t = as_times(ts, tat.shape[0])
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
