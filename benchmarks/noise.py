"""Noise for the speed benchmarks' inputs: outlines as a traced map or scan gives them."""

from __future__ import annotations

import numpy as np

# The noisy inputs' radial noise, as a fraction of the radius.
RADIAL_NOISE = 0.01


def radial_noise(points: np.ndarray, amount: float, seed: int) -> np.ndarray:
    """``points`` moved along the ray from their centroid by a Gaussian ``amount`` of their radius."""
    c = points.mean(axis=0)
    rng = np.random.default_rng(seed)
    return c + (points - c) * (1.0 + amount * rng.standard_normal(points.shape[0]))[:, None]
