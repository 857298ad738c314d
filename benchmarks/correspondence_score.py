"""Correspondence error of aligned contours against a ground-truth pair (``data/pairs/``).

A ground-truth pair holds a source outline ``P``, a target outline ``T`` and
``truth``: rows ``[u_source, u_target]`` of normalised arc-length parameters
(0 at vertex 0, 1 after the full counter-clockwise loop) of a point on ``P``
and of its true image on ``T``.  A method's answer is two aligned vertex
sequences ``p`` (on the source) and ``q`` (on the target), ``p[k]`` matched to
``q[k]``.

The error of an aligned pair is the distance from ``q[k]`` to the true image
of ``p[k]``, divided by the bounding-box diagonal of ``T``.  The mean weights
each ``p[k]`` by the source arc length it stands for: half of each of its two
edges along the closed sequence ``p``.  ``p90`` is the weighted 90th
percentile (the smallest error reached by 90% of the weight), ``off_source``
how far the ``p[k]`` lie from ``P`` (over the diagonal of ``P``; ~0 for an
honest alignment).  0 is perfect.

Needs only numpy.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

__all__ = ["load_pair", "score", "score_pair"]

_CHUNK = 256  # points projected at once (bounds the points x edges temporaries)


def _closed_params(P: np.ndarray) -> tuple[np.ndarray, float]:
    """Arc-length parameter of each vertex of a closed polygon, and its perimeter."""
    edges = np.linalg.norm(np.diff(P, axis=0, append=P[:1]), axis=1)
    total = float(edges.sum())
    return np.concatenate([[0.0], np.cumsum(edges[:-1])]) / total, total


def _points_at(P: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Points of the closed polygon at arc-length parameters ``u`` (taken modulo 1)."""
    knots, _ = _closed_params(P)
    ring = np.vstack([P, P[:1]])
    knots = np.append(knots, 1.0)
    u = np.mod(u, 1.0)
    return np.stack([np.interp(u, knots, ring[:, 0]), np.interp(u, knots, ring[:, 1])], axis=1)


def _project(P: np.ndarray, X: np.ndarray) -> np.ndarray:
    """Arc-length parameter of the point of the closed polygon nearest to each point of ``X``."""
    knots, total = _closed_params(P)
    start = P
    edge = np.roll(P, -1, axis=0) - P
    length2 = np.maximum(np.einsum("ij,ij->i", edge, edge), np.finfo(float).tiny)
    out = np.empty(len(X))
    for k in range(0, len(X), _CHUNK):
        rel = X[k : k + _CHUNK, None, :] - start[None]
        s = np.clip(np.einsum("mnj,nj->mn", rel, edge) / length2, 0.0, 1.0)
        gap = rel - s[..., None] * edge[None]
        best = np.einsum("mnj,mnj->mn", gap, gap).argmin(axis=1)
        rows = np.arange(len(best))
        out[k : k + _CHUNK] = knots[best] + s[rows, best] * np.sqrt(length2[best]) / total
    return np.mod(out, 1.0)


def _true_params(truth: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Target parameter of the true image of source parameter ``u``, linear between truth rows."""
    u_src = truth[:, 0]
    u_tgt = truth[:, 1]
    # The target parameters wrap once around the loop: unroll them before interpolating.
    steps = np.diff(u_tgt)
    u_tgt = u_tgt[0] + np.concatenate([[0.0], np.cumsum(steps - np.round(steps))])
    knots = np.append(u_src, u_src[0] + 1.0)
    values = np.append(u_tgt, u_tgt[0] + 1.0)
    return np.mod(np.interp(np.mod(u, 1.0), knots, values), 1.0)


def _weighted_p90(err: np.ndarray, w: np.ndarray) -> float:
    order = np.argsort(err)
    reached = np.cumsum(w[order])
    k = min(len(err) - 1, int(np.searchsorted(reached, 0.9)))
    return float(err[order][k])


def score(P: np.ndarray, T: np.ndarray, truth: np.ndarray, p: np.ndarray, q: np.ndarray) -> dict[str, float]:
    """Correspondence error of the aligned sequences ``p`` (on ``P``) and ``q`` (on ``T``).

    Parameters
    ----------
    P, T : (N, 2), (M, 2) ndarray
        Source and target outlines (closed, first point not repeated).
    truth : (R, 2) ndarray
        ``[u_source, u_target]`` rows, ``u_source`` increasing from 0.
    p, q : (K, 2) ndarray
        Aligned vertices, ``p[k]`` matched to ``q[k]``.

    Returns
    -------
    dict
        ``mean`` (arc-length weighted), ``p90`` (weighted 90th percentile) and
        ``off_source``, as floats.
    """
    P, T, truth = (np.asarray(a, dtype=np.float64) for a in (P, T, truth))
    p, q = np.asarray(p, dtype=np.float64), np.asarray(q, dtype=np.float64)
    if p.shape != q.shape or p.ndim != 2 or p.shape[1] != 2:
        raise ValueError(f"aligned sequences must be two (K, 2) arrays of one shape, got {p.shape} and {q.shape}")
    u = _project(P, p)
    off = np.linalg.norm(_points_at(P, u) - p, axis=1).max() / np.linalg.norm(np.ptp(P, axis=0))
    image = _points_at(T, _true_params(truth, u))
    err = np.linalg.norm(q - image, axis=1) / np.linalg.norm(np.ptp(T, axis=0))
    edges = np.linalg.norm(np.diff(p, axis=0, append=p[:1]), axis=1)
    w = 0.5 * (edges + np.roll(edges, 1))
    w = w / w.sum()
    return {"mean": float(w @ err), "p90": _weighted_p90(err, w), "off_source": float(off)}


def _first_contour(doc) -> np.ndarray:
    return np.asarray(doc["contours"][0] if isinstance(doc, dict) else doc, dtype=np.float64)


def load_pair(pair_dir: Path) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(source, target, truth)`` of a ground-truth pair folder (outer contours)."""
    pair_dir = Path(pair_dir)
    P = _first_contour(json.loads((pair_dir / "source.json").read_text()))
    T = _first_contour(json.loads((pair_dir / "target.json").read_text()))
    truth = np.asarray(json.loads((pair_dir / "truth.json").read_text()), dtype=np.float64)
    return P, T, truth


def score_pair(pair_dir: Path, p: np.ndarray, q: np.ndarray) -> dict[str, float]:
    """:func:`score` of aligned sequences on the pair in ``pair_dir``."""
    return score(*load_pair(pair_dir), p, q)
