"""Tests for shapemorph.io.points_reader: JSON, CSV and NPY point lists."""

import json

import numpy as np
import pytest

from shapemorph.errors import InputFileError, InvalidShapeError
from shapemorph.geometry.contour import signed_area
from shapemorph.io.points_reader import read_csv, read_json, read_npy

SQUARE = [[0, 0], [10, 0], [10, 10], [0, 10]]
SQUARE_CW = SQUARE[::-1]
INNER_CCW = [[3, 3], [6, 3], [6, 6], [3, 6]]


def write(tmp_path, name, content):
    p = tmp_path / name
    if isinstance(content, bytes):
        p.write_bytes(content)
    else:
        p.write_text(content, encoding="utf-8")
    return p


def assert_one_line_error(exc_info, path, fragment=None):
    msg = str(exc_info.value)
    assert msg.startswith(str(path)), msg
    assert "\n" not in msg
    if fragment is not None:
        assert fragment in msg, msg


# --- JSON: valid files ------------------------------------------------------

def test_bare_list_is_one_closed_contour(tmp_path):
    shape = read_json(write(tmp_path, "a.json", json.dumps(SQUARE_CW)))
    assert shape.closed == (True,) and shape.holes == (False,) and shape.parents == (-1,)
    c = shape.contours[0]
    assert c.dtype == np.float64 and c.shape == (4, 2)
    assert signed_area(c) > 0  # reoriented counter-clockwise
    assert sorted(map(tuple, c)) == sorted(map(tuple, np.array(SQUARE, float)))


def test_contours_with_holes_classified_by_nonzero(tmp_path):
    doc = {"contours": [INNER_CCW, SQUARE_CW], "name": "ignored", "licence": "x"}
    shape = read_json(write(tmp_path, "a.json", json.dumps(doc)))
    assert shape.holes == (True, False)
    assert shape.parents == (1, -1)
    assert signed_area(shape.contours[0]) < 0 < signed_area(shape.contours[1])


def test_holes_given_are_used(tmp_path):
    # Same direction: nonzero alone would not call it a hole; the file says it is one.
    doc = {"contours": [SQUARE, INNER_CCW], "holes": [False, True]}
    shape = read_json(write(tmp_path, "a.json", json.dumps(doc)))
    assert shape.holes == (False, True) and shape.parents == (-1, 0)
    assert signed_area(shape.contours[1]) < 0


def test_closed_flags(tmp_path):
    doc = {"contours": [SQUARE, [[20, 0], [30, 5]]], "closed": [True, False]}
    shape = read_json(write(tmp_path, "a.json", json.dumps(doc)))
    assert shape.closed == (True, False)
    np.testing.assert_array_equal(shape.contours[1], [[20, 0], [30, 5]])
    shape = read_json(write(tmp_path, "b.json", json.dumps({"contours": [SQUARE], "closed": False})))
    assert shape.closed == (False,)
    np.testing.assert_array_equal(shape.contours[0], SQUARE)  # open: order kept


def test_too_few_points_are_refused_naming_the_file(tmp_path):
    path = write(tmp_path, "a.json", json.dumps([[0, 0], [1, 1]]))
    with pytest.raises(InvalidShapeError, match="at least 3 distinct points") as err:
        read_json(path)
    assert str(err.value).startswith(str(path))


# --- JSON: malformed files --------------------------------------------------

BAD_JSON = [
    ("syntax", b'{"contours": [[[0, 0], [1, 0],]]}', "not valid JSON"),
    ("truncated", b'{"contours": [[[0, 0], [1, 0], [1', "not valid JSON"),
    ("garbage", bytes(range(256)) * 4, "UTF-8"),
    ("latin1", '[[0, 0], [1, 0], [1, 1]] \u00e9'.encode("latin-1"), "UTF-8"),
    ("number", b"42", "expected"),
    ("string", b'"hello"', "expected"),
    ("null", b"null", "null"),
    ("no_contours_key", b'{"points": [[0, 0]]}', '"contours"'),
    ("contours_not_list", b'{"contours": 3}', '"contours" must be a list'),
    ("contours_empty", b'{"contours": []}', "empty"),
    ("contour_not_list", b'{"contours": [5]}', "contour 0 is not a list"),
    ("contour_empty", b'{"contours": [[[0, 0], [1, 0], [1, 1]], []]}', "contour 1 has no points"),
    ("bare_empty", b"[]", "contour 0 has no points"),
    ("point_string", b'[[0, 0], [1, 0], [1, 1], "1, 2"]', "contour 0 point 3 is not a pair of numbers"),
    ("coordinate_string", b'[[0, 0], [1, 0], [1, 1], ["1", 2]]', "contour 0 point 3 is not a pair of numbers"),
    ("coordinate_null", b'[[0, 0], [1, 0], [1, 1], [null, 2]]', "contour 0 point 3 is not a pair of numbers"),
    ("coordinate_bool", b'[[0, 0], [1, 0], [true, 1]]', "contour 0 point 2 is not a pair of numbers"),
    ("three_coordinates", b'[[0, 0, 0], [1, 0], [1, 1]]', "contour 0 point 0 is not a pair of numbers"),
    ("one_coordinate", b'[[0, 0], [1], [1, 1]]', "contour 0 point 1 is not a pair of numbers"),
    ("point_object", b'[[0, 0], {"x": 1, "y": 0}, [1, 1]]', "contour 0 point 1 is not a pair"),
    ("nan", b'[[0, 0], [1, 0], [NaN, 1]]', "contour 0 point 2 is not finite"),
    ("infinity", b'[[0, 0], [-Infinity, 0], [1, 1]]', "contour 0 point 1 is not finite"),
    ("overflow_float", b'[[0, 0], [1e400, 0], [1, 1]]', "contour 0 point 1 is not finite"),
    ("overflow_int", b'[[0, 0], [1' + b"0" * 400 + b', 0], [1, 1]]', "contour 0 point 1 is not finite"),
    ("closed_bad", b'{"contours": [[[0, 0], [1, 0], [1, 1]]], "closed": "yes"}', '"closed"'),
    ("closed_length", b'{"contours": [[[0, 0], [1, 0], [1, 1]]], "closed": [true, false]}', '"closed"'),
    ("holes_bad", b'{"contours": [[[0, 0], [1, 0], [1, 1]]], "holes": true}', '"holes"'),
    ("hole_open", b'{"contours": [[[0, 0], [1, 0], [1, 1]]], "closed": false, "holes": [true]}',
     "not closed"),
    ("hole_orphan", b'{"contours": [[[0, 0], [1, 0], [1, 1]]], "holes": [true]}', "no outer contour"),
    ("deep", b"[" * 100000 + b"]" * 100000, None),
]


@pytest.mark.parametrize("name,content,fragment", BAD_JSON, ids=[b[0] for b in BAD_JSON])
def test_malformed_json(tmp_path, name, content, fragment):
    path = write(tmp_path, f"{name}.json", content)
    with pytest.raises(InputFileError) as exc_info:
        read_json(path)
    assert_one_line_error(exc_info, path, fragment)


@pytest.mark.parametrize("kind", ["missing", "folder", "empty"])
def test_unreadable_json(tmp_path, kind):
    path = tmp_path / "x.json"
    if kind == "folder":
        path.mkdir()
    elif kind == "empty":
        path.write_bytes(b"")
    with pytest.raises(InputFileError) as exc_info:
        read_json(path)
    assert_one_line_error(exc_info, path, {"missing": "no such file", "folder": "folder",
                                           "empty": "empty"}[kind])


# --- CSV ----------------------------------------------------------------------

@pytest.mark.parametrize("text", [
    "x,y\n0,0\n10,0\n10,10\n0,10\n",
    "0,0\n10,0\n10,10\n0,10",
    "# a comment\n\nx;y\n0;0\n10;0\n\n10;10\n0;10\n",
    "0 0\n10\t0\n10   10\n0 10\n",
    "\ufeffx,y\r\n0,0\r\n1e1,0\r\n10,+10\r\n0,1.0e1\r\n",
])
def test_csv_variants(tmp_path, text):
    shape = read_csv(write(tmp_path, "a.csv", text))
    assert shape.closed == (True,)
    c = shape.contours[0]
    assert sorted(map(tuple, c)) == [(0, 0), (0, 10), (10, 0), (10, 10)]
    assert signed_area(c) > 0


BAD_CSV = [
    ("three_columns", "0,0,0\n1,0,0\n", "line 1: expected 2 columns"),
    ("one_column", "x,y\n0,0\n5\n", "line 3: expected 2 columns"),
    ("text", "0,0\n1,0\nabc,1\n", "line 3: 'abc' is not a number"),
    ("late_header", "0,0\nx,y\n", "line 2"),
    ("nan", "0,0\nnan,1\n1,1\n", "line 2"),
    ("inf", "0,0\n1,inf\n1,1\n", "line 2"),
    ("overflow", "0,0\n1,1e999\n1,1\n", "line 2"),
    ("only_header", "x,y\n", "no points"),
    ("only_comments", "# nothing\n\n", "no points"),
    ("binary", bytes(range(1, 256)), "UTF-8"),
]


@pytest.mark.parametrize("name,content,fragment", BAD_CSV, ids=[b[0] for b in BAD_CSV])
def test_malformed_csv(tmp_path, name, content, fragment):
    path = write(tmp_path, f"{name}.csv", content)
    with pytest.raises(InputFileError) as exc_info:
        read_csv(path)
    assert_one_line_error(exc_info, path, fragment)


# --- NPY ----------------------------------------------------------------------

def test_npy_single_and_stacked(tmp_path):
    path = tmp_path / "a.npy"
    np.save(path, np.array(SQUARE_CW, dtype=np.int32))
    shape = read_npy(path)
    assert len(shape.contours) == 1 and signed_area(shape.contours[0]) > 0
    stack = np.array([SQUARE, [[20, 0], [22, 0], [22, 2], [20, 2]]], dtype=np.float32)
    np.save(path, stack)
    shape = read_npy(path)
    assert len(shape.contours) == 2 and shape.holes == (False, False)
    np.testing.assert_array_equal(shape.contours[1], stack[1])


def _npy_bytes(arr, allow_pickle=False):
    import io
    buf = io.BytesIO()
    np.save(buf, arr, allow_pickle=allow_pickle)
    return buf.getvalue()


BAD_NPY = [
    ("wrong_shape", _npy_bytes(np.zeros((4, 3))), "expected an (N, 2) or (K, N, 2) array"),
    ("one_dim", _npy_bytes(np.zeros(8)), "expected an (N, 2)"),
    ("object", _npy_bytes(np.array([[0, "a"], [1, 2]], dtype=object), allow_pickle=True), "object"),
    ("bool", _npy_bytes(np.ones((4, 2), dtype=bool)), "bool"),
    ("complex", _npy_bytes(np.ones((4, 2), dtype=complex)), "complex"),
    ("truncated", _npy_bytes(np.zeros((100, 2)))[:-40], "truncated"),
    ("garbage", b"this is not an array at all, just text", "not a NumPy .npy file"),
    ("nan", _npy_bytes(np.array([[0, 0], [1, np.nan], [1, 1]])), "contour 0 point 1 is not finite"),
    ("no_points", _npy_bytes(np.zeros((0, 2))), "contour 0 has no points"),
    ("no_contours", _npy_bytes(np.zeros((0, 3, 2))), "no contours"),
]


@pytest.mark.parametrize("name,content,fragment", BAD_NPY, ids=[b[0] for b in BAD_NPY])
def test_malformed_npy(tmp_path, name, content, fragment):
    path = write(tmp_path, f"{name}.npy", content)
    with pytest.raises(InputFileError) as exc_info:
        read_npy(path)
    assert_one_line_error(exc_info, path, fragment)


def test_npz_is_refused(tmp_path):
    path = tmp_path / "a.npy"
    with open(path, "wb") as f:
        np.savez(f, a=np.zeros((3, 2)))
    with pytest.raises(InputFileError) as exc_info:
        read_npy(path)
    assert_one_line_error(exc_info, path, "zip archive")
