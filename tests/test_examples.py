"""The example scripts behind the README's pictures keep running."""

import runpy
import sys
from pathlib import Path

import numpy as np
import pytest

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
SCRIPTS = sorted(EXAMPLES.rglob("*.py"))


@pytest.mark.parametrize("script", SCRIPTS, ids=lambda p: str(p.relative_to(EXAMPLES)))
def test_example_script_runs(script, tmp_path, monkeypatch, capsys):
    writes_folder = script.parent != EXAMPLES  # the scripts in sub-folders draw a folder of pictures
    out = tmp_path / ("pictures" if writes_folder else "out.png")
    monkeypatch.setattr(sys, "argv", [str(script), str(out)])
    runpy.run_path(str(script), run_name="__main__")
    pictures = sorted(out.glob("*.png")) if writes_folder else [out]
    assert pictures and all(p.exists() and p.stat().st_size > 1000 for p in pictures)
    if writes_folder:  # every picture the checkout shows is drawn again, none skipped for missing data
        assert [p.name for p in pictures] == sorted(p.name for p in script.parent.glob("*.png"))
        assert "skipped" not in capsys.readouterr().out


def test_bundled_figure_keeps_its_arm_length_while_linear_shrinks_it():
    import shapemorph

    src = shapemorph.example_shape("person_arms_down")
    dst = shapemorph.example_shape("person_arms_up")
    # Limbs swinging about joints: the default reads the pair as one figure in two poses and
    # takes the hierarchical frames, which keep the arms' length.
    hier = shapemorph.morph(src, dst)
    assert hier.untangle_weight == 1.0
    lin = shapemorph.morph(src, dst, method="linear")
    # Horizontal reach at mid-way: the arms stick out sideways with the hierarchical method.
    width0 = np.ptp(hier(0.0)[:, 0])
    assert np.ptp(hier(0.5)[:, 0]) > 1.3 * width0
    assert np.ptp(lin(0.5)[:, 0]) < np.ptp(hier(0.5)[:, 0]) * 0.85



def _tree_digest(folder: Path) -> dict[str, bytes]:
    import hashlib

    return {str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).digest()
            for p in sorted(folder.rglob("*")) if p.is_file() and "__pycache__" not in p.parts}


def test_examples_without_arguments_write_into_the_current_folder_only(tmp_path, monkeypatch):
    before = _tree_digest(EXAMPLES)
    monkeypatch.chdir(tmp_path)
    for script in SCRIPTS:  # as ``python SCRIPT`` runs it, in-process
        monkeypatch.setattr(sys, "argv", [str(script)])
        runpy.run_path(str(script), run_name="__main__")
    assert _tree_digest(EXAMPLES) == before  # no tracked picture overwritten, nothing added
    written = sorted(str(p.relative_to(tmp_path)) for p in tmp_path.rglob("*.png"))
    assert "arms_up.png" in written and "multi-filmstrips/ring_to_disc.png" in written
