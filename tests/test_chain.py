"""Tests for shapemorph.chain: one vertex set through every key, exact keys, continuous velocity."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import shapemorph

HAND = Path(__file__).resolve().parents[1] / "benchmarks" / "data" / "artic" / "hand_icon_hand_open_mdi"


def hand_keys():
    truth = json.loads((HAND / "truth.json").read_text())
    middle = np.asarray(truth["polygons"][truth["t"].index(0.5)])
    return [shapemorph.read(HAND / "source.json"), middle, shapemorph.read(HAND / "target.json")]


def ring(n, r, c=(0.0, 0.0), cw=False):
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    p = r * np.c_[np.cos(t), np.sin(t)] + c
    return p[::-1] if cw else p


def velocity(chain, t, side, h=1e-5):
    if side == "left":
        F = chain.frames([t - 2 * h, t - h, t])
        return (3 * F[2] - 4 * F[1] + F[0]) / (2 * h)
    F = chain.frames([t, t + h, t + 2 * h])
    return (-3 * F[0] + 4 * F[1] - F[2]) / (2 * h)


@pytest.fixture(scope="module")
def hand_chain():
    return shapemorph.sequence(hand_keys(), key_times=[0.0, 0.4, 1.0])


def test_every_key_is_passed_exactly_at_its_time(hand_chain):
    keys = [shapemorph.as_shape(k) for k in hand_keys()]
    F = hand_chain.frames([0.0, 0.4, 1.0])
    for key, frame in zip(keys, F):
        rows = {tuple(v) for v in frame}
        assert all(tuple(v) in rows for v in key.contours[0])  # every key vertex, bit for bit
        # and the rest lie on the key's outline
        from shapemorph.geometry.refinement import refined_params

        p = refined_params(key.contours[0], frame, True)
        c = key.contours[0]
        a, f = np.floor(p).astype(int), p - np.floor(p)
        on = c[a] + f[:, None] * (c[(a + 1) % len(c)] - c[a])
        np.testing.assert_allclose(on, frame, atol=1e-9 * key.diagonal)


def test_one_vertex_set_and_continuity_at_the_key(hand_chain):
    ts = np.linspace(0, 1, 51)
    F = hand_chain.frames(ts)
    assert F.shape == (51, hand_chain.n_vertices, 2)
    diag = hand_chain.keys[1].diagonal
    gap = np.abs(hand_chain.frames([0.4 - 1e-9])[0] - hand_chain(0.4)).max()
    assert gap < 1e-5 * diag


def test_velocity_is_continuous_at_the_inner_key(hand_chain):
    left, right = velocity(hand_chain, 0.4, "left"), velocity(hand_chain, 0.4, "right")
    speed = np.abs(left).max()
    assert speed > 0.1 * hand_chain.keys[1].diagonal  # it moves through the key
    assert np.abs(left - right).max() < 1e-4 * speed
    # The segments alone (on the chain's rows) do not agree there: the smoothing did the work.
    raw_left = hand_chain._segment_frames(0, np.array([1 - 2e-5, 1 - 1e-5, 1.0]))
    raw_right = hand_chain._segment_frames(1, np.array([0.0, 1e-5, 2e-5]))
    v_in = (3 * raw_left[2] - 4 * raw_left[1] + raw_left[0]) / 2e-5 / 0.4
    v_out = (-3 * raw_right[0] + 4 * raw_right[1] - raw_right[2]) / 2e-5 / 0.6
    assert np.abs(v_in - v_out).max() > 0.3 * speed


def test_hold_timing_stops_at_every_key():
    chain = shapemorph.sequence(hand_keys(), key_times=[0.0, 0.4, 1.0], timing="hold")
    for t, side in ((0.4, "left"), (0.4, "right"), (0.0, "right"), (1.0, "left")):
        assert np.abs(velocity(chain, t, side)).max() < 1e-3 * chain.keys[0].diagonal
    assert np.abs(velocity(chain, 0.2, "right")).max() > 0.1 * chain.keys[0].diagonal


def test_contours_that_vanish_or_appear_stay_points_outside_their_segment():
    keys = [[ring(40, 1), ring(30, 0.4, cw=True)], [ring(50, 1.2)],
            [ring(60, 1), ring(20, 0.3, (-0.4, 0), cw=True), ring(20, 0.3, (0.4, 0), cw=True)]]
    chain = shapemorph.sequence(keys)
    assert chain.layout.holes == (False, True, True, True)
    F = chain.frames(np.linspace(0, 1, 21))
    assert np.isfinite(F).all()
    lay = chain.layout
    mid = lay.contours(chain(0.5))
    for hole in mid[1:]:
        assert np.ptp(hole, axis=0).max() < 1e-12  # no hole at the middle key
    for t, key in ((0.0, keys[0]), (1.0, keys[2])):
        rows = {tuple(v) for v in chain(t)}
        assert all(tuple(v) in rows for c in key for v in c)
    assert [s.n_contours for s in chain.shapes([0.25, 0.75])] == [4, 4]


def test_pins_apply_per_segment_and_hold_through_the_chain():
    sq = np.array([[0, 0], [2, 0], [2, 2], [0, 2]], float)
    keys = [sq, ring(40, 1.5, (1, 1)), sq * 1.5]
    chain = shapemorph.sequence(keys, pins={1: [((2.5, 1.0), (0.0, 3.0))]})
    (seg, pin), = chain.pins
    assert seg == 1
    F = chain.frames(np.linspace(0, 1, 9))
    np.testing.assert_array_equal(chain(0.5)[pin.row], pin.source)
    np.testing.assert_array_equal(chain(1.0)[pin.row], pin.target)
    assert np.isfinite(F[:, pin.row]).all()


def test_bad_chains_are_refused():
    sq = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)
    with pytest.raises(ValueError, match="key_times must rise strictly from 0 to 1"):
        shapemorph.sequence([sq, sq * 2, sq * 3], key_times=[0, 0.7, 0.5])
    with pytest.raises(ValueError, match="expected 3 times"):
        shapemorph.sequence([sq, sq * 2, sq * 3], key_times=[0, 1])
    with pytest.raises(ValueError, match="at least two keys"):
        shapemorph.sequence([sq])
    with pytest.raises(ValueError, match="timing must be one of"):
        shapemorph.sequence([sq, sq * 2], timing="bounce")
    with pytest.raises(ValueError, match="segment 4 does not exist"):
        shapemorph.sequence([sq, sq * 2], pins={4: []})


def test_default_key_times_are_the_fractions_i_over_n_minus_1(tmp_path):
    keys = [ring(24, r) for r in (1.0, 1.5, 2.0, 1.5, 1.2, 1.0)]
    chain = shapemorph.sequence(keys)
    assert chain.key_times.tolist() == [i / 5 for i in range(6)]  # 0.6, not 0.6000000000000001
    doc = json.loads(Path(chain.save(tmp_path / "c.json", frames=11)).read_text())
    assert doc["key_times"] == [0.0, 0.2, 0.4, 0.6, 0.8, 1.0]
    assert [f["t"] for f in doc["frames"]] == [i / 10 for i in range(11)]


def test_a_chain_saves_as_json_and_animated_svg(tmp_path, hand_chain):
    out = hand_chain.save(tmp_path / "c.json", frames=7)
    doc = json.loads(Path(out).read_text())
    assert doc["key_times"] == [0.0, 0.4, 1.0] and doc["timing"] == "smooth" and len(doc["segments"]) == 2
    assert len({len(f["contours"][0]) for f in doc["frames"]}) == 1
    svg = hand_chain.save(tmp_path / "c.svg", frames=12, animate=True)
    assert "<animate" in Path(svg).read_text()
    with pytest.raises(TypeError, match=r"^Chain\.save\(\) got an unexpected keyword argument 'frame' \(did you mean"):
        hand_chain.save(tmp_path / "d.svg", frame=12)


def test_a_chain_json_is_streamed_a_chunk_of_frames_at_a_time_and_matches_the_whole_document(tmp_path, hand_chain,
                                                                                           monkeypatch):
    from shapemorph.io import json_writer

    whole = tmp_path / "whole.json"
    json_writer.write_json(whole, json_writer.chain_document(hand_chain, np.arange(150) / 149))  # i / (n - 1), as saved
    asked = []
    frames = type(hand_chain).frames
    monkeypatch.setattr(type(hand_chain), "frames", lambda self, ts: asked.append(len(ts)) or frames(self, ts))
    out = hand_chain.save(tmp_path / "streamed.json", frames=150)
    assert asked == [64, 64, 22]  # never all frames at once
    assert Path(out).read_bytes() == whole.read_bytes()
