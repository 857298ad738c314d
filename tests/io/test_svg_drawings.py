"""Whole SVG drawings: what is drawn (styles, display, use, viewports), how it is painted, what is picked.

Every expectation is a known outline: a square of a given place and size
comes back as exactly those four corners (in the y-up frame of the
viewport), so a wrong transform, a missed element or an extra one shows.
"""

import gzip
import warnings

import numpy as np
import pytest

from shapemorph.errors import InputFileError, InputLimitError, InvalidShapeError
from shapemorph.io.svg_reader import read_svg

NS = 'xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink"'


def svg(tmp_path, body, head='width="100" height="100"', name="d.svg"):
    p = tmp_path / name
    p.write_text(f"<svg {NS} {head}>{body}</svg>", encoding="utf-8")
    return p


def read(path, **kw):
    """The shape and the warnings it came with."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        shape = read_svg(path, **kw)
    return shape, [str(w.message) for w in caught]


def boxes(shape):
    """Each contour's (x0, y0, x1, y1), rounded; in the order the drawing paints them."""
    return [tuple(np.round(np.r_[c.min(axis=0), c.max(axis=0)], 6)) for c in shape.contours]


def square(x, y, s=10, extra=""):
    return f'<rect x="{x}" y="{y}" width="{s}" height="{s}" {extra}/>'


def up(x, y, s=10, h=100):
    """The box of an SVG square at (x, y) in the y-up frame of a viewport h high."""
    return (x, h - y - s, x + s, h - y)


# --------------------------------------------------------------------------- the whole drawing
def test_every_filled_element_is_a_part_in_painting_order(tmp_path):
    p = svg(tmp_path, square(0, 0) + "<g>" + square(20, 0) + '<g transform="translate(40 0)">'
            + square(0, 0) + "</g></g>" + '<circle cx="75" cy="75" r="5"/>')
    shape, notes = read(p)
    assert boxes(shape)[:3] == [up(0, 0), up(20, 0), up(40, 0)]
    np.testing.assert_allclose(boxes(shape)[3], (70, 20, 80, 30), atol=1e-3)
    assert shape.holes == (False,) * 4 and notes == []


def test_holes_are_found_within_each_element_and_elements_may_overlap(tmp_path):
    ring = '<path fill-rule="evenodd" d="M0 0H50V50H0Z M10 10H40V40H10Z"/>'
    over = square(30, 30, 40)  # overlaps the ring: a part of its own, not a hole
    shape, _ = read(svg(tmp_path, ring + over))
    assert shape.holes == (False, True, False) and shape.parents == (-1, 0, -1)


@pytest.mark.parametrize("hidden", [
    square(60, 60, extra='display="none"'),
    square(60, 60, extra='style="display:none"'),
    f'<g style="display: none">{square(60, 60)}</g>',
    square(60, 60, extra='visibility="hidden"'),
    f'<g opacity="0">{square(60, 60)}</g>',
    square(60, 60, extra='fill="none"'),
    square(60, 60, extra='fill="red" fill-opacity="0"'),
    f"<defs>{square(60, 60)}</defs>",
    f'<clipPath id="c">{square(60, 60)}</clipPath>',
    f"<symbol>{square(60, 60)}</symbol>",
    f"<mask>{square(60, 60)}</mask>",
])
def test_what_is_not_drawn_is_not_read(tmp_path, hidden):
    shape, _ = read(svg(tmp_path, square(0, 0) + hidden))
    assert boxes(shape) == [up(0, 0)]


def test_visibility_of_a_child_overrides_its_group(tmp_path):
    visible = square(20, 0, extra='visibility="visible"')
    body = f'<g visibility="hidden">{square(0, 0)}{visible}</g>'
    assert boxes(read(svg(tmp_path, body))[0]) == [up(20, 0)]


def test_css_rules_the_style_attribute_and_important(tmp_path):
    style = ("<style>/* hide */ .off { display: none } #keep { display: inline } g > .dim { fill: none }"
             " rect.red { fill: #ff0000 !important } a:hover { fill: blue } @import url(x.css);</style>")
    body = (style + square(0, 0, extra='class="off"') + square(20, 0, extra='class="off" id="keep"')
            + "<g>" + square(40, 0, extra='class="dim"') + "</g>"
            + square(60, 0, extra='class="red" style="fill: blue"'))
    shape, notes = read(svg(tmp_path, body))
    assert boxes(shape) == [up(20, 0), up(60, 0)]
    assert shape.paints[1].fill == (1.0, 0.0, 0.0, 1.0)  # !important beats the style attribute
    assert any("a:hover" in n for n in notes) and any("@import" in n and "fetched" in n for n in notes)


def test_a_white_background_is_left_out_and_stroke_only_elements_are_named(tmp_path):
    body = (square(0, 0, 100, 'fill="white"') + square(20, 20) + '<path id="line" fill="none" stroke="black" '
            'd="M0 90 L90 90"/><path fill="none" stroke="red" d="M0 80 L90 80"/>')
    shape, notes = read(svg(tmp_path, body))
    assert boxes(shape) == [up(20, 20)]
    assert any("white background" in n and "rect:1 (line 1)" in n for n in notes)
    assert any("2 element(s) drawn only as outlines" in n and "'line'" in n for n in notes)
    outlines, _ = read(svg(tmp_path, '<path fill="none" stroke="black" d="M0 0 L50 50 L0 50"/>', name="o.svg"))
    assert outlines.closed == (False,)  # nothing filled: the stroked curves are the drawing


def test_warnings_never_name_an_id_an_element_does_not_have(tmp_path):
    body = "".join(square(10 * k, 0) for k in range(5)) + '<path fill="none" stroke="red" d="M0 90 L90 90"/>'
    _, notes = read(svg(tmp_path, body))
    (note,) = notes
    assert "path:1 (line 1)" in note and "'" not in note.split("such as")[1]


# --------------------------------------------------------------------------- use and symbols
def test_use_copies_with_offsets_symbols_and_viewboxes(tmp_path):
    body = ('<defs><rect id="s" width="10" height="10"/>'
            '<symbol id="sym" viewBox="0 0 1 1"><rect width="1" height="1"/></symbol></defs>'
            '<use href="#s" x="10" y="20"/><use xlink:href="#s" transform="translate(50 0)"/>'
            '<use href="#sym" x="70" y="70" width="20" height="20"/>')
    shape, notes = read(svg(tmp_path, body))
    assert boxes(shape) == [up(10, 20), up(50, 0), up(70, 70, 20)] and notes == []


def test_use_inherits_the_style_of_the_use_not_of_the_original(tmp_path):
    body = '<defs><rect id="s" width="10" height="10"/></defs><use href="#s" fill="#00ff00"/>'
    shape, _ = read(svg(tmp_path, body))
    assert shape.paints[0].fill == (0.0, 1.0, 0.0, 1.0)


@pytest.mark.parametrize("body", [
    '<use id="u" href="#u"/>',
    '<g id="g"><use href="#g"/></g>',
    '<defs><g id="a"><use href="#b"/></g><g id="b"><use href="#a"/></g></defs><use href="#a"/>',
])
def test_use_cycles_are_left_out_with_a_note(tmp_path, body):
    shape, notes = read(svg(tmp_path, square(0, 0) + body))
    assert boxes(shape) == [up(0, 0)]
    assert any("a cycle" in n for n in notes)


def test_nested_uses_expanding_exponentially_stop_at_the_limit(tmp_path):
    levels = ['<rect id="l0" width="1" height="1"/>']
    for k in range(1, 10):
        levels.append(f'<g id="l{k}">' + f'<use href="#l{k - 1}"/>' * 10 + "</g>")
    p = svg(tmp_path, "<defs>" + "".join(levels) + '</defs><use href="#l9"/>')  # 10^9 rectangles
    import time

    started = time.perf_counter()
    with pytest.raises(InputLimitError, match="draws 2222222224 elements, counting each copy <use> makes") as info:
        read_svg(p, max_elements=2000)
    assert time.perf_counter() - started < 2.0 and info.value.option == "max_elements"
    assert read_svg(svg(tmp_path, "<defs>" + "".join(levels[:3]) + '</defs><use href="#l2"/>', name="s.svg"),
                    max_elements=2000).n_contours == 100


def test_references_to_other_files_are_never_read(tmp_path, monkeypatch):
    import builtins
    import socket

    secret = tmp_path / "other.svg"
    secret.write_text(f'<svg {NS}><rect id="r" width="5" height="5"/></svg>')
    opened = []
    real_open = builtins.open
    monkeypatch.setattr(builtins, "open", lambda f, *a, **k: opened.append(str(f)) or real_open(f, *a, **k))
    monkeypatch.setattr(socket.socket, "connect", lambda *a: (_ for _ in ()).throw(AssertionError("network")))
    body = (f'<use href="{secret}#r"/><use href="http://127.0.0.1:9/x.svg#r"/>'
            f'<image href="{secret}" width="5" height="5"/>' + square(0, 0))
    p = svg(tmp_path, body, head='width="100" height="100"><?xml-stylesheet href="http://127.0.0.1:9/s.css"?')
    shape, notes = read(p)
    assert boxes(shape) == [up(0, 0)]
    assert str(secret) not in opened
    assert sum("nothing is fetched" in n for n in notes) == 2 and any("images" in n for n in notes)


# --------------------------------------------------------------------------- frames
def test_viewbox_and_preserve_aspect_ratio(tmp_path):
    head = 'width="200" height="100" viewBox="0 0 10 10"'  # meet: scale 10, centred in x
    assert boxes(read(svg(tmp_path, square(0, 0, 10), head=head))[0]) == [(50, 0, 150, 100)]
    head = 'width="200" height="100" viewBox="0 0 10 10" preserveAspectRatio="none"'
    assert boxes(read(svg(tmp_path, square(0, 0, 10), head=head, name="n.svg"))[0]) == [(0, 0, 200, 100)]
    head = 'width="200" height="100" viewBox="0 0 10 10" preserveAspectRatio="xMinYMin slice"'
    assert boxes(read(svg(tmp_path, square(0, 0, 10), head=head, name="s.svg"))[0]) == [(0, -100, 200, 100)]


def test_nested_svg_viewports_and_percentages(tmp_path):
    body = ('<svg x="50" y="50" width="50" height="50" viewBox="0 0 5 5">' + square(0, 0, 5) + "</svg>"
            '<rect x="10%" y="0" width="20%" height="10"/>')
    assert boxes(read(svg(tmp_path, body))[0]) == [(50, 0, 100, 50), (10, 90, 30, 100)]


@pytest.mark.parametrize("transform,note", [("scale(0)", None), ("matrix(1 2 2 4 0 0)", None),
                                            ("rotate(oops)", "malformed transform")])
def test_degenerate_and_malformed_transforms(tmp_path, transform, note):
    shape, notes = read(svg(tmp_path, square(0, 0) + square(20, 0, extra=f'transform="{transform}"')))
    if note is None:  # collapsed to a point or a line: that element is dropped, with a warning
        assert boxes(shape) == [up(0, 0)] and any("dropped" in n for n in notes)
    else:  # ignored, as browsers do
        assert boxes(shape) == [up(0, 0), up(20, 0)] and any(note in n for n in notes)


def test_huge_transforms_are_refused_naming_the_element(tmp_path):
    with pytest.raises(InputFileError, match="'big' has coordinates that are not finite"):
        read_svg(svg(tmp_path, square(0, 0, extra='id="big" transform="scale(1e300) scale(1e300)"')))


def test_ten_thousand_nested_groups(tmp_path):
    body = '<g transform="translate(1 0)">' * 10_000 + square(0, 0) + "</g>" * 10_000
    head = 'width="20000" height="100"'
    assert boxes(read(svg(tmp_path, body, head=head))[0]) == [up(10_000, 0)]


# --------------------------------------------------------------------------- paints
def test_fill_and_stroke_paints_are_kept(tmp_path):
    body = ('<linearGradient id="g"><stop offset="0" stop-color="#ff0000"/><stop offset="1" '
            'style="stop-color: #0000ff"/></linearGradient>'
            + square(0, 0, extra='fill="rgb(0, 128, 255)" fill-opacity="0.5" stroke="red" stroke-width="2"')
            + '<g opacity="0.5" color="#00ff00">' + square(20, 0, extra='fill="currentColor"') + "</g>"
            + square(40, 0, extra='fill="url(#g)"') + square(60, 0, extra='fill="url(#missing) yellow"'))
    shape, _ = read(svg(tmp_path, body, head='width="100" height="100" viewBox="0 0 50 50"'))
    a, b, c, d = shape.paints
    assert a.fill == (0.0, 128 / 255, 1.0, 0.5) and a.stroke == (1.0, 0.0, 0.0, 1.0) and a.stroke_width == 4.0
    assert b.fill == (0.0, 1.0, 0.0, 0.5) and b.stroke[3] == 0.0 and b.stroke_width == 0.0
    assert c.fill == (0.5, 0.0, 0.5, 1.0) and d.fill == (1.0, 1.0, 0.0, 1.0)


def test_a_hole_is_painted_like_its_outer_contour(tmp_path):
    shape, _ = read(svg(tmp_path, '<path fill="#123456" d="M0 0H50V50H0Z M10 10V40H40V10Z"/>'))
    assert shape.holes == (False, True) and shape.paints[0] == shape.paints[1]


# --------------------------------------------------------------------------- picking elements
def test_pick_by_id_tag_and_group_in_document_order(tmp_path):
    body = (f'<g id="left">{square(0, 0)}{square(0, 20)}</g>' + square(50, 0, extra='id="r"')
            + '<path d="M80 80h10v10h-10z"/>')
    p = svg(tmp_path, body)
    assert boxes(read_svg(p, element="left")) == [up(0, 0), up(0, 20)]
    assert boxes(read_svg(p, element=["path:1", "r"])) == [up(50, 0), up(80, 80)]
    assert boxes(read_svg(p, element=["left", "rect:2"])) == [up(0, 0), up(0, 20)]  # inside a group picked
    assert boxes(read_svg(p, element="rect:3")) == [up(50, 0)]
    with pytest.raises(InputFileError, match="has no element 'rect:9'.*ids: left, r"):
        read_svg(p, element="rect:9")


def test_tag_n_counts_from_1_and_a_miss_says_how_many_there_are(tmp_path):
    p = svg(tmp_path, square(0, 0) + square(20, 0) + '<path d="M80 80h10v10h-10z"/>')
    assert boxes(read_svg(p, element="rect:1")) == [up(0, 0)] and boxes(read_svg(p, element="rect:2")) == [up(20, 0)]
    messages = {}
    for spec in ("rect:0", "rect:3", "path:2", "circle:1", "nosuch"):
        with pytest.raises(InputFileError) as info:
            read_svg(p, element=spec)
        messages[spec] = str(info.value).split(": ", 1)[1]
    assert messages == {
        "rect:0": "has no element 'rect:0': TAG:N counts from 1, rect:1 is the first <rect>; ids: none",
        "rect:3": "has no element 'rect:3': it has 2 <rect> elements, and TAG:N counts from 1; ids: none",
        "path:2": "has no element 'path:2': it has 1 <path> element, and TAG:N counts from 1; ids: none",
        "circle:1": "has no element 'circle:1': it has no <circle>, and TAG:N counts from 1; ids: none",
        "nosuch": "has no element 'nosuch' (give an id, or TAG:N for the N-th <TAG>, counting from 1); ids: none",
    }


def test_a_picked_element_inside_defs_is_read_with_its_ancestors_transforms(tmp_path):
    body = '<defs><g transform="translate(30 40)">' + square(0, 0, extra='id="hidden"') + "</g></defs>" + square(0, 0)
    assert boxes(read_svg(svg(tmp_path, body), element="hidden")) == [up(30, 40)]


# --------------------------------------------------------------------------- encodings and compression
@pytest.mark.parametrize("encoding", ["utf-16", "utf-32", "latin-1", "windows-1252", "shift_jis"])
def test_documents_in_other_encodings(tmp_path, encoding):
    word = "\u65e5\u672c" if encoding == "shift_jis" else "caf\u00e9"
    text = (f'<?xml version="1.0" encoding="{encoding}"?><svg {NS} width="100" height="100">'
            f"<title>{word}</title>{square(0, 0)}</svg>")
    p = tmp_path / "e.svg"
    p.write_bytes(text.encode(encoding))
    assert boxes(read(p)[0]) == [up(0, 0)]


def test_bytes_invalid_in_the_declared_encoding_are_refused(tmp_path):
    p = tmp_path / "bad.svg"
    p.write_bytes(b'<?xml version="1.0" encoding="utf-8"?><svg xmlns="http://www.w3.org/2000/svg">'
                  b"<title>\xff\xfe caf\xe9</title></svg>")
    with pytest.raises(InputFileError, match="not well-formed|not valid"):
        read_svg(p)


def test_svgz_is_read_and_bounded(tmp_path):
    p = tmp_path / "a.svgz"
    p.write_bytes(gzip.compress(f"<svg {NS} width='100' height='100'>{square(0, 0)}</svg>".encode()))
    assert boxes(read_svg(p)) == [up(0, 0)]
    bomb = tmp_path / "bomb.svgz"
    bomb.write_bytes(gzip.compress(b"<svg " + b" " * 5_000_000 + b"/>"))
    with pytest.raises(InputLimitError, match="decompresses to more than 1000000 bytes"):
        read_svg(bomb, max_bytes=1_000_000)


def test_elements_over_the_limit_are_refused_while_parsing(tmp_path):
    p = svg(tmp_path, square(0, 0) * 50)
    with pytest.raises(InputLimitError, match="has more than 20 elements") as info:
        read_svg(p, max_elements=20)
    assert info.value.limit == 20
    assert read_svg(p, max_elements=51).n_contours == 50


@pytest.mark.parametrize("body,outcome", [
    ('<path d=""/>', "no drawable shape"),
    ('<rect width="1e400" height="10"/>', "no drawable shape"),
    ('<path d="M0 0 A 1e-300 1e-300 0 0 1 10 10 L 0 10 Z"/>', None),  # radii too small: scaled up, a half circle
    ('<path d="M0 0 A 0 5 0 0 1 10 10 L 0 10 Z"/>', 3),
    ('<linearGradient id="g" href="#g"/><rect fill="url(#g)" width="3" height="3"/>', "no drawable shape"),
    ('<rect width="3" height="3" stroke="red" stroke-width="1e309"/>', 4),
    ('<rect width="3" height="3" rx="-5" ry="1e309"/>', None),
    ('<defs><symbol id="s" viewBox="0 0 1 1"><rect width="1" height="1"/></symbol></defs>'
     '<use href="#s" width="1e308" height="1e308"/>', "out of range"),
    ('<path d="M 0 0 z z z M 5 5 h 3 v 3 z"/>', 3),
])
def test_odd_documents_give_a_shape_or_a_clear_error(tmp_path, body, outcome):
    p = svg(tmp_path, body)
    if isinstance(outcome, str):
        with pytest.raises((InputFileError, InvalidShapeError), match=outcome):
            read(p)
        return
    shape, _ = read(p)
    assert all(np.isfinite(c).all() for c in shape.contours)
    if outcome is not None:
        assert shape.n_vertices == outcome
