import numpy as np
import pytest

from shapemorph.correspond.prior import global_alignment, open_alignment
from shapemorph.geometry import resample_uniform


def rot(deg):
    a = np.deg2rad(deg)
    return np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])


def star(n=5, inner=0.4):
    t = np.linspace(0, 2 * np.pi, 2 * n, endpoint=False)
    r = np.where(np.arange(2 * n) % 2 == 0, 1.0, inner)
    return np.c_[r * np.cos(t), r * np.sin(t)]


def blob():
    t = np.linspace(0, 2 * np.pi, 300, endpoint=False)
    r = 1 + 0.3 * np.cos(3 * t) + 0.2 * np.sin(2 * t)
    return np.c_[r * np.cos(t), r * np.sin(t)]


@pytest.mark.parametrize("deg", [-120, -45, 0, 30, 100])
@pytest.mark.parametrize("start", [0.0, 0.37])
def test_prior_recovers_rotation_scale_and_offset(deg, start):
    P = blob()
    Q = resample_uniform(P, True, 211, offset=start) @ rot(deg).T * 1.7 + [3, -2]
    g = global_alignment(P, Q)
    assert np.rad2deg(g.rotation_rad) == pytest.approx(deg, abs=0.5)
    assert g.scale == pytest.approx(1.7, rel=1e-2)
    # source parameter `start` is target parameter 0
    assert min(abs(g.target_param(start)), 1 - abs(g.target_param(start))) < 2e-3
    assert g.residual < 1e-3


def test_symmetric_star_resolves_to_least_rotation():
    P = star()
    Q = resample_uniform(P, True, 97, offset=0.3) @ rot(10).T
    g = global_alignment(P, Q)
    assert np.rad2deg(g.rotation_rad) == pytest.approx(10, abs=1.0)


def test_circle_prior_prefers_no_rotation():
    t = np.linspace(0, 2 * np.pi, 200, endpoint=False)
    C = np.c_[np.cos(t), np.sin(t)]
    g = global_alignment(C, np.roll(C, 37, axis=0) * 2)
    assert abs(g.rotation_rad) < np.deg2rad(2)


def test_open_alignment_fits_rotation():
    x = np.linspace(0, 1, 40)
    P = np.c_[x, x**2]
    g = open_alignment(P, P @ rot(30).T * 2)
    assert np.rad2deg(g.rotation_rad) == pytest.approx(30, abs=1e-6)
    assert g.scale == pytest.approx(2, rel=1e-9)


# --------------------------------------------------------------------------- the orientation rule
import shapemorph  # noqa: E402
from shapemorph.correspond.prior import EVIDENCE_MIN, UPRIGHT_CONE_DEG  # noqa: E402
from shapemorph.correspond.turn_detail import alignment_costs as _alignment_costs, elastic_distance as _elastic_distance  # noqa: E402
from shapemorph.correspond.prior import turn_evidence  # noqa: E402
from shapemorph.errors import InvalidShapeError  # noqa: E402
from shapemorph.geometry.normalise import normalise_invariant  # noqa: E402

# Two different outlines drawn upright: an "L" and a "1" (flag and foot).  The best fit
# of the whole outlines turns the L by about 160 degrees (its foot onto the 1's flag).
GLYPH_L = np.array([(0, 0), (3, 0), (3, 1), (1, 1), (1, 5), (0, 5)], float)
GLYPH_ONE = np.array([(0, 0), (3, 0), (3, 0.8), (2, 0.8), (2, 5), (1.2, 5), (0, 3.9), (0.3, 3.5),
                      (1.1, 4.1), (1.1, 0.8), (0, 0.8)], float)


def warp(P, seed, strength=0.05):
    """A smooth random displacement (a few Gaussian bumps) of an outline."""
    rng = np.random.default_rng(seed)
    size = float(np.ptp(P, axis=0).max())
    centres = P.min(0) + rng.random((4, 2)) * np.ptp(P, axis=0)
    disp = rng.normal(0, strength * size, (4, 2))
    d2 = ((P[:, None, :] - centres[None]) ** 2).sum(-1)
    return P + np.exp(-d2 / (2 * (0.35 * size) ** 2)) @ disp


def cyclic_distance(a, b):
    d = abs(a - b) % 1.0
    return min(d, 1.0 - d)


def test_turned_copies_are_read_turned_under_auto_and_free():
    for name, seed in (("heart", 1), ("person_arms_up", 2)):
        P = shapemorph.example_shape(name)
        Q = resample_uniform(warp(P, seed), True, 301, offset=0.37) @ rot(100).T * 0.8
        for mode in ("auto", "free"):
            g = global_alignment(normalise_invariant(P), normalise_invariant(Q), rotation=mode)
            assert np.rad2deg(g.rotation_rad) == pytest.approx(100, abs=8), (name, mode)
            assert cyclic_distance(g.target_param(0.37), 0.0) < 0.02
            assert not g.upright
        g = global_alignment(normalise_invariant(P), normalise_invariant(Q))
        assert g.turn_evidence > 10.0 * EVIDENCE_MIN  # far from the threshold


def test_different_upright_outlines_are_read_upright_under_auto_and_none():
    P = normalise_invariant(resample_uniform(GLYPH_L, True, 300))
    Q = normalise_invariant(resample_uniform(GLYPH_ONE, True, 260, offset=0.3))
    free = global_alignment(P, Q, rotation="free")
    assert abs(np.rad2deg(free.rotation_rad)) > 120  # the tempting reading
    for mode in ("auto", "none"):
        g = global_alignment(P, Q, rotation=mode)
        assert g.upright and abs(np.rad2deg(g.rotation_rad)) <= UPRIGHT_CONE_DEG + 1e-9
        # The upright reading fits worse than the turned one, but the turned one does not
        # agree in detail: both feet at the bottom, the L's corner at the top left.
        assert g.residual > free.residual
        assert cyclic_distance(g.offset, free.offset) > 0.2
    assert turn_evidence(P, Q) < 0.1  # far below the threshold
    assert global_alignment(P, Q).turn_evidence <= EVIDENCE_MIN  # where bounds settle it, a bound


def test_the_matcher_follows_the_rotation_setting():
    P = resample_uniform(GLYPH_L, True, 300)
    Q = resample_uniform(GLYPH_ONE, True, 260, offset=0.3)
    for mode, upright in (("auto", True), ("none", True), ("free", False)):
        c = shapemorph.match_features(P, Q, rotation=mode)
        assert c.prior.upright == upright, mode
    m = shapemorph.morph(P, Q, rotation="none")
    assert m.frames([0.5]).shape[1] > 0


@pytest.mark.parametrize("turn", [0, 40, 100, -150])
def test_free_is_invariant_to_turning_the_target(turn):
    P = normalise_invariant(shapemorph.example_shape("person_arms_down"))
    Q = normalise_invariant(resample_uniform(warp(shapemorph.example_shape("person_arms_up"), 5), True, 280))
    ref = global_alignment(P, Q, rotation="free")
    g = global_alignment(P, Q @ rot(turn).T, rotation="free")
    assert cyclic_distance(g.offset, ref.offset) < 1e-3
    assert np.angle(np.exp(1j * (g.rotation_rad - ref.rotation_rad - np.deg2rad(turn)))) == pytest.approx(0, abs=1e-3)
    assert g.residual == pytest.approx(ref.residual, rel=1e-6)


@pytest.mark.parametrize("seed", range(6))
def test_none_never_turns_beyond_the_cone(seed):
    rng = np.random.default_rng(seed)
    names = shapemorph.examples.EXAMPLES
    P = shapemorph.example_shape(names[seed % len(names)])
    Q = shapemorph.example_shape(names[(seed + 1) % len(names)]) if seed % 2 else warp(P, seed)
    Q = resample_uniform(Q, True, 250, offset=rng.random()) @ rot(rng.uniform(-180, 180)).T
    g = global_alignment(normalise_invariant(P), normalise_invariant(Q), rotation="none")
    assert abs(np.rad2deg(g.rotation_rad)) <= UPRIGHT_CONE_DEG + 1e-9
    assert g.upright
    # The residual reported is that of the fit held in the cone: at least the free one.
    assert g.residual >= global_alignment(normalise_invariant(P), normalise_invariant(Q), rotation="free").residual


@pytest.mark.parametrize("mode", ["auto", "free", "none"])
def test_a_star_turned_by_100_degrees_reads_as_the_least_turn(mode):
    P = star()
    Q = resample_uniform(P, True, 97, offset=0.3) @ rot(100).T
    g = global_alignment(P, Q, rotation=mode)
    expected = {"auto": 28.0, "free": 28.0, "none": UPRIGHT_CONE_DEG}[mode]  # 100 - 72: a tip one step back
    assert np.rad2deg(g.rotation_rad) == pytest.approx(expected, abs=1.0)


def test_rotation_setting_is_validated():
    with pytest.raises(InvalidShapeError, match="rotation"):
        global_alignment(blob(), blob(), rotation="upright")
    with pytest.raises(InvalidShapeError, match="rotation"):
        shapemorph.MatchParams(rotation="sometimes")


def _elastic_reference(tp, tq, shift, rotation, band):
    """Plain recursion over the same steps (target advances 0, 1 or 2 per source sample)."""
    m = tp.size
    best = {(0, 0): 1 - np.cos(tq[shift % m] - rotation - tp[0])}
    for i in range(1, m):
        for d in range(-band, band + 1):
            prev = [best[(i - 1, e)] for e in (d + 1, d, d - 1) if (i - 1, e) in best]
            if prev:
                best[(i, d)] = min(prev) + 1 - np.cos(tq[(shift + i + d) % m] - rotation - tp[i])
    return best[(m - 1, 0)] / m


def test_elastic_distance_equals_the_plain_recursion():
    rng = np.random.default_rng(4)
    m = 30
    tp, tq = rng.uniform(-np.pi, np.pi, (2, 3, m))
    shift = np.array([0, 7, 29])
    turn = np.array([0.0, 1.0, -2.5])
    band = max(1, int(round(0.08 * m)))
    got = _elastic_distance(_alignment_costs(tp, tq, shift, turn))
    want = [_elastic_reference(tp[r], tq[r], shift[r], turn[r], band) for r in range(3)]
    np.testing.assert_allclose(got, want, rtol=1e-12)


def test_elastic_distance_forgives_sliding_along_the_outline():
    # The same turning function, reparametrised smoothly: (almost) no distance.
    m = 256
    u = np.arange(m) / m
    tp = np.angle(np.exp(1j * (2 * np.pi * u + 0.8 * np.sin(6 * np.pi * u))))
    v = u + 0.02 * np.sin(2 * np.pi * u)
    tq = np.angle(np.exp(1j * (2 * np.pi * v + 0.8 * np.sin(6 * np.pi * v) + 0.7)))
    d = _elastic_distance(_alignment_costs(tp[None], tq[None], np.array([0]), np.array([0.7])))[0]
    rigid = np.mean(1 - np.cos(tq - 0.7 - tp))
    assert d < 0.1 * rigid


def test_elastic_distance_lies_between_its_bounds():
    # The bounds that let global_alignment skip the alignment: the straight path's mean
    # cost from above, the mean of each source sample's least cost from below.
    rng = np.random.default_rng(8)
    tp, tq = rng.normal(0, 0.6, (2, 5, 256)).cumsum(axis=2) * 0.1
    cost = _alignment_costs(tp, tq, rng.integers(0, 256, 5), rng.uniform(-1, 1, 5))
    d = _elastic_distance(cost)
    assert np.all(cost.min(axis=2).mean(axis=1) <= d + 1e-15)
    assert np.all(d <= cost[:, :, cost.shape[2] // 2].mean(axis=1) + 1e-15)


@pytest.mark.parametrize("seed", range(8))
def test_the_reported_evidence_decides_the_reading(seed):
    rng = np.random.default_rng(seed)
    names = shapemorph.examples.EXAMPLES
    P = normalise_invariant(shapemorph.example_shape(names[seed % len(names)]))
    Q = warp(shapemorph.example_shape(names[(seed // 2) % len(names)]), seed, 0.08)
    Q = normalise_invariant(resample_uniform(Q, True, 200, offset=rng.random()) @ rot(rng.uniform(-150, 150)).T)
    g, exact = global_alignment(P, Q), turn_evidence(P, Q)
    # The bounds settle it as the full evidence does.
    assert (g.turn_evidence > EVIDENCE_MIN) == (exact > EVIDENCE_MIN) or (np.isnan(g.turn_evidence) and np.isnan(exact))
    free = global_alignment(P, Q, rotation="free")
    assert np.isnan(exact) == (abs(np.rad2deg(free.rotation_rad)) <= UPRIGHT_CONE_DEG)
    if np.isfinite(exact):
        assert g.upright == (exact <= EVIDENCE_MIN)


def _evidence_parts(P, Q):
    """``(rho, D_f, D_u)`` of a pair, recomputed from the readings and the elastic distance."""
    from shapemorph.correspond import prior, turn_detail

    free, held = global_alignment(P, Q, rotation="free"), global_alignment(P, Q, rotation="none")
    (zs, ws), _, _, _ = prior._sampled(P, Q, 512)
    tp, tq = turn_detail._turning(zs), turn_detail._turning(ws)
    m = tp.shape[1]

    def detail(k, turn):
        shift = np.array([int(round(k * m / 512)) % m])
        return float(_elastic_distance(_alignment_costs(tp, tq, shift, np.array([turn])))[0])

    k_f, k_u = int(round(free.offset * 512)) % 512, int(round(held.offset * 512)) % 512
    cone = np.deg2rad(UPRIGHT_CONE_DEG)
    d_f = detail(k_f, float(free.rotations_rad[k_f]))
    d_u = detail(k_u, float(np.clip(free.rotations_rad[k_u], -cone, cone)))
    return held.residual / free.residuals[k_f], d_f, d_u


def test_the_evidence_weighs_the_detail_at_both_readings():
    """``rho (DETAIL_SCALE / D_f)^2 (D_u / D_f)^2`` recomputed from its parts."""
    from shapemorph.correspond.turn_detail import DETAIL_SCALE

    P = normalise_invariant(resample_uniform(GLYPH_L, True, 300))
    Q = normalise_invariant(resample_uniform(GLYPH_ONE, True, 260, offset=0.3))
    rho, d_f, d_u = _evidence_parts(P, Q)
    assert turn_evidence(P, Q) == pytest.approx(rho * (DETAIL_SCALE / d_f) ** 2 * (d_u / d_f) ** 2, rel=1e-6)


def test_two_upright_outlines_that_also_agree_upright_are_not_turned():
    """Colorado onto Utah fits better a quarter turn round, and agrees in detail there, but about
    as well upright: a posed copy agrees far better turned than upright (``D_u``)."""
    from pathlib import Path

    real = Path(__file__).resolve().parents[2] / "benchmarks" / "data" / "real"

    def outer(folder, side):
        import json
        return np.asarray(json.loads((real / folder / f"{side}.json").read_text())["contours"][0], float)

    P = normalise_invariant(outer("state_california__state_colorado", "target"))
    Q = normalise_invariant(outer("state_utah__state_west_virginia", "source"))
    free = global_alignment(P, Q, rotation="free")
    assert abs(np.rad2deg(free.rotation_rad)) > 60  # the tempting reading
    g = global_alignment(P, Q)
    assert g.upright and g.turn_evidence < EVIDENCE_MIN
    # Weighed by the detail at the turned reading alone (rho (DETAIL_SCALE / D_f)^2 > 1) it turned.
    from shapemorph.correspond.turn_detail import DETAIL_SCALE

    rho, d_f, d_u = _evidence_parts(P, Q)
    assert rho * (DETAIL_SCALE / d_f) ** 2 > 1.0 and d_u < 2.0 * d_f


def test_a_reading_held_in_the_cone_is_upright_however_it_rounds():
    # Held at the cone's edge, the rotation is 5 degrees give or take the last bit.
    from shapemorph.examples import example_shape

    P = np.asarray(example_shape("person_arms_down"))
    for deg in np.linspace(10.0, 170.0, 33):
        a = np.radians(deg)
        R = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
        for offset in (0.0, 1e3, 1e6):
            g = global_alignment(P + offset, 1.3 * P @ R.T + offset, rotation="none")
            assert g.upright, (deg, offset)


def test_the_reading_near_an_offset_is_the_local_minimum_nearest_to_it():
    # An asymmetric quadrilateral-ish outline: its turned copies by a quarter are other readings.
    t = np.linspace(0, 2 * np.pi, 400, endpoint=False)
    r = 1.0 + 0.3 * np.cos(4 * t) + 0.05 * np.cos(t)
    P = np.c_[r * np.cos(t), r * np.sin(t)]
    g = global_alignment(P, P.copy(), rotation="free")
    assert g.reading_near(g.offset) == g.offset
    assert g.reading_near(g.offset + 0.01) == g.offset  # pins a little off the reading keep it
    other = g.reading_near(g.offset + 0.24)  # near the copy turned by a quarter
    assert abs(np.mod(other - g.offset - 0.25 + 0.5, 1.0) - 0.5) < 0.01
    minima = np.flatnonzero((g.residuals <= np.roll(g.residuals, 1)) & (g.residuals <= np.roll(g.residuals, -1)))
    assert np.isclose(other * g.residuals.size, minima).any() or other == g.offset
