"""Each contour pair of two shapes matched and aligned, with the frame vertices its frame uses.

Given which contour becomes which (:func:`~shapemorph.correspond.contours.match_contours`),
every pair is matched by its feature points against the target brought back
by the whole-shape similarity, aligned by chord length, and given the frame
vertices that the hierarchical frames are built on.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import replace

import numpy as np

from shapemorph.correspond.align import align_vertices
from shapemorph.correspond.match import Correspondence, match_features
from shapemorph.correspond.prior import check_rotation, held_similarity
from shapemorph.geometry.arclength import cumulative_length
from shapemorph.geometry.contour import Contour
from shapemorph.geometry.similarity import ShapeSimilarity, fit_similarity
from shapemorph.interpolate.frame import frame_vertices, refine_edges
from shapemorph.params import MatchParams
from shapemorph.shape import Shape

__all__ = ["aligned_parts", "aligned_similarity", "match_pairs", "nesting"]

Sides = Sequence[tuple[int, int]]


def aligned_similarity(corr: Correspondence, rotation: str = "auto") -> ShapeSimilarity:
    """The least-squares similarity of the aligned source onto the aligned target, by arc length.

    With ``rotation="none"`` its rotation is held within the upright cone
    (:func:`~shapemorph.correspond.prior.held_similarity`): the reading is
    upright, and so is the turn the interpolation takes, also where pins or
    the ends of an open curve make the aligned pair turn a little more.
    """
    al = corr.alignment
    s = cumulative_length(al.source, corr.closed)
    weight = np.diff(s) if corr.closed else np.append(np.diff(s), 0.0)
    weight = 0.5 * (weight + np.roll(weight, 1))
    fit = (held_similarity if check_rotation(rotation) == "none" else fit_similarity)(
        al.source.view(np.complex128)[:, 0], al.target.view(np.complex128)[:, 0], weight
    )
    return ShapeSimilarity.from_complex(*fit) if fit is not None else ShapeSimilarity(1.0, 0.0, (0.0, 0.0))


def nesting(src: Shape, tgt: Shape, sides: Sides) -> tuple[tuple[bool, ...], tuple[int, ...], tuple[bool, ...]]:
    """Hole flag, parent (output index, -1 for none) and closed flag of each output contour.

    ``sides`` gives each output contour's ``(source, target)`` index (-1
    where it has none); a contour's nesting is read on the side that has it.
    """
    out_of = ({i: k for k, (i, _) in enumerate(sides) if i >= 0}, {j: k for k, (_, j) in enumerate(sides) if j >= 0})
    holes, parents, closed = [], [], []
    for i, j in sides:
        shape, idx, lookup = (src, i, out_of[0]) if i >= 0 else (tgt, j, out_of[1])
        holes.append(shape.holes[idx])
        parents.append(lookup[shape.parents[idx]] if shape.holes[idx] else -1)
        closed.append(shape.closed[idx])
    return tuple(holes), tuple(parents), tuple(closed)


def match_pairs(
    src: Shape,
    tgt: Shape,
    sides: Sides,
    similarity: ShapeSimilarity,
    params: MatchParams,
    pin_points: Callable[[int, int], np.ndarray],
) -> list[Correspondence | None]:
    """Feature correspondence of each contour pair (None where a contour has no partner).

    Matched against the target brought back by the whole-shape similarity, so
    that the matcher's least-rotation reading of a symmetric part (a dot, a
    round counter) is the least rotation relative to the whole shape.
    ``pin_points(i, j)`` gives the pins on a pair as ``(n, 2, 2)`` points.
    """
    out = []
    for i, j in sides:
        if i < 0 or j < 0:
            out.append(None)
            continue
        P, Q = src.contour(i), tgt.contour(j)
        if src.holes[i]:  # matched as counter-clockwise copies, turned back afterwards
            P = Contour(P.points[::-1], True, P.input_index[::-1])
            Q = Contour(Q.points[::-1], True, Q.input_index[::-1])
        pq = pin_points(i, j)
        pq[:, 1] = similarity.inverse(pq[:, 1])
        corr = match_features(P, Q.with_points(similarity.inverse(Q.points)), params=params, pins=pq)
        # Aligned again on the target itself: chord-length fractions do not change under a
        # similarity, and the aligned target then holds its input vertices bit for bit.
        out.append(replace(corr, target=Q, alignment=align_vertices(P.points, Q.points, corr.pairs, closed=P.closed)))
    return out


def aligned_parts(
    correspondences: Sequence[Correspondence | None],
    spacing: tuple[float, float] | None,
    max_rel: float | None,
) -> tuple[dict[int, tuple[np.ndarray, np.ndarray, np.ndarray]], dict[int, np.ndarray]]:
    """Aligned contours and frame vertices of each pair, as the frame uses them.

    Parameters
    ----------
    correspondences : sequence of Correspondence or None
    spacing : (float, float) or None
        Longest frame edge on each side (several contours only): longer
        edges get extra aligned vertices.
    max_rel : float or None
        Longest feature, as a fraction of its outline, before it gets extra frame vertices.

    Returns
    -------
    parts : dict
        ``k -> (source, target, frame vertex indices)``, read-only.
    matched : dict
        ``k ->`` indices of the matched feature points among the aligned vertices.
    """
    parts, matched = {}, {}
    for k, corr in enumerate(correspondences):
        if corr is None:
            continue
        al = corr.alignment
        s, t, anchors = al.source, al.target, al.anchors
        matched[k] = anchors
        if spacing is not None:
            s, t, anchors, origin = refine_edges(s, t, anchors, corr.closed, spacing)
            matched[k] = np.flatnonzero(origin >= 0)[al.anchors]
        anchors = frame_vertices(s, t, anchors, corr.closed, max_rel)
        for a in (s, t, anchors):
            a.setflags(write=False)
        parts[k] = (s, t, anchors)
    return parts, matched
