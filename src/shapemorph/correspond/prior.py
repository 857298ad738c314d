"""Global similarity alignment of two closed contours, used as a prior for matching.

Both contours are resampled uniformly in arc length; the closed-form
similarity fit (the same least-squares fit as the feature metric, Eqs. 1-5,
here on whole contours) is evaluated at every cyclic start offset at once by
FFT cross-correlation, in O(n log n).  An offset with its fit is a
*reading*; near-ties (a star, an ``o``) resolve to the least rotation.
Which reading is taken follows ``rotation``:

- ``"free"``: the best fit at any rotation (rotation-invariant).
- ``"none"``: the best fit with its rotation held within
  ``UPRIGHT_CONE_DEG``: the free fit at an offset, turning by ``theta``,
  projected onto the cone's nearer edge, with relative residual
  ``1 - (1 - r) cos^2(|theta| - cone)``.
- ``"auto"`` (default): that upright reading, unless the free one turns
  beyond the cone and is credible,
  ``rho (DETAIL_SCALE / D_f)^2 (D_u / D_f)^2 > EVIDENCE_MIN``: ``rho`` is
  the upright reading's residual over the free one's, ``D_f`` and ``D_u``
  the elastic distances between the two outlines' turning functions at the
  free and at the upright reading (mean ``1 - cos`` of the tangent angle
  difference along the best monotone alignment).  Readings less than 2% of
  the perimeter apart are one, and keep the free fit.

Why the detail: the whole-outline residual is dominated by proportions, so
two different outlines drawn upright often fit better turned (a tall state
onto a wide one, by 10x), by factors that posed copies of a roundish outline
also show (2x): a ratio of residuals alone cannot tell them apart.  A posed
copy also agrees in detail once turned; its warp slides points along the
outline, which the elastic distance forgives, but keeps corners and bends.
Two drawings of one roundish thing (two shields) can agree in detail turned
too, but they agree as well upright, hence ``D_u``.
``benchmarks/ROTATION.md`` has the measurements.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from shapemorph.errors import InvalidShapeError
from shapemorph.correspond.tangent_warp import warp_at
from shapemorph.correspond.turn_detail import DETAIL_SCALE, EVIDENCE_MIN, detail_evidence
from shapemorph.geometry.arclength import resample_uniform

__all__ = [
    "DETAIL_SCALE",
    "EVIDENCE_MIN",
    "ROTATION_MODES",
    "UPRIGHT_CONE_DEG",
    "GlobalAlignment",
    "check_rotation",
    "choose_offsets",
    "global_alignment",
    "open_alignment",
    "cone_projection",
    "held_rotation",
    "held_similarity",
    "turn_evidence",
]

ROTATION_MODES = ("auto", "none", "free")
UPRIGHT_CONE_DEG = 5.0
_TIE_TOLERANCE = 0.002
_TIE_RELATIVE = 0.15
_CONE_RAD = np.deg2rad(UPRIGHT_CONE_DEG)


def check_rotation(rotation: str) -> str:
    """``rotation`` if it is one of :data:`ROTATION_MODES`, else an :class:`InvalidShapeError`."""
    if rotation not in ROTATION_MODES:
        raise InvalidShapeError(f"rotation must be one of {', '.join(map(repr, ROTATION_MODES))}, got {rotation!r}")
    return rotation


@dataclass(frozen=True)
class GlobalAlignment:
    """The chosen reading: a similarity between whole contours at one cyclic offset.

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
        Relative residual ``E_min / S_ww`` of that fit, in [0, 1] (0 is a
        perfect fit).
    residuals : (n,) ndarray
        Relative residual of the free fit at each of the ``n`` evaluated
        offsets ``k / n``.
    rotations_rad : (n,) ndarray
        Rotation of the free fit at each offset.
    upright : bool
        Whether the rotation lies within ``UPRIGHT_CONE_DEG`` (an upright
        reading; with ``rotation="none"`` always).
    warp : tuple of two (n + 1,) ndarray, optional
        Knots of a monotone map of source onto target parameters that
        replaces the uniform ``u + offset`` in :meth:`target_param`
        (:func:`~shapemorph.correspond.tangent_warp.tangent_warp`), or None.
    turn_evidence : float
        Under ``rotation="auto"``, when the best free fit turns beyond the
        cone: ``rho (DETAIL_SCALE / D_f)^2 (D_u / D_f)^2``, and the turned
        reading was kept if this exceeds ``EVIDENCE_MIN`` (inf if it and the
        upright one are one, or it is an exact copy turned; a bound where
        one settles it: :func:`turn_evidence` computes it in full).  nan
        otherwise.
    """

    offset: float
    rotation_rad: float
    scale: float
    residual: float
    residuals: np.ndarray
    rotations_rad: np.ndarray
    upright: bool = False
    turn_evidence: float = float("nan")
    warp: tuple[np.ndarray, np.ndarray] | None = None

    def target_param(self, u: np.ndarray) -> np.ndarray:
        """Predicted target parameter of source parameters ``u``: ``u + offset``, or by the warp."""
        u = np.asarray(u, dtype=np.float64)
        if self.warp is None:
            return np.mod(u + self.offset, 1.0)
        return np.mod(warp_at(self.warp, u), 1.0)

    def reading_near(self, offset: float, within: float = 0.05) -> float | None:
        """The reading (a local minimum of the free fit, or the chosen one) nearest to ``offset``, cyclically.

        None if none lies within ``within`` (a fraction of the perimeter):
        pins that ask for a reading the fit does not offer (a star pinned by
        one tip onto a heart) are then followed on their own.  The chosen
        reading wins over the sampled minimum it was refined from.
        """
        r = self.residuals
        n = r.size
        minima = np.flatnonzero((r <= np.roll(r, 1)) & (r <= np.roll(r, -1))) / n
        candidates = np.append(minima, self.offset)
        gap = np.abs(np.mod(candidates - offset + 0.5, 1.0) - 0.5)
        best = int(np.argmin(gap - 1e-9 * (np.arange(candidates.size) == candidates.size - 1)))
        if gap[best] > within:
            return None
        if best < minima.size and abs(np.mod(minima[best] - self.offset + 0.5, 1.0) - 0.5) <= 1.0 / n:
            return float(self.offset)
        return float(candidates[best])


def _power_of_two(z: np.ndarray) -> float:
    largest = float(np.abs(z).max())
    return float(np.ldexp(1.0, int(np.frexp(largest)[1]))) if largest > 0.0 and np.isfinite(largest) else 1.0


def _beyond_cone(rotations: np.ndarray) -> np.ndarray:
    """How far each rotation lies outside the upright cone (0 inside), at most pi / 2."""
    return np.clip(np.abs(rotations) - _CONE_RAD, 0.0, 0.5 * np.pi)


def _upright_residuals(residuals: np.ndarray, rotations: np.ndarray) -> np.ndarray:
    """Relative residuals of the fits with the rotation held within the cone."""
    return 1.0 - (1.0 - residuals) * np.cos(_beyond_cone(rotations)) ** 2


def _tie_break(score: np.ndarray, rotations: np.ndarray) -> np.ndarray:
    """Per row, the offset of least absolute rotation among the near-best local minima of ``score``.

    Offsets within ``_TIE_TOLERANCE + _TIE_RELATIVE * best`` of a row's best
    score count as equally good: the readings of a symmetric shape differ
    by ~1e-4 relative, a posed asymmetric shape's wrong readings by far more.
    Several separate minima may lie within the tolerance; local minima only.
    """
    best = score.min(axis=1, keepdims=True)
    near = score <= best + _TIE_TOLERANCE + _TIE_RELATIVE * best
    local = near & (score <= np.roll(score, 1, axis=1)) & (score <= np.roll(score, -1, axis=1))
    local = np.where(local.any(axis=1, keepdims=True), local, near)
    return np.argmin(np.where(local, np.abs(rotations) + 1e-9 * score, np.inf), axis=1)


def choose_offsets(
    z_spectra: np.ndarray,
    w_spectra: np.ndarray,
    s_zz: np.ndarray,
    s_ww: np.ndarray,
    rotation: str = "auto",
    *,
    exact: bool = False,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The reading of each of many contour pairs, by the rule of ``rotation``.

    Parameters
    ----------
    z_spectra, w_spectra : (m, n) complex ndarray
        FFTs of the centred, uniformly sampled source and target of each pair.
    s_zz, s_ww : (m,) ndarray
        Their squared norms.
    rotation : {"auto", "none", "free"}
    exact : bool, optional
        Compute the evidence in full also where bounds settle the decision
        (for measurements; the readings are the same).

    Returns
    -------
    c : (m, n) complex ndarray
        ``c[p, k] = sum_j conj(z_j) w_{j+k}``: the cross-correlations.
    k : (m,) ndarray of int
        The chosen offset of each pair.
    held : (m,) bool ndarray
        Whether its fit is the one with the rotation held within the cone.
    residual : (m,) ndarray
        The relative residual of the chosen fit.
    evidence : (m,) ndarray
        Under ``"auto"``, for the pairs whose free reading turns beyond the
        cone: ``rho (DETAIL_SCALE / D_f)^2 (D_u / D_f)^2``, the turned reading
        is kept if it exceeds ``EVIDENCE_MIN`` (inf if it and the held one
        are one reading, or it is an exact copy turned; a bound where one
        settles it, unless ``exact``); nan for the others.
    """
    # c[k] = sum_j conj(z_j) w_{j+k}: the target sample j + k pairs with source sample j.
    c = np.fft.ifft(np.conj(z_spectra) * w_spectra, axis=1)
    residuals = np.clip(1.0 - np.abs(c) ** 2 / (s_zz * s_ww)[:, None], 0.0, 1.0)
    rows = np.arange(c.shape[0])
    # Rotations only where they can matter: an offset whose free residual lies beyond the
    # tie window of the best one is neither near-best nor blocks a local minimum.  Held
    # residuals are never below free ones, and the best is at most the held residual at
    # the free reading: the same holds for them with that window.
    best = residuals.min(axis=1, keepdims=True)
    live = _window(residuals, best + _TIE_TOLERANCE + _TIE_RELATIVE * best)
    rotations = np.zeros(c.shape)
    rotations[live] = np.angle(c[live])
    k = _tie_break(np.where(live, residuals, np.inf), rotations)
    held = np.zeros(rows.size, bool)
    evidence = np.full(rows.size, np.nan)
    if rotation == "free":
        return c, k, held, residuals[rows, k], evidence
    # A free reading within the cone is an upright reading; one beyond it is held there,
    # under "auto" unless it is credible.
    turned = np.flatnonzero(np.abs(rotations[rows, k]) > _CONE_RAD)
    if turned.size == 0:
        return c, k, held, residuals[rows, k], evidence
    # The held fits of the turned pairs, with rotations where they can matter.
    res_t, rot_t, live_t = residuals[turned], rotations[turned], live[turned]
    bound = _upright_residuals(res_t[np.arange(turned.size), k[turned]], rot_t[np.arange(turned.size), k[turned]])
    wider = _window(res_t, (bound + _TIE_TOLERANCE + _TIE_RELATIVE * bound)[:, None])
    new = wider & ~live_t
    rot_t[new] = np.angle(c[turned][new])
    upright_res = np.full(res_t.shape, np.inf)
    upright_res[wider] = _upright_residuals(res_t[wider], rot_t[wider])
    k_up = _tie_break(upright_res, rot_t)
    if rotation == "auto":
        at = np.arange(turned.size)
        held_turn = np.clip(rot_t[at, k_up], -_CONE_RAD, _CONE_RAD)
        evidence[turned] = detail_evidence(
            z_spectra[turned], w_spectra[turned], res_t, upright_res, rot_t, held_turn, k[turned], k_up, exact
        )
        credible = evidence[turned] > EVIDENCE_MIN
        turned, k_up, upright_res = turned[~credible], k_up[~credible], upright_res[~credible]
    held[turned] = True
    k[turned] = k_up
    residual = residuals[rows, k]
    residual[turned] = upright_res[np.arange(turned.size), k_up]
    return c, k, held, residual, evidence


def _window(values: np.ndarray, bound: np.ndarray) -> np.ndarray:
    """``values <= bound``, with a margin far above rounding (the bound is itself computed)."""
    return values <= bound * (1.0 + 1e-12) + 1e-15


def cone_projection(a: np.ndarray | complex) -> np.ndarray:
    """The similarity coefficient ``a`` (``w = a z``) refitted with its rotation held within the cone.

    For a least-squares fit ``a = c / s_zz`` the best coefficient whose
    argument is limited to the cone is the projection of ``a`` onto the
    cone's nearer edge (zero if more than a quarter turn away).
    """
    a = np.asarray(a, dtype=np.complex128)
    edge = np.clip(np.angle(a), -_CONE_RAD, _CONE_RAD)
    return np.abs(a) * np.cos(_beyond_cone(np.angle(a))) * np.exp(1j * edge)


def held_rotation(theta: float) -> complex:
    """``exp(i theta')``, ``theta'`` the rotation ``theta`` clipped to the upright cone."""
    return complex(np.exp(1j * np.clip(np.angle(np.exp(1j * theta)), -_CONE_RAD, _CONE_RAD)))


def held_similarity(z: np.ndarray, w: np.ndarray, weights: np.ndarray) -> tuple[complex, complex] | None:
    """``(a, b)``, ``w ~ a z + b``, with the rotation held within the cone; None if the points ``z`` coincide.

    The rotation is the least-squares fit's, clipped to the cone; the scale
    is the ratio of the weighted RMS radii of ``w`` and ``z`` about their
    means, and ``b`` maps the weighted mean of ``z`` onto that of ``w``.
    Why not the least-squares scale at the held rotation: it shrinks with
    the turn the fit is denied and is 0 beyond a quarter turn, as when the
    user pairs two contours that swap places (each upright, the arrangement
    turned): the held similarity would then collapse the shape.
    """
    wt = np.asarray(weights, dtype=np.float64)
    zm, wm = np.average(z, weights=wt), np.average(w, weights=wt)
    dz, dw = z - zm, w - wm
    s_zz, s_ww = float(np.sum(wt * np.abs(dz) ** 2)), float(np.sum(wt * np.abs(dw) ** 2))
    if not s_zz > 0.0:
        return None
    c = complex(np.sum(wt * np.conj(dz) * dw))
    a = np.sqrt(s_ww / s_zz) * (held_rotation(float(np.angle(c))) if c != 0.0 else 1.0)
    return a, complex(wm - a * zm)


def global_alignment(
    source: np.ndarray,
    target: np.ndarray,
    *,
    n_samples: int = 512,
    rotation: str = "auto",
) -> GlobalAlignment:
    """Fit a similarity between two closed contours at every cyclic offset and choose a reading.

    Parameters
    ----------
    source, target : (N, 2) ndarray
        Closed contours, both counter-clockwise.
    n_samples : int, optional
        Uniform samples per contour; offsets are resolved to ``1 / n_samples``
        and refined to sub-sample precision by a parabola through the
        neighbouring residuals.
    rotation : {"auto", "none", "free"}, optional
        Which reading is taken (see the module notes): ``"free"`` the best
        fit at any rotation, ``"none"`` the best fit turning by at most
        ``UPRIGHT_CONE_DEG``, ``"auto"`` the upright reading unless a turned
        one is credible.  Near-ties resolve to the least rotation.

    Returns
    -------
    GlobalAlignment
    """
    check_rotation(rotation)
    n = int(n_samples)
    spectra, s_zz, s_ww, size_ratio = _sampled(source, target, n)
    c, k, held, residual, evidence = choose_offsets(*spectra, np.array([s_zz]), np.array([s_ww]), rotation)
    c, k, held = c[0], int(k[0]), bool(held[0])
    residuals = np.clip(1.0 - np.abs(c) ** 2 / (s_zz * s_ww), 0.0, 1.0)
    rotations = np.angle(c)
    score = _upright_residuals(residuals, rotations) if held else residuals
    # Sub-sample refinement of the offset.
    r_m, r_0, r_p = score[(k - 1) % n], score[k], score[(k + 1) % n]
    denom = r_m - 2.0 * r_0 + r_p
    frac = 0.5 * (r_m - r_p) / denom if denom > 1e-15 else 0.0
    frac = float(np.clip(frac, -0.5, 0.5))
    a = c[k] / s_zz
    if held:
        a = complex(cone_projection(a))
    a *= size_ratio
    residuals.setflags(write=False)
    rotations.setflags(write=False)
    return GlobalAlignment(
        offset=float(np.mod((k + frac) / n, 1.0)),
        rotation_rad=float(np.angle(a)),
        scale=float(np.abs(a)),
        residual=float(residual[0]),
        residuals=residuals,
        rotations_rad=rotations,
        # Held in the cone, the reading is upright even where rounding puts it a hair outside.
        upright=bool(held or abs(np.angle(a)) <= _CONE_RAD),
        turn_evidence=float(evidence[0]),
    )


def _sampled(
    source: np.ndarray, target: np.ndarray, n: int
) -> tuple[tuple[np.ndarray, np.ndarray], float, float, float]:
    """Spectra ``(1, n)`` of the centred uniform samples of two closed contours, their squared norms,
    and the ratio of target to source size by which they were divided.

    Each is brought near unit size by a power of two (exact: the residuals do
    not change by a bit), so that the squares of a contour near 1e-200 in
    size do not underflow.
    """
    z = resample_uniform(source, True, n) @ np.array([1.0, 1.0j])
    w = resample_uniform(target, True, n) @ np.array([1.0, 1.0j])
    z = z - z.mean()
    w = w - w.mean()
    z_size, w_size = _power_of_two(z), _power_of_two(w)
    z, w = z / z_size, w / w_size
    spectra = (np.fft.fft(z)[None], np.fft.fft(w)[None])
    return spectra, float(np.vdot(z, z).real), float(np.vdot(w, w).real), w_size / z_size


def turn_evidence(source: np.ndarray, target: np.ndarray, *, n_samples: int = 512) -> float:
    """The evidence ``rho (DETAIL_SCALE / D_f)^2 (D_u / D_f)^2`` that ``rotation="auto"`` weighs for a pair.

    nan if the best free fit turns within the cone (nothing to weigh), inf
    if its reading and the upright one are one or it is an exact copy
    turned; otherwise computed in full
    even where :func:`global_alignment` settles the decision by bounds.  For
    measuring the rule's margin (the threshold is ``EVIDENCE_MIN``).
    """
    spectra, s_zz, s_ww, _ = _sampled(source, target, int(n_samples))
    return float(choose_offsets(*spectra, np.array([s_zz]), np.array([s_ww]), "auto", exact=True)[4][0])


def open_alignment(
    source: np.ndarray, target: np.ndarray, *, n_samples: int = 512, rotation: str = "auto"
) -> GlobalAlignment:
    """Similarity fit between two open curves with their endpoints in correspondence.

    The ends fix the reading; with ``rotation="none"`` the fit's rotation
    (from which the orientation term is measured) is held within the cone,
    at the same scale.
    """
    check_rotation(rotation)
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
    if rotation == "none":
        a = abs(a) * held_rotation(float(np.angle(a)))
    upright = bool(abs(np.angle(a)) <= _CONE_RAD)
    return GlobalAlignment(0.0, float(np.angle(a)), float(abs(a)), res, residuals, rotations, upright)
