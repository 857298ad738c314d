"""Tests for shapemorph.io.raster_reader on silhouettes rendered by the tests."""

import warnings

import numpy as np
import pytest

from shapemorph.errors import ShapemorphWarning, InputFileError
from shapemorph.geometry.contour import signed_area
from shapemorph.io.raster_reader import read_image

Image = pytest.importorskip("PIL.Image")
ImageDraw = pytest.importorskip("PIL.ImageDraw")
pytest.importorskip("skimage")

W, H = 480, 360
SS = 4  # supersampling factor for anti-aliased rendering


def render(discs, *, background=255, mode="L", size=(W, H), antialias=True):
    """Draw discs ``(cx, cy, r, value)`` given in continuous pixel coordinates (y down)."""
    scale = SS if antialias else 1
    img = Image.new(mode, (size[0] * scale, size[1] * scale), background)
    draw = ImageDraw.Draw(img)
    for cx, cy, r, value in discs:
        # Pillow's box is inclusive of its last pixel: [x0, x1 - 1] covers [x0, x1).
        x0, y0, x1, y1 = ((cx - r) * scale, (cy - r) * scale, (cx + r) * scale, (cy + r) * scale)
        draw.ellipse([round(x0), round(y0), round(x1) - 1, round(y1) - 1], fill=value)
    if antialias:
        img = img.resize(size, Image.Resampling.BOX)
    return img


def save(tmp_path, img, name="shape.png"):
    path = tmp_path / name
    img.save(path)
    return path


def radial_error(contour, cx, cy_down, r):
    """Largest distance from the circle of centre (cx, H - cy_down) and radius r."""
    d = np.hypot(contour[:, 0] - cx, contour[:, 1] - (H - cy_down))
    return float(np.abs(d - r).max())


@pytest.mark.parametrize("antialias", [True, False])
def test_dark_disc_on_light_background(tmp_path, antialias):
    cx, cy, r = 250.0, 120.0, 90.0
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        shape = read_image(save(tmp_path, render([(cx, cy, r, 0)], antialias=antialias)))
    assert len(shape.contours) == 1 and shape.holes == (False,) and shape.closed == (True,)
    c = shape.contours[0]
    assert radial_error(c, cx, cy, r) < (0.5 if antialias else 1.2)
    assert signed_area(c) > 0
    # y up: the disc is drawn in the upper part of the picture.
    assert c[:, 1].mean() > H / 2
    np.testing.assert_allclose(c.mean(axis=0), [cx, H - cy], atol=0.3)
    assert [str(w.message) for w in caught] == []


def test_light_disc_on_dark_background_and_invert(tmp_path):
    cx, cy, r = 200.0, 200.0, 100.0
    path = save(tmp_path, render([(cx, cy, r, 255)], background=0))
    shape = read_image(path)  # the class off the border is the shape
    assert shape.holes == (False,)
    assert radial_error(shape.contours[0], cx, cy, r) < 0.5
    inverted = read_image(path, invert=True)  # the dark surround, with the disc as a hole
    assert inverted.holes == (False, True) and inverted.parents == (-1, 0)
    outer, hole = inverted.contours
    assert signed_area(outer) > 0 > signed_area(hole)
    assert radial_error(hole, cx, cy, r) < 0.5
    np.testing.assert_allclose([outer[:, 0].min(), outer[:, 0].max()], [0.5, W - 0.5], atol=0.6)


def test_same_shape_through_invert_of_the_negative(tmp_path):
    cx, cy, r = 240.0, 180.0, 120.0
    positive = read_image(save(tmp_path, render([(cx, cy, r, 0)]), "p.png"))
    negative = read_image(save(tmp_path, render([(cx, cy, r, 255)], background=0), "n.png"))
    np.testing.assert_allclose(positive.contours[0].mean(axis=0),
                               negative.contours[0].mean(axis=0), atol=0.05)


def test_ring_gives_an_outer_contour_and_a_hole(tmp_path):
    shape = read_image(save(tmp_path, render([(240, 180, 150, 0), (240, 180, 60, 255)])))
    assert shape.holes == (False, True) and shape.parents == (-1, 0)
    outer, hole = shape.contours
    assert signed_area(outer) > 0 > signed_area(hole)
    assert radial_error(outer, 240, 180, 150) < 0.5
    assert radial_error(hole, 240, 180, 60) < 0.5


def test_transparent_background_uses_alpha(tmp_path):
    # A white disc on a transparent canvas: colour alone would find nothing.
    shape = read_image(save(tmp_path, render([(200, 150, 80, (255, 255, 255, 255))],
                                             background=(255, 255, 255, 0), mode="RGBA")))
    assert shape.holes == (False,)
    assert radial_error(shape.contours[0], 200, 150, 80) < 0.5


def test_shape_touching_the_border_is_closed(tmp_path):
    shape = read_image(save(tmp_path, render([(0, 0, 150, 0)])))
    assert shape.closed == (True,)
    c = shape.contours[0]
    assert signed_area(c) > 0
    assert c[:, 0].min() < 1 and c[:, 1].max() > H - 1


def test_specks_are_dropped_unless_min_area_allows(tmp_path):
    path = save(tmp_path, render([(240, 180, 100, 0), (20, 20, 3, 0), (460, 340, 2, 0)]))
    with pytest.warns(ShapemorphWarning, match="speck"):
        shape = read_image(path)
    assert len(shape.contours) == 1
    assert len(read_image(path, min_area=0).contours) == 3
    with pytest.raises(InputFileError, match="min_area"):
        read_image(path, min_area=1e6)


def test_explicit_threshold(tmp_path):
    # A grey disc (0.4) and a black one: at 0.2 only the black one is darker.
    path = save(tmp_path, render([(120, 180, 80, 102), (360, 180, 80, 0)]))
    assert len(read_image(path).contours) == 2
    only_black = read_image(path, threshold=0.2)
    assert len(only_black.contours) == 1
    assert only_black.contours[0][:, 0].mean() > W / 2
    with pytest.raises(ValueError, match="threshold"):
        read_image(path, threshold=128)


@pytest.mark.parametrize("colour", [255, 0])
def test_uniform_images_are_refused(tmp_path, colour):
    path = save(tmp_path, Image.new("RGB", (64, 48), (colour,) * 3))
    with pytest.raises(InputFileError) as exc_info:
        read_image(path)
    msg = str(exc_info.value)
    assert msg.startswith(str(path)) and "all background or all foreground" in msg


def test_threshold_outside_the_grey_levels_is_refused(tmp_path):
    path = save(tmp_path, render([(240, 180, 100, 100)], background=200))
    with pytest.raises(InputFileError, match="one side of the threshold"):
        read_image(path, threshold=0.9)


@pytest.mark.parametrize("content", [b"not an image", b"\x89PNG\r\n\x1a\n" + b"\x00" * 40])
def test_garbage_is_refused(tmp_path, content):
    path = tmp_path / "bad.png"
    path.write_bytes(content)
    with pytest.raises(InputFileError) as exc_info:
        read_image(path)
    assert str(exc_info.value).startswith(str(path))


def test_truncated_png_is_refused(tmp_path):
    full = save(tmp_path, render([(240, 180, 100, 0)]), "full.png").read_bytes()
    path = tmp_path / "cut.png"
    path.write_bytes(full[: len(full) // 2])
    with pytest.raises(InputFileError) as exc_info:
        read_image(path)
    assert str(exc_info.value).startswith(str(path))


# --------------------------------------------------------------------------- memory
def _whole_image_trace(path, level=None):
    """Reference: the float64 image traced whole, as the reader did before cropping."""
    from skimage import filters, measure

    with Image.open(path) as img:
        grey = np.asarray(img.convert("L"), dtype=np.float64) / 255.0
    level = float(filters.threshold_otsu(grey)) if level is None else level
    field, field_level = 1.0 - grey, 1.0 - level  # a dark shape on a light background
    padded = np.pad(field, 1, mode="constant", constant_values=min(field.min(), field_level) - 1.0)
    out = []
    for rc in measure.find_contours(padded, field_level, fully_connected="high"):
        rc = rc[:-1] if np.all(rc[0] == rc[-1]) else rc
        out.append(np.column_stack([rc[:, 1] - 0.5, grey.shape[0] - (rc[:, 0] - 0.5)]))
    return level, out


@pytest.mark.parametrize("discs", [
    [(300, 200, 40, 0), (300, 200, 15, 255)],  # a ring far from the border: the crop is small
    [(10, 10, 30, 0), (470, 350, 25, 0)],  # touching two borders: the crop is the whole image
])
def test_cropped_trace_equals_the_whole_image_trace(tmp_path, discs):
    from skimage import filters

    p = save(tmp_path, render(discs))
    level, want = _whole_image_trace(p)
    with Image.open(p) as img:
        plane = np.asarray(img, dtype=np.uint8)
    from shapemorph.io.raster_reader import _LEVELS_8, _otsu

    assert _otsu(plane, _LEVELS_8, filters) == level  # from the histogram, bit for bit
    got = read_image(p, min_area=0).contours
    assert len(got) == len(want)
    for g, w in zip(sorted(got, key=len), sorted(want, key=len)):
        assert g.shape == w.shape
        # The same vertices, whatever the orientation the reader gave them.
        k = int(np.argmin(np.abs(w - g[0]).sum(axis=1)))
        w = np.roll(w, -k, axis=0)
        if not np.allclose(w, g, rtol=0, atol=1e-9):
            w = np.roll(w[::-1], 1, axis=0)
        np.testing.assert_allclose(g, w, rtol=0, atol=1e-9)


def test_sixteen_bit_otsu_from_the_histogram_is_the_float_one():
    from skimage import filters

    from shapemorph.io.raster_reader import _LEVELS_16, _otsu

    plane = np.random.default_rng(0).integers(1000, 60000, (64, 80)).astype(np.uint16)
    assert _otsu(plane, _LEVELS_16, filters) == float(filters.threshold_otsu(plane / 65535.0))


def test_a_small_shape_on_a_large_image_needs_little_memory(tmp_path):
    import tracemalloc

    big = np.full((4000, 4000), 255, np.uint8)  # 16 Mpx: 128 MB as float64
    yy, xx = np.ogrid[:4000, :4000]
    big[np.hypot(yy - 1500, xx - 2500) < 200] = 0
    p = tmp_path / "big.png"
    Image.fromarray(big).save(p)
    del big
    tracemalloc.start()
    try:
        shape = read_image(p)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert len(shape.contours) == 1
    # Pillow's copy-out doubles the 8-bit plane for a moment; one float64 copy alone would be 8 bytes a pixel.
    assert peak < 4 * 16_000_000, f"{peak / 2**20:.0f} MiB"


# --------------------------------------------------------------------------- alpha or brightness
def test_an_opaque_drawing_with_a_few_transparent_pixels_is_traced_by_brightness(tmp_path):
    # Like scikit-image's horse.png: an opaque white background, a dark shape, and a few
    # semi-transparent corner pixels.  Alpha would trace the whole canvas.
    img = render([(240, 180, 100, (0, 0, 0, 255))], background=(255, 255, 255, 255), mode="RGBA")
    for xy in [(0, 0), (1, 0), (0, 1), (W - 1, H - 1)]:
        img.putpixel(xy, (255, 255, 255, 200))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        shape = read_image(save(tmp_path, img))
    assert shape.holes == (False,) and radial_error(shape.contours[0], 240, 180, 100) < 0.5
    (message,) = [str(w.message) for w in caught]
    assert "traced by brightness, not by its alpha channel" in message and "mostly opaque" in message
    assert message.endswith("; the shape is the dark pixels, as the light ones cover 100 % of the border "
                            "(--invert takes the light ones)")


def test_a_transparent_background_is_traced_by_alpha_and_says_so(tmp_path):
    img = render([(200, 150, 80, (255, 255, 255, 255))], background=(255, 255, 255, 0), mode="RGBA")
    with pytest.warns(ShapemorphWarning, match="traced by its alpha channel"):
        shape = read_image(save(tmp_path, img))
    assert radial_error(shape.contours[0], 200, 150, 80) < 0.5


def test_a_result_covering_the_whole_image_is_refused_with_a_hint(tmp_path):
    img = Image.new("L", (400, 300), 255)
    ImageDraw.Draw(img).rectangle([0, 0, 399, 299], outline=0, width=1)  # a dark frame: the border is dark
    path = save(tmp_path, img)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # and no warning before the error
        with pytest.raises(InputFileError, match=r"covers 9\d % of the image: nothing told it from a background; "
                                                 "try --invert"):
            read_image(path)
    frame = read_image(path, invert=True)  # the frame itself: an outer contour and a hole
    assert frame.holes == (False, True)


# --------------------------------------------------------------------------- which class is the shape, said
def _rectangle(tmp_path, shape_level, background_level, name="rect.png"):
    img = Image.new("L", (200, 150), background_level)
    ImageDraw.Draw(img).rectangle([50, 40, 150, 110], fill=shape_level)
    return save(tmp_path, img, name)


def _read_with_notes(path, **options):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        shape = read_image(path, **options)
    assert all(issubclass(w.category, ShapemorphWarning) for w in caught)
    return shape, [str(w.message) for w in caught]


def _spans(contour):
    return [float(contour[:, 0].min()), float(contour[:, 0].max()), float(contour[:, 1].min()),
            float(contour[:, 1].max())]


def test_a_light_rectangle_on_black_is_traced_and_the_choice_said_in_one_line(tmp_path):
    path = _rectangle(tmp_path, 255, 0)
    shape, notes = _read_with_notes(path)
    assert shape.holes == (False,)
    # Pixel centres: columns 50..150 at x 50.5..150.5, rows 40..110 at y 109.5..39.5; the edge lies within
    # half a pixel of the midway line, x 50..151, y 39..110.
    np.testing.assert_allclose(_spans(shape.contours[0]), [50, 151, 39, 110], atol=0.51)
    assert notes == [f"{path}: traced by brightness; the shape is the light pixels, as the dark ones cover 100 % "
                     "of the border (--invert takes the dark ones)"]


def test_invert_takes_the_class_the_automatic_choice_leaves_and_says_so(tmp_path):
    # The documented meaning: the other class, whichever the automatic rule took.
    for shape_level, background_level, taken, left in [(255, 0, "dark", "light"), (0, 255, "light", "dark")]:
        path = _rectangle(tmp_path, shape_level, background_level, f"r{shape_level}.png")
        frame, notes = _read_with_notes(path, invert=True)
        assert frame.holes == (False, True)  # the background, with the rectangle as its hole
        outer, hole = frame.contours
        np.testing.assert_allclose(_spans(outer), [0.5, 199.5, 0.5, 149.5], atol=0.51)
        np.testing.assert_allclose(_spans(hole), [50, 151, 39, 110], atol=0.51)
        assert notes == [f"{path}: traced by brightness; the shape is the {taken} pixels, as --invert asks "
                         f"(without it, the {left} ones: the {taken} ones cover 100 % of the border)"]


def test_a_dark_shape_on_an_opaque_image_is_traced_without_a_note(tmp_path):
    shape, notes = _read_with_notes(_rectangle(tmp_path, 0, 255))
    np.testing.assert_allclose(_spans(shape.contours[0]), [50, 151, 39, 110], atol=0.51)
    assert notes == []


def test_an_alpha_traced_image_names_the_class_in_the_same_line(tmp_path):
    img = render([(200, 150, 80, (255, 255, 255, 255))], background=(255, 255, 255, 0), mode="RGBA")
    path = save(tmp_path, img)
    shape, notes = _read_with_notes(path)
    assert radial_error(shape.contours[0], 200, 150, 80) < 0.5
    assert notes == [f"{path}: traced by its alpha channel; the shape is the opaque pixels, as the transparent "
                     "ones cover 100 % of the border (--invert takes the transparent ones)"]
    surround, notes = _read_with_notes(path, invert=True)
    assert surround.holes == (False, True) and radial_error(surround.contours[1], 200, 150, 80) < 0.5
    assert notes == [f"{path}: traced by its alpha channel; the shape is the transparent pixels, as --invert asks "
                     "(without it, the opaque ones: the transparent ones cover 100 % of the border)"]


# --------------------------------------------------------------------------- pixel limits
def _png_header_only(width, height):
    import struct
    import zlib

    def chunk(tag, data):
        return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF)

    ihdr = struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(b"\x00" * 64)) + chunk(b"IEND", b"")


def test_a_declared_huge_canvas_is_refused_before_decoding(tmp_path):
    import time

    from shapemorph.errors import InputLimitError

    path = tmp_path / "bomb.png"
    path.write_bytes(_png_header_only(200_000, 200_000))
    started = time.perf_counter()
    with pytest.raises(InputLimitError, match="is 200000x200000 pixels .the max_pixels limit is 89478485") as info:
        read_image(path)
    assert time.perf_counter() - started < 1.0 and info.value.option == "max_pixels"


def test_the_pixel_limit_can_be_lowered_and_raised_above_pillows_own(tmp_path, monkeypatch):
    from shapemorph.errors import InputLimitError

    path = save(tmp_path, render([(240, 180, 100, 0)]))
    with pytest.raises(InputLimitError, match="max_pixels limit is 100000"):
        read_image(path, max_pixels=100_000)
    monkeypatch.setattr(Image, "MAX_IMAGE_PIXELS", 10_000)  # Pillow's own bomb check, far lower
    shape = read_image(path, max_pixels=W * H)
    assert radial_error(shape.contours[0], 240, 180, 100) < 0.5
    assert Image.MAX_IMAGE_PIXELS == 10_000  # restored
