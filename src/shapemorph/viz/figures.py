"""Diagnostic figures: feature points, correspondence, frame polygons, filmstrips.

The pictures follow Yang & Feng (2009): Fig. 1(a) detected feature points,
Fig. 1(b) their correspondence, Fig. 5 frame polygons and a feature in its
edge's local frame, Fig. 6 interpolated frame polygons, Fig. 1(c) a morphing
sequence.  matplotlib is an optional dependency (the ``figures`` extra); it is
imported only when a figure is drawn, and only through its object-oriented
API (``Figure`` + the Agg canvas), so no pyplot global state is touched.

Every function saves one file (PNG, SVG or PDF, chosen by the extension of
``path``) atomically and returns the :class:`matplotlib.figure.Figure` it
saved, so that callers and tests can inspect the layout.  Without a path
(``path=None``, or the path left out: ``features_figure(points, idx)``)
nothing is written and the figure is only returned, e.g. to show it in a
notebook.  Figures have a fixed
size and resolution (:data:`_DPI` dots per inch) and data axes at equal scale.
"""

from __future__ import annotations

import functools
import os
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from shapemorph.errors import InvalidShapeError, MissingDependencyError
from shapemorph.geometry.contour import orientation
from shapemorph.io.atomic import atomic_path

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = ["features_figure", "filmstrip_figure", "frame_figure", "match_figure"]

_DPI = 100
_FORMATS = ("pdf", "png", "svg")

_OUTLINE = "#333333"
_FEATURE = "#d62728"
_UNMATCHED = "#9e9e9e"
_FRAME = "#d62728"
_TRIANGLE = "#1f77b4"
_SOURCE = "#e66101"
_TARGET = "#5e3c99"
# tab10 without its grey, which marks unmatched points.
_PAIR_COLOURS = (
    "#1f77b4",
    "#ff7f0e",
    "#2ca02c",
    "#d62728",
    "#9467bd",
    "#8c564b",
    "#e377c2",
    "#bcbd22",
    "#17becf",
)
_LABEL_OFFSET_PT = 10.0


# --------------------------------------------------------------------------
# matplotlib access and saving


def _import_matplotlib() -> tuple[Any, Any, Any, Any]:
    """Import the matplotlib pieces the figures need.

    Returns
    -------
    Figure, FigureCanvasAgg, Path, PathPatch

    Raises
    ------
    MissingDependencyError
        If matplotlib is not installed.
    """
    try:
        # The bare import comes first: submodules already in sys.modules would
        # otherwise be found even when the package itself is unavailable.
        import matplotlib  # noqa: F401
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
        from matplotlib.patches import PathPatch
        from matplotlib.path import Path as MplPath
    except ImportError:
        raise MissingDependencyError("matplotlib", "figures", "Drawing figures") from None
    return Figure, FigureCanvasAgg, MplPath, PathPatch


def _path_optional(fn: Callable[..., Figure]) -> Callable[..., Figure]:
    """Let a figure function be called without its leading ``path`` (then nothing is saved)."""

    @functools.wraps(fn)
    def call(*args: Any, **kwargs: Any) -> Figure:
        if "path" not in kwargs and not (args and (args[0] is None or isinstance(args[0], (str, os.PathLike)))):
            args = (None, *args)
        return fn(*args, **kwargs)

    return call


def _output_format(path: str | os.PathLike[str] | None) -> str | None:
    """The savefig format named by the extension of ``path`` (None without a path)."""
    if path is None:
        return None
    fmt = Path(path).suffix.lower().lstrip(".")
    if fmt not in _FORMATS:
        raise ValueError(
            f"{path}: unsupported figure format {fmt!r}; use one of "
            + ", ".join(f".{f}" for f in _FORMATS)
        )
    return fmt


def _new_figure(width_in: float, height_in: float) -> Figure:
    Figure, FigureCanvasAgg, _, _ = _import_matplotlib()
    fig = Figure(figsize=(width_in, height_in), dpi=_DPI, facecolor="white")
    FigureCanvasAgg(fig)
    return fig


def _save(fig: Figure, path: str | os.PathLike[str] | None, fmt: str | None) -> None:
    if path is None:
        return
    # Drop creation dates so that repeated renders give the same file.
    metadata = {"svg": {"Date": None}, "pdf": {"CreationDate": None}}.get(fmt)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format=fmt, dpi=_DPI, facecolor="white", metadata=metadata)


def _add_axes(fig: Figure, left_in: float, bottom_in: float, w_in: float, h_in: float) -> Axes:
    """Axes placed in inches from the bottom-left corner, drawn without frame."""
    fw, fh = fig.get_figwidth(), fig.get_figheight()
    ax = fig.add_axes((left_in / fw, bottom_in / fh, w_in / fw, h_in / fh))
    ax.set_axis_off()
    return ax


def _axes_size_in(ax: Axes) -> tuple[float, float]:
    box = ax.get_position()
    return box.width * ax.figure.get_figwidth(), box.height * ax.figure.get_figheight()


def _scale_to_fit(w_in: float, h_in: float, span: np.ndarray, margin_rel: float) -> float:
    """Inches per data unit so that a box of ``span`` plus margins fits."""
    span = np.maximum(np.asarray(span, dtype=np.float64), 0.0)
    size = float(span.max())
    if size == 0.0:
        size = 1.0
    pad = 2.0 * margin_rel * size
    return min(w_in / (span[0] + pad), h_in / (span[1] + pad))


def _set_limits(ax: Axes, centre: np.ndarray, scale: float) -> None:
    """Centre the axes on ``centre`` at ``scale`` inches per data unit (equal in x and y)."""
    w_in, h_in = _axes_size_in(ax)
    hw, hh = 0.5 * w_in / scale, 0.5 * h_in / scale
    ax.set_xlim(centre[0] - hw, centre[0] + hw)
    ax.set_ylim(centre[1] - hh, centre[1] + hh)


def _fit_equal(ax: Axes, points: np.ndarray, margin_rel: float = 0.08) -> float:
    """Frame ``points`` at equal scale in ``ax``; return inches per data unit."""
    lo, hi = points.min(axis=0), points.max(axis=0)
    scale = _scale_to_fit(*_axes_size_in(ax), hi - lo, margin_rel)
    _set_limits(ax, 0.5 * (lo + hi), scale)
    return scale


def _data_to_pixel(ax: Axes, xy: np.ndarray) -> np.ndarray:
    """Map data points of ``ax`` to ``(column, row)`` of the saved raster image.

    Rows count from the top, as in the arrays returned by image readers.
    """
    disp = ax.transData.transform(np.asarray(xy, dtype=np.float64).reshape(-1, 2))
    height_px = ax.figure.get_figheight() * ax.figure.dpi
    return np.column_stack([disp[:, 0], height_px - disp[:, 1]])


# --------------------------------------------------------------------------
# input checks (the figures only read their inputs; copies guard the caller)


def _as_points(points: Any, name: str, closed: bool) -> np.ndarray:
    try:
        arr = np.array(points, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InvalidShapeError(f"{name}: coordinates are not numbers ({exc})") from None
    if arr.ndim != 2 or arr.shape[1] != 2:
        raise InvalidShapeError(f"{name}: expected an (N, 2) array, got shape {arr.shape}")
    n_min = 3 if closed else 2
    if arr.shape[0] < n_min:
        raise InvalidShapeError(f"{name}: needs at least {n_min} points, got {arr.shape[0]}")
    if not np.isfinite(arr).all():
        raise InvalidShapeError(f"{name}: coordinates must be finite (found NaN or inf)")
    return np.ascontiguousarray(arr)


def _as_indices(idx: Any, n: int, name: str) -> np.ndarray:
    arr = np.array(idx)
    if arr.size == 0:
        return np.zeros(0, dtype=np.intp)
    if not np.issubdtype(arr.dtype, np.integer):
        raise ValueError(f"{name}: expected integer vertex indices, got dtype {arr.dtype}")
    if arr.ndim != 1:
        raise ValueError(f"{name}: expected a 1-D array of indices, got shape {arr.shape}")
    if arr.min() < 0 or arr.max() >= n:
        raise ValueError(f"{name}: indices must lie in [0, {n - 1}]")
    return arr.astype(np.intp)


def _as_pairs(pairs: Any, n_src: int, n_tgt: int) -> np.ndarray:
    arr = np.array(pairs)
    if arr.size == 0:
        return np.zeros((0, 2), dtype=np.intp)
    if arr.ndim != 2 or arr.shape[1] != 2:
        raise ValueError(f"pairs: expected a (K, 2) array of index pairs, got shape {arr.shape}")
    src = _as_indices(arr[:, 0], n_src, "pairs[:, 0]")
    tgt = _as_indices(arr[:, 1], n_tgt, "pairs[:, 1]")
    return np.column_stack([src, tgt])


# --------------------------------------------------------------------------
# drawing helpers


def _closed_line(points: np.ndarray, closed: bool) -> np.ndarray:
    return np.vstack([points, points[:1]]) if closed else points


def _label_directions(points: np.ndarray, idx: np.ndarray, closed: bool) -> np.ndarray:
    """Unit vectors pointing away from the shape at vertices ``idx``."""
    n = points.shape[0]
    if closed:
        prev_pts, next_pts = points[(idx - 1) % n], points[(idx + 1) % n]
    else:
        prev_pts = points[np.maximum(idx - 1, 0)]
        next_pts = points[np.minimum(idx + 1, n - 1)]
    here = points[idx]
    e1, e2 = here - prev_pts, next_pts - here
    e1 /= np.maximum(np.hypot(e1[:, 0], e1[:, 1]), 1e-300)[:, None]
    e2 /= np.maximum(np.hypot(e2[:, 0], e2[:, 1]), 1e-300)[:, None]
    # Right-hand normals point outwards on a counter-clockwise contour.
    normal = np.column_stack([e1[:, 1] + e2[:, 1], -(e1[:, 0] + e2[:, 0])])
    away = here - points.mean(axis=0)
    if closed and orientation(points) < 0:
        normal = -normal
    elif not closed:
        normal *= np.where(np.sum(normal * away, axis=1) < 0, -1.0, 1.0)[:, None]
    length = np.hypot(normal[:, 0], normal[:, 1])
    flat = length < 1e-9
    normal[flat] = away[flat]
    length = np.hypot(normal[:, 0], normal[:, 1])
    normal[length == 0] = (0.0, 1.0)
    length[length == 0] = 1.0
    return normal / length[:, None]


def _draw_outline(ax: Axes, points: np.ndarray, closed: bool, **kw: Any) -> None:
    line = _closed_line(points, closed)
    style = {"color": _OUTLINE, "lw": 1.2, "zorder": 1} | kw
    ax.plot(line[:, 0], line[:, 1], solid_joinstyle="round", **style)


def _draw_numbered(
    ax: Axes,
    points: np.ndarray,
    idx: np.ndarray,
    labels: Sequence[str],
    colours: Sequence[str],
    closed: bool,
    *,
    filled: bool = True,
    size_pt: float = 7.0,
    fontsize: float = 9.0,
    weight: str = "bold",
    style: str = "normal",
) -> None:
    """Markers at ``points[idx]`` with ``labels`` placed just outside the shape."""
    if idx.size == 0:
        return
    pos = points[idx]
    dirs = _label_directions(points, idx, closed)
    for p, d, label, colour in zip(pos, dirs, labels, colours):
        ax.plot(
            p[0], p[1], "o", ms=size_pt, mec=colour, mfc=colour if filled else "white",
            mew=1.2, zorder=4, clip_on=False,
        )
        ax.annotate(
            label, xy=(p[0], p[1]), xytext=tuple(_LABEL_OFFSET_PT * d),
            textcoords="offset points", ha="center", va="center", fontsize=fontsize,
            color=colour, fontweight=weight, fontstyle=style, zorder=5, annotation_clip=False,
        )


def _side_by_side(
    source: np.ndarray, target: np.ndarray, gap_rel: float = 0.35
) -> tuple[np.ndarray, np.ndarray]:
    """Both shapes scaled to unit height, the target to the right of the source."""

    def unit_height(p: np.ndarray) -> np.ndarray:
        lo, hi = p.min(axis=0), p.max(axis=0)
        size = hi[1] - lo[1] if hi[1] > lo[1] else max(hi[0] - lo[0], 1.0)
        return (p - lo) / size

    src, tgt = unit_height(source), unit_height(target)
    tgt = tgt + (src[:, 0].max() + gap_rel, 0.0)
    return src, tgt


def _side_by_side_size(src: np.ndarray, tgt: np.ndarray, height_in: float) -> float:
    """A figure width that suits two side-by-side unit-height shapes."""
    both = np.vstack([src, tgt])
    aspect = float(np.ptp(both[:, 0])) / max(float(np.ptp(both[:, 1])), 1e-12)
    return float(np.clip(height_in * aspect * 1.05, 4.0, 12.0))


def _pair_colour(k: int) -> str:
    return _PAIR_COLOURS[k % len(_PAIR_COLOURS)]


def _cyclic_range(start: int, stop: int, n: int, closed: bool) -> np.ndarray:
    """Vertex indices from ``start`` to ``stop`` inclusive, wrapping if closed."""
    if stop > start:
        return np.arange(start, stop + 1)
    if not closed:
        raise ValueError("anchors must increase along an open contour")
    return np.concatenate([np.arange(start, n), np.arange(0, stop + 1)])


def _to_local_frame(part: np.ndarray) -> np.ndarray:
    """``part`` in the frame of its chord: origin at the start, x towards the end."""
    d = part[-1] - part[0]
    length = float(np.hypot(*d))
    u = d / length if length > 0 else np.array([1.0, 0.0])
    rel = part - part[0]
    return np.column_stack([rel @ u, rel @ np.array([-u[1], u[0]])])


# --------------------------------------------------------------------------
# public figures


@_path_optional
def features_figure(
    path: str | os.PathLike[str] | None,
    points: np.ndarray,
    feature_idx: np.ndarray,
    *,
    closed: bool = True,
    title: str | None = None,
) -> Figure:
    """Draw one shape with its feature points marked and numbered (Fig. 1(a)).

    Parameters
    ----------
    path : str, path-like or None
        Output file; ``.png``, ``.svg`` or ``.pdf``.  None or left out:
        nothing is saved, the figure is returned.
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
        The saved figure (one axes, ``fig.axes[0]``).

    Raises
    ------
    MissingDependencyError
        If matplotlib is not installed.
    InvalidShapeError
        If ``points`` is not a finite ``(N, 2)`` array.
    ValueError
        If the extension is unsupported or an index is out of range.
    """
    _import_matplotlib()
    fmt = _output_format(path)
    pts = _as_points(points, "points", closed)
    idx = _as_indices(feature_idx, pts.shape[0], "feature_idx")

    top = 0.45 if title else 0.15
    fig = _new_figure(4.5, 4.5 + top - 0.15)
    ax = _add_axes(fig, 0.15, 0.15, 4.2, 4.2)
    _draw_outline(ax, pts, closed)
    _draw_numbered(ax, pts, idx, [str(k) for k in range(idx.size)], [_FEATURE] * idx.size, closed)
    _fit_equal(ax, pts, margin_rel=0.1)
    if title:
        ax.set_title(title, fontsize=11, pad=12)
    _save(fig, path, fmt)
    return fig


@_path_optional
def match_figure(
    path: str | os.PathLike[str] | None,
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
    target to the right.  Matched pairs share a number ``0..K-1`` (pair
    order) and a colour, and are joined by a thin line of that colour.
    Unmatched detections are hollow grey markers labelled, in small grey
    italics, with their position in ``source_idx`` / ``target_idx``.

    Parameters
    ----------
    path : str, path-like or None
        Output file; ``.png``, ``.svg`` or ``.pdf``.  None or left out:
        nothing is saved, the figure is returned.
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
        The saved figure (one axes, ``fig.axes[0]``).

    Raises
    ------
    MissingDependencyError
        If matplotlib is not installed.
    InvalidShapeError
        If a contour is not a finite ``(N, 2)`` array.
    ValueError
        If the extension is unsupported or an index is out of range.
    """
    _import_matplotlib()
    fmt = _output_format(path)
    src = _as_points(source, "source", closed)
    tgt = _as_points(target, "target", closed)
    s_idx = _as_indices(source_idx, src.shape[0], "source_idx")
    t_idx = _as_indices(target_idx, tgt.shape[0], "target_idx")
    pr = _as_pairs(pairs, src.shape[0], tgt.shape[0])

    src_xy, tgt_xy = _side_by_side(src, tgt)
    height_in = 3.6
    top = 0.45 if title else 0.15
    width_in = _side_by_side_size(src_xy, tgt_xy, height_in)
    fig = _new_figure(width_in + 0.3, height_in + 0.15 + top)
    ax = _add_axes(fig, 0.15, 0.15, width_in, height_in)

    _draw_outline(ax, src_xy, closed)
    _draw_outline(ax, tgt_xy, closed)
    colours = [_pair_colour(k) for k in range(pr.shape[0])]
    for k, (i, j) in enumerate(pr):
        ax.plot(
            [src_xy[i, 0], tgt_xy[j, 0]], [src_xy[i, 1], tgt_xy[j, 1]],
            color=colours[k], lw=1.0, zorder=2, clip_on=False,
        )
    for xy, detected, matched in ((src_xy, s_idx, pr[:, 0]), (tgt_xy, t_idx, pr[:, 1])):
        lone = np.flatnonzero(~np.isin(detected, matched))
        _draw_numbered(
            ax, xy, detected[lone], [str(f) for f in lone], [_UNMATCHED] * lone.size, closed,
            filled=False, size_pt=5.0, fontsize=7.0, weight="normal", style="italic",
        )
        _draw_numbered(ax, xy, matched, [str(k) for k in range(matched.size)], colours, closed)
    _fit_equal(ax, np.vstack([src_xy, tgt_xy]), margin_rel=0.08)
    if title:
        ax.set_title(title, fontsize=11, pad=12)
    _save(fig, path, fmt)
    return fig


@_path_optional
def frame_figure(
    path: str | os.PathLike[str] | None,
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
    path : str, path-like or None
        Output file; ``.png``, ``.svg`` or ``.pdf``.  None or left out:
        nothing is saved, the figure is returned.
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
    MissingDependencyError
        If matplotlib is not installed.
    InvalidShapeError
        If a contour is not a finite ``(N, 2)`` array.
    ValueError
        If the extension is unsupported, the contours differ in length, an
        index is out of range, or ``frames`` is not ``(T, K, 2)``.
    """
    _import_matplotlib()
    fmt = _output_format(path)
    src = _as_points(source, "source", closed)
    tgt = _as_points(target, "target", closed)
    if src.shape != tgt.shape:
        raise ValueError(
            f"source and target must be aligned (same number of vertices), "
            f"got {src.shape[0]} and {tgt.shape[0]}"
        )
    anc = _as_indices(anchors, src.shape[0], "anchors")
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

    part = _cyclic_range(int(anc[feature]), int(anc[(feature + 1) % k]), src.shape[0], closed)

    top_h, title_h, row_h, pad = 3.2, 0.3, 1.8, 0.15
    width = 10.0
    height = top_h + title_h + 2 * pad + (row_h + 0.35 if fr is not None else 0.0)
    fig = _new_figure(width, height)
    y0 = height - pad - title_h - top_h

    # Fig. 5: shapes with frame polygons.
    ax = _add_axes(fig, pad, y0, 6.6, top_h)
    src_xy, tgt_xy = _side_by_side(src, tgt)
    for xy, colour in ((src_xy, _SOURCE), (tgt_xy, _TARGET)):
        _draw_outline(ax, xy, closed)
        ax.plot(xy[part, 0], xy[part, 1], color=colour, lw=2.6, zorder=2, solid_capstyle="round")
        poly = _closed_line(xy[anc], closed)
        ax.plot(poly[:, 0], poly[:, 1], color=_FRAME, lw=1.3, zorder=3)
        ax.plot(xy[anc, 0], xy[anc, 1], "o", color=_FRAME, ms=4, zorder=4, clip_on=False)
    _fit_equal(ax, np.vstack([src_xy, tgt_xy]), margin_rel=0.05)
    ax.set_title("frame polygons", fontsize=10)

    # Fig. 5, top right: the feature in its edge's local frame.
    ax = _add_axes(fig, 7.1, y0, width - 7.1 - pad, top_h)
    local = [_to_local_frame(src[part]), _to_local_frame(tgt[part])]
    ax.axhline(0.0, color="#cccccc", lw=0.8, zorder=0)
    ax.axvline(0.0, color="#cccccc", lw=0.8, zorder=0)
    for xy, colour, name in zip(local, (_SOURCE, _TARGET), ("source", "target")):
        ax.plot([0.0, xy[-1, 0]], [0.0, 0.0], color=_FRAME, lw=1.3, zorder=1)
        ax.plot(xy[:, 0], xy[:, 1], color=colour, lw=1.6, zorder=2, label=name)
    ax.plot([0.0], [0.0], "o", color=_FRAME, ms=4, zorder=3, clip_on=False)
    _fit_equal(ax, np.vstack(local + [np.zeros((1, 2))]), margin_rel=0.08)
    ax.legend(loc="upper right", fontsize=8, frameon=False)
    ax.set_title(f"feature {feature} in its local frame", fontsize=10)

    # Fig. 6: interpolated frame polygons at one scale.
    if fr is not None:
        t_count = fr.shape[0]
        cell_w = (width - 2 * pad) / t_count
        axes = [_add_axes(fig, pad + i * cell_w, pad + 0.2, cell_w, row_h) for i in range(t_count)]
        lo, hi = fr.min(axis=1), fr.max(axis=1)
        scale = _scale_to_fit(cell_w, row_h, (hi - lo).max(axis=0), 0.08)
        centre = 0.5 * (lo + hi)
        ends = {0, t_count - 1}
        nxt, prv = np.roll(np.arange(k), -1), np.roll(np.arange(k), 1)
        inner = np.arange(k) if closed else np.arange(1, k - 1)
        for i, (a, poly) in enumerate(zip(axes, fr)):
            if i in ends:
                for v in inner:
                    tri = poly[[prv[v], v, nxt[v], prv[v]]]
                    a.plot(tri[:, 0], tri[:, 1], color=_TRIANGLE, lw=0.8, ls=(0, (3, 2)), zorder=1)
            line = _closed_line(poly, closed)
            a.plot(line[:, 0], line[:, 1], color=_FRAME, lw=1.3, zorder=2)
            a.plot(poly[:, 0], poly[:, 1], "o", color=_FRAME, ms=2.5, zorder=3, clip_on=False)
            _set_limits(a, centre[i], scale)
        for i, label in ((0, "source"), (t_count - 1, "target")):
            axes[i].text(0.5, -0.02, label, transform=axes[i].transAxes, ha="center",
                         va="top", fontsize=8, clip_on=False)
    _save(fig, path, fmt)
    return fig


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


@_path_optional
def filmstrip_figure(
    path: str | os.PathLike[str] | None,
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
    path : str, path-like or None
        Output file; ``.png``, ``.svg`` or ``.pdf``.  None or left out:
        nothing is saved, the figure is returned.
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
    MissingDependencyError
        If matplotlib is not installed.
    InvalidShapeError
        If a contour is not a finite ``(N, 2)`` array.
    ValueError
        If the extension is unsupported, ``ts`` does not match ``frames``,
        ``holes`` does not match a frame, or ``columns`` is not positive.
    """
    _, _, MplPath, PathPatch = _import_matplotlib()
    fmt = _output_format(path)
    shapes = [
        [_as_points(c, f"frames[{i}][{j}]", closed) for j, c in enumerate(_frame_contours(f, i))]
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
    fig = _new_figure(cols * cell + 2 * pad, rows * (cell + label_h) + 2 * pad)
    lo = np.array([np.vstack(cs).min(axis=0) for cs in shapes])
    hi = np.array([np.vstack(cs).max(axis=0) for cs in shapes])
    scale = _scale_to_fit(cell, cell, (hi - lo).max(axis=0), 0.08)
    src_rgb = np.array([int(_SOURCE[i:i + 2], 16) for i in (1, 3, 5)]) / 255.0
    tgt_rgb = np.array([int(_TARGET[i:i + 2], 16) for i in (1, 3, 5)]) / 255.0

    for i, (contours, ti) in enumerate(zip(shapes, t)):
        r, c = divmod(i, cols)
        bottom = pad + (rows - 1 - r) * (cell + label_h) + label_h
        ax = _add_axes(fig, pad + c * cell, bottom, cell, cell)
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
        _set_limits(ax, 0.5 * (lo[i] + hi[i]), scale)
        ax.text(0.5, 0.0, f"t = {ti:.2f}", transform=ax.transAxes, ha="center", va="top",
                fontsize=9, clip_on=False)
    _save(fig, path, fmt)
    return fig
