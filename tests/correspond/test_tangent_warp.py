import numpy as np
import pytest

from shapemorph.correspond.match import match_features
from shapemorph.correspond.prior import global_alignment
from shapemorph.correspond.tangent_warp import WARP_SAMPLES, tangent_warp, warp_at
from shapemorph.geometry import resample_uniform, vertex_params


def rot(deg):
    a = np.deg2rad(deg)
    return np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])


def tabbed(tab_x, tab_w=1.0, tab_h=2.0, n=400):
    """A 10 x 4 box with a tab on its top edge at x = tab_x .. tab_x + tab_w, counter-clockwise, from (0, 0)."""
    x0, x1 = tab_x, tab_x + tab_w
    corners = np.array([[0, 0], [10, 0], [10, 4], [x1, 4], [x1, 4 + tab_h], [x0, 4 + tab_h], [x0, 4], [0, 4]], float)
    return resample_uniform(corners, True, n)


def blob():
    t = np.linspace(0, 2 * np.pi, 300, endpoint=False)
    r = 1 + 0.3 * np.cos(3 * t) + 0.2 * np.sin(2 * t)
    return np.c_[r * np.cos(t), r * np.sin(t)]


def param_of(P, point):
    return float(vertex_params(P, True)[np.argmin(np.linalg.norm(P - point, axis=1))])


def cyclic_gap(a, b):
    return np.abs(np.mod(np.asarray(a) - b + 0.5, 1.0) - 0.5)


@pytest.mark.parametrize("deg", [0, 40])
def test_a_turned_scaled_copy_warps_uniformly(deg):
    P = blob()
    Q = resample_uniform(P, True, 257, offset=0.3) @ rot(deg).T * 2.0 + [5, 1]
    g = global_alignment(P, Q, rotation="free")
    su, tu = tangent_warp(P, Q, g.offset, g.rotation_rad)
    assert np.all(np.diff(tu) >= 0) and tu[-1] - tu[0] == pytest.approx(1.0)
    assert np.max(cyclic_gap(tu, su + g.offset)) <= 2.0 / WARP_SAMPLES + 1e-9


def test_a_tab_moved_along_the_outline_is_followed():
    P, Q = tabbed(1.0), tabbed(8.0)
    g = global_alignment(P, Q)
    warp = tangent_warp(P, Q, g.offset, g.rotation_rad)
    u_src = param_of(P, [1.5, 6.0])  # the middle of each tab's top
    u_tgt = param_of(Q, [8.5, 6.0])
    predicted = np.mod(warp_at(warp, u_src), 1.0)
    assert cyclic_gap(predicted, u_tgt) < 0.02
    assert cyclic_gap(np.mod(u_src + g.offset, 1.0), u_tgt) > 0.1  # where the uniform prior looks


def test_matching_pairs_the_tab_with_the_moved_tab():
    P, Q = tabbed(1.0), tabbed(8.0)
    c = match_features(P, Q)
    assert c.prior.warp is not None
    src, tgt = c.source.points[c.pairs[:, 0]], c.target.points[c.pairs[:, 1]]
    on_tab = (src[:, 1] > 4.5) | ((np.abs(src[:, 1] - 4) < 0.05) & (np.abs(src[:, 0] - 1.5) < 0.6))
    assert on_tab.sum() >= 2
    np.testing.assert_array_less(np.abs(tgt[on_tab, 0] - 8.5), 0.6)  # onto the moved tab, not the box's top


def test_the_uniform_prior_stays_where_rotation_is_held_or_a_copy_is_turned():
    P, Q = tabbed(1.0), tabbed(8.0)
    assert match_features(P, Q, rotation="none").prior.warp is None
    assert match_features(P, Q, tangent_warp=False).prior.warp is None
    turned = resample_uniform(P, True, 300, offset=0.2) @ rot(70).T
    c = match_features(P, turned)
    assert not c.prior.upright and c.prior.warp is None


def test_the_option_reaches_the_matcher_through_morph():
    import shapemorph

    P, Q = tabbed(1.0), tabbed(8.0)
    assert shapemorph.morph(P, Q).correspondences[0].prior.warp is not None
    assert shapemorph.morph(P, Q, tangent_warp=False).correspondences[0].prior.warp is None


def test_a_symmetric_pair_gets_a_symmetric_warp():
    from shapemorph.correspond.mirror import mirror_axes

    P = tabbed(4.5, tab_w=1.0)  # a box with a tab in the middle of its top: its own mirror image
    Q = tabbed(3.5, tab_w=3.0, tab_h=1.0)
    g = global_alignment(P, Q)
    c_p, c_q = mirror_axes(P, Q, g.rotation_rad, g.upright)
    warp = match_features(P, Q).prior.warp
    u = np.linspace(0.0, 1.0, 97, endpoint=False)
    # The image of a mirrored point is the mirror image of the point's image.
    np.testing.assert_allclose(cyclic_gap(np.mod(warp_at(warp, c_p - u), 1.0), np.mod(c_q - warp_at(warp, u), 1.0)),
                               0.0, atol=1.5 / WARP_SAMPLES)
    assert match_features(P, Q, mirror=False).prior.warp is not None


def test_the_warp_does_not_depend_on_where_the_source_starts():
    P, Q = tabbed(1.0), tabbed(8.0)
    g = global_alignment(P, Q)
    warp = tangent_warp(P, Q, g.offset, g.rotation_rad)
    u = np.linspace(0.0, 1.0, 50, endpoint=False)
    for k in (37, 211):
        moved = np.roll(P, -k, axis=0)
        shift = vertex_params(P, True)[k]  # parameter of the new start on the old outline
        h = global_alignment(moved, Q)
        other = tangent_warp(moved, Q, h.offset, h.rotation_rad)
        np.testing.assert_allclose(cyclic_gap(warp_at(other, np.mod(u - shift, 1.0)), np.mod(warp_at(warp, u), 1.0)),
                                   0.0, atol=1.5 / WARP_SAMPLES)


def test_the_mirrored_warp_keeps_its_order_where_the_axes_sit_half_a_turn_apart():
    # A U onto an inverted T, both symmetric, read at the edge of the upright cone: the mirror
    # image of the warp lies about half a turn from it, where a shift rounded point by point
    # broke the lift and the average ran backwards.
    from shapemorph.correspond.mirror import mirror_axes

    u_shape = np.array([[0, 0], [2.1, 0], [2.1, 3.1], [1.7, 3.1], [1.7, 0.7], [0.4, 0.7], [0.4, 3.1], [0, 3.1]], float)
    t_shape = np.array([[-1.7, 0], [1.7, 0], [1.7, 0.8], [0.6, 0.8], [0.6, 4.5], [-0.6, 4.5], [-0.6, 0.8], [-1.7, 0.8]], float)
    P, Q = resample_uniform(u_shape, True, 300), resample_uniform(t_shape, True, 300)
    c = match_features(P, Q)
    su, tu = c.prior.warp
    assert np.all(np.diff(tu) >= -1e-12) and tu[-1] - tu[0] == pytest.approx(1.0)
    c_p, c_q = mirror_axes(P, Q, c.prior.rotation_rad, c.prior.upright)
    u = np.linspace(0.0, 1.0, 400, endpoint=False)
    np.testing.assert_allclose(cyclic_gap(np.mod(warp_at(c.prior.warp, c_p - u), 1.0),
                                          np.mod(c_q - warp_at(c.prior.warp, u), 1.0)), 0.0, atol=1.5 / WARP_SAMPLES)
