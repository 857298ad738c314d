"""What the writers' tests share: morphs whose parts shrink to a point at an end, and a look for the dot it would leave."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest

import shapemorph
from shapemorph.io.render import RenderOptions

RING = """<svg xmlns="http://www.w3.org/2000/svg" width="100" height="100" viewBox="0 0 100 100">
<path d="M50,10 A40,40 0 1,1 49.9,10 Z M50,30 A20,20 0 1,0 50.1,30 Z" fill="teal" fill-rule="evenodd"/>
</svg>"""
BLOBS = """<svg xmlns="http://www.w3.org/2000/svg" width="100" height="100" viewBox="0 0 100 100">
<style>ellipse { fill: orange; stroke: black; stroke-width: 3 }</style>
<ellipse cx="30" cy="50" rx="20" ry="28"/><ellipse cx="75" cy="50" rx="15" ry="20"/>
</svg>"""
TWO_LINES = """<svg xmlns="http://www.w3.org/2000/svg" width="100" height="100" viewBox="0 0 100 100">
<path d="M10,20 C30,0 60,40 90,20" fill="none" stroke="black" stroke-width="4"/>
<path d="M10,70 C30,50 60,90 90,70" fill="none" stroke="black" stroke-width="4"/>
</svg>"""
ONE_LINE = """<svg xmlns="http://www.w3.org/2000/svg" width="100" height="100" viewBox="0 0 100 100">
<path d="M10,50 C30,20 60,80 90,50" fill="none" stroke="black" stroke-width="4"/>
</svg>"""


@dataclass(frozen=True)
class Shrinking:
    """A morph some of whose contours are a point in its first or last frame.

    Attributes
    ----------
    morph : Morph
    frames : int
        Frames written (both ends included).
    options : RenderOptions
    points : dict of int to list of (2,) ndarray
        Frame index (0 or ``frames - 1``) -> the points (shape units) some contour has shrunk to there.
    """

    morph: shapemorph.Morph
    frames: int
    options: RenderOptions
    points: dict

    def stroke_px(self, scale: float) -> float:
        """The widest stroke of the morph's ends, in pixels at ``scale`` pixels per unit."""
        widths = [p.stroke_width or 0.0 for s in self.morph.shapes([0.0, 1.0]) for p in s.paints]
        return max(widths) * scale


def _shrinking(tmp_path, case: str) -> Shrinking:
    texts = {"ring_into_blobs": (RING, BLOBS), "two_lines_into_one": (TWO_LINES, ONE_LINE)}[case]
    paths = []
    for name, text in zip(("a.svg", "b.svg"), texts):
        paths.append(tmp_path / f"{case}-{name}")
        paths[-1].write_text(text)
    src, dst = (shapemorph.read(p) for p in paths)
    # The ring's hole vanishes (a point at t = 1) and a second blob appears (a point at t = 0).
    pairs = [(0, 1), (1, -1)] if case == "ring_into_blobs" else None
    m = shapemorph.morph(src, dst, contour_pairs=pairs)
    n = 5
    points = {}
    for index, shape in ((0, m.shapes([0.0])[0]), (n - 1, m.shapes([1.0])[0])):
        found = [c[0] for c in shape.contours if np.ptp(c, axis=0).max() == 0.0]
        if found:
            points[index] = found
    assert points, "the morph has no contour shrunk to a point at an end"
    return Shrinking(m, n, RenderOptions(size=(200, 200), fps=10), points)


@pytest.fixture(scope="session", params=["ring_into_blobs", "two_lines_into_one"])
def shrinking(request, tmp_path_factory) -> Shrinking:
    """A morph with contours shrunk to a point at its ends: a ring's vanishing hole and an appearing blob, all
    stroked black; two black curves into one, the other vanishing."""
    return _shrinking(tmp_path_factory.mktemp("shrinking"), request.param)


@pytest.fixture(scope="session")
def assert_no_dot():
    """``assert_no_dot(picture, uv, stroke_px)``: no dark pixel within a stroke's width of each pixel point ``uv``.

    ``picture`` is ``(H, W, 3)`` in [0, 1]; the strokes are black, the fills
    and the background light (orange, teal, white), so a dot of stroke left
    where a contour shrank to a point is the only dark thing there.
    """

    def check(picture: np.ndarray, uv, stroke_px: float) -> None:
        height, width = picture.shape[:2]
        yy, xx = np.mgrid[0:height, 0:width]
        for u, v in np.atleast_2d(uv):
            near = np.hypot(xx + 0.5 - u, yy + 0.5 - v) <= stroke_px
            assert near.any(), (u, v)
            darkest = picture[near].max(axis=1).min()
            assert darkest > 0.35, f"a dot at pixel ({u:.1f}, {v:.1f}): darkest {darkest:.2f}"

    return check
