"""The command line: JSON contracts, exit codes and one-line errors."""

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import shapemorph
from shapemorph.cli import main
from shapemorph.examples import example_path, example_shape


def run(*args):
    """Run the CLI in a subprocess, as a user would."""
    r = subprocess.run([sys.executable, "-m", "shapemorph.cli", *map(str, args)], capture_output=True, text=True)
    return r.returncode, r.stdout, r.stderr


def write(tmp_path, name, obj):
    p = tmp_path / name
    p.write_text(obj if isinstance(obj, str) else json.dumps(obj))
    return p


def test_match_writes_the_documented_json(tmp_path):
    src, dst = example_path("star"), example_path("heart")
    out = tmp_path / "m.json"
    assert main(["match", src, dst, "-o", str(out), "-q"]) == 0
    doc = json.loads(out.read_text())
    assert {"source_features", "target_features", "pairs", "aligned_source", "aligned_target"} <= set(doc)
    a, b = np.array(doc["aligned_source"]), np.array(doc["aligned_target"])
    assert a.shape == b.shape and a.shape[1] == 2
    S, T = example_shape("star"), example_shape("heart")
    for i, j in doc["pairs"]:
        assert i in doc["source_features"] or len(doc["pairs"]) <= 3
        # indices refer to the input files' own vertices
        assert np.isclose(np.abs(a - S[i]).sum(1), 0).any()
        assert np.isclose(np.abs(b - T[j]).sum(1), 0).any()


def _square(n_side, size, centre):
    t = np.linspace(0.0, 1.0, n_side, endpoint=False)
    s = np.concatenate([np.c_[t, 0 * t], np.c_[1 + 0 * t, t], np.c_[1 - t, 1 + 0 * t], np.c_[0 * t, 1 - t]])
    return (s - 0.5) * size + centre


def test_match_takes_contour_pairs_as_morph_does_and_its_json_shows_them(tmp_path, capsys):
    # A big square left of a small one, into a small one left of a big one: paired by place
    # automatically (0:0, 1:1), while each file's largest part is the big square (0 and 1).
    big_small = [_square(10, 4.0, (0, 0)), _square(8, 2.0, (6, 0))]
    small_big = [_square(6, 2.0, (0, 0)), _square(12, 4.0, (6, 0))]
    src = write(tmp_path, "a.json", {"contours": [c.tolist() for c in big_small]})
    dst = write(tmp_path, "b.json", {"contours": [c.tolist() for c in small_big]})
    out = tmp_path / "m.json"
    assert main(["match", str(src), str(dst), "-o", str(out), "-q"]) == 0
    plain = json.loads(out.read_text())
    assert (plain["source_contour"], plain["target_contour"]) == (0, 1) and "contour_pairs" not in plain  # as before
    for given, pairing, target in (("0:0", [[0, 0], [1, 1]], 0), ("1:0", [[0, 1], [1, 0]], 1),
                                   ("0:1,1:-1", [[0, 1], [1, -1], [-1, 0]], 1)):
        assert main(["match", str(src), str(dst), "-o", str(out), "--contour-pairs", given]) == 0
        doc = json.loads(out.read_text())
        assert doc["contour_pairs"] == pairing, given
        assert (doc["source_contour"], doc["target_contour"]) == (0, target), given
        own = small_big[target]  # the features, pairs and aligned target are those of the paired contour
        assert max(doc["target_features"]) < len(own) and max(j for _, j in doc["pairs"]) < len(own)
        for _, j in doc["pairs"]:
            assert np.isclose(np.abs(np.array(doc["aligned_target"]) - own[j]).sum(1), 0).any()
        morphed = tmp_path / "morph.json"  # the same pairing as the morph of the same inputs and option
        assert main(["morph", str(src), str(dst), "-o", str(morphed), "--frames", "2", "-q",
                     "--contour-pairs", given]) == 0
        assert json.loads(morphed.read_text())["contour_pairs"] == pairing
        err = capsys.readouterr().err
        assert err.startswith(f"shapemorph: warning: {src}: matching contour 0, the outer contour of the largest "
                              f"part, with contour {target} of {dst}, its partner by --contour-pairs")
    code = main(["match", str(src), str(dst), "--contour-pairs", "0:-1"])
    (line,) = capsys.readouterr().err.splitlines()
    assert code == 1 and line.startswith("shapemorph: error: ") and "a.json" in line and "--contour-pairs" in line
    for command in ("match", "morph"):  # a pairing the library refuses is named by the option given
        code = main([command, str(src), str(dst), "-o", str(tmp_path / "x.json"), "--contour-pairs", "5:0"])
        (line,) = capsys.readouterr().err.splitlines()
        assert code == 1 and line.startswith("shapemorph: error: --contour-pairs: (5, 0) is out of range"), line
    assert main(["match", example_path("star"), example_path("heart"), "--contour-pairs", "0:0"]) == 0
    out, err = capsys.readouterr()
    assert err == "shapemorph: warning: --contour-pairs ignored: it needs inputs of several contours\n"
    assert json.loads(out)["contour_pairs"] == [[0, 0]]


def test_match_and_morph_take_contour_pairs_by_the_same_option():
    from shapemorph.cli import arguments, build_parser

    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == "command").choices
    match, morph = ({a.dest: a for a in sub[name]._actions}["contour_pairs"] for name in ("match", "morph"))
    assert match.type is morph.type is arguments.contour_pairs
    assert match.help == morph.help and match.option_strings == morph.option_strings == ["--contour-pairs"]


def test_match_pairs_are_vertex_pairs_not_only_feature_pairs_as_the_readme_says(tmp_path):
    src, dst = example_path("star"), example_path("heart")
    docs = {}
    for name, extra in (("mirror", []), ("no-mirror", ["--no-mirror"])):
        out = tmp_path / f"{name}.json"
        assert main(["match", src, dst, "-o", str(out), "-q", *extra]) == 0
        docs[name] = json.loads(out.read_text())
    # Matched feature by feature, every pair is two feature points ...
    plain = docs["no-mirror"]
    assert all(i in plain["source_features"] and j in plain["target_features"] for i, j in plain["pairs"])
    # ... and the mirror step puts some target ends between feature points (the README's example).
    doc = docs["mirror"]
    assert [24, 97] in doc["pairs"] and 24 not in {i for i, _ in plain["pairs"]}
    assert {122, 80} <= set(doc["target_features"]) and 97 not in doc["target_features"]
    readme = " ".join((Path(__file__).resolve().parents[1] / "README.md").read_text().split())
    assert ("(`star` into `heart` pairs the star's vertex 24 with the heart's vertex 97, "
            "between its features 122 and 80)") in readme
    flat = " ".join(run("match", "--help")[1].split())
    assert ('matched pairs, labelled p0, p1, ... in colour (their order in "pairs"), and the feature points no '
            'pair sits on, labelled f0, f1, ... in grey') in flat


def test_morph_json_contract(tmp_path):
    out = tmp_path / "f.json"
    assert main(["morph", example_path("star"), example_path("heart"), "-o", str(out), "--frames", "6", "-q"]) == 0
    doc = json.loads(out.read_text())
    ts = [f["t"] for f in doc["frames"]]
    np.testing.assert_allclose(ts, np.linspace(0, 1, 6))
    counts = {len(f["contours"][0]) for f in doc["frames"]}
    assert len(counts) == 1
    assert {"source_features", "target_features", "pairs"} <= set(doc)
    # first frame is the source (up to inserted vertices), in the input's units
    first = np.array(doc["frames"][0]["contours"][0])
    S = example_shape("star")
    assert np.abs(first[:, None, :] - S[None]).max(-1).min(0).max() < 1e-12


@pytest.mark.parametrize("method", ["hierarchical", "intrinsic", "linear"])
def test_morph_methods_and_svg_filmstrip(tmp_path, method):
    out = tmp_path / "f.svg"
    assert main(["morph", example_path("star"), example_path("heart"), "-o", str(out), "--method", method, "-q"]) == 0
    import xml.etree.ElementTree as ET

    root = ET.parse(out).getroot()
    assert root.tag.endswith("svg")
    ns = {"s": "http://www.w3.org/2000/svg"}
    frames = root.findall(".//s:g[@class='frame']", ns)
    np.testing.assert_allclose([float(g.get("data-t")) for g in frames], np.linspace(0, 1, 11), atol=1e-6)
    assert all(len(g.findall("s:path", ns)) == 1 for g in frames)
    # The same file as the API writes for that method: the option reaches the morph.
    api = tmp_path / "api.svg"
    shapemorph.morph(example_shape("star"), example_shape("heart"), method=method).save(api)
    assert out.read_bytes() == api.read_bytes()


def test_json_times_carry_no_float_noise(tmp_path):
    out = tmp_path / "f.json"
    assert main(["morph", example_path("star"), example_path("heart"), "-o", str(out), "--frames", "11", "-q"]) == 0
    text = out.read_text()
    assert [f["t"] for f in json.loads(text)["frames"]] == [i / 10 for i in range(11)]
    assert '"t":0.3,' in text and "0.30000000000000004" not in text


def test_demo_prints_where_it_wrote(tmp_path):
    out = tmp_path / "demo.svg"
    code, stdout, _ = run("demo", "-o", out)
    assert code == 0 and str(out) in stdout
    # A filmstrip of 9 frames of the bundled figure raising its arms, as the API draws it.
    api = tmp_path / "api.svg"
    shapemorph.morph(example_shape("person_arms_down"), example_shape("person_arms_up")).save(api, frames=9)
    assert out.read_bytes() == api.read_bytes() and out.read_text().count('class="frame"') == 9


def test_features_command(tmp_path):
    code, stdout, _ = run("features", example_path("star"))
    assert code == 0
    doc = json.loads(stdout)
    assert len(doc["features"]) == 10


BAD_INPUTS = {
    "missing": None,
    "empty.json": "",
    "garbage.json": "\x00\x01\x02 not json",
    "truncated.json": '{"contours": [[[0, 0], [1, 0]',
    "wrong_structure.json": {"shapes": 3},
    "strings.json": {"contours": [[["a", "b"], [1, 0], [0, 1]]]},
    "nulls.json": {"contours": [[[None, 0], [1, 0], [0, 1]]]},
    "two_points.json": [[0, 0], [1, 1]],
    "all_equal.json": [[1, 1], [1, 1], [1, 1], [1, 1]],
    "collinear.json": [[0, 0], [1, 1], [2, 2], [3, 3]],
    "nan.json": '[[0, 0], [NaN, 1], [1, 0]]',
    "inf.json": '[[0, 0], [Infinity, 1], [1, 0]]',
}


@pytest.mark.parametrize("name", sorted(BAD_INPUTS))
def test_bad_inputs_give_one_line_errors_naming_the_file(tmp_path, name):
    content = BAD_INPUTS[name]
    path = tmp_path / name if content is None else write(tmp_path, name, content)
    code, stdout, stderr = run("match", path, example_path("heart"), "-o", tmp_path / "out.json")
    assert code == 1, stderr
    lines = [line for line in stderr.splitlines() if line.strip()]
    assert len(lines) == 1, stderr
    assert "Traceback" not in stderr
    assert str(path) in lines[0] or path.name in lines[0]
    assert not (tmp_path / "out.json").exists()


def test_a_folder_as_input_is_refused(tmp_path):
    code, _, stderr = run("match", tmp_path, example_path("heart"))
    assert code == 1 and str(tmp_path) in stderr and "Traceback" not in stderr


@pytest.mark.parametrize(
    "args",
    [
        ["match"],
        ["morph", "a.json", "b.json"],  # -o is required
        ["match", "a.json", "b.json", "--weights", "1,2"],
        ["match", "a.json", "b.json", "--weights", "0,0,0"],
        ["match", "a.json", "b.json", "--alpha-max", "-3"],
        ["match", "a.json", "b.json", "--dmin", "abc"],
        ["morph", "a.json", "b.json", "-o", "x.json", "--frames", "0"],
        ["morph", "a.json", "b.json", "-o", "x.json", "--frames", "-2"],
        ["frobnicate"],
    ],
)
def test_usage_errors_exit_2(args):
    code, _, stderr = run(*args)
    assert code == 2, stderr
    assert "Traceback" not in stderr


@pytest.mark.parametrize("args", [
    ["morph", "star", "heart", "-o", "x.json", "--frames", "-3"],
    ["morph", "star", "heart", "-o", "x.json", "--method", "straigt"],
    ["morph", "star"],
    ["match", "star", "heart", "--weigths", "1,0,0"],
    ["frobnicate"],
])
def test_usage_errors_are_short_a_synopsis_the_error_and_where_the_options_are(args):
    code, _, stderr = run(*args)
    lines = stderr.strip().splitlines()
    assert code == 2 and len(lines) == 3, stderr
    command = args[0] if args[0] in ("morph", "match") else None
    assert lines[0].startswith("usage: shapemorph " + (command or "[options] COMMAND"))
    assert lines[1] == f"(shapemorph{' ' + command if command else ''} --help lists every option)"
    assert lines[2].startswith(f"shapemorph{' ' + command if command else ''}: error: ")


def test_a_misspelled_option_gets_the_nearest_real_one_suggested():
    code, _, stderr = run("morph", "star", "heart", "-o", "x.json", "--frmes", "5")
    assert code == 2
    assert stderr.strip().splitlines()[-1] == (
        "shapemorph morph: error: unrecognized arguments: --frmes 5 (did you mean --frames or --frame?)")
    assert stderr.startswith("usage: shapemorph morph [options] SRC DST [NEXT ...] -o OUT\n")


def test_unknown_output_extension_and_missing_folder(tmp_path):
    code, _, stderr = run("morph", example_path("star"), example_path("heart"), "-o", tmp_path / "x.xyz")
    assert code == 1 and "x.xyz" in stderr
    code, _, stderr = run("morph", example_path("star"), example_path("heart"), "-o", tmp_path / "no" / "x.json")
    assert code == 1 and "does not exist" in stderr


def test_existing_output_untouched_on_failure(tmp_path):
    out = tmp_path / "keep.json"
    out.write_text("precious")
    bad = write(tmp_path, "bad.json", [[0, 0], [1, 1]])
    code, _, _ = run("morph", bad, example_path("heart"), "-o", out)
    assert code == 1 and out.read_text() == "precious"


def test_help_documents_every_option():
    import argparse

    from shapemorph.cli import build_parser

    parser = build_parser()
    (commands,) = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    assert list(commands.choices) == ["features", "match", "morph", "batch", "align", "studio", "demo"]
    for name, sub in commands.choices.items():
        code, stdout, _ = run(name, "--help")
        assert code == 0 and stdout == sub.format_help(), name
        for action in sub._actions:
            assert action.help and action.help != argparse.SUPPRESS, (name, action.dest)
            for flag in action.option_strings:
                assert flag in stdout, (name, flag)


def test_size_correction_option(tmp_path):
    import shapemorph

    src, dst = example_path("person_arms_down"), example_path("person_arms_up")
    frames = {}
    for value in ("0", "0.25"):
        out = tmp_path / f"m{value}.json"
        assert main(["morph", src, dst, "-o", str(out), "--frames", "5", "--method", "hierarchical",
                     "--size-correction", value, "-q"]) == 0
        frames[value] = np.array([f["contours"][0] for f in json.loads(out.read_text())["frames"]])
    S, T = example_shape("person_arms_down"), example_shape("person_arms_up")
    ts = np.linspace(0, 1, 5)
    hier = dict(method="hierarchical")
    np.testing.assert_allclose(frames["0"], shapemorph.morph(S, T, size_correction=None, **hier).frames(ts), atol=1e-9)
    np.testing.assert_allclose(frames["0.25"], shapemorph.morph(S, T, **hier).frames(ts), atol=1e-9)
    assert np.abs(frames["0"] - frames["0.25"]).max() > 1e-3  # the flag reaches the morph
    assert run("morph", src, dst, "-o", tmp_path / "x.json", "--size-correction", "-1")[0] == 2


def test_self_crossing_contour_of_a_several_contour_input_is_refused_or_repaired(tmp_path):
    t = np.linspace(0, 2 * np.pi, 200, endpoint=False)
    eight = np.column_stack([np.sin(t), np.sin(t) * np.cos(t)])  # a lemniscate
    square = np.array([[3, -1], [5, -1], [5, 1], [3, 1]], float)
    src = write(tmp_path, "two.json", {"contours": [eight.tolist(), square.tolist()]})
    dst = write(tmp_path, "plain.json", {"contours": [(square - [3, 0]).tolist(), (square + [1, 0]).tolist()]})
    code, _, stderr = run("morph", src, dst, "-o", tmp_path / "out.json")
    assert code == 1 and stderr.count("\n") == 1, stderr
    assert "two.json: contour 0 crosses itself at (0, 0)" in stderr and "--repair" in stderr
    code, _, stderr = run("morph", src, dst, "-o", tmp_path / "out.json", "--repair")
    assert code == 0, stderr
    warned = [line for line in stderr.splitlines() if "crossed itself" in line]
    assert len(warned) == 1 and "two.json: contour 0 " in warned[0] and "repaired into 2 loop(s)" in warned[0]
    assert len(json.loads((tmp_path / "out.json").read_text())["frames"][0]["contours"]) == 3
    assert "Traceback" not in stderr
    code, _, stderr = run("morph", dst, dst, "-o", tmp_path / "out2.json")
    assert code == 0 and "crosses itself" not in stderr


def test_method_frame_and_rotation_options_reach_the_morph(tmp_path):
    import shapemorph

    src, dst = example_path("heart"), example_path("person_arms_up")
    S, T = example_shape("heart"), example_shape("person_arms_up")
    ts = np.linspace(0, 1, 5)
    cases = [
        ([], {}),
        (["--method", "hierarchical", "--frame", "rigid"], dict(method="hierarchical", frame="rigid")),
        (["--method", "hierarchical"], dict(method="hierarchical")),
        (["--rotation", "free"], dict(rotation="free")),
        (["--no-mirror"], dict(mirror=False)),
        (["--no-tangent-warp"], dict(tangent_warp=False)),
    ]
    for flags, kw in cases:
        out = tmp_path / "m.json"
        assert main(["morph", src, dst, "-o", str(out), "--frames", "5", "-q", *flags]) == 0
        got = np.array([f["contours"][0] for f in json.loads(out.read_text())["frames"]])
        np.testing.assert_allclose(got, shapemorph.morph(S, T, **kw).frames(ts), atol=1e-9)
    # The heart reads the figure by its tangents: --no-tangent-warp makes a difference.
    assert not np.array_equal(shapemorph.morph(S, T).pairs, shapemorph.morph(S, T, tangent_warp=False).pairs)
    # The heart and the figure are both symmetric: --no-mirror makes a difference.
    assert not np.array_equal(shapemorph.morph(S, T).pairs, shapemorph.morph(S, T, mirror=False).pairs)
    assert run("morph", src, dst, "-o", tmp_path / "x.json", "--rotation", "sideways")[0] == 2
    assert run("morph", src, dst, "-o", tmp_path / "x.json", "--frame", "soft")[0] == 2


def test_report_prints_the_in_between_measures(tmp_path):
    from shapemorph.morph import REPORT_FRAMES

    out = tmp_path / "m.json"
    code, _, err = run("morph", example_path("star"), example_path("heart"), "-o", out, "--report", "--frames", "5",
                       "-q")
    assert code == 0, err
    assert len(json.loads(out.read_text())["frames"]) == 5
    head, *rows = err.splitlines()
    # Its own sampling, said as such, whatever --frames writes.
    assert REPORT_FRAMES == 41
    assert head == ("the morph measured on 41 evenly spaced frames of its own, not the frames written; "
                    "1 contour, 212 vertices")
    m = shapemorph.morph(example_shape("star"), example_shape("heart"))
    assert m.n_vertices == 212
    table = dict((name, (value, detail)) for name, value, detail in
                 (re.split(r"\s{2,}", r.strip(), maxsplit=2) for r in rows))
    assert list(table) == ["spin", "turning overshoot", "crossing frames", "jerk ratio", "folded triangles"]
    # No float noise, no backward ranges, "none" where there is nothing.
    assert "e-" not in err and "-0.0" not in err
    assert table["spin"] == ("0 deg", "rotation 0 .. 0 deg, allowed 0 .. 0")
    assert table["crossing frames"] == ("0 of 39", "none in between")
    assert table["folded triangles"] == ("0 of 14", "none in any frame")
    flat = " ".join(run("morph", "--help")[1].split())
    assert (f"to standard error, measured on {REPORT_FRAMES} evenly spaced frames of the morph's own, whatever "
            "--frames, --duration or --easing write") in flat


def test_each_svg_input_picks_its_own_element(tmp_path):
    drawing = tmp_path / "two.svg"
    drawing.write_text('<svg xmlns="http://www.w3.org/2000/svg" width="200" height="100" viewBox="0 0 200 100">'
                       '<circle id="round" cx="50" cy="50" r="40"/>'
                       '<rect id="square" x="110" y="10" width="80" height="80"/></svg>', encoding="utf-8")
    out = tmp_path / "m.json"
    code, _, err = run("morph", f"{drawing}#round", f"{drawing}#square", "-o", out, "--frames", "3", "-q")
    assert code == 0, err
    frames = json.loads(out.read_text())["frames"]
    first, last = (np.array(frames[k]["contours"][0]) for k in (0, -1))
    assert len(frames[0]["contours"]) == 1
    assert first[:, 0].max() < 100 < last[:, 0].min()
    code, _, err = run("morph", f"{drawing}#round", f"{drawing}#oval", "-o", out, "-q")
    assert code == 1 and "oval" in err and "Traceback" not in err


def test_a_missing_target_names_only_what_is_missing():
    code, _, err = run("morph", example_path("star"))
    assert code == 2
    assert "required: DST, -o/--output" in err and "NEXT" not in err.splitlines()[-1]


def test_a_figure_without_matplotlib_fails_before_anything_is_written(tmp_path):
    out, fig = tmp_path / "match.json", tmp_path / "match.png"
    code = ("import sys; sys.modules['matplotlib'] = None; from shapemorph.cli import main; "
            f"sys.exit(main(['match', 'star', 'heart', '-o', {str(out)!r}, '--figure', {str(fig)!r}]))")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 1
    assert r.stderr.strip() == ("shapemorph: error: Drawing figures needs the package 'matplotlib': "
                                "install it with pip install 'shapemorph[figures]'")
    assert not out.exists() and not fig.exists()


# ---------------------------------------------------------------- what a newcomer meets first


@pytest.mark.parametrize(("to", "written"), [
    ([], "shapemorph-demo.svg"), (["--to", "html"], "shapemorph-demo.html"), (["--to", "frames"], "shapemorph-demo"),
    (["--to", "lottie"], "shapemorph-demo.lottie.json"), (["--to", "png"], "shapemorph-demo.png"),
    (["--to", "json"], "shapemorph-demo.json"), (["--animate"], "shapemorph-demo.svg"),
])
def test_demo_names_its_output_for_the_format(tmp_path, to, written):
    import os

    here = {**os.environ, "PYTHONPATH": str(Path(shapemorph.__file__).parents[1])}  # this shapemorph, from any folder
    r = subprocess.run([sys.executable, "-m", "shapemorph.cli", "demo", *to, "--size", "48x48", "-q"],
                       capture_output=True, text=True, cwd=tmp_path, env=here)
    assert r.returncode == 0, r.stderr
    assert [p.name for p in tmp_path.iterdir()] == [written]  # that one, and no other
    out = tmp_path / written
    assert r.stdout.strip() == f"wrote {written}{'/' if out.is_dir() else ''}"  # where it is, from here
    if to == ["--to", "html"]:
        assert out.read_text().startswith("<!DOCTYPE html>")
    elif out.is_dir():
        assert sorted(p.name for p in out.iterdir())[:2] == ["frame_0000.png", "frame_0001.png"]


def test_demo_and_morph_name_what_they_wrote_alike_relative_to_the_current_folder(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "out").mkdir()
    elsewhere = tmp_path.parent / f"{tmp_path.name}-elsewhere.json"
    for given, shown in (("out/d.json", "out/d.json"), (str(tmp_path / "out" / "a.json"), "out/a.json"),
                         ("out/../b.json", "b.json"), (str(elsewhere), str(elsewhere))):
        shown = shown.replace("/", os.sep)
        assert main(["demo", "-o", given, "--frames", "2"]) == 0
        assert capsys.readouterr().out == f"wrote {shown}\n"
        assert main(["morph", "star", "heart", "-o", given, "--frames", "2"]) == 0
        assert capsys.readouterr().err == f"wrote {shown}\n"
    elsewhere.unlink()
    assert main(["morph", "star", "heart", "-o", str(tmp_path / "frames") + os.sep, "--frames", "2"]) == 0
    assert capsys.readouterr().err == f"wrote frames{os.sep}\n"
    assert main(["demo", "-o", str(tmp_path / "frames"), "--frames", "2"]) == 0  # a folder: PNG frames
    assert capsys.readouterr().out == f"wrote frames{os.sep}\n"


def test_a_folder_named_like_a_bundled_shape_does_not_hide_it_and_a_file_says_it_does(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "star").mkdir()
    bundled = len(example_shape("star"))
    assert main(["features", "star"]) == 0
    out, err = capsys.readouterr()
    assert json.loads(out)["n_vertices"] == bundled and err == ""
    (tmp_path / "star").rmdir()
    (tmp_path / "star").write_text("0,0\n4,0\n4,4\n0,4\n")
    assert main(["features", "star", "--from", "csv"]) == 0
    out, err = capsys.readouterr()
    assert json.loads(out)["n_vertices"] == 4  # the file in the folder comes first, as before
    (line,) = err.splitlines()
    assert line.startswith("shapemorph: warning: star: ") and "./star" in line and example_path("star") in line
    assert main(["features", "./star", "--from", "csv"]) == 0 and capsys.readouterr().err == ""


def test_from_sets_the_format_of_standard_input_and_files_but_not_of_bundled_shapes(tmp_path):
    square = "0,0\n1,0\n1,1\n0,1\n"
    out = tmp_path / "s.json"
    for args in (["-", "heart"], ["heart", "-"]):
        r = subprocess.run([sys.executable, "-m", "shapemorph.cli", "morph", *args, "-o", str(out), "--from", "csv",
                            "--frames", "3", "-q"], input=square, capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
        assert json.loads(out.read_text())["frames"][0 if args[0] == "-" else -1]["contours"]
    (tmp_path / "sq.dat").write_text(square)
    assert main(["morph", str(tmp_path / "sq.dat"), "heart", "-o", str(out), "--from", "csv", "-q"]) == 0
    code, _, err = run("morph", tmp_path / "sq.dat", "heart", "-o", out)  # without it: the file's format is unknown
    assert code == 1 and "(or choose the format with --from FORMAT" in err


@pytest.mark.parametrize(("args", "warning"), [
    (["-o", "{}/a.json", "--animate"], "{}/a.json: animate (--animate) only applies to SVG output; ignored for JSON"),
    (["-o", "{}/a.gif", "--animate"], "{}/a.gif: animate (--animate) only applies to SVG output; ignored for GIF"),
    (["-o", "{}/x.svg", "--to", "gif"], "{}/x.svg: written as GIF (--to gif), though its extension says SVG"),
])
def test_an_option_the_output_ignores_gets_a_one_line_warning(tmp_path, args, warning):
    code, _, err = run("morph", "star", "heart", *[a.format(tmp_path) for a in args], "--frames", "3", "--size", "32x32")
    assert code == 0, err
    assert [line for line in err.splitlines() if "warning" in line] == [f"shapemorph: warning: {warning.format(tmp_path)}"]
    code, _, err = run("morph", "star", "heart", "-o", tmp_path / "b.svg", "--animate", "--frames", "3")
    assert code == 0 and "warning" not in err  # where it applies: nothing to say


def test_a_reader_that_goes_away_ends_the_run_quietly():
    import os

    for args in (["features", "star"], ["match", "star", "heart"]):
        read, write = os.pipe()
        os.close(read)  # the reader has gone before the first byte (``| head`` that has had enough)
        try:
            r = subprocess.run([sys.executable, "-m", "shapemorph.cli", *args], stdout=write, stderr=subprocess.PIPE,
                               text=True)
        finally:
            os.close(write)
        assert (r.returncode, r.stderr) == (141, "")  # as a command stopped by SIGPIPE, without a word


def test_smooth_says_auto_is_a_choice_too():
    code, _, err = run("morph", "star", "heart", "-o", "x.json", "--smooth", "abc")
    assert code == 2
    assert err.splitlines()[-1] == ("shapemorph morph: error: argument --smooth: expected 'auto' or a positive "
                                    "number (a sigma in shape units), got 'abc'")


def test_an_element_counted_from_0_says_that_counting_starts_at_1(tmp_path):
    drawing = write(tmp_path, "d.svg", '<svg xmlns="http://www.w3.org/2000/svg" width="100" height="100">'
                                       '<ellipse cx="30" cy="50" rx="20" ry="28"/></svg>')
    code, _, err = run("morph", f"{drawing}#ellipse:0", "heart", "-o", tmp_path / "x.json")
    assert code == 1
    assert err == (f"shapemorph: error: {drawing}: has no element 'ellipse:0': TAG:N counts from 1, ellipse:1 is "
                   "the first <ellipse>; ids: none\n")
    assert main(["morph", f"{drawing}#ellipse:1", "heart", "-o", str(tmp_path / "x.json"), "-q"]) == 0


def test_the_parser_alone_names_the_command_of_a_misspelled_option(capsys):
    from shapemorph.cli import build_parser

    with pytest.raises(SystemExit) as stop:
        build_parser().parse_args(["morph", "star", "heart", "-o", "x.json", "--frmes", "3"])
    assert stop.value.code == 2
    err = capsys.readouterr().err
    assert err.startswith("usage: shapemorph morph ") and "did you mean --frames" in err

