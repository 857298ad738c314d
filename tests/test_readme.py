"""Every code block of the README runs as written, in a fresh folder, and does what the README says.

The blocks are read from README.md at test time, so an edit that breaks one
fails here.  Each block is known by its section and its number there
(:data:`TESTED` names the test that runs it); the few that cannot run here
are in :data:`NOT_RUN` with the reason, and their runnable part is tested.
A block added to the README without a test fails
:func:`test_every_readme_block_is_run_by_a_test_or_says_why_not`.
"""

from __future__ import annotations

import json
import os
import re
import shlex
import subprocess
import sys
import time
import urllib.request
import zipfile
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"


@dataclass(frozen=True)
class Block:
    section: str  # the heading above the block
    index: int  # its number among the blocks of that section
    lang: str
    text: str


def readme_blocks() -> list[Block]:
    """The fenced code blocks of the README, in order."""
    blocks, section, counts, lang, body = [], "", {}, None, []
    for line in README.read_text(encoding="utf-8").splitlines():
        if lang is None and line.startswith("#"):
            section = line.lstrip("#").strip()
        elif lang is None and line.startswith("```"):
            lang, body = line[3:].strip(), []
        elif lang is not None and line.startswith("```"):
            index = counts.get(section, 0)
            counts[section] = index + 1
            blocks.append(Block(section, index, lang, "\n".join(body) + "\n"))
            lang = None
        elif lang is not None:
            body.append(line)
    return blocks


def block(section: str, index: int = 0) -> Block:
    return next(b for b in readme_blocks() if b.section.startswith(section) and b.index == index)


# Each block: the test that runs it.
TESTED = {
    ("Quick start", 0): "test_quick_start_demo",
    ("Using it", 0): "test_every_using_it_command_runs_as_written_in_a_fresh_folder",
    ("Using it", 1): "test_python_morph_block",
    ("Using it", 2): "test_python_read_and_save_block",
    ("Many morphs: `shapemorph batch`", 0): "test_batch_commands_on_the_manifest_of_the_readme",
    ("Many morphs: `shapemorph batch`", 1): "test_batch_commands_on_the_manifest_of_the_readme",
    ("Many morphs: `shapemorph batch`", 2): "test_batch_from_python",
    ("Lottie", 0): "test_lottie_commands",
    ("Lottie", 1): "test_dotlottie_command",
    ("Notebooks, shapely and the aligned pair", 0): "test_notebook_block",
    ("Notebooks, shapely and the aligned pair", 1): "test_shapely_block",
    ("Notebooks, shapely and the aligned pair", 2): "test_css_blend_of_the_aligned_pair_in_chromium",
    ("Notebooks, shapely and the aligned pair", 3): "test_align_commands",
    ("manim", 0): "test_manim_block",
    ("Pins", 0): "test_pin_commands",
    ("Pins", 1): "test_pins_from_python",
    ("Keyframe chains", 0): "test_chain_commands",
    ("Keyframe chains", 1): "test_chain_from_python",
    ("The studio", 0): "test_studio_starts_and_serves_its_page",
}
# Blocks that are not run here, and why (their runnable part is tested as named).
NOT_RUN = {
    ("Quick start", 1): "the install-and-test command is this suite itself (.ci/run runs it from a clean clone)",
    ("How it compares", 0): "full benchmark runs take many CPU minutes; every script named is smoke-run in its "
                            "--quick mode by tests/benchmarks/test_benchmark_smoke.py "
                            "(test_benchmark_blocks_name_scripts_that_are_smoke_run)",
    ("How it compares", 1): "as above",
}


def test_every_readme_block_is_run_by_a_test_or_says_why_not():
    keys = [(b.section, b.index) for b in readme_blocks()]
    assert len(keys) == len(set(keys))
    assert set(keys) == set(TESTED) | set(NOT_RUN), "a README code block without a test (add it to TESTED)"
    assert not set(TESTED) & set(NOT_RUN)
    assert all(name in globals() and name.startswith("test_") for name in TESTED.values())
    assert len(NOT_RUN) <= 3


# -- running blocks ------------------------------------------------------------------------------
def commands(text: str) -> list[list[str]]:
    """The commands of a shell block, one argv per command (``a && b`` gives two), comments dropped."""
    out = []
    for line in text.splitlines():
        argv = shlex.split(line, comments=True)
        while argv:
            cut = argv.index("&&") if "&&" in argv else len(argv)
            out.append(argv[:cut])
            argv = argv[cut + 1:]
    return out


def environment(**extra: str) -> dict[str, str]:
    """The environment of a command: the shapemorph under test first on the path, whatever the folder."""
    import shapemorph

    here = str(Path(shapemorph.__file__).resolve().parents[1])
    return dict(os.environ, PYTHONPATH=os.pathsep.join([here, os.environ.get("PYTHONPATH", "")]), **extra)


def run(argv: list[str], cwd: Path, timeout: float = 300) -> subprocess.CompletedProcess:
    """One command of a block; ``shapemorph`` and ``python`` are those under test."""
    head = {"shapemorph": [sys.executable, "-m", "shapemorph.cli"], "python": [sys.executable]}[argv[0]]
    proc = subprocess.run([*head, *argv[1:]], cwd=cwd, capture_output=True, text=True, timeout=timeout,
                          env=environment())
    assert proc.returncode == 0, (argv, proc.stderr[-3000:])
    return proc


def run_block(text: str, cwd: Path) -> list[tuple[list[str], subprocess.CompletedProcess]]:
    """Every command of a shell block, in order, each output checked by :func:`check_output`."""
    done = []
    for argv in commands(text):
        proc = run(argv, cwd)
        for flag in ("-o", "--figure"):
            if flag in argv and argv[0] == "shapemorph" and argv[1] != "batch":
                check_output(cwd / argv[argv.index(flag) + 1], argv)
        done.append((argv, proc))
    return done


def option(argv: list[str], name: str) -> str | None:
    return argv[argv.index(name) + 1] if name in argv else None


def check_output(path: Path, argv: list[str]) -> None:
    """A written output exists and parses as its format says, with the frames asked for."""
    from PIL import Image

    frames = option(argv, "--frames")
    if str(path).endswith("/") or path.is_dir():
        pngs = sorted(path.glob("frame_*.png"))
        assert pngs and all(Image.open(p).size for p in pngs)
        if frames:
            assert len(pngs) == int(frames)
        return
    assert path.stat().st_size > 0, path
    name = path.name
    if name.endswith(".lottie.json"):
        anim = json.loads(path.read_text())
        assert anim["layers"] and anim["fr"] > 0
    elif name.endswith(".lottie"):  # dotLottie: the animation its manifest names
        with zipfile.ZipFile(path) as zf:
            (entry,) = json.loads(zf.read("manifest.json"))["animations"]
            anim = json.loads(zf.read(f"animations/{entry['id']}.json"))
        assert anim["layers"] and anim["fr"] > 0
    elif name.endswith(".json"):
        data = json.loads(path.read_text())
        if "frames" in data:
            counts = {sum(len(c) for c in f["contours"]) for f in data["frames"]}
            assert len(counts) == 1 and data["frames"][0]["t"] == 0.0 and data["frames"][-1]["t"] == 1.0
            if frames:
                assert len(data["frames"]) == int(frames)
    elif name.endswith(".svg"):
        assert ET.parse(path).getroot().tag.endswith("svg")
    elif name.endswith((".gif", ".png", ".apng")):
        with Image.open(path) as im:
            im.load()
            if name.endswith(".gif"):
                assert im.n_frames > 2
                fps = option(argv, "--fps")
                if fps:
                    assert im.info["duration"] == pytest.approx(1000 / float(fps), abs=10)
    elif name.endswith(".html"):
        text = path.read_text()
        assert "<html" in text.lower() and "<script src=" not in text  # self-contained
    else:
        raise AssertionError(f"no check for {path}")


def exec_block(text: str, cwd: Path, monkeypatch) -> dict:
    """Run a Python block in ``cwd`` and return its variables."""
    monkeypatch.chdir(cwd)
    namespace: dict = {"__name__": "__readme__"}
    exec(compile(text, "README.md", "exec"), namespace)  # noqa: S102 - the README's own code
    return namespace


# -- the blocks ------------------------------------------------------------------------------------
def test_quick_start_demo(tmp_path):
    steps = commands(block("Quick start").text)
    assert steps[0][:2] == ["pip", "install"]  # the package under test is installed already
    [(argv, proc)] = run_block(" ".join(steps[1]), tmp_path)
    assert proc.stdout.strip() == "wrote shapemorph-demo.svg"  # as the README shows it: from the folder it ran in
    assert ET.parse(tmp_path / "shapemorph-demo.svg").getroot().tag.endswith("svg")


def _using_it_commands() -> list[str]:
    return [" ".join(argv) for argv in commands(block("Using it").text)]


def test_the_using_it_block_lists_the_main_commands():
    found = _using_it_commands()
    assert len(found) >= 8
    assert {c.split()[1] for c in found} >= {"morph", "align", "match", "features"}


@pytest.mark.parametrize("command", _using_it_commands())
def test_every_using_it_command_runs_as_written_in_a_fresh_folder(command, tmp_path):
    # The font example needs DejaVu Sans installed (Debian: fonts-dejavu-core; .ci/run installs it).
    [(argv, proc)] = run_block(command, tmp_path)
    if "--report" in argv:
        assert "spin" in proc.stderr and "folded triangles" in proc.stderr  # the in-between measures


def test_python_morph_block(tmp_path, monkeypatch):
    ns = exec_block(block("Using it", 1).text, tmp_path, monkeypatch)
    m, frames = ns["m"], ns["frames"]
    assert frames.shape == (30, m(0.0).shape[0], 2)
    np.testing.assert_allclose(frames[15], m(np.linspace(0, 1, 30)[15]))
    pairs = np.asarray(m.pairs)
    assert pairs.ndim == 2 and pairs.shape[1] == 2
    assert pairs[:, 0].max() < len(ns["source_points"]) and pairs[:, 1].max() < len(ns["target_points"])
    assert len(m.frame_polygons([0.5])) == 1


def test_python_read_and_save_block(tmp_path, monkeypatch):
    from matplotlib.figure import Figure
    from PIL import Image

    ns = exec_block(block("Using it", 2).text, tmp_path, monkeypatch)
    with Image.open(tmp_path / "star-heart.gif") as im:
        assert im.size == (256, 256) and im.n_frames == 40
    anim = json.loads((tmp_path / "star-heart.lottie.json").read_text())
    assert anim["fr"] == 30 and anim["op"] - anim["ip"] == pytest.approx(60)
    assert len(sorted((tmp_path / "frames").glob("frame_*.png"))) == 12
    assert isinstance(ns["fig"], Figure)


def test_batch_commands_on_the_manifest_of_the_readme(tmp_path):
    import csv

    (tmp_path / "manifest.csv").write_text(block("Many morphs", 0).text)  # the README calls it manifest.csv
    rows = list(csv.DictReader(open(tmp_path / "manifest.csv")))
    steps = commands(block("Many morphs", 1).text)
    assert [s[:2] for s in steps] == [["shapemorph", "batch"]] * 4
    for argv in steps:
        if "--scheduler" in argv:
            # The README's address is a cluster's; the runnable part: the same command on a local scheduler.
            argv = argv.copy()
            argv[argv.index("--scheduler") + 1] = _local_scheduler(tmp_path)
        proc = run(argv, tmp_path)
        assert "2 done" in proc.stderr or "2 skipped" in proc.stderr or "up to date" in proc.stderr, proc.stderr
        for row in rows:
            check_output(tmp_path / "out" / row["output"], ["--frames", row["frames"]] if row["frames"] else [])
    report = list(csv.DictReader(open(tmp_path / "out" / "batch-report.csv")))
    assert len(report) == 2 and {r["status"] for r in report} == {"done"}  # the last run, --force, redid both


def _local_scheduler(tmp_path: Path) -> str:
    import distributed  # noqa: F401 - the test extra holds it (shapemorph[dask])
    scheduler_file = tmp_path / "scheduler.json"
    procs = [subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1",
                               "--port", "0", "--dashboard-address", ":0", "--scheduler-file", str(scheduler_file)],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=environment())]
    _CLEANUP.extend(procs)
    deadline = time.monotonic() + 60
    while not scheduler_file.exists() and time.monotonic() < deadline:
        time.sleep(0.2)
    address = json.loads(scheduler_file.read_text())["address"]
    _CLEANUP.append(subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_worker", address, "--nthreads", "1",
                                      "--nworkers", "1", "--no-dashboard"],
                                     stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=environment()))
    return address


_CLEANUP: list[subprocess.Popen] = []


@pytest.fixture(autouse=True)
def _stop_started_processes():
    yield
    while _CLEANUP:
        proc = _CLEANUP.pop()
        proc.terminate()
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            proc.kill()


def test_batch_from_python(tmp_path, monkeypatch):
    import distributed  # noqa: F401 - the test extra holds it (shapemorph[dask])
    (tmp_path / "manifest.csv").write_text(block("Many morphs", 0).text)
    ns = exec_block(block("Many morphs", 2).text, tmp_path, monkeypatch)
    try:
        assert [r.status for r in ns["results"]] == ["done"]
        assert ns["r"].status in ("done", "skipped")
        from PIL import Image

        with Image.open(tmp_path / "out" / "ab.gif") as im:
            assert im.n_frames == 30
        assert (tmp_path / "out" / "star-heart.gif").is_file() and (tmp_path / "out" / "arms" / "frames").is_dir()
    finally:
        ns["client"].close()


def test_lottie_commands(tmp_path):
    done = run_block(block("Lottie").text, tmp_path)
    sized = json.loads((tmp_path / done[0][0][done[0][0].index("-o") + 1]).read_text())
    assert (sized["w"], sized["h"], sized["fr"]) == (512, 512, 30) and sized["op"] - sized["ip"] == pytest.approx(60)
    assert len(sized["layers"]) == 2  # the shape and its background
    clear = json.loads((tmp_path / done[1][0][done[1][0].index("-o") + 1]).read_text())
    assert len(clear["layers"]) == 1


def test_dotlottie_command(tmp_path):
    [(argv, _)] = run_block(block("Lottie", 1).text, tmp_path)
    out = tmp_path / argv[argv.index("-o") + 1]
    with zipfile.ZipFile(out) as zf:
        anim = json.loads(zf.read("animations/shapemorph.json"))
    assert anim["fr"] == 30 and anim["op"] - anim["ip"] == 60  # --fps 30 --duration 2


def test_manim_block(tmp_path, monkeypatch, missing):
    """The manim scene of the README, rendered at manim's lowest quality: the morph, a second's wait, "OB"."""
    try:
        import av
        import manim
    except ImportError:
        missing("manim is not installed (Debian: libpango1.0-dev libcairo2-dev pkg-config, "
                "then pip install '.[manim]')")
    text = block("manim").text
    assert text.startswith("# letters.py; render with:  manim -ql letters.py Letters")
    ns = exec_block(text, tmp_path, monkeypatch)
    with manim.tempconfig({"quality": "low_quality", "media_dir": str(tmp_path), "disable_caching": True,
                           "verbosity": "ERROR", "progress_bar": "none"}):
        scene = ns["Letters"]()
        scene.render()
        with av.open(str(scene.renderer.file_writer.movie_file_path)) as movie:
            frames = [f.to_ndarray(format="rgb24") for f in movie.decode(video=0)]
    assert len(frames) == 2 * 15 + 15  # two seconds of morph and one of waiting, at 15 frames a second
    yellow = np.array(manim.YELLOW.to_rgb()) * 255
    last = frames[-1].reshape(-1, 3).astype(float)
    assert (np.abs(last - yellow).max(axis=1) < 40).sum() > 2_000  # "OB", in yellow, at the end


def test_notebook_block(tmp_path, monkeypatch):
    text = block("Notebooks", 0).text
    ns = exec_block(text, tmp_path, monkeypatch)
    html = ns["m"]._repr_html_()
    assert "<iframe" in html and "sandbox" in html
    shown = ns["player"](ns["m"], frames=80, size=(480, 320), fill="tomato")._repr_html_()
    assert "<iframe" in shown and "480" in shown
    assert "<svg" in ns["shapemorph"].read("heart")._repr_svg_()
    # The block's last lines are the values a notebook shows.
    assert re.search(r"^m\s+#", text, re.M) and re.search(r'^shapemorph\.read\("heart"\)', text, re.M)


def test_shapely_block(tmp_path, monkeypatch):
    ns = exec_block(block("Notebooks", 1).text, tmp_path, monkeypatch)
    middle = ns["middle"]
    assert middle.geom_type == "Polygon" and len(middle.interiors) == 1 and middle.is_valid
    assert 12 < middle.area < 14  # between the two ends' 12 and 14
    assert ns["geojson"]["type"] == "Polygon" and len(ns["geojson"]["coordinates"]) == 2


def test_align_commands(tmp_path):
    run_block(block("Notebooks", 3).text, tmp_path)
    svg = ET.parse(tmp_path / "aligned.svg").getroot()
    paths = {p.get("id"): p.get("d") for p in svg.iter() if p.tag.endswith("path")}
    letters = {k: re.sub(r"[^A-Za-z]", "", d) for k, d in paths.items()}
    assert letters["source-0"] == letters["target-0"]  # the same commands
    data = json.loads((tmp_path / "aligned.json").read_text())
    assert json.dumps(data)  # parsed; the pair has common vertex counts
    src, dst = (np.asarray(c) for c in _first_contours(data))
    assert src.shape == dst.shape


def _first_contours(data: dict) -> tuple:
    found = []
    for key in ("source", "target"):
        value = data[key]
        found.append(value["contours"][0] if isinstance(value, dict) else value[0])
    return tuple(found)


def test_css_blend_of_the_aligned_pair_in_chromium(tmp_path, chromium_page):
    run(["shapemorph", "align", "star", "heart", "-o", "aligned.svg"], tmp_path)
    svg = (tmp_path / "aligned.svg").read_text()
    target_d = next(p.get("d") for p in ET.fromstring(svg).iter() if p.get("id") == "target-0")
    css = block("Notebooks", 2).text
    assert css.count("…the d of #target-0…") == 1
    css = css.replace("…the d of #target-0…", target_d)
    page = chromium_page
    page.set_content(f"<html><head><style>{css}</style></head><body>{svg.split('?>', 1)[-1]}</body></html>")

    def numbers() -> np.ndarray:
        d = page.eval_on_selector("#source-0", "e => getComputedStyle(e).d")
        return np.array([float(v) for v in re.findall(r"-?\d+(?:\.\d+)?(?:e-?\d+)?", d)])

    target = np.array([float(v) for v in re.findall(r"-?\d+(?:\.\d+)?(?:e-?\d+)?", target_d)])
    start = numbers()
    assert start.shape == target.shape and not np.allclose(start, target)
    page.hover("#source-0")
    page.wait_for_timeout(400)
    middle = numbers()
    assert not np.allclose(middle, start) and not np.allclose(middle, target)  # blending, vertex by vertex
    page.wait_for_timeout(1000)
    np.testing.assert_allclose(numbers(), target, atol=1e-3)


def test_pin_commands(tmp_path):
    run_block(block("Pins").text, tmp_path)
    pins = json.loads((tmp_path / "pinned.json").read_text())["pins"]
    assert len(pins) == 1
    row = pins[0]["row"]
    frames = json.loads((tmp_path / "pinned.json").read_text())["frames"]
    first = np.concatenate([np.asarray(c) for c in frames[0]["contours"]])[row]
    last = np.concatenate([np.asarray(c) for c in frames[-1]["contours"]])[row]
    assert np.hypot(*(first - [0, 1])) < 0.05 and np.hypot(*(last - [0, -0.9])) < 0.2


def test_pins_from_python(tmp_path, monkeypatch):
    ns = exec_block(block("Pins", 1).text, tmp_path, monkeypatch)
    m, row = ns["m"], ns["row"]
    pin = m.pins[0]
    assert pin.given_source == (0, 1) and pin.given_target == (0, -0.9)
    np.testing.assert_array_equal(m.frames([0.0, 1.0])[:, row], [pin.source, pin.target])  # snapped onto the outlines
    assert np.hypot(*np.subtract(pin.target, pin.given_target)) < 0.1


def test_chain_commands(tmp_path):
    from PIL import Image

    run_block(block("Keyframe chains").text, tmp_path)
    assert "<animate" in (tmp_path / "wave.svg").read_text()
    with Image.open(tmp_path / "wave.gif") as im:
        im.seek(0)
        first = np.asarray(im.convert("L"))
        im.seek(im.n_frames - 1)
        last = np.asarray(im.convert("L"))
    np.testing.assert_array_equal(first, last)  # arms down, up, and down again


def test_chain_from_python(tmp_path, monkeypatch):
    ns = exec_block(block("Keyframe chains", 1).text, tmp_path, monkeypatch)
    chain, b = ns["chain"], ns["b"]
    assert ns["frames"].shape[0] == 60
    key = chain.frames([0.4])[0]
    # Every vertex of b is a vertex of the frame at its key time.
    gap = np.min(np.hypot(*(b.contours[0][:, None, :] - key[None, :, :]).transpose(2, 0, 1)), axis=1)
    assert gap.max() < 1e-9
    assert "<animate" in (tmp_path / "wave.svg").read_text()


def test_studio_starts_and_serves_its_page(tmp_path):
    [argv] = commands(block("The studio").text)
    env = environment(BROWSER="true")  # the browser it opens: a no-op here
    head = [sys.executable, "-m", "shapemorph.cli"]
    proc = subprocess.Popen([*head, *argv[1:]], cwd=tmp_path, env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    _CLEANUP.append(proc)
    line = proc.stdout.readline()
    url = re.search(r"http://127\.0\.0\.1:\d+/\S*", line).group(0)
    page = urllib.request.urlopen(url, timeout=30).read().decode()
    assert "<html" in page.lower()


def test_benchmark_blocks_name_scripts_that_are_smoke_run():
    smoke = (ROOT / "tests" / "benchmarks" / "test_benchmark_smoke.py").read_text()
    scripts = [argv[1] for b in ("How it compares",) for k in (0, 1) for argv in commands(block(b, k).text)
               if argv[0] == "python"]
    assert len(scripts) == 6
    for script in scripts:
        assert (ROOT / script).is_file() and f'"{Path(script).name}"' in smoke, script


def test_bundled_examples_are_read_by_name_and_a_file_of_that_name_comes_first(tmp_path, monkeypatch):
    import shapemorph

    monkeypatch.chdir(tmp_path)
    np.testing.assert_array_equal(shapemorph.read("star").contours[0], shapemorph.read(
        shapemorph.examples.example_path("star")).contours[0])
    (tmp_path / "star").write_text(json.dumps({"contours": [[[0, 0], [1, 0], [0, 1]]]}))
    assert shapemorph.read("star", fmt="json").n_vertices == 3  # the file in the folder, not the bundled star
