"""The interpolation alone: the articulated pairs morphed from their true correspondence.

Each articulated pair's ``truth.json`` holds the source and the target
densely resampled so that point k of one is the true image of point k of the
other (``dense_t0``, ``dense_t1``).  Morphing those two point sets leaves the
matching out, so the error against the true in-betweens (1 - IoU, mean over
t = 0.25, 0.5, 0.75, as in ``inbetween.py``) is the interpolation's own:

- **straight**: the default's straight paths in a frame that turns and
  grows about the area centroid (:class:`~shapemorph.interpolate.straight.StraightPaths`);
- **linear**: the plain blend of the positions.

The benchmark sets' README gives, for the same truth, 0.098 for the linear
blend and 0.043 for the true similarity removed and the rest blended
linearly, the figure a rigid-aware interpolation should beat.

Usage::

    python benchmarks/true_correspondence.py [--artic benchmarks/data/artic] [--json OUT.json] [--quick]

``--quick`` takes the first three pairs (a smoke run).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from shapemorph.geometry.contour import area_centroid
from shapemorph.interpolate.baselines import linear_frames
from shapemorph.interpolate.straight import StraightPaths

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from inbetween import iou_err, pair_dirs  # noqa: E402  (a neighbour script)

METHODS = ("straight", "linear")


def frames(method: str, P: np.ndarray, Q: np.ndarray, ts: np.ndarray) -> np.ndarray:
    """Frames of one method at ``ts`` from the dense true correspondence ``P[k] -> Q[k]``."""
    if method == "straight":
        return StraightPaths(P, Q, 0.0, (area_centroid(P), area_centroid(Q)))(ts)
    return linear_frames(P, Q, ts)


def pair_errors(folder: Path) -> dict[str, float]:
    """Mean 1 - IoU against the true in-betweens, per method, for one articulated pair."""
    truth = json.loads((folder / "truth.json").read_text())
    P, Q = np.asarray(truth["dense_t0"], float), np.asarray(truth["dense_t1"], float)
    ts = np.asarray(truth["t"], float)
    G = [np.asarray(g, float) for g in truth["polygons"]]
    return {m: float(np.mean([iou_err(f, g) for f, g in zip(frames(m, P, Q, ts), G)])) for m in METHODS}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--artic", type=Path, default=HERE / "data" / "artic", help="articulated pairs")
    ap.add_argument("--json", type=Path, help="write the per-pair errors here")
    ap.add_argument("--quick", action="store_true", help="the first three pairs only, for a smoke run")
    args = ap.parse_args(argv)
    folders = [p for p in pair_dirs(args.artic) if (p / "truth.json").exists()][: 3 if args.quick else None]
    per = {p.name: pair_errors(p) for p in folders}
    if not per:
        print(f"true_correspondence: no articulated pairs in {args.artic}", file=sys.stderr)
        return 1
    print(f"{len(per)} articulated pairs, true correspondence; 1 - IoU against the true in-betweens")
    print("| interpolation | mean | median | p90 |\n|---|---|---|---|")
    for m in METHODS:
        e = np.array([v[m] for v in per.values()])
        print(f"| {m} | {e.mean():.4f} | {np.median(e):.4f} | {np.quantile(e, 0.9):.4f} |")
    if args.json:
        args.json.write_text(json.dumps(per, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
