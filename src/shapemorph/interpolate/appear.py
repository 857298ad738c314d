"""Contours with no partner: they grow from a point, or shrink into one.

A contour left unmatched by the contour correspondence vanishes into (or
appears from) a point on the other side
(:func:`~shapemorph.correspond.contours.match_contours` chooses it: inside
the body that holds it there).  An outer contour takes its holes with it.
The group is its own shape scaled linearly in t to (from) zero about a
control point that moves with the rest of the shape, and turned and scaled
with the whole-shape similarity.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

__all__ = ["Group", "group_frames", "unmatched_groups"]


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
