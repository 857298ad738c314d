"""Shapes of several contours: the Shape value, the morph of such shapes, and the CLI on them."""

import json
from pathlib import Path

import numpy as np
import pytest

shapely = pytest.importorskip("shapely")
from shapely.geometry import LinearRing, Point, Polygon  # noqa: E402

from shapemorph.errors import InvalidShapeError  # noqa: E402
from shapemorph.geometry.contour import signed_area  # noqa: E402
from shapemorph import Morph, morph  # noqa: E402
from shapemorph.shape import as_shape  # noqa: E402

morph_shapes = morph

BENCH = Path(__file__).resolve().parents[1] / "benchmarks" / "data" / "real"
FONTS = Path("/usr/share/fonts/truetype/dejavu")


# --------------------------------------------------------------------------- shapes
def circle(r=1.0, c=(0.0, 0.0), n=64):
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    return np.column_stack([c[0] + r * np.cos(t), c[1] + r * np.sin(t)])


def bench(pair, side):
    path = BENCH / pair / f"{side}.json"
    if not path.exists():
        pytest.skip(f"{path} not present (the bench lives in ../shared)")
    return [np.asarray(c, float) for c in json.loads(path.read_text())["contours"]]


# Two "fonts" of A: a sans one, and one with serifs, a flat apex and a lower bar.
A_SANS = [np.array([(0, 0), (0.2, 0), (0.3, 0.3), (0.7, 0.3), (0.8, 0), (1, 0), (0.6, 1), (0.4, 1)], float),
          np.array([(0.37, 0.42), (0.5, 0.8), (0.63, 0.42)], float)]
A_SERIF = [np.array([(-0.1, 0), (0.3, 0), (0.3, 0.06), (0.22, 0.06), (0.3, 0.28), (0.7, 0.28), (0.78, 0.06),
                     (0.7, 0.06), (0.7, 0), (1.1, 0), (1.1, 0.06), (1.0, 0.06), (0.55, 1.05), (0.45, 1.05),
                     (0.0, 0.06), (-0.1, 0.06)], float),
           np.array([(0.36, 0.38), (0.5, 0.75), (0.64, 0.38)], float)]
I_SHAPE = [np.array([(-0.1, 0), (0.1, 0), (0.1, 1), (-0.1, 1)], float), circle(0.13, (0, 1.3), 32)]
J_SHAPE = [np.array([(-0.1, 1), (-0.1, 0.05), (-0.3, -0.12), (-0.5, -0.12), (-0.5, -0.3), (-0.25, -0.3),
                     (0.02, -0.2), (0.1, 0.0), (0.1, 1)], float), circle(0.13, (0, 1.3), 32)]

B_8 = "glyph_B_dejavusans__glyph_eight_dejavusans"
O_A = "glyph_o_lower_dejavusans__glyph_a_lower_dejavusans"

PAIRS = {
    "o_B": lambda: (bench(O_A, "source"), bench(B_8, "source")),
    "A_two_fonts": lambda: (A_SANS, A_SERIF),
    "8_B": lambda: (bench(B_8, "target"), bench(B_8, "source")),
    "i_j": lambda: (I_SHAPE, J_SHAPE),
    "ring_disc": lambda: ([circle(), circle(0.5)], [circle()]),
    "disc_ring": lambda: ([circle()], [circle(), circle(0.5)]),
    "two_discs_disc": lambda: ([circle(), circle(0.4, (2.0, 0.0), 32)], [circle(1.2, (0.2, 0.0))]),
}


def contour_frames(m, ts):
    """The frames of ``m`` at ``ts`` as lists of contours."""
    return [m.layout.contours(f) for f in m.frames(ts)]


# --------------------------------------------------------------------------- checks
def _point(c):
    return np.ptp(c, axis=0).max() <= 1e-12 * max(1.0, float(np.abs(c).max()))


def frame_problems(frame, holes, parents):
    """Messages for holes outside their outer contour and contours crossing one another."""
    problems = []
    polys = {k: Polygon(c) for k, c in enumerate(frame) if not _point(c)}
    for k, c in enumerate(frame):
        if holes[k]:
            p = parents[k]
            if p not in polys:
                problems.append(f"hole {k}: its outer contour {p} is a point")
            elif not polys[p].contains(Point(c[0]) if k not in polys else polys[k]):
                problems.append(f"hole {k} escapes contour {p}")
    outers = [k for k in polys if not holes[k]]
    bodies = {k: Polygon(frame[k], holes=[frame[h] for h in polys if holes[h] and parents[h] == k])
              for k in outers}
    for i, a in enumerate(outers):
        for b in outers[i + 1:]:
            if bodies[a].intersects(bodies[b]):
                problems.append(f"parts {a} and {b} intersect")
    inner = [k for k in polys if holes[k]]
    for i, a in enumerate(inner):
        for b in inner[i + 1:]:
            if parents[a] == parents[b] and polys[a].intersects(polys[b]):
                problems.append(f"holes {a} and {b} intersect")
    return problems


def same_polygon(a, b, rel=1e-9):
    pa, pb = Polygon(a), Polygon(b)
    return pa.symmetric_difference(pb).area <= rel * max(pa.area, pb.area)


# --------------------------------------------------------------------------- Shape
def test_as_shape_orients_and_nests():
    shape = as_shape([circle(0.5)[::-1].copy(), circle(1.0)[::-1].copy()])  # both clockwise, hole first
    assert shape.holes == (True, False) and shape.parents == (1, -1)
    assert signed_area(shape.contours[1]) > 0 > signed_area(shape.contours[0])
    assert shape.outers == (1,) and shape.holes_of(1) == (0,)


def test_as_shape_with_given_flags():
    shape = as_shape([circle(), circle(0.5)[::-1]], holes=[False, True], parents=[-1, 0])
    assert shape.holes == (False, True) and shape.parents == (-1, 0)
    # nonzero: an inner contour running the same way is filled on both sides, not a hole.
    same_way = as_shape([circle(), circle(0.5)], fill_rule="nonzero")
    assert same_way.holes == (False, False)
    assert as_shape(circle()).n_contours == 1
    assert as_shape(shape) is shape


def test_shape_is_immutable_and_does_not_alias_input():
    pts = circle()
    shape = as_shape([pts])
    pts[0] = 99.0
    assert shape.contours[0][0, 0] != 99.0
    with pytest.raises(ValueError):
        shape.contours[0][0, 0] = 1.0
    with pytest.raises(AttributeError):
        shape.holes = (True,)  # type: ignore[misc]


@pytest.mark.parametrize(
    "kwargs",
    [
        dict(contours=[circle(), circle(0.5, (5, 5))], holes=[False, True]),  # hole outside everything
        dict(contours=[circle(), circle(0.5)], holes=[True]),
        dict(contours=[circle(), circle(0.5)], parents=[-1, 0]),
        dict(contours=[]),
        dict(contours=[np.zeros((2, 2))]),
    ],
)
def test_as_shape_rejects_bad_input(kwargs):
    contours = kwargs.pop("contours")
    with pytest.raises(InvalidShapeError):
        as_shape(contours, **kwargs)


def test_an_open_curve_cannot_be_a_hole():
    with pytest.raises(InvalidShapeError, match="open curve cannot be a hole"):
        as_shape([circle(), circle(0.2)], closed=[True, False], holes=[False, True])


# --------------------------------------------------------------------------- the morph
@pytest.fixture(scope="module", params=sorted(PAIRS))
def pair(request):
    src, tgt = PAIRS[request.param]()
    return request.param, as_shape(src), as_shape(tgt), morph_shapes(src, tgt)


def test_holes_stay_inside_and_parts_stay_apart(pair):
    name, _, _, sm = pair
    ts = np.linspace(0.0, 1.0, 21)
    bad = {float(t): p for t, f in zip(ts, contour_frames(sm, ts)) if (p := frame_problems(f, sm.holes, sm.parents))}
    assert not bad, f"{name}: {bad}"


def test_ends_reproduce_the_inputs(pair):
    name, src, tgt, sm = pair
    first, last = contour_frames(sm, [0.0, 1.0])
    for k, (i, j) in enumerate(sm.contour_pairs):
        for frame, shape, idx in ((first, src, i), (last, tgt, j)):
            if idx < 0:
                assert _point(frame[k]), f"{name}: contour {k} should be a point at this end"
            else:
                assert same_polygon(frame[k], shape.contours[idx]), f"{name}: contour {k}"
                assert (signed_area(frame[k]) < 0) == shape.holes[idx]


def test_frames_are_stable_and_continuous(pair):
    name, _, _, sm = pair
    ts = np.linspace(0.0, 1.0, 101)
    frames = contour_frames(sm, ts)
    assert len(frames) == 101
    for k in range(sm.n_contours):
        stack = np.stack([f[k] for f in frames])
        assert np.isfinite(stack).all()
        step = np.linalg.norm(np.diff(stack, axis=0), axis=-1).max()
        diag = max(sm.source_shape.diagonal, sm.target_shape.diagonal)
        assert step < 0.1 * diag, f"{name}: contour {k} jumps by {step / diag:.3f} of the diagonal"
    # Orientation is kept at every t (outer CCW, holes CW) while a contour has area.
    for f in frames[1:-1]:
        for k, c in enumerate(f):
            assert (signed_area(c) < 0) == sm.holes[k]


def test_expected_pairs():
    assert morph_shapes([circle(), circle(0.5)], [circle()]).contour_pairs == [(0, 0), (1, -1)]
    assert morph_shapes([circle()], [circle(), circle(0.5)]).contour_pairs == [(0, 0), (-1, 1)]
    two = morph_shapes([circle(), circle(0.4, (2.0, 0.0), 32)], [circle(1.2, (0.2, 0.0))])
    assert two.contour_pairs == [(0, 0), (1, -1)] and two.holes == (False, False)
    assert morph_shapes(I_SHAPE, J_SHAPE).contour_pairs == [(0, 0), (1, 1)]


def test_vanishing_hole_shrinks_inside_the_disc():
    sm = morph_shapes([circle(), circle(0.5)], [circle()])
    ts = np.linspace(0, 1, 11)
    size = [np.ptp(f[1], axis=0).max() for f in contour_frames(sm, ts)]
    assert np.all(np.diff(size) < 0) and size[-1] == 0.0


def test_parts_move_together_with_the_whole():
    # i into the same i turned by 60 degrees about a far point: every part turns alike.
    ang = np.deg2rad(60)
    R = np.array([[np.cos(ang), -np.sin(ang)], [np.sin(ang), np.cos(ang)]])
    centre = np.array([3.0, -1.0])
    target = [(c - centre) @ R.T + centre for c in I_SHAPE]
    sm = morph_shapes(I_SHAPE, target)
    half = sm.layout.contours(sm(0.5))
    # Each contour at t = 0.5 is its source turned by ~30 degrees, and the dot
    # sits where that rotation of the whole shape puts it relative to the stem.
    z = [c @ np.array([1.0, 1.0j]) for c in half]
    z0 = [c @ np.array([1.0, 1.0j]) for c in sm.layout.contours(sm(0.0))]  # same vertices as the frames
    for a, b in zip(z0, z):
        aa, bb = a - a.mean(), b - b.mean()
        rot = np.angle(np.vdot(aa, bb))
        assert np.rad2deg(rot) == pytest.approx(30.0, abs=3.0)
    gap0 = z0[1].mean() - z0[0].mean()
    gap = z[1].mean() - z[0].mean()
    assert np.rad2deg(np.angle(gap / gap0)) == pytest.approx(30.0, abs=3.0)
    assert abs(gap) == pytest.approx(abs(gap0), rel=0.05)


def test_subpath_order_does_not_change_the_frames():
    src, tgt = A_SANS + [circle(0.1, (2, 0.5), 24)], A_SERIF + [circle(0.12, (2, 0.5), 24)]
    a = morph_shapes(src, tgt)
    b = morph_shapes(src[::-1], tgt[1:] + tgt[:1])
    fa, fb = a.layout.contours(a(0.5)), b.layout.contours(b(0.5))
    for k, (i, j) in enumerate(a.contour_pairs):
        kb = next(q for q, (ii, jj) in enumerate(b.contour_pairs) if ii == len(src) - 1 - i)
        assert same_polygon(fa[k], fb[kb], rel=1e-3)


def test_linear_baseline_and_user_pairs():
    sm = morph_shapes(bench_or_blocks()[0], bench_or_blocks()[1], method="linear")
    assert isinstance(sm, Morph) and sm.method == "linear"
    frames = contour_frames(sm, [0.0, 0.5, 1.0])
    assert len(frames) == 3 and len(frames[1]) == sm.n_contours
    swapped = morph_shapes(*bench_or_blocks(), contour_pairs=[(1, 2), (2, 1)])
    assert (1, 2) in swapped.contour_pairs and (2, 1) in swapped.contour_pairs


def bench_or_blocks():
    u = np.linspace(0, 1, 4, endpoint=False)

    def rect(x0, y0, x1, y1):
        return np.vstack([np.column_stack([x0 + u * (x1 - x0), np.full(4, y0)]),
                          np.column_stack([np.full(4, x1), y0 + u * (y1 - y0)]),
                          np.column_stack([x1 - u * (x1 - x0), np.full(4, y1)]),
                          np.column_stack([np.full(4, x0), y1 - u * (y1 - y0)])])

    return ([rect(0, 0, 1, 2), rect(0.25, 1.2, 0.75, 1.75), rect(0.25, 0.25, 0.75, 1.0)],
            [rect(0, 0, 1.2, 2), rect(0.3, 1.2, 0.8, 1.7), rect(0.3, 0.3, 0.8, 0.95)])


def test_invalid_options():
    with pytest.raises(ValueError):
        morph_shapes(circle(), circle(), method="warp")
    sm = morph_shapes([circle(), circle(0.5)], [circle()])
    with pytest.raises(ValueError):
        sm.frames([1.5])


@pytest.mark.skipif(not BENCH.is_dir(), reason="../shared/bench/real not present")
@pytest.mark.parametrize("pair_dir", sorted(p.name for p in BENCH.glob("glyph_*")) if BENCH.is_dir() else [])
def test_bench_glyphs_have_no_escaping_hole_or_crossing_part(pair_dir):
    sm = morph_shapes(bench(pair_dir, "source"), bench(pair_dir, "target"))
    ts = np.linspace(0, 1, 101)
    bad = [float(t) for t, f in zip(ts, contour_frames(sm, ts)) if frame_problems(f, sm.holes, sm.parents)]
    assert not bad


@pytest.mark.skipif(not (FONTS / "DejaVuSerif.ttf").exists(), reason="DejaVu fonts not installed")
def test_system_fonts_A_sans_to_serif():
    pytest.importorskip("fontTools")
    from shapemorph import read

    src = read(f"{FONTS / 'DejaVuSans.ttf'}:A")
    tgt = read(f"{FONTS / 'DejaVuSerif.ttf'}:A")
    sm = morph_shapes(src, tgt)
    assert sorted(sm.holes) == [False, True]
    ts = np.linspace(0, 1, 21)
    assert not [t for t, f in zip(ts, contour_frames(sm, ts)) if frame_problems(f, sm.holes, sm.parents)]


# --------------------------------------------------------------------------- CLI
def _write_shape(path, contours):
    shape = as_shape(contours)  # holes by even-odd, oriented: the file's nonzero rule agrees
    path.write_text(json.dumps({"contours": [c.tolist() for c in shape.contours]}))
    return str(path)


def test_cli_json_lists_every_contour(tmp_path):
    from shapemorph.cli import main

    src = _write_shape(tmp_path / "ring.json", [circle(), circle(0.5)])
    dst = _write_shape(tmp_path / "disc.json", [circle(1.2)])
    out = tmp_path / "out.json"
    assert main(["morph", src, dst, "-o", str(out), "--frames", "5", "-q"]) == 0
    doc = json.loads(out.read_text())
    assert doc["holes"] == [False, True] and doc["parents"] == [-1, 0]
    assert doc["contour_pairs"] == [[0, 0], [1, -1]]
    assert all(len(f["contours"]) == 2 for f in doc["frames"])
    assert len(doc["frames"]) == 5


def test_cli_single_contour_json_keeps_its_keys(tmp_path):
    from shapemorph.cli import main

    src = _write_shape(tmp_path / "a.json", [circle()])
    dst = _write_shape(tmp_path / "b.json", [circle(2.0, n=40)])
    out = tmp_path / "out.json"
    assert main(["morph", src, dst, "-o", str(out), "--frames", "3", "-q"]) == 0
    doc = json.loads(out.read_text())
    # The keys of a single contour's document (keys are only ever added), and the layout.
    assert {"frames", "source_features", "target_features", "pairs", "method"} <= set(doc)
    assert doc["holes"] == [False] and doc["contour_pairs"] == [[0, 0]] and doc["closed"] == [True]
    assert all(len(f["contours"]) == 1 for f in doc["frames"])


def test_cli_contour_pairs_and_svg_with_holes(tmp_path):
    from shapemorph.cli import main

    src_c, dst_c = bench_or_blocks()
    src = _write_shape(tmp_path / "a.json", src_c)
    dst = _write_shape(tmp_path / "b.json", dst_c)
    out = tmp_path / "out.json"
    assert main(["morph", src, dst, "-o", str(out), "--frames", "3", "-q", "--contour-pairs", "1:2,2:1"]) == 0
    assert [1, 2] in json.loads(out.read_text())["contour_pairs"]
    svg = tmp_path / "out.svg"
    assert main(["morph", src, dst, "-o", str(svg), "--frames", "3", "-q"]) == 0
    text = svg.read_text()
    assert "evenodd" in text or "nonzero" in text
    assert main(["morph", src, dst, "-o", str(out), "-q", "--contour-pairs", "0:1"]) == 1
    with pytest.raises(SystemExit):
        main(["morph", src, dst, "-o", str(out), "-q", "--contour-pairs", "zero"])


@pytest.mark.parametrize("pair", ["o_B", "A_two_fonts", "two_discs_disc", "ring_disc"])
def test_size_correction_moves_the_total_area_towards_the_reference(pair):
    src, tgt = PAIRS[pair]()
    ts = np.linspace(0, 1, 21)

    def total_areas(frames, holes):
        return np.array([sum((-1 if h else 1) * Polygon(c).area for c, h in zip(f, holes) if not _point(c))
                         for f in frames])

    raw = morph_shapes(src, tgt, method="hierarchical", size_correction=None)
    fixed = morph_shapes(src, tgt, method="hierarchical")
    A_raw = total_areas(contour_frames(raw, ts), raw.holes)
    A_fix = total_areas(contour_frames(fixed, ts), fixed.holes)
    ref = ((1 - ts) * np.sqrt(A_raw[0]) + ts * np.sqrt(A_raw[-1])) ** 2
    dev_raw, dev_fix = np.abs(A_raw / ref - 1), np.abs(A_fix / ref - 1)
    assert dev_raw.max() > 0.02  # there is something to correct
    reachable = (A_raw / ref > 1 / 1.25**2) & (A_raw / ref < 1.25**2)
    np.testing.assert_allclose(A_fix[reachable], ref[reachable], rtol=1e-9)
    assert np.all(dev_fix <= dev_raw + 1e-12)
    # All contours are scaled together: each frame is the raw one scaled about one point.
    for a, b in zip(raw.frames(ts), fixed.frames(ts)):
        d_a = np.linalg.norm(a[:, None] - a[None, ::5], axis=-1)
        d_b = np.linalg.norm(b[:, None] - b[None, ::5], axis=-1)
        big = d_a > 1e-6 * d_a.max()
        ratio = d_b[big] / d_a[big]
        assert np.ptp(ratio) < 1e-8 * ratio.mean()
    np.testing.assert_array_equal(fixed.frames([0.0, 1.0]), raw.frames([0.0, 1.0]))


@pytest.mark.parametrize("pair", ["o_B", "A_two_fonts", "two_discs_disc"])
def test_sparse_joint_solve_equals_the_dense_one(pair, monkeypatch):
    import shapemorph.interpolate.arap as arap

    src, tgt = PAIRS[pair]()
    ts = np.linspace(0, 1, 7)
    dense = morph_shapes(src, tgt).frames(ts)
    monkeypatch.setattr(arap, "_DENSE_MAX", 0)
    sparse = morph_shapes(src, tgt).frames(ts)
    np.testing.assert_allclose(sparse, dense, rtol=0, atol=1e-9 * max(1.0, np.abs(dense).max()))


@pytest.mark.parametrize("scale", [1e-300, 1e-200, 1e-100, 1e-30, 1e100, 1e300])
def test_several_contours_far_from_unit_size(scale):
    # Computed at a power-of-two unit size: the same morph, and the ends bit for bit.
    src, tgt = PAIRS["ring_disc"]()
    ts = np.linspace(0, 1, 5)
    ref = contour_frames(morph_shapes(src, tgt), ts)
    sm = morph_shapes([c * scale for c in src], [c * scale for c in tgt])
    got = contour_frames(sm, ts)
    for fr, fg in zip(ref[1:-1], got[1:-1]):
        for a, b in zip(fr, fg):
            np.testing.assert_allclose(b / scale, a, rtol=0, atol=1e-9)
    # Frame 0 holds every input vertex exactly (aligning only inserts vertices).
    frame0 = {tuple(p) for c in got[0] for p in c.tolist()}
    assert {tuple(p) for c in src for p in (c * scale).tolist()} <= frame0
    outer = max(got[0], key=lambda c: np.ptp(c))
    assert np.isclose(np.ptp(outer[:, 0]), 2 * scale, rtol=1e-6)


def test_a_part_with_no_partner_keeps_in_proportion_with_the_whole_shape_on_straight_paths():
    # A clock face whose hands, off to one side, become a long wave: the circle has no partner,
    # and the matched rows (the three points of the hands) grow ten times, the whole shape not.
    hands = np.array([[60.0, 6.0], [60.0, 12.0], [64.0, 14.0]])
    src = as_shape([circle(10.0, (12.0, 12.0), n=96), hands], closed=[True, False])
    x = np.linspace(40.0, 120.0, 60)
    tgt = as_shape([np.c_[x, 12.0 + 20.0 * np.sin((x - 40.0) / 80.0 * 2.0 * np.pi)]], closed=[False])
    m = morph(src, tgt)
    assert m.contour_pairs == [(0, -1), (1, 0)]
    assert m.haste_power == 1 and m.untangle_weight == 0.0  # nothing else shrinks it: the frames show the law
    ts = np.linspace(0.0, 1.0, 21)
    a, b = m.layout.splits[0], m.layout.splits[1]

    def size(F):  # RMS radius of the circle's vertices, whatever it has turned by
        C = F[:, a:b] - F[:, a:b].mean(axis=1, keepdims=True)
        return np.sqrt((C**2).sum(axis=2).mean(axis=1))

    S = m.contours.similarity.scale
    assert S < 2.0
    shown = size(m.frames(ts))
    np.testing.assert_allclose(shown, shown[0] * (1.0 - ts) * ((1.0 - ts) + ts * S), rtol=1e-9, atol=1e-12)
    assert shown.max() <= shown[0] * max(1.0, S**2 / (4.0 * (S - 1.0))) * (1.0 + 1e-9)  # no balloon
