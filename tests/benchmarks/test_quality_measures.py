"""The interpolation quality measures of ``benchmarks/quality_measures.py`` on cases with known values."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("shapely")

_spec = importlib.util.spec_from_file_location(
    "quality_measures", Path(__file__).resolve().parents[2] / "benchmarks" / "quality_measures.py"
)
qm = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(qm)

SQUARE = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)
TS = np.linspace(0, 1, 11)


def _lerp(a, b, ts):
    return (1 - ts)[:, None, None] * a + ts[:, None, None] * b


def test_similarity_morph_has_no_area_deviation():
    # Linear size changes linearly: a tenfold scaling is a perfect morph.
    frames = _lerp(SQUARE, 10 * SQUARE, TS)
    assert qm.area_deviation(list(frames), TS) == pytest.approx(0, abs=1e-12)
    assert qm.edge_length_distortion(frames, TS) == pytest.approx(0, abs=1e-12)


def test_area_deviation_of_a_collapsing_morph():
    # Square to its own vertex order reversed and rotated by two: passes through a segment.
    target = SQUARE[[2, 3, 0, 1]]
    frames = _lerp(SQUARE, target, TS)
    assert qm.area_deviation(list(frames), TS) == pytest.approx(1.0)  # area 0 at t = 0.5


def test_popping_ratio_of_uniform_motion_is_one_and_a_jump_is_seen():
    frames = _lerp(SQUARE, SQUARE + [5, 0], TS)
    assert qm.popping_ratio(frames) == pytest.approx(1.0)
    frames[6:] += 20
    assert qm.popping_ratio(frames) > 10


def test_self_intersecting_frames():
    bowtie = np.array([[0, 0], [1, 1], [1, 0], [0, 1]], float)
    assert list(qm.self_intersecting([SQUARE, bowtie, SQUARE[::-1]])) == [False, True, False]


def test_edge_length_distortion_against_own_ends():
    # Times need not start at 0: the ends of the sequence are the reference.
    ts = np.array([0.001, 0.5, 0.999])
    frames = _lerp(SQUARE, 3 * SQUARE, (ts - ts[0]) / (ts[-1] - ts[0]))
    assert qm.edge_length_distortion(frames, ts) == pytest.approx(0, abs=1e-12)
