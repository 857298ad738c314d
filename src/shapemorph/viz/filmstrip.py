"""A morphing sequence as a row or grid of filled shapes (Yang & Feng 2009, Fig. 1(c))."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from shapemorph.errors import InvalidShapeError
from shapemorph.geometry.contour import orientation
from shapemorph.viz import canvas as cv
from shapemorph.viz import drawing as dr
from shapemorph.viz.canvas import figure_function

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["filmstrip_figure"]


def _frame_contours(frame: Any, index: int) -> list[np.ndarray]:
    """The contours of one filmstrip frame: one ``(N, 2)`` array or a sequence of them."""
    if isinstance(frame, np.ndarray) and frame.ndim == 2:
        items: list[Any] = [frame]
    elif isinstance(frame, np.ndarray) and frame.ndim == 3:
        items = list(frame)
    else:
        items = list(frame)
        if items and all(np.ndim(c) == 1 for c in items):
            items = [frame]
    if not items:
        raise InvalidShapeError(f"frames[{index}]: holds no contour")
    return items


@figure_function
def filmstrip_figure(
    frames: Sequence[Sequence[np.ndarray]] | np.ndarray,
    ts: np.ndarray,
    *,
    holes: Sequence[bool] | None = None,
    closed: bool = True,
    columns: int | None = None,
) -> Figure:
    """Draw a morphing sequence as a row or grid of filled shapes (Fig. 1(c)).

    Each frame is filled with a colour running from the source colour at
    ``t = 0`` to the target colour at ``t = 1`` and has ``t`` printed under
    it.  All frames share one scale, each centred in its cell.  The contours
    of a frame form one path filled by the nonzero rule, so clockwise holes
    inside counter-clockwise outers stay empty.

    Parameters
    ----------
    frames : sequence of sequences of (N, 2) ndarray, or (T, N, 2) ndarray
        The contours of each frame (a frame may also be one ``(N, 2)`` array).
    ts : (T,) ndarray
        The parameter of each frame.
    holes : sequence of bool, optional
        ``holes[c]`` tells whether contour ``c`` of every frame is a hole;
        if given, contours are reoriented (outers CCW, holes CW) before
        filling.  By default their own orientation decides.
    closed : bool, optional
        Whether the contours are closed; open ones are drawn as lines.
    columns : int, optional
        Frames per row; all in one row by default.

    Returns
    -------
    matplotlib.figure.Figure
        The saved figure; ``fig.axes[i]`` shows frame ``i``.

    Raises
    ------
    InvalidShapeError
        If a contour is not a finite ``(N, 2)`` array.
    ValueError
        If ``ts`` does not match ``frames``,
        ``holes`` does not match a frame, or ``columns`` is not positive.
    """
    _, _, MplPath, PathPatch = cv.import_matplotlib()
    shapes = [
        [dr.as_points(c, f"frames[{i}][{j}]", closed) for j, c in enumerate(_frame_contours(f, i))]
        for i, f in enumerate(frames)
    ]
    t_count = len(shapes)
    if t_count == 0:
        raise ValueError("frames: need at least one frame")
    t = np.array(ts, dtype=np.float64).reshape(-1)
    if t.shape != (t_count,) or not np.isfinite(t).all():
        raise ValueError(f"ts: expected {t_count} finite values, got shape {np.shape(ts)}")
    if holes is not None:
        is_hole = [bool(h) for h in holes]
        for i, contours in enumerate(shapes):
            if len(contours) != len(is_hole):
                raise ValueError(
                    f"holes: {len(is_hole)} flags but frames[{i}] has {len(contours)} contours"
                )
        if closed:
            shapes = [
                [c[::-1].copy() if (orientation(c) > 0) == h else c for c, h in zip(cs, is_hole)]
                for cs in shapes
            ]
    if columns is None:
        columns = t_count
    if isinstance(columns, bool) or not isinstance(columns, (int, np.integer)) or columns < 1:
        raise ValueError(f"columns must be a positive integer, got {columns!r}")
    cols = min(int(columns), t_count)
    rows = -(-t_count // cols)

    cell = float(np.clip(14.0 / cols, 1.0, 2.0))
    label_h, pad = 0.3, 0.1
    fig = cv.new_figure(cols * cell + 2 * pad, rows * (cell + label_h) + 2 * pad)
    lo = np.array([np.vstack(cs).min(axis=0) for cs in shapes])
    hi = np.array([np.vstack(cs).max(axis=0) for cs in shapes])
    scale = cv.scale_to_fit(cell, cell, (hi - lo).max(axis=0), 0.08)
    src_rgb = np.array([int(dr.SOURCE[i:i + 2], 16) for i in (1, 3, 5)]) / 255.0
    tgt_rgb = np.array([int(dr.TARGET[i:i + 2], 16) for i in (1, 3, 5)]) / 255.0

    for i, (contours, ti) in enumerate(zip(shapes, t)):
        r, c = divmod(i, cols)
        bottom = pad + (rows - 1 - r) * (cell + label_h) + label_h
        ax = cv.add_axes(fig, pad + c * cell, bottom, cell, cell)
        s = float(np.clip(ti, 0.0, 1.0))
        colour = (1.0 - s) * src_rgb + s * tgt_rgb
        edge = 0.6 * colour
        if closed:
            verts = np.vstack([np.vstack([cs, cs[:1]]) for cs in contours])
            codes = np.concatenate([
                [MplPath.MOVETO] + [MplPath.LINETO] * (cs.shape[0] - 1) + [MplPath.CLOSEPOLY]
                for cs in contours
            ])
            ax.add_patch(PathPatch(MplPath(verts, codes), facecolor=colour, edgecolor=edge,
                                   lw=0.8, joinstyle="round"))
        else:
            for cs in contours:
                ax.plot(cs[:, 0], cs[:, 1], color=colour, lw=1.6, solid_capstyle="round")
        cv.set_limits(ax, 0.5 * (lo[i] + hi[i]), scale)
        ax.text(0.5, 0.0, f"t = {ti:.2f}", transform=ax.transAxes, ha="center", va="top",
                fontsize=9, clip_on=False)
    return fig
