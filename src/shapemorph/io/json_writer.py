"""The JSON outputs of ``match`` and ``morph``: contracts other programs read.

``match``::

    {"source_features": [i, ...], "target_features": [j, ...],
     "pairs": [[i, j], ...],
     "aligned_source": [[x, y], ...], "aligned_target": [[x, y], ...],
     "pins": [[[x0, y0], [x1, y1]], ...],
     "source_contour": k, "target_contour": l, "contour_pairs": [[i, j], ...]}

``morph``::

    {"frames": [{"t": 0.0, "contours": [[[x, y], ...]]}, ...],
     "source_features": [...], "target_features": [...], "pairs": [[i, j], ...],
     "pins": [{"name": ..., "source": [x, y], "target": [x, y], "row": r, ...}, ...]}

Indices refer to the input contours' own vertex numbering; coordinates are
in the inputs' own units and axes.  ``pairs`` are the matched vertex pairs
(:attr:`~shapemorph.correspond.match.Correspondence.pairs`), which need not
be feature points: the mirror step, the completion of too few pairs and pins
place some on other vertices.  Keys are only ever added, never renamed.
"""

from __future__ import annotations

import json
import os
import numpy as np

from shapemorph.errors import InvalidShapeError
from shapemorph.io.atomic import atomic_path

__all__ = ["chain_document", "match_document", "morph_document", "write_json", "write_morph_json"]


def _points(a: np.ndarray) -> list[list[float]]:
    return np.asarray(a, dtype=np.float64).tolist()


def match_document(corr, *, contours: tuple[int, int] | None = None, contour_pairs=None) -> dict:
    """The ``match`` JSON document of a :class:`~shapemorph.correspond.match.Correspondence`.

    ``contours``: the index of the contour matched in each shape, written as
    ``source_contour`` and ``target_contour``; ``contour_pairs``: every
    contour's ``[source, target]`` pair (-1: none), as ``morph`` writes it.
    Each is left out when not given.
    """
    f1, f2 = corr.input_features()
    extra = {}
    if contours is not None:
        extra["source_contour"], extra["target_contour"] = (int(k) for k in contours)
    if contour_pairs is not None:
        extra["contour_pairs"] = [[int(i), int(j)] for i, j in contour_pairs]
    return {
        "source_features": np.asarray(f1).tolist(),
        "target_features": np.asarray(f2).tolist(),
        "pairs": corr.input_pairs().tolist(),
        "aligned_source": _points(corr.alignment.source),
        "aligned_target": _points(corr.alignment.target),
        "closed": bool(corr.closed),
        "matcher": corr.matcher,
        "pins": [[_points(corr.source.points[i]), _points(corr.target.points[j])] for i, j in corr.pins],
        **extra,
    }


def _frame_entries(source, ts: np.ndarray) -> list[dict]:
    """The ``frames`` entries of a Morph or Chain at times ``ts``."""
    lay = source.layout
    return [{"t": float(t), "contours": [_points(c) for c in lay.contours(frame)]}
            for t, frame in zip(ts, source.frames(ts))]


def _morph_fields(morph) -> dict:
    lay = morph.layout
    return {
        "source_features": np.asarray(morph.source_features).tolist(),
        "target_features": np.asarray(morph.target_features).tolist(),
        "pairs": np.asarray(morph.pairs).tolist(),
        "holes": [bool(h) for h in lay.holes],
        "parents": [int(p) for p in lay.parents],
        "closed": [bool(c) for c in lay.closed],
        "contour_pairs": [list(p) for p in morph.contour_pairs],
        "method": morph.method,
        "pins": [p.as_dict() for p in morph.pins],
    }


def chain_document(chain, ts: np.ndarray) -> dict:
    """The ``morph`` JSON document of a keyframe :class:`~shapemorph.chain.Chain` at times ``ts``.

    The frames and contour flags as for a morph, then ``key_times``,
    ``timing``, each segment's contour pairs and the pins of every segment
    (``segment``, and ``row`` in the chain's frames).
    """
    ts = np.asarray(ts, dtype=np.float64).reshape(-1)
    return {"frames": _frame_entries(chain, ts), **_chain_fields(chain)}


def _chain_fields(chain) -> dict:
    lay = chain.layout
    return {
        "holes": [bool(h) for h in lay.holes],
        "parents": [int(p) for p in lay.parents],
        "closed": [bool(c) for c in lay.closed],
        "method": chain.method,
        "key_times": [float(t) for t in chain.key_times],
        "timing": chain.timing,
        "segments": [{"contour_pairs": [list(p) for p in m.contour_pairs]} for m in chain.segments],
        "pins": [{"segment": s, **p.as_dict()} for s, p in chain.pins],
    }


def morph_document(morph, ts: np.ndarray) -> dict:
    """The ``morph`` JSON document of a :class:`~shapemorph.morph.Morph` at times ``ts``.

    Besides the frames: the feature points and pairs of the main contour pair
    (vertex indices of its own input contours), and for every output contour
    its hole flag, parent, closed flag and ``[source, target]`` contour
    indices (-1 where it appears or vanishes); and the pins used
    (:meth:`~shapemorph.correspond.pins.Pin.as_dict`: the snapped points and
    the frame row holding them), so that the morph can be re-run.
    """
    ts = np.asarray(ts, dtype=np.float64).reshape(-1)
    return {"frames": _frame_entries(morph, ts), **_morph_fields(morph)}


def write_json(path: str | os.PathLike[str], document: dict) -> None:
    """Write ``document`` atomically (temporary file, then rename)."""
    with atomic_path(path) as tmp:
        with open(tmp, "w", encoding="utf-8") as fh:
            try:
                json.dump(document, fh, separators=(",", ":"), allow_nan=False)
            except ValueError:  # NaN or infinity: JSON has no spelling for them
                raise InvalidShapeError(f"{path}: the result holds NaN or infinity; nothing was written") from None
            fh.write("\n")


def _dumps(value, path) -> str:
    try:
        return json.dumps(value, separators=(",", ":"), allow_nan=False)
    except ValueError:  # NaN or infinity: JSON has no spelling for them
        raise InvalidShapeError(f"{path}: the result holds NaN or infinity; nothing was written") from None


def write_morph_json(path: str | os.PathLike[str], morph, ts: np.ndarray, *, chunk: int = 64) -> None:
    """Write :func:`morph_document` (or, for a keyframe chain, :func:`chain_document`) atomically,
    computing and writing ``chunk`` frames at a time.

    The file is the same as ``write_json(path, morph_document(morph, ts))``;
    memory stays bounded however many frames there are.
    """
    ts = np.asarray(ts, dtype=np.float64).reshape(-1)
    rest = _dumps(_chain_fields(morph) if hasattr(morph, "segments") else _morph_fields(morph), path)
    with atomic_path(path) as tmp:
        with open(tmp, "w", encoding="utf-8") as fh:
            fh.write('{"frames":[')
            for start in range(0, ts.size, chunk):
                entries = _frame_entries(morph, ts[start : start + chunk])
                fh.write(("," if start else "") + ",".join(_dumps(e, path) for e in entries))
            fh.write("]," + rest[1:] + "\n")
