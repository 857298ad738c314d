"""Diagnostic figures (needs the ``figures`` extra: matplotlib)."""

from shapemorph.viz.figures import (
    features_figure,
    filmstrip_figure,
    frame_figure,
    match_figure,
)

__all__ = [
    "features_figure",
    "filmstrip_figure",
    "frame_figure",
    "match_figure",
]
