"""Fuzz targets for the readers: one per input format.

Each target writes the fuzzer's bytes to a file of its format and reads it the
way the command line does (:func:`read_shape`, the main contour, validation,
the self-crossing check).  The only acceptable failures are the package's own
one-line errors (:class:`InputFileError`, :class:`InvalidShapeError`); any
other exception, a hang or a crash is a finding.

By hand, with atheris (``pip install atheris``)::

    python tests/robustness/fuzz_readers.py svg -max_total_time=600 -timeout=20 -rss_limit_mb=4096

(``json``, ``csv``, ``npy``, ``svg``, ``svgz``, ``png``, ``gif``, ``ttf``); CI runs
a short hypothesis-driven smoke test of the same targets
(``test_fuzz_readers.py``).
"""

from __future__ import annotations

import gzip
import io
import json
import sys
import tempfile
from pathlib import Path

import numpy as np

EXTENSIONS = {"json": ".json", "csv": ".csv", "npy": ".npy", "svg": ".svg", "svgz": ".svgz",
              "png": ".png", "gif": ".gif", "ttf": ".ttf"}

_SVG = (
    '<?xml version="1.0"?>\n<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink" '
    'width="120" height="100" viewBox="0 0 240 200">'
    '<defs><path id="p" d="M10 10 h40 v40 z"/></defs>'
    '<g transform="translate(5 5) rotate(10)"><use xlink:href="#p" x="100"/>'
    '<path id="a" fill="#123456" fill-rule="evenodd" d="M20,20 C60,0 100,40 120,20 S160,80 120,120 '
    'Q80,160 40,120 T20,20 Z M50,50 A20 10 30 1 0 90 60 L70 80 z"/>'
    '<rect x="150" y="10" width="60" height="40" rx="8"/><circle cx="180" cy="150" r="20"/>'
    '<polygon points="10,150 60,140 40,190"/><ellipse cx="100" cy="170" rx="30" ry="10"/></g></svg>'
)


def _star() -> np.ndarray:
    t = np.linspace(0, 2 * np.pi, 10, endpoint=False)
    r = np.where(np.arange(10) % 2, 0.4, 1.0)
    return np.column_stack([r * np.cos(t), r * np.sin(t)])


def _image(fmt: str) -> bytes:
    from PIL import Image

    a = np.full((24, 32), 255, np.uint8)
    a[4:20, 6:14] = 0
    a[8:12, 20:28] = 60
    buf = io.BytesIO()
    Image.fromarray(a).save(buf, format=fmt)
    return buf.getvalue()


def _font() -> bytes:
    from fontTools.fontBuilder import FontBuilder
    from fontTools.pens.ttGlyphPen import TTGlyphPen

    fb = FontBuilder(1000, isTTF=True)
    fb.setupGlyphOrder([".notdef", "A"])
    fb.setupCharacterMap({65: "A"})
    pen = TTGlyphPen(None)
    pen.moveTo((100, 0))
    pen.qCurveTo((100, 700), (600, 700))
    pen.lineTo((600, 0))
    pen.closePath()
    pen.moveTo((250, 200))
    pen.lineTo((450, 200))
    pen.lineTo((450, 500))
    pen.lineTo((250, 500))
    pen.closePath()
    fb.setupGlyf({".notdef": TTGlyphPen(None).glyph(), "A": pen.glyph()})
    fb.setupHorizontalMetrics({".notdef": (700, 0), "A": (700, 100)})
    fb.setupHorizontalHeader(ascent=800, descent=-200)
    fb.setupNameTable({"familyName": "Fuzz", "styleName": "Regular"})
    fb.setupOS2()
    fb.setupPost()
    buf = io.BytesIO()
    fb.save(buf)
    return buf.getvalue()


def seeds(kind: str) -> list[bytes]:
    """Small valid inputs of each format, for the fuzzers to start from."""
    star = _star()
    if kind == "json":
        square = [[-2, -2], [2, -2], [2, 2], [-2, 2]]
        return [json.dumps(star.tolist()).encode(),
                json.dumps({"contours": [square, star.tolist()], "holes": [False, True], "closed": True}).encode(),
                json.dumps({"contours": [star.tolist()], "closed": [False]}).encode()]
    if kind == "csv":
        return ["x,y\n" + "\n".join(f"{x:.6g},{y:.6g}" for x, y in star) + "\n",
                "# comment\n" + "\n".join(f"{x:.3e}\t{y:.3e}" for x, y in star)]
    if kind == "npy":
        out = []
        for arr in (star, (star * 100).astype(np.int32), np.stack([star, star * 0.5])):
            buf = io.BytesIO()
            np.save(buf, arr)
            out.append(buf.getvalue())
        return out
    if kind == "svg":
        return [_SVG.encode()]
    if kind == "svgz":
        return [gzip.compress(_SVG.encode())]
    if kind == "png":
        return [_image("PNG")]
    if kind == "gif":
        return [_image("GIF")]
    if kind == "ttf":
        return [_font()]
    raise ValueError(f"kind must be one of {', '.join(EXTENSIONS)}; got {kind!r}")


def read_like_the_cli(kind: str, data: bytes, folder: Path) -> None:
    """Read ``data`` as a ``kind`` file; raise only for a finding."""
    import warnings

    from shapemorph import read
    from shapemorph.errors import InputFileError, InvalidShapeError
    from shapemorph.geometry import crosses_itself

    path = folder / f"input{EXTENSIONS[kind]}"
    path.write_bytes(data if isinstance(data, bytes) else data.encode())
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            shape = read(f"{path}:A" if kind == "ttf" else path)
        contour = shape.contour(shape.main_contour())
        if contour.n_vertices <= 20_000:
            crosses_itself(contour.points, contour.closed)
    except (InputFileError, InvalidShapeError) as exc:
        message = str(exc)
        if "\n" in message or not message.startswith(str(path)):
            raise AssertionError(f"not a one-line message naming the file: {message!r}") from exc


def _main(argv: list[str]) -> None:  # pragma: no cover - run by hand
    import atheris

    kind = argv[1]
    # The readers import their parsers lazily: import them here, so they are instrumented.
    with atheris.instrument_imports(include=["shapemorph", "fontTools", "PIL"]):
        import shapemorph.io.readers  # noqa: F401
        from shapemorph.geometry import intersect  # noqa: F401
        from shapemorph.io import font_reader, points_reader, raster_reader, svg_reader  # noqa: F401
        from shapemorph.io import svg_document, svg_path, svg_scene, svg_style  # noqa: F401
        from fontTools import ttLib  # noqa: F401
        from PIL import GifImagePlugin, Image, PngImagePlugin  # noqa: F401
    folder = Path(tempfile.mkdtemp(prefix=f"fuzz-{kind}-"))
    corpus = folder / "corpus"
    corpus.mkdir()
    for i, seed in enumerate(seeds(kind)):
        (corpus / f"seed{i}").write_bytes(seed if isinstance(seed, bytes) else seed.encode())

    def one_input(data: bytes) -> None:
        read_like_the_cli(kind, data, folder)

    atheris.Setup([argv[0], *argv[2:], str(corpus)], one_input)
    atheris.Fuzz()


if __name__ == "__main__":  # pragma: no cover
    _main(sys.argv)
