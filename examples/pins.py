"""Pins: one pin changes which point of a shape goes where, exactly.

Writes ``pins.png`` in the current folder (or OUT.png; the README's picture is
``python examples/pins.py examples/pins.png``) from the public star pair of the benchmark set
(Material Design's star into Phosphor's): the top row is the automatic
morph, which keeps the star upright; in the bottom row one pin ties the
source's top tip to the target's next tip clockwise, so the star turns by a
fifth of a turn on its way, the pinned point (red) one vertex throughout.

Run:  python examples/pins.py [OUT.png]
"""

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import shapemorph  # noqa: E402

PAIR = Path(__file__).resolve().parents[1] / "benchmarks" / "data" / "real" / "icon_star_mdi__icon_star_ph"


def star_pin() -> tuple[np.ndarray, np.ndarray, tuple]:
    """The two stars and a pin from the source's top tip to the target's tip next to its top, clockwise."""
    a = shapemorph.read(PAIR / "source.json").contours[0]
    b = shapemorph.read(PAIR / "target.json").contours[0]
    top_a = a[np.argmax(a[:, 1])]
    centre = b.mean(axis=0)
    angle = np.arctan2(*(b - centre)[:, ::-1].T)  # angle of each target vertex about the centre
    radius = np.hypot(*(b - centre).T)
    wanted = np.pi / 2 - 2 * np.pi / 5  # one tip clockwise from the top
    near = np.abs(np.angle(np.exp(1j * (angle - wanted)))) < 0.3
    tip = b[near][np.argmax(radius[near])]
    return a, b, (tuple(top_a), tuple(tip))


def main(out: str) -> None:
    a, b, pin = star_pin()
    ts = np.linspace(0, 1, 6)
    rows = [("automatic", shapemorph.morph(a, b)), ("one pin", shapemorph.morph(a, b, pins=[pin]))]
    fig, axes = plt.subplots(len(rows), len(ts), figsize=(2 * len(ts), 2.1 * len(rows)))
    for (title, m), row in zip(rows, axes):
        frames = m.frames(ts)
        for t, f, ax in zip(ts, frames, row):
            ax.fill(f[:, 0], f[:, 1], color=plt.cm.viridis(0.2 + 0.6 * t))
            for p in m.pins:
                ax.plot(*f[p.row], "o", color="#d62728", markersize=6, markeredgecolor="white")
            ax.set_aspect("equal")
            ax.axis("off")
            ax.set_title(f"{title}, t = {t:.1f}" if t == 0 else f"t = {t:.1f}", fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    print(f"wrote {out}")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else Path(__file__).with_suffix(".png").name)
