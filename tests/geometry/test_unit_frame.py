"""Shapes far off the origin morph as they do at the origin, to the rounding of their coordinates."""

import numpy as np
import pytest

import shapemorph
from shapemorph.geometry.unit_frame import UnitFrame

# Star and heart about 1,000 units across, on a grid of 1/64: exactly representable at every offset
# used below (the spacing of floats near 1e12 is 2**-13), so the inputs are the same shapes, moved.
SIZE = 1000.0
STAR = np.round(shapemorph.example_shape("star") * 500 * 64) / 64
HEART = np.round(shapemorph.example_shape("heart") * 500 * 64) / 64
TS = np.linspace(0.0, 1.0, 11)


@pytest.mark.parametrize("method", ["straight", "hierarchical", "linear", "intrinsic"])
def test_morph_at_offsets_up_to_1e12_agrees_with_the_morph_at_the_origin(method):
    near = shapemorph.morph(STAR, HEART, method=method)
    ref, ref_frame = near.frames(TS), near.frame_polygons([0.25, 0.5])
    for offset in (np.array([1e9, 1e9]), np.array([1e12, -1e12]), np.array([-3e12, 5.0])):
        far = shapemorph.morph(STAR + offset, HEART + offset, method=method)
        assert np.array_equal(far.pairs, near.pairs)
        frames = far.frames(TS)
        assert frames.shape == ref.shape and np.isfinite(frames).all()
        # 1e-6 of the size, and within two spacings of the floats that far out.
        ulp = np.spacing(np.abs(offset).max())
        assert np.abs(frames - offset - ref).max() <= min(1e-6 * SIZE, 2 * ulp + 1e-9 * SIZE)
        assert np.abs(far.frame_polygons([0.25, 0.5]) - offset - ref_frame).max() <= 1e-6 * SIZE
        # The ends hold the inputs' own vertices bit for bit.
        for end, given in ((frames[0], STAR + offset), (frames[-1], HEART + offset)):
            assert {tuple(p) for p in given} <= {tuple(p) for p in end}


def test_pins_far_off_the_origin_land_on_their_rows():
    offset = np.array([1e12, 1e12])
    m = shapemorph.morph(STAR + offset, HEART + offset, pins=[(offset + (0, 500), offset + (0, -450))])
    near = shapemorph.morph(STAR, HEART, pins=[((0, 500), (0, -450))])
    assert m.pins[0].row == near.pins[0].row
    np.testing.assert_array_equal(m.frames([0, 1])[:, m.pins[0].row], [m.pins[0].source, m.pins[0].target])


def test_the_unit_frame_is_the_identity_for_ordinary_shapes_and_exact_far_off():
    assert UnitFrame.of(STAR, HEART).identity
    assert UnitFrame.of(STAR + 5 * SIZE, HEART).identity  # near enough: left as it is
    far = STAR + np.array([1e12, 0.0])
    frame = UnitFrame.of(far)
    assert frame.shift[0] == 1e12 and frame.shift[1] == 0.0 and frame.exponent == 0
    unit = frame.to_unit(far)
    np.testing.assert_array_equal(unit, STAR)  # exact
    np.testing.assert_array_equal(frame.from_unit(unit), far)
    huge = UnitFrame.of(STAR * 2.0**100 + 2.0**120)
    assert huge.exponent > 0 and np.abs(huge.to_unit(STAR * 2.0**100 + 2.0**120)).max() < 4


OFFSETS = (np.array([1e9, 1e9]), np.array([1e12, -1e12]), np.array([-3e12, -3e12]), np.array([-3e12, 5.0]))


@pytest.mark.parametrize("timing", ["smooth", "hold"])
def test_chain_at_offsets_up_to_1e12_agrees_with_the_chain_at_the_origin(timing):
    # The segment after the first starts on the previous segment's aligned target, whose inserted
    # vertices far off hold only the last bits of their coordinates: unless the whole chain works
    # in one exact unit frame they no longer merge with the next key's vertices.
    keys, ts = [STAR, HEART, STAR[::-1] * 0.75, HEART], np.linspace(0.0, 1.0, 13)
    near = shapemorph.sequence(keys, timing=timing)
    ref = near.frames(ts)
    for offset in OFFSETS:
        far = shapemorph.sequence([k + offset for k in keys], timing=timing)
        assert [m.n_vertices for m in far.segments] == [m.n_vertices for m in near.segments]
        frames = far.frames(ts)
        assert frames.shape == ref.shape and np.isfinite(frames).all()
        assert np.abs(frames - offset - ref).max() <= 1e-6 * SIZE
        for t, key in zip(far.key_times, keys):  # every key's own vertices, bit for bit
            assert {tuple(p) for p in key + offset} <= {tuple(p) for p in far(t)}


def test_chain_pins_far_off_the_origin_hold_their_points():
    pins = {0: [((0, 500), (0, -450))], 1: [((0, -450), (0, 500))]}
    near = shapemorph.sequence([STAR, HEART, STAR], pins=pins)
    offset = np.array([1e12, -3e12])
    far_pins = {s: [(np.add(p, offset), np.add(q, offset)) for p, q in v] for s, v in pins.items()}
    far = shapemorph.sequence([STAR + offset, HEART + offset, STAR + offset], pins=far_pins)
    assert far.n_vertices == near.n_vertices
    for (s, pin), (_, ref) in zip(far.pins, near.pins):
        assert pin.row == ref.row
        np.testing.assert_array_equal(np.subtract(pin.given_source, offset), ref.given_source)
        t0, t1 = far.key_times[s], far.key_times[s + 1]
        np.testing.assert_array_equal(far.frames([t0, t1])[:, pin.row], [pin.source, pin.target])
        np.testing.assert_allclose(np.subtract(pin.source, offset), ref.source, atol=1e-6 * SIZE)
    # The chain's own pins (Pin objects, in the keys' coordinates) given again pin the same rows.
    again = shapemorph.sequence([STAR + offset, HEART + offset, STAR + offset],
                                pins={s: [p for t, p in far.pins if t == s] for s in (0, 1)})
    assert [p.row for _, p in again.pins] == [p.row for _, p in far.pins]
    assert [(p.source, p.target) for _, p in again.pins] == [(p.source, p.target) for _, p in far.pins]


def _frames(doc):
    return np.array([np.concatenate([np.array(c) for c in f["contours"]]) for f in doc["frames"]])


def test_commands_far_off_the_origin_write_what_they_write_at_the_origin(tmp_path):
    # morph (a chain, pinned by coordinates), batch (a chain and a pair) and align, at 0 and at 1e12.
    import json

    from shapemorph.cli import main

    docs = {}
    for name, off in (("near", 0.0), ("far", 1e12)):
        d = tmp_path / name
        d.mkdir()
        for key, pts in (("star", STAR), ("heart", HEART)):
            (d / f"{key}.json").write_text(json.dumps((pts + off).tolist()))
        keys = [d / "star.json", d / "heart.json", d / "star.json"]
        pin = f"1@{off:.0f},{off - 450:.0f}:{off:.0f},{off + 500:.0f}"
        assert main(["morph", *map(str, keys), "-o", str(d / "chain.json"), "--frames", "9", "--pin", pin, "-q"]) == 0
        rows = [{"inputs": ["star.json", "heart.json", "star.json"], "output": "chain.json", "frames": 9},
                {"source": "star.json", "target": "heart.json", "output": "pair.json", "frames": 9}]
        (d / "m.jsonl").write_text("".join(json.dumps(r) + "\n" for r in rows))
        assert main(["batch", str(d / "m.jsonl"), "-o", str(d / "out"), "--workers", "0", "-q"]) == 0
        assert main(["align", str(keys[0]), str(keys[1]), "-o", str(d / "aligned.json"), "-q"]) == 0
        aligned = json.loads((d / "aligned.json").read_text())
        docs[name] = {"chain": _frames(json.loads((d / "chain.json").read_text())),
                      "batch chain": _frames(json.loads((d / "out" / "chain.json").read_text())),
                      "batch pair": _frames(json.loads((d / "out" / "pair.json").read_text())),
                      "align": np.array([np.concatenate([np.array(c) for c in aligned[s]["contours"]])
                                         for s in ("source", "target")])}
    for what, ref in docs["near"].items():
        far = docs["far"][what]
        assert far.shape == ref.shape, what
        assert np.abs(far - 1e12 - ref).max() <= 1e-6 * SIZE, what
