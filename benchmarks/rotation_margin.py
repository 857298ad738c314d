"""Margin of the global prior's orientation rule (``rotation="auto"``) on two families of pairs.

The rule (:mod:`shapemorph.correspond.prior`) keeps the upright reading of a
pair unless the best free reading turns beyond the cone and its evidence
``rho (DETAIL_SCALE / D_f)^2 (D_u / D_f)^2`` exceeds ``EVIDENCE_MIN``.  This script prints, for each
family, the distribution of that evidence over the pairs where it decides,
and how far the threshold could move before a pair flips:

- **posed** (the turn must be kept): the bench's ground-truth pairs
  (``BENCH/pairs``, aligned and posed), held-out pairs made the same way
  (``synthetic_pairs.make_pair``, several seeds) from the real outlines
  (both families) and from the articulated sets' outlines (posed), and the articulated pairs
  (``BENCH/artic``, global rotation within 50 degrees).  A pair counts
  where the rule weighs its evidence (the free reading turns beyond the
  cone and the held reading is another one), the free reading is the true
  one and the held one is not (4% of the perimeter away).
- **upright** (no turn wanted): the real pairs drawn in the same
  orientation (``BENCH/real`` minus ``rotated.json``), and held-out upright
  pairs: two different outlines of one category (states, glyphs, hands,
  persons, animals, trees) from different real pairs or articulated sets;
  with ``--icons`` also two icons of different concepts.
  A pair counts where the rule weighs its evidence.

Usage::

    python benchmarks/rotation_margin.py [--bench benchmarks/data] [--seeds 0 1 2 3 4 5] [--artic-seeds 100 101 102] [--quick]

``--quick`` takes one seed and no articulated seeds (a smoke run).
"""

from __future__ import annotations

import argparse
import itertools
import json
from pathlib import Path

import numpy as np

from synthetic_pairs import make_pair  # noqa: E402  (same folder)
from shapemorph.correspond.prior import EVIDENCE_MIN, UPRIGHT_CONE_DEG, global_alignment, turn_evidence
from shapemorph.geometry.contour import as_contour
from shapemorph.geometry.normalise import normalise_invariant

_CATEGORIES = ("glyph", "state", "hand", "person", "tree", "animal")
_SAME = 0.04  # a reading this close to the truth (fraction of the perimeter) is right


def _first(path: Path) -> np.ndarray:
    return np.asarray(json.loads(path.read_text())["contours"][0], float)


def _outer(path: Path) -> np.ndarray:
    """The contour ``synthetic_pairs.py`` takes, so that a seed makes the same pairs."""
    cs = [np.asarray(c, float) for c in json.loads(path.read_text())["contours"]]
    return max(cs, key=lambda a: abs(a[:, 0] @ np.roll(a[:, 1], -1)))


def _true_offset(truth: np.ndarray) -> float:
    d = truth[:, 1] - truth[:, 0]
    return float(np.mod(np.angle(np.mean(np.exp(2j * np.pi * d))) / (2 * np.pi), 1.0))


def _cyclic(a: float, b: float) -> float:
    d = abs(a - b) % 1.0
    return min(d, 1.0 - d)


def _category(name: str) -> str | None:
    return next((c for c in _CATEGORIES if c in name), None)


def readings(P: np.ndarray, Q: np.ndarray) -> tuple[float, float, float]:
    """``(evidence, free offset, upright offset)`` of a pair as the matcher sees it."""
    p = normalise_invariant(as_contour(P).points)
    q = normalise_invariant(as_contour(Q).points)
    free = global_alignment(p, q, rotation="free")
    upright = global_alignment(p, q, rotation="none")
    return turn_evidence(p, q), free.offset, upright.offset


def families(bench: Path, seeds: list[int], artic_seeds: list[int], icons: bool = False):
    """Yield ``(family, set, name, P, Q, true offset or None)``."""
    for d in sorted((bench / "pairs").iterdir()):
        if (d / "truth.json").exists():
            truth = np.asarray(json.loads((d / "truth.json").read_text()), float)
            yield "posed", "bench pairs", d.name, _first(d / "source.json"), _first(d / "target.json"), _true_offset(truth)
    for d in sorted((bench / "artic").iterdir()):
        if (d / "truth.json").exists():
            yield "posed", "artic pairs", d.name, _first(d / "source.json"), _first(d / "target.json"), None
    rotated = json.loads((bench / "real" / "rotated.json").read_text())
    real = [d for d in sorted((bench / "real").iterdir()) if (d / "source.json").exists()]
    outlines = [(f"{d.name}:{s}", _outer(d / f"{s}.json"), d.name in rotated) for d in real for s in ("source", "target")]
    artic = [(d.name, _first(d / "source.json")) for d in sorted((bench / "artic").iterdir()) if (d / "source.json").exists()]
    for seed in seeds:
        rng = np.random.default_rng(seed)
        for name, P, _ in outlines:  # the order and draws of synthetic_pairs.py
            for fam in ("aligned", "posed"):
                if fam == "posed" and "star" in name:
                    continue
                src, tgt, truth = make_pair(P, rng, fam)
                yield "posed", f"held-out {fam} (real outlines)", f"s{seed}:{name}", src, tgt, _true_offset(truth)
    for seed in artic_seeds:
        rng = np.random.default_rng(seed)
        for name, P in artic:
            src, tgt, truth = make_pair(P, rng, "posed")
            yield "posed", "held-out posed (artic outlines)", f"a{seed}:{name}", src, tgt, _true_offset(truth)
    for d in real:
        if d.name not in rotated:
            yield "upright", "real upright pairs", d.name, _first(d / "source.json"), _first(d / "target.json"), None
    upright = [(n, P) for n, P, rot in outlines if not rot] + [(f"artic:{n}", P) for n, P in artic]
    for (n1, P), (n2, Q) in itertools.combinations(upright, 2):
        if n1.split(":")[0] == n2.split(":")[0]:
            continue
        if _category(n1) and _category(n1) == _category(n2):
            yield "upright", "held-out upright (same category)", f"{n1} | {n2}", P, Q, None
        elif icons and not _category(n1) and not _category(n2) and not n1.startswith("artic"):
            yield "upright", "held-out upright (other icons)", f"{n1} | {n2}", P, Q, None


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--bench", type=Path, default=Path(__file__).resolve().parent / "data",
                    help="folder holding pairs/, artic/ and real/ (default: the shipped sets)")
    ap.add_argument("--seeds", type=int, nargs="*", default=[0, 1, 2, 3, 4, 5], help="seeds of the held-out synthetic pairs")
    ap.add_argument("--artic-seeds", type=int, nargs="*", default=[100, 101, 102], help="seeds of the posed articulated pairs")
    ap.add_argument("--icons", action="store_true", help="also pair icons of different concepts (upright)")
    ap.add_argument("--worst", type=int, default=3, help="how many extreme pairs to name per family")
    ap.add_argument("--quick", action="store_true", help="one seed, no articulated seeds (a smoke run)")
    args = ap.parse_args(argv)
    if args.quick:
        args.seeds, args.artic_seeds = args.seeds[:1], []
    rows: dict[tuple[str, str], list] = {}
    for fam, group, name, P, Q, true in families(args.bench, args.seeds, args.artic_seeds, args.icons):
        e, free, upright = readings(P, Q)
        if not np.isfinite(e) or fam == "posed" and true is not None and (
            _cyclic(free, true) > _SAME or _cyclic(upright, true) <= _SAME
        ):
            # Nothing weighed (the free reading is upright, or it and the upright one are
            # one), the free reading is not the truth (no turn to keep) or both readings
            # are right: the threshold changes nothing here.
            e = float("nan")
        rows.setdefault((fam, group), []).append((name, e))
    print(f"cone {UPRIGHT_CONE_DEG:g} deg; evidence = rho (DETAIL_SCALE / D_f)^2 (D_u / D_f)^2, "
          f"the turn is kept if > {EVIDENCE_MIN:g}\n")
    print("| family | set | pairs | weighed | evidence min / 5% / median / 95% / max | on the wrong side |")
    print("|---|---|---|---|---|---|")
    extremes = {}
    for (fam, group), items in rows.items():
        ev = np.array([e for _, e in items if np.isfinite(e)])
        wrong = int(np.sum(ev <= EVIDENCE_MIN)) if fam == "posed" else int(np.sum(ev > EVIDENCE_MIN))
        q = np.quantile(ev, [0.0, 0.05, 0.5, 0.95, 1.0]) if ev.size else [np.nan] * 5
        print(f"| {fam} | {group} | {len(items)} | {ev.size} | {' / '.join(f'{x:.3g}' for x in q)} | {wrong} |")
        extremes.setdefault(fam, []).extend((e, name) for name, e in items if np.isfinite(e))
    print()
    low = sorted(extremes.get("posed", []))[: args.worst]
    high = sorted(extremes.get("upright", []))[-args.worst :][::-1]
    print("posed pairs with the least evidence: " + ", ".join(f"{n} {e:.3g}" for e, n in low))
    print("upright pairs with the most evidence: " + ", ".join(f"{n} {e:.3g}" for e, n in high))
    if low and high:
        print(f"the threshold ({EVIDENCE_MIN:g}) could rise x{low[0][0] / EVIDENCE_MIN:.3g} before a posed pair "
              f"flips, fall x{EVIDENCE_MIN / high[0][0]:.3g} before an upright pair does")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
