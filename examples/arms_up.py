"""Hierarchical versus linear interpolation on the bundled figure raising its arms.

Writes ``arms_up.png`` in the current folder (or OUT.png): the top row is
shapemorph's default (Yang & Feng's hierarchical interpolation), the bottom
row vertex-wise linear interpolation on the same correspondence, whose arms
shrink on the way up.  The picture in the README is
``python examples/arms_up.py examples/arms_up.png``; by default nothing in
the checkout is overwritten.

Run:  python examples/arms_up.py [OUT.png]
"""

import sys
from pathlib import Path

import numpy as np

import shapemorph
from shapemorph.viz import filmstrip_figure


def main(out: str) -> None:
    src = shapemorph.example_shape("person_arms_down")
    dst = shapemorph.example_shape("person_arms_up")
    ts = np.linspace(0, 1, 7)
    rows = []
    for method in ("hierarchical", "linear"):
        m = shapemorph.morph(src, dst, method=method)
        rows.extend([f] for f in m.frames(ts))
    filmstrip_figure(out, rows, np.concatenate([ts, ts]), columns=len(ts))
    print(f"wrote {out}")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else Path(__file__).with_suffix(".png").name)
