"""Properties that must hold on random simple polygons (hypothesis).

Two generators of simple polygons, 3 to 500 vertices, under random
similarities (scales from 1e-3 to 1e3, offsets, rotations):

- star-shaped: random angles and radii around a centre;
- random-walk: an x-monotone polygon whose upper and lower chains are two
  random walks (not star-shaped in general; jagged), turned at random.

Both are asymmetric almost surely, so the correspondence has no legitimate
ambiguity and must be invariant.  The default profile (``tests/conftest.py``)
is short and derandomised; ``HYPOTHESIS_PROFILE=long`` runs many more.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
import shapely
from hypothesis import assume, given
from hypothesis import strategies as st

import shapemorph
from shapemorph.geometry.contour import as_contour
from shapemorph.geometry.normalise import normalise_for_matching

MAX_N = 500


# --------------------------------------------------------------------------- generators
def _rng(seed: int) -> np.random.Generator:
    return np.random.default_rng(seed)


def star_polygon(n: int, seed: int) -> np.ndarray:
    """K corners (3 to 12) at random angles and radii, edges subdivided to n vertices."""
    rng = _rng(seed)
    k = int(rng.integers(3, min(12, n) + 1))
    gaps = rng.uniform(0.3, 1.0, k)
    angles = 2 * np.pi * np.cumsum(gaps) / gaps.sum()
    radii = rng.uniform(0.3, 1.0, k)
    corners = np.column_stack([radii * np.cos(angles), radii * np.sin(angles)])
    # Spread the other n - k vertices over the edges in proportion to their lengths.
    edges = np.roll(corners, -1, axis=0) - corners
    length = np.hypot(*edges.T)
    extra = np.floor((n - k) * length / length.sum()).astype(int)
    extra[: (n - k) - extra.sum()] += 1
    parts = [c + np.outer(np.arange(m + 1) / (m + 1), e) for c, e, m in zip(corners, edges, extra)]
    return np.vstack(parts)


def walk_polygon(n: int, seed: int) -> np.ndarray:
    rng = _rng(seed)
    m = max(2, n // 2)
    x = np.cumsum(rng.uniform(0.2, 1.0, m))
    upper = np.cumsum(rng.normal(0, 1, m))
    lower = np.cumsum(rng.normal(0, 1, m))
    lower = np.minimum(lower, upper - rng.uniform(0.3, 2.0, m))  # strictly below at every x: simple
    poly = np.vstack([np.column_stack([x, lower]), np.column_stack([x, upper])[::-1]])
    if n % 2 and n > 3:  # odd counts: one more vertex, on the left end's vertical edge
        poly = np.vstack([poly, [[x[0], 0.5 * (lower[0] + upper[0])]]])
    return poly[:n] if n == 3 else poly


def similarity(points: np.ndarray, seed: int, angle_rad: float | None = None) -> np.ndarray:
    """A random similarity: scale 1e-3 to 1e3, any rotation (or ``angle_rad``), any offset."""
    rng = _rng(seed)
    scale = 10.0 ** rng.uniform(-3, 3)
    a = rng.uniform(0, 2 * np.pi) if angle_rad is None else angle_rad
    rot = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
    return scale * points @ rot.T + rng.uniform(-1e3, 1e3, 2) * scale


def warp(points: np.ndarray, seed: int, amount_rel: float = 0.04) -> np.ndarray:
    """The same shape posed differently: a smooth displacement of a few percent of its size."""
    rng = _rng(seed)
    size = _diagonal(points)
    u = (points - points.mean(axis=0)) / size
    f, phase = rng.uniform(5, 20, 2), rng.uniform(0, 2 * np.pi, 2)
    shift = np.column_stack([np.sin(f[0] * u[:, 1] + phase[0]), np.sin(f[1] * u[:, 0] + phase[1])])
    return points + amount_rel * size * shift


@st.composite
def polygons(draw, min_n: int = 3, max_n: int = MAX_N) -> np.ndarray:
    kind = draw(st.sampled_from(["star", "walk"]))
    n = draw(st.integers(min_n, max_n))
    seed = draw(st.integers(0, 2**32 - 1))
    poly = (star_polygon if kind == "star" else walk_polygon)(n, seed)
    poly = similarity(poly, draw(st.integers(0, 2**32 - 1)))
    assert shapely.LinearRing(poly).is_simple  # the generators' promise
    return poly


def _diagonal(points: np.ndarray) -> float:
    return float(np.hypot(*np.ptp(points, axis=0)))


# --------------------------------------------------------------------------- the morph
@given(polygons(), polygons(), st.sampled_from(shapemorph.METHODS))
def test_endpoints_exact_and_no_nan(P, Q, method):
    m = shapemorph.morph(P, Q, method=method)
    F = m.frames(np.linspace(0.0, 1.0, 9))
    assert np.isfinite(F).all()
    assert np.array_equal(F[0], m.source) and np.array_equal(F[-1], m.target)
    assert np.array_equal(m(0.0), m.source) and np.array_equal(m(1.0), m.target)
    # Frame 0 holds every vertex of the source exactly (aligning only inserts vertices).
    src = as_contour(P).points
    assert set(map(tuple, src.tolist())) <= set(map(tuple, F[0].tolist()))


@given(polygons(), polygons(), st.sampled_from(["hierarchical", "linear"]))
def test_frames_are_continuous_in_t(P, Q, method):
    # Not the "intrinsic" baseline: where Sederberg's closing tweak fails it switches to
    # another closing, and the frames jump there (by up to 5 % of the scene, seen on
    # random pairs).
    m = shapemorph.morph(P, Q, method=method)
    # The size of the scene: a linear blend moves a vertex up to this far in t = 1.
    size = _diagonal(np.vstack([P, Q]))
    ts = np.linspace(0.0, 1.0 - 1e-3, 41)
    for h in (1e-3, 1e-6):  # a jump would not shrink with h
        F = m.frames(np.concatenate([ts, ts + h]))
        speed = np.abs(F[41:] - F[:41]).max() / (h * size)
        assert speed <= 10, (h, speed)  # seen: at most 3


@given(polygons(), polygons(), st.sampled_from([1e-300, 2.0**-40, 3e5, 1e300]),
       st.sampled_from(shapemorph.METHODS))
def test_the_morph_scales_with_its_inputs(P, Q, s, method):
    # Each at unit size, side by side, then both scaled by s: near 1e300 and 1e-300 too.
    # Random polygons have straight runs of evenly spaced vertices, so the frame polygon
    # meets exact ties (splits landing on a vertex, collinear and cocircular frame
    # vertices, flat target triangles): rounding at 1e-16 must not break them differently.
    P1 = normalise_for_matching(P)
    Q1 = normalise_for_matching(Q) + [0.4, 0.3]
    F1 = shapemorph.morph(P1, Q1, method=method).frames(np.linspace(0, 1, 5))
    Fs = shapemorph.morph(P1 * s, Q1 * s, method=method).frames(np.linspace(0, 1, 5))
    assert np.isfinite(Fs).all()
    np.testing.assert_allclose(Fs / s, F1, rtol=0, atol=1e-9)


# --------------------------------------------------------------------------- the correspondence
@given(
    polygons(min_n=8),
    st.integers(0, 2**32 - 1),
    st.integers(0, 2**32 - 1),
    st.integers(0, 2**32 - 1),
    st.floats(0.0, 2 * np.pi),
    st.integers(0, MAX_N),
    st.integers(0, MAX_N),
    st.sampled_from(["default", "paper"]),
)
def test_correspondence_invariant_to_similarity_and_start(P, pose, sim1, sim2, angle, k, j, matcher):
    """Pairs are the same, mapped back, after moving, scaling and renumbering either shape.

    The target is the source posed differently and turned by less than 30 degrees,
    so the correspondence is well defined: two unrelated random shapes have many
    near-equal readings, and for a pose turned by about 180 degrees the default
    matcher's least-rotation rule may prefer one of two readings turned by about
    90 degrees, which are equally far from the truth.  Both
    shapes turn by the same angle: the default matcher takes the reading of
    least *relative* rotation among near-equal ones, on purpose.  Any angle for
    the default matcher, whose normalisation does not turn with the shape; a
    quarter turn for the paper's, which normalises each shape by its bounding
    box (ALGORITHM A4): other angles change the box, the appearance term moves
    by a few percent and the DP's near-ties flip in about 1 % of random pairs.
    """
    if matcher == "paper":
        angle = 0.5 * np.pi * np.round(angle / (0.5 * np.pi))
    Q = similarity(warp(P, pose), pose, angle_rad=_rng(pose).uniform(-0.5, 0.5))
    assume(shapely.LinearRing(Q).is_simple)
    k, j = k % len(P), j % len(Q)
    ref = shapemorph.match_features(P, Q, matcher=matcher, weights=(1.0, 0.0, 0.0))
    P2 = similarity(np.roll(P, -k, axis=0), sim1, angle)
    Q2 = similarity(np.roll(Q, -j, axis=0), sim2, angle)
    got = shapemorph.match_features(P2, Q2, matcher=matcher, weights=(1.0, 0.0, 0.0))
    want = {tuple(p) for p in ref.input_pairs().tolist()}
    mapped = {((a + k) % len(P), (b + j) % len(Q)) for a, b in got.input_pairs().tolist()}
    assert mapped == want


# --------------------------------------------------------------------------- writers and readers
def _frames(P, Q, n=5, *, side_by_side=False):
    if side_by_side:  # pictures frame all frames alike: keep both shapes a similar size
        P, Q = normalise_for_matching(P), normalise_for_matching(Q) + [0.4, 0.3]
    m = shapemorph.morph(P, Q)
    ts = np.linspace(0, 1, n)
    return m, ts, m.frames(ts)


def _same_shape(a: np.ndarray, b: np.ndarray, tol: float) -> None:
    """Hausdorff distance of two outlines related by a similarity, each at unit size, below ``tol``."""
    ra, rb = shapely.LinearRing(normalise_for_matching(a)), shapely.LinearRing(normalise_for_matching(b))
    assert shapely.hausdorff_distance(ra, rb) < tol


@given(P=polygons(), Q=polygons())
def test_json_output_reads_back_exactly(P, Q, tmp_path_factory):
    from shapemorph.io.json_writer import morph_document, write_json
    from shapemorph.io.readers import read as read_shape

    tmp = tmp_path_factory.mktemp("json")
    m, ts, F = _frames(P, Q)
    write_json(tmp / "m.json", morph_document(m, ts))
    doc = json.loads((tmp / "m.json").read_text())
    assert [f["t"] for f in doc["frames"]] == ts.tolist()
    for k, frame in enumerate(doc["frames"]):
        assert np.array_equal(np.array(frame["contours"][0]), F[k])
    for k in (0, len(ts) - 1):  # the ends are simple and counter-clockwise, so nothing is reoriented
        (tmp / "frame.json").write_text(json.dumps({"contours": doc["frames"][k]["contours"]}))
        shape = read_shape(tmp / "frame.json")
        assert len(shape.contours) == 1 and np.array_equal(shape.contours[0], F[k])


@given(P=polygons(max_n=200), Q=polygons(max_n=200), animate=st.booleans())
def test_svg_output_reads_back(P, Q, animate, tmp_path_factory):
    import xml.etree.ElementTree as ET

    from shapemorph.io.readers import read as read_shape
    from shapemorph.io.svg_writer import write_animated_svg, write_svg_filmstrip
    from shapemorph.shape import Shape

    tmp = tmp_path_factory.mktemp("svg")
    _, ts, F = _frames(P, Q, side_by_side=True)
    out = tmp / "m.svg"
    frames = [Shape((f,), (False,), (-1,)) for f in F]
    (write_animated_svg if animate else write_svg_filmstrip)(out, frames, ts)
    root = ET.parse(out).getroot()
    paths = [e for e in root.iter() if e.tag.endswith("path")]
    if animate:
        (anim,) = [e for e in root.iter() if e.tag.endswith("animate")]
        assert len(paths) == 1 and len(anim.get("values").split(";")) == len(ts) + 1  # the last frame held
    else:
        assert len(paths) == len(ts)
    shape = read_shape(out, element="layer-0" if animate else "frame-0000-layer-0")
    _same_shape(shape.contours[0], F[0], 1e-3)


@pytest.mark.parametrize("ext", ["png", "gif"])
@given(P=polygons(max_n=200), Q=polygons(max_n=200))
def test_raster_output_traces_back(ext, P, Q, tmp_path_factory):
    from shapemorph.io.readers import read as read_shape
    from shapemorph.io.render import RenderOptions
    from shapemorph.io.view import view_transform
    from shapemorph.io.writers import write_frames
    from shapemorph.shape import Shape

    tmp = tmp_path_factory.mktemp("raster")
    _, ts, F = _frames(P, Q, n=2, side_by_side=True)
    options = RenderOptions(size=(256, 256))
    out = tmp / f"m.{ext}"
    frame = Shape((F[0],), (False,), (-1,))
    write_frames(out, [frame, frame], np.array([0.0, 1.0]), options=options)
    shape = read_shape(out)
    outer = [shapely.Polygon(c) for c, h in zip(shape.contours, shape.holes) if not h]
    holes = [shapely.Polygon(c) for c, h in zip(shape.contours, shape.holes) if h]
    traced = shapely.difference(shapely.union_all(outer), shapely.union_all(holes))
    # The drawn outline in the image's own frame (pixels, y up).
    uv = view_transform([frame], options).apply(F[0])
    drawn = shapely.Polygon(np.column_stack([uv[:, 0], options.size[1] - uv[:, 1]]))
    # Anti-aliasing and tracing move the boundary by about half a pixel, thin spikes vanish.
    error_px2 = shapely.symmetric_difference(traced, drawn).area
    assert error_px2 <= 1.0 * drawn.length + 10.0, (error_px2, drawn.length)
