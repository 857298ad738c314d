"""When the straight paths need the hierarchical frames: folds to untangle, poses to keep.

Straight vertex paths (:mod:`shapemorph.interpolate.straight`) are what
viewers prefer between two different outlines, but they can fold an outline
(a limb sweeping across the body, a hole crossing its parent) and they
shorten the limbs of one figure in two poses.  The frame hierarchy does
neither; these rules say how much of it a morph takes.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

__all__ = ["UNTANGLE_PROBES", "least_untangling_weight", "limbs_shorten", "reads_as_poses"]

UNTANGLE_PROBES = 11  # in-between times at which the straight paths are checked for folds
_UNTANGLE_STEPS = 4  # blend weights tried: 1/4, 1/2, 3/4, 1
_POSE_STRETCH = float(np.log(1.5))  # median stretch of the triangles below which parts keep their shape ...
_POSE_SPREAD_DEG = 15.0  # ... and the spread of their rotations above which they turn about joints
_POSE_TURNED_OVER = 0.01  # share of the area in triangles turned inside out beyond which they are not
_SHORTENED = 0.8  # a triangle whose area halfway is below this share of the blend of its ends' has shrunk ...
_SHORTENED_SHARE = 0.005  # ... and a limb has shortened where more than this share of the area has


def least_untangling_weight(
    straight: np.ndarray, tangled: Callable[[], np.ndarray], crosses: Callable[[np.ndarray], bool]
) -> float:
    """The least blend weight towards the other frames that leaves the fewest crossing frames.

    Parameters
    ----------
    straight : (T, M, 2) ndarray
        The straight paths at the probe times.
    tangled : callable
        Returns the other (fold-free) frames at the same times; called only
        if a straight frame crosses.
    crosses : callable
        Whether one frame has an outline crossing itself or another.

    Returns
    -------
    float
        0 where no straight frame crosses, else the least of 1/4 ... 1 with
        the fewest crossing frames (ties to the smaller weight).
    """
    best, best_count = 0.0, sum(crosses(f) for f in straight)
    if best_count == 0:
        return 0.0
    other = tangled()
    for w in np.linspace(0.0, 1.0, _UNTANGLE_STEPS + 1)[1:]:
        count = 0
        for f, g in zip(straight, other):  # counted only while it can still beat the best
            count += crosses(f + w * (g - f))
            if count >= best_count:
                break
        if count < best_count:
            best, best_count = float(w), count
        if count == 0:
            break
    return best


def reads_as_poses(P: np.ndarray, Q: np.ndarray, triangles: np.ndarray) -> bool:
    """Whether a mesh's two ends read as one figure in two poses: parts that keep their shape and turn.

    Over the triangles (weighted by source area), the median stretch
    ``log(s1 / s2)`` of each triangle's map from source to target is below
    log 1.5 and the circular spread of their rotations exceeds 15 degrees:
    limbs swung about joints; and no more than 1% of the area is in
    triangles that turn inside out, which no part of one figure does.  Two different outlines stretch most
    triangles; one shape at another size or angle turns them all alike.
    """
    tri = np.asarray(triangles)
    if tri.shape[0] == 0:
        return False
    a, b, c = tri.T
    M_P = np.stack([P[a] - P[b], P[c] - P[b]], axis=-1)
    M_Q = np.stack([Q[a] - Q[b], Q[c] - Q[b]], axis=-1)
    det = np.linalg.det(M_P)
    ok = np.abs(det) > 1e-12 * np.max(np.abs(det), initial=0.0)
    if not ok.any():
        return False
    A = M_Q[ok] @ np.linalg.inv(M_P[ok])
    w = np.abs(det[ok])
    if w[np.linalg.det(A) < 0.0].sum() > _POSE_TURNED_OVER * w.sum():
        return False  # parts that must turn inside out are not one figure's
    sv = np.linalg.svd(A, compute_uv=False)
    stretch = np.log(sv[:, 0] / np.maximum(sv[:, 1], np.finfo(np.float64).tiny))
    order = np.argsort(stretch)
    median = stretch[order][min(int(np.searchsorted(np.cumsum(w[order]), 0.5 * w.sum())), order.size - 1)]
    turn = np.exp(1j * np.arctan2(A[:, 1, 0] - A[:, 0, 1], A[:, 0, 0] + A[:, 1, 1]))
    mean = abs(np.average(turn, weights=w))
    spread = np.degrees(np.sqrt(-2.0 * np.log(min(max(mean, 1e-300), 1.0))))  # circular standard deviation
    return bool(median < _POSE_STRETCH and spread > _POSE_SPREAD_DEG)


def limbs_shorten(P: np.ndarray, Q: np.ndarray, middle: np.ndarray, triangles: np.ndarray) -> bool:
    """Whether straight paths shorten a part on the way: what makes poses need the rigid frames.

    A part swung by ``theta`` about a joint is shortened halfway by
    ``cos(theta / 2)`` on straight paths, so its triangles lose area.  True
    where more than 0.5% of the mesh's area (the blend of the ends' areas) is
    in triangles whose area halfway, on the straight frame ``middle``, is
    below 0.8 of that blend (a part swung by more than about 50 degrees).
    Parts swung less keep their length within a few percent, and straight
    paths follow them more closely than the rigid frames do.
    """
    tri = np.asarray(triangles)
    if tri.shape[0] == 0:
        return False

    def areas(X: np.ndarray) -> np.ndarray:
        a, b, c = X[tri[:, 0]], X[tri[:, 1]], X[tri[:, 2]]
        return 0.5 * ((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]))

    a0, a1, am = areas(P), areas(Q), areas(middle)
    blend = (0.5 * np.sqrt(np.abs(a0)) + 0.5 * np.sqrt(np.abs(a1))) ** 2
    total = float(blend.sum())
    if not total > 0.0:
        return False
    shrunk = np.sign(a0) * am < _SHORTENED * blend
    return bool(blend[shrunk].sum() > _SHORTENED_SHARE * total)
