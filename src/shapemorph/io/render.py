"""What every output writer shares: the drawing options and the frame times.

Framing lives in :mod:`~shapemorph.io.view`, what is drawn with which paint
in :mod:`~shapemorph.io.style`, and pixels in :mod:`~shapemorph.io.raster`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from shapemorph.errors import InvalidShapeError
from shapemorph.io.colour import parse_colour

__all__ = ["DEFAULT_FILL", "EASINGS", "LOOPS", "RenderOptions", "as_times", "frame_time_at", "frame_times"]

EASINGS: tuple[str, ...] = ("linear", "ease-in-out")
LOOPS: tuple[str, ...] = ("forward", "pingpong")

#: Fill of closed contours (and colour of open curves) when neither the options nor the inputs give one.
DEFAULT_FILL = "#1f77b4"
#: Outline width, as a fraction of the smaller picture side, when neither the options nor the inputs give one.
DEFAULT_STROKE_WIDTH_REL = 0.008


@dataclass(frozen=True)
class RenderOptions:
    """How frames are drawn; shared by every writer.

    Colours given here override the inputs' own paints
    (:attr:`Shape.paints <shapemorph.shape.Shape.paints>`, blended from
    source to target by :meth:`Morph.shapes <shapemorph.morph.Morph.shapes>`);
    left at ``None`` the inputs' paints are used, else the defaults.  The
    precedence is always: explicit option > input paint > default.

    Attributes
    ----------
    size : (int, int)
        Picture width and height in pixels (one frame; a filmstrip is a grid of these).
    fps : float
        Frames per second of animated outputs.
    fill : str or None
        Fill of closed contours (CSS name or hex, ``#rrggbbaa`` for
        translucency, ``"none"``).  ``None``: each part's own fill, else
        :data:`DEFAULT_FILL`.  Open curves are never filled.
    stroke : str or None
        Outline colour of closed contours and colour of open curves
        (``"none"``: no outline).  ``None``: the inputs' own strokes; closed
        contours without one get no outline; open curves fall back to the
        fill colour.
    stroke_width : float or None
        Outline and curve width in pixels (0: no outline on closed
        contours).  ``None``: the inputs' own widths (scaled to pixels), else
        :data:`DEFAULT_STROKE_WIDTH_REL` of the smaller picture side.
    background : str
        Background colour or ``"transparent"``.  Transparency is kept where the
        format allows it (SVG, HTML, Lottie, APNG/PNG alpha, GIF 1-bit
        transparency); MP4 has no alpha and draws on white instead.
    margin_rel : float
        Free border on each side as a fraction of the picture size.

    Raises
    ------
    InvalidShapeError
        On a non-positive size or fps, a negative stroke width, a margin
        outside ``[0, 0.5)`` or a colour that is not a CSS colour.
    """

    size: tuple[int, int] = (512, 512)
    fps: float = 25.0
    fill: str | None = None
    stroke: str | None = None
    stroke_width: float | None = None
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
        if self.stroke_width is not None and not (
            isinstance(self.stroke_width, (int, float)) and math.isfinite(self.stroke_width) and self.stroke_width >= 0
        ):
            raise InvalidShapeError(f"stroke_width must be >= 0, got {self.stroke_width!r}")
        if not (isinstance(self.margin_rel, (int, float)) and 0.0 <= self.margin_rel < 0.5):
            raise InvalidShapeError(f"margin_rel must be in [0, 0.5), got {self.margin_rel!r}")
        for name, value in (("fill", self.fill), ("stroke", self.stroke), ("background", self.background)):
            if value is None and name != "background":
                continue
            if name != "background" and isinstance(value, str) and value.strip().lower() == "none":
                continue
            parse_colour(value, name=name, allow_transparent=name == "background")

    @property
    def transparent(self) -> bool:
        """Whether the background is ``"transparent"``."""
        return self.background.strip().lower() == "transparent"

    @property
    def default_stroke_width(self) -> float:
        """Outline width in pixels used when neither the options nor the inputs give one."""
        return max(1.0, DEFAULT_STROKE_WIDTH_REL * min(self.size))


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
    return frame_time_at(np.arange(int(n_frames), dtype=np.float64), int(n_frames), easing, loop)


def frame_time_at(positions: ArrayLike, n_frames: int, easing: str = "linear", loop: str = "forward") -> np.ndarray:
    """The morph time shown at fractional frame ``positions`` of a :func:`frame_times` sequence.

    ``frame_time_at(np.arange(n), n, ...)`` equals ``frame_times(n, ...)``;
    in between, time runs linearly (before easing) from one frame to the
    next, so players that blend between frames (Lottie, SMIL) can be checked
    against the true frames at any position.

    Parameters
    ----------
    positions : array_like of float
        Frame positions in ``[0, n_frames - 1]``.
    n_frames : int
    easing, loop : str
        As for :func:`frame_times`.

    Returns
    -------
    ndarray of float64
        Same shape as ``positions``.
    """
    if easing not in EASINGS:
        raise InvalidShapeError(f"easing must be one of {', '.join(EASINGS)}; got {easing!r}")
    if loop not in LOOPS:
        raise InvalidShapeError(f"loop must be one of {', '.join(LOOPS)}; got {loop!r}")
    f = np.asarray(positions, dtype=np.float64)
    n = int(n_frames)
    if n <= 1:
        t = np.zeros_like(f)
    elif loop == "forward":
        t = f / (n - 1)
    else:
        half = n // 2
        t = np.where(f <= half, f / half, (2 * half - f) / half)
    t = np.clip(t, 0.0, 1.0)
    if easing == "ease-in-out":
        t = t * t * (3.0 - 2.0 * t)
    return t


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


