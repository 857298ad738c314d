"""Tests for shapemorph.viz: files written, pixels where they belong."""

from __future__ import annotations

import importlib
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pytest

pytest.importorskip("matplotlib")
from matplotlib.colors import to_rgb  # noqa: E402
from matplotlib.image import imread  # noqa: E402

from shapemorph.errors import InvalidShapeError, MissingDependencyError  # noqa: E402
from shapemorph.viz import (  # noqa: E402
    features_figure,
    filmstrip_figure,
    frame_figure,
    match_figure,
)
from shapemorph.viz import canvas as F  # noqa: E402
from shapemorph.viz import drawing as D  # noqa: E402

SQUARE = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])


def _circle(radius: float, n: int = 64, ccw: bool = True) -> np.ndarray:
    th = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    pts = radius * np.column_stack([np.cos(th), np.sin(th)])
    return pts if ccw else pts[::-1].copy()


def _star(n: int = 60) -> np.ndarray:
    th = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    r = 1.0 + 0.35 * np.cos(5 * th)
    return np.column_stack([r * np.cos(th), r * np.sin(th)])


def _ellipse(n: int = 60) -> np.ndarray:
    th = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    return np.column_stack([1.5 * np.cos(th) + 3.0, np.sin(th) - 1.0])


def _rgb(path) -> np.ndarray:
    img = imread(str(path))
    return img[..., :3].astype(np.float64)


def _pixel(img: np.ndarray, colrow: np.ndarray) -> np.ndarray:
    c, r = np.round(colrow).astype(int)
    return img[r, c]


def _coverage(img: np.ndarray, colour: str) -> np.ndarray:
    """Per pixel, how much of ``colour`` over white it looks like (nan if another hue)."""
    c = np.asarray(to_rgb(colour))
    d = 1.0 - c
    dev = 1.0 - img
    a = dev @ d / (d @ d)
    off_hue = np.linalg.norm(dev - a[..., None] * d, axis=-1) > 0.06
    return np.where(off_hue, np.nan, a)


def _call(kind: str, path, **kw):
    star, ell = _star(), _ellipse()
    if kind == "features":
        return features_figure(path, star, np.arange(0, 60, 6), title="star", **kw)
    if kind == "match":
        return match_figure(
            path, star, ell, np.arange(0, 60, 6), np.arange(0, 60, 10),
            np.array([[0, 0], [12, 10], [24, 20]]), title="match", **kw,
        )
    if kind == "frame":
        anchors = np.arange(0, 60, 12)
        ts = np.linspace(0.0, 1.0, 4)[:, None, None]
        frames = (1 - ts) * star[anchors] + ts * ell[anchors]
        return frame_figure(path, star, ell, anchors, frames, feature=1, **kw)
    frames = [[(1 - t) * _circle(1.0) + t * _ellipse(64), _circle(0.4, ccw=False)]
              for t in (0.0, 0.5, 1.0)]
    return filmstrip_figure(path, frames, np.array([0.0, 0.5, 1.0]), **kw)


KINDS = ["features", "match", "frame", "filmstrip"]


@pytest.mark.parametrize("kind", KINDS)
def test_writes_nonblank_png_of_figure_size(kind, tmp_path):
    out = tmp_path / f"{kind}.png"
    fig = _call(kind, out)
    img = _rgb(out)
    w, h = fig.get_size_inches() * fig.dpi
    assert img.shape[:2] == (round(h), round(w))
    ink = np.abs(1.0 - img).max(axis=-1) > 0.2
    assert ink.mean() > 0.002
    assert list(tmp_path.iterdir()) == [out]  # no temporary file left behind


@pytest.mark.parametrize("kind", KINDS)
def test_without_a_path_the_figure_is_returned_and_nothing_written(kind, tmp_path, monkeypatch):
    from matplotlib.figure import Figure

    monkeypatch.chdir(tmp_path)
    saved = _call(kind, tmp_path / "saved.png")
    for path in (None, "omit"):
        if path is None:
            fig = _call(kind, None)
        else:  # the path left out altogether: features_figure(points, idx), as in a notebook
            fig = _call_without_path(kind)
        assert isinstance(fig, Figure)
        assert fig.get_size_inches().tolist() == saved.get_size_inches().tolist()
        assert len(fig.axes) == len(saved.axes)
        fig.canvas.draw()  # drawable as it is (a notebook shows it)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["saved.png"]


def _call_without_path(kind: str):
    star, ell = _star(), _ellipse()
    if kind == "features":
        return features_figure(star, np.arange(0, 60, 6), title="star")
    if kind == "match":
        return match_figure(star, ell, np.arange(0, 60, 6), np.arange(0, 60, 10),
                            np.array([[0, 0], [12, 10], [24, 20]]), title="match")
    if kind == "frame":
        anchors = np.arange(0, 60, 12)
        ts = np.linspace(0.0, 1.0, 4)[:, None, None]
        return frame_figure(star, ell, anchors, (1 - ts) * star[anchors] + ts * ell[anchors], feature=1)
    frames = [[(1 - t) * _circle(1.0) + t * _ellipse(64), _circle(0.4, ccw=False)] for t in (0.0, 0.5, 1.0)]
    return filmstrip_figure(frames=frames, ts=np.array([0.0, 0.5, 1.0]))


@pytest.mark.parametrize("kind", KINDS)
def test_writes_svg_and_pdf(kind, tmp_path):
    _call(kind, tmp_path / "a.svg")
    root = ET.parse(tmp_path / "a.svg").getroot()
    assert root.tag.endswith("svg")
    assert len([e for e in root.iter() if e.tag.endswith("path")]) > 3
    _call(kind, tmp_path / "a.pdf")
    assert (tmp_path / "a.pdf").read_bytes().startswith(b"%PDF")


def test_unsupported_extension_writes_nothing(tmp_path):
    with pytest.raises(ValueError, match="png"):
        features_figure(tmp_path / "a.jpg", SQUARE, np.arange(4))
    assert list(tmp_path.iterdir()) == []


def test_features_golden_square(tmp_path):
    fig = features_figure(tmp_path / "a.png", SQUARE, np.arange(4))
    features_figure(tmp_path / "b.png", SQUARE, np.arange(4))
    a, b = _rgb(tmp_path / "a.png"), _rgb(tmp_path / "b.png")
    assert a.shape == b.shape
    assert np.abs(a - b).mean() < 1e-3

    ax = fig.axes[0]
    red = np.asarray(to_rgb(D.FEATURE))
    for corner in F.data_to_pixel(ax, SQUARE):
        assert np.abs(_pixel(a, corner) - red).max() < 0.05
    # Edges are outline-coloured, the interior is background.
    mids = F.data_to_pixel(ax, 0.5 * (SQUARE + np.roll(SQUARE, -1, axis=0)))
    for mid in mids:
        c, r = np.round(mid).astype(int)
        patch = a[r - 2:r + 3, c - 2:c + 3]
        assert patch.min() < 0.5  # the dark outline passes here
        assert np.abs(patch - red).max(axis=-1).min() > 0.3
    assert np.allclose(_pixel(a, F.data_to_pixel(ax, [[0.5, 0.5]])[0]), 1.0)
    # The square is drawn at equal scale.
    px = F.data_to_pixel(ax, SQUARE)
    assert abs(np.ptp(px[:, 0]) - np.ptp(px[:, 1])) < 0.5


def test_features_labels_outside_the_shape(tmp_path):
    fig = features_figure(tmp_path / "a.png", SQUARE, np.array([0, 2]))
    texts = fig.axes[0].texts
    assert [t.get_text() for t in texts] == ["0", "1"]
    assert np.all(np.array([t.xyann for t in texts])[0] < 0)  # below left of (0, 0)
    assert np.all(np.array([t.xyann for t in texts])[1] > 0)  # above right of (1, 1)


def test_match_labels_tell_pair_numbers_from_feature_numbers(tmp_path):
    # The star into the heart: pair 2 sits on source feature 2 and target feature 1, and the
    # mirror step puts target ends of pairs on vertices that are no detected feature.
    import shapemorph

    a, b = shapemorph.example_shape("star"), shapemorph.example_shape("heart")
    corr = shapemorph.match_features(a, b)
    P, Q = corr.source.points, corr.target.points
    s_idx, t_idx, pairs = corr.source_features, corr.target_features, corr.pairs
    assert pairs[2, 0] == s_idx[2] and pairs[2, 1] == t_idx[1] and not np.isin(pairs[:, 1], t_idx).all()
    fig = match_figure(tmp_path / "m.png", P, Q, s_idx, t_idx, pairs)
    src_xy, tgt_xy = D.side_by_side(P, Q)
    texts = fig.axes[0].texts
    shown = {}
    for t in texts:
        shown.setdefault(t.get_text(), []).append((t, np.array(t.xy)))
    # Every pair label is "p" and its row in pairs, coloured, at both of its vertices.
    for k, (i, j) in enumerate(pairs):
        labels = shown[f"p{k}"]
        np.testing.assert_allclose([at for _, at in labels], [src_xy[i], tgt_xy[j]])
        assert all(t.get_color() == D.pair_colour(k) and t.get_fontweight() == "bold" for t, _ in labels)
    # Every detection no pair sits on is "f" and its position in the features, grey italic, at its vertex.
    lone = [(xy, f, idx[f]) for xy, idx, matched in ((src_xy, s_idx, pairs[:, 0]), (tgt_xy, t_idx, pairs[:, 1]))
            for f in range(idx.size) if idx[f] not in matched]
    assert len(lone) == len(texts) - 2 * len(pairs) and lone
    for xy, f, vertex in lone:
        assert any(np.allclose(at, xy[vertex]) and t.get_color() == D.UNMATCHED and t.get_fontstyle() == "italic"
                   for t, at in shown[f"f{f}"])
    assert set(shown) == {f"p{k}" for k in range(len(pairs))} | {f"f{f}" for _, f, _ in lone}


def test_match_pair_line_colour_present(tmp_path):
    target = SQUARE * 2.0 + 5.0
    kw = dict(source_idx=np.arange(4), target_idx=np.arange(4))
    fig = match_figure(tmp_path / "a.png", SQUARE, target, pairs=np.array([[2, 0]]), **kw)
    match_figure(tmp_path / "b.png", SQUARE, target, pairs=np.zeros((0, 2), int), **kw)
    ax = fig.axes[0]
    line = ax.lines[2]  # after the two outlines
    assert line.get_color() == D.pair_colour(0)
    ends = line.get_xydata()
    c, r = np.round(F.data_to_pixel(ax, ends.mean(axis=0, keepdims=True))[0]).astype(int)
    for name, expect in (("a", True), ("b", False)):
        cov = _coverage(_rgb(tmp_path / f"{name}.png"), D.pair_colour(0))[r - 3:r + 4, c - 3:c + 4]
        assert bool(np.nanmax(cov, initial=0.0) > 0.5) is expect
    # Both ends carry a filled marker of the pair colour.
    img = _rgb(tmp_path / "a.png")
    for end in F.data_to_pixel(ax, ends):
        assert np.abs(_pixel(img, end) - to_rgb(D.pair_colour(0))).max() < 0.05


def test_match_numbers_and_unmatched(tmp_path):
    target = _ellipse()
    fig = match_figure(
        tmp_path / "a.png", _star(), target, np.array([0, 6, 12, 18]), np.array([0, 30]),
        np.array([[12, 30], [0, 0]]),
    )
    texts = fig.axes[0].texts
    bold = [(t.get_text(), t.get_color()) for t in texts if t.get_fontweight() == "bold"]
    assert bold == [("p0", D.pair_colour(0)), ("p1", D.pair_colour(1))] * 2
    grey = sorted(t.get_text() for t in texts if t.get_color() == D.UNMATCHED)
    assert grey == ["f1", "f3"]  # positions of source vertices 6 and 18 in source_idx
    # Same height after scaling, target to the right with a gap.
    src_line, tgt_line = fig.axes[0].lines[:2]
    s, t = src_line.get_xydata(), tgt_line.get_xydata()
    assert np.ptp(s[:, 1]) == pytest.approx(np.ptp(t[:, 1]))
    assert t[:, 0].min() > s[:, 0].max()


def test_frame_figure_local_frame_and_triangles(tmp_path):
    star, ell = _star(), _ellipse()
    anchors = np.arange(0, 60, 12)
    ts = np.linspace(0.0, 1.0, 3)[:, None, None]
    frames = (1 - ts) * star[anchors] + ts * ell[anchors]
    fig = frame_figure(tmp_path / "a.png", star, ell, anchors, frames, feature=4)
    assert len(fig.axes) == 2 + 3

    # The feature from anchors[4] wraps around to anchors[0], true size.
    lines = {ln.get_label(): ln.get_xydata() for ln in fig.axes[1].lines}
    for name, shape in (("source", star), ("target", ell)):
        part = np.vstack([shape[48:], shape[:1]])
        local = lines[name]
        assert local.shape == part.shape
        assert np.allclose(local[0], 0.0)
        assert np.allclose(local[-1], [np.hypot(*(part[-1] - part[0])), 0.0])
        dist = np.hypot(*(local[:, None] - local[None]).transpose(2, 0, 1))
        assert np.allclose(dist, np.hypot(*(part[:, None] - part[None]).transpose(2, 0, 1)))

    img = _rgb(tmp_path / "a.png")
    blue = _coverage(img, D.TRIANGLE) > 0.5
    red = _coverage(img, D.FRAME) > 0.5
    h = img.shape[0]

    def count(mask, ax):
        (x0, y0), (x1, y1) = ax.get_window_extent().get_points()
        return int(mask[int(h - y1):int(h - y0), int(x0):int(x1)].sum())

    cells = fig.axes[2:]
    assert count(blue, cells[0]) > 20 and count(blue, cells[2]) > 20
    assert count(blue, cells[1]) == 0
    assert all(count(red, a) > 20 for a in cells)
    assert count(red, fig.axes[0]) > 50


def test_a_morphs_frame_figure_draws_its_frame_polygons(tmp_path):
    import shapemorph
    from shapemorph.viz import morph_frame_figure

    m = shapemorph.morph(shapemorph.read("star"), shapemorph.read("heart"))
    fig = morph_frame_figure(tmp_path / "m.png", m, n_times=4)
    assert (tmp_path / "m.png").stat().st_size > 0
    assert len(fig.axes) == 2 + 4  # the shapes, the local frame, one axes per frame polygon
    # The last axes draws the target's frame polygon: its vertices are the target's frame vertices.
    rows = np.sort(m.frame_anchors)
    drawn = np.vstack([line.get_xydata() for line in fig.axes[-1].lines])
    for p in m.target[rows]:
        assert np.min(np.linalg.norm(drawn - p, axis=1)) < 1e-6 * np.ptp(m.target)
    assert len(morph_frame_figure(m).axes) == 2 + 5 and sorted(tmp_path.iterdir()) == [tmp_path / "m.png"]


def test_frame_figure_without_frames(tmp_path):
    fig = frame_figure(tmp_path / "a.svg", SQUARE, SQUARE * 2, np.array([0, 2]))
    assert len(fig.axes) == 2


def test_frame_figure_checks(tmp_path):
    anchors = np.array([0, 2])
    with pytest.raises(ValueError, match="aligned"):
        frame_figure(tmp_path / "a.png", SQUARE, _star(), anchors)
    with pytest.raises(ValueError, match="feature"):
        frame_figure(tmp_path / "a.png", SQUARE, SQUARE, anchors, feature=2)
    with pytest.raises(ValueError, match="frames"):
        frame_figure(tmp_path / "a.png", SQUARE, SQUARE, anchors, np.zeros((3, 4, 2)))
    with pytest.raises(ValueError, match="anchors"):
        frame_figure(tmp_path / "a.png", SQUARE, SQUARE, np.array([0, 9]))
    assert list(tmp_path.iterdir()) == []


def _ring_pixels(path, contours, holes=None, t=0.0):
    fig = filmstrip_figure(path, [contours], np.array([t]), holes=holes)
    img = _rgb(path)
    ax = fig.axes[0]
    centre, body = F.data_to_pixel(ax, [[0.0, 0.0], [0.0, 0.7]])
    return _pixel(img, centre), _pixel(img, body)


def test_filmstrip_hole_is_empty(tmp_path):
    ring = [_circle(1.0), _circle(0.4, ccw=False)]
    centre, body = _ring_pixels(tmp_path / "a.png", ring)
    assert np.allclose(centre, 1.0)
    assert np.abs(body - to_rgb(D.SOURCE)).max() < 0.02
    # The same test sees a filled centre when the hole runs the wrong way ...
    wrong = [_circle(1.0), _circle(0.4)]
    centre, _ = _ring_pixels(tmp_path / "b.png", wrong)
    assert np.abs(centre - to_rgb(D.SOURCE)).max() < 0.02
    # ... unless the hole flags reorient it.
    centre, body = _ring_pixels(tmp_path / "c.png", wrong, holes=[False, True], t=1.0)
    assert np.allclose(centre, 1.0)
    assert np.abs(body - to_rgb(D.TARGET)).max() < 0.02


def test_filmstrip_grid_common_scale_and_labels(tmp_path):
    frames = [_circle(r) for r in (1.0, 2.0, 3.0)]
    fig = filmstrip_figure(tmp_path / "a.png", frames, np.array([0.0, 0.5, 1.0]), columns=2)
    a0, a1, a2 = fig.axes
    assert a1.get_position().y0 == pytest.approx(a0.get_position().y0)
    assert a2.get_position().x0 == pytest.approx(a0.get_position().x0)
    assert a2.get_position().y0 < a0.get_position().y0
    radius_px = [np.ptp(F.data_to_pixel(a, f)[:, 0]) / 2 for a, f in zip(fig.axes, frames)]
    assert np.allclose(np.array(radius_px) / radius_px[0], [1.0, 2.0, 3.0], rtol=1e-6)
    assert [a.texts[0].get_text() for a in fig.axes] == ["t = 0.00", "t = 0.50", "t = 1.00"]
    # The middle frame is tinted half way.
    colour = fig.axes[1].patches[0].get_facecolor()[:3]
    half = 0.5 * (np.asarray(to_rgb(D.SOURCE)) + to_rgb(D.TARGET))
    assert np.allclose(colour, half)


def test_filmstrip_accepts_array_and_open_contours(tmp_path):
    stack = np.stack([_circle(1.0), _circle(2.0)])
    fig = filmstrip_figure(tmp_path / "a.png", stack, np.array([0.0, 1.0]))
    assert len(fig.axes) == 2 and all(len(a.patches) == 1 for a in fig.axes)
    fig = filmstrip_figure(tmp_path / "b.png", stack[:, :20], np.array([0.0, 1.0]), closed=False)
    assert all(len(a.patches) == 0 and len(a.lines) == 1 for a in fig.axes)


def test_filmstrip_checks(tmp_path):
    ring = [[_circle(1.0), _circle(0.4, ccw=False)]]
    with pytest.raises(ValueError, match="ts"):
        filmstrip_figure(tmp_path / "a.png", ring, np.array([0.0, 1.0]))
    with pytest.raises(ValueError, match="holes"):
        filmstrip_figure(tmp_path / "a.png", ring, np.array([0.0]), holes=[True])
    with pytest.raises(ValueError, match="columns"):
        filmstrip_figure(tmp_path / "a.png", ring, np.array([0.0]), columns=0)
    with pytest.raises(InvalidShapeError):
        filmstrip_figure(tmp_path / "a.png", [[np.array([[0.0, np.nan], [1, 0], [0, 1]])]], [0.0])
    assert list(tmp_path.iterdir()) == []


def test_index_checks(tmp_path):
    with pytest.raises(ValueError, match="feature_idx"):
        features_figure(tmp_path / "a.png", SQUARE, np.array([0, 4]))
    with pytest.raises(ValueError, match="feature_idx"):
        features_figure(tmp_path / "a.png", SQUARE, np.array([0.0, 1.0]))
    with pytest.raises(ValueError, match="pairs"):
        match_figure(tmp_path / "a.png", SQUARE, SQUARE, np.arange(4), np.arange(4),
                     np.array([[0, 7]]))
    with pytest.raises(InvalidShapeError):
        features_figure(tmp_path / "a.png", SQUARE[:, :1], np.arange(1))
    assert list(tmp_path.iterdir()) == []


def test_inputs_not_mutated(tmp_path):
    def frozen(a):
        a = np.array(a)
        a.setflags(write=False)
        return a

    star, ell = frozen(_star()), frozen(_ellipse())
    idx, anchors = frozen(np.arange(0, 60, 6)), frozen(np.arange(0, 60, 12))
    pairs = frozen([[0, 0], [12, 10]])
    frames = frozen(np.stack([star[anchors], ell[anchors]]))
    inner = frozen(_circle(0.3)[::-1])
    ts = frozen([0.0, 1.0])
    before = [a.copy() for a in (star, ell, idx, anchors, pairs, frames, inner, ts)]

    features_figure(tmp_path / "a.png", star, idx)
    match_figure(tmp_path / "b.png", star, ell, idx, idx, pairs)
    frame_figure(tmp_path / "c.png", star, ell, anchors, frames)
    # Reorienting holes must work on copies.
    filmstrip_figure(tmp_path / "d.png", [[star, inner], [star, inner]], ts, holes=[True, False])

    after = (star, ell, idx, anchors, pairs, frames, inner, ts)
    assert all(np.array_equal(a, b) for a, b in zip(before, after))


def test_missing_matplotlib(monkeypatch, tmp_path):
    monkeypatch.setitem(sys.modules, "matplotlib", None)
    # The module itself imports without matplotlib ...
    module = importlib.reload(F)
    with pytest.raises(MissingDependencyError, match=r"shapemorph\[figures\]") as info:
        module.import_matplotlib()
    assert isinstance(info.value, ImportError)
    assert info.value.package == "matplotlib" and info.value.extra == "figures"
    # ... and every figure fails with the error before writing anything.
    for kind in KINDS:
        with pytest.raises(MissingDependencyError):
            _call(kind, tmp_path / "a.png")
    assert list(tmp_path.iterdir()) == []


def test_public_exports():
    import shapemorph.viz as viz

    assert viz.__all__ == sorted(viz.__all__)
    assert set(viz.__all__) == {"features_figure", "filmstrip_figure", "frame_figure",
                                "match_figure", "morph_frame_figure"}
