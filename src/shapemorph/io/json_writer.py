"""The JSON outputs of ``match`` and ``morph``: contracts other programs read.

``match``::

    {"source_features": [i, ...], "target_features": [j, ...],
     "pairs": [[i, j], ...],
     "aligned_source": [[x, y], ...], "aligned_target": [[x, y], ...]}

``morph``::

    {"frames": [{"t": 0.0, "contours": [[[x, y], ...]]}, ...],
     "source_features": [...], "target_features": [...], "pairs": [[i, j], ...]}

Indices refer to the input contours' own vertex numbering; coordinates are
in the inputs' own units and axes.  Keys are only ever added, never renamed.
"""

from __future__ import annotations

import json
import os
from collections.abc import Sequence

import numpy as np

from shapemorph.errors import InvalidShapeError
from shapemorph.io.atomic import atomic_path

__all__ = ["match_document", "morph_document", "write_json"]


def _points(a: np.ndarray) -> list[list[float]]:
    return np.asarray(a, dtype=np.float64).tolist()


def match_document(corr) -> dict:
    """The ``match`` JSON document of a :class:`~shapemorph.correspond.match.Correspondence`."""
    f1, f2 = corr.input_features()
    return {
        "source_features": np.asarray(f1).tolist(),
        "target_features": np.asarray(f2).tolist(),
        "pairs": corr.input_pairs().tolist(),
        "aligned_source": _points(corr.alignment.source),
        "aligned_target": _points(corr.alignment.target),
        "closed": bool(corr.closed),
        "matcher": corr.matcher,
    }


def morph_document(
    ts: np.ndarray,
    frames: Sequence[Sequence[np.ndarray]],
    source_features: np.ndarray,
    target_features: np.ndarray,
    pairs: np.ndarray,
    *,
    holes: Sequence[bool] | None = None,
    method: str | None = None,
) -> dict:
    """The ``morph`` JSON document.

    Parameters
    ----------
    ts : (T,) ndarray
    frames : T sequences of contours, each ``(N_c, 2)``
    source_features, target_features : ndarray of int
    pairs : (K, 2) ndarray of int
    holes : sequence of bool, optional
        One flag per contour (written as ``"holes"``).
    method : str, optional
    """
    doc = {
        "frames": [
            {"t": float(t), "contours": [_points(c) for c in frame]} for t, frame in zip(ts, frames)
        ],
        "source_features": np.asarray(source_features).tolist(),
        "target_features": np.asarray(target_features).tolist(),
        "pairs": np.asarray(pairs).tolist(),
    }
    if holes is not None:
        doc["holes"] = [bool(h) for h in holes]
    if method is not None:
        doc["method"] = method
    return doc


def write_json(path: str | os.PathLike[str], document: dict) -> None:
    """Write ``document`` atomically (temporary file, then rename)."""
    with atomic_path(path) as tmp:
        with open(tmp, "w", encoding="utf-8") as fh:
            try:
                json.dump(document, fh, separators=(",", ":"), allow_nan=False)
            except ValueError:  # NaN or infinity: JSON has no spelling for them
                raise InvalidShapeError(f"{path}: the result holds NaN or infinity; nothing was written") from None
            fh.write("\n")
