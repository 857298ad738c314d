"""Whether a turned reading of two outlines agrees in detail: the orientation rule's evidence.

The whole-outline residual is dominated by proportions, so two different
outlines drawn upright often fit better turned; a posed copy also agrees in
detail once turned.  The detail is the elastic distance ``D`` between the two
outlines' turning functions at the turned reading (mean ``1 - cos`` of the
tangent angle difference along the best monotone alignment), and the
evidence ``rho * (DETAIL_SCALE / D)**2`` weighs it against the residual ratio
``rho`` (:mod:`shapemorph.correspond.prior`; measured in ``benchmarks/ROTATION.md``).
"""

from __future__ import annotations

import numpy as np

__all__ = ["DETAIL_SCALE", "alignment_costs", "detail_evidence", "elastic_distance"]

# Elastic turning distance at which a turned reading is credible if it fits as well as
# the upright one; each doubling of the distance asks for a 4x better fit.
DETAIL_SCALE = 0.019

_DETAIL_SAMPLES = 256  # samples of the turning functions
_DETAIL_SMOOTH_REL = 0.005  # Gaussian smoothing of the outlines, fraction of the perimeter
_DETAIL_BAND_REL = 0.08  # how far the elastic alignment may stray, fraction of the perimeter
_DETAIL_CHUNK = 128  # pairs whose elastic distance is computed at once
_SAME_READING_REL = 0.02  # offsets closer than this fraction of the perimeter are one reading


def _turning(spectra: np.ndarray) -> np.ndarray:
    """Tangent angles ``(m, _DETAIL_SAMPLES)`` of smoothed outlines given by their sample spectra ``(m, n)``.

    The outline is resampled from its spectrum (the frequencies below half
    the new rate, Gaussian-smoothed), so sample ``j`` lies at parameter
    ``j / _DETAIL_SAMPLES`` whatever ``n``.
    """
    n, m = spectra.shape[1], _DETAIL_SAMPLES
    f = np.fft.fftfreq(m, 1.0 / m)
    keep = np.abs(f) < min(m, n) / 2
    f = f[keep].astype(np.intp)
    out = np.zeros((spectra.shape[0], m), dtype=np.complex128)
    out[:, keep] = spectra[:, f] * np.exp(-0.5 * (2.0 * np.pi * _DETAIL_SMOOTH_REL * f) ** 2)
    z = np.fft.ifft(out, axis=1)
    return np.angle(np.roll(z, -1, axis=1) - z)


def alignment_costs(tp: np.ndarray, tq: np.ndarray, shift: np.ndarray, rotation: np.ndarray) -> np.ndarray:
    """``cost[r, i, d] = 1 - cos`` of the tangent angle difference of source sample ``i`` and target sample ``i + shift + d``.

    The target is turned back by ``rotation``; ``d`` runs over the band
    ``-b .. b``, ``b`` being ``_DETAIL_BAND_REL`` of the samples.
    """
    m = tp.shape[1]
    band = max(1, int(round(_DETAIL_BAND_REL * m)))
    j = (shift[:, None] + np.arange(-band, m + band)[None, :]) % m
    near = np.take_along_axis(tq, j, axis=1) - rotation[:, None]
    windows = np.lib.stride_tricks.sliding_window_view(near, 2 * band + 1, axis=1)
    return 1.0 - np.cos(windows - tp[:, :, None])


def elastic_distance(cost: np.ndarray) -> np.ndarray:
    """Mean cost along the best elastic alignment, per row of :func:`alignment_costs`.

    Source sample ``i`` starts and ends paired with target sample
    ``i + shift`` (the reading); each source step advances the target by 0,
    1 or 2 samples, within the band (dynamic time warping).  Points that a
    smooth warp moved along the outline are forgiven; corners and bends
    that do not agree are not.
    """
    rows, m, width = cost.shape
    band = width // 2
    inf = np.full((rows, 1), np.inf)
    acc = np.full((rows, width), np.inf)
    acc[:, band] = cost[:, 0, band]
    for i in range(1, m):
        # From source sample i - 1 the target stays (its band index was one higher),
        # advances by 1 or by 2.
        stay = np.concatenate([acc[:, 1:], inf], axis=1)
        two = np.concatenate([inf, acc[:, :-1]], axis=1)
        acc = cost[:, i] + np.minimum(np.minimum(stay, acc), two)
    return acc[:, band] / m


def detail_evidence(z_spectra, w_spectra, residuals, upright_res, rotations, k_f, k_u, exact) -> np.ndarray:
    """``rho * (DETAIL_SCALE / D)**2`` of free readings ``k_f`` against held ones ``k_u``, per pair (row).

    inf where the readings are closer than ``_SAME_READING_REL`` of the
    perimeter: they are one (holding the rotation would only shift the
    offset of a slightly turned copy).  Unless ``exact``, ``D`` is not
    computed where a bound on it settles the decision, and the bound's
    evidence is returned: the straight path's mean cost is at least ``D``,
    the mean of each source sample's least cost at most.
    """
    rows = np.arange(k_f.size)
    n = residuals.shape[1]
    with np.errstate(divide="ignore", invalid="ignore"):
        scaled = upright_res[rows, k_u] / residuals[rows, k_f] * DETAIL_SCALE**2  # rho * DETAIL_SCALE**2
    apart = np.abs(k_u - k_f)
    out = np.full(rows.size, np.inf)
    todo = np.flatnonzero(np.minimum(apart, n - apart) >= _SAME_READING_REL * n)
    m = _DETAIL_SAMPLES
    shift = np.round(k_f * (m / n)).astype(np.intp) % m
    tp, tq = _turning(z_spectra[todo]), _turning(w_spectra[todo])
    turn = rotations[todo, k_f[todo]]
    detail = np.full(todo.size, np.nan)
    if not exact:
        straight = np.take_along_axis(tq, (shift[todo, None] + np.arange(m)) % m, axis=1) - turn[:, None]
        upper = np.mean(1.0 - np.cos(straight - tp), axis=1)
        with np.errstate(invalid="ignore"):
            detail[scaled[todo] > upper**2] = upper[scaled[todo] > upper**2]
    for s in range(0, todo.size, _DETAIL_CHUNK):
        r = np.arange(s, min(s + _DETAIL_CHUNK, todo.size))
        r = r[np.isnan(detail[r])]
        if r.size == 0:
            continue
        cost = alignment_costs(tp[r], tq[r], shift[todo[r]], turn[r])
        if not exact:
            lower = cost.min(axis=2).mean(axis=1)
            settled = ~(scaled[todo[r]] > lower**2)
            detail[r[settled]] = lower[settled]
            r, cost = r[~settled], cost[~settled]
        if r.size:
            detail[r] = elastic_distance(cost)
    with np.errstate(divide="ignore", invalid="ignore"):
        out[todo] = scaled[todo] / detail**2
    return out
