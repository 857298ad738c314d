"""Diagnostic figures (needs the ``figures`` extra: matplotlib).

Each figure function saves one file (PNG, SVG or PDF, chosen by the
extension of ``path``) atomically and returns the
:class:`matplotlib.figure.Figure` it saved, so that callers and tests can
inspect the layout.  Without a path (``path=None``, or the path left out:
``features_figure(points, idx)``) nothing is written and the figure is only
returned, e.g. to show it in a notebook.  Figures have a fixed size and
resolution (:data:`~shapemorph.viz.canvas.DPI` dots per inch) and data axes
at equal scale (:mod:`~shapemorph.viz.canvas`); they follow the pictures of
Yang & Feng (2009).
"""

from shapemorph.viz.figures import features_figure, match_figure
from shapemorph.viz.filmstrip import filmstrip_figure
from shapemorph.viz.frame_figure import frame_figure, morph_frame_figure

__all__ = ["features_figure", "filmstrip_figure", "frame_figure", "match_figure", "morph_frame_figure"]
