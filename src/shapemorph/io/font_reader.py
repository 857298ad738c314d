"""Font glyph outlines (TrueType, OpenType/CFF, collections, WOFF).

Fonts are read with fontTools (extra ``fonts``).  A glyph is named by a
single character (``A``), a code point (``U+0042``) or a glyph name
(``uni0042``, ``a.alt``); a ``:`` itself is ``U+003A``.

Outlines are in font units, which are already y up.  TrueType quadratics
(with their implied on-curve points) are raised exactly to cubics and CFF
cubics are kept; both are flattened like SVG curves, to a tolerance relative
to the glyph's bounding-box diagonal
(:data:`~shapemorph.geometry.curves.DEFAULT_TOLERANCE_REL` by default).  All
contours are closed (fonts fill them); holes come from the nonzero rule, which
handles TrueType's clockwise and CFF's counter-clockwise outer contours alike.

An installed font can be named by its file name (``DejaVuSans.ttf``), found
with fontconfig's ``fc-list`` or, without fontconfig, in the platform's font
folders; or by family (``DejaVu Sans``, ``DejaVu Sans:bold``) when
fontconfig's ``fc-match`` is installed; the name must really match the font
found (fontconfig otherwise falls back to any font).

Fonts are opened lazily: only the tables one glyph needs are read, so a font
of tens of thousands of glyphs costs little more than a small one.
"""

from __future__ import annotations

import contextlib
import io
import logging
import os
import re
import shutil
import subprocess
import sys
import unicodedata
from pathlib import Path
from collections.abc import Iterator
from typing import Any

import numpy as np

from shapemorph.errors import InputFileError, MissingDependencyError
from shapemorph.geometry.curves import check_tolerance, flatten_subpaths, line_cubics
from shapemorph.shape import Shape
from shapemorph.io.base import MAX_INPUT_BYTES, assemble_shape, check_input_file

__all__ = ["find_font_file", "font_folders", "fontconfig_available", "read_font_glyph", "resolve_font_name"]

_CODEPOINT = re.compile(r"[Uu]\+([0-9A-Fa-f]{1,6})")
_FC_TIMEOUT_S = 10.0
# Entries looked at in the font folders, at most, when fontconfig is missing.
_MAX_FOLDER_ENTRIES = 200_000


def font_folders() -> list[Path]:
    """The folders where the platform keeps installed fonts (those that exist)."""
    home = Path.home()
    data_home = Path(os.environ.get("XDG_DATA_HOME") or home / ".local" / "share")
    data_dirs = [Path(d) for d in (os.environ.get("XDG_DATA_DIRS") or "/usr/local/share:/usr/share").split(":") if d]
    folders = [data_home / "fonts", home / ".fonts", *(d / "fonts" for d in data_dirs)]
    if sys.platform == "darwin":
        folders += [home / "Library" / "Fonts", Path("/Library/Fonts"), Path("/System/Library/Fonts")]
    if sys.platform == "win32":
        folders += [Path(os.environ.get("WINDIR", "C:\\Windows")) / "Fonts"]
        if os.environ.get("LOCALAPPDATA"):
            folders.append(Path(os.environ["LOCALAPPDATA"]) / "Microsoft" / "Windows" / "Fonts")
    out = []
    for f in folders:
        if f.is_dir() and f not in out:
            out.append(f)
    return out


def find_font_file(name: str) -> Path | None:
    """The installed font file called ``name`` (``DejaVuSans.ttf``, any case), or None.

    fontconfig's list of fonts is asked first (``fc-list``); without
    fontconfig, or if it does not know the file, the platform's font folders
    (:func:`font_folders`) are searched, at most :data:`_MAX_FOLDER_ENTRIES`
    entries.  Names with a folder part are not looked up.
    """
    if not name or "/" in name or "\\" in name or "\x00" in name or "\n" in name:
        return None
    wanted = name.casefold()
    lister = shutil.which("fc-list")
    if lister is not None:
        try:
            out = subprocess.run([lister, "-f", "%{file}\\n"], capture_output=True, text=True,
                                 timeout=_FC_TIMEOUT_S, check=False)
            files = sorted({Path(line) for line in out.stdout.splitlines() if line} if out.returncode == 0 else ())
        except (OSError, subprocess.SubprocessError):
            files = []
        for f in files:
            if f.name.casefold() == wanted and f.is_file():
                return f
    seen = 0
    for folder in font_folders():
        for root, dirs, files in os.walk(folder):
            dirs.sort()
            seen += len(dirs) + len(files)
            for f in sorted(files):
                if f.casefold() == wanted:
                    return Path(root) / f
            if seen > _MAX_FOLDER_ENTRIES:
                return None
    return None


def _norm(name: str) -> str:
    return re.sub(r"[\s_\-]+", "", name).casefold()


def fontconfig_available() -> bool:
    """Whether fontconfig's ``fc-match``, which finds installed fonts by name, is installed."""
    return shutil.which("fc-match") is not None


def resolve_font_name(name: str) -> tuple[Path, int] | None:
    """The font file and face index fontconfig finds for a family name, or None.

    Parameters
    ----------
    name : str
        A family name, optionally with fontconfig properties
        (``"DejaVu Sans:bold"``), or a full font name (``"DejaVu Sans Bold"``).

    Returns
    -------
    (Path, int) or None
        None if ``fc-match`` is not installed, fails, or only finds a
        fallback font whose names do not match ``name``.
    """
    exe = shutil.which("fc-match")
    if exe is None or not name.strip() or "\x00" in name or "\n" in name:
        return None
    family = _norm(re.split(r"(?<!\\):", name, maxsplit=1)[0].replace("\\", ""))
    if not family:
        return None
    fmt = "%{file}\\n%{index}\\n%{family}\\n%{fullname}\\n%{postscriptname}\\n"
    found = _fc_query([exe, "-f", fmt, "--", name])
    if found is not None:
        file, index, *names = found
        candidates = {_norm(n) for field in names for n in field.split(",")}
        if family in candidates:
            return file, index
    # A full name ("DejaVu Sans Bold") is not a fontconfig pattern; look it up as one.
    lister = shutil.which("fc-list")
    if lister is not None and re.fullmatch(r"[\w .]+", name):
        found = _fc_query([lister, "-f", "%{file}\\n%{index}\\n", f":fullname={name}"])
        if found is not None:
            return found[0], found[1]
    return None


def _fc_query(argv: list[str]) -> tuple[Path, int, str, str, str] | None:
    try:
        out = subprocess.run(
            argv, capture_output=True, text=True, timeout=_FC_TIMEOUT_S, check=False
        )
    except (OSError, subprocess.SubprocessError):
        return None
    lines = out.stdout.split("\n")
    if out.returncode != 0 or len(lines) < 2 or not lines[0]:
        return None
    file = Path(lines[0])
    try:
        index = int(lines[1] or 0)
    except ValueError:
        index = 0
    if not file.is_file():
        return None
    names = (lines[2:5] + ["", "", ""])[:3]
    return file, index, names[0], names[1], names[2]


class _ListHandler(logging.Handler):
    def __init__(self) -> None:
        super().__init__(logging.WARNING)
        self.messages: list[str] = []

    def emit(self, record: logging.LogRecord) -> None:
        self.messages.append(record.getMessage())


@contextlib.contextmanager
def _font_log() -> Iterator[list[str]]:
    """Collect what fontTools logs while reading, instead of letting it reach stderr."""
    logger = logging.getLogger("fontTools")
    handler = _ListHandler()
    propagate = logger.propagate
    logger.addHandler(handler)
    logger.propagate = False
    try:
        yield handler.messages
    finally:
        logger.removeHandler(handler)
        logger.propagate = propagate


def _import_fonttools() -> Any:
    try:
        from fontTools import ttLib
        from fontTools.pens.basePen import BasePen
    except ImportError:
        raise MissingDependencyError("fonttools", "fonts", "Reading font glyphs") from None
    return ttLib, BasePen


def _describe(glyph: str) -> str:
    if len(glyph) == 1:
        cp = ord(glyph)
        label = unicodedata.name(glyph, "")
        return f"{glyph!r} (U+{cp:04X}{' ' + label if label else ''})"
    return repr(glyph)


def _glyph_name(font: Any, glyph: str, font_label: str) -> str:
    cmap = font.getBestCmap() or {}
    m = _CODEPOINT.fullmatch(glyph)
    if len(glyph) == 1 or m:
        cp = ord(glyph) if len(glyph) == 1 else int(m.group(1), 16)
        if cp > 0x10FFFF:
            raise InputFileError(f"{font_label} has no glyph {glyph} (not a Unicode code point)")
        if cp in cmap:
            return cmap[cp]
        if len(glyph) == 1 or glyph not in font.getGlyphOrder():
            raise InputFileError(f"{font_label} has no glyph for {_describe(chr(cp))}")
    if glyph in font.getGlyphOrder():
        return glyph
    raise InputFileError(f"{font_label} has no glyph named {glyph!r}")


def read_font_glyph(
    font_path: str | Path,
    glyph: str | None,
    *,
    face_index: int = 0,
    tolerance: float | None = None,
    source: str | None = None,
    data: bytes | None = None,
    max_bytes: int = MAX_INPUT_BYTES,
    repair: bool = False,
) -> Shape:
    """Read the outline of one glyph.

    Parameters
    ----------
    font_path : str or Path
        A ``.ttf``, ``.otf``, ``.ttc``, ``.otc``, ``.woff`` or ``.woff2`` file.
    glyph : str
        A character, ``U+XXXX`` or a glyph name.
    face_index : int, optional
        The face in a collection (``.ttc``).
    tolerance : float, optional
        Flattening tolerance as a fraction of the glyph's bounding-box
        diagonal.
    source : str, optional
        How the user named the glyph, for :attr:`Shape.name`.
    data : bytes, optional
        The font's bytes, when they do not come from ``font_path`` (which then only names it).
    max_bytes : int, optional
        Largest font file read.
    repair : bool, optional
        Split contours that cross themselves into loops that do not (nonzero
        rule) instead of refusing the glyph.

    Returns
    -------
    Shape
        In font units, y up; outer contours CCW, holes CW.

    Raises
    ------
    InputFileError
        If the font cannot be read, no glyph is given, the font has no such
        glyph, or the glyph has no outline.
    MissingDependencyError
        If fontTools is not installed.
    ValueError
        If ``tolerance`` is out of range.
    """
    font_path = Path(font_path) if data is None else font_path
    tol_rel = check_tolerance(tolerance)
    ttLib, BasePen = _import_fonttools()
    if data is None:
        check_input_file(font_path, max_bytes=max_bytes)
    elif len(data) > max_bytes:
        from shapemorph.errors import InputLimitError

        raise InputLimitError(str(font_path), f"holds {len(data)} bytes", "max_bytes", max_bytes)
    if not glyph:
        raise InputFileError(
            f"{font_path}: no glyph given (write FONT:A, FONT:U+0041 or FONT:glyphname)"
        )
    with _font_log() as log:
        subpaths, name = _draw_glyph(font_path, glyph, face_index, ttLib, BasePen, data)
    notes = []
    if log:
        notes.append(
            f"{font_path}: the font has damaged data ({len(log)} problem(s); first: {log[0][:120]})"
        )
    if not subpaths:
        what = f" for {_describe(glyph)}" if len(glyph) == 1 or _CODEPOINT.fullmatch(glyph) else ""
        raise InputFileError(f"{font_path}: glyph {name!r}{what} has no outline")
    polys = flatten_subpaths(subpaths, [True] * len(subpaths), tol_rel)
    polys = [p for p in polys if len(p)]
    for p in polys:
        if not np.isfinite(p).all():
            raise InputFileError(f"{font_path}: glyph {name!r} has coordinates that are not finite")
    return assemble_shape(
        polys, [True] * len(polys), source=source or f"{font_path}:{glyph}",
        fill_rule="nonzero", warnings=notes, repair=repair,
    )


def _draw_glyph(
    font_path: Path, glyph: str, face_index: int, ttLib: Any, BasePen: Any, data: bytes | None = None
) -> tuple[list[list[np.ndarray]], str]:
    """The glyph's contours as chains of cubics, and its glyph name."""
    try:
        font = ttLib.TTFont(str(font_path) if data is None else io.BytesIO(data), fontNumber=face_index, lazy=True)
    except ImportError as exc:
        raise InputFileError(f"{font_path}: needs an extra package to be read ({exc})") from None
    except Exception as exc:  # fontTools reports corrupt data with many exception types
        raise InputFileError(
            f"{font_path}: is not a readable font ({type(exc).__name__}: {exc})"
        ) from None
    with font:
        label = f"{font_path}: the font"
        try:
            family = font["name"].getDebugName(4) or font["name"].getDebugName(1)
        except Exception:  # a broken name table only costs the nicer message
            family = None
        if family:
            label = f"{font_path}: the font {family!r}"
        try:
            name = _glyph_name(font, glyph, label)
        except InputFileError:
            raise
        except Exception as exc:  # see above
            raise InputFileError(
                f"{font_path}: has a damaged character map ({type(exc).__name__}: {exc})"
            ) from None
        try:
            glyph_set = font.getGlyphSet()
            pen = _make_pen(BasePen)(glyph_set)
            glyph_set[name].draw(pen)
        except Exception as exc:  # see above
            raise InputFileError(
                f"{font_path}: glyph {name!r} could not be read ({type(exc).__name__}: {exc})"
            ) from None
    return [s for s in pen.subpaths if s], name


def _make_pen(BasePen: Any) -> Any:
    class _CubicPen(BasePen):
        """Collects each contour as a chain of cubic Béziers (quadratics raised exactly)."""

        def __init__(self, glyph_set: Any) -> None:
            super().__init__(glyph_set)
            self.subpaths: list[list[np.ndarray]] = []

        def _moveTo(self, pt: tuple[float, float]) -> None:
            self.subpaths.append([])

        def _lineTo(self, pt: tuple[float, float]) -> None:
            p0 = self._getCurrentPoint()
            if p0 != pt:
                self.subpaths[-1].append(line_cubics(np.array([p0, pt], dtype=np.float64)))

        def _curveToOne(self, p1: Any, p2: Any, p3: Any) -> None:
            p0 = self._getCurrentPoint()
            self.subpaths[-1].append(np.array([[p0, p1, p2, p3]], dtype=np.float64))

    return _CubicPen
