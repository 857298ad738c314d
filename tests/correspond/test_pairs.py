"""Each contour pair matched and aligned: nesting read on the side that has the contour, exact aligned ends."""

from __future__ import annotations

import numpy as np

from shapemorph.correspond.pairs import aligned_parts, nesting
from shapemorph.shape import as_shape


def _square(x, y, s, hole=False):
    p = np.array([[x, y], [x + s, y], [x + s, y + s], [x, y + s]], float)
    return p[::-1] if hole else p


def test_nesting_reads_each_contour_on_the_side_that_has_it():
    src = as_shape([_square(0, 0, 10), _square(2, 2, 2, hole=True)])
    tgt = as_shape([_square(0, 0, 10), _square(6, 6, 2, hole=True), _square(20, 0, 3)])
    # output contours: the outers paired, the source hole vanishing, the target's hole and part appearing
    sides = [(0, 0), (1, -1), (-1, 1), (-1, 2)]
    holes, parents, closed = nesting(src, tgt, sides)
    assert holes == (False, True, True, False)
    assert parents == (-1, 0, 0, -1)
    assert closed == (True, True, True, True)


def test_aligned_parts_keep_the_alignment_and_add_frame_vertices_on_long_features():
    import shapemorph

    t = np.linspace(0, 2 * np.pi, 200, endpoint=False)
    P = np.column_stack([np.cos(t), np.sin(t)])
    Q = np.column_stack([1.5 * np.cos(t), np.sin(t)])
    corr = shapemorph.morph(P, Q).correspondence
    parts, matched = aligned_parts([corr, None], None, 0.1)
    assert set(parts) == {0}
    s, t_, anchors = parts[0]
    np.testing.assert_array_equal(s, corr.alignment.source)
    np.testing.assert_array_equal(t_, corr.alignment.target)
    np.testing.assert_array_equal(matched[0], corr.alignment.anchors)
    assert set(corr.alignment.anchors) <= set(anchors.tolist())  # frame vertices include the matched features
    from shapemorph.geometry.arclength import cumulative_length

    for side in (s, t_):
        arc = cumulative_length(side, True)
        at = np.append(arc[np.sort(anchors)], arc[anchors.min()] + arc[-1])
        assert np.diff(at).max() <= 0.1 * arc[-1] * 1.05  # no frame edge spans much more than a tenth of the outline
    assert not s.flags.writeable
