"""What the figures draw with: input checks (copies guard the caller), palette, outlines, labels, layouts."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from shapemorph.errors import InvalidShapeError
from shapemorph.geometry.contour import orientation

if TYPE_CHECKING:
    from matplotlib.axes import Axes

__all__ = ["FEATURE", "FRAME", "LABEL_OFFSET_PT", "OUTLINE", "PAIR_COLOURS", "SOURCE", "TARGET", "TRIANGLE",
           "UNMATCHED", "as_indices", "as_pairs", "as_points", "closed_line", "cyclic_range", "draw_numbered",
           "draw_outline", "label_directions", "pair_colour", "side_by_side", "side_by_side_size", "to_local_frame"]

OUTLINE = "#333333"
FEATURE = "#d62728"
UNMATCHED = "#9e9e9e"
FRAME = "#d62728"
TRIANGLE = "#1f77b4"
SOURCE = "#e66101"
TARGET = "#5e3c99"
# tab10 without its grey, which marks unmatched points.
PAIR_COLOURS = (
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
LABEL_OFFSET_PT = 10.0


def as_points(points: Any, name: str, closed: bool) -> np.ndarray:
    """A finite ``(N, 2)`` float copy of ``points`` (at least 3 points closed, 2 open)."""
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


def as_indices(idx: Any, n: int, name: str) -> np.ndarray:
    """Integer vertex indices in ``[0, n)`` as a 1-D copy."""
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


def as_pairs(pairs: Any, n_src: int, n_tgt: int) -> np.ndarray:
    """A ``(K, 2)`` array of source and target vertex indices."""
    arr = np.array(pairs)
    if arr.size == 0:
        return np.zeros((0, 2), dtype=np.intp)
    if arr.ndim != 2 or arr.shape[1] != 2:
        raise ValueError(f"pairs: expected a (K, 2) array of index pairs, got shape {arr.shape}")
    src = as_indices(arr[:, 0], n_src, "pairs[:, 0]")
    tgt = as_indices(arr[:, 1], n_tgt, "pairs[:, 1]")
    return np.column_stack([src, tgt])


# --------------------------------------------------------------------------
# drawing helpers


def closed_line(points: np.ndarray, closed: bool) -> np.ndarray:
    """The points with the first repeated at the end if closed, for plotting."""
    return np.vstack([points, points[:1]]) if closed else points


def label_directions(points: np.ndarray, idx: np.ndarray, closed: bool) -> np.ndarray:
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


def draw_outline(ax: Axes, points: np.ndarray, closed: bool, **kw: Any) -> None:
    """The contour as a line in the outline colour (``kw`` overrides the style)."""
    line = closed_line(points, closed)
    style = {"color": OUTLINE, "lw": 1.2, "zorder": 1} | kw
    ax.plot(line[:, 0], line[:, 1], solid_joinstyle="round", **style)


def draw_numbered(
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
    dirs = label_directions(points, idx, closed)
    for p, d, label, colour in zip(pos, dirs, labels, colours):
        ax.plot(
            p[0], p[1], "o", ms=size_pt, mec=colour, mfc=colour if filled else "white",
            mew=1.2, zorder=4, clip_on=False,
        )
        ax.annotate(
            label, xy=(p[0], p[1]), xytext=tuple(LABEL_OFFSET_PT * d),
            textcoords="offset points", ha="center", va="center", fontsize=fontsize,
            color=colour, fontweight=weight, fontstyle=style, zorder=5, annotation_clip=False,
        )


def side_by_side(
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


def side_by_side_size(src: np.ndarray, tgt: np.ndarray, height_in: float) -> float:
    """A figure width that suits two side-by-side unit-height shapes."""
    both = np.vstack([src, tgt])
    aspect = float(np.ptp(both[:, 0])) / max(float(np.ptp(both[:, 1])), 1e-12)
    return float(np.clip(height_in * aspect * 1.05, 4.0, 12.0))


def pair_colour(k: int) -> str:
    """The colour of matched pair ``k``."""
    return PAIR_COLOURS[k % len(PAIR_COLOURS)]


def cyclic_range(start: int, stop: int, n: int, closed: bool) -> np.ndarray:
    """Vertex indices from ``start`` to ``stop`` inclusive, wrapping if closed."""
    if stop > start:
        return np.arange(start, stop + 1)
    if not closed:
        raise ValueError("anchors must increase along an open contour")
    return np.concatenate([np.arange(start, n), np.arange(0, stop + 1)])


def to_local_frame(part: np.ndarray) -> np.ndarray:
    """``part`` in the frame of its chord: origin at the start, x towards the end."""
    d = part[-1] - part[0]
    length = float(np.hypot(*d))
    u = d / length if length > 0 else np.array([1.0, 0.0])
    rel = part - part[0]
    return np.column_stack([rel @ u, rel @ np.array([-u[1], u[0]])])


