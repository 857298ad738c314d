"""Feature-point detection (IPAN99, Chetverikov & Szabo 1999) with optional smoothing."""

from shapemorph.features.detect import detect_features, feature_sharpness
from shapemorph.features.ipan import ipan_sharpness, suppress_non_maxima

__all__ = [
    "detect_features",
    "feature_sharpness",
    "ipan_sharpness",
    "suppress_non_maxima",
]
