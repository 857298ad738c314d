"""Where the turn of a default morph between two upright outlines comes from.

For every real pair (``BENCH/real``, two different outlines drawn in the
same orientation), on its outer contours (contour 0, as the in-between
benchmark measures them), the script prints the rotation of the global prior's
reading (``correspond/prior.py``), the rotation the finished correspondence
fixes between the two ends, and the morph's spin as
:func:`shapemorph.measures.spin_deg` counts it (vertex by vertex, through
the frames).  The correspondence's rotation is given twice: weighted by
the outline length each vertex stands for, and vertex by vertex (as the
spin measure weighs it, so that a densely drawn coast counts for more than
a straight border of the same length).

A pair whose prior reads it upright (within ``UPRIGHT_CONE_DEG``) but whose
correspondence turns it has had the turn added by the feature matching, not
by the choice of reading or by the interpolation.

Usage::

    python benchmarks/turn_sources.py [--bench benchmarks/data] [--min-spin 0] [--quick]

``--quick`` takes the first three pairs (a smoke run).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

import shapemorph
from shapemorph.correspond.prior import UPRIGHT_CONE_DEG, global_alignment
from shapemorph.measures import end_turn_deg, spin_deg

HERE = Path(__file__).resolve().parent


def _first(path: Path) -> np.ndarray:
    return np.asarray(json.loads(path.read_text())["contours"][0], float)


def length_weighted_turn_deg(P: np.ndarray, Q: np.ndarray) -> float:
    """The least-squares rotation taking the closed outline ``P`` onto ``Q`` (vertex k to vertex k), degrees.

    Each vertex weighted by half its two edges at both ends (the outline it
    stands for); :func:`shapemorph.measures.end_turn_deg` counts every vertex once.
    """
    edges = np.hypot(*(np.roll(P, -1, 0) - P).T) + np.hypot(*(np.roll(Q, -1, 0) - Q).T)
    w = 0.5 * (edges + np.roll(edges, 1))
    p = P - np.average(P, axis=0, weights=w)
    q = Q - np.average(Q, axis=0, weights=w)
    cross = float(np.sum(w * (p[:, 0] * q[:, 1] - p[:, 1] * q[:, 0])))
    return float(np.degrees(np.arctan2(cross, float(np.sum(w * (p * q).sum(axis=1))))))


def measure(pair: Path, n_frames: int = 41) -> dict:
    """The prior's turn, the correspondence's turn (two weightings) and the spin of one pair's default morph."""
    S, T = _first(pair / "source.json"), _first(pair / "target.json")
    prior = global_alignment(S, T)
    m = shapemorph.morph(S, T)
    frames = m.frames(np.linspace(0.0, 1.0, n_frames))
    P, Q = frames[0], frames[-1]
    return {
        "prior_deg": float(np.degrees(prior.rotation_rad)),
        "prior_upright": bool(prior.upright),
        "by_length_deg": length_weighted_turn_deg(P, Q),
        "by_vertex_deg": end_turn_deg(P, Q),
        "spin_deg": spin_deg(frames),
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--bench", type=Path, default=HERE / "data", help="benchmark sets (default: benchmarks/data)")
    ap.add_argument("--min-spin", type=float, default=0.0, help="list only pairs spinning at least this many degrees")
    ap.add_argument("--quick", action="store_true", help="the first three pairs, for a smoke run")
    args = ap.parse_args(argv)
    real = args.bench / "real"
    turned = json.loads((real / "rotated.json").read_text()) if (real / "rotated.json").exists() else {}
    pairs = sorted(p for p in real.iterdir() if p.is_dir() and p.name not in turned)
    if args.quick:
        pairs = pairs[:3]
    print(f"Upright real pairs; the prior's cone is {UPRIGHT_CONE_DEG:g} degrees.\n")
    print("| pair | prior reading | correspondence, by length | correspondence, by vertex | spin |")
    print("|---|---|---|---|---|")
    for pair in pairs:
        r = measure(pair)
        if r["spin_deg"] < args.min_spin:
            continue
        reading = f"{r['prior_deg']:.1f}" + (" (upright)" if r["prior_upright"] else " (turned)")
        print(f"| {pair.name} | {reading} | {r['by_length_deg']:.1f} | {r['by_vertex_deg']:.1f} | {r['spin_deg']:.1f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
