"""Contour model and elementary geometry on polylines."""

from shapemorph.geometry.arclength import (
    cumulative_length,
    points_at_params,
    resample_uniform,
    vertex_params,
)
from shapemorph.geometry.contour import Contour, area_centroid, as_contour, signed_area
from shapemorph.geometry.intersect import crosses_itself
from shapemorph.geometry.normalise import normalise_for_matching
from shapemorph.geometry.smoothing import gaussian_smooth

__all__ = [
    "Contour",
    "area_centroid",
    "as_contour",
    "crosses_itself",
    "cumulative_length",
    "gaussian_smooth",
    "normalise_for_matching",
    "points_at_params",
    "resample_uniform",
    "signed_area",
    "vertex_params",
]
