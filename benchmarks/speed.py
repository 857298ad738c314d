"""Speed of shapemorph's stages, measured in one process.

Times feature detection, the similarity/cost table, the dynamic program and
vertex alignment separately, for pairs of about 60/95, 235/215, 270/270 and
5,000/5,000 vertices (the sizes of the paper's Table 1, plus a large one),
smooth and with 1 % radial noise (a traced map or scan), then the set-up of a
morph (matching + factorisation) of a 5,000-vertex pair, smooth and noisy in
turns, and frames per second of ``Morph.frames`` for 1,000 frames of a
~1,200-vertex pair.

Usage::

    python benchmarks/speed.py [--repeat 20] [--quick] [--json OUT.json]

Figures are medians over ``--repeat`` runs.  The machine is shared and noisy:
compare ratios measured in the same run rather than absolute times.
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from noise import RADIAL_NOISE, radial_noise
from shapemorph.correspond.align import align_vertices
from shapemorph.correspond.cost import correspondence_cost
from shapemorph.correspond.match import match_features
from shapemorph.correspond.prior import global_alignment
from shapemorph.correspond.skip_dp import cyclic_skip_dp
from shapemorph.features.detect import detect_features
from shapemorph.geometry.contour import as_contour
from shapemorph.geometry.normalise import normalise_for_matching
from shapemorph.morph import morph
from shapemorph.params import MatchParams


def test_shape(n: int, seed: int, lobes: int = 5) -> np.ndarray:
    """A blobby star with ``lobes`` arms, sampled unevenly with ``n`` vertices."""
    rng = np.random.default_rng(seed)
    u = np.sort(rng.random(n))
    t = 2 * np.pi * u
    r = 1 + 0.35 * np.cos(lobes * t) + 0.08 * np.sin(3 * t + seed)
    r = r + 0.25 * np.maximum(0, np.cos(lobes * t)) ** 8
    return np.c_[r * np.cos(t), r * np.sin(t)]


def median_time(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


def test_pair(n1: int, n2: int, noise: float, seed: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """Two blobby stars (the second 1.3 times the size), with radial ``noise`` if > 0."""
    P, Q = test_shape(n1, seed), test_shape(n2, seed + 1) * 1.3
    if noise > 0:
        P, Q = radial_noise(P, noise, seed + 2), radial_noise(Q, noise, seed + 3)
    return P, Q


def stage_times(n1: int, n2: int, repeat: int, noise: float = 0.0) -> dict:
    P, Q = (as_contour(X) for X in test_pair(n1, n2, noise))
    params = MatchParams()
    idx1 = detect_features(P, params.detection)
    idx2 = detect_features(Q, params.detection)
    Pn, Qn = normalise_for_matching(P.points), normalise_for_matching(Q.points)
    cost = correspondence_cost(Pn, idx1, Qn, idx2, params.weights, True)
    corr = match_features(P, Q)
    out = {
        "vertices": [n1, n2],
        "noise": noise,
        "features": [int(idx1.size), int(idx2.size)],
        "detection_ms": 1e3 * median_time(lambda: (detect_features(P, params.detection), detect_features(Q, params.detection)), repeat),
        "prior_ms": 1e3 * median_time(lambda: global_alignment(Pn, Qn), repeat),
        "cost_ms": 1e3 * median_time(lambda: correspondence_cost(Pn, idx1, Qn, idx2, params.weights, True), repeat),
        "dp_ms": 1e3 * median_time(lambda: cyclic_skip_dp(cost, 0.25, 0.25), repeat),
        "align_ms": 1e3 * median_time(lambda: align_vertices(P.points, Q.points, corr.pairs), repeat),
        "match_total_ms": 1e3 * median_time(lambda: match_features(P, Q), repeat),
        "match_paper_total_ms": 1e3 * median_time(lambda: match_features(P, Q, matcher="paper"), repeat),
    }
    return out


def setup_smooth_noisy(n: int, repeat: int) -> dict:
    """``morph()`` set-up of an n / 0.95 n pair, smooth and noisy timed in turns (a ratio in one run)."""
    pairs = {kind: test_pair(n, int(n * 0.95), noise, seed=3) for kind, noise in (("smooth", 0.0), ("noisy", RADIAL_NOISE))}
    times: dict[str, list[float]] = {kind: [] for kind in pairs}
    for _ in range(repeat):
        for kind, (P, Q) in pairs.items():
            t0 = time.perf_counter()
            morph(P, Q)
            times[kind].append(time.perf_counter() - t0)
    out = {f"{kind}_ms": 1e3 * float(np.median(t)) for kind, t in times.items()}
    out["vertices"] = [n, int(n * 0.95)]
    out["noisy_over_smooth"] = out["noisy_ms"] / out["smooth_ms"]
    return out


def morph_speed(n: int, n_frames: int, repeat: int) -> dict:
    P, Q = test_shape(n, 3), test_shape(int(n * 0.95), 4) * 0.8
    setup = median_time(lambda: morph(P, Q), repeat)
    m = morph(P, Q)
    ts = np.linspace(0, 1, n_frames)
    m.frames(ts)
    per_call = {}
    for method in ("hierarchical", "intrinsic", "linear"):
        mm = morph(P, Q, method=method)
        per_call[method] = median_time(lambda: mm.frames(ts), max(3, repeat // 4))
    return {
        "vertices": [n, int(n * 0.95)],
        "aligned_vertices": m.n_vertices,
        "pairs": int(m.anchors.size),
        "setup_ms": 1e3 * setup,
        "frames": n_frames,
        "frames_per_second": {k: n_frames / v for k, v in per_call.items()},
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeat", type=int, default=20)
    ap.add_argument("--quick", action="store_true", help="tiny sizes, for a smoke run")
    ap.add_argument("--json", help="write the figures here")
    args = ap.parse_args(argv)
    sizes = [(60, 95), (235, 215)] if args.quick else [(60, 95), (235, 215), (270, 270), (5000, 5000)]
    repeat = 2 if args.quick else args.repeat
    rows = [stage_times(a, b, repeat, noise) for a, b in sizes for noise in (0.0, RADIAL_NOISE)]
    print("| vertices | input | features | detection | prior | cost | DP | align | match (default) | match (paper) |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(
            f"| {r['vertices'][0]}/{r['vertices'][1]} | {'noisy' if r['noise'] else 'smooth'} | "
            f"{r['features'][0]}/{r['features'][1]} | "
            f"{r['detection_ms']:.2f} | {r['prior_ms']:.2f} | {r['cost_ms']:.2f} | {r['dp_ms']:.2f} | "
            f"{r['align_ms']:.2f} | {r['match_total_ms']:.2f} | {r['match_paper_total_ms']:.2f} |"
        )
    ms = morph_speed(200 if args.quick else 1200, 50 if args.quick else 1000, repeat)
    print(
        f"\nmorph of {ms['vertices'][0]}/{ms['vertices'][1]} vertices ({ms['aligned_vertices']} aligned, "
        f"{ms['pairs']} pairs): set-up {ms['setup_ms']:.1f} ms; frames/s over {ms['frames']} frames: "
        + ", ".join(f"{k} {v:,.0f}" for k, v in ms["frames_per_second"].items())
    )
    sn = setup_smooth_noisy(400 if args.quick else 5000, repeat)
    print(
        f"set-up of {sn['vertices'][0]}/{sn['vertices'][1]} vertices, in turns: smooth {sn['smooth_ms']:.1f} ms, "
        f"noisy {sn['noisy_ms']:.1f} ms ({sn['noisy_over_smooth']:.2f} times the smooth)"
    )
    print("(times in ms, medians)")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"stages": rows, "morph": ms, "setup_smooth_noisy": sn}, fh, indent=1)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
