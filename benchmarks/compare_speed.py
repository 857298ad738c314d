"""Speed of shapemorph next to the JavaScript peers, measured in one run.

For synthetic ring pairs of n and 0.95 n vertices (n = 50, 200, 1,000, 5,000):
blobby stars with 5 and 7 lobes, sampled unevenly, on a 500-unit canvas (the
size SVG libraries are tuned for), generated deterministically.  For each
pair, shapemorph (in this process) and every peer (in one Node process,
``peers/run_peer.mjs --serve``) are timed:

- **set-up**: shapemorph's ``morph()`` call (feature detection, matching,
  alignment, factorisation); a peer's interpolator construction (parsing,
  point insertion, rotation search);
- **frames/s**: 100 frames at t = linspace(0, 1, 100) -- ``Morph.frames`` for
  shapemorph, the interpolator called at each t for a peer (its cheapest
  output: point arrays for flubber, the raw path for GSAP, strings for
  polymorph and d3-interpolate-path).

Medians over ``--repeat`` runs (15), split into five rounds; each round warms
up and times shapemorph, then every peer (the Node process stays up between
rounds; each job warms up first), so that a slow spell of the shared machine
falls on both sides of a ratio rather than on one.  shapemorph is then timed
alone at 20,000 and 100,000 vertices, each size in a fresh subprocess that also reports its peak memory
(``ru_maxrss``, and the tracemalloc peak of the ``morph()`` call in a second,
untimed run).

Writes ``OUT/compare_speed.md`` and ``OUT/compare_speed.json`` with the tables
and the issue's targets.  ``--profile N`` prints a cProfile summary of
``morph()`` for an n = N pair instead.

Usage::

    (cd benchmarks/peers && npm ci)      # once: the peers, pinned by package-lock.json
    python benchmarks/compare_speed.py [--out benchmarks/results] [--quick] [--no-peers]
                                       [--repeat R] [--profile N]

The machine is shared and noisy: compare ratios measured in the same run.
"""

from __future__ import annotations

import argparse
import cProfile
import gc
import io
import json
import math
import pstats
import resource
import subprocess
import sys
import time
import tracemalloc
from pathlib import Path

import numpy as np

import shapemorph
from machine import machine_info
from noise import RADIAL_NOISE, radial_noise
from peer_runner import PEER_CONFIGS, PeerServer, peers_available

HERE = Path(__file__).resolve().parent
SIZES = (50, 200, 1000, 5000)
LARGE_SIZES = (20_000, 100_000)
QUICK_SIZES = (50, 200)
QUICK_LARGE_SIZES = (1000, 2000)
N_FRAMES = 100
TS = np.linspace(0.0, 1.0, N_FRAMES)
SHAPEMORPH = "shapemorph (hierarchical)"
METHODS = ("hierarchical", "intrinsic", "linear")
ROUNDS = 5  # rounds per size: shapemorph, then every peer, in each
WARMUP_S = 0.2  # untimed shapemorph runs at the start of a round
# Input kinds, as suffixes of the row names: smooth outlines, and the same with 1 % radial noise.
NOISY = ", noisy"
INPUTS = {"": 0.0, NOISY: RADIAL_NOISE}


def blobby_star(n: int, lobes: int, seed: int) -> np.ndarray:
    """A star with ``lobes`` rounded arms, ``n`` vertices at uneven spacing, counter-clockwise, y-up."""
    rng = np.random.default_rng(seed)
    # Uneven sampling: jittered parameters with a slowly varying density.
    u = (np.arange(n) + rng.uniform(-0.4, 0.4, n)) / n
    u = np.sort(np.mod(u + 0.08 * np.sin(2 * np.pi * u), 1.0))
    t = 2 * np.pi * u
    r = 1 + 0.3 * np.cos(lobes * t) + 0.08 * np.sin(3 * t + seed) + 0.2 * np.maximum(0, np.cos(lobes * t)) ** 8
    return np.c_[r * np.cos(t), r * np.sin(t)]


def synthetic_pair(n: int, noise: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Source (5 lobes, n vertices) and target (7 lobes, 0.95 n, turned 20 degrees, 0.8 the size).

    ``noise`` > 0 adds radial noise of that fraction of the radius (0.01: a traced map or scan).
    """
    P = 250 + 170 * blobby_star(n, 5, seed=n)
    a = np.deg2rad(20)
    R = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
    Q = 250 + 0.8 * 170 * blobby_star(max(8, round(0.95 * n)), 7, seed=n + 1) @ R.T
    if noise > 0:
        P, Q = radial_noise(P, noise, seed=n + 2), radial_noise(Q, noise, seed=n + 3)
    return P, Q


def _repeat_for(n: int, repeat: int | None) -> int:
    if repeat:
        return repeat
    # The machine is shared: enough runs, in enough rounds, that one slow spell does not
    # move the median.
    return 15


def _seconds(fn) -> float:
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


def _busy(fn, seconds: float) -> None:
    """Run ``fn`` untimed for ``seconds`` (at least once).

    After the process has waited for Node, this machine runs the next few
    milliseconds of work up to 1.5 times slower (measured: 14.2 ms against
    9.7 ms for the same set-up after a 50 ms pause); a warm-up of this
    length brings it back.
    """
    end = time.perf_counter() + seconds
    fn()
    while time.perf_counter() < end:
        fn()


def _rounds(repeat: int) -> list[int]:
    """Timed runs per round: ``repeat`` split into up to ``ROUNDS`` rounds of at least 3."""
    k = max(1, min(ROUNDS, repeat // 3))
    return [repeat // k + (1 if i < repeat % k else 0) for i in range(k)]


def compare_size(n: int, server: PeerServer | None, repeat: int, noise: float = 0.0) -> dict[str, dict]:
    """Set-up and frames/s at one size, shapemorph and the peers in turns.

    The ``repeat`` runs are split into rounds; each round warms up and times
    shapemorph (set-up, then 100 frames of each method), then every peer (in
    a Node process that stays up; each job warms up first).  Medians are over
    all rounds, so a slow spell of the shared machine falls on both sides of
    a ratio rather than on one.  ``noise``: see :func:`synthetic_pair`.
    """
    P, Q = synthetic_pair(n, noise)
    morphs = {method: shapemorph.morph(P, Q, method=method) for method in METHODS}
    jobs = [{"label": c.name, "peer": c.peer, "options": c.options(P, Q)} for c in PEER_CONFIGS] if server else []
    # Serialised once: as Python lists the points would be tens of thousands of objects for
    # the garbage collector to walk, inside shapemorph's timed runs.
    inputs = json.dumps({"source": P.tolist(), "target": Q.tolist(), "ts": TS.tolist()})[1:-1]
    setups: list[float] = []
    frames: dict[str, list[float]] = {method: [] for method in METHODS}
    peers: dict[str, dict] = {job["label"]: {"setup": [], "frames": []} for job in jobs}
    for k, runs in enumerate(_rounds(repeat)):
        gc.collect()  # what the peers' round left behind, not inside a timed run
        _busy(lambda: shapemorph.morph(P, Q), WARMUP_S)
        setups += [_seconds(lambda: shapemorph.morph(P, Q)) for _ in range(runs)]
        for method, mm in morphs.items():
            _busy(lambda: mm.frames(TS), WARMUP_S / 4)
            frames[method] += [_seconds(lambda: mm.frames(TS)) for _ in range(runs)]
        for job in jobs:
            got = peers[job["label"]]
            if "error" in got:
                continue
            # Warm-up by the job itself (repeat > 1); the frames as points only once, for their count.
            out = server.run({**job, "repeat": max(2, runs), "collect": k == 0}, inputs)
            if "error" in out:
                peers[job["label"]] = {"error": out["error"]}
                continue
            got["setup"] += out["setup_runs_ms"][:runs]
            got["frames"] += out["frames_runs_ms"][:runs]
            got.setdefault("vertices", out.get("vertices"))
    rows: dict[str, dict] = {}
    m = morphs["hierarchical"]
    for method in METHODS:
        name = SHAPEMORPH if method == "hierarchical" else f"shapemorph ({method})"
        rows[name] = {
            "setup_ms": 1e3 * float(np.median(setups)),
            "frames_per_s": N_FRAMES / float(np.median(frames[method])),
            "vertices": m.n_vertices,
            "runs": len(setups),
        }
    rows[SHAPEMORPH]["pairs"] = int(m.anchors.size)
    rows[SHAPEMORPH]["setup_runs_ms"] = [1e3 * s for s in setups]
    for label, got in peers.items():
        if "error" in got:
            rows[label] = {"error": got["error"]}
            continue
        rows[label] = {
            "setup_ms": float(np.median(got["setup"])),
            "frames_per_s": N_FRAMES / (float(np.median(got["frames"])) / 1e3),
            "vertices": got["vertices"],
            "runs": len(got["setup"]),
            "setup_runs_ms": got["setup"],
        }
    return rows


def compare(sizes, use_peers: bool, repeat: int | None) -> dict[str, dict[str, dict]]:
    """:func:`compare_size` for every size: ``rows[method][str(n)]``."""
    rows: dict[str, dict[str, dict]] = {}
    server = PeerServer() if use_peers else None
    try:
        for n in sizes:
            for kind, noise in INPUTS.items():
                for name, row in compare_size(n, server, _repeat_for(n, repeat), noise).items():
                    rows.setdefault(name + kind, {})[str(n)] = row
                done = "shapemorph and peers" if use_peers else "shapemorph"
                sm = rows[SHAPEMORPH + kind][str(n)]["setup_ms"]
                print(f"n = {n}{kind}: {done} done (shapemorph set-up {sm:.1f} ms)", file=sys.stderr, flush=True)
    finally:
        if server is not None:
            server.close()
    return rows


# -- shapemorph alone at large sizes, one subprocess per size ----------------------------------
def child(n: int, repeat: int) -> dict:
    """Run in a fresh interpreter: time ``morph()`` and 100 frames, then measure memory."""
    P, Q = synthetic_pair(n)
    base_kb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    setups = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        m = shapemorph.morph(P, Q)
        setups.append(time.perf_counter() - t0)
    setup_kb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    t0 = time.perf_counter()
    m.frames(TS)
    frames_s = time.perf_counter() - t0
    peak_kb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    del m
    tracemalloc.start()
    shapemorph.morph(P, Q)
    _, traced_peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    return {
        "n": n,
        "setup_s": float(np.median(setups)),
        "setup_runs_s": setups,
        "frames_per_s": N_FRAMES / frames_s,
        "peak_rss_mb": peak_kb / 1024,
        "peak_rss_setup_mb": setup_kb / 1024,
        "rss_before_morph_mb": base_kb / 1024,
        "morph_traced_peak_mb": traced_peak / 2**20,
    }


def large(sizes, repeat: int) -> dict[str, dict]:
    out = {}
    for n in sizes:
        proc = subprocess.run(
            [sys.executable, str(Path(__file__).resolve()), "--child", str(n), "--repeat", str(repeat)],
            capture_output=True,
            text=True,
            cwd=HERE,
        )
        if proc.returncode:
            out[str(n)] = {"error": proc.stderr.strip()[-1000:]}
        else:
            out[str(n)] = json.loads(proc.stdout.strip().splitlines()[-1])
        print(f"n = {n}: {out[str(n)]}", file=sys.stderr, flush=True)
    return out


def profile(n: int, top: int = 25, noise: float = 0.0) -> str:
    P, Q = synthetic_pair(n, noise)
    shapemorph.morph(P, Q)
    pr = cProfile.Profile()
    pr.enable()
    shapemorph.morph(P, Q)
    pr.disable()
    s = io.StringIO()
    st = pstats.Stats(pr, stream=s)
    st.sort_stats("cumulative").print_stats(top)
    st.sort_stats("tottime").print_stats(top)
    return s.getvalue()


# -- tables and targets ------------------------------------------------------------------------
def _fmt_ms(v: float) -> str:
    return f"{v:,.0f}" if v >= 100 else f"{v:.1f}" if v >= 1 else f"{v:.2f}"


def tables(rows: dict[str, dict[str, dict]], sizes) -> str:
    """The set-up table (smooth / noisy inputs side by side) and the frames/s table (smooth inputs)."""
    head = "| method | " + " | ".join(f"{n:,}" for n in sizes) + " |"
    sep = "|---|" + "---|" * len(sizes)
    setup = ["Set-up, ms (median; lower is better), by vertices, smooth / noisy input:", "", head, sep]
    fps = ["Frames per second over 100 frames (higher is better), by vertices:", "", head, sep]

    def cell(name, n, fmt):
        r = rows.get(name, {}).get(str(n))
        return "–" if r is None or "error" in r else fmt(r)

    for name in rows:
        if name.endswith(NOISY):
            continue
        if not name.startswith("shapemorph (") or name == SHAPEMORPH:
            cells = [
                cell(name, n, lambda r: _fmt_ms(r["setup_ms"])) + " / " + cell(name + NOISY, n, lambda r: _fmt_ms(r["setup_ms"]))
                for n in sizes
            ]
            setup.append(f"| {name} | " + " | ".join(cells) + " |")
        cells = [cell(name, n, lambda r: f"{r['frames_per_s']:,.0f} ({round(r['vertices']):,} v)") for n in sizes]
        fps.append(f"| {name} | " + " | ".join(cells) + " |")
    fps.append("")
    fps.append("In brackets: vertices per frame (a library may add points).")
    return "\n".join(setup + [""] + fps)


def large_table(big: dict[str, dict], rows: dict[str, dict[str, dict]]) -> str:
    lines = [
        "| vertices | set-up, s | frames/s (100 frames) | peak RSS after set-up, MB | peak RSS after 100 frames, MB | RSS before, MB | traced peak of morph(), MB |",
        "|---|---|---|---|---|---|---|",
    ]
    for n, r in big.items():
        if "error" in r:
            lines.append(f"| {int(n):,} | failed | | | | | |")
            continue
        lines.append(
            f"| {int(n):,} | {r['setup_s']:.2f} | {r['frames_per_s']:,.1f} | {r['peak_rss_setup_mb']:,.0f} | "
            f"{r['peak_rss_mb']:,.0f} | {r['rss_before_morph_mb']:,.0f} | {r['morph_traced_peak_mb']:,.0f} |"
        )
    return "\n".join(lines)


def growth(rows: dict[str, dict[str, dict]], big: dict[str, dict]) -> list[dict]:
    """Set-up time between consecutive sizes, next to what n log n growth would give."""
    pts = [(int(n), r["setup_ms"] / 1e3) for n, r in rows.get(SHAPEMORPH, {}).items() if "error" not in r and int(n) >= 1000]
    pts += [(int(n), r["setup_s"]) for n, r in big.items() if "error" not in r]
    pts = sorted(set(pts))
    out = []
    for (n0, t0), (n1, t1) in zip(pts, pts[1:]):
        nlogn = (n1 * math.log(n1)) / (n0 * math.log(n0))
        out.append(
            {
                "from": n0,
                "to": n1,
                "time_ratio": t1 / t0,
                "nlogn_ratio": nlogn,
                "exponent": math.log(t1 / t0) / math.log(n1 / n0),
                "within_nlogn": t1 / t0 <= nlogn * 1.15,  # 15% allowance for timing noise
            }
        )
    return out


def targets(rows, big, grow, sizes, large_sizes) -> list[dict]:
    def get(name, n, key):
        r = rows.get(name, {}).get(str(n))
        return None if r is None or "error" in r else r[key]

    out = []
    n_set, n_fps = (5000, 1000) if 5000 in sizes else (max(sizes), max(sizes))
    for kind in INPUTS:
        sm_setup = get(SHAPEMORPH + kind, n_set, "setup_ms")
        for peer in ("flubber", "GSAP MorphSVG"):
            p = get(peer + kind, n_set, "setup_ms")
            if sm_setup is not None and p is not None:
                out.append({"target": f"set-up at {n_set:,} vertices{' (noisy input)' if kind else ''} <= 1/10 of {peer}'s",
                            "shapemorph": sm_setup, "peer": p, "ratio": sm_setup / p, "met": sm_setup <= p / 10})
    sm_fps, fl_fps = get(SHAPEMORPH, n_fps, "frames_per_s"), get("flubber", n_fps, "frames_per_s")
    if sm_fps is not None and fl_fps is not None:
        out.append({"target": f"frames/s at {n_fps:,} vertices >= 2x flubber's", "shapemorph": sm_fps, "peer": fl_fps,
                    "ratio": sm_fps / fl_fps, "met": sm_fps >= 2 * fl_fps})
    nb = str(max(large_sizes))
    if nb in big and "error" not in big[nb]:
        b = big[nb]
        out.append({"target": f"{int(nb):,}-vertex set-up <= 2 s, s", "shapemorph": b["setup_s"], "met": b["setup_s"] <= 2})
        out.append({"target": f"{int(nb):,}-vertex peak memory (RSS, set-up) <= 1 GB, MB", "shapemorph": b["peak_rss_setup_mb"],
                    "met": b["peak_rss_setup_mb"] <= 1024})
        out.append({"target": f"{int(nb):,}-vertex peak memory (RSS, set-up + 100 frames at once) <= 1 GB, MB",
                    "shapemorph": b["peak_rss_mb"], "met": b["peak_rss_mb"] <= 1024})
    if grow:
        out.append({"target": "set-up grows no faster than n log n", "steps": grow, "met": all(g["within_nlogn"] for g in grow)})
    return out


def targets_text(tg: list[dict]) -> str:
    lines = []
    for t in tg:
        mark = "met" if t["met"] else "**missed**"
        if "ratio" in t:
            lines.append(f"- {t['target']}: {t['shapemorph']:,.1f} vs {t['peer']:,.1f} (ratio {t['ratio']:.3g}) -- {mark}")
        elif "steps" in t:
            steps = "; ".join(
                f"{g['from']:,}→{g['to']:,}: ×{g['time_ratio']:.2f} (n log n ×{g['nlogn_ratio']:.2f})" for g in t["steps"]
            )
            lines.append(f"- {t['target']}: {steps} -- {mark}")
        else:
            lines.append(f"- {t['target']}: {t['shapemorph']:,.2f} -- {mark}")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", type=Path, default=HERE / "results", help="results folder")
    ap.add_argument("--quick", action="store_true", help="tiny sizes, for a smoke run")
    ap.add_argument("--no-peers", action="store_true", help="leave the JavaScript peers out")
    ap.add_argument("--repeat", type=int, help="timed runs per measurement (default by size)")
    ap.add_argument("--profile", type=int, metavar="N", help="print a cProfile summary of morph() at n = N and stop")
    ap.add_argument("--noisy", action="store_true", help="with --profile: the pair with 1%% radial noise")
    ap.add_argument("--child", type=int, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.child:
        print(json.dumps(child(args.child, args.repeat or 1)))
        return 0
    if args.profile:
        print(profile(args.profile, noise=INPUTS[NOISY] if args.noisy else 0.0))
        return 0
    use_peers = not args.no_peers
    if use_peers and (why := peers_available()):
        print(f"peers left out: {why}", file=sys.stderr)
        use_peers = False
    sizes = QUICK_SIZES if args.quick else SIZES
    large_sizes = QUICK_LARGE_SIZES if args.quick else LARGE_SIZES
    repeat = 1 if args.quick and not args.repeat else args.repeat
    t0 = time.perf_counter()
    rows = compare(sizes, use_peers, repeat)
    big = large(large_sizes, repeat=1 if args.quick else 5)
    grow = growth(rows, big)
    tg = targets(rows, big, grow, sizes, large_sizes)
    t_small, t_large, t_tg = tables(rows, sizes), large_table(big, rows), targets_text(tg)
    info = machine_info()
    peers_note = "; ".join(f"{c.name}: {c.note}" for c in PEER_CONFIGS) if use_peers else "peers left out"
    md = "\n".join(
        [
            "## Speed next to the peers",
            "",
            "Synthetic pairs of n / 0.95 n vertices (blobby stars with 5 and 7 lobes, uneven sampling, "
            "500-unit canvas), smooth and with 1 % radial noise (a traced map or scan), all measured in one run. Set-up: shapemorph's `morph()` (detection, "
            "matching, alignment, factorisation) or a peer's interpolator construction. Frames/s: 100 "
            "frames; shapemorph's methods differ only here.",
            "",
            t_small,
            "",
            "## shapemorph alone at large sizes",
            "",
            "One fresh process per size (default hierarchical method); set-up median of the runs. "
            "Peak RSS is the whole process's (interpreter and imports included: see \"RSS before\"); "
            "100 frames of n + 0.95 n vertices are themselves 100 × 1.95 n × 16 bytes.",
            "",
            t_large,
            "",
            "## Targets (issue 6)",
            "",
            t_tg,
            "",
            f"Peer settings: {peers_note}.",
            "",
            f"Machine: {info['summary']}.",
            "",
        ]
    )
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "compare_speed.md").write_text(md)
    (args.out / "compare_speed.json").write_text(
        json.dumps(
            {
                "machine": info,
                "quick": args.quick,
                "frames": N_FRAMES,
                "sizes": list(sizes),
                "rows": rows,
                "large": big,
                "growth": grow,
                "targets": tg,
                "seconds": time.perf_counter() - t0,
            },
            indent=1,
        )
    )
    print(md)
    print(f"wrote {args.out / 'compare_speed.md'}, {args.out / 'compare_speed.json'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
