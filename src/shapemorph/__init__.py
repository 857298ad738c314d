"""shapemorph: automatic 2D shape morphing.

Feature points (IPAN99), a similarity metric and dynamic programming for the
correspondence, and a two-level hierarchical interpolation (an as-rigid-as-
possible frame polygon plus intrinsic features), after Yang & Feng 2009.

>>> import shapemorph
>>> m = shapemorph.morph(shapemorph.example_shape("star"), shapemorph.example_shape("heart"))
>>> frames = m.frames([0.0, 0.5, 1.0])       # (3, M, 2)
"""

from shapemorph.chain import Chain, sequence
from shapemorph.correspond.align import Alignment, align_vertices
from shapemorph.correspond.contours import ContourCorrespondence, ContourMatchParams, match_contours
from shapemorph.correspond.match import Correspondence, match_features
from shapemorph.correspond.pins import Pin
from shapemorph.correspond.prior import GlobalAlignment, global_alignment
from shapemorph.correspond.similarity import Similarity, feature_similarity
from shapemorph.errors import (
    InputFileError,
    InputLimitError,
    InvalidShapeError,
    MatchingError,
    MissingDependencyError,
    ShapemorphError,
    ShapemorphWarning,
    VertexLimitError,
)
from shapemorph.examples import example_shape
from shapemorph.features.detect import detect_features
from shapemorph.geometry.contour import Contour, as_contour
from shapemorph.io import read
from shapemorph.morph import DEFAULT_METHOD, METHODS, FrameLayout, Morph, morph
from shapemorph.params import DetectionParams, MatchParams
from shapemorph.shape import Paint, Shape, as_shape

#: Earlier names of :class:`Morph` and :func:`morph` for shapes of several contours.
ShapeMorph = Morph
morph_shapes = morph

__all__ = [
    "Alignment",
    "Chain",
    "Contour",
    "ContourCorrespondence",
    "ContourMatchParams",
    "Correspondence",
    "DEFAULT_METHOD",
    "DetectionParams",
    "FrameLayout",
    "GlobalAlignment",
    "InputFileError",
    "InputLimitError",
    "InvalidShapeError",
    "METHODS",
    "MatchParams",
    "MatchingError",
    "MissingDependencyError",
    "Morph",
    "Paint",
    "Pin",
    "Shape",
    "ShapeMorph",
    "ShapemorphError",
    "ShapemorphWarning",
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
    "read",
    "sequence",
]
