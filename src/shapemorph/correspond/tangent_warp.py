"""Where along the target each point of the source lies, by the outlines' tangents: the prior of two different drawings.

The global prior (:mod:`shapemorph.correspond.prior`) predicts a source
point's partner at the same share of the perimeter past the reading's
offset.  Two drawings of one thing rarely share their proportions along
the outline: a cactus whose arm sits low onto one whose arm sits high and is
twice as long, a bug with square legs onto one with round legs.  The
uniform prediction then lands on the trunk where the arm is, and the
features are paired one structure out (the arm melts into the trunk on the
way).  The tangent warp instead aligns the two outlines' tangent
directions, the source turned by the reading, along the best monotone path
(dynamic time warping): an arm's edges turn the way the other arm's do,
wherever along the outline it is.
"""

from __future__ import annotations

import numpy as np

from shapemorph.geometry.arclength import points_at_params, resample_uniform

__all__ = ["WARP_BAND", "WARP_SAMPLES", "mirrored_warp", "tangent_warp", "warp_at"]

WARP_SAMPLES = 256  # samples per outline
WARP_BAND = 0.25  # how far the warp may stray from the uniform prediction, fraction of the perimeter
_SMOOTH_REL = 0.01  # Gaussian smoothing of the samples before their tangents, fraction of the perimeter
_MAX_ADVANCE = 3  # target samples one source step may advance (0: a point of the target takes several)


def _tangent_angles(z: np.ndarray) -> np.ndarray:
    """Tangent directions of a closed, uniformly sampled outline (complex samples), smoothed."""
    m = z.size
    f = np.fft.fftfreq(m, 1.0 / m)
    smooth = np.fft.ifft(np.fft.fft(z) * np.exp(-0.5 * (2.0 * np.pi * _SMOOTH_REL * f) ** 2))
    return np.angle(np.roll(smooth, -1) - np.roll(smooth, 1))


def _canonical_start(points: np.ndarray) -> float:
    """The arc-length parameter of the outline's point farthest from its centroid, to a fraction of a sample.

    Where the warp is pinned, so that it does not depend on which vertex
    the outline happens to start at.
    """
    n = 4 * WARP_SAMPLES
    z = resample_uniform(points, True, n)
    r = np.sum((z - z.mean(axis=0)) ** 2, axis=1)
    k = int(np.argmax(r))
    lo, mid, hi = r[(k - 1) % n], r[k], r[(k + 1) % n]
    curve = lo - 2.0 * mid + hi
    shift = 0.5 * (lo - hi) / curve if curve < 0.0 else 0.0
    return float(np.mod((k + np.clip(shift, -0.5, 0.5)) / n, 1.0))


def warp_at(warp: tuple[np.ndarray, np.ndarray], u: np.ndarray) -> np.ndarray:
    """The warp's target parameter of source parameters ``u``, as an increasing lift (not wrapped)."""
    su, tu = warp
    x = np.asarray(u, dtype=np.float64) - su[0]
    k = np.floor(x)
    return np.interp(x - k + su[0], su, tu) + k


def tangent_warp(
    source: np.ndarray,
    target: np.ndarray,
    offset: float,
    rotation_rad: float,
    *,
    n_samples: int = WARP_SAMPLES,
    band: float = WARP_BAND,
) -> tuple[np.ndarray, np.ndarray]:
    """The monotone map of source arc-length parameters onto the target's that best aligns their tangents.

    The source is sampled from its point farthest from its centroid, at
    ``u_0 + i / n``, and sample 0 starts and ends paired with the target at
    ``u_0 + offset`` (the reading); each step advances the
    target by 0 to 3 samples, at most ``band`` of the perimeter from the
    uniform prediction ``u + offset``; the path minimises the summed
    ``1 - cos`` of the difference between the source's tangent, turned by
    ``rotation_rad``, and the target's.

    Parameters
    ----------
    source, target : (N, 2) ndarray
        Closed contours, both counter-clockwise.
    offset : float
        Target parameter of the source's parameter 0.
    rotation_rad : float
        The reading's rotation, source onto target.
    n_samples : int, optional
    band : float, optional

    Returns
    -------
    source_params, target_params : (n + 1,) ndarray
        Knots of the map, increasing (not strictly for the target), from
        ``u_0``; the last pair closes the outline, one turn on:
        ``target_params[-1] = target_params[0] + 1`` (:func:`warp_at`
        evaluates it).
    """
    m = int(n_samples)
    b = max(1, int(round(band * m)))
    width = 2 * b + 1
    u0 = _canonical_start(source)
    steps = np.arange(m) / m
    z = points_at_params(source, True, np.mod(u0 + steps, 1.0))
    tz = _tangent_angles(z @ np.array([1.0, 1.0j])) + rotation_rad
    w = points_at_params(target, True, np.mod(u0 + offset + steps, 1.0))
    tw = _tangent_angles(w @ np.array([1.0, 1.0j]))
    d = np.arange(-b, b + 1)
    cost = 1.0 - np.cos(tw[(np.arange(m)[:, None] + d[None, :]) % m] - tz[:, None])
    # Band index e = d + b of the target sample paired with source sample i.  A step that
    # advances the target by `adv` samples moves e by adv - 1; the diagonal is tried first,
    # so that ties keep the uniform spacing.
    advances = np.array([1, 0, *range(2, _MAX_ADVANCE + 1)])
    padded = np.full(width + _MAX_ADVANCE, np.inf)
    acc = np.full(width, np.inf)
    acc[b] = cost[0, b]
    came = np.zeros((m, width), dtype=np.int8)
    for i in range(1, m):
        padded[_MAX_ADVANCE - 1 : -1] = acc
        # From band index e - (adv - 1): padded position e + _MAX_ADVANCE - adv.
        options = np.stack([padded[_MAX_ADVANCE - a : _MAX_ADVANCE - a + width] for a in advances])
        pick = np.argmin(options, axis=0)
        came[i] = advances[pick]
        acc = cost[i] + options[pick, np.arange(width)]
    e = np.empty(m, dtype=np.int64)
    e[-1] = b  # back to the reading's offset at the end
    for i in range(m - 1, 0, -1):
        e[i - 1] = e[i] - (int(came[i, e[i]]) - 1)
    source_params = u0 + np.arange(m + 1) / m
    target_params = u0 + offset + (np.arange(m) + e - b) / m
    return source_params, np.append(target_params, target_params[0] + 1.0)


def mirrored_warp(warp: tuple[np.ndarray, np.ndarray], c_p: float, c_q: float) -> tuple[np.ndarray, np.ndarray]:
    """A warp averaged with its mirror image ``u -> c_q - f(c_p - u)``, for two outlines that are their own mirror image.

    ``c_p`` and ``c_q`` are the outlines' mirror constants
    (:func:`~shapemorph.correspond.mirror.mirror_param`): the reflection of
    the point at ``u`` is the point at ``c - u``.  The tangent warp of two
    symmetric shapes can slide one side and not the other (a cat's whiskers
    round into its chin on one side only); the average maps mirrored source
    points to mirrored target points.  Both terms increase with ``u`` and gain
    1 a turn; the mirror term is brought near the warp by one whole shift for
    the whole outline, so the average does both too.
    """
    su, _ = warp
    x = su[:-1]
    a = warp_at(warp, x)
    b = c_q - warp_at(warp, c_p - x)
    # One whole shift for the whole turn (a shift per point would break the lift where a - b
    # crosses a half-integer, and the average would run backwards there).
    b = b + np.rint(np.median(a - b))
    mid = 0.5 * (a + b)
    return su, np.append(mid, mid[0] + 1.0)
