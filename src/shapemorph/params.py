"""Frozen parameter sets with the paper's defaults."""

from __future__ import annotations

from dataclasses import dataclass, field, fields, replace

from shapemorph.correspond.prior import check_rotation
from shapemorph.errors import InvalidShapeError

__all__ = ["DetectionParams", "MatchParams", "match_params"]


@dataclass(frozen=True)
class DetectionParams:
    """Feature-point detection (IPAN99, Chetverikov & Szabo 1999).

    Attributes
    ----------
    alpha_max_deg : float
        Largest opening angle of an admissible triangle, degrees (paper: 165).
    d_min_rel : float
        Shortest triangle arm as a fraction of the perimeter (paper: 0.015);
        on a noisy outline, of at most 1.25 times its length in chords of
        half that arm, which noise does not inflate
        (:mod:`shapemorph.features.window`).
    d_max_ratio : float
        Longest arm as a multiple of the shortest (ALGORITHM A1: 2).
    smooth : None, "auto" or float
        Detect on a Gaussian-smoothed copy: ``None`` (no smoothing), ``"auto"``
        (sigma = mean edge length, as the paper) or a sigma in shape units.
    smooth_iterations : int
        Passes of the smoothing filter.
    max_detection_vertices : int or None
        Denser contours are detected on a subset of their vertices (evenly
        spaced in arc length plus the sharpest turns), which keeps detection
        near-linear in the vertex count; None always uses every vertex.
    """

    alpha_max_deg: float = 165.0
    d_min_rel: float = 0.015
    d_max_ratio: float = 2.0
    smooth: None | str | float = None
    smooth_iterations: int = 1
    max_detection_vertices: int | None = 1536

    def __post_init__(self) -> None:
        if not 0.0 < self.alpha_max_deg < 180.0:
            raise InvalidShapeError(f"alpha_max_deg must be in (0, 180), got {self.alpha_max_deg}")
        if not 0.0 < self.d_min_rel < 0.5:
            raise InvalidShapeError(f"d_min_rel must be in (0, 0.5), got {self.d_min_rel}")
        if not self.d_max_ratio >= 1.0:
            raise InvalidShapeError(f"d_max_ratio must be >= 1, got {self.d_max_ratio}")
        if isinstance(self.smooth, str):
            if self.smooth != "auto":
                raise InvalidShapeError(f"smooth must be None, 'auto' or a number, got {self.smooth!r}")
        elif self.smooth is not None and not float(self.smooth) >= 0.0:
            raise InvalidShapeError(f"smooth sigma must be >= 0, got {self.smooth}")
        if self.max_detection_vertices is not None and int(self.max_detection_vertices) < 16:
            raise InvalidShapeError("max_detection_vertices must be at least 16 (or None)")
        if int(self.smooth_iterations) < 1:
            raise InvalidShapeError("smooth_iterations must be >= 1")


@dataclass(frozen=True)
class MatchParams:
    """Correspondence settings.

    Attributes
    ----------
    weights : (float, float, float)
        ``(w_v, w_r, w_s)`` of Eq. 6 (paper default ``(1, 0, 0)``).
    matcher : {"default", "paper"}
        ``"paper"`` is the published method transcribed exactly; ``"default"``
        keeps its metric and DP and adds a global prior (see
        :mod:`shapemorph.correspond.match`).
    detection : DetectionParams
    prior_sigma : float
        Default matcher: how far (as a fraction of the perimeter) a pair may
        stray from the global alignment's prediction before the prior
        penalty ``prior_weight * (deviation / prior_sigma)**2`` reaches
        ``prior_weight``; wider where the whole-outline reading fits poorly
        (``misfit_sigma``).
    misfit_sigma : float
        Default matcher: how the prior widens for two outlines its reading
        fits poorly: ``prior_sigma`` grows to ``misfit_sigma * sqrt(residual)``
        of the perimeter (at most
        :data:`~shapemorph.correspond.match.MAX_MISFIT_SIGMA`), so that the
        corners and fingers two different outlines share are paired; 0 keeps
        ``prior_sigma`` (see :func:`~shapemorph.correspond.match.prior_width`).
    prior_weight : float
        Default matcher: weight of the prior penalty (0 disables the prior).
    skip_cost : float
        Default matcher: price of leaving one feature point unmatched, in the
        units of the correspondence cost.
    rotation : {"auto", "none", "free"}
        Which reading of the pair the global prior takes (default matcher,
        closed contours; ``matcher="paper"`` has no prior and ignores it),
        and, in a morph, of the contour pairing and of the whole-shape
        similarity the interpolation turns by (held within the cone under
        ``"none"``, also with pins and open curves, whose pinned points and
        ends still fix where the ends lie).  ``"free"`` is rotation-invariant (the best fit
        at any rotation, the least rotation among the ties of a symmetric
        shape); ``"none"`` never turns the shape by more than
        :data:`~shapemorph.correspond.prior.UPRIGHT_CONE_DEG`; ``"auto"``
        keeps the shape upright unless the turned reading both fits better
        and agrees in detail once turned, as a rotated copy does (see
        :mod:`shapemorph.correspond.prior`).
    persistence_scale : float or None
        Default matcher: keep only feature points that are still IPAN
        candidates with the arm lengths multiplied by this factor (points on
        smooth arcs drop out); None (default) keeps every detection.  With
        skips in the DP, 2.0 gained nothing on the ground-truth pairs and
        doubled the detection time.
    mirror : bool
        Default matcher, closed contours: where both outlines are their own
        mirror image (the source's axis vertical, the target's turned with
        the global prior), make the matched pairs mirror-symmetric too, so
        that a symmetric shape does not lean to one side on its way (see
        :mod:`shapemorph.correspond.mirror`).  Not with pins, which say
        themselves which point goes where.  Default True.
    tangent_warp : bool
        Default matcher, closed contours, upright readings: predict each
        source point's partner along the monotone alignment of the two
        outlines' tangents instead of at the same share of the perimeter
        (:mod:`shapemorph.correspond.tangent_warp`), so that parts sitting at
        different places along two drawings (an arm low on one cactus and
        high on the other) are paired; averaged with its mirror image where
        both outlines are symmetric (``mirror``).  :func:`shapemorph.morph`
        keeps the uniform prediction for a figure in two poses, whose arc
        length is shared.  Not with pins, which predict along themselves.
        Default True (``benchmarks/MATCHING.md``).
    """

    weights: tuple[float, float, float] = (1.0, 0.0, 0.0)
    matcher: str = "default"
    detection: DetectionParams = field(default_factory=DetectionParams)
    prior_sigma: float = 0.05
    misfit_sigma: float = 0.3
    prior_weight: float = 1.0
    skip_cost: float = 0.25
    persistence_scale: float | None = None
    rotation: str = "auto"
    mirror: bool = True
    tangent_warp: bool = True

    def __post_init__(self) -> None:
        w = tuple(float(x) for x in self.weights)
        if len(w) != 3 or any(not (x >= 0.0) for x in w):
            raise InvalidShapeError(f"weights must be three non-negative numbers, got {self.weights}")
        if sum(w) == 0.0:
            raise InvalidShapeError("weights must not all be zero")
        object.__setattr__(self, "weights", w)
        for name in ("prior_sigma", "skip_cost"):
            if not getattr(self, name) > 0.0:
                raise InvalidShapeError(f"{name} must be positive, got {getattr(self, name)}")
        check_rotation(self.rotation)
        for name in ("mirror", "tangent_warp"):
            if not isinstance(getattr(self, name), bool):
                raise InvalidShapeError(f"{name} must be True or False, got {getattr(self, name)!r}")
        if not self.misfit_sigma >= 0.0:
            raise InvalidShapeError(f"misfit_sigma must be >= 0, got {self.misfit_sigma}")
        if not self.prior_weight >= 0.0:
            raise InvalidShapeError(f"prior_weight must be >= 0, got {self.prior_weight}")
        if self.persistence_scale is not None and not self.persistence_scale >= 1.0:
            raise InvalidShapeError(f"persistence_scale must be >= 1 or None, got {self.persistence_scale}")
        if self.matcher not in ("default", "paper"):
            raise InvalidShapeError(f"matcher must be 'default' or 'paper', got {self.matcher!r}")


def match_params(params: MatchParams | None = None, **options) -> MatchParams:
    """``params`` (default :class:`MatchParams`) with single fields replaced.

    Fields of :class:`DetectionParams` (``alpha_max_deg``, ``d_min_rel``,
    ``smooth``...) may be given directly; they replace those of ``params.detection``.

    Raises
    ------
    TypeError
        On a name that is neither a matching nor a detection field.
    """
    params = params or MatchParams()
    detection_names = {f.name for f in fields(DetectionParams)}
    match_names = {f.name for f in fields(MatchParams)}
    unknown = sorted(set(options) - detection_names - match_names)
    if unknown:
        known = ", ".join(sorted((detection_names | match_names) - {"detection"}))
        raise TypeError(f"unknown option {', '.join(map(repr, unknown))}; known matching options: {known}")
    det = {k: options.pop(k) for k in list(options) if k in detection_names}
    if det:
        options["detection"] = replace(options.get("detection", params.detection), **det)
    return replace(params, **options) if options else params
