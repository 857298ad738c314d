"""Held-out ground-truth pairs made from other shapes than the bench's.

Each outer contour of ``BENCH/real/*/{source,target}.json`` (default
``benchmarks/data``) is warped by a
smooth random displacement field (a few Gaussian bumps), moved by a random
similarity and resampled with another vertex count and start vertex; the
truth is known exactly at every target vertex.  Two families, like the
bench's: ``aligned`` (rotation within 15 degrees, scale within 20%, moderate
warp) and ``posed`` (rotation within 120 degrees, scale within 1.8x, stronger
warp; rotationally symmetric shapes left out).

Usage::

    python benchmarks/synthetic_pairs.py [--bench benchmarks/data] [--matcher default paper uniform] [--seed 0]
                                         [--per-pair] [--quick]

Used to check that matcher settings chosen on the bench pairs carry over.
``--quick`` uses the shapes of the first two real pairs only (a smoke run).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

import correspondence_score as scorer
from match_quality import uniform_baseline
from shapemorph.correspond.match import match_features
from shapemorph.geometry.arclength import points_at_params, vertex_params
from shapemorph.geometry.contour import as_contour


def _warp(points: np.ndarray, rng, strength: float) -> np.ndarray:
    lo, hi = points.min(0), points.max(0)
    size = float(np.max(hi - lo))
    centres = lo + rng.random((4, 2)) * (hi - lo)
    disp = rng.normal(0, strength * size, (4, 2))
    width = 0.35 * size
    d2 = ((points[:, None, :] - centres[None]) ** 2).sum(-1)
    return points + np.exp(-d2 / (2 * width**2)) @ disp


def make_pair(P: np.ndarray, rng, family: str):
    src = as_contour(P).points
    n_src = src.shape[0]
    n_tgt = int(rng.integers(max(60, n_src // 2), max(61, int(n_src * 1.6))))
    # Uneven target sampling: jittered parameters, random start.
    u = (np.arange(n_tgt) + rng.uniform(-0.3, 0.3, n_tgt)) / n_tgt
    u = np.sort(np.mod(u + rng.random(), 1.0))
    start = int(rng.integers(n_tgt))
    u = np.roll(u, -start)
    pts = points_at_params(src, True, u)
    if family == "aligned":
        ang, scale, strength = np.deg2rad(rng.uniform(-15, 15)), rng.uniform(0.8, 1.2), 0.04
    else:
        ang, scale, strength = np.deg2rad(rng.uniform(-120, 120)), np.exp(rng.uniform(-1, 1) * np.log(1.8)), 0.08
    pts = _warp(pts, rng, strength)
    R = np.array([[np.cos(ang), -np.sin(ang)], [np.sin(ang), np.cos(ang)]])
    tgt = pts @ R.T * scale + rng.normal(0, 3, 2)
    u_tgt = vertex_params(tgt, True)
    truth = np.c_[u, u_tgt]
    order = np.argsort(truth[:, 0])
    return src, tgt, truth[order]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--bench", type=Path, default=Path(__file__).resolve().parent / "data",
                    help="benchmark sets (default: benchmarks/data)")
    ap.add_argument("--matcher", nargs="+", default=["default", "paper", "uniform"])
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--per-pair", action="store_true")
    ap.add_argument("--quick", action="store_true", help="the shapes of two real pairs only, for a smoke run")
    args = ap.parse_args(argv)
    rng = np.random.default_rng(args.seed)
    shapes = []
    real = sorted(d for d in (args.bench / "real").iterdir() if d.is_dir())
    for d in real[:2] if args.quick else real:
        for side in ("source", "target"):
            f = d / f"{side}.json"
            if f.exists():
                c = json.loads(f.read_text())["contours"]
                big = max(c, key=lambda a: abs(np.asarray(a, float)[:, 0] @ np.roll(np.asarray(a, float)[:, 1], -1)))
                shapes.append((f"{d.name}:{side}", np.asarray(big, float)))
    res = {m: {"aligned": [], "posed": []} for m in args.matcher}
    for name, P in shapes:
        for fam in ("aligned", "posed"):
            if fam == "posed" and "star" in name:
                continue
            src, tgt, truth = make_pair(P, rng, fam)
            for m in args.matcher:
                if m == "uniform":
                    p, q = uniform_baseline(src, tgt)
                else:
                    c = match_features(src, tgt, matcher=m)
                    p, q = c.alignment.source, c.alignment.target
                e = scorer.score(src, tgt, truth, p, q)["mean"]
                res[m][fam].append(e)
                if args.per_pair:
                    print(f"{fam:8s} {name:60s} {m:8s} {e:.4f}")
    print("| method | aligned mean | posed mean | median | worst |")
    print("|---|---|---|---|---|")
    for m, r in res.items():
        allv = r["aligned"] + r["posed"]
        print(f"| {m} | {np.mean(r['aligned']):.4f} | {np.mean(r['posed']):.4f} | {np.median(allv):.4f} | {np.max(allv):.3f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
