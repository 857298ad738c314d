"""A keyframe chain: an open hand whose fingers swing in two stages, one vertex set throughout.

Writes ``chain.png`` in the current folder (or OUT.png; the README's picture is
``python examples/chain.py examples/chain.png``) from the articulated hand of the benchmark set:
the source, the true in-between at t = 0.5 and the target are the three
keys; ``shapemorph.sequence`` passes exactly through the middle key at its
key time (0.4 here), with velocity continuous there.  The red dot is one
vertex of the chain, the same point of the hand in every frame.

Run:  python examples/chain.py [OUT.png]
"""

import json
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import shapemorph  # noqa: E402

HAND = Path(__file__).resolve().parents[1] / "benchmarks" / "data" / "artic" / "hand_icon_hand_open_mdi"


def keys() -> list[np.ndarray]:
    """Three poses: the source, the true in-between at t = 0.5, the target."""
    truth = json.loads((HAND / "truth.json").read_text())
    middle = np.asarray(truth["polygons"][truth["t"].index(0.5)], dtype=np.float64)
    return [shapemorph.read(HAND / "source.json").contours[0], middle, shapemorph.read(HAND / "target.json").contours[0]]


def main(out: str) -> None:
    chain = shapemorph.sequence(keys(), key_times=[0.0, 0.4, 1.0])
    ts = np.array([0.0, 0.2, 0.4, 0.55, 0.7, 0.85, 1.0])
    frames = chain.frames(ts)
    row = int(np.argmax(frames[0][:, 1]))  # a fingertip
    fig, axes = plt.subplots(1, len(ts), figsize=(2 * len(ts), 2.4))
    for t, f, ax in zip(ts, frames, axes):
        ax.fill(f[:, 0], f[:, 1], color=plt.cm.viridis(0.2 + 0.6 * t))
        ax.plot(*f[row], "o", color="#d62728", markersize=5, markeredgecolor="white")
        ax.set_aspect("equal")
        ax.axis("off")
        ax.set_title(f"t = {t:.2f}" + (" (key)" if t in chain.key_times else ""), fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    print(f"wrote {out}")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else Path(__file__).with_suffix(".png").name)
