"""The intrinsic baseline stays continuous in t where its length tweak would turn a length negative."""

import json
from pathlib import Path

import numpy as np
import pytest

import shapemorph
from shapemorph.interpolate.intrinsic import _length_tweak, _unit_complex

BENCH = Path(__file__).resolve().parents[2] / "benchmarks" / "data" / "real"
# Pairs on which the tweak fails for part of [0, 1] (found by scanning the bench).
PAIRS = ["state_maine__state_maryland", "icon_key_mdi__icon_key_tabler", "icon_leaf_mdi__icon_leaf_tabler"]


def outer(path):
    contours = [np.asarray(c, float) for c in json.loads(path.read_text())["contours"]]
    area = [0.5 * np.sum(c[:, 0] * np.roll(c[:, 1], -1) - np.roll(c[:, 0], -1) * c[:, 1]) for c in contours]
    return contours[int(np.argmax(area))]


def max_step(m, n):
    F = m.frames(np.linspace(0, 1, n))
    return np.linalg.norm(np.diff(F, axis=0), axis=-1).max()


@pytest.mark.parametrize("name", PAIRS)
def test_intrinsic_baseline_has_no_jump_where_the_tweak_fails(name):
    # With the uniform prediction's pairs, where the tweak fails part of the time.
    m = shapemorph.morph(outer(BENCH / name / "source.json"), outer(BENCH / name / "target.json"), method="intrinsic",
                         tangent_warp=False)
    it = m._baseline[0]
    ts = np.linspace(0, 1, 201)
    unit = _unit_complex(it._beta1 + ts[:, None] * it._dbeta)
    lengths = it._L1 + ts[:, None] * it._dL
    _, ok = _length_tweak(lengths, unit, it._w_tweak, np.zeros((ts.size, 1), complex), it._starts, it._seg)
    assert (~ok).any() and ok.any()  # the case this guards: the tweak fails part of the time
    # Continuous in t: halving the time step halves the largest vertex step (a jump would not shrink).
    assert max_step(m, 1001) / max_step(m, 2001) > 1.8
    assert np.isfinite(m.frames(ts)).all()
