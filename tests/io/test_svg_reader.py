"""Tests for shapemorph.io.svg_reader against analytic shapes."""

import gzip
import math
import socket
import time

import warnings

import numpy as np
import pytest
import shapely

from shapemorph.errors import InputFileError
from shapemorph.geometry.contour import signed_area
from shapemorph.geometry.curves import DEFAULT_TOLERANCE_REL
from shapemorph.io.svg_reader import read_svg


SVG_NS = 'xmlns="http://www.w3.org/2000/svg"'


def write(tmp_path, body, name="shape.svg", head='width="400" height="200" viewBox="0 0 200 100"'):
    path = tmp_path / name
    path.write_text(f"<svg {SVG_NS} {head}>{body}</svg>", encoding="utf-8")
    return path


def hausdorff(polygon, reference):
    """Hausdorff distance between a closed polygon and a densely sampled closed curve."""
    ring = shapely.LinearRing(polygon)
    ref = shapely.LinearRing(reference)
    d1 = shapely.distance(shapely.points(polygon), ref).max()
    d2 = shapely.distance(shapely.points(reference), ring).max()
    return max(float(d1), float(d2))


def diagonal(points):
    return float(np.hypot(*np.ptp(points, axis=0)))


def affine(a, b, c, d, e, f):
    return np.array([[a, c, e], [b, d, f], [0, 0, 1.0]])


def rotation(deg, cx=0.0, cy=0.0):
    r = math.radians(deg)
    rot = affine(math.cos(r), math.sin(r), -math.sin(r), math.cos(r), 0, 0)
    return affine(1, 0, 0, 1, cx, cy) @ rot @ affine(1, 0, 0, 1, -cx, -cy)


def to_y_up(matrix, local, height=200.0):
    pts = (matrix @ np.column_stack([local, np.ones(len(local))]).T)[:2].T
    pts[:, 1] = height - pts[:, 1]
    return pts


# --- a path with every command, absolute and relative ------------------------

PHI = math.radians(10)
RX, RY = 20.0, 12.0
ARC_START = np.array([45.0, 45.0])
ARC_CENTER = ARC_START - RX * np.array([math.cos(PHI), math.sin(PHI)])
ARC_SWEEP = 0.9 * math.pi


def arc_point(theta):
    x, y = RX * np.cos(theta), RY * np.sin(theta)
    return np.column_stack([ARC_CENTER[0] + x * math.cos(PHI) - y * math.sin(PHI),
                            ARC_CENTER[1] + x * math.sin(PHI) + y * math.cos(PHI)])


ARC_END = arc_point(np.array([ARC_SWEEP]))[0]


def path_data(relative):
    ex, ey = (float(v) for v in ARC_END)
    if not relative:
        return (f"M 0 0 L 40 0 C 50 0 55 5 55 10 S 60 20 60 25 Q 60 35 55 40 T 45 45 "
                f"A {RX} {RY} 10 0 1 {ex!r} {ey!r} V 20 H 0 Z")
    return (f"m 0 0 l 40 0 c 10 0 15 5 15 10 s 5 10 5 15 q 0 10 -5 15 t -10 5 "
            f"a {RX} {RY} 10 0 1 {ex - 45!r} {ey - 45!r} v {20 - ey!r} h {-ex!r} z")


def bezier(ctrl, n=4000):
    t = np.linspace(0, 1, n)[:, None]
    deg = len(ctrl) - 1
    return sum(math.comb(deg, k) * (1 - t) ** (deg - k) * t ** k * np.asarray(ctrl[k], float)
               for k in range(deg + 1))


def path_reference():
    """The same outline, evaluated analytically in the path's own frame."""
    pieces = [
        bezier([(0, 0), (40, 0)]),
        bezier([(40, 0), (50, 0), (55, 5), (55, 10)]),
        bezier([(55, 10), (55, 15), (60, 20), (60, 25)]),   # S: reflected control
        bezier([(60, 25), (60, 35), (55, 40)]),
        bezier([(55, 40), (50, 45), (45, 45)]),             # T: reflected control
        arc_point(np.linspace(0, ARC_SWEEP, 20000)),
        bezier([ARC_END, (ARC_END[0], 20)]),
        bezier([(ARC_END[0], 20), (0, 20)]),
        bezier([(0, 20), (0, 0)]),
    ]
    return np.concatenate(pieces)


# translate(60,10) rotate(25) then a non-uniform scale that skews the rotated arc
PATH_MATRIX = (affine(2, 0, 0, 2, 0, 0) @ affine(1, 0, 0, 1, 60, 10) @ rotation(25)
               @ affine(1.5, 0, 0, 0.8, 0, 0))


def scene(tmp_path):
    body = (
        '<g transform="translate(60,10) rotate(25)"><g transform="scale(1.5,0.8)">'
        f'<path id="abs" d="{path_data(False)}"/>'
        f'<path id="rel" fill="none" stroke="black" d="{path_data(True)}"/>'
        "</g></g>"
        '<circle id="top" cx="150" cy="20" r="15"/>'
        '<ellipse id="bottom" cx="50" cy="80" rx="30" ry="10" transform="rotate(-20 50 80)"/>'
        '<text x="0" y="0">ignored</text><unknownthing/>'
    )
    return write(tmp_path, body)


@pytest.mark.parametrize("element", ["abs", "rel"])
def test_path_with_every_command_matches_the_analytic_outline(tmp_path, element):
    shape = read_svg(scene(tmp_path), element=element)
    assert len(shape.contours) == 1 and shape.closed == (True,)
    poly = shape.contours[0]
    ref = to_y_up(PATH_MATRIX, path_reference())
    tol = DEFAULT_TOLERANCE_REL * diagonal(ref)
    assert hausdorff(poly, ref) < tol
    assert signed_area(poly) > 0
    # Straight edges are not subdivided: the corners are vertices.
    for corner in to_y_up(PATH_MATRIX, np.array([[0, 0], [40, 0], [0, 20]])):
        assert np.min(np.hypot(*(poly - corner).T)) < 1e-9


def test_absolute_and_relative_commands_agree(tmp_path):
    path = scene(tmp_path)
    a = read_svg(path, element="abs").contours[0]
    b = read_svg(path, element="rel").contours[0]
    assert a.shape == b.shape
    np.testing.assert_allclose(a, b, atol=1e-9)


def test_flattening_is_adaptive_to_the_tolerance(tmp_path):
    path = scene(tmp_path)
    ref = to_y_up(PATH_MATRIX, path_reference())
    counts = []
    for tol_rel in (1e-2, 1e-3, 1e-4):
        poly = read_svg(path, element="abs", tolerance=tol_rel).contours[0]
        assert hausdorff(poly, ref) < tol_rel * diagonal(ref)
        counts.append(len(poly))
    assert counts[0] < counts[1] < counts[2]
    # Chord error ~ h^2: ten times finer needs about sqrt(10) times more points, not 10.
    assert counts[2] < 5 * counts[1]
    with pytest.raises(ValueError, match="tolerance"):
        read_svg(path, tolerance=0.0)


def test_circle_and_rotated_ellipse(tmp_path):
    path = scene(tmp_path)
    t = np.linspace(0, 2 * np.pi, 20000, endpoint=False)
    circle = read_svg(path, element="top").contours[0]
    ref_c = to_y_up(affine(2, 0, 0, 2, 0, 0), np.column_stack([150 + 15 * np.cos(t), 20 + 15 * np.sin(t)]))
    assert hausdorff(circle, ref_c) < DEFAULT_TOLERANCE_REL * diagonal(ref_c)
    np.testing.assert_allclose(circle.mean(axis=0), [300, 160], atol=0.05)
    ellipse = read_svg(path, element="bottom").contours[0]
    m = affine(2, 0, 0, 2, 0, 0) @ rotation(-20, 50, 80)
    ref_e = to_y_up(m, np.column_stack([50 + 30 * np.cos(t), 80 + 10 * np.sin(t)]))
    assert hausdorff(ellipse, ref_e) < DEFAULT_TOLERANCE_REL * diagonal(ref_e)
    assert signed_area(circle) > 0 and signed_area(ellipse) > 0
    # y up: the circle drawn near the top of the picture has the larger y.
    assert circle[:, 1].mean() > ellipse[:, 1].mean()


def test_default_is_the_whole_drawing_with_its_paints(tmp_path):
    path = scene(tmp_path)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        shape = read_svg(path)
    picked = read_svg(path, element=["abs", "top", "bottom"])
    assert shape.n_contours == 3 and all(np.array_equal(a, b) for a, b in zip(shape.contours, picked.contours))
    # Each element flattened as it would be read alone, at the tolerance of the whole drawing.
    alone = read_svg(path, element="top").contours[0]
    assert hausdorff(shape.contours[1], alone) < 2 * DEFAULT_TOLERANCE_REL * diagonal(np.concatenate(shape.contours))
    assert [p.fill for p in shape.paints] == [(0.0, 0.0, 0.0, 1.0)] * 3
    messages = [str(w.message) for w in caught]
    # The unfilled path 'rel' is left out, named by its id; text is left out too.
    assert len(messages) == 2 and all(m.startswith(str(path)) for m in messages)
    assert any("'rel'" in m and "without fill" in m for m in messages)
    assert any("text" in m for m in messages)


def test_missing_element_lists_the_ids_and_groups_stand_for_their_content(tmp_path):
    path = write(tmp_path, '<g id="grp"><rect id="r1" width="5" height="5"/></g>'
                           '<circle id="c1" r="3" cx="50" cy="50"/><linearGradient id="lg"/>')
    with pytest.raises(InputFileError) as exc_info:
        read_svg(path, element="nope")
    msg = str(exc_info.value)
    assert msg.startswith(str(path)) and "'nope'" in msg and "c1, grp, r1" in msg
    with pytest.raises(InputFileError, match="'lg' is a <linearGradient>, which draws no shape"):
        read_svg(path, element="lg")
    group = read_svg(path, element="grp")
    np.testing.assert_array_equal(group.contours[0], read_svg(path, element="r1").contours[0])
    by_tag = read_svg(path, element="circle:1")
    np.testing.assert_array_equal(by_tag.contours[0], read_svg(path, element="c1").contours[0])


def test_basic_shapes(tmp_path):
    path = write(tmp_path,
                 '<rect id="sq" x="10" y="10" width="30" height="20"/>'
                 '<rect id="round" x="100" y="10" width="60" height="40" rx="8"/>'
                 '<polygon id="tri" points="0,90 30,90 15,60"/>'
                 '<polyline id="open" fill="none" stroke="black" points="50,90 60,70 70,90"/>'
                 '<polyline id="filled" points="150,90 160,70 170,90"/>')
    sq = read_svg(path, element="sq").contours[0]
    assert sorted(map(tuple, sq)) == [(20, 140), (20, 180), (80, 140), (80, 180)]
    rounded = read_svg(path, element="round").contours[0]
    ref = shapely.box(200 + 16, 100 + 16, 320 - 16, 180 - 16).buffer(16, quad_segs=2048)
    ref_pts = np.asarray(ref.exterior.coords)[:-1]
    assert hausdorff(rounded, ref_pts) < DEFAULT_TOLERANCE_REL * diagonal(ref_pts)
    tri = read_svg(path, element="tri")
    assert len(tri.contours[0]) == 3 and signed_area(tri.contours[0]) > 0
    opened = read_svg(path, element="open")
    assert opened.closed == (False,)
    np.testing.assert_array_equal(opened.contours[0], [[100, 20], [120, 60], [140, 20]])
    assert read_svg(path, element="filled").closed == (True,)


# --- holes --------------------------------------------------------------------

OUTER = "M 0 0 H 80 V 80 H 0 Z"
INNER_SAME = "M 20 20 H 60 V 60 H 20 Z"
INNER_REVERSED = "M 20 20 V 60 H 60 V 20 Z"


@pytest.mark.parametrize("inner,rule,expected", [
    (INNER_SAME, "evenodd", (False, True)),
    (INNER_SAME, "nonzero", (False, False)),
    (INNER_REVERSED, "nonzero", (False, True)),
    (INNER_REVERSED, "evenodd", (False, True)),
])
def test_holes_follow_the_fill_rule(tmp_path, inner, rule, expected):
    path = write(tmp_path, f'<path d="{OUTER} {inner}" fill-rule="{rule}"/>')
    shape = read_svg(path)
    assert shape.holes == expected
    assert shape.parents == ((-1, 0) if expected[1] else (-1, -1))
    assert signed_area(shape.contours[0]) > 0
    if expected[1]:
        assert signed_area(shape.contours[1]) < 0


def test_fill_rule_from_style_and_group_and_order_of_subpaths(tmp_path):
    path = write(tmp_path, f'<g fill-rule="evenodd"><path id="a" d="{INNER_SAME} {OUTER}"/></g>'
                           f'<path id="b" style="fill:red;fill-rule:evenodd" d="{INNER_SAME} {OUTER}"/>')
    for el in ("a", "b"):
        shape = read_svg(path, element=el)
        assert shape.holes == (True, False) and shape.parents == (1, -1)


# --- bad and hostile files ----------------------------------------------------

LAUGHS = "".join(
    f'<!ENTITY lol{k} "{("&lol%d;" % (k - 1)) * 10}">' for k in range(1, 10)
)
BILLION_LAUGHS = (f'<?xml version="1.0"?><!DOCTYPE svg [<!ENTITY lol0 "lol">{LAUGHS}]>'
                  f'<svg {SVG_NS}><text>&lol9;</text><rect width="10" height="10"/></svg>')
EXTERNAL = (f'<?xml version="1.0"?><!DOCTYPE svg [<!ENTITY xxe SYSTEM "http://127.0.0.1:9/x.svg">'
            f'<!ENTITY file SYSTEM "file:///etc/passwd">]>'
            f'<svg {SVG_NS}><text>&xxe;&file;</text><rect width="10" height="10"/></svg>')


@pytest.mark.parametrize("text,encoding", [
    (BILLION_LAUGHS, "utf-8"), (EXTERNAL, "utf-8"), (BILLION_LAUGHS, "utf-16"),
])
def test_entities_are_refused_quickly_without_network(tmp_path, monkeypatch, text, encoding):
    def no_network(*args, **kwargs):
        raise AssertionError("the SVG reader tried to open a network connection")

    monkeypatch.setattr(socket.socket, "connect", no_network)
    path = tmp_path / "evil.svg"
    path.write_bytes(text.encode(encoding))
    start = time.perf_counter()
    with pytest.raises(InputFileError) as exc_info:
        read_svg(path)
    assert time.perf_counter() - start < 1.0
    msg = str(exc_info.value)
    assert msg.startswith(str(path)) and "entit" in msg and "\n" not in msg


def test_standard_doctype_without_entities_is_accepted(tmp_path):
    path = tmp_path / "dtd.svg"
    path.write_text('<?xml version="1.0"?><!DOCTYPE svg PUBLIC "-//W3C//DTD SVG 1.1//EN" '
                    '"http://www.w3.org/Graphics/SVG/1.1/DTD/svg11.dtd">'
                    f'<svg {SVG_NS}><rect width="10" height="10"/></svg>')
    assert len(read_svg(path).contours[0]) == 4


@pytest.mark.parametrize("body,fragment", [
    ("<text>only text</text><g/>", "no drawable shape"),
    ('<path d="M 0 0 L 10 foo Z"/>', "malformed path data"),
    ('<path id="p" d="M 0 0 L 10 10 L 20"/>', "malformed path data in element 'p'"),
    ('<path d="L 10 10 20 20"/>', "moveto"),
    ('<path d="M 0 0 A 5 5 0 2 1 10 10 Z"/>', "arc flag"),
    ('<path d="M 0 0 L 1e999 0 L 0 1 Z"/>', "out of range"),
    ('<polygon points="0,0 10,0 10"/>', "odd number"),
    ('<rect width="0" height="10"/>', "no drawable shape"),
])
def test_bad_content(tmp_path, body, fragment):
    path = write(tmp_path, body)
    with pytest.raises(InputFileError) as exc_info:
        read_svg(path)
    msg = str(exc_info.value)
    assert msg.startswith(str(path)) and fragment in msg and "\n" not in msg


@pytest.mark.parametrize("content", [
    b"not xml at all \x00\x01\x02",
    f'<svg {SVG_NS}><rect width="10" height="10"/><path d="M 0 0 L'.encode(),
    b"<html><body><p>hello</p></body></html>",
    b"\x1f\x8b\x08\x00garbage",
])
def test_not_svg(tmp_path, content):
    path = tmp_path / "bad.svg"
    path.write_bytes(content)
    with pytest.raises(InputFileError) as exc_info:
        read_svg(path)
    assert str(exc_info.value).startswith(str(path))


def test_unknown_elements_are_ignored_and_svgz_is_read(tmp_path):
    body = ('<foo:blob xmlns:foo="urn:x"/><mystery a="1"><rect id="in" width="1" height="1"/></mystery>'
            '<rect id="r" x="0" y="0" width="50" height="50"/>')
    plain = read_svg(write(tmp_path, body), element="r")
    path = tmp_path / "shape.svgz"
    path.write_bytes(gzip.compress(write(tmp_path, body, name="x.svg").read_bytes()))
    np.testing.assert_array_equal(read_svg(path, element="r").contours[0], plain.contours[0])


# --------------------------------------------------------------------------- vertex limit before parsing
@pytest.mark.parametrize("text,expected", [
    (b'<path d="M0 0 L1 1 2 2 3 3Z"/>', 3),
    # 2 implicit linetos, 2 cubics, h, v, one arc; a lone moveto; ".5.5" run together counts once.
    (b'<path d="M0,0 1,1 2,2 c1 2 3 4 5 6 7 8 9 10 11 12 h5v5 a1 1 0 0 1 5 5 z m1e-5-2 l.5.5"/>', 7),
    (b"<polygon points='0,0 1,0 1,1 0,1'/>", 3),
    (b'<path d="m1-2-3-4.5.5"/>', 1),
    (b'<path data-d="M0 0 L1 1 2 2 3 3"/><rect width="4" height="4"/>', 0),
    (b'<path d="M0 0 L1 1"/>\n<path\td = "M0 0 L1 1 2 2 3 3 4 4"/>', 4),
])
@pytest.mark.parametrize("chunk", [5, 1 << 22])
def test_min_path_vertices_counts_segment_end_points(text, expected, chunk, monkeypatch):
    from shapemorph.io import number_scan, svg_reader

    monkeypatch.setattr(number_scan, "_SCAN_CHUNK", chunk)  # numbers and commands across pieces
    assert svg_reader.min_path_vertices(b"<svg>" + text + b"</svg>") == expected


def test_min_path_vertices_never_exceeds_the_flattened_vertices(tmp_path):
    from shapemorph.io.svg_reader import min_path_vertices

    body = ('<path fill="black" d="M10 10 C20 0 30 0 40 10 S60 20 70 10 Q80 0 90 10 T110 10 '
            'A20 10 30 0 1 130 30 L120 60 H40 V50 l-10 -5 z"/>')
    p = write(tmp_path, body)
    n = sum(len(c) for c in read_svg(p).contours)
    assert 0 < min_path_vertices(p.read_bytes()) <= n


@pytest.mark.parametrize("kind", ["path", "polygon"])
def test_huge_path_data_is_refused_before_parsing(tmp_path, monkeypatch, kind):
    from shapemorph.errors import VertexLimitError
    from shapemorph.io import svg_reader

    def no_parse(*args, **kwargs):
        raise AssertionError("parsed although the path data alone exceeds the limit")

    monkeypatch.setattr(svg_reader, "parse_document", no_parse)
    xy = np.random.default_rng(0).uniform(0, 100, (200_000, 2))
    coords = " ".join(f"{x:.2f},{y:.2f}" for x, y in xy)
    body = f'<path d="M{coords}Z"/>' if kind == "path" else f'<polygon points="{coords}"/>'
    p = write(tmp_path, body)
    started = time.perf_counter()
    with pytest.raises(VertexLimitError, match="a path in it has at least 199999 points") as info:
        read_svg(p, max_vertices=100_000)
    assert time.perf_counter() - started < 2.0
    assert info.value.count == 199_999 and info.value.limit == 100_000 and info.value.in_path_data
    assert isinstance(info.value, InputFileError) and str(p) in str(info.value)


def test_curves_under_the_limit_are_read_even_if_they_flatten_to_more(tmp_path):
    from shapemorph.errors import VertexLimitError
    from shapemorph.io.readers import read as read_shape

    # 40 cubic segments: 40 end points, far more vertices once flattened.
    t = np.linspace(0, 2 * np.pi, 41)
    x, y = 100 + 80 * np.cos(t), 50 + 40 * np.sin(t)
    # Control points along the tangents (a circle's cubics, bulging outwards a little).
    h = 4 / 3 * np.tan(np.pi / 80) * 1.2
    segs = " ".join(f"C{x[k] - h * (y[k] - 50) * 2:.2f} {y[k] + h * (x[k] - 100) / 2:.2f} "
                    f"{x[k + 1] + h * (y[k + 1] - 50) * 2:.2f} {y[k + 1] - h * (x[k + 1] - 100) / 2:.2f} "
                    f"{x[k + 1]:.2f} {y[k + 1]:.2f}" for k in range(40))
    p = write(tmp_path, f'<path fill="black" d="M{x[0]:.2f} {y[0]:.2f} {segs} Z"/>')
    n = sum(len(c) for c in read_svg(p, max_vertices=50).contours)
    assert n > 50
    with pytest.raises(VertexLimitError, match=f"has {n} vertices") as info:
        read_shape(p, max_vertices=50)
    assert not info.value.in_path_data


def test_a_long_path_is_refused_before_parsing_whichever_shape_is_read(tmp_path):
    # The check bounds the cost of parsing: it counts every path of the file, also one
    # that would not be the shape read (unfilled here); the message says so.
    from shapemorph.errors import VertexLimitError

    line = " ".join(f"{k},{k % 7}" for k in range(5000))
    doc = (f'<svg xmlns="http://www.w3.org/2000/svg"><polyline fill="none" points="{line}"/>'
           '<rect id="sq" x="0" y="0" width="10" height="10"/></svg>')
    p = tmp_path / "two.svg"
    p.write_text(doc)
    with pytest.raises(VertexLimitError, match="a path in it has at least 4999 points"):
        read_svg(p, max_vertices=1000)
    assert len(read_svg(p, max_vertices=10_000).contours[0]) == 4  # under the limit: the square


def test_a_crossing_is_named_in_the_drawings_own_coordinates(tmp_path):
    # viewBox units at twice the size, y down: the bow's edges cross at (12, 4) of its path data.
    path = write(tmp_path, '<path id="bow" d="M2 2 L22 6 L22 2 L2 6 Z"/>', head='width="48" height="48" viewBox="0 0 24 24"')
    with pytest.raises(InputFileError, match=r"'bow' crosses itself at \(12, 4\)"):
        read_svg(path)
    with pytest.warns(Warning, match=r"first at \(12, 4\)"):
        read_svg(path, repair=True)


def test_picked_elements_keep_their_own_pins(tmp_path):
    body = ('<g id="cat"><rect x="10" y="10" width="80" height="80"/><circle id="pin-nose" cx="50" cy="10" r="1"/></g>'
            '<g id="dog"><polygon points="110,90 190,90 150,10"/><circle id="pin-tip" cx="150" cy="10" r="1"/></g>'
            '<circle id="pin-free" cx="100" cy="50" r="1"/>')
    path = write(tmp_path, body)
    names = lambda shape: sorted(n for n, _ in shape.pin_points)  # noqa: E731
    assert names(read_svg(path)) == ["pin-free", "pin-nose", "pin-tip"]
    assert names(read_svg(path, element="cat")) == ["pin-free", "pin-nose"]
    assert names(read_svg(path, element="dog")) == ["pin-free", "pin-tip"]
