"""Frame polygons, a feature in its edge's local frame, and their interpolation (Yang & Feng 2009, Figs. 5 and 6)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from shapemorph.viz import canvas as cv
from shapemorph.viz import drawing as dr
from shapemorph.viz.canvas import figure_function

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["frame_figure", "morph_frame_figure"]


@figure_function
def frame_figure(
    source: np.ndarray,
    target: np.ndarray,
    anchors: np.ndarray,
    frames: np.ndarray | None = None,
    *,
    closed: bool = True,
    feature: int = 0,
) -> Figure:
    """Draw frame polygons and their interpolation (Figs. 5 and 6).

    Top left: both aligned shapes with their frame polygons (red) through the
    anchors, the chosen feature emphasised.  Top right: that feature of the
    source and of the target in its frame edge's local frame (origin at the
    edge start, x along the edge, true size), overlaid.  Bottom row, if
    ``frames`` is given: the frame polygons from source to target at a common
    scale, the per-vertex triangles (previous, self, next) dashed blue on the
    first and last.

    Parameters
    ----------
    source, target : (N, 2) ndarray
        Aligned contours (vertex ``i`` of one corresponds to vertex ``i`` of
        the other), y up.
    anchors : (K,) ndarray of int
        Vertex indices of the matched feature points, in contour order.
    frames : (T, K, 2) ndarray, optional
        Frame polygons from source (``frames[0]``) to target (``frames[-1]``).
    closed : bool, optional
        Whether the contours (and frame polygons) are closed.
    feature : int, optional
        The feature shown in its local frame: the part from
        ``anchors[feature]`` to ``anchors[feature + 1]`` (cyclically if closed).

    Returns
    -------
    matplotlib.figure.Figure
        The saved figure; ``fig.axes`` holds the shapes, the local frame,
        then one axes per entry of ``frames``.

    Raises
    ------
    InvalidShapeError
        If a contour is not a finite ``(N, 2)`` array.
    ValueError
        If the contours differ in length, an
        index is out of range, or ``frames`` is not ``(T, K, 2)``.
    """
    src = dr.as_points(source, "source", closed)
    tgt = dr.as_points(target, "target", closed)
    if src.shape != tgt.shape:
        raise ValueError(
            f"source and target must be aligned (same number of vertices), "
            f"got {src.shape[0]} and {tgt.shape[0]}"
        )
    anc = dr.as_indices(anchors, src.shape[0], "anchors")
    k = anc.size
    if k < 2:
        raise ValueError(f"anchors: need at least 2 anchors, got {k}")
    n_features = k if closed else k - 1
    if not 0 <= feature < n_features:
        raise ValueError(f"feature must lie in [0, {n_features - 1}], got {feature}")
    fr = None
    if frames is not None:
        fr = np.array(frames, dtype=np.float64)
        if fr.ndim != 3 or fr.shape[0] < 1 or fr.shape[1:] != (k, 2):
            raise ValueError(f"frames: expected shape (T, {k}, 2), got {fr.shape}")
        if not np.isfinite(fr).all():
            raise ValueError("frames: coordinates must be finite (found NaN or inf)")

    part = dr.cyclic_range(int(anc[feature]), int(anc[(feature + 1) % k]), src.shape[0], closed)

    top_h, title_h, row_h, pad = 3.2, 0.3, 1.8, 0.15
    width = 10.0
    height = top_h + title_h + 2 * pad + (row_h + 0.35 if fr is not None else 0.0)
    fig = cv.new_figure(width, height)
    y0 = height - pad - title_h - top_h

    # Fig. 5: shapes with frame polygons.
    ax = cv.add_axes(fig, pad, y0, 6.6, top_h)
    src_xy, tgt_xy = dr.side_by_side(src, tgt)
    for xy, colour in ((src_xy, dr.SOURCE), (tgt_xy, dr.TARGET)):
        dr.draw_outline(ax, xy, closed)
        ax.plot(xy[part, 0], xy[part, 1], color=colour, lw=2.6, zorder=2, solid_capstyle="round")
        poly = dr.closed_line(xy[anc], closed)
        ax.plot(poly[:, 0], poly[:, 1], color=dr.FRAME, lw=1.3, zorder=3)
        ax.plot(xy[anc, 0], xy[anc, 1], "o", color=dr.FRAME, ms=4, zorder=4, clip_on=False)
    cv.fit_equal(ax, np.vstack([src_xy, tgt_xy]), margin_rel=0.05)
    ax.set_title("frame polygons", fontsize=10)

    # Fig. 5, top right: the feature in its edge's local frame.
    ax = cv.add_axes(fig, 7.1, y0, width - 7.1 - pad, top_h)
    local = [dr.to_local_frame(src[part]), dr.to_local_frame(tgt[part])]
    ax.axhline(0.0, color="#cccccc", lw=0.8, zorder=0)
    ax.axvline(0.0, color="#cccccc", lw=0.8, zorder=0)
    for xy, colour, name in zip(local, (dr.SOURCE, dr.TARGET), ("source", "target")):
        ax.plot([0.0, xy[-1, 0]], [0.0, 0.0], color=dr.FRAME, lw=1.3, zorder=1)
        ax.plot(xy[:, 0], xy[:, 1], color=colour, lw=1.6, zorder=2, label=name)
    ax.plot([0.0], [0.0], "o", color=dr.FRAME, ms=4, zorder=3, clip_on=False)
    cv.fit_equal(ax, np.vstack(local + [np.zeros((1, 2))]), margin_rel=0.08)
    ax.legend(loc="upper right", fontsize=8, frameon=False)
    ax.set_title(f"feature {feature} in its local frame", fontsize=10)

    # Fig. 6: interpolated frame polygons at one scale.
    if fr is not None:
        t_count = fr.shape[0]
        cell_w = (width - 2 * pad) / t_count
        axes = [cv.add_axes(fig, pad + i * cell_w, pad + 0.2, cell_w, row_h) for i in range(t_count)]
        lo, hi = fr.min(axis=1), fr.max(axis=1)
        scale = cv.scale_to_fit(cell_w, row_h, (hi - lo).max(axis=0), 0.08)
        centre = 0.5 * (lo + hi)
        ends = {0, t_count - 1}
        nxt, prv = np.roll(np.arange(k), -1), np.roll(np.arange(k), 1)
        inner = np.arange(k) if closed else np.arange(1, k - 1)
        for i, (a, poly) in enumerate(zip(axes, fr)):
            if i in ends:
                for v in inner:
                    tri = poly[[prv[v], v, nxt[v], prv[v]]]
                    a.plot(tri[:, 0], tri[:, 1], color=dr.TRIANGLE, lw=0.8, ls=(0, (3, 2)), zorder=1)
            line = dr.closed_line(poly, closed)
            a.plot(line[:, 0], line[:, 1], color=dr.FRAME, lw=1.3, zorder=2)
            a.plot(poly[:, 0], poly[:, 1], "o", color=dr.FRAME, ms=2.5, zorder=3, clip_on=False)
            cv.set_limits(a, centre[i], scale)
        for i, label in ((0, "source"), (t_count - 1, "target")):
            axes[i].text(0.5, -0.02, label, transform=axes[i].transAxes, ha="center",
                         va="top", fontsize=8, clip_on=False)
    return fig


@figure_function
def morph_frame_figure(morph, *, n_times: int = 5, feature: int = 0) -> Figure:
    """:func:`frame_figure` of a :class:`~shapemorph.Morph`'s main contour pair.

    Parameters
    ----------
    morph : Morph
        With frame polygons (the straight and hierarchical methods).
    n_times : int, optional
        Frame polygons drawn, evenly spaced from t = 0 to 1.
    feature : int, optional
        As for :func:`frame_figure`.

    Examples
    --------
    >>> import shapemorph
    >>> from shapemorph.viz import morph_frame_figure
    >>> m = shapemorph.morph(shapemorph.read("star"), shapemorph.read("heart"))
    >>> fig = morph_frame_figure("frames.png", m)  # doctest: +SKIP
    """
    k = morph.main_pair
    lo, hi = morph.layout.splits[k], morph.layout.splits[k + 1]
    rows = morph.frame_anchors
    mine = (rows >= lo) & (rows < hi)
    polygons = morph.frame_polygons(np.linspace(0.0, 1.0, int(n_times)))[:, mine]
    order = np.argsort(rows[mine])
    return frame_figure(morph.source[lo:hi], morph.target[lo:hi], rows[mine][order] - lo, polygons[:, order],
                        closed=morph.layout.closed[k], feature=feature)
