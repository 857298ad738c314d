"""Counting numbers and path segments in raw bytes, before anything is parsed.

A limit on vertices is worth most when it is checked before a parser builds
its objects: parsing alone costs time and memory in proportion to the input.
These scans run over the bytes with numpy, in pieces of bounded size, in
time linear in the input, and never overcount: every count is a lower bound
on what a parser would find.
"""

from __future__ import annotations

import re

import numpy as np

__all__ = ["count_numbers", "min_path_vertices"]

#: Numbers per segment of each SVG path command (a moveto's first pair starts a subpath, no segment).
PATH_ARGS = {"M": 2, "L": 2, "H": 1, "V": 1, "C": 6, "S": 4, "Q": 4, "T": 2, "A": 7, "Z": 0}

_GEOMETRY_ATTRIBUTE = re.compile(rb"""\s(d|points)\s*=\s*(?:"([^"]*)"|'([^']*)')""")


def _byte_table(chars: bytes) -> np.ndarray:
    table = np.zeros(256, dtype=bool)
    table[np.frombuffer(chars, np.uint8)] = True
    table.setflags(write=False)
    return table


_BYTE = {"digit": _byte_table(b"0123456789."), "sign": _byte_table(b"+-"), "exp": _byte_table(b"eE"),
         "command": _byte_table(b"MmLlHhVvCcSsQqTtAaZz")}
# Numbers per segment of each command; a moveto's first pair starts a subpath, no segment.
_COMMAND_ARGS = np.zeros(256, dtype=np.int64)
for _letter, _n in PATH_ARGS.items():
    _COMMAND_ARGS[ord(_letter)] = _COMMAND_ARGS[ord(_letter.lower())] = _n
_COMMAND_ARGS.setflags(write=False)


# Bytes of path data scanned at once: the scan's memory stays a small multiple of this.
_SCAN_CHUNK = 1 << 22


def _number_starts(text: np.ndarray, before: int) -> np.ndarray:
    """Positions where a number starts in path or points data (never more than there are).

    A number starts with a sign not preceded by an exponent letter, or with a
    digit or point not preceded by a digit, point, sign or exponent letter.
    Run-together numbers such as ``1.5.5`` count once, so the count never
    exceeds the true one.  ``before`` is the byte preceding ``text``.
    """
    prev = np.empty_like(text)
    prev[0] = before
    prev[1:] = text[:-1]
    after_exp = _BYTE["exp"][prev]
    in_number = _BYTE["digit"][prev] | _BYTE["sign"][prev] | after_exp
    return np.flatnonzero((_BYTE["sign"][text] & ~after_exp) | (_BYTE["digit"][text] & ~in_number))


def _chunks(raw: bytes, lo: int, hi: int):
    """``(text, preceding byte)`` for consecutive pieces of ``raw[lo:hi]``, without copying."""
    for start in range(lo, hi, _SCAN_CHUNK):
        stop = min(start + _SCAN_CHUNK, hi)
        before = raw[start - 1] if start > lo else ord(" ")
        yield np.frombuffer(raw, dtype=np.uint8, count=stop - start, offset=start), before


def _segment_count(args: int, numbers: int, moveto: bool) -> int:
    if args == 0:
        return 0
    return max(numbers // args - (1 if moveto else 0), 0)


def _segments_in_path_data(raw: bytes, lo: int, hi: int) -> int:
    """Segments of the path data ``raw[lo:hi]``: argument groups, less each moveto's first pair."""
    total = 0
    args, numbers, moveto = 0, 0, False  # the command whose arguments are being counted
    for text, before in _chunks(raw, lo, hi):
        starts = _number_starts(text, before)
        commands = np.flatnonzero(_BYTE["command"][text])
        # Numbers per command of this piece; slot 0 holds those that continue the previous command.
        per = np.bincount(np.searchsorted(commands, starts, side="right"), minlength=commands.size + 1)
        numbers += int(per[0])
        if commands.size == 0:
            continue
        total += _segment_count(args, numbers, moveto)
        kinds = text[commands]
        group = _COMMAND_ARGS[kinds]
        is_move = (kinds | 0x20) == ord("m")
        done = np.where(group > 0, per[1:] // np.maximum(group, 1) - is_move, 0)
        total += int(np.maximum(done[:-1], 0).sum())
        args, numbers, moveto = int(group[-1]), int(per[-1]), bool(is_move[-1])
    return total + _segment_count(args, numbers, moveto)


def count_numbers(data: bytes | str, lo: int = 0, hi: int | None = None) -> int:
    """How many numbers ``data[lo:hi]`` holds (run-together ones such as ``1.5.5`` count once)."""
    raw = data.encode("utf-8", errors="replace") if isinstance(data, str) else data
    hi = len(raw) if hi is None else hi
    return sum(_number_starts(text, before).size for text, before in _chunks(raw, lo, hi))


def min_path_vertices(data: bytes | str) -> int:
    """A lower bound on the vertices of the largest ``d`` or ``points`` attribute of an SVG document.

    Each segment of path data ends at a vertex of its polygon, and each
    coordinate pair of a ``points`` list is one, before any curve is
    flattened into more; the bound is read from the raw text without parsing
    the document, in time linear in its size.

    Parameters
    ----------
    data : bytes or str
        The document.

    Returns
    -------
    int
        The largest such count over the attributes (0 if there are none).
        Consecutive repeated points are counted as vertices too.
    """
    raw = data.encode("utf-8", errors="replace") if isinstance(data, str) else bytes(data)
    best = 0
    for m in _GEOMETRY_ATTRIBUTE.finditer(raw):
        group = 2 if m.start(2) >= 0 else 3
        lo, hi = m.span(group)
        if m.group(1) == b"d":
            count = _segments_in_path_data(raw, lo, hi)
        else:
            count = max(count_numbers(raw, lo, hi) // 2 - 1, 0)
        best = max(best, count)
    return best


