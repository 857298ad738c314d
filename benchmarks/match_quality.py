"""Correspondence error of the matchers on the ground-truth bench pairs.

Runs the matchers in-process on every pair of ``BENCH/pairs`` (default
``benchmarks/data/pairs``) and scores the aligned contours with
:mod:`correspondence_score`: the error of an aligned vertex pair is the
distance from the target vertex to the true image of the source vertex,
divided by the target's bounding-box diagonal.

Usage::

    python benchmarks/match_quality.py [--bench benchmarks/data] [--matcher default paper uniform]
                                       [--json OUT.json] [--per-pair] [--quick]

``--quick`` scores one aligned and one posed pair (a smoke run).

``uniform`` is the baseline with no features: uniform arc length with the best
cyclic shift (the global prior alone).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

import correspondence_score as scorer
from shapemorph.correspond.match import match_features
from shapemorph.correspond.prior import global_alignment
from shapemorph.geometry.arclength import resample_uniform
from shapemorph.geometry.contour import as_contour
from shapemorph.geometry.normalise import normalise_for_matching


HERE = Path(__file__).resolve().parent


def uniform_baseline(P: np.ndarray, Q: np.ndarray, n: int = 1000):
    """Uniform arc length with the best cyclic shift (no features)."""
    src, tgt = as_contour(P), as_contour(Q)
    g = global_alignment(normalise_for_matching(src.points), normalise_for_matching(tgt.points))
    return resample_uniform(src.points, True, n), resample_uniform(tgt.points, True, n, offset=g.offset)


def pair_dirs(bench: Path, quick: bool = False) -> list[Path]:
    """The ground-truth pair folders under ``bench/pairs``; one of each family if ``quick``."""
    dirs = sorted(p for p in (bench / "pairs").iterdir() if (p / "truth.json").exists())
    if quick:
        dirs = [next(p for p in dirs if p.name.startswith(f)) for f in ("aligned", "posed")]
    return dirs


def run(bench: Path, methods: list[str], quick: bool = False, **match_options) -> dict[str, dict[str, dict]]:
    results: dict[str, dict[str, dict]] = {m: {} for m in methods}
    for pdir in pair_dirs(bench, quick):
        P, T, truth = scorer.load_pair(pdir)
        for m in methods:
            t0 = time.perf_counter()
            if m == "uniform":
                p, q = uniform_baseline(P, T)
            else:
                c = match_features(P, T, matcher=m, **match_options)
                p, q = c.alignment.source, c.alignment.target
            dt = time.perf_counter() - t0
            s = scorer.score(P, T, truth, p, q)
            s["seconds"] = dt
            results[m][pdir.name] = s
    return results


def summarise(results: dict[str, dict[str, dict]]) -> str:
    lines = ["| method | aligned mean | posed mean | all mean | median | worst pair |", "|---|---|---|---|---|---|"]
    for m, per in results.items():
        al = [v["mean"] for k, v in per.items() if k.startswith("aligned")]
        po = [v["mean"] for k, v in per.items() if k.startswith("posed")]
        allv = al + po
        worst = max(per.items(), key=lambda kv: kv[1]["mean"])
        lines.append(
            f"| {m} | {np.mean(al):.4f} | {np.mean(po):.4f} | {np.mean(allv):.4f} | "
            f"{np.median(allv):.4f} | {worst[0]} ({worst[1]['mean']:.3f}) |"
        )
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--bench", type=Path, default=HERE / "data", help="benchmark sets (default: benchmarks/data)")
    ap.add_argument("--matcher", nargs="+", default=["default", "paper", "uniform"])
    ap.add_argument("--json", type=Path, help="write per-pair results here")
    ap.add_argument("--per-pair", action="store_true", help="print every pair's error")
    ap.add_argument("--quick", action="store_true", help="one aligned and one posed pair, for a smoke run")
    args = ap.parse_args(argv)
    if not (args.bench / "pairs").is_dir():
        print(f"no bench pairs under {args.bench}", file=sys.stderr)
        return 1
    res = run(args.bench, args.matcher, quick=args.quick)
    if args.per_pair:
        names = sorted(next(iter(res.values())))
        print("pair".ljust(36) + "".join(m.rjust(10) for m in res))
        for n in names:
            print(n.ljust(36) + "".join(f"{res[m][n]['mean']:10.4f}" for m in res))
    print(summarise(res))
    if args.json:
        args.json.write_text(json.dumps(res, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
