"""Tests for shapemorph.io.font_reader with fonts built by the tests (and a system font)."""

import math
import shutil
from pathlib import Path

import numpy as np
import pytest
import shapely

from shapemorph.errors import InputFileError
from shapemorph.geometry.contour import signed_area
from shapemorph.io.font_reader import read_font_glyph, resolve_font_name
from shapemorph.io.readers import read as read_shape
from shapemorph.geometry.curves import DEFAULT_TOLERANCE_REL

pytest.importorskip("fontTools")
from fontTools.fontBuilder import FontBuilder  # noqa: E402
from fontTools.pens.t2CharStringPen import T2CharStringPen  # noqa: E402
from fontTools.pens.ttGlyphPen import TTGlyphPen  # noqa: E402

# TrueType convention: outer contours clockwise, holes counter-clockwise (y up).
OUTER_CW = [(100, 0), (100, 700), (600, 700), (600, 0)]
HOLE_CCW = [(250, 200), (450, 200), (450, 500), (250, 500)]
# A contour of off-curve points only: every on-curve point is implied.
OCTAGON = [(round(350 + 250 * math.cos(k * math.pi / 4)), round(350 + 250 * math.sin(k * math.pi / 4)))
           for k in range(8)]
# Four cubic quarter arcs of a circle (CFF).
KAPPA = 4 / 3 * (math.sqrt(2) - 1)
R, CX, CY = 300.0, 350.0, 350.0


def circle_cubics():
    pieces = []
    for k in range(4):
        a, b = k * math.pi / 2, (k + 1) * math.pi / 2
        p0 = np.array([CX + R * math.cos(a), CY + R * math.sin(a)])
        p3 = np.array([CX + R * math.cos(b), CY + R * math.sin(b)])
        p1 = p0 + KAPPA * R * np.array([-math.sin(a), math.cos(a)])
        p2 = p3 - KAPPA * R * np.array([-math.sin(b), math.cos(b)])
        pieces.append((p0, p1, p2, p3))
    return pieces


def draw_polygon(pen, pts):
    pen.moveTo(pts[0])
    for p in pts[1:]:
        pen.lineTo(p)
    pen.closePath()


def build_ttf(path):
    fb = FontBuilder(1000, isTTF=True)
    fb.setupGlyphOrder([".notdef", "space", "A", "O", "boxhole"])
    fb.setupCharacterMap({32: "space", 65: "A", 79: "O"})
    glyphs = {}
    for name in (".notdef", "space"):
        glyphs[name] = TTGlyphPen(None).glyph()
    for name in ("A", "boxhole"):
        pen = TTGlyphPen(None)
        draw_polygon(pen, OUTER_CW)
        draw_polygon(pen, HOLE_CCW)
        glyphs[name] = pen.glyph()
    pen = TTGlyphPen(None)
    pen.qCurveTo(*OCTAGON, None)
    pen.closePath()
    glyphs["O"] = pen.glyph()
    fb.setupGlyf(glyphs)
    # The left side bearing must equal xMin, or fontTools shifts the outline to match it.
    fb.setupHorizontalMetrics({n: (700, 100 if n in ("A", "boxhole", "O") else 0) for n in glyphs})
    fb.setupHorizontalHeader(ascent=800, descent=-200)
    fb.setupNameTable({"familyName": "Shapemorph Test", "styleName": "Regular"})
    fb.setupOS2()
    fb.setupPost()
    fb.save(str(path))
    return path


def build_otf(path):
    fb = FontBuilder(1000, isTTF=False)
    fb.setupGlyphOrder([".notdef", "O"])
    fb.setupCharacterMap({79: "O"})
    empty = T2CharStringPen(700, None)
    pen = T2CharStringPen(700, None)
    pieces = circle_cubics()
    pen.moveTo(tuple(pieces[0][0]))
    for _, p1, p2, p3 in pieces:
        pen.curveTo(tuple(p1), tuple(p2), tuple(p3))
    pen.closePath()
    fb.setupCFF("ShapemorphTestCFF", {"FullName": "Shapemorph Test CFF"},
                {".notdef": empty.getCharString(), "O": pen.getCharString()}, {})
    fb.setupHorizontalMetrics({".notdef": (700, 0), "O": (700, 50)})
    fb.setupHorizontalHeader(ascent=800, descent=-200)
    fb.setupNameTable({"familyName": "Shapemorph Test CFF", "styleName": "Regular"})
    fb.setupOS2()
    fb.setupPost()
    fb.save(str(path))
    return path


@pytest.fixture
def ttf(tmp_path):
    return build_ttf(tmp_path / "test.ttf")


def hausdorff(polygon, reference):
    ring, ref = shapely.LinearRing(polygon), shapely.LinearRing(reference)
    return max(float(shapely.distance(shapely.points(polygon), ref).max()),
               float(shapely.distance(shapely.points(reference), ring).max()))


def same_cycle(contour, expected):
    """``contour`` is ``expected`` up to the starting vertex."""
    expected = np.asarray(expected, dtype=float)
    if contour.shape != expected.shape:
        return False
    return any(np.array_equal(np.roll(contour, -k, axis=0), expected) for k in range(len(contour)))


def test_square_with_square_hole_is_exact(ttf):
    shape = read_font_glyph(ttf, "A")
    assert shape.closed == (True, True)
    assert shape.holes == (False, True) and shape.parents == (-1, 0)
    outer, hole = shape.contours
    # Reoriented: outer counter-clockwise, hole clockwise; same vertices, nothing added.
    assert same_cycle(outer, OUTER_CW[::-1])
    assert same_cycle(hole, HOLE_CCW[::-1])
    assert signed_area(outer) > 0 > signed_area(hole)


@pytest.mark.parametrize("spec,kwargs", [
    ("{font}:A", {}), ("{font}:U+0041", {}), ("{font}:u+41", {}), ("{font}:boxhole", {}),
    ("{font}", {"glyph": "A"}),
])
def test_glyph_specs_through_read_shape(ttf, spec, kwargs):
    shape = read_shape(spec.format(font=ttf), **kwargs)
    assert shape.holes == (False, True)
    assert same_cycle(shape.contours[0], OUTER_CW[::-1])


def test_implied_on_curve_points(ttf):
    shape = read_font_glyph(ttf, "O")
    assert shape.holes == (False,)
    poly = shape.contours[0]
    # The true outline: quadratics between the midpoints of consecutive off-curve points.
    t = np.linspace(0, 1, 2000)[:, None]
    pieces = []
    for k in range(8):
        p1 = np.array(OCTAGON[k])
        p0 = (np.array(OCTAGON[k - 1]) + p1) / 2
        p2 = (p1 + np.array(OCTAGON[(k + 1) % 8])) / 2
        pieces.append((1 - t) ** 2 * p0 + 2 * (1 - t) * t * p1 + t ** 2 * p2)
    ref = np.concatenate(pieces)
    diag = float(np.hypot(*np.ptp(ref, axis=0)))
    assert hausdorff(poly, ref) < DEFAULT_TOLERANCE_REL * diag
    assert signed_area(poly) > 0
    coarse = read_font_glyph(ttf, "O", tolerance=1e-2).contours[0]
    assert len(coarse) < len(poly)
    assert hausdorff(coarse, ref) < 1e-2 * diag


def test_cff_cubic_outline(tmp_path):
    otf = build_otf(tmp_path / "test.otf")
    shape = read_shape(f"{otf}:O")
    assert shape.holes == (False,)
    poly = shape.contours[0]
    t = np.linspace(0, 1, 4000)[:, None]
    ref = np.concatenate([(1 - t) ** 3 * p0 + 3 * (1 - t) ** 2 * t * p1 + 3 * (1 - t) * t ** 2 * p2
                          + t ** 3 * p3 for p0, p1, p2, p3 in circle_cubics()])
    assert hausdorff(poly, ref) < DEFAULT_TOLERANCE_REL * float(np.hypot(*np.ptp(ref, axis=0)))
    assert signed_area(poly) > 0


@pytest.mark.parametrize("glyph,fragment", [
    ("Z", "no glyph for 'Z' (U+005A"),
    ("U+00E9", "no glyph for"),
    ("nosuchglyph", "no glyph named 'nosuchglyph'"),
    (" ", "has no outline"),
])
def test_missing_glyph_names_font_and_glyph(ttf, glyph, fragment):
    with pytest.raises(InputFileError) as exc_info:
        read_shape(f"{ttf}:{glyph}")
    msg = str(exc_info.value)
    assert msg.startswith(str(ttf)) and fragment in msg and "\n" not in msg
    assert "Shapemorph Test" in msg or "outline" in msg


def test_no_glyph_given_and_bad_font_files(tmp_path, ttf):
    with pytest.raises(InputFileError, match="no glyph given"):
        read_shape(str(ttf))
    bad = tmp_path / "bad.ttf"
    bad.write_bytes(b"\x00\x01\x00\x00" + b"\xff" * 200)
    with pytest.raises(InputFileError) as exc_info:
        read_shape(f"{bad}:A")
    assert str(exc_info.value).startswith(str(bad))
    cut = tmp_path / "cut.ttf"
    cut.write_bytes(ttf.read_bytes()[:300])
    with pytest.raises(InputFileError) as exc_info:
        read_shape(f"{cut}:A")
    assert str(exc_info.value).startswith(str(cut))
    with pytest.raises(InputFileError, match="no such file"):
        read_shape(f"{tmp_path / 'missing.ttf'}:A")


# --- a real system font, when the machine has one -------------------------------

SYSTEM_FONTS = [Path("/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf"),
                Path("/usr/share/fonts/TTF/DejaVuSans.ttf"),
                Path("/usr/share/fonts/dejavu/DejaVuSans.ttf")]
SYSTEM_FONT = next((p for p in SYSTEM_FONTS if p.is_file()), None)


@pytest.mark.skipif(SYSTEM_FONT is None, reason="DejaVu Sans is not installed")
def test_system_font_letter_b():
    shape = read_shape(f"{SYSTEM_FONT}:B")
    assert len(shape.contours) == 3
    assert sorted(shape.holes) == [False, True, True]
    outer = shape.holes.index(False)
    assert [p for p, h in zip(shape.parents, shape.holes) if h] == [outer, outer]
    for c, h in zip(shape.contours, shape.holes):
        assert (signed_area(c) < 0) == h
        poly = shapely.Polygon(c)
        assert poly.is_valid
        if h:
            assert shapely.Polygon(shape.contours[outer]).contains(poly)


@pytest.mark.skipif(SYSTEM_FONT is None or shutil.which("fc-match") is None,
                    reason="needs fontconfig and DejaVu Sans")
def test_system_font_by_family_name():
    found = resolve_font_name("DejaVu Sans")
    assert found is not None and found[0].name.startswith("DejaVuSans")
    shape = read_shape("DejaVu Sans:B")
    assert shape.name == "DejaVu Sans:B"
    assert sorted(shape.holes) == [False, True, True]
    # fontconfig falls back to some font for any name; that must not count as a match.
    assert resolve_font_name("No Such Family Anywhere") is None
    with pytest.raises(InputFileError, match="no such file"):
        read_shape("No Such Family Anywhere:B")


# --- fonts by file name ----------------------------------------------------------

@pytest.mark.skipif(SYSTEM_FONT is None or shutil.which("fc-list") is None, reason="needs fontconfig and DejaVu Sans")
def test_an_installed_font_by_its_file_name(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # not in the current folder: found among the installed fonts
    shape = read_shape("DejaVuSans.ttf:B")
    assert shape.name == "DejaVuSans.ttf:B"
    assert [c.tolist() for c in shape.contours] == [c.tolist() for c in read_shape(f"{SYSTEM_FONT}:B").contours]
    assert read_shape("dejavusans.TTF", glyph="B").n_contours == 3  # any case, glyph given apart
    with pytest.raises(InputFileError, match="NoSuchFont.ttf: no such file"):
        read_shape("NoSuchFont.ttf:B")
    with pytest.raises(InputFileError, match="no such file"):
        read_shape("fonts/DejaVuSans.ttf:B")  # a path with a folder is taken as it is


def test_a_font_file_name_is_found_in_the_font_folders_without_fontconfig(tmp_path, monkeypatch, ttf):
    from shapemorph.io import font_reader

    home_fonts = tmp_path / "data" / "fonts" / "nested"
    home_fonts.mkdir(parents=True)
    shutil.copy(ttf, home_fonts / "MyTestFont.ttf")
    monkeypatch.setenv("XDG_DATA_HOME", str(tmp_path / "data"))
    monkeypatch.setenv("XDG_DATA_DIRS", str(tmp_path / "none"))
    monkeypatch.setattr(font_reader.shutil, "which", lambda name: None)  # no fontconfig
    monkeypatch.chdir(tmp_path)
    assert font_reader.find_font_file("mytestfont.ttf") == home_fonts / "MyTestFont.ttf"
    assert same_cycle(read_shape("MyTestFont.ttf:A").contours[0], [(100, 0), (600, 0), (600, 700), (100, 700)])
    assert font_reader.find_font_file("Other.ttf") is None


def build_polygon_font(path, polygons: dict[int, list], family="Shapemorph Polygons"):
    """A TrueType font whose glyph for each code point is one polygon."""
    names = [".notdef"] + [f"g{cp:X}" for cp in polygons]
    fb = FontBuilder(1000, isTTF=True)
    fb.setupGlyphOrder(names)
    fb.setupCharacterMap({cp: f"g{cp:X}" for cp in polygons})
    glyphs = {".notdef": TTGlyphPen(None).glyph()}
    for cp, pts in polygons.items():
        pen = TTGlyphPen(None)
        draw_polygon(pen, pts)
        glyphs[f"g{cp:X}"] = pen.glyph()
    fb.setupGlyf(glyphs)
    # The left side bearing must equal xMin, or fontTools shifts the outline to match it.
    fb.setupHorizontalMetrics({".notdef": (700, 0), **{f"g{cp:X}": (700, min(x for x, _ in pts))
                                                       for cp, pts in polygons.items()}})
    fb.setupHorizontalHeader(ascent=800, descent=-200)
    fb.setupNameTable({"familyName": family, "styleName": "Regular"})
    fb.setupOS2()
    fb.setupPost()
    fb.save(str(path))
    return path


def test_a_font_of_many_glyphs_reads_one_quickly(tmp_path):
    import time

    polygons = {0x4E00 + k: [(100, 0), (100, 700 + k % 50), (600, 700), (600, 0)] for k in range(6000)}
    path = build_polygon_font(tmp_path / "many.ttf", polygons)
    started = time.perf_counter()
    shape = read_shape(f"{path}:U+{0x4E00 + 4321:04X}")
    assert time.perf_counter() - started < 5.0
    assert same_cycle(shape.contours[0], [(100, 0), (600, 0), (600, 700), (100, 721)])


def test_a_glyph_whose_contour_crosses_itself_is_refused_or_repaired(tmp_path):
    path = build_polygon_font(tmp_path / "bow.ttf", {88: [(0, 0), (600, 600), (600, 0), (0, 600)]})  # a bow tie
    with pytest.raises(InputFileError, match=r"bow.ttf:X: the outline crosses itself at \(300, 300\)"):
        read_shape(f"{path}:X")
    with pytest.warns(UserWarning, match="repaired into 2 loop"):
        shape = read_shape(f"{path}:X", repair=True)
    assert shape.holes == (False, False)
    assert sorted(abs(signed_area(c)) for c in shape.contours) == [90000.0, 90000.0]
