"""Tests for shapemorph.io.readers: the registry, and the Shape a reader returns."""

import dataclasses
import json
import shutil
import sys
import warnings

import numpy as np
import pytest

from shapemorph.errors import InputFileError, InputLimitError, InvalidShapeError, ShapemorphWarning
from shapemorph.examples import example_path
from shapemorph.geometry.contour import signed_area
from shapemorph.io.base import check_input_file
from shapemorph.io.readers import FORMATS, format_for_path
from shapemorph.io.readers import read as read_shape
from shapemorph.shape import Shape, as_shape

SQUARE = [[0, 0], [10, 0], [10, 10], [0, 10]]
SVG = ('<svg xmlns="http://www.w3.org/2000/svg" width="20" height="20">'
       '<rect x="0" y="0" width="10" height="10"/></svg>')


def expected_square(shape):
    assert len(shape.contours) == 1
    assert sorted(map(tuple, shape.contours[0])) == [(0, 0), (0, 10), (10, 0), (10, 10)]
    assert signed_area(shape.contours[0]) > 0


def test_dispatch_by_extension(tmp_path):
    (tmp_path / "a.json").write_text(json.dumps({"contours": [SQUARE]}))
    (tmp_path / "a.csv").write_text("x,y\n" + "\n".join(f"{x},{y}" for x, y in SQUARE))
    np.save(tmp_path / "a.npy", np.array(SQUARE))
    (tmp_path / "a.svg").write_text(SVG)
    for name in ("a.json", "a.csv", "a.npy"):
        expected_square(read_shape(tmp_path / name))
    svg = read_shape(str(tmp_path / "a.svg"))
    # SVG is flipped: the square at the top of a 20 px high picture spans y 10..20.
    assert sorted(map(tuple, svg.contours[0])) == [(0, 10), (0, 20), (10, 10), (10, 20)]
    assert read_shape(tmp_path / "a.json").name == str(tmp_path / "a.json")


def test_dispatch_to_image_reader(tmp_path):
    Image = pytest.importorskip("PIL.Image")
    pytest.importorskip("skimage")
    img = Image.new("L", (40, 40), 255)
    img.paste(0, (10, 10, 30, 30))
    img.save(tmp_path / "a.png")
    shape = read_shape(tmp_path / "a.png")
    assert shape.holes == (False,)
    c = shape.contours[0]
    np.testing.assert_allclose([c[:, 0].min(), c[:, 0].max()], [10, 30], atol=0.6)


def test_fmt_overrides_the_extension(tmp_path):
    path = tmp_path / "shape.dat"
    path.write_text(json.dumps(SQUARE))
    expected_square(read_shape(path, fmt="json"))
    with pytest.raises(InputFileError, match="unknown input format '.dat'"):
        read_shape(path)
    svg_named = tmp_path / "b.svg"
    svg_named.write_text("<svg")
    with pytest.raises(InputFileError, match="not valid JSON"):
        read_shape(svg_named, fmt="json")
    with pytest.raises(ValueError, match="json, csv, npy, svg, image, font"):
        read_shape(path, fmt="xml")
    assert FORMATS == ("json", "csv", "npy", "svg", "image", "font")


@pytest.mark.parametrize("kind,fragment", [
    ("missing", "no such file"), ("folder", "is a folder"), ("empty", "is empty"),
])
@pytest.mark.parametrize("ext", [".json", ".csv", ".npy", ".svg", ".png", ".ttf"])
def test_unusable_files(tmp_path, kind, fragment, ext):
    path = tmp_path / f"x{ext}"
    if kind == "folder":
        path.mkdir()
    elif kind == "empty":
        path.write_bytes(b"")
    spec = f"{path}:A" if ext == ".ttf" else str(path)
    with pytest.raises(InputFileError) as exc_info:
        read_shape(spec)
    msg = str(exc_info.value)
    assert msg.startswith(str(path)) and fragment in msg and "\n" not in msg


def test_size_limit(tmp_path):
    path = tmp_path / "big.json"
    path.write_text(json.dumps(SQUARE))
    with pytest.raises(InputLimitError, match="is 36 bytes .the max_bytes limit is 10") as info:
        check_input_file(path, max_bytes=10)
    assert (info.value.option, info.value.limit) == ("max_bytes", 10)
    assert isinstance(info.value, InputFileError)
    assert check_input_file(path) == path.stat().st_size
    with pytest.raises(InputLimitError, match="max_bytes"):
        read_shape(path, max_bytes=35)
    expected_square(read_shape(path, max_bytes=36))


def test_colon_in_a_plain_path(tmp_path):
    path = tmp_path / "a.json"
    path.write_text(json.dumps(SQUARE))
    # Not a font on the left of the colon: the whole spec is a (missing) path.
    with pytest.raises(InputFileError) as exc_info:
        read_shape(f"{path}:3")
    assert str(exc_info.value).startswith(f"{path}:3: no such file")
    odd = tmp_path / "odd:name.json"
    odd.write_text(json.dumps(SQUARE))
    expected_square(read_shape(str(odd)))


def test_format_for_path():
    assert format_for_path("x.SVG") == "svg"
    assert format_for_path("a/b.jpeg") == "image"
    assert format_for_path("f.otf") == "font"
    assert format_for_path("noext") is None


# --- the Shape a reader returns ---------------------------------------------------

def test_read_shape_is_immutable_and_owns_its_arrays(tmp_path):
    (tmp_path / "a.json").write_text(json.dumps({"contours": [SQUARE]}))
    shape = read_shape(tmp_path / "a.json")
    c = shape.contours[0]
    assert c.dtype == np.float64 and c.flags.c_contiguous
    with pytest.raises(ValueError):
        c[0, 0] = 1
    with pytest.raises(dataclasses.FrozenInstanceError):
        shape.name = "other"


def test_shape_checks_one_flag_per_contour():
    with pytest.raises(InvalidShapeError, match="one hole flag, parent, closed flag and paint per contour"):
        Shape((np.array(SQUARE, float),), (False, True), (-1, -1))


def square(cx, cy, half, ccw=True):
    pts = np.array([[cx - half, cy - half], [cx + half, cy - half],
                    [cx + half, cy + half], [cx - half, cy + half]], dtype=float)
    return pts if ccw else pts[::-1]


def test_main_contour_picks_the_largest_part_net_of_holes():
    # Part 0 is bigger, but its hole leaves less than part 2.
    shape = as_shape([square(0, 0, 10), square(0, 0, 9, ccw=False), square(50, 0, 8)])
    assert shape.holes == (False, True, False)
    assert shape.main_contour() == 2


def test_main_contour_single_and_open():
    assert as_shape(np.array(SQUARE, float)).main_contour() == 0
    shape = as_shape([np.array([[0, 0], [1, 0]], float), np.array([[0, 0], [5, 5]], float)], closed=False)
    assert shape.main_contour() == 1


@pytest.mark.skipif(shutil.which("fc-match") is None, reason="fontconfig is not installed")
def test_font_name_spec_needs_a_real_match():
    from shapemorph.io.font_reader import resolve_font_name

    if resolve_font_name("DejaVu Sans") is None:
        pytest.skip("DejaVu Sans is not installed")
    shape = read_shape("DejaVu Sans:o")
    assert shape.holes.count(True) == 1
    assert read_shape("DejaVu Sans", glyph="o").holes == shape.holes


@pytest.mark.parametrize("module,ext,extra", [
    ("PIL", ".png", "raster"), ("skimage", ".png", "raster"),
    ("fontTools", ".ttf", "fonts"),
])
def test_missing_optional_package_names_the_extra(tmp_path, monkeypatch, module, ext, extra):
    from shapemorph.errors import MissingDependencyError

    path = tmp_path / f"x{ext}"
    path.write_bytes(b"placeholder")
    monkeypatch.setitem(sys.modules, module, None)
    with pytest.raises(MissingDependencyError) as exc_info:
        read_shape(f"{path}:A" if ext == ".ttf" else path)
    assert exc_info.value.extra == extra
    assert f"shapemorph[{extra}]" in str(exc_info.value)


def test_max_vertices_refuses_any_format_with_the_count(tmp_path):
    from shapemorph.errors import VertexLimitError

    p = tmp_path / "square.json"
    p.write_text(json.dumps([[0, 0], [1, 0], [1, 1], [0.5, 1.5], [0, 1]]))
    assert len(read_shape(p, max_vertices=5).contours[0]) == 5
    with pytest.raises(VertexLimitError, match="has 5 vertices, more than the max_vertices limit of 4") as info:
        read_shape(p, max_vertices=4)
    assert (info.value.count, info.value.limit, info.value.in_path_data) == (5, 4, False)
    with pytest.raises(ValueError, match="max_vertices"):
        read_shape(p, max_vertices=0)


# --------------------------------------------------------------------------- FILE.svg#ID
_TWO = ('<svg xmlns="http://www.w3.org/2000/svg" width="200" height="100" viewBox="0 0 200 100">'
        '<circle id="round" cx="50" cy="50" r="40"/><rect id="square" x="110" y="10" width="80" height="80"/></svg>')


def test_an_svg_path_names_the_elements_to_read_after_a_hash(tmp_path):
    from shapemorph.io.readers import read

    path = tmp_path / "two.svg"
    path.write_text(_TWO, encoding="utf-8")
    whole = read(path)
    circle = read(f"{path}#round")
    square = read(f"{path}#square")
    both = read(f"{path}#round,square")
    assert whole.n_contours == both.n_contours == 2 and circle.n_contours == square.n_contours == 1
    assert circle.contours[0][:, 0].max() < 100 < square.contours[0][:, 0].min()
    # The spec's pick takes precedence over element=, so each input of a morph can have its own.
    assert np.array_equal(read(f"{path}#square", element="round").contours[0], square.contours[0])
    assert np.array_equal(read(f"{path}#rect:1").contours[0], square.contours[0])
    with pytest.raises(InputFileError, match="nothing"):
        read(f"{path}#nothing")


def test_a_file_whose_name_holds_a_hash_is_read_as_it_is(tmp_path):
    from shapemorph.io.readers import read

    (tmp_path / "two.svg").write_text(_TWO, encoding="utf-8")
    literal = tmp_path / "two.svg#round"  # a file of that very name, holding both elements
    literal.write_text(_TWO, encoding="utf-8")
    assert read(literal, fmt="svg").n_contours == 2
    assert read(tmp_path / "two.svg#square").n_contours == 1
    missing = tmp_path / "none.svg"
    with pytest.raises(InputFileError, match="none.svg"):
        read(f"{missing}#round")


def test_a_hash_after_a_file_that_is_not_an_svg_or_before_nothing_says_so(tmp_path):
    from shapemorph.io.readers import read

    (tmp_path / "s.json").write_text("[[0, 0], [1, 0], [0, 1]]", encoding="utf-8")
    (tmp_path / "two.svg").write_text(_TWO, encoding="utf-8")
    with pytest.raises(InputFileError, match=r"picks elements of an SVG file, and .*s.json is not one"):
        read(tmp_path / "s.json#round")
    for spec in ("two.svg#", "two.svg#,"):
        with pytest.raises(InputFileError, match="no element named after '#'"):
            read(tmp_path / spec)


# --- what the messages and options say -------------------------------------------------

def test_fmt_is_for_files_and_streams_not_for_the_bundled_shapes(tmp_path):
    heart = read_shape("heart")
    for fmt in FORMATS:  # the bundled heart is read as itself, whatever the format asked for the user's inputs
        np.testing.assert_array_equal(read_shape("heart", fmt=fmt).contours[0], heart.contours[0])
    own = tmp_path / "heart"  # a file of that name comes first, and takes the format
    own.write_text("0,0\n1,0\n1,1\n0,1\n")
    assert read_shape(str(own), fmt="csv").n_vertices == 4
    with pytest.raises(InputFileError, match="unknown input format"):
        read_shape(str(own))


def test_a_folder_named_like_a_bundled_shape_does_not_hide_it(tmp_path, monkeypatch, recwarn):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "star").mkdir()  # PNG frames written with -o star/, say: no folder is a shape
    np.testing.assert_array_equal(read_shape("star").contours[0], read_shape(example_path("star")).contours[0])
    assert not recwarn.list


def test_a_file_named_like_a_bundled_shape_comes_first_and_says_how_to_reach_either(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "star").write_text(json.dumps({"contours": [[[0, 0], [1, 0], [0, 1]]]}))
    with pytest.warns(ShapemorphWarning) as caught:
        assert read_shape("star", fmt="json").n_vertices == 3  # the user's file, as before
    (message,) = [str(w.message) for w in caught]
    assert message.startswith("star: ") and "not the bundled shape" in message
    assert f"./star" in message and example_path("star") in message  # the file named plainly; the bundled one
    assert read_shape(example_path("star")).n_vertices > 3
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert read_shape("./star", fmt="json").n_vertices == 3  # named as a path: no doubt, no warning


def test_an_input_without_extension_names_the_option_that_chooses_its_format(tmp_path):
    path = tmp_path / "noext"
    path.write_text(json.dumps(SQUARE))
    with pytest.raises(InputFileError, match=r"no extension.*choose the format with --from FORMAT, fmt= in Python"):
        read_shape(path)
    expected_square(read_shape(path, fmt="json"))


def test_a_font_name_nothing_is_installed_under_says_so(monkeypatch):
    import shapemorph.io.font_reader as font_reader

    monkeypatch.setattr(font_reader, "resolve_font_name", lambda name: None)  # no installed font matches
    monkeypatch.setattr(font_reader, "find_font_file", lambda name: None)
    for spec, glyph in (("Comic Sans:A", None), ("Comic Sans", "A")):
        monkeypatch.setattr(font_reader, "fontconfig_available", lambda: True)
        with pytest.raises(InputFileError) as info:
            read_shape(spec, glyph=glyph)
        assert str(info.value) == f"{spec}: no such file, and no installed font is named 'Comic Sans'"
        monkeypatch.setattr(font_reader, "fontconfig_available", lambda: False)
        with pytest.raises(InputFileError, match=r"fontconfig \(fc-match\) is not installed to find a font named"):
            read_shape(spec, glyph=glyph)
    for spec in ("missing.json:2", "folder/missing:A", "Comic Sans"):  # file names, or no glyph asked for
        with pytest.raises(InputFileError) as info:
            read_shape(spec)
        assert str(info.value) == f"{spec}: no such file"


@pytest.mark.skipif(shutil.which("fc-match") is None, reason="fontconfig is not installed")
def test_a_font_name_fontconfig_does_not_know_says_so():
    with pytest.raises(InputFileError, match="no installed font is named 'Nosuch Family Qwzx'"):
        read_shape("Nosuch Family Qwzx:A")
