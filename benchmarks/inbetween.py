"""In-between quality of shapemorph and its JavaScript peers: what a viewer sees between the ends.

Methods: shapemorph's default morph, shapemorph's linear blend of its own
correspondence (``method="linear"``), flubber and GSAP MorphSVG at their
defaults (``peers/run_peer.mjs``).  Outer contours only (contour 0 of each
file).  The measures are those of :mod:`shapemorph.measures`.

Real pairs (``BENCH/real``; two different outlines, no truth), 41 frames at
t = 0, 0.025, ..., 1:

- **spin**: how far the least-squares rotation of a frame onto frame 0 leaves
  the range between 0 and the pair's expected turn (0, or the angle in
  ``BENCH/real/rotated.json`` for the pairs whose target is a rotated
  drawing); undefined where a method changes its vertex count between frames;
- **overshoot**: largest relative excess of a frame's total absolute turning
  over the blend of the ends' (wobbles, kinks and curls neither end has);
- **self-crossing**: in-between frames whose outline crosses itself;
- **jerk ratio**: the largest vertex speed between two frames over that
  vertex's median speed (1 for an evenly paced morph; undefined where the
  vertex count changes).

Articulated pairs (``BENCH/artic``; parts swung about a joint plus a global
similarity, the true in-betweens at t = 0.25, 0.5, 0.75), frames at t = 0,
0.25, 0.5, 0.75, 1:

- **iou_err** = 1 - IoU(frame, true in-between), mean over the three t (a
  self-crossing frame is repaired by shapely's ``make_valid`` for its area);
- **curve_err**: symmetric mean closest-point distance between the frame's
  outline and the truth's (each resampled to 2,000 points by arc length),
  over the truth's bounding-box diagonal, mean over the three t;
- **self-crossing** of those three frames.

Writes ``OUT/inbetween.md``, ``OUT/inbetween.json`` and
``OUT/inbetween_worst.png``: 7 frames of each method's worst real pair, the
pair with the most self-crossing in-between frames, ties broken by the larger
overshoot.  ``--frames-json DIR`` also writes each method's frames of every
real pair to ``DIR/<method>.json`` (``{"pair": [frame, ...]}``, outer contour,
41 evenly spaced t), the input of a blind side-by-side review.

Usage (needs shapely; the peers install from the lockfile, Node >= 18)::

    (cd benchmarks/peers && npm ci)
    python benchmarks/inbetween.py [--bench benchmarks/data] [--out benchmarks/results]
                                   [--frames-json DIR] [--quick] [--no-peers]

``--quick`` runs two real and two articulated pairs (a smoke run).
"""

from __future__ import annotations

import argparse
import json
import re
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import shapemorph
from machine import machine_info
from peer_runner import PEER_CONFIGS, peers_available, run_jobs
from shapemorph import measures

HERE = Path(__file__).resolve().parent
N_FRAMES = 41
FILM_FRAMES = 7
SHAPEMORPH_METHODS = (
    ("shapemorph default", {}),
    ("shapemorph hierarchical", {"method": "hierarchical"}),
    ("shapemorph linear", {"method": "linear"}),
)
PEERS = tuple(c for c in PEER_CONFIGS if c.name in ("flubber", "GSAP MorphSVG"))
DENSE = 2000  # points per outline for curve_err


# ----------------------------------------------------------------------------- inputs
def outer(path: Path) -> np.ndarray:
    """Contour 0 of a shape file: the outer contour in the benchmark sets."""
    return np.asarray(json.loads(Path(path).read_text())["contours"][0], dtype=np.float64)


def pair_dirs(root: Path) -> list[Path]:
    return sorted(p for p in Path(root).iterdir() if (p / "source.json").exists()) if Path(root).is_dir() else []


def _distinct(F: np.ndarray) -> np.ndarray:
    """A closed outline without points that repeat the previous one (1e-12 of its diagonal)."""
    F = np.asarray(F, dtype=np.float64)
    tol = 1e-12 * float(np.hypot(*np.ptp(F, axis=0)))
    keep = np.hypot(*(F - np.roll(F, 1, axis=0)).T) > tol
    return F[keep] if keep.sum() >= 3 else F


# ----------------------------------------------------------------------------- articulated measures
def _area(F: np.ndarray):
    """The region a closed outline fills; a self-crossing one repaired by make_valid."""
    import shapely
    from shapely.geometry import Polygon

    poly = Polygon(F)
    if poly.is_valid:
        return poly
    fixed = shapely.make_valid(poly)
    parts = [g for g in getattr(fixed, "geoms", [fixed]) if g.geom_type in ("Polygon", "MultiPolygon")]
    return shapely.union_all(parts) if parts else Polygon()


def iou_err(F: np.ndarray, G: np.ndarray) -> float:
    """1 - IoU of the regions of outline ``F`` and of the true outline ``G``."""
    a, b = _area(_distinct(F)), _area(np.asarray(G, dtype=np.float64))
    union = a.union(b).area
    return 1.0 - (a.intersection(b).area / union if union > 0 else 0.0)


def _resample(P: np.ndarray, n: int) -> np.ndarray:
    ring = np.vstack([P, P[:1]])
    s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(ring, axis=0).T))])
    u = np.linspace(0.0, s[-1], n, endpoint=False)
    return np.column_stack([np.interp(u, s, ring[:, 0]), np.interp(u, s, ring[:, 1])])


def _to_polyline(X: np.ndarray, B: np.ndarray, k: int = 4) -> np.ndarray:
    """Distance from each point of ``X`` to the closed polyline ``B`` (edges at its k nearest vertices)."""
    from scipy.spatial import cKDTree

    near = cKDTree(B).query(X, k=k)[1]
    best = np.full(len(X), np.inf)
    for j in near.T:
        for a in (j - 1, j):
            A, E = B[a % len(B)], B[(a + 1) % len(B)] - B[a % len(B)]
            s = np.clip(((X - A) * E).sum(1) / np.maximum((E * E).sum(1), np.finfo(float).tiny), 0.0, 1.0)
            best = np.minimum(best, np.hypot(*(X - A - s[:, None] * E).T))
    return best


def curve_err(F: np.ndarray, G: np.ndarray) -> float:
    """Symmetric mean closest-point distance of two outlines over the bounding-box diagonal of ``G``."""
    G = np.asarray(G, dtype=np.float64)
    a, b = _resample(_distinct(F), DENSE), _resample(G, DENSE)
    return float(0.5 * (_to_polyline(a, b).mean() + _to_polyline(b, a).mean()) / np.hypot(*np.ptp(G, axis=0)))


# ----------------------------------------------------------------------------- per pair
def real_figures(frames: list[np.ndarray], ts: np.ndarray, expected_turn_deg: float) -> dict:
    """The real-pair measures of one morph; spin and jerk are None where the vertex count changes."""
    counts = {len(f) for f in frames}
    fig = {"vertices_min": min(counts), "vertices_max": max(counts)}
    if len(counts) == 1:
        r = measures.report(np.stack(frames), ts, expected_turn_deg=expected_turn_deg)
        fig.update(spin_deg=r.spin_deg, overshoot=r.overshoot, self_crossing=r.n_crossing, jerk_ratio=r.jerk_ratio,
                   crossing=r.crossing.tolist())
    else:
        crossing = measures.crossing_frames(frames)
        fig.update(spin_deg=None, overshoot=float(measures.turning_excess(frames, ts)[1:-1].max()),
                   self_crossing=int(crossing[1:-1].sum()), jerk_ratio=None, crossing=crossing.tolist())
    return fig


def artic_figures(frames: list[np.ndarray], truth: dict) -> dict:
    inner, G = frames[1:-1], [np.asarray(g, dtype=np.float64) for g in truth["polygons"]]
    return {
        "iou_err": float(np.mean([iou_err(f, g) for f, g in zip(inner, G)])),
        "curve_err": float(np.mean([curve_err(f, g) for f, g in zip(inner, G)])),
        "self_crossing": int(measures.crossing_frames(frames)[1:-1].sum()),
    }


# ----------------------------------------------------------------------------- running the methods
def _shapemorph_frames(kwargs: dict, S: np.ndarray, T: np.ndarray, ts: np.ndarray) -> list[np.ndarray]:
    return list(shapemorph.morph(S, T, **kwargs).frames(ts))


def run_all(real: list[Path], artic: list[Path], use_peers: bool, tmp: Path):
    """Frames of every method on every pair: ``{method: {("real" | "artic", pair): frames or error}}``."""
    ts_real = np.linspace(0.0, 1.0, N_FRAMES)
    inputs = {("real", p.name): (outer(p / "source.json"), outer(p / "target.json"), ts_real) for p in real}
    for p in artic:
        truth = json.loads((p / "truth.json").read_text())
        inputs[("artic", p.name)] = (outer(p / "source.json"), outer(p / "target.json"),
                                     np.array([0.0, *truth["t"], 1.0]))
    out: dict[str, dict] = {}
    for name, kw in SHAPEMORPH_METHODS:
        out[name] = {}
        for key, (S, T, ts) in inputs.items():
            try:
                out[name][key] = _shapemorph_frames(kw, S, T, ts)
            except shapemorph.ShapemorphError as exc:
                out[name][key] = f"{type(exc).__name__}: {exc}"
    if use_peers:
        jobs, keys = [], []
        for c in PEERS:
            for key, (S, T, ts) in inputs.items():
                jobs.append({"label": f"{c.name}/{key[0]}/{key[1]}", "peer": c.peer, "options": c.options(S, T),
                             "source": S.tolist(), "target": T.tolist(), "ts": ts.tolist(),
                             "out": str(tmp / f"job{len(jobs)}.json")})
                keys.append((c.name, key))
        for job, (cname, key), res in zip(jobs, keys, run_jobs(jobs)):
            if "error" in res:
                out.setdefault(cname, {})[key] = res["error"]
                continue
            doc = json.loads(Path(job["out"]).read_text())
            out.setdefault(cname, {})[key] = [np.asarray(f["contours"][0], dtype=np.float64) for f in doc["frames"]]
    return out, inputs


def measure_all(frames: dict, inputs: dict, real_dir: Path, artic_dir: Path) -> dict:
    rotated_file = real_dir / "rotated.json"
    rotated = json.loads(rotated_file.read_text()) if rotated_file.exists() else {}
    res: dict[str, dict] = {}
    for method, per in frames.items():
        res[method] = {"real": {}, "artic": {}}
        for (kind, pair), F in per.items():
            if isinstance(F, str):
                res[method][kind][pair] = {"error": F}
            elif kind == "real":
                res[method][kind][pair] = real_figures(F, inputs[(kind, pair)][2], float(rotated.get(pair, 0.0)))
            else:
                truth = json.loads((artic_dir / pair / "truth.json").read_text())
                res[method][kind][pair] = artic_figures(F, truth)
    return res


# ----------------------------------------------------------------------------- summary
def _ok(per: dict) -> dict:
    return {k: v for k, v in per.items() if "error" not in v}


def summarise(res: dict) -> dict:
    """Per method: the figures of the table."""
    out = {}
    for method, r in res.items():
        real, art = _ok(r["real"]), _ok(r["artic"])
        spins = np.array([v["spin_deg"] for v in real.values() if v["spin_deg"] is not None])
        jerks = np.array([v["jerk_ratio"] for v in real.values() if v["jerk_ratio"] is not None])
        over = np.array([v["overshoot"] for v in real.values()])
        iou = np.array([v["iou_err"] for v in art.values()])
        crv = np.array([v["curve_err"] for v in art.values()])

        def q(x, p):
            return float(np.quantile(x, p)) if x.size else None

        out[method] = {
            "real_pairs": len(real),
            "real_failed": len(r["real"]) - len(real),
            "spin_defined": int(spins.size),
            "spin_over_30": int((spins > 30).sum()),
            "spin_over_15": int((spins > 15).sum()),
            "spin_max": float(spins.max()) if spins.size else None,
            "overshoot_median": q(over, 0.5),
            "overshoot_p90": q(over, 0.9),
            "self_crossing": int(sum(v["self_crossing"] for v in real.values())),
            "inbetween_frames": (N_FRAMES - 2) * len(real),
            "self_crossing_pairs": int(sum(v["self_crossing"] > 0 for v in real.values())),
            "jerk_median": q(jerks, 0.5),
            "jerk_max": float(jerks.max()) if jerks.size else None,
            "artic_pairs": len(art),
            "artic_failed": len(r["artic"]) - len(art),
            "iou_err_mean": float(iou.mean()) if iou.size else None,
            "iou_err_median": q(iou, 0.5),
            "iou_err_p90": q(iou, 0.9),
            "curve_err_mean": float(crv.mean()) if crv.size else None,
            "curve_err_median": q(crv, 0.5),
            "artic_self_crossing": int(sum(v["self_crossing"] for v in art.values())),
            "artic_inbetween_frames": 3 * len(art),
        }
    return out


def _f(x, fmt):
    return "–" if x is None else format(x, fmt)


def table(summary: dict) -> str:
    n_real = max((s["real_pairs"] + s["real_failed"] for s in summary.values()), default=0)
    lines = [
        f"| method | real: pairs spinning > 30° (> 15°) of {n_real} | real: overshoot median / p90 "
        "| real: self-crossing frames | real: jerk ratio median / max "
        "| artic: iou_err mean / median / p90 | artic: curve_err mean / median | artic: self-crossing | failed |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for m, s in summary.items():
        undefined = s["real_pairs"] - s["spin_defined"]
        spin = f"{s['spin_over_30']} ({s['spin_over_15']})" + (f", undefined on {undefined}" if undefined else "")
        lines.append(
            f"| {m} | {spin} | {_f(s['overshoot_median'], '.2f')} / {_f(s['overshoot_p90'], '.2f')} "
            f"| {s['self_crossing']}/{s['inbetween_frames']} ({s['self_crossing_pairs']} pairs) "
            f"| {_f(s['jerk_median'], '.2f')} / {_f(s['jerk_max'], '.2f')} "
            f"| {_f(s['iou_err_mean'], '.3f')} / {_f(s['iou_err_median'], '.3f')} / {_f(s['iou_err_p90'], '.3f')} "
            f"| {_f(s['curve_err_mean'], '.4f')} / {_f(s['curve_err_median'], '.4f')} "
            f"| {s['artic_self_crossing']}/{s['artic_inbetween_frames']} | {s['real_failed'] + s['artic_failed']} |"
        )
    return "\n".join(lines)


def worst_pair(per_real: dict) -> str | None:
    """The pair with the most self-crossing in-between frames, ties broken by the larger overshoot."""
    ok = _ok(per_real)
    return max(ok, key=lambda k: (ok[k]["self_crossing"], ok[k]["overshoot"])) if ok else None


def filmstrips(frames: dict, res: dict, path: Path) -> dict[str, str] | None:
    """One row of 7 frames per method, its worst real pair; self-crossing frames in red."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is missing: no figure", file=sys.stderr)
        return None
    rows = {m: worst_pair(r["real"]) for m, r in res.items()}
    rows = {m: p for m, p in rows.items() if p is not None}
    if not rows:
        return None
    fig, axes = plt.subplots(len(rows), FILM_FRAMES, figsize=(1.3 * FILM_FRAMES + 1.8, 1.5 * len(rows) + 0.3),
                             squeeze=False)
    pick = np.linspace(0, N_FRAMES - 1, FILM_FRAMES).round().astype(int)
    for r, (m, pair) in enumerate(rows.items()):
        F = frames[m][("real", pair)]
        crossing = res[m]["real"][pair]["crossing"]
        for c, k in enumerate(pick):
            ax = axes[r, c]
            ring = np.vstack([F[k], F[k][:1]])
            bad = bool(crossing[k]) and 0 < k < N_FRAMES - 1
            ax.fill(ring[:, 0], ring[:, 1], color="#f4b6b6" if bad else "#c9d7ee", lw=0)
            ax.plot(ring[:, 0], ring[:, 1], color="#c0392b" if bad else "#1f3b73", lw=0.6)
            lo, hi = ring.min(0), ring.max(0)
            mid, half = 0.5 * (lo + hi), 0.54 * float((hi - lo).max())
            ax.set_xlim(mid[0] - half, mid[0] + half)
            ax.set_ylim(mid[1] - half, mid[1] + half)
            ax.set_aspect("equal")
            ax.set_xticks([])
            ax.set_yticks([])
            for s in ax.spines.values():
                s.set_visible(False)
            if r == 0:
                ax.set_title(f"t = {k / (N_FRAMES - 1):.2f}", fontsize=7)
        v = res[m]["real"][pair]
        label = "\n".join([m, *pair.split("__"), f"{v['self_crossing']} crossing, overshoot {v['overshoot']:.2f}"])
        axes[r, 0].set_ylabel(label, fontsize=6, rotation=0, ha="right", va="center")
    fig.subplots_adjust(left=0.2, right=0.995, top=0.93, bottom=0.01, wspace=0.05, hspace=0.15)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return rows


def _slug(name: str) -> str:
    return re.sub(r"[^a-z0-9]+", "-", name.lower()).strip("-")


def write_frames_json(frames: dict, folder: Path) -> list[Path]:
    """Each method's real-pair frames as ``{"pair": [frame, ...]}`` in ``folder/<method>.json``."""
    folder.mkdir(parents=True, exist_ok=True)
    written = []
    for m, per in frames.items():
        doc = {pair: [f.tolist() for f in F] for (kind, pair), F in per.items() if kind == "real" and not isinstance(F, str)}
        path = folder / f"{_slug(m)}.json"
        path.write_text(json.dumps(doc))
        written.append(path)
    return written


# ----------------------------------------------------------------------------- main
def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--bench", type=Path, default=HERE / "data", help="benchmark sets (default: benchmarks/data)")
    ap.add_argument("--out", type=Path, default=HERE / "results", help="results folder")
    ap.add_argument("--frames-json", type=Path, help="also write each method's real-pair frames here")
    ap.add_argument("--quick", action="store_true", help="two real and two articulated pairs, for a smoke run")
    ap.add_argument("--no-peers", action="store_true", help="leave the JavaScript peers out")
    args = ap.parse_args(argv)
    real_dir, artic_dir = args.bench / "real", args.bench / "artic"
    real, artic = pair_dirs(real_dir), pair_dirs(artic_dir)
    if not real or not artic:
        print(f"no real or articulated pairs under {args.bench}", file=sys.stderr)
        return 1
    if args.quick:
        real, artic = real[:2], artic[:2]
    use_peers = not args.no_peers
    if use_peers and (why := peers_available()):
        print(f"peers left out: {why}", file=sys.stderr)
        use_peers = False
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="shapemorph-inbetween-") as td:
        frames, inputs = run_all(real, artic, use_peers, Path(td))
    res = measure_all(frames, inputs, real_dir, artic_dir)
    summary = summarise(res)
    args.out.mkdir(parents=True, exist_ok=True)
    figure = args.out / "inbetween_worst.png"
    worst = filmstrips(frames, res, figure)
    tab = table(summary)
    peers_note = "; ".join(f"{c.name}: {c.note}" for c in PEERS) if use_peers else "peers left out"
    md = [
        "## In-between quality",
        "",
        f"{len(real)} real pairs (outer contours, {N_FRAMES} frames each) and {len(artic)} articulated pairs "
        f"(frames at t = 0.25, 0.5, 0.75 against the true in-betweens) of `{args.bench.name}/`; measures of "
        "`shapemorph.measures`, run by `benchmarks/inbetween.py`. Spin: degrees by which the least-squares "
        "rotation of a frame onto frame 0 leaves [0, expected turn] (the expected turns of `real/rotated.json`; "
        "undefined where a method changes its vertex count between frames). Overshoot: largest relative excess "
        "of a frame's total absolute turning over (1 − t)·TAT(0) + t·TAT(1). Self-crossing: in-between frames "
        "whose outline crosses itself (in brackets, the pairs with any). Jerk ratio: largest vertex speed between "
        "two frames over that vertex's median speed (1 when evenly paced). iou_err = 1 − IoU(frame, truth); "
        "curve_err: symmetric mean closest-point distance over the truth's diagonal; both the mean over the "
        "three t, then mean / median / p90 over pairs.",
        "",
        tab,
        "",
    ]
    if worst:
        md += [f"![worst pairs]({figure.name})", "",
               f"`{figure.name}`: {FILM_FRAMES} frames of each method's worst real pair — the pair with the most "
               "self-crossing in-between frames, ties broken by the larger overshoot (self-crossing frames in red; "
               "each frame scaled to its cell): "
               + "; ".join(f"{m}: {p}" for m, p in worst.items()) + ".", ""]
    md += [f"Peer settings: {peers_note}.", "", f"Machine: {machine_info()['summary']}.", ""]
    (args.out / "inbetween.md").write_text("\n".join(md))
    for per in res.values():
        for kind in per.values():
            for v in kind.values():
                v.pop("crossing", None)
    (args.out / "inbetween.json").write_text(json.dumps({
        "machine": machine_info(),
        "quick": args.quick,
        "frames_per_real_pair": N_FRAMES,
        "peers": [{"name": c.name, "peer": c.peer, "note": c.note} for c in PEERS] if use_peers else [],
        "summary": summary,
        "worst_pairs": worst or {},
        "pairs": res,
        "seconds": time.perf_counter() - t0,
    }, indent=1))
    print(tab)
    written = [args.out / "inbetween.md", args.out / "inbetween.json"] + ([figure] if worst else [])
    if args.frames_json:
        written += write_frames_json(frames, args.frames_json)
    print("\nwrote " + ", ".join(str(p) for p in written))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
