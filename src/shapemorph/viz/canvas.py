"""The figures' canvas: matplotlib imported on demand, figures of fixed size, axes placed in inches, saving.

matplotlib is an optional dependency (the ``figures`` extra); it is imported
only when a figure is drawn, and only through its object-oriented API
(``Figure`` + the Agg canvas), so no pyplot global state is touched.  A
figure function is written as ``draw(...) -> Figure`` and published through
:func:`figure_function`, which adds the optional leading ``path``, checks its
format before any drawing and saves the figure atomically.
"""

from __future__ import annotations

import functools
import inspect
import os
import re
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from shapemorph.errors import MissingDependencyError
from shapemorph.io.atomic import atomic_path

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = ["DPI", "FORMATS", "add_axes", "axes_size_in", "data_to_pixel", "figure_function", "fit_equal",
           "import_matplotlib", "new_figure", "scale_to_fit", "set_limits"]

#: Dots per inch of every figure.
DPI = 100
FORMATS = ("pdf", "png", "svg")

_PATH_DOC = """    path : str, path-like or None
        Output file; ``.png``, ``.svg`` or ``.pdf``.  None or left out:
        nothing is saved, the figure is returned.
"""
_RAISES_DOC = """    MissingDependencyError
        If matplotlib is not installed.
    ValueError
        If the extension of ``path`` is not one of ``.png``, ``.svg``, ``.pdf``.
"""


def import_matplotlib() -> tuple[Any, Any, Any, Any]:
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



def output_format(path: str | os.PathLike[str] | None) -> str | None:
    """The savefig format named by the extension of ``path`` (None without a path)."""
    if path is None:
        return None
    fmt = Path(path).suffix.lower().lstrip(".")
    if fmt not in FORMATS:
        raise ValueError(
            f"{path}: unsupported figure format {fmt!r}; use one of "
            + ", ".join(f".{f}" for f in FORMATS)
        )
    return fmt


def new_figure(width_in: float, height_in: float) -> Figure:
    """A white figure of that size in inches on the Agg canvas."""
    Figure, FigureCanvasAgg, _, _ = import_matplotlib()
    fig = Figure(figsize=(width_in, height_in), dpi=DPI, facecolor="white")
    FigureCanvasAgg(fig)
    return fig


def save(fig: Figure, path: str | os.PathLike[str] | None, fmt: str | None) -> None:
    """Save ``fig`` atomically to ``path`` (nothing without a path), without creation dates."""
    if path is None:
        return
    # Drop creation dates so that repeated renders give the same file.
    metadata = {"svg": {"Date": None}, "pdf": {"CreationDate": None}}.get(fmt)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format=fmt, dpi=DPI, facecolor="white", metadata=metadata)


def add_axes(fig: Figure, left_in: float, bottom_in: float, w_in: float, h_in: float) -> Axes:
    """Axes placed in inches from the bottom-left corner, drawn without frame."""
    fw, fh = fig.get_figwidth(), fig.get_figheight()
    ax = fig.add_axes((left_in / fw, bottom_in / fh, w_in / fw, h_in / fh))
    ax.set_axis_off()
    return ax


def axes_size_in(ax: Axes) -> tuple[float, float]:
    """The width and height of ``ax`` in inches."""
    box = ax.get_position()
    return box.width * ax.figure.get_figwidth(), box.height * ax.figure.get_figheight()


def scale_to_fit(w_in: float, h_in: float, span: np.ndarray, margin_rel: float) -> float:
    """Inches per data unit so that a box of ``span`` plus margins fits."""
    span = np.maximum(np.asarray(span, dtype=np.float64), 0.0)
    size = float(span.max())
    if size == 0.0:
        size = 1.0
    pad = 2.0 * margin_rel * size
    return min(w_in / (span[0] + pad), h_in / (span[1] + pad))


def set_limits(ax: Axes, centre: np.ndarray, scale: float) -> None:
    """Centre the axes on ``centre`` at ``scale`` inches per data unit (equal in x and y)."""
    w_in, h_in = axes_size_in(ax)
    hw, hh = 0.5 * w_in / scale, 0.5 * h_in / scale
    ax.set_xlim(centre[0] - hw, centre[0] + hw)
    ax.set_ylim(centre[1] - hh, centre[1] + hh)


def fit_equal(ax: Axes, points: np.ndarray, margin_rel: float = 0.08) -> float:
    """Frame ``points`` at equal scale in ``ax``; return inches per data unit."""
    lo, hi = points.min(axis=0), points.max(axis=0)
    scale = scale_to_fit(*axes_size_in(ax), hi - lo, margin_rel)
    set_limits(ax, 0.5 * (lo + hi), scale)
    return scale


def data_to_pixel(ax: Axes, xy: np.ndarray) -> np.ndarray:
    """Map data points of ``ax`` to ``(column, row)`` of the saved raster image.

    Rows count from the top, as in the arrays returned by image readers.
    """
    disp = ax.transData.transform(np.asarray(xy, dtype=np.float64).reshape(-1, 2))
    height_px = ax.figure.get_figheight() * ax.figure.dpi
    return np.column_stack([disp[:, 0], height_px - disp[:, 1]])


# --------------------------------------------------------------------------


def figure_function(draw: Callable[..., Figure]) -> Callable[..., Figure]:
    """The public figure function of ``draw(*args, **kwargs) -> Figure``.

    It takes an optional leading ``path`` (a string, path-like or None;
    left out, nothing is saved), fails on a missing matplotlib or an
    unsupported extension before drawing anything, and saves the figure
    atomically.  ``draw``'s docstring is completed with ``path`` and those
    errors.
    """

    @functools.wraps(draw)
    def call(*args: Any, **kwargs: Any) -> Figure:
        if "path" in kwargs:
            path = kwargs.pop("path")
        elif args and (args[0] is None or isinstance(args[0], (str, os.PathLike))):
            path, args = args[0], args[1:]
        else:
            path = None
        import_matplotlib()
        fmt = output_format(path)
        fig = draw(*args, **kwargs)
        save(fig, path, fmt)
        return fig

    signature = inspect.signature(draw)
    path_param = inspect.Parameter("path", inspect.Parameter.POSITIONAL_OR_KEYWORD,
                                   annotation="str | os.PathLike[str] | None")
    call.__signature__ = signature.replace(parameters=[path_param, *signature.parameters.values()])
    doc = draw.__doc__ or ""
    doc = re.sub(r"(\n\s*Parameters\n\s*-+\n)", lambda m: m.group(1) + _PATH_DOC, doc, count=1)
    call.__doc__ = re.sub(r"(\n\s*Raises\n\s*-+\n)", lambda m: m.group(1) + _RAISES_DOC, doc, count=1)
    return call
