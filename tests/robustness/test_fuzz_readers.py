"""Smoke run of the reader fuzz targets (``fuzz_readers.py``) with hypothesis-driven bytes.

Two streams per format: valid seed files damaged by random byte edits
(flips, insertions, deletions, truncation: these reach deep into the parsers)
and raw random bytes.  The long profile (``HYPOTHESIS_PROFILE=long``) and the
atheris runs by hand go much further.
"""

from __future__ import annotations

import importlib.util
import tempfile
from functools import cache
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

_spec = importlib.util.spec_from_file_location("fuzz_readers", Path(__file__).with_name("fuzz_readers.py"))
fuzz = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(fuzz)

KINDS = sorted(fuzz.EXTENSIONS)


@cache
def _seeds(kind: str) -> tuple[bytes, ...]:
    return tuple(s if isinstance(s, bytes) else s.encode() for s in fuzz.seeds(kind))


def _edit(data: bytes, edits: list[tuple[int, int, bytes]]) -> bytes:
    out = bytearray(data)
    for op, pos, chunk in edits:
        pos = pos % (len(out) + 1)
        if op == 0:  # overwrite
            out[pos:pos + len(chunk)] = chunk
        elif op == 1:  # insert
            out[pos:pos] = chunk
        elif op == 2:  # delete
            del out[pos:pos + len(chunk) + 1]
        else:  # truncate
            del out[pos:]
    return bytes(out)


_edits = st.lists(st.tuples(st.integers(0, 3), st.integers(0, 2**20), st.binary(min_size=1, max_size=8)),
                  min_size=1, max_size=6)


@pytest.mark.parametrize("kind", KINDS)
def test_seeds_are_read(kind):
    with tempfile.TemporaryDirectory() as folder:
        for seed in _seeds(kind):
            fuzz.read_like_the_cli(kind, seed, Path(folder))


@pytest.mark.parametrize("kind", KINDS)
@given(which=st.integers(0, 10), edits=_edits)
def test_damaged_files_get_one_line_errors(kind, which, edits):
    seeds = _seeds(kind)
    with tempfile.TemporaryDirectory() as folder:
        fuzz.read_like_the_cli(kind, _edit(seeds[which % len(seeds)], edits), Path(folder))


@pytest.mark.parametrize("kind", KINDS)
@given(data=st.binary(max_size=2048))
def test_random_bytes_get_one_line_errors(kind, data):
    with tempfile.TemporaryDirectory() as folder:
        fuzz.read_like_the_cli(kind, data, Path(folder))
