"""The cost of pairing two contours of two shapes: position, size and shape.

``position_weight * |c_i - c_j| + size_weight * |log(s_i / s_j)| + shape_weight * r_ij``,
``c`` a contour's area centroid and ``s`` the square root of its area in its
shape's normalised frame (bounding box centred, diagonal 1), ``r_ij`` the
relative residual of the whole-contour similarity fit at the global
alignment's reading; open curves pay centroid distance and log length ratio.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from shapemorph.correspond.prior import check_rotation, choose_offsets
from shapemorph.errors import InvalidShapeError
from shapemorph.geometry.arclength import resample_uniform
from shapemorph.geometry.contour import area_centroid, orientation, signed_area
from shapemorph.shape import Shape

__all__ = [
    "N_SAMPLES",
    "ContourFeatures",
    "ContourMatchParams",
    "ccw",
    "centre",
    "contour_cost",
    "contour_features",
    "open_curve_cost",
    "pair_cost",
]

N_SAMPLES = 256  # arc-length samples per contour for the shape similarity


@dataclass(frozen=True)
class ContourMatchParams:
    """Weights of the contour correspondence cost.

    Attributes
    ----------
    position_weight : float
        Weight of the centroid distance (normalised frame: bounding-box
        diagonal 1).
    size_weight : float
        Weight of ``|log(s_i / s_j)|``, ``s`` the square root of the area.
    shape_weight : float
        Weight of the shape dissimilarity (global-alignment residual, in [0, 1]).
    unmatched_cost : float
        Cost of leaving one contour without a partner (it then vanishes or
        appears).  A pair costing more than twice this is never made.
    rotation : {"auto", "none", "free"} or None
        Which reading of each contour pair the global alignment takes (see
        :func:`~shapemorph.correspond.prior.global_alignment`), for the
        shape term and for the whole-shape similarity.  None (default): the
        setting :attr:`~shapemorph.params.MatchParams.rotation` of the
        morph, so that one ``rotation`` holds for every stage; ``"auto"``
        when the contours are matched on their own.
    """

    position_weight: float = 1.0
    size_weight: float = 0.5
    shape_weight: float = 1.0
    unmatched_cost: float = 1.0
    rotation: str | None = None

    @property
    def rotation_mode(self) -> str:
        """The rotation rule in force: :attr:`rotation`, ``"auto"`` where it is None."""
        return self.rotation or "auto"

    def __post_init__(self) -> None:
        for name in ("position_weight", "size_weight", "shape_weight"):
            if not getattr(self, name) >= 0.0:
                raise InvalidShapeError(f"{name} must be >= 0, got {getattr(self, name)}")
        if not self.unmatched_cost > 0.0:
            raise InvalidShapeError(f"unmatched_cost must be positive, got {self.unmatched_cost}")
        if self.rotation is not None:
            check_rotation(self.rotation)


# --------------------------------------------------------------------------- geometry
# Contour pairs whose shape similarity is evaluated at once: 2,048 x N_SAMPLES complex
# values (8 MiB) per array.
_PAIR_CHUNK = 2048


def ccw(points: np.ndarray) -> np.ndarray:
    """The closed contour wound counter-clockwise."""
    return points if orientation(points) >= 0 else points[::-1]


def _descriptors(shape: Shape) -> tuple[np.ndarray, np.ndarray]:
    """Normalised centroids ``(n, 2)`` and sizes ``(n,)`` of the contours of a shape."""
    lo, hi = shape.bounds
    diag = float(np.hypot(*(hi - lo)))
    centre = 0.5 * (lo + hi)
    # In the normalised frame first: areas of a shape near 1e-200 in size would underflow.
    unit = [(c - centre) / diag for c in shape.contours]
    cents = np.array([area_centroid(u) for u in unit]).reshape(-1, 2)
    sizes = np.sqrt(np.maximum([abs(signed_area(u)) for u in unit], 1e-300))
    return cents, sizes


@dataclass(frozen=True)
class ContourFeatures:
    """What the pair cost needs of every contour of one shape, computed once.

    ``spectra`` are the FFTs of the centred complex arc-length samples of each
    contour (counter-clockwise) and ``energy`` their squared norms, exactly as
    :func:`~shapemorph.correspond.prior.global_alignment` computes them; None
    when the shape term is not used.
    """

    centroids: np.ndarray
    sizes: np.ndarray
    spectra: np.ndarray | None
    energy: np.ndarray | None


def contour_features(shape: Shape, with_shape: bool) -> ContourFeatures:
    """What :func:`pair_cost` needs of every contour of ``shape`` (spectra only ``with_shape``)."""
    cents, sizes = _descriptors(shape)
    if not with_shape:
        return ContourFeatures(cents, sizes, None, None)
    spectra = np.empty((shape.n_contours, N_SAMPLES), dtype=np.complex128)
    energy = np.empty(shape.n_contours)
    # At the shape's unit size, by a power of two (exact, so the residuals are the same
    # to the bit): squared norms of contours near 1e100 or 1e-100 would overflow or underflow.
    lo, hi = shape.bounds
    size = float(np.max(hi - lo))
    exponent = -int(np.frexp(size)[1]) if np.isfinite(size) and size > 0.0 else 0
    for k, c in enumerate(shape.contours):  # one resampling per contour, not per pair
        z = resample_uniform(ccw(c), True, N_SAMPLES) @ np.array([1.0, 1.0j])
        z = np.ldexp(z.real, exponent) + 1j * np.ldexp(z.imag, exponent)
        z = z - z.mean()
        energy[k] = float(np.vdot(z, z).real)
        spectra[k] = np.fft.fft(z)
    return ContourFeatures(cents, sizes, spectra, energy)


def _alignment_residuals(
    fs: ContourFeatures, ft: ContourFeatures, i: np.ndarray, j: np.ndarray, rotation: str
) -> np.ndarray:
    """``global_alignment(..., rotation=rotation).residual`` of the contour pairs ``(i[k], j[k])``, vectorised.

    The same readings (:func:`~shapemorph.correspond.prior.choose_offsets`)
    on the same samples, so the values agree bit for bit.
    """
    out = np.empty(i.size)
    for s in range(0, i.size, _PAIR_CHUNK):
        a, b = i[s : s + _PAIR_CHUNK], j[s : s + _PAIR_CHUNK]
        _, _, _, residual, _ = choose_offsets(fs.spectra[a], ft.spectra[b], fs.energy[a], ft.energy[b], rotation)
        out[s : s + _PAIR_CHUNK] = residual
    return out


def pair_cost(
    fs: ContourFeatures, ft: ContourFeatures, i: np.ndarray, j: np.ndarray, params: ContourMatchParams
) -> np.ndarray:
    """Costs ``(len(i), len(j))`` of pairing source contours ``i`` with target contours ``j``."""
    pos = np.linalg.norm(fs.centroids[i][:, None, :] - ft.centroids[j][None, :, :], axis=-1)
    size = np.abs(np.log(fs.sizes[i][:, None] / ft.sizes[j][None, :]))
    shape_term = np.zeros((i.size, j.size))
    if params.shape_weight > 0.0 and i.size and j.size:
        pairs = _alignment_residuals(fs, ft, np.repeat(i, j.size), np.tile(j, i.size), params.rotation_mode)
        shape_term = pairs.reshape(i.size, j.size)
    return params.position_weight * pos + params.size_weight * size + params.shape_weight * shape_term


def contour_cost(
    source: Shape,
    target: Shape,
    source_idx: Sequence[int],
    target_idx: Sequence[int],
    params: ContourMatchParams | None = None,
) -> np.ndarray:
    """Pair costs between some contours of two shapes.

    Parameters
    ----------
    source, target : Shape
    source_idx, target_idx : sequence of int
        The contours compared.
    params : ContourMatchParams, optional

    Returns
    -------
    (len(source_idx), len(target_idx)) ndarray
    """
    params = params or ContourMatchParams()
    with_shape = params.shape_weight > 0.0
    i = np.asarray(source_idx, dtype=np.intp).reshape(-1)
    j = np.asarray(target_idx, dtype=np.intp).reshape(-1)
    return pair_cost(contour_features(source, with_shape), contour_features(target, with_shape), i, j, params)


def centre(shape: Shape, k: int) -> np.ndarray:
    """Area centroid of a closed contour, vertex mean of an open curve."""
    c = shape.contours[k]
    return area_centroid(c) if shape.closed[k] else c.mean(axis=0)


def open_curve_cost(
    source: Shape, target: Shape, idx_s: list[int], idx_t: list[int], params: ContourMatchParams
) -> np.ndarray:
    """Pair costs of open curves: centroid distance and log length ratio, in each shape's normalised frame."""

    def describe(shape: Shape, idx: list[int]) -> tuple[np.ndarray, np.ndarray]:
        lo, hi = shape.bounds
        diag = float(np.hypot(*(hi - lo))) or 1.0
        centres = np.array([(centre(shape, k) - 0.5 * (lo + hi)) / diag for k in idx])
        lengths = np.array([np.linalg.norm(np.diff(shape.contours[k], axis=0), axis=1).sum() / diag for k in idx])
        return centres, np.maximum(lengths, 1e-300)

    cs, ls = describe(source, idx_s)
    ct, lt = describe(target, idx_t)
    pos = np.linalg.norm(cs[:, None, :] - ct[None, :, :], axis=-1)
    size = np.abs(np.log(ls[:, None] / lt[None, :]))
    return params.position_weight * pos + params.size_weight * size
