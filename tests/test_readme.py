"""The README's command-line examples run as written, in a fresh folder."""

from __future__ import annotations

import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[1] / "README.md"


def _using_it_commands() -> list[str]:
    text = README.read_text(encoding="utf-8")
    section = text[text.index("## Using it"):]
    block = re.search(r"```sh\n(.*?)```", section, re.S).group(1)
    return [" ".join(shlex.split(line, comments=True)) for line in block.splitlines() if line.startswith("shapemorph ")]


def test_the_using_it_block_lists_the_main_commands():
    commands = _using_it_commands()
    assert len(commands) >= 8
    assert {c.split()[1] for c in commands} >= {"morph", "align", "match", "features"}


@pytest.mark.parametrize("command", _using_it_commands())
def test_every_using_it_command_runs_as_written_in_a_fresh_folder(command, tmp_path):
    if "DejaVuSans.ttf" in command and shutil.which("fc-list") is None and not any(
        Path(d).rglob("DejaVuSans.ttf") for d in ("/usr/share/fonts",) if Path(d).is_dir()
    ):
        pytest.skip("DejaVu Sans is not installed (Debian: fonts-dejavu-core)")
    argv = shlex.split(command)
    proc = subprocess.run([sys.executable, "-m", "shapemorph.cli", *argv[1:]], cwd=tmp_path,
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    outputs = [argv[i + 1] for i, a in enumerate(argv) if a in ("-o", "--figure")]
    assert outputs and all((tmp_path / o).stat().st_size > 0 for o in outputs)


def test_bundled_examples_are_read_by_name_and_a_file_of_that_name_comes_first(tmp_path, monkeypatch):
    import json

    import numpy as np

    import shapemorph

    monkeypatch.chdir(tmp_path)
    np.testing.assert_array_equal(shapemorph.read("star").contours[0], shapemorph.read(
        shapemorph.examples.example_path("star")).contours[0])
    (tmp_path / "star").write_text(json.dumps({"contours": [[[0, 0], [1, 0], [0, 1]]]}))
    assert shapemorph.read("star", fmt="json").n_vertices == 3  # the file in the folder, not the bundled star
