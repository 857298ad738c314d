"""What each compiled kernel is worth on the README's speed table, measured in one run.

For every kernel of ``src/kernels`` (``shapemorph.native.KERNELS``), a fresh
interpreter with that kernel switched off (``SHAPEMORPH_NATIVE_OFF=NAME``)
times the set-up of the speed table's synthetic pairs, smooth and with 1 %
radial noise, and frames per second of each method (and of the default
method on the noisy pairs, whose curls every frame cuts); so do one with every
kernel on and one with all off (``SHAPEMORPH_NATIVE=0``).  The interpreters
take turns, round by round, so that a slow spell of the shared machine falls
on every configuration; each figure is the median over all rounds, reported
as a ratio to "all on" (above 1: slower without that kernel).

Usage::

    python benchmarks/kernel_speed.py [--out benchmarks/results] [--quick] [--rounds R]

Writes ``OUT/kernel_speed.md`` and ``OUT/kernel_speed.json``.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
SIZES = (200, 1000, 5000)
QUICK_SIZES = (50, 200)
METHODS = ("hierarchical", "intrinsic", "linear")
RUNS = 5  # timed runs per measurement in one round


def child(sizes: list[int], runs: int) -> dict:
    """In a fresh interpreter, under the environment it was given: set-up and frames/s, in ms."""
    import shapemorph
    from compare_speed import TS, synthetic_pair
    from noise import RADIAL_NOISE

    def times(fn) -> list[float]:
        fn()
        out = []
        for _ in range(runs):
            t0 = time.perf_counter()
            fn()
            out.append(1e3 * (time.perf_counter() - t0))
        return out

    got: dict[str, list[float]] = {}
    for n in sizes:
        for kind, noise in (("smooth", 0.0), ("noisy", RADIAL_NOISE)):
            P, Q = synthetic_pair(n, noise)
            got[f"set-up {n:,} {kind}"] = times(lambda: shapemorph.morph(P, Q))
        P, Q = synthetic_pair(n)
        for method in METHODS:
            m = shapemorph.morph(P, Q, method=method)
            got[f"100 frames {n:,} {method}"] = times(lambda: m.frames(TS))
        # The default method on noisy input: its straight paths curl, and every frame's curls are cut.
        m = shapemorph.morph(*synthetic_pair(n, RADIAL_NOISE))
        got[f"100 frames {n:,} noisy default"] = times(lambda: m.frames(TS))
    return got


def configurations() -> dict[str, dict[str, str]]:
    """Environment changes of each configuration: all on, each kernel off, all off."""
    from shapemorph.native import KERNELS

    configs = {"all on": {"SHAPEMORPH_NATIVE": "1", "SHAPEMORPH_NATIVE_OFF": ""}}
    configs.update({f"without {k}": {"SHAPEMORPH_NATIVE": "1", "SHAPEMORPH_NATIVE_OFF": k} for k in KERNELS})
    configs["all off"] = {"SHAPEMORPH_NATIVE": "0", "SHAPEMORPH_NATIVE_OFF": ""}
    return configs


def measure(sizes, rounds: int, runs: int) -> dict[str, dict[str, list[float]]]:
    configs = configurations()
    out: dict[str, dict[str, list[float]]] = {name: {} for name in configs}
    for r in range(rounds):
        for name, env in configs.items():
            proc = subprocess.run(
                [sys.executable, str(Path(__file__).resolve()), "--child", ",".join(map(str, sizes)), "--runs", str(runs)],
                capture_output=True,
                text=True,
                cwd=HERE,
                env={**os.environ, **env},
            )
            if proc.returncode:
                raise SystemExit(f"{name}: {proc.stderr.strip()[-2000:]}")
            for key, ts in json.loads(proc.stdout.strip().splitlines()[-1]).items():
                out[name].setdefault(key, []).extend(ts)
        print(f"round {r + 1} of {rounds} done", file=sys.stderr, flush=True)
    return out


def table(got: dict[str, dict[str, list[float]]]) -> tuple[str, dict]:
    base = {k: float(np.median(v)) for k, v in got["all on"].items()}
    keys = list(base)
    ratios = {name: {k: float(np.median(per[k])) / base[k] for k in keys} for name, per in got.items()}
    lines = [
        "| | " + " | ".join(keys) + " |",
        "|---|" + "---|" * len(keys),
        "| all on, ms | " + " | ".join(f"{base[k]:.2f}" for k in keys) + " |",
    ]
    for name, per in ratios.items():
        if name != "all on":
            lines.append(f"| {name} | " + " | ".join(f"×{per[k]:.2f}" for k in keys) + " |")
    return "\n".join(lines), {"all_on_ms": base, "ratios": ratios}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", type=Path, default=HERE / "results", help="results folder")
    ap.add_argument("--quick", action="store_true", help="small sizes, one round: a smoke run")
    ap.add_argument("--rounds", type=int, default=3, help="rounds of every configuration")
    ap.add_argument("--child", help=argparse.SUPPRESS)
    ap.add_argument("--runs", type=int, default=RUNS, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.child:
        print(json.dumps(child([int(n) for n in args.child.split(",")], args.runs)))
        return 0
    sizes = QUICK_SIZES if args.quick else SIZES
    rounds = 1 if args.quick else args.rounds
    t0 = time.perf_counter()
    got = measure(sizes, rounds, 2 if args.quick else args.runs)
    text, figures = table(got)
    md = "\n".join(
        [
            "## What each compiled kernel is worth",
            "",
            "Median time of each configuration over the median with every kernel on (above 1: slower "
            "without it), on the speed table's synthetic pairs (set-up of `morph()`, smooth and with 1 % "
            f"radial noise; 100 frames of each method); {rounds} rounds of {args.runs if not args.quick else 2} "
            "runs, the configurations taking turns.",
            "",
            text,
            "",
        ]
    )
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "kernel_speed.md").write_text(md)
    (args.out / "kernel_speed.json").write_text(
        json.dumps({"quick": args.quick, "sizes": list(sizes), "rounds": rounds, **figures,
                    "runs_ms": got, "seconds": time.perf_counter() - t0}, indent=1)
    )
    print(md)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
