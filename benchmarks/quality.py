"""Quality of shapemorph's morphs next to the JavaScript peers'.

Two parts, both on the benchmark sets (``BENCH``, default ``benchmarks/data``):

1. **Correspondence error** on the ground-truth pairs ``BENCH/pairs/`` with the
   scorer of :mod:`correspondence_score`.  shapemorph is scored on its aligned
   contours (its frames at t = 0 and 1; the three interpolation methods share
   them, so only the matchers are listed).  The peers are scored on their
   frames at t = 0.001 and 0.999, because some return their raw inputs at the
   exact ends.
2. **Interpolation quality** on the real pairs ``BENCH/real/`` (outer
   contours, 101 frames at t = 0, 0.01, ..., 1), with the measures of the bench
   README (:mod:`quality_measures`): largest relative area deviation from
   ``A_ref(t) = ((1 - t) sqrt(A0) + t sqrt(A1))**2``; self-intersecting
   in-between frames (pairs whose inputs are simple); popping ratio; mean
   edge-length distortion.  Popping and edge-length distortion need aligned
   vertices in every frame: for the peers they are taken over their frames at
   t = 0.001, 0.01, ..., 0.99, 0.999.

Writes ``OUT/quality.md``, ``OUT/quality.json`` and ``OUT/filmstrip.png`` (a
filmstrip per method for a few real pairs, like Fig. 13 of Yang & Feng 2009;
self-intersecting frames drawn in red).

Usage::

    (cd benchmarks/peers && npm ci)      # once: the peers, pinned by package-lock.json
    python benchmarks/quality.py [--bench benchmarks/data] [--out benchmarks/results]
                                 [--quick] [--no-peers] [--figure-pairs NAME ...]

``--quick`` runs two ground-truth and two real pairs (a smoke run);
``--no-peers`` leaves the JavaScript peers out (they are left out anyway,
with a note, when ``benchmarks/peers/node_modules`` or ``node`` is missing).
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import correspondence_score as scorer
import shapemorph
from match_quality import uniform_baseline  # noqa: E402  (same folder)
from peer_runner import PEER_CONFIGS, peers_available, run_jobs
from quality_measures import area_deviation, edge_length_distortion, popping_ratio, self_intersecting
from machine import machine_info

HERE = Path(__file__).resolve().parent
TS = np.round(np.linspace(0.0, 1.0, 101), 10)
T_NEAR_ENDS = (0.001, 0.999)
# Peers' frames: the 101 display times plus the near-end times.
TS_PEER = np.unique(np.r_[TS, T_NEAR_ENDS])
# The correspondence sequence of a peer: its near-end frames replace the exact ends.
TS_PEER_ALIGNED = np.r_[T_NEAR_ENDS[0], TS[1:-1], T_NEAR_ENDS[1]]

SHAPEMORPH_MATCHERS = (
    ("shapemorph (default matcher)", "default"),
    ("shapemorph (paper matcher)", "paper"),
)
SHAPEMORPH_METHODS = (
    ("shapemorph default", dict()),
    ("shapemorph hierarchical", dict(method="hierarchical")),
    # The interpolation alone: the default scales each frame (by at most 25%) to the
    # reference size, which by construction removes most of the area deviation.
    ("shapemorph hierarchical, no size correction", dict(method="hierarchical", size_correction=None)),
    ("shapemorph intrinsic", dict(method="intrinsic")),
    ("shapemorph linear", dict(method="linear")),
    ("shapemorph hierarchical, paper matcher", dict(method="hierarchical", matcher="paper")),
    ("shapemorph hierarchical, paper matcher, no size correction",
     dict(method="hierarchical", matcher="paper", size_correction=None)),
)
# polymorph at its defaults rounds to integers: on the bench's coordinates (unit-size pairs,
# 20-unit icons) its frames collapse to a few points, so only precision 6 is measured here.
QUALITY_PEERS = tuple(c for c in PEER_CONFIGS if c.name != "polymorph")
# One pair each where shapemorph does well (rabbit), where every method fails (hand), and a map.
FIGURE_PAIRS = (
    "icon_rabbit_face_ph__icon_rabbit_mdi",
    "icon_hand_ok_mdi__icon_hand_open_mdi",
    "state_maine__state_maryland",
)
FIGURE_METHODS = (
    "shapemorph default",
    "shapemorph hierarchical",
    "shapemorph linear",
    "flubber",
    "GSAP MorphSVG",
    "polymorph (precision 6)",
    "d3-interpolate-path",
)


def outer_contour(path: Path) -> np.ndarray:
    """The outer (counter-clockwise) contour of a bench shape file; the largest if several."""
    contours = [np.asarray(c, float) for c in json.loads(path.read_text())["contours"]]

    def signed_area(c):
        x, y = c[:, 0], c[:, 1]
        return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))

    return max(contours, key=signed_area)


def _peer_jobs(configs, pairs, ts, tmp: Path, tag: str) -> list[dict]:
    jobs = []
    for c in configs:
        for name, (P, Q) in pairs.items():
            jobs.append(
                {
                    "label": f"{tag}/{c.name}/{name}",
                    "peer": c.peer,
                    "options": c.options(P, Q),
                    "source": P.tolist(),
                    "target": Q.tolist(),
                    "ts": [float(t) for t in ts],
                    "out": str(tmp / f"{tag}-{len(jobs)}.json"),
                }
            )
    return jobs


def _frames_of(job: dict) -> list[np.ndarray]:
    doc = json.loads(Path(job["out"]).read_text())
    return [np.asarray(f["contours"][0], float) for f in doc["frames"]]


# -- 1. correspondence on the ground-truth pairs ---------------------------------------------
def correspondence(bench: Path, names: list[str], use_peers: bool, tmp: Path) -> dict[str, dict[str, dict]]:
    pairs, truths = {}, {}
    for n in names:
        d = bench / "pairs" / n
        pairs[n] = (outer_contour(d / "source.json"), outer_contour(d / "target.json"))
        truths[n] = np.asarray(json.loads((d / "truth.json").read_text()), float)
    res: dict[str, dict[str, dict]] = {}
    for label, matcher in SHAPEMORPH_MATCHERS:
        res[label] = {}
        for n, (P, Q) in pairs.items():
            t0 = time.perf_counter()
            m = shapemorph.morph(P, Q, matcher=matcher)
            res[label][n] = {**scorer.score(P, Q, truths[n], m.source, m.target), "seconds": time.perf_counter() - t0}
    res["uniform arc length + best cyclic shift (shapemorph prior, no features)"] = {
        n: scorer.score(P, Q, truths[n], *uniform_baseline(P, Q)) for n, (P, Q) in pairs.items()
    }
    if use_peers:
        jobs = _peer_jobs(QUALITY_PEERS, pairs, T_NEAR_ENDS, tmp, "pairs")
        for job, out in zip(jobs, run_jobs(jobs)):
            _, cname, n = job["label"].split("/", 2)
            entry = res.setdefault(cname, {})
            if "error" in out:
                entry[n] = {"error": out["error"]}
                continue
            p, q = _frames_of(job)
            if p.shape != q.shape:
                entry[n] = {"error": f"frames at t = 0.001 and 0.999 differ in vertex count: {p.shape} vs {q.shape}"}
                continue
            P, Q = pairs[n]
            entry[n] = {**scorer.score(P, Q, truths[n], p, q), "seconds": out["setup_ms"] / 1e3}
    return res


# -- 2. interpolation quality on the real pairs ----------------------------------------------
def measure(frames: list[np.ndarray], ts: np.ndarray, aligned: np.ndarray, ts_aligned: np.ndarray, simple_inputs: bool) -> dict:
    """The bench measures of one morph (``frames`` at ``ts``; ``aligned`` the correspondence sequence)."""
    inner = [f for f, t in zip(frames, ts) if 0 < t < 1]
    crossing = self_intersecting(inner)
    return {
        "area_deviation": area_deviation(frames, ts),
        "self_intersecting_frames": int(crossing.sum()) if simple_inputs else None,
        "in_between_frames": len(inner),
        "popping": popping_ratio(aligned),
        "edge_length_distortion": edge_length_distortion(aligned, ts_aligned),
        "vertices": int(aligned.shape[1]),
    }


def interpolation(bench: Path, names: list[str], use_peers: bool, tmp: Path, keep: set[str]):
    pairs = {}
    for n in names:
        d = bench / "real" / n
        pairs[n] = (outer_contour(d / "source.json"), outer_contour(d / "target.json"))
    simple = {n: not self_intersecting([P, Q]).any() for n, (P, Q) in pairs.items()}
    res: dict[str, dict[str, dict]] = {}
    kept: dict[str, dict[str, list[np.ndarray]]] = {}
    for label, kw in SHAPEMORPH_METHODS:
        res[label] = {}
        for n, (P, Q) in pairs.items():
            t0 = time.perf_counter()
            F = shapemorph.morph(P, Q, **kw).frames(TS)
            dt = time.perf_counter() - t0
            res[label][n] = {**measure(list(F), TS, F, TS, simple[n]), "seconds": dt}
            if n in keep:
                kept.setdefault(label, {})[n] = list(F)
    if use_peers:
        jobs = _peer_jobs(QUALITY_PEERS, pairs, TS_PEER, tmp, "real")
        shown = np.isin(TS_PEER, TS)
        in_aligned = np.isin(TS_PEER, TS_PEER_ALIGNED)
        for job, out in zip(jobs, run_jobs(jobs)):
            _, cname, n = job["label"].split("/", 2)
            entry = res.setdefault(cname, {})
            if "error" in out:
                entry[n] = {"error": out["error"]}
                continue
            frames = _frames_of(job)
            shown_frames = [f for f, s in zip(frames, shown) if s]
            aligned = [f for f, s in zip(frames, in_aligned) if s]
            if len({f.shape for f in aligned}) != 1:
                entry[n] = {"error": "in-between frames differ in vertex count"}
                continue
            entry[n] = {
                **measure(shown_frames, TS, np.stack(aligned), TS_PEER_ALIGNED, simple[n]),
                "seconds": (out["setup_ms"] + out["frames_ms"]) / 1e3,
            }
            if n in keep:
                kept.setdefault(cname, {})[n] = shown_frames
    return res, kept, simple


# -- tables and figure ---------------------------------------------------------------------------
def _mean(xs):
    return float(np.mean(xs)) if xs else float("nan")


def correspondence_table(res: dict[str, dict[str, dict]]) -> str:
    lines = [
        "| method | aligned | posed | all | failed |",
        "|---|---|---|---|---|",
    ]
    for m, per in res.items():
        ok = {k: v for k, v in per.items() if "mean" in v}
        al = [v["mean"] for k, v in ok.items() if k.startswith("aligned")]
        po = [v["mean"] for k, v in ok.items() if k.startswith("posed")]
        n_al = sum(k.startswith("aligned") for k in per)
        n_po = sum(k.startswith("posed") for k in per)
        lines.append(
            f"| {m} | {_mean(al):.3f} ({n_al}) | {_mean(po):.3f} ({n_po}) | {_mean(al + po):.3f} | {len(per) - len(ok)} |"
        )
    return "\n".join(lines)


def interpolation_table(res: dict[str, dict[str, dict]]) -> str:
    lines = [
        "| method | area deviation median / p90 | self-intersecting in-between frames | popping median / max | edge-length distortion median | failed |",
        "|---|---|---|---|---|---|",
    ]
    for m, per in res.items():
        ok = [v for v in per.values() if "error" not in v]
        if not ok:
            lines.append(f"| {m} | – | – | – | – | {len(per)} |")
            continue
        area = np.array([v["area_deviation"] for v in ok])
        counted = [v for v in ok if v["self_intersecting_frames"] is not None]
        bad = sum(v["self_intersecting_frames"] for v in counted)
        total = sum(v["in_between_frames"] for v in counted)
        pop = np.array([v["popping"] for v in ok])
        edge = np.array([v["edge_length_distortion"] for v in ok])
        lines.append(
            f"| {m} | {np.median(area):.3f} / {np.percentile(area, 90):.3f} | {bad}/{total} "
            f"({sum(v['self_intersecting_frames'] > 0 for v in counted)} pairs) | "
            f"{np.median(pop):.1f} / {pop.max():.1f} | {np.median(edge):.3f} | {len(per) - len(ok)} |"
        )
    return "\n".join(lines)


def filmstrip(kept: dict[str, dict[str, list[np.ndarray]]], pairs: list[str], path: Path) -> bool:
    """A filmstrip per method (rows) for each pair (column groups) at t = 0, 0.25, ..., 1."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is missing: no figure", file=sys.stderr)
        return False
    methods = [m for m in FIGURE_METHODS if m in kept and all(p in kept[m] for p in pairs)]
    pairs = [p for p in pairs if all(p in kept[m] for m in methods)]
    if not methods or not pairs:
        return False
    cols = [0, 25, 50, 75, 100]
    fig, axes = plt.subplots(
        len(methods), len(pairs) * len(cols), figsize=(1.0 * len(pairs) * len(cols) + 1.6, 1.0 * len(methods) + 0.6),
        squeeze=False,
    )
    for pi, pair in enumerate(pairs):
        for mi, m in enumerate(methods):
            frames = kept[m][pair]
            crossing = self_intersecting([frames[k] for k in cols])
            for ci, k in enumerate(cols):
                ax = axes[mi, pi * len(cols) + ci]
                c = np.vstack([frames[k], frames[k][:1]])
                bad = bool(crossing[ci]) and 0 < k < 100
                ax.fill(c[:, 0], c[:, 1], color="#f4b6b6" if bad else "#c9d7ee", lw=0)
                ax.plot(c[:, 0], c[:, 1], color="#c0392b" if bad else "#1f3b73", lw=0.6)
                # Each frame fills its cell: some pairs differ tenfold in size.
                lo, hi = c.min(0), c.max(0)
                mid, half = 0.5 * (lo + hi), 0.54 * float((hi - lo).max())
                ax.set_xlim(mid[0] - half, mid[0] + half)
                ax.set_ylim(mid[1] - half, mid[1] + half)
                ax.set_aspect("equal")
                ax.set_xticks([])
                ax.set_yticks([])
                for s in ax.spines.values():
                    s.set_visible(False)
                if mi == 0:
                    ax.set_title(f"t = {k / 100:g}", fontsize=7)
                if ci == 0 and pi == 0:
                    ax.set_ylabel(m.replace("shapemorph ", "shapemorph\n").replace(" (", "\n("), fontsize=7, rotation=0, ha="right", va="center")
        fig.text((pi + 0.5) / len(pairs) * 0.9 + 0.1, 0.995, pair.replace("__", " → "), ha="center", va="top", fontsize=7)
    fig.subplots_adjust(left=0.1, right=0.995, top=0.9, bottom=0.01, wspace=0.05, hspace=0.1)
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return True


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--bench", type=Path, default=HERE / "data", help="benchmark sets (default: benchmarks/data)")
    ap.add_argument("--out", type=Path, default=HERE / "results", help="results folder")
    ap.add_argument("--quick", action="store_true", help="two pairs of each kind, for a smoke run")
    ap.add_argument("--no-peers", action="store_true", help="leave the JavaScript peers out")
    ap.add_argument("--figure-pairs", nargs="+", default=list(FIGURE_PAIRS))
    args = ap.parse_args(argv)
    if not (args.bench / "pairs").is_dir() or not (args.bench / "real").is_dir():
        print(f"no bench pairs under {args.bench}", file=sys.stderr)
        return 1
    use_peers = not args.no_peers
    if use_peers and (why := peers_available()):
        print(f"peers left out: {why}", file=sys.stderr)
        use_peers = False
    gt = sorted(p.name for p in (args.bench / "pairs").iterdir() if (p / "truth.json").exists())
    real = sorted(p.name for p in (args.bench / "real").iterdir() if (p / "source.json").exists())
    figure_pairs = [p for p in args.figure_pairs if p in real]
    if args.quick:
        gt = [next(p for p in gt if p.startswith("aligned")), next(p for p in gt if p.startswith("posed"))]
        real = sorted(set(real[:2]) | set(figure_pairs[:1]))
        figure_pairs = figure_pairs[:1]
    args.out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="shapemorph-quality-") as td:
        corr = correspondence(args.bench, gt, use_peers, Path(td))
        interp, kept, simple = interpolation(args.bench, real, use_peers, Path(td), set(figure_pairs))
    figure = args.out / "filmstrip.png"
    have_figure = filmstrip(kept, figure_pairs, figure)
    t_corr, t_interp = correspondence_table(corr), interpolation_table(interp)
    n_simple = sum(simple.values())
    md = [
        "## Correspondence error on the ground-truth pairs",
        "",
        f"Mean error of the scorer (`benchmarks/correspondence_score.py`) on `{args.bench.name}/pairs/`, lower is better "
        "(distance to the true image over the target's bounding-box diagonal, arc-length weighted); "
        "the number of pairs in brackets. shapemorph's three interpolation methods share the "
        "correspondence, so only its matchers are listed. Peers are scored on their frames at "
        "t = 0.001 / 0.999.",
        "",
        t_corr,
        "",
        "## Interpolation quality on the real pairs",
        "",
        f"{len(real)} pairs of outer contours, 101 frames each. Area deviation: max over t of "
        "|A(t) − A_ref(t)| / A_ref(t) with A_ref(t) = ((1 − t)√A0 + t√A1)². Self-intersecting "
        f"in-between frames (t = 0.01 … 0.99) are counted on the {n_simple} pairs whose inputs are simple "
        "(in brackets, how many pairs have one or more). Popping: largest frame-to-frame vertex step "
        "over the median step (a pop is > 10). Edge-length distortion: mean over edges and t of "
        "|ℓ_i(t) − lerp(ℓ_i(0), ℓ_i(1))| over the mean edge length at t.",
        "",
        t_interp,
        "",
    ]
    if have_figure:
        md += [f"![filmstrips]({figure.name})", "", f"`{figure.name}`: {', '.join(figure_pairs)}; each frame scaled to fit its cell; self-intersecting frames in red.", ""]
    peers_note = "; ".join(f"{c.name}: {c.note}" for c in QUALITY_PEERS) if use_peers else "peers left out"
    md += [f"Peer settings: {peers_note}.", "", f"Machine: {machine_info()['summary']}.", ""]
    (args.out / "quality.md").write_text("\n".join(md))
    (args.out / "quality.json").write_text(
        json.dumps(
            {
                "machine": machine_info(),
                "peers": [{"name": c.name, "peer": c.peer, "note": c.note} for c in QUALITY_PEERS] if use_peers else [],
                "quick": args.quick,
                "correspondence": corr,
                "interpolation": interp,
                "simple_inputs": simple,
                "figure": figure.name if have_figure else None,
                "seconds": time.perf_counter() - t0,
            },
            indent=1,
        )
    )
    print(t_corr, "", t_interp, sep="\n")
    print(f"\nwrote {args.out / 'quality.md'}, {args.out / 'quality.json'}" + (f", {figure}" if have_figure else ""))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
