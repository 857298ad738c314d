"""Contours with no partner: they grow from a point, or shrink into one.

A contour left unmatched by the contour correspondence vanishes into (or
appears from) a point on the other side
(:func:`~shapemorph.correspond.contours.match_contours` chooses it: inside
the body that holds it there).  An outer contour takes its holes with it.
The group is its own shape scaled linearly in t to (from) zero about a
control point that moves with the rest of the shape, and turned and scaled
with the whole-shape similarity.  A hole whose parent is matched is carried
by its parent's outline (mean value coordinates), and where it would still
poke out on the way it is hastened: shrunk as ``(1 - t) ** p`` (grown as
``t ** p``), closing early rather than crossing.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

__all__ = [
    "HASTE_PROBES", "HASTE_POWERS", "Group", "GroupRows", "group_frames", "group_rows", "least_haste",
    "mean_value_coordinates", "placed_groups", "resized_groups", "unmatched_groups",
]

HASTE_POWERS = (1, 2, 4, 8)  # a vanishing contour's size goes as (1 - t) ** p: the powers tried
HASTE_PROBES = 63  # in-between times at which they are checked (small contours pass quickly)


@dataclass(frozen=True)
class Group:
    """Contours that vanish or appear together.

    Attributes
    ----------
    members : tuple of int
        Output contour indices.
    vanishes : bool
        True if the group exists at t = 0 and shrinks away, False if it grows.
    centre : (2,) ndarray
        The group's centroid on its own side.
    point : (2,) ndarray
        Where it shrinks into (grows from), on the other side.
    """

    members: tuple[int, ...]
    vanishes: bool
    centre: np.ndarray
    point: np.ndarray

    @property
    def ends(self) -> tuple[np.ndarray, np.ndarray]:
        """The control point's source and target positions."""
        return (self.centre, self.point) if self.vanishes else (self.point, self.centre)


def unmatched_groups(
    sides: Sequence[tuple[int, int]],
    holes: Sequence[bool],
    parents: Sequence[int],
    points: Sequence[tuple[float, float] | None],
    centres: Sequence[np.ndarray],
) -> list[Group]:
    """The vanishing and appearing groups of a contour correspondence.

    Parameters
    ----------
    sides : sequence of (int, int)
        ``(source, target)`` contour index of each output contour (-1: none).
    holes, parents : sequence
        Hole flag and parent output contour of each output contour.
    points : sequence of (float, float) or None
        Where each unmatched contour shrinks into (grows from).
    centres : sequence of (2,) ndarray
        Each output contour's centroid on its own side.
    """
    groups = []
    for k, (i, j) in enumerate(sides):
        if i >= 0 and j >= 0:
            continue
        vanishes = j < 0
        if holes[k]:
            i_p, j_p = sides[parents[k]]
            if (j_p if vanishes else i_p) < 0:
                continue  # goes with its outer contour
            members = (k,)
        else:
            members = (k,) + tuple(q for q in range(len(sides)) if holes[q] and parents[q] == k)
        groups.append(Group(members, vanishes, np.asarray(centres[k], dtype=np.float64), np.asarray(points[k])))
    return groups


def group_frames(
    group: Group,
    own: Mapping[int, np.ndarray],
    path: np.ndarray,
    ts: np.ndarray,
    rotation_rad: float,
    scale: float,
) -> dict[int, np.ndarray]:
    """Frames ``(T, N_c, 2)`` of a group's contours.

    Parameters
    ----------
    group : Group
    own : mapping of int to (N_c, 2) ndarray
        Each member's contour on its own side.
    path : (T, 2) ndarray
        The control point at each t.
    ts : (T,) ndarray
    rotation_rad, scale : float
        The whole-shape similarity (source onto target).
    """
    if group.vanishes:
        grow = 1.0 - ts
        ang = ts * rotation_rad
        lam = (1.0 - ts) + ts * scale
    else:
        grow = ts.copy()
        ang = -(1.0 - ts) * rotation_rad
        lam = ts + (1.0 - ts) / scale
    grow[ts == (1.0 if group.vanishes else 0.0)] = 0.0
    factor = (grow * lam)[:, None, None]
    c, s = np.cos(ang), np.sin(ang)
    R = np.stack([np.stack([c, -s], -1), np.stack([s, c], -1)], -2)  # (T, 2, 2)
    at_full_size = ts == (0.0 if group.vanishes else 1.0)
    out = {}
    for k in group.members:
        f = path[:, None, :] + factor * np.einsum("tij,nj->tni", R, own[k] - group.centre)
        f[at_full_size] = own[k]  # exactly the input contour at its end, whatever the rounding
        out[k] = f
    return out


@dataclass(frozen=True)
class GroupRows:
    """Where a group with no partner sits in the frames, and what carries it.

    Attributes
    ----------
    rows : (K,) int ndarray
        Its frame rows.
    vanishes : bool
    anchor : (N,) int ndarray or None
        Frame rows of the contour that holds it (its parent), if that one is matched.
    weights : (2, N) ndarray or None
        Mean value coordinates in the anchor of the group's centre at its full-size end,
        and of the point it closes into at the other end.
    """

    rows: np.ndarray
    vanishes: bool
    anchor: np.ndarray | None = None
    weights: np.ndarray | None = None


def mean_value_coordinates(polygon: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Floater's mean value coordinates of a point with respect to a closed polygon.

    Weights summing to 1 with ``weights @ polygon == x``; moving the polygon's
    vertices moves the point smoothly with them, staying inside for moderate
    deformations of a polygon it was inside.
    """
    d = polygon - x
    r = np.hypot(d[:, 0], d[:, 1])
    if np.any(r <= 1e-12 * max(float(r.max()), 1e-300)):
        w = (r == r.min()).astype(np.float64)
        return w / w.sum()
    d1 = np.roll(d, -1, axis=0)
    alpha = np.arctan2(d[:, 0] * d1[:, 1] - d[:, 1] * d1[:, 0], (d * d1).sum(axis=1))
    half = np.tan(alpha / 2.0)
    w = (np.roll(half, 1) + half) / r
    total = w.sum()
    if not np.isfinite(total) or abs(total) < 1e-300:
        return np.full(len(polygon), 1.0 / len(polygon))
    return w / total


def placed_groups(frames: np.ndarray, ts: np.ndarray, groups: Sequence[GroupRows], power: int) -> np.ndarray:
    """Frames with each group carried by its parent and shrinking as ``(1 - t) ** power``.

    A group whose parent is matched is moved (its vertex mean) to the point
    that mean value coordinates give in the parent's frame, blended in t from
    those of its centre to those of where it closes: it stays inside a parent
    that moves and changes shape.  Each group is then scaled about that point by
    the extra factor ``(1 - t) ** (power - 1)`` (``t ** (power - 1)`` for one
    that appears): it closes early.  The ends are unchanged.

    Parameters
    ----------
    frames : (T, M, 2) ndarray
        Frames in which each group shrinks (grows) linearly; not changed.
    ts : (T,) ndarray
    groups : sequence of GroupRows
    power : int

    Returns
    -------
    (T, M, 2) ndarray
        ``frames`` itself if there is nothing to do.
    """
    if not groups or (power == 1 and all(g.anchor is None for g in groups)):
        return frames
    out = frames.copy()
    for g in groups:
        sub = out[:, g.rows]
        c = sub.mean(axis=1, keepdims=True)
        size = ((1.0 - ts) if g.vanishes else ts) ** (power - 1)
        if g.anchor is not None:
            towards = ts if g.vanishes else 1.0 - ts
            w = (1.0 - towards)[:, None] * g.weights[0] + towards[:, None] * g.weights[1]
            target = np.einsum("tn,tnd->td", w, frames[:, g.anchor])
            out[:, g.rows] = target[:, None] + (sub - c) * size[:, None, None]
        else:
            out[:, g.rows] = c + (sub - c) * size[:, None, None]
    return out


def resized_groups(
    frames: np.ndarray, ts: np.ndarray, groups: Sequence[GroupRows], scale_in_frames: float, scale: float
) -> np.ndarray:
    """Frames whose groups grow no more than with the whole-shape similarity's ``scale``, as :func:`group_frames`.

    In ``frames`` each group shrinks (grows) linearly in t while the frame it
    rides in grows from 1 to ``scale_in_frames`` (as straight paths do with
    the size of the matched contours alone, which can exceed the whole
    shape's many times: a small square becoming a large one beside a
    vanishing disc would balloon the disc).  Where that law,
    ``(1 - t) ((1 - t) + t scale_in_frames)`` (``t (t + (1 - t) /
    scale_in_frames)`` for a group that appears), is larger than the same
    law with ``scale``, the group is scaled about its vertex mean down to
    it.  The ends are unchanged.
    """
    if not groups or not (np.isfinite(scale_in_frames) and scale_in_frames > 0.0 and scale > 0.0):
        return frames
    t = np.asarray(ts, dtype=np.float64)
    out = None
    for g in groups:
        if g.vanishes:
            ratio = ((1.0 - t) + t * scale) / ((1.0 - t) + t * scale_in_frames)
        else:
            ratio = (t + (1.0 - t) / scale) / (t + (1.0 - t) / scale_in_frames)
        ratio = np.minimum(ratio, 1.0)
        ratio[t == (0.0 if g.vanishes else 1.0)] = 1.0  # exactly the input there
        if (ratio == 1.0).all():
            continue
        out = frames.copy() if out is None else out
        sub = out[:, g.rows]
        c = sub.mean(axis=1, keepdims=True)
        out[:, g.rows] = c + (sub - c) * ratio[:, None, None]
    return frames if out is None else out


def group_rows(
    groups: Sequence[Group], splits: Sequence[int], parents: Sequence[int], ends: tuple[np.ndarray, np.ndarray]
) -> list[GroupRows]:
    """Each group's frame rows, carried by its parent where the parent is matched.

    Parameters
    ----------
    groups : sequence of Group
    splits, parents : sequence of int
        The frame layout: contour k is rows ``splits[k]:splits[k + 1]``.
    ends : (2,) tuple of (M, 2) ndarray
        The frames at t = 0 and 1.
    """
    grouped = {k for g in groups for k in g.members}
    out = []
    for g in groups:
        rows = np.concatenate([np.arange(splits[k], splits[k + 1]) for k in g.members])
        parent = parents[g.members[0]]
        if parent < 0 or parent in grouped:
            out.append(GroupRows(rows, g.vanishes))
            continue
        anchor = np.arange(splits[parent], splits[parent + 1])
        full, empty = (ends[0], ends[1]) if g.vanishes else (ends[1], ends[0])
        lam = [mean_value_coordinates(end[anchor], end[rows].mean(axis=0)) for end in (full, empty)]
        out.append(GroupRows(rows, g.vanishes, anchor, np.stack(lam)))
    return out


def least_haste(
    frames: np.ndarray, ts: np.ndarray, groups: Sequence[GroupRows], meets: Callable[[np.ndarray], bool]
) -> int:
    """The power in HASTE_POWERS that keeps the groups clear in the most frames, the least such.

    Where some power is needed at all, one step more than the least that
    clears the frames given: a crossing can fall between two of them.

    Parameters
    ----------
    frames : (T, M, 2) ndarray
        Frames before :func:`placed_groups`.
    ts : (T,) ndarray
    groups : sequence of GroupRows
    meets : callable
        Whether a group meets another contour (or leaves its parent) in one frame.
    """
    best, index = None, 0
    for i, p in enumerate(HASTE_POWERS):
        count = sum(meets(f) for f in placed_groups(frames, ts, groups, p))
        if best is None or count < best:
            best, index = count, i
        if count == 0:
            break
    return HASTE_POWERS[min(index + 1, len(HASTE_POWERS) - 1) if index > 0 else 0]
