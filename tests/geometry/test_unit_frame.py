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
