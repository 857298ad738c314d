"""The command line's pins, keyframe chains and their errors."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import shapemorph
from shapemorph.cli import main

SQUARE = [[0, 0], [4, 0], [4, 4], [0, 4]]


def write(path, contours):
    path.write_text(json.dumps({"contours": contours}))
    return str(path)


def ring(n, r):
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    return (r * np.c_[np.cos(t), np.sin(t)] + 2).tolist()


@pytest.fixture
def files(tmp_path):
    return write(tmp_path / "a.json", [SQUARE]), write(tmp_path / "b.json", [ring(40, 2.5)]), tmp_path


def test_pin_option_is_honoured_and_written_to_json(files, capsys):
    a, b, tmp = files
    out = tmp / "m.json"
    assert main(["morph", a, b, "-o", str(out), "--pin", "1,0:2,-0.5", "-q"]) == 0
    doc = json.loads(out.read_text())
    (pin,) = doc["pins"]
    assert pin["source"] == [1.0, 0.0] and pin["name"] == "pin 1"
    assert doc["frames"][0]["contours"][0][pin["row"]] == pin["source"]
    assert doc["frames"][-1]["contours"][0][pin["row"]] == pin["target"]
    # Re-run from the output.
    again = tmp / "again.json"
    assert main(["morph", a, b, "-o", str(again), "--pins", str(out), "-q"]) == 0
    assert json.loads(again.read_text())["frames"] == doc["frames"]


def test_match_takes_pins_too(files, capsys):
    a, b, tmp = files
    assert main(["match", a, b, "--pin", "4,4:2,4.5", "-q"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["pins"][0][0] == [4.0, 4.0]


def test_bad_pins_exit_with_one_line(files, capsys):
    a, b, tmp = files
    assert main(["morph", a, b, "-o", str(tmp / "x.json"), "--pin", "1,0:2,-0.5", "--pin", "1,0:0,2"]) == 1
    err = capsys.readouterr().err
    assert "pin 1 and pin 2 fall on one point" in err and err.count("\n") == 1
    with pytest.raises(SystemExit) as info:
        main(["morph", a, b, "-o", str(tmp / "x.json"), "--pin", "1,0;2,0"])
    assert info.value.code == 2
    assert main(["morph", a, b, "-o", str(tmp / "x.json"), "--pin", "3@1,0:2,-0.5"]) == 2
    (tmp / "p.json").write_text("[1, 2]")
    assert main(["morph", a, b, "-o", str(tmp / "x.json"), "--pins", str(tmp / "p.json")]) == 1
    assert "p.json: pin 1 is not a pair of points" in capsys.readouterr().err


def test_a_chain_from_the_command_line(files):
    a, b, tmp = files
    c = write(tmp / "c.json", [[[x * 1.5, y] for x, y in SQUARE]])
    out = tmp / "chain.json"
    assert main(["morph", a, b, c, "-o", str(out), "--key-times", "0,0.3,1", "--timing", "hold",
                 "--pin", "1@2,4.5:6,4", "--frames", "11", "-q"]) == 0
    doc = json.loads(out.read_text())
    assert doc["key_times"] == [0.0, 0.3, 1.0] and doc["timing"] == "hold"
    assert doc["pins"][0]["segment"] == 1
    assert len({len(f["contours"][0]) for f in doc["frames"]}) == 1
    assert main(["morph", a, b, c, "-o", str(tmp / "chain.svg"), "-q"]) == 0
    assert main(["morph", a, b, "-o", str(out), "--key-times", "0,1"]) == 2
    assert main(["morph", a, b, c, "-o", str(out), "--key-times", "0,0.5", "-q"]) == 1


def test_bad_key_times_are_named_by_their_option(tmp_path):
    for times, said in (("0,0.5", "--key-times: expected 3 times (one per key), got 2"),
                        ("0,0.7,0.5", "--key-times must rise strictly from 0 to 1; got 0, 0.7, 0.5")):
        r = subprocess.run([sys.executable, "-m", "shapemorph.cli", "morph", "star", "heart", "star",
                            "-o", str(tmp_path / "c.json"), "--key-times", times], capture_output=True, text=True)
        assert r.returncode == 1 and r.stderr.strip() == f"shapemorph: error: {said}", r.stderr


def test_svg_pin_circles_pair_across_files(tmp_path):
    a = tmp_path / "a.svg"
    b = tmp_path / "b.svg"
    a.write_text('<svg xmlns="http://www.w3.org/2000/svg" width="100" height="100">'
                 '<rect x="10" y="10" width="80" height="60" fill="black"/>'
                 '<g transform="translate(5,0)"><circle id="pin-top" cx="45" cy="10" r="2" fill="red"/></g></svg>')
    b.write_text('<svg xmlns="http://www.w3.org/2000/svg" width="100" height="100">'
                 '<circle cx="50" cy="50" r="40" fill="black"/>'
                 '<circle id="pin-top" cx="10" cy="50" r="2" fill="red"/></svg>')
    sa = shapemorph.read(a)
    assert sa.pin_points == (("pin-top", (50.0, 90.0)),) and sa.n_contours == 1  # y up, not part of the shape
    out = tmp_path / "m.json"
    assert main(["morph", str(a), str(b), "-o", str(out), "-q"]) == 0
    (pin,) = json.loads(out.read_text())["pins"]
    assert pin["name"] == "pin-top" and pin["source"] == [50.0, 90.0]
    np.testing.assert_allclose(pin["target"], [10.0, 50.0], atol=1e-9)
