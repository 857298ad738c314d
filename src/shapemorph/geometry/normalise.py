"""Normalisation used for matching only (ALGORITHM A4)."""

from __future__ import annotations

import numpy as np

__all__ = ["normalise_for_matching"]


def normalise_for_matching(points: np.ndarray) -> np.ndarray:
    """Translate and scale so the bounding box is centred and its longer side is 1.

    Each shape is normalised independently, which bounds the appearance
    term ``v`` of the feature similarity by 0.817.
    """
    lo, hi = points.min(0), points.max(0)
    return (points - 0.5 * (lo + hi)) / float(np.max(hi - lo))
