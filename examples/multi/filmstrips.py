"""Filmstrips of the multi-contour test pairs (holes and several parts).

Run from the repository root: ``python examples/multi/filmstrips.py [FOLDER]``;
writes one small PNG per pair into FOLDER (default: ``multi-filmstrips/`` in
the current folder; the pictures in the checkout are
``python examples/multi/filmstrips.py examples/multi``, nothing there is
overwritten otherwise).  The glyphs ``o``, ``B`` and ``8``
come from the benchmark shapes in ``benchmarks/data/real`` (DejaVu Sans);
pairs whose files are missing are skipped.
"""

import json
import sys
from pathlib import Path

import numpy as np

import shapemorph
from shapemorph.viz import filmstrip_figure

HERE = Path(__file__).resolve().parent
BENCH = HERE.parents[1] / "benchmarks" / "data" / "real"


def circle(r=1.0, c=(0.0, 0.0), n=64):
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    return np.column_stack([c[0] + r * np.cos(t), c[1] + r * np.sin(t)])


def bench(pair, side):
    path = BENCH / pair / f"{side}.json"
    return [np.asarray(c, float) for c in json.loads(path.read_text())["contours"]] if path.exists() else None


A_SANS = [np.array([(0, 0), (0.2, 0), (0.3, 0.3), (0.7, 0.3), (0.8, 0), (1, 0), (0.6, 1), (0.4, 1)], float),
          np.array([(0.37, 0.42), (0.5, 0.8), (0.63, 0.42)], float)]
A_SERIF = [np.array([(-0.1, 0), (0.3, 0), (0.3, 0.06), (0.22, 0.06), (0.3, 0.28), (0.7, 0.28), (0.78, 0.06),
                     (0.7, 0.06), (0.7, 0), (1.1, 0), (1.1, 0.06), (1.0, 0.06), (0.55, 1.05), (0.45, 1.05),
                     (0.0, 0.06), (-0.1, 0.06)], float),
           np.array([(0.36, 0.38), (0.5, 0.75), (0.64, 0.38)], float)]
I_SHAPE = [np.array([(-0.1, 0), (0.1, 0), (0.1, 1), (-0.1, 1)], float), circle(0.13, (0, 1.3), 32)]
J_SHAPE = [np.array([(-0.1, 1), (-0.1, 0.05), (-0.3, -0.12), (-0.5, -0.12), (-0.5, -0.3), (-0.25, -0.3),
                     (0.02, -0.2), (0.1, 0.0), (0.1, 1)], float), circle(0.13, (0, 1.3), 32)]
B_8 = "glyph_B_dejavusans__glyph_eight_dejavusans"
O_A = "glyph_o_lower_dejavusans__glyph_a_lower_dejavusans"

PAIRS = {
    "o_to_B": (bench(O_A, "source"), bench(B_8, "source")),
    "A_sans_to_serif": (A_SANS, A_SERIF),
    "8_to_B": (bench(B_8, "target"), bench(B_8, "source")),
    "i_to_j": (I_SHAPE, J_SHAPE),
    "ring_to_disc": ([circle(), circle(0.5)], [circle()]),
    "disc_to_ring": ([circle()], [circle(), circle(0.5)]),
    "two_discs_to_disc": ([circle(), circle(0.4, (2.0, 0.0), 32)], [circle(1.2, (0.2, 0.0))]),
}

def main(folder: Path) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    ts = np.linspace(0.0, 1.0, 7)
    for name, (src, tgt) in PAIRS.items():
        if src is None or tgt is None:
            print(f"skipped {name}: bench shapes not found under {BENCH}")
            continue
        m = shapemorph.morph(src, tgt)
        frames = [m.layout.contours(f) for f in m.frames(ts)]
        filmstrip_figure(folder / f"{name}.png", frames, ts, holes=list(m.holes))
        print(f"wrote {folder / (name + '.png')}  pairs={m.contour_pairs}")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path("multi-filmstrips"))
