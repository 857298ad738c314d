"""Mirror-symmetric outlines keep a mirror-symmetric correspondence (correspond/mirror.py)."""

import numpy as np
import pytest

import shapemorph
from shapemorph.correspond.mirror import mirror_param, mirrored_pairs
from shapemorph.errors import InvalidShapeError
from shapemorph.geometry.arclength import points_at_params, vertex_params
from shapemorph.geometry.contour import area_centroid


def _subdivide(H, k):
    """The polyline H with every edge cut into k equal pieces (the same curve, k times the vertices)."""
    out = [a + s * (b - a) for a, b in zip(H[:-1], H[1:]) for s in np.arange(k) / k]
    return np.array(out + [H[-1]])


def symmetric(right, k_right=1, k_left=3, start=0.13):
    """A closed outline symmetric about x = 0 from its right half (bottom centre up to top centre),
    each half sampled at its own density, starting at an arbitrary vertex."""
    R = np.asarray(right, float)
    L = R[::-1] * [-1.0, 1.0]
    P = np.vstack([_subdivide(R, k_right)[:-1], _subdivide(L, k_left)[:-1]])
    return np.roll(P, -int(start * len(P)), axis=0)


def ghost(teeth=3):
    a = np.linspace(0.0, np.pi / 2, 12)
    hx = np.linspace(0.0, 1.0, 2 * teeth + 1)
    hy = np.where(np.arange(2 * teeth + 1) % 2 == 0, -1.0, -0.6)
    return np.vstack([np.c_[hx, hy], [[1.0, -0.5], [1.0, 0.0]], np.c_[np.cos(a), np.sin(a)][1:]])


def crown():
    return np.array([[0, -1], [0.8, -1], [0.9, -0.2], [1.0, 0.6], [0.6, 0.1], [0.35, 0.8], [0.0, 0.2]], float)


def reflect(X, centre, axis_rad=np.pi / 2):
    d = np.array([np.cos(axis_rad), np.sin(axis_rad)])
    Y = X - centre
    return centre + 2.0 * (Y @ d)[:, None] * d - Y


def correspondence_asymmetry(P, Q):
    """Mean distance, over Q's diagonal, from the partner of each source point's mirror image to the
    mirror image of its partner (aligned outlines P, Q; both symmetric about their vertical axes)."""
    mP, mQ = reflect(P, area_centroid(P)), reflect(Q, area_centroid(Q))
    k = np.argmin(np.linalg.norm(P[None] - mP[:, None], axis=2), axis=1)
    return float(np.linalg.norm(Q[k] - mQ, axis=1).mean() / np.linalg.norm(Q.max(0) - Q.min(0)))


@pytest.mark.parametrize("shape", [ghost(3), ghost(2), crown()])
def test_the_reflection_of_u_is_c_minus_u(shape):
    P = symmetric(shape)
    c = mirror_param(P)
    assert c is not None
    u = np.random.default_rng(0).random(200)
    diag = np.linalg.norm(P.max(0) - P.min(0))
    err = np.linalg.norm(reflect(points_at_params(P, True, u), area_centroid(P)) - points_at_params(P, True, c - u), axis=1)
    assert err.max() < 2e-3 * diag


def test_a_turned_axis_is_found_where_it_is_looked_for():
    turn = np.radians(37.0)
    R = np.array([[np.cos(turn), -np.sin(turn)], [np.sin(turn), np.cos(turn)]])
    P = symmetric(crown()) @ R.T
    assert mirror_param(P, np.pi / 2 + turn) is not None
    assert mirror_param(P) is None


def lopsided_crown():
    """The crown with its right spike taller than its left."""
    P = symmetric(crown())
    P[np.argmin(np.linalg.norm(P - [1.0, 0.6], axis=1))] = [1.0, 0.75]
    return P


def test_outlines_that_are_not_their_own_mirror_image():
    assert mirror_param(lopsided_crown()) is None
    # The same region outlined with a slit on one side only: the points nearly mirror each other,
    # but the outline is not traced the same way from both sides.
    square = np.array([[0, -1], [1, -1], [1, 1], [0, 1]], float)
    P = symmetric(square, 1, 1)
    P = np.roll(P, -int(np.argmin(np.abs(P[:, 0] + 1) + np.abs(P[:, 1]))), axis=0)
    slit = np.array([[-1.0, 0.0], [-0.2, 0.0], [-0.2, 0.004], [-1.0, 0.004]])
    assert mirror_param(np.vstack([slit, P[1:]])) is None


@pytest.mark.parametrize("scale", [1e-300, 1e-6, 1e6, 1e300])
def test_the_mirror_test_does_not_depend_on_size_or_place(scale):
    P = symmetric(crown())
    c = mirror_param(P)
    with np.errstate(all="raise"):
        assert mirror_param(P * scale) == pytest.approx(c, abs=1e-9)
        assert mirror_param(P + 1e12) == pytest.approx(c, abs=1e-4)  # coordinates rounded at 1e12
    assert mirror_param(lopsided_crown() * scale) is None


def test_mirrored_pairs_pair_mirror_images():
    P, Q = symmetric(ghost(3), 4, 10, 0.13), symmetric(crown(), 10, 4, 0.61)
    u_p, u_q = vertex_params(P, True), vertex_params(Q, True)
    pairs = shapemorph.match_features(P, Q, mirror=False, tangent_warp=False).pairs  # one half matched more than the other
    out = mirrored_pairs(pairs, P, Q)
    assert out.shape[0] > pairs.shape[0]
    c_p, c_q = mirror_param(P), mirror_param(Q)
    step_p = np.diff(np.r_[u_p, 1.0]).max()
    step_q = np.diff(np.r_[u_q, 1.0]).max()
    for i, j in out:
        # The mirror image of every pair is a pair (to a vertex, where the snapping put them).
        du = np.abs((u_p[out[:, 0]] - (c_p - u_p[i]) + 0.5) % 1.0 - 0.5)
        dv = np.abs((u_q[out[:, 1]] - (c_q - u_q[j]) + 0.5) % 1.0 - 0.5)
        assert ((du <= step_p) & (dv <= step_q)).any(), (i, j)
    # Still in order along both outlines, each vertex once.
    w = u_q[out[:, 1]]
    assert np.all(np.diff(out[:, 0]) > 0) and abs(((np.roll(w, -1) - w) % 1.0).sum() - 1.0) < 1e-9


def test_pairs_of_outlines_that_are_not_symmetric_are_kept():
    P, Q = symmetric(ghost(3)), lopsided_crown()
    pairs = np.array([[0, 0], [10, 5], [20, 12]])
    assert np.array_equal(mirrored_pairs(pairs, P, Q), pairs)
    assert np.array_equal(mirrored_pairs(pairs, Q, P), pairs)


@pytest.mark.parametrize("density", [(4, 10), (10, 4), (6, 6)])
def test_a_morph_of_symmetric_outlines_keeps_the_correspondence_symmetric(density):
    P, Q = symmetric(ghost(3), *density, 0.13), symmetric(crown(), *density[::-1], 0.61)
    m, m_free = shapemorph.morph(P, Q), shapemorph.morph(P, Q, mirror=False, tangent_warp=False)
    # The pairs snap to vertices, so symmetric to a fraction of the sparser half's vertex spacing.
    spacing = np.linalg.norm(np.diff(Q, axis=0), axis=1).max() / np.linalg.norm(Q.max(0) - Q.min(0))
    got = correspondence_asymmetry(m.source, m.target)
    assert got < min(0.02, 0.25 * spacing)
    assert correspondence_asymmetry(m_free.source, m_free.target) > 4 * got


def test_the_papers_matcher_and_the_switch_leave_the_pairs_alone():
    P, Q = symmetric(ghost(3)), symmetric(crown(), 3, 1, 0.61)
    a = shapemorph.match_features(P, Q, matcher="paper")
    b = shapemorph.match_features(P, Q, matcher="paper", mirror=False)
    assert np.array_equal(a.pairs, b.pairs)
    with pytest.raises(InvalidShapeError, match="mirror"):
        shapemorph.match_features(P, Q, mirror="yes")


def test_a_turned_reading_is_not_mirrored_about_the_upright_axis():
    # Two outlines symmetric about their vertical axes, read turned by about 39 degrees ("free"): the
    # target is not symmetric about the turned axis, and the mirror image of that reading about the
    # upright axes is another reading, not one to average with.  The prior is kept at prior_sigma
    # (misfit_sigma=0), which gives pairs the upright axes would average.
    P = np.array([[0.4295, 0.1728], [0.3402, 0.2159], [0.1701, 0.3902], [-0.0000, 0.5645], [-0.1134, 0.4483], [-0.2268, 0.3321], [-0.3402, 0.2159], [-0.3998, 0.1872], [-0.4593, 0.1585], [-0.5189, 0.1298], [-0.5938, 0.0327], [-0.6687, -0.0644], [-0.7436, -0.1615], [-0.5897, -0.2064], [-0.4357, -0.2512], [-0.2818, -0.2961], [-0.1879, -0.4057], [-0.0939, -0.5154], [0.0000, -0.6250], [0.1409, -0.4606], [0.2818, -0.2961], [0.5127, -0.2288], [0.7436, -0.1615], [0.6313, -0.0159], [0.5189, 0.1298]])
    Q = np.array([[0.7581, 0.6143], [0.3790, 0.6277], [-0.0000, 0.6411], [-0.7581, 0.6143], [-0.4912, 0.2876], [-0.8781, 0.2374], [-0.8700, -0.3704], [-0.4925, -0.8237], [0.0000, -0.5198], [0.2462, -0.6717], [0.4925, -0.8237], [0.6813, -0.5971], [0.8700, -0.3704], [0.8741, -0.0665], [0.8781, 0.2374], [0.6847, 0.2625], [0.4912, 0.2876], [0.6246, 0.4510]])
    assert mirror_param(P) is not None and mirror_param(Q) is not None
    turned = shapemorph.match_features(P, Q, rotation="free", misfit_sigma=0.0)
    assert not turned.prior.upright and abs(np.degrees(turned.prior.rotation_rad)) > 30
    assert np.array_equal(turned.pairs, shapemorph.match_features(P, Q, rotation="free", misfit_sigma=0.0, mirror=False).pairs)
    # Taken for an upright reading, the same pairs would be averaged with that other reading.
    assert not np.array_equal(mirrored_pairs(turned.pairs, P, Q, turned.prior.rotation_rad, upright=True), turned.pairs)


def test_pairs_whose_mirror_image_is_another_reading_are_kept():
    # A correspondence shifted along the target by s: its mirror image is shifted by c_Q - c_P - s.
    # With s chosen to put the two half a turn apart, they are different readings, not averaged.
    P, Q = symmetric(ghost(3), 4, 10, 0.13), symmetric(crown(), 10, 4, 0.61)
    u_p, u_q = vertex_params(P, True), vertex_params(Q, True)
    shift = (mirror_param(Q) - mirror_param(P) - 0.5) / 2.0
    rows = np.arange(0, len(P), len(P) // 6)[:6]
    cols = np.array([int(np.argmin(np.abs((u_q - u_p[r] - shift + 0.5) % 1.0 - 0.5))) for r in rows])
    pairs = np.column_stack([rows, cols])
    assert np.all(np.diff((u_q[cols] - u_q[cols[0]]) % 1.0) > 0)  # in order along the target
    assert np.array_equal(mirrored_pairs(pairs, P, Q), pairs)
