"""Global similarity alignment of two closed contours, used as a prior for matching.

Both contours are resampled uniformly in arc length; the closed-form
similarity fit (the same least-squares fit as the feature metric, Eqs. 1-5,
here on whole contours) is evaluated at every cyclic start offset at once by
FFT cross-correlation, in O(n log n).  The result is the overall rotation,
scale and the start offset that maps source arc length onto target arc
length.  Near-ties (symmetric shapes: a star, an ``o``) resolve to the
least rotation, which is the least-motion reading of the pair.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from shapemorph.geometry.arclength import resample_uniform

__all__ = ["GlobalAlignment", "global_alignment", "open_alignment"]


@dataclass(frozen=True)
class GlobalAlignment:
    """Best similarity between whole contours over all cyclic offsets.

    Attributes
    ----------
    offset : float
        Target arc-length parameter (in [0, 1)) of the source's parameter 0:
        source parameter ``u`` corresponds to target parameter ``u + offset``.
    rotation_rad : float
        Rotation of the fitted similarity (source onto target).
    scale : float
        Scale of the fitted similarity.
    residual : float
        Relative residual ``E_min / S_ww`` in [0, 1] (0 is a perfect fit).
    residuals : (n,) ndarray
        Relative residual at each of the ``n`` evaluated offsets ``k / n``.
    rotations_rad : (n,) ndarray
        Rotation at each offset.
    """

    offset: float
    rotation_rad: float
    scale: float
    residual: float
    residuals: np.ndarray
    rotations_rad: np.ndarray

    def target_param(self, u: np.ndarray) -> np.ndarray:
        """Predicted target parameter of source parameters ``u``."""
        return np.mod(np.asarray(u, dtype=np.float64) + self.offset, 1.0)


def _power_of_two(z: np.ndarray) -> float:
    largest = float(np.abs(z).max())
    return float(np.ldexp(1.0, int(np.frexp(largest)[1]))) if largest > 0.0 and np.isfinite(largest) else 1.0


def global_alignment(
    source: np.ndarray,
    target: np.ndarray,
    *,
    n_samples: int = 512,
    tie_tolerance: float = 0.002,
    tie_relative: float = 0.15,
    rotation_penalty: float = 0.6,
) -> GlobalAlignment:
    """Fit a similarity between two closed contours at every cyclic offset.

    Parameters
    ----------
    source, target : (N, 2) ndarray
        Closed contours, both counter-clockwise.
    n_samples : int, optional
        Uniform samples per contour; offsets are resolved to ``1 / n_samples``
        and refined to sub-sample precision by a parabola through the
        neighbouring residuals.
    tie_tolerance, tie_relative : float, optional
        Offsets whose relative residual is within
        ``tie_tolerance + tie_relative * best`` of the best are treated as
        equally good; among them the one with the smallest absolute rotation
        wins.  The readings of a symmetric shape differ by ~1e-4 relative, a
        posed asymmetric shape's wrong readings by far more (a heart rotated
        by 92 degrees: 0.014 against 0.020 for the next reading).
    rotation_penalty : float, optional
        Offsets are ranked by ``residual * (1 + rotation_penalty * (1 - cos
        rotation) / 2)``: a half turn costs 60% more residual by default.
        Rotated copies of one shape fit so much better at the true rotation
        that they keep it; different shapes drawn in the same orientation,
        which fit about equally badly at every rotation, keep their
        orientation.

    Returns
    -------
    GlobalAlignment
    """
    n = int(n_samples)
    z = resample_uniform(source, True, n) @ np.array([1.0, 1.0j])
    w = resample_uniform(target, True, n) @ np.array([1.0, 1.0j])
    z = z - z.mean()
    w = w - w.mean()
    # Each near unit size by a power of two (exact: the residuals do not change by a bit), so
    # that the squares of a contour near 1e-200 in size do not underflow.
    z_size, w_size = _power_of_two(z), _power_of_two(w)
    z, w = z / z_size, w / w_size
    s_zz = float(np.vdot(z, z).real)
    s_ww = float(np.vdot(w, w).real)
    # c[k] = sum_j conj(z_j) w_{j+k}: the target sample j + k pairs with source sample j.
    c = np.fft.ifft(np.conj(np.fft.fft(z)) * np.fft.fft(w))
    residuals = np.clip(1.0 - np.abs(c) ** 2 / (s_zz * s_ww), 0.0, 1.0)
    rotations = np.angle(c)
    # Rotation costs in proportion to how poorly the shapes fit at all: two different
    # outlines in the same orientation (a residual of 0.3 at several rotations) read
    # without rotation, while a rotated copy of one shape (a residual of 0.01) still
    # reads as rotated.
    score = residuals * (1.0 + rotation_penalty * 0.5 * (1.0 - np.cos(rotations)))
    best = float(score.min())
    near = np.flatnonzero(score <= best + tie_tolerance + tie_relative * best)
    # Several separate minima may lie within the tolerance; keep local minima only.
    local = near[(score[near] <= score[(near - 1) % n]) & (score[near] <= score[(near + 1) % n])]
    if local.size == 0:
        local = near
    k = int(local[np.argmin(np.abs(rotations[local]) + 1e-9 * residuals[local])])
    # Sub-sample refinement of the offset.
    r_m, r_0, r_p = residuals[(k - 1) % n], residuals[k], residuals[(k + 1) % n]
    denom = r_m - 2.0 * r_0 + r_p
    frac = 0.5 * (r_m - r_p) / denom if denom > 1e-15 else 0.0
    frac = float(np.clip(frac, -0.5, 0.5))
    a = c[k] / s_zz * (w_size / z_size)
    residuals.setflags(write=False)
    rotations.setflags(write=False)
    return GlobalAlignment(
        offset=float(np.mod((k + frac) / n, 1.0)),
        rotation_rad=float(np.angle(a)),
        scale=float(np.abs(a)),
        residual=float(residuals[k]),
        residuals=residuals,
        rotations_rad=rotations,
    )


def open_alignment(source: np.ndarray, target: np.ndarray, *, n_samples: int = 512) -> GlobalAlignment:
    """Similarity fit between two open curves with their endpoints in correspondence."""
    n = int(n_samples)
    z = resample_uniform(source, False, n) @ np.array([1.0, 1.0j])
    w = resample_uniform(target, False, n) @ np.array([1.0, 1.0j])
    z = z - z.mean()
    w = w - w.mean()
    s_zz = max(float(np.vdot(z, z).real), 1e-300)
    s_ww = max(float(np.vdot(w, w).real), 1e-300)
    c = np.vdot(z, w)
    a = c / s_zz
    res = float(np.clip(1.0 - abs(c) ** 2 / (s_zz * s_ww), 0.0, 1.0))
    residuals = np.array([res])
    rotations = np.array([float(np.angle(a))])
    residuals.setflags(write=False)
    rotations.setflags(write=False)
    return GlobalAlignment(0.0, float(np.angle(a)), float(abs(a)), res, residuals, rotations)
