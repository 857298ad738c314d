"""Similarity transforms between point sets: the least-squares fit and the transform itself.

With points as complex numbers, a similarity is ``w = a z + b`` (``a`` holds
the scale and the rotation); the least-squares fit of corresponding points
has a closed form (the same one as the feature metric's, on points).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["rms_radius", "ShapeSimilarity", "fit_similarity"]


def fit_similarity(z: np.ndarray, w: np.ndarray, weights: np.ndarray | None = None) -> tuple[complex, complex] | None:
    """``(a, b)`` minimising ``sum weights |a z + b - w|^2``; None if the points ``z`` coincide.

    Parameters
    ----------
    z, w : (n,) complex ndarray
        Corresponding points.
    weights : (n,) ndarray, optional
        Non-negative weights (default 1).
    """
    wt = np.ones(z.shape[0]) if weights is None else np.asarray(weights, dtype=np.float64)
    zm, wm = np.average(z, weights=wt), np.average(w, weights=wt)
    den = float(np.sum(wt * np.abs(z - zm) ** 2))
    if not den > 0.0:
        return None
    a = complex(np.sum(wt * np.conj(z - zm) * (w - wm)) / den)
    if a == 0.0:
        return None
    return a, complex(wm - a * zm)


def rms_radius(points: np.ndarray) -> float:
    """Root mean square distance of ``(n, 2)`` points from their mean, without underflow or overflow.

    Scaled by the largest offset first, so coordinates near 1e-300 or 1e300
    give their radius rather than 0 or inf.
    """
    d = np.asarray(points, dtype=np.float64)
    d = d - d.mean(axis=0)
    m = float(np.max(np.abs(d))) if d.size else 0.0
    if not (m > 0.0 and np.isfinite(m)):
        return 0.0 if m == 0.0 else m
    return m * float(np.sqrt(np.mean(np.sum((d / m) ** 2, axis=1))))


@dataclass(frozen=True)
class ShapeSimilarity:
    """A similarity ``x -> scale * R(rotation_rad) x + translation`` (source onto target)."""

    scale: float
    rotation_rad: float
    translation: tuple[float, float]

    @property
    def _a(self) -> complex:
        return self.scale * complex(np.cos(self.rotation_rad), np.sin(self.rotation_rad))

    def apply(self, points: np.ndarray) -> np.ndarray:
        """Map ``(..., 2)`` source points onto the target."""
        z = np.ascontiguousarray(points, dtype=np.float64).view(np.complex128)
        return (self._a * z + complex(*self.translation)).view(np.float64)

    def inverse(self, points: np.ndarray) -> np.ndarray:
        """Map ``(..., 2)`` target points back onto the source."""
        w = np.ascontiguousarray(points, dtype=np.float64).view(np.complex128)
        return ((w - complex(*self.translation)) / self._a).view(np.float64)

    @classmethod
    def from_complex(cls, a: complex, b: complex) -> "ShapeSimilarity":
        """The similarity ``w = a z + b``."""
        return cls(float(abs(a)), float(np.angle(a)), (float(b.real), float(b.imag)))
