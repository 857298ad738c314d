"""Shared rendering for the output writers: options, frame times, framing, rasteriser.

Frames reach the writers as sequences of contours, each an ``(N, 2)`` float64
array in the library's y-up frame.  This module is where they are mapped to
image coordinates (x right, y down, origin at the top-left corner of the
picture); no other part of the package sees a y-down axis.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from shapemorph.errors import InvalidShapeError, MissingDependencyError

__all__ = [
    "EASINGS",
    "LOOPS",
    "RenderOptions",
    "ViewTransform",
    "as_frames",
    "as_times",
    "frame_times",
    "parse_colour",
    "render_frame",
    "render_frames",
    "view_transform",
]

EASINGS: tuple[str, ...] = ("linear", "ease-in-out")
LOOPS: tuple[str, ...] = ("forward", "pingpong")

# Antialiasing: coverage is exact along each scanline and sampled on this many
# scanlines per pixel row, so near-horizontal edges get 17 grey levels.
_SUBSCANLINES = 16

Frames = tuple[tuple[np.ndarray, ...], ...]


def parse_colour(colour: str, *, name: str = "colour", allow_transparent: bool = False) -> tuple[int, int, int, int]:
    """Parse a CSS colour name or hex string into ``(r, g, b, a)`` bytes.

    Parameters
    ----------
    colour : str
        ``"#rgb"``, ``"#rrggbb"``, ``"#rrggbbaa"``, a CSS name such as
        ``"white"``, or ``"transparent"`` if ``allow_transparent``.
    name : str, optional
        The option name used in error messages.
    allow_transparent : bool, optional
        Accept ``"transparent"`` (returned as ``(0, 0, 0, 0)``).

    Returns
    -------
    (int, int, int, int)

    Raises
    ------
    InvalidShapeError
        If the colour cannot be parsed.
    MissingDependencyError
        If ``colour`` is a name (not hex) and Pillow, which knows the CSS names, is missing.
    """
    if not isinstance(colour, str) or not colour.strip():
        raise InvalidShapeError(f"{name} must be a colour string, got {colour!r}")
    text = colour.strip().lower()
    if text == "transparent":
        if allow_transparent:
            return (0, 0, 0, 0)
        raise InvalidShapeError(f"{name} cannot be 'transparent'")
    if text.startswith("#"):
        digits = text[1:]
        if len(digits) in (3, 4):
            digits = "".join(c * 2 for c in digits)
        if len(digits) in (6, 8) and all(c in "0123456789abcdef" for c in digits):
            rgba = [int(digits[i : i + 2], 16) for i in range(0, len(digits), 2)]
            return tuple(rgba + [255] * (4 - len(rgba)))  # type: ignore[return-value]
        raise InvalidShapeError(f"{name}: {colour!r} is not a hex colour (#rgb, #rrggbb or #rrggbbaa)")
    try:
        from PIL import ImageColor
    except ImportError as exc:
        raise MissingDependencyError("pillow", "raster", f"The colour name {colour!r}") from exc
    try:
        rgba = ImageColor.getrgb(text)
    except ValueError:
        raise InvalidShapeError(
            f"{name}: {colour!r} is not a colour (use a CSS name such as 'white' or a hex value such as '#1f77b4')"
        ) from None
    return tuple(rgba) + (255,) * (4 - len(rgba))  # type: ignore[return-value]


@dataclass(frozen=True)
class RenderOptions:
    """How frames are drawn; shared by every writer.

    Attributes
    ----------
    size : (int, int)
        Picture width and height in pixels (one frame; a filmstrip is a grid of these).
    fps : float
        Frames per second of animated outputs.
    fill : str
        Fill colour (CSS name or hex, ``#rrggbbaa`` for translucency).
    stroke : str or None
        Outline colour; ``None`` for no outline.
    stroke_width : float
        Outline width in pixels; ignored without ``stroke``.
    background : str
        Background colour or ``"transparent"``.  Transparency is kept where the
        format allows it (SVG, HTML, APNG/PNG alpha, GIF 1-bit transparency);
        MP4 has no alpha and draws on white instead.
    margin_rel : float
        Free border on each side as a fraction of the picture size.

    Raises
    ------
    InvalidShapeError
        On a non-positive size or fps, a negative stroke width, a margin
        outside ``[0, 0.5)`` or a colour that cannot be parsed.  Colour names
        (not hex values) are checked only when Pillow is installed.
    """

    size: tuple[int, int] = (512, 512)
    fps: float = 25.0
    fill: str = "#1f77b4"
    stroke: str | None = None
    stroke_width: float = 0.0
    background: str = "white"
    margin_rel: float = 0.05

    def __post_init__(self) -> None:
        try:
            width, height = (int(v) for v in self.size)
            ok = len(self.size) == 2 and all(int(v) == v for v in self.size)
        except (TypeError, ValueError):
            ok = False
        if not ok or width < 1 or height < 1:
            raise InvalidShapeError(f"size must be two positive integers (width, height), got {self.size!r}")
        object.__setattr__(self, "size", (width, height))
        if not (isinstance(self.fps, (int, float)) and math.isfinite(self.fps) and self.fps > 0):
            raise InvalidShapeError(f"fps must be a positive number, got {self.fps!r}")
        if not (isinstance(self.stroke_width, (int, float)) and math.isfinite(self.stroke_width)
                and self.stroke_width >= 0):
            raise InvalidShapeError(f"stroke_width must be >= 0, got {self.stroke_width!r}")
        if not (isinstance(self.margin_rel, (int, float)) and 0.0 <= self.margin_rel < 0.5):
            raise InvalidShapeError(f"margin_rel must be in [0, 0.5), got {self.margin_rel!r}")
        for name, value, transparent in (("fill", self.fill, False), ("stroke", self.stroke, False),
                                         ("background", self.background, True)):
            if value is None and name == "stroke":
                continue
            try:
                parse_colour(value, name=name, allow_transparent=transparent)
            except MissingDependencyError:
                pass  # a colour name without Pillow: SVG/HTML pass it through to the browser

    @property
    def transparent(self) -> bool:
        """Whether the background is ``"transparent"``."""
        return self.background.strip().lower() == "transparent"

    @property
    def draws_stroke(self) -> bool:
        """Whether an outline is drawn (a stroke colour and a positive width)."""
        return self.stroke is not None and self.stroke_width > 0


def frame_times(n_frames: int, easing: str = "linear", loop: str = "forward") -> np.ndarray:
    """The morph times ``t`` to evaluate, in display order.

    Parameters
    ----------
    n_frames : int
        Number of frames in the output (>= 1); the result has exactly this length.
    easing : {"linear", "ease-in-out"}
        ``"ease-in-out"`` maps ``t`` through the cubic ``3t^2 - 2t^3``.
    loop : {"forward", "pingpong"}
        ``"forward"``: ``0 -> 1``, both ends included.  ``"pingpong"``: a sweep
        ``0 -> 1`` and the way back, with ``t = 1`` shown once.  With an odd
        ``n_frames`` the sequence ends on ``t = 0``; with an even one it stops
        one step before, so that a looping animation does not show ``t = 0``
        twice in a row.

    Returns
    -------
    (n_frames,) ndarray of float64
        Times in ``[0, 1]``; the first is 0.

    Raises
    ------
    InvalidShapeError
        On ``n_frames < 1`` or an unknown easing or loop.
    """
    if isinstance(n_frames, bool) or int(n_frames) != n_frames or n_frames < 1:
        raise InvalidShapeError(f"n_frames must be a positive integer, got {n_frames!r}")
    if easing not in EASINGS:
        raise InvalidShapeError(f"easing must be one of {', '.join(EASINGS)}; got {easing!r}")
    if loop not in LOOPS:
        raise InvalidShapeError(f"loop must be one of {', '.join(LOOPS)}; got {loop!r}")
    n = int(n_frames)
    if loop == "forward":
        t = np.linspace(0.0, 1.0, n)
    else:
        sweep = np.linspace(0.0, 1.0, n // 2 + 1)
        back = sweep[-2::-1][: n - sweep.size]
        t = np.concatenate([sweep, back])
    if easing == "ease-in-out":
        t = t * t * (3.0 - 2.0 * t)
    return t


def as_frames(frames: Sequence[Sequence[ArrayLike]], holes: Sequence[bool]) -> tuple[Frames, tuple[bool, ...]]:
    """Validate frames and hole flags at the writers' public boundary.

    Parameters
    ----------
    frames : sequence of sequence of (N_c, 2) array_like
        ``T`` frames, each with the same number of contours.
    holes : sequence of bool
        One flag per contour.

    Returns
    -------
    frames : tuple of tuple of (N_c, 2) ndarray
        Float64 copies.
    holes : tuple of bool

    Raises
    ------
    InvalidShapeError
        On no frames, a contour count that differs between frames or from
        ``holes``, a contour that is not ``(N, 2)`` with ``N >= 3``, or
        non-finite coordinates.
    """
    hole_flags = tuple(bool(h) for h in holes)
    out = []
    for i, frame in enumerate(frames):
        contours = []
        for j, contour in enumerate(frame):
            arr = np.array(contour, dtype=np.float64, copy=True, order="C")
            if arr.ndim != 2 or arr.shape[1] != 2 or arr.shape[0] < 3:
                raise InvalidShapeError(
                    f"frame {i}, contour {j}: expected an (N, 2) array with N >= 3, got shape {arr.shape}"
                )
            if not np.isfinite(arr).all():
                raise InvalidShapeError(f"frame {i}, contour {j}: coordinates must be finite")
            contours.append(arr)
        if len(contours) != len(hole_flags):
            raise InvalidShapeError(
                f"frame {i} has {len(contours)} contours but {len(hole_flags)} hole flags were given"
            )
        out.append(tuple(contours))
    if not out:
        raise InvalidShapeError("no frames to write")
    if not hole_flags:
        raise InvalidShapeError("frames hold no contours")
    return tuple(out), hole_flags


def as_times(ts: ArrayLike, n_frames: int) -> np.ndarray:
    """Validate the per-frame morph times.

    Parameters
    ----------
    ts : (T,) array_like
        Morph time of each frame.
    n_frames : int
        ``T``.

    Returns
    -------
    (T,) ndarray of float64

    Raises
    ------
    InvalidShapeError
        If the length differs from ``n_frames`` or a time is not finite.
    """
    times = np.array(ts, dtype=np.float64, copy=True).reshape(-1)
    if times.size != n_frames:
        raise InvalidShapeError(f"got {times.size} times for {n_frames} frames")
    if not np.isfinite(times).all():
        raise InvalidShapeError("frame times must be finite")
    return times


@dataclass(frozen=True)
class ViewTransform:
    """A y-flipping similarity from shape coordinates to pixel coordinates.

    ``u = scale * x + offset_x``, ``v = offset_y - scale * y``: ``(u, v)`` in
    pixels, x to the right, y down, ``(0, 0)`` at the top-left corner of the
    picture (pixel ``(i, j)`` covers ``[i, i+1) x [j, j+1)``).

    Attributes
    ----------
    scale : float
        Pixels per shape unit.
    offset_x, offset_y : float
        Pixel position of the shape-space origin.
    size : (int, int)
        Picture width and height in pixels.
    """

    scale: float
    offset_x: float
    offset_y: float
    size: tuple[int, int]

    def apply(self, points: np.ndarray) -> np.ndarray:
        """Map ``(N, 2)`` shape points to ``(N, 2)`` pixel coordinates."""
        uv = np.empty_like(points, dtype=np.float64)
        uv[:, 0] = self.scale * points[:, 0] + self.offset_x
        uv[:, 1] = self.offset_y - self.scale * points[:, 1]
        return uv


def view_transform(frames: Sequence[Sequence[ArrayLike]], options: RenderOptions) -> ViewTransform:
    """The framing shared by every frame: the union of all bounds, fit and centred.

    Parameters
    ----------
    frames : sequence of sequence of (N_c, 2) array_like
        All frames of the animation (pass a single frame to frame it alone).
    options : RenderOptions
        ``size`` and ``margin_rel`` are used.

    Returns
    -------
    ViewTransform
        Aspect ratio kept, y flipped for image rows.
    """
    points = np.concatenate([np.asarray(c, dtype=np.float64).reshape(-1, 2) for f in frames for c in f])
    lo, hi = points.min(axis=0), points.max(axis=0)
    extent = hi - lo
    width, height = options.size
    avail = np.array([width, height], dtype=np.float64) * (1.0 - 2.0 * options.margin_rel)
    with np.errstate(divide="ignore"):
        ratios = np.where(extent > 0, avail / np.where(extent > 0, extent, 1.0), np.inf)
    scale = float(ratios.min()) if np.isfinite(ratios.min()) else 1.0
    centre = 0.5 * (lo + hi)
    return ViewTransform(
        scale=scale,
        offset_x=0.5 * width - scale * float(centre[0]),
        offset_y=0.5 * height + scale * float(centre[1]),
        size=(width, height),
    )


def _import_pil():  # noqa: ANN202 - returns a module
    try:
        from PIL import Image
    except ImportError as exc:
        raise MissingDependencyError("pillow", "raster", "Rendering frames to images") from exc
    return Image


def _polygon_edges(polygons: Sequence[np.ndarray]) -> np.ndarray:
    """``(E, 4)`` edges ``(x0, y0, x1, y1)`` of closed polygons in pixel coordinates."""
    return np.concatenate([np.hstack([p, np.roll(p, -1, axis=0)]) for p in polygons])


def _coverage(edges: np.ndarray, width: int, height: int, rule: str) -> np.ndarray:
    """Fraction of each pixel inside the closed edge set, as a ``(height, width)`` array.

    A scanline rasteriser: every sub-scanline (``_SUBSCANLINES`` per row,
    sampled at their centres) is cut at its crossings with the edges, the
    inside spans follow from the fill rule (``"evenodd"`` or ``"nonzero"``),
    and each span adds its exact horizontal overlap with every pixel it
    touches (a difference array integrated by a cumulative sum).  Vectorised
    over all edges and scanlines of a frame.
    """
    s = _SUBSCANLINES
    x0, y0, x1, y1 = edges.T
    lo, hi = np.minimum(y0, y1), np.maximum(y0, y1)
    # Sub-scanline k sits at y = (k + 0.5) / s; an edge owns those in [lo, hi).
    k_first = np.clip(np.ceil(lo * s - 0.5), 0, height * s).astype(np.int64)
    k_stop = np.clip(np.ceil(hi * s - 0.5), 0, height * s).astype(np.int64)
    counts = k_stop - k_first
    total = int(counts.sum())
    if total == 0:
        return np.zeros((height, width))
    edge = np.repeat(np.arange(edges.shape[0]), counts)
    k = k_first[edge] + (np.arange(total) - np.repeat(np.cumsum(counts) - counts, counts))
    y = (k + 0.5) / s
    xa, ya, xb, yb = x0[edge], y0[edge], x1[edge], y1[edge]
    x = xa + (y - ya) * (xb - xa) / (yb - ya)
    order = np.lexsort((x, k))
    k, x = k[order], x[order]
    if rule == "evenodd":
        start, stop = x[0::2], x[1::2]
        rows = k[0::2] // s
    else:
        winding = np.cumsum(np.where(yb > ya, 1, -1)[order])
        inside = np.flatnonzero(winding[:-1] != 0)  # every row ends at winding 0
        start, stop, rows = x[inside], x[inside + 1], k[inside] // s
    start = np.clip(start, 0.0, width)
    stop = np.clip(stop, 0.0, width)
    flat = np.zeros(height * (width + 2))
    stride = width + 2
    for xs, sign in ((start, 1.0), (stop, -1.0)):
        col = np.floor(xs).astype(np.int64)
        frac = xs - col
        base = rows * stride + col
        flat += np.bincount(base, sign * (1.0 - frac), minlength=flat.size)
        flat += np.bincount(base + 1, sign * frac, minlength=flat.size)
    cover = np.cumsum(flat.reshape(height, stride), axis=1) / s
    return np.clip(cover[:, :width], 0.0, 1.0)


def _stroke_edges(polygons: Sequence[np.ndarray], width_px: float) -> np.ndarray:
    """Edges of a round-joined outline of half-width ``width_px / 2`` (fill with nonzero)."""
    hw = 0.5 * width_px
    n_join = int(np.clip(np.ceil(np.pi * width_px), 8, 64))
    ang = np.linspace(0.0, 2.0 * np.pi, n_join, endpoint=False)
    disc = hw * np.c_[np.cos(ang), np.sin(ang)]
    parts = []
    for p in polygons:
        q = np.roll(p, -1, axis=0)
        d = q - p
        length = np.hypot(d[:, 0], d[:, 1])
        keep = length > 0
        p, q, d, length = p[keep], q[keep], d[keep], length[keep]
        n = np.c_[-d[:, 1], d[:, 0]] * (hw / length)[:, None]
        # Same orientation as the join discs, so the nonzero rule unites them instead of cancelling.
        quad = np.stack([p - n, q - n, q + n, p + n], axis=1)
        parts.append(np.concatenate([quad, np.roll(quad, -1, axis=1)], axis=2).reshape(-1, 4))
        joins = p[:, None, :] + disc[None, :, :]
        parts.append(np.concatenate([joins, np.roll(joins, -1, axis=1)], axis=2).reshape(-1, 4))
    return np.concatenate(parts)


def _over(dst_rgb: np.ndarray, dst_a: np.ndarray, colour: tuple[int, int, int, int], cover: np.ndarray):
    """Composite a flat colour with coverage ``cover`` over premultiplied ``dst`` (float32)."""
    a = cover.astype(np.float32) * np.float32(colour[3] / 255.0)
    keep = 1.0 - a
    rgb = np.asarray(colour[:3], dtype=np.float32) / 255.0
    return dst_rgb * keep[..., None] + a[..., None] * rgb, dst_a * keep + a


def render_frame(
    frame: Sequence[np.ndarray],
    holes: Sequence[bool],
    view: ViewTransform,
    options: RenderOptions,
    *,
    background: str | None = None,
):  # noqa: ANN201 - PIL.Image.Image, imported lazily
    """Rasterise one frame, antialiased, into an RGBA image.

    Contours are filled together with the even-odd rule, so holes and islands
    inside holes come out right whatever their orientation.  Coverage is
    exact along scanlines and averaged over 16 scanlines per pixel row; the
    outline (if any) has round joins and is composited over the fill.

    Parameters
    ----------
    frame : sequence of (N_c, 2) ndarray
        Validated contours (see :func:`as_frames`), y up.
    holes : sequence of bool
        Hole flags (even-odd filling does not need them; kept for symmetry).
    view : ViewTransform
        The framing, normally shared by all frames of the animation.
    options : RenderOptions
    background : str, optional
        Override ``options.background`` (e.g. ``"white"`` for formats without alpha).

    Returns
    -------
    PIL.Image.Image
        Mode ``"RGBA"``, size ``view.size``.
    """
    Image = _import_pil()
    width, height = view.size
    polys = [view.apply(c) for c in frame]
    bg = parse_colour(background or options.background, name="background", allow_transparent=True)
    alpha = np.full((height, width), bg[3] / 255.0, dtype=np.float32)
    rgb = np.broadcast_to(np.asarray(bg[:3], dtype=np.float32) * (bg[3] / 255.0**2), (height, width, 3))
    fill = _coverage(_polygon_edges(polys), width, height, "evenodd")
    rgb, alpha = _over(rgb, alpha, parse_colour(options.fill, name="fill"), fill)
    if options.draws_stroke:
        outline = _coverage(_stroke_edges(polys, options.stroke_width), width, height, "nonzero")
        rgb, alpha = _over(rgb, alpha, parse_colour(options.stroke, name="stroke"), outline)
    if bg[3] == 255:
        straight = rgb  # opaque everywhere: premultiplied is straight
    else:
        straight = np.zeros((height, width, 3), dtype=np.float32)
        np.divide(rgb, alpha[..., None], out=straight, where=alpha[..., None] > 0)
    out = np.empty((height, width, 4), dtype=np.uint8)
    out[..., :3] = np.rint(np.clip(straight, 0.0, 1.0) * 255.0)
    out[..., 3] = np.rint(np.clip(alpha, 0.0, 1.0) * 255.0)
    return Image.frombytes("RGBA", (width, height), out.tobytes())


def render_frames(
    frames: Sequence[Sequence[ArrayLike]],
    holes: Sequence[bool],
    options: RenderOptions = RenderOptions(),
    *,
    view: ViewTransform | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> list:
    """Rasterise all frames with the same framing.

    Parameters
    ----------
    frames : sequence of sequence of (N_c, 2) array_like
        ``T`` frames, y up.
    holes : sequence of bool
        One flag per contour.
    options : RenderOptions, optional
    view : ViewTransform, optional
        The framing; by default :func:`view_transform` of ``frames``.  Pass the
        animation's framing to render a single frame exactly as it appears in it.
    progress : callable, optional
        Called as ``progress(done, total)`` after each frame.

    Returns
    -------
    list of PIL.Image.Image
        ``T`` RGBA images of ``options.size``.
    """
    checked, flags = as_frames(frames, holes)
    if view is None:
        view = view_transform(checked, options)
    images = []
    for i, frame in enumerate(checked):
        images.append(render_frame(frame, flags, view, options))
        if progress is not None:
            progress(i + 1, len(checked))
    return images
