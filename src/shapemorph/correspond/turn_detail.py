"""Whether a turned reading of two outlines agrees in detail: the orientation rule's evidence.

The whole-outline residual is dominated by proportions, so two different
outlines drawn upright often fit better turned; a posed copy also agrees in
detail once turned, and far worse upright.  The detail is the elastic
distance ``D`` between the two outlines' turning functions at a reading (mean
``1 - cos`` of the tangent angle difference along the best monotone
alignment), at the turned reading (``D_f``) and at the upright one (``D_u``);
the evidence ``rho (DETAIL_SCALE / D_f)^2 (D_u / D_f)^2`` weighs them with the
residual ratio ``rho`` (:mod:`shapemorph.correspond.prior`; measured in
``benchmarks/ROTATION.md``).
"""

from __future__ import annotations

import numpy as np

__all__ = ["DETAIL_SCALE", "EVIDENCE_MIN", "alignment_costs", "detail_evidence", "elastic_distance"]

# Elastic turning distance that sets the evidence's unit: each doubling of D_f asks for
# a 4x better fit, or a 2x worse agreement upright.
DETAIL_SCALE = 0.019
# Evidence above which a turned reading is kept (between the upright and the posed
# families of benchmarks/rotation_margin.py).
EVIDENCE_MIN = 8.0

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
    padded = np.full((rows, width + 2), np.inf)  # inf on both sides: no step leaves the band
    acc = padded[:, 1:-1]
    acc[:, band] = cost[:, 0, band]
    best = np.empty((rows, width))
    for i in range(1, m):
        # From source sample i - 1 the target stays (its band index was one higher),
        # advances by 1 or by 2.
        np.minimum(padded[:, :-2], padded[:, 2:], out=best)
        np.minimum(best, acc, out=best)
        np.add(cost[:, i], best, out=acc)
    return acc[:, band] / m


def _evidence_chunk(tp, tq, args, sc, exact) -> np.ndarray:
    """The evidence of one chunk of rows; each reading's costs are built once.

    Unless ``exact``, the elastic distances are bounded first (below by the
    mean of each source sample's least cost, above by the unwarped
    alignment, the band's middle column) and computed, the free one first
    (it weighs to the fourth power), only where the decision is still open.
    """
    costs = {k: alignment_costs(tp, tq, *args[k]) for k in ("free", "held")}
    band = costs["free"].shape[2] // 2
    if exact:
        d_f, d_u = (elastic_distance(costs[k]) for k in ("free", "held"))
        return sc * d_u**2 / d_f**4
    (lo_f, up_f), (lo_u, up_u) = ((c.min(axis=2).mean(axis=1), c[:, :, band].mean(axis=1)) for c in costs.values())
    for name in ("free", "held", None):
        most, least = sc * up_u**2 / lo_f**4, sc * lo_u**2 / up_f**4
        open_ = np.flatnonzero(~((most <= EVIDENCE_MIN) | (least > EVIDENCE_MIN)))
        if name is None or open_.size == 0:
            return np.where(most <= EVIDENCE_MIN, most, least)
        d = elastic_distance(costs[name][open_])
        lo, up = (lo_f, up_f) if name == "free" else (lo_u, up_u)
        lo[open_], up[open_] = d, d


def detail_evidence(
    z_spectra, w_spectra, residuals, upright_res, rotations, held_rotations, k_f, k_u, exact=False
) -> np.ndarray:
    """``rho (DETAIL_SCALE / D_f)^2 (D_u / D_f)^2`` of free readings ``k_f`` against held ones ``k_u``, per pair (row).

    ``D_f`` is the elastic distance at the free reading (turned by its
    rotation), ``D_u`` at the held one (turned by ``held_rotations``, the
    held fit's rotation clipped to the cone): a posed copy agrees in detail
    far better turned than upright, two different outlines about equally
    poorly at both.  inf where the readings are closer than
    ``_SAME_READING_REL`` of the perimeter (they are one: holding the
    rotation would only shift the offset of a slightly turned copy), and
    where ``D_f`` is 0 (an exact copy once turned).  Unless ``exact``, the distances are
    not computed where their bounds settle the decision against
    ``EVIDENCE_MIN``, and the evidence at those bounds is returned.
    """
    rows = np.arange(k_f.size)
    n = residuals.shape[1]
    with np.errstate(divide="ignore", invalid="ignore"):
        scaled = upright_res[rows, k_u] / residuals[rows, k_f] * DETAIL_SCALE**2  # rho * DETAIL_SCALE**2
    apart = np.abs(k_u - k_f)
    out = np.full(rows.size, np.inf)
    todo = np.flatnonzero(np.minimum(apart, n - apart) >= _SAME_READING_REL * n)
    if todo.size == 0:
        return out
    m = _DETAIL_SAMPLES
    tp, tq = _turning(z_spectra[todo]), _turning(w_spectra[todo])
    args = {"free": (np.round(k_f[todo] * (m / n)).astype(np.intp) % m, rotations[todo, k_f[todo]]),
            "held": (np.round(k_u[todo] * (m / n)).astype(np.intp) % m, held_rotations[todo])}
    sc = scaled[todo]
    with np.errstate(divide="ignore", invalid="ignore"):
        for c in range(0, todo.size, _DETAIL_CHUNK):
            r = slice(c, min(c + _DETAIL_CHUNK, todo.size))
            out[todo[r]] = _evidence_chunk(tp[r], tq[r], {k: (a[0][r], a[1][r]) for k, a in args.items()}, sc[r], exact)
    return out
