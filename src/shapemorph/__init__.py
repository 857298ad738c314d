"""shapemorph: automatic 2D shape morphing.

Feature points (IPAN99), a similarity metric and dynamic programming for the
correspondence, and a two-level hierarchical interpolation (an as-rigid-as-
possible frame polygon plus intrinsic features), after Yang & Feng 2009.

>>> import shapemorph
>>> m = shapemorph.morph(shapemorph.example_shape("star"), shapemorph.example_shape("heart"))
>>> frames = m.frames([0.0, 0.5, 1.0])       # (3, M, 2)
"""

from shapemorph.correspond.align import Alignment, align_vertices
from shapemorph.correspond.contours import ContourCorrespondence, ContourMatchParams, match_contours
from shapemorph.correspond.match import Correspondence, match_features
from shapemorph.correspond.prior import GlobalAlignment, global_alignment
from shapemorph.correspond.similarity import Similarity, feature_similarity
from shapemorph.errors import (
    InputFileError,
    InvalidShapeError,
    MatchingError,
    MissingDependencyError,
    ShapemorphError,
    VertexLimitError,
)
from shapemorph.examples import example_shape
from shapemorph.features.detect import detect_features
from shapemorph.geometry.contour import Contour, as_contour
from shapemorph.morph import METHODS, Morph, morph
from shapemorph.multimorph import ShapeMorph, morph_shapes
from shapemorph.params import DetectionParams, MatchParams
from shapemorph.shape import Shape, as_shape

__all__ = [
    "Alignment",
    "Contour",
    "ContourCorrespondence",
    "ContourMatchParams",
    "Correspondence",
    "DetectionParams",
    "GlobalAlignment",
    "InputFileError",
    "InvalidShapeError",
    "METHODS",
    "MatchParams",
    "MatchingError",
    "MissingDependencyError",
    "Morph",
    "Shape",
    "ShapeMorph",
    "ShapemorphError",
    "Similarity",
    "VertexLimitError",
    "align_vertices",
    "as_contour",
    "as_shape",
    "detect_features",
    "example_shape",
    "feature_similarity",
    "global_alignment",
    "match_contours",
    "match_features",
    "morph",
    "morph_shapes",
]
