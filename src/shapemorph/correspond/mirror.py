"""Mirror-symmetric shapes keep a mirror-symmetric correspondence.

Icons and glyphs are often drawn symmetric about a vertical axis.  Matched
feature by feature, the two halves can still pair unevenly (a corner matched
on one side, skipped on the other), and the morph then leans to one side on
its way between two symmetric ends.  Where both closed outlines are their
own mirror image, the matched pairs are averaged with their mirror image, so
that mirrored points of the source go to mirrored points of the target.

An outline is its own mirror image about an axis through its centroid
when the reflection of the point at arc-length parameter ``u`` is the point
at ``c - u`` for one constant ``c``: the same shape traced the same way, not
only the same set of points (an icon whose stem joins its cap through a slit
on one side only is not).
"""

from __future__ import annotations

import numpy as np

from shapemorph.geometry.arclength import points_at_params, vertex_params

__all__ = ["MIRROR_TOL", "mirror_axes", "mirror_param", "mirrored_pairs"]

#: Root mean square distance between the reflected outline and the outline traced backwards from
#: ``c``, as a fraction of the diagonal, below which an outline is its own mirror image.
MIRROR_TOL = 0.005
_SAMPLES = 1024
_DISAGREE = 0.25  # the pairs and their mirror image further apart than this (of the outline) read differently


def mirror_param(points: np.ndarray, axis_rad: float = np.pi / 2) -> float | None:
    """The constant ``c`` with mirror(P(u)) = P(c - u), if the closed outline is its own mirror image.

    With the outline resampled evenly in arc length and written as a Fourier
    series ``z(u) = sum a_k exp(2 pi i k u)`` (centred, the axis turned
    upright), the mean square distance between the reflection ``-conj(z(u))``
    and ``z(c - u)`` is ``sum 2 |a_k|^2 + 2 Re sum a_k^2 exp(2 pi i k c)``:
    one FFT gives it for every ``c`` at once.

    Parameters
    ----------
    points : (N, 2) ndarray
        A closed outline.
    axis_rad : float, optional
        Direction of the mirror axis, which passes through the outline's
        centroid (default: vertical).

    Returns
    -------
    float or None
        ``c`` in [0, 1) (normalised arc length), or None where the root mean
        square distance exceeds :data:`MIRROR_TOL` of the diagonal.
    """
    P = np.asarray(points, dtype=np.float64)
    if P.shape[0] < 3:
        return None
    span = P.max(axis=0) - P.min(axis=0)
    big = float(span.max())
    if not (big > 0.0 and np.isfinite(big)):
        return None
    # At unit size first (a diagonal of 1e-300 or 1e300 would underflow or overflow).
    diag = big * float(np.hypot(*(span / big)))
    u = np.arange(_SAMPLES) / _SAMPLES
    z = (points_at_params((P - P.min(axis=0)) / diag, True, u) @ np.array([1.0, 1.0j])) * np.exp(
        1j * (np.pi / 2 - axis_rad)
    )
    a = np.fft.fft(z - z.mean()) / _SAMPLES
    energy = 2.0 * float(np.sum(np.abs(a) ** 2))
    # E(m / S) for every sample m, then a parabola through the least and its neighbours.
    err = energy + 2.0 * np.real(np.fft.ifft(a * a)) * _SAMPLES
    m = int(np.argmin(err))
    lo, mid, hi = err[(m - 1) % _SAMPLES], err[m], err[(m + 1) % _SAMPLES]
    curve = lo - 2.0 * mid + hi
    shift = 0.5 * (lo - hi) / curve if curve > 0.0 else 0.0
    c = (m + float(np.clip(shift, -0.5, 0.5))) / _SAMPLES
    k = np.fft.fftfreq(_SAMPLES, 1.0 / _SAMPLES)
    best = energy + 2.0 * float(np.real(np.sum(a * a * np.exp(2j * np.pi * k * c))))
    if not np.sqrt(max(best, 0.0)) <= MIRROR_TOL:
        return None
    return float(c % 1.0)


def mirror_axes(P: np.ndarray, Q: np.ndarray, rotation_rad: float = 0.0, upright: bool = False) -> tuple[float, float] | None:
    """The mirror constants ``(c_P, c_Q)`` of two closed outlines that are both their own mirror image, else None.

    The source's axis is vertical, the target's turned by ``rotation_rad``
    (the global prior's rotation), or vertical too where the reading is
    ``upright`` (turned by a few degrees at most, which the axis of a target
    drawn upright does not share).
    """
    c_p = mirror_param(P)
    if c_p is None:
        return None
    c_q = mirror_param(Q, np.pi / 2 + rotation_rad)
    if c_q is None and upright:
        c_q = mirror_param(Q)
    return None if c_q is None else (c_p, c_q)


def _nearest_vertex(params: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Index of the vertex whose parameter is nearest ``x`` around the loop (``params`` increasing in [0, 1))."""
    n = params.size
    hi = np.searchsorted(params, x) % n
    lo = (hi - 1) % n
    d_hi = np.abs((params[hi] - x + 0.5) % 1.0 - 0.5)
    d_lo = np.abs((params[lo] - x + 0.5) % 1.0 - 0.5)
    return np.where(d_hi <= d_lo, hi, lo)


def mirrored_pairs(
    pairs: np.ndarray, P: np.ndarray, Q: np.ndarray, rotation_rad: float = 0.0, upright: bool = False
) -> np.ndarray:
    """Matched pairs made mirror-symmetric where both closed outlines are their own mirror image.

    The correspondence (piecewise linear in arc length through the pairs,
    as the vertex alignment makes it) is averaged with its mirror image
    ``u -> c_Q - f(c_P - u)``, evaluated at the source vertices nearest the
    pairs and their mirror images, and each snapped to the nearest target
    vertex.  The source's axis is vertical, the target's turned by
    ``rotation_rad`` (the global prior's rotation), or vertical too where
    the reading is ``upright`` (turned by a few degrees at most, which the
    axis of a target drawn upright does not share).

    Parameters
    ----------
    pairs : (K, 2) ndarray of int
        Vertex pairs in cyclic order along both outlines.
    P, Q : (N, 2), (M, 2) ndarray
        Closed outlines.
    rotation_rad : float, optional
    upright : bool, optional
        Whether the prior took the upright reading.

    Returns
    -------
    (K', 2) ndarray of int
        The symmetric pairs in cyclic order, or ``pairs`` unchanged where
        there are fewer than two, an outline is not symmetric, the
        correspondence and its mirror image read the shapes differently, or
        the snapped pairs lose their order.
    """
    pairs = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
    if pairs.shape[0] < 2:
        return pairs
    axes = mirror_axes(P, Q, rotation_rad, upright)
    if axes is None:
        return pairs
    c_p, c_q = axes
    u_p, u_q = vertex_params(P, True), vertex_params(Q, True)
    order = np.argsort(u_p[pairs[:, 0]], kind="stable")
    u, v = u_p[pairs[order, 0]], u_q[pairs[order, 1]]
    lift = v + np.concatenate([[0.0], np.cumsum(np.diff(v) < 0.0)])
    if lift[-1] - lift[0] >= 1.0:
        return pairs  # not in cyclic order along the target

    def f(x: np.ndarray) -> np.ndarray:
        """The correspondence through the pairs, as an increasing lift (period 1)."""
        k = np.floor(x - u[0])
        return np.interp(x - k, np.r_[u, u[0] + 1.0], np.r_[lift, lift[0] + 1.0]) + k

    rows = np.unique(np.concatenate([pairs[:, 0], _nearest_vertex(u_p, (c_p - u) % 1.0)]))
    x = u_p[rows]
    a = f(x)
    b = c_q - f((c_p - x) % 1.0)
    b = b + np.rint(a - b)
    if np.abs(a - b).max() > _DISAGREE:
        return pairs
    cols = _nearest_vertex(u_q, (0.5 * (a + b)) % 1.0)
    # Knots close to the axis can snap onto one target vertex: one pair each.
    keep = np.r_[True, cols[1:] != cols[:-1]] & ((cols != cols[0]) | (np.arange(cols.size) == 0))
    rows, cols = rows[keep], cols[keep]
    out = np.column_stack([rows, cols])
    # Snapping must keep the pairs strictly in order along the target (once round it).
    w = u_q[cols]
    steps = (np.roll(w, -1) - w) % 1.0
    if (steps <= 0.0).any() or abs(steps.sum() - 1.0) > 1e-9:
        return pairs
    return out
