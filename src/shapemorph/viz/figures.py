"""Feature points and their correspondence (Yang & Feng 2009, Figs. 1(a) and 1(b))."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from shapemorph.viz import canvas as cv
from shapemorph.viz import drawing as dr
from shapemorph.viz.canvas import figure_function

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["features_figure", "match_figure"]


@figure_function
def features_figure(
    points: np.ndarray,
    feature_idx: np.ndarray,
    *,
    closed: bool = True,
    title: str | None = None,
) -> Figure:
    """Draw one shape with its feature points marked and numbered (Fig. 1(a)).

    Parameters
    ----------
    points : (N, 2) ndarray
        Contour vertices ``(x, y)``, y up.
    feature_idx : (F,) ndarray of int
        Vertex indices of the feature points, numbered ``0..F-1`` in this order.
    closed : bool, optional
        Whether the contour is closed.
    title : str, optional
        Text above the shape.

    Returns
    -------
    matplotlib.figure.Figure
        The saved figure: one axes, ``fig.axes[0]``, the shape in it.

    Raises
    ------
    InvalidShapeError
        If ``points`` is not a finite ``(N, 2)`` array.
    ValueError
        If ``feature_idx`` holds an index out of range.
    """
    pts = dr.as_points(points, "points", closed)
    idx = dr.as_indices(feature_idx, pts.shape[0], "feature_idx")

    top = 0.45 if title else 0.15
    fig = cv.new_figure(4.5, 4.5 + top - 0.15)
    ax = cv.add_axes(fig, 0.15, 0.15, 4.2, 4.2)
    dr.draw_outline(ax, pts, closed)
    dr.draw_numbered(ax, pts, idx, [str(k) for k in range(idx.size)], [dr.FEATURE] * idx.size, closed)
    cv.fit_equal(ax, pts, margin_rel=0.1)
    if title:
        ax.set_title(title, fontsize=11, pad=12)
    return fig



@figure_function
def match_figure(
    source: np.ndarray,
    target: np.ndarray,
    source_idx: np.ndarray,
    target_idx: np.ndarray,
    pairs: np.ndarray,
    *,
    closed: bool = True,
    title: str | None = None,
) -> Figure:
    """Draw the feature correspondence between two shapes (Fig. 1(a)-(b)).

    Both shapes are scaled to a common height and placed side by side, the
    target to the right.  Matched pairs share a label ``p0..p{K-1}`` (their
    row in ``pairs``) and a colour, and are joined by a thin line of that
    colour.  Detected feature points no pair sits on are hollow grey markers
    labelled, in small grey italics, ``f`` and their position in
    ``source_idx`` / ``target_idx`` (``f3``: the fourth detection), so the
    two numberings cannot be confused.  A pair may sit on a vertex that is
    no detected feature point (see
    :attr:`~shapemorph.correspond.match.Correspondence.pairs`).

    Parameters
    ----------
    source, target : (N, 2), (M, 2) ndarray
        Contour vertices, y up.
    source_idx, target_idx : (F,), (G,) ndarray of int
        Vertex indices of all detected feature points on each shape.
    pairs : (K, 2) ndarray of int
        ``pairs[k] = (i, j)``: source vertex ``i`` matches target vertex ``j``.
    closed : bool, optional
        Whether the contours are closed.
    title : str, optional
        Text above the shapes.

    Returns
    -------
    matplotlib.figure.Figure
        The saved figure: one axes, ``fig.axes[0]``, both shapes side by side.

    Raises
    ------
    InvalidShapeError
        If ``source`` or ``target`` is not a finite ``(N, 2)`` array.
    ValueError
        If ``source_idx``, ``target_idx`` or ``pairs`` holds an index out of range.
    """
    src = dr.as_points(source, "source", closed)
    tgt = dr.as_points(target, "target", closed)
    s_idx = dr.as_indices(source_idx, src.shape[0], "source_idx")
    t_idx = dr.as_indices(target_idx, tgt.shape[0], "target_idx")
    pr = dr.as_pairs(pairs, src.shape[0], tgt.shape[0])

    src_xy, tgt_xy = dr.side_by_side(src, tgt)
    height_in = 3.6
    top = 0.45 if title else 0.15
    width_in = dr.side_by_side_size(src_xy, tgt_xy, height_in)
    fig = cv.new_figure(width_in + 0.3, height_in + 0.15 + top)
    ax = cv.add_axes(fig, 0.15, 0.15, width_in, height_in)

    dr.draw_outline(ax, src_xy, closed)
    dr.draw_outline(ax, tgt_xy, closed)
    colours = [dr.pair_colour(k) for k in range(pr.shape[0])]
    for k, (i, j) in enumerate(pr):
        ax.plot(
            [src_xy[i, 0], tgt_xy[j, 0]], [src_xy[i, 1], tgt_xy[j, 1]],
            color=colours[k], lw=1.0, zorder=2, clip_on=False,
        )
    for xy, detected, matched in ((src_xy, s_idx, pr[:, 0]), (tgt_xy, t_idx, pr[:, 1])):
        lone = np.flatnonzero(~np.isin(detected, matched))
        dr.draw_numbered(
            ax, xy, detected[lone], [f"f{f}" for f in lone], [dr.UNMATCHED] * lone.size, closed,
            filled=False, size_pt=5.0, fontsize=7.0, weight="normal", style="italic",
        )
        dr.draw_numbered(ax, xy, matched, [f"p{k}" for k in range(matched.size)], colours, closed)
    cv.fit_equal(ax, np.vstack([src_xy, tgt_xy]), margin_rel=0.08)
    if title:
        ax.set_title(title, fontsize=11, pad=12)
    return fig

