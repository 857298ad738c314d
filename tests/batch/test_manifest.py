"""Manifests: CSV and JSON Lines, read one row at a time, bad rows reported and the others kept."""

import itertools

import pytest

from shapemorph.batch import Job, RowError, as_job, count_jobs, iter_run, read_manifest
from shapemorph.errors import InputFileError

from .conftest import FAST, pair, rows, write_csv


def test_csv_rows_become_jobs_with_inputs_relative_to_the_manifest(tmp_path):
    (tmp_path / "shapes").mkdir()
    (tmp_path / "shapes" / "a.json").write_text("{}")
    path = tmp_path / "m.csv"
    path.write_text("source,target,output,frames,method\n"
                    "shapes/a.json,/abs/b.json,out/a.gif,12,\n"
                    "\n"
                    "shapes/a.json, shapes/c.json ,b.svg,, linear \n", encoding="utf-8")
    jobs = list(read_manifest(path))
    assert jobs == [
        Job((str(tmp_path / "shapes" / "a.json"), "/abs/b.json"), "out/a.gif", (("frames", "12"),), 2),
        Job((str(tmp_path / "shapes" / "a.json"), str(tmp_path / "shapes" / "c.json")), "b.svg",
            (("method", "linear"),), 4),
    ]
    assert count_jobs(path) == 2


def test_jsonl_rows_keep_their_json_values_and_chains(tmp_path):
    path = tmp_path / "m.jsonl"
    path.write_text('{"source": "a.json", "target": "b.json", "output": "x.json", "frames": 5, "invert": true}\n'
                    '\n'
                    '{"inputs": ["a.json", "b.json", "c.json"], "output": "chain.svg"}\n'
                    'not json\n'
                    '[1, 2]\n'
                    '{"source": "a.json", "output": "y.json"}\n'
                    '{"inputs": ["a.json", "b.json"], "source": "a.json", "output": "z.json"}\n', encoding="utf-8")
    jobs = list(read_manifest(path))
    assert jobs[0] == Job((str(tmp_path / "a.json"), str(tmp_path / "b.json")), "x.json",
                          (("frames", 5), ("invert", True)), 1)
    assert jobs[1].inputs == tuple(str(tmp_path / n) for n in ("a.json", "b.json", "c.json")) and jobs[1].line == 3
    assert [(type(j), j.line) for j in jobs[2:]] == [(RowError, 4), (RowError, 5), (RowError, 6), (RowError, 7)]
    assert "not a JSON object" in jobs[2].message and "not a JSON object" in jobs[3].message
    assert jobs[4].message == "no target given" and jobs[4].output == "y.json"
    assert "either inputs or source and target" in jobs[5].message
    assert count_jobs(path) == 6


def test_bad_csv_rows_are_reported_and_the_rest_read(tmp_path):
    path = tmp_path / "m.csv"
    path.write_text("source,target,output\na.json,b.json,x.json,extra\n,b.json,y.json\na.json,b.json,\n"
                    "a.json,b.json,ok.json\n")
    jobs = list(read_manifest(path))
    assert [j.message for j in jobs[:3]] == ["more fields than the header names", "no source given", "no output given"]
    assert isinstance(jobs[3], Job) and jobs[3].output == "ok.json" and jobs[3].line == 5


def test_a_header_without_the_required_columns_is_refused_at_once(tmp_path):
    path = tmp_path / "m.csv"
    path.write_text("src,target,out\na,b,c\n")
    with pytest.raises(InputFileError, match="lacks source, output"):
        read_manifest(path)  # not only on the first row
    with pytest.raises(InputFileError, match="m.csv"):
        iter_run(path, tmp_path / "out")
    with pytest.raises(InputFileError, match="missing.csv"):
        read_manifest(tmp_path / "missing.csv")


def test_a_manifest_that_cannot_be_opened_is_said_as_for_any_input(tmp_path):
    for name in ("none.csv", "none.jsonl", "none"):
        with pytest.raises(InputFileError) as info:
            read_manifest(tmp_path / name)
        assert str(info.value) == f"{tmp_path / name}: no such file"
    folder = tmp_path / "m.csv"
    folder.mkdir()
    with pytest.raises(InputFileError, match="m.csv: is a folder, expected a file$"):
        read_manifest(folder)


def test_a_dict_is_a_row_and_a_csv_chain_separates_its_keyframes_with_semicolons():
    assert as_job({"source": "/a", "target": "/b", "output": "o.json", "frames": ""}, line=3) == Job(
        ("/a", "/b"), "o.json", (), 3)
    assert as_job({"inputs": "/a;/b; /c", "output": "o.svg"}, line=2).inputs == ("/a", "/b", "/c")
    assert as_job({"inputs": "/a", "output": "o.svg"}, line=2).message == "inputs must be a list of two or more shape files"


def test_the_manifest_is_streamed_a_few_jobs_ahead_of_the_workers(tmp_path):
    src, tgt = pair(FAST[0])
    taken = []

    def endless():
        for i in itertools.count():
            taken.append(i)
            yield {"source": str(src), "target": str(tgt), "output": f"o{i}.json"}

    results = iter_run(endless(), tmp_path / "out", workers=0)
    first = [next(results) for _ in range(3)]
    results.close()
    assert [r.status for r in first] == ["done"] * 3
    assert len(taken) <= 4  # jobs are taken as workers free up, not read ahead


def test_write_csv_helper_round_trips(tmp_path):
    path = write_csv(tmp_path / "m.csv", rows(FAST[:2], frames=3))
    assert [j.options for j in read_manifest(path)] == [(("frames", "3"),)] * 2


def test_an_svg_element_pick_is_taken_relative_to_the_manifest(tmp_path):
    (tmp_path / "art").mkdir()
    (tmp_path / "art" / "two.svg").write_text("<svg/>")
    path = tmp_path / "m.csv"
    path.write_text("source,target,output\nart/two.svg#round,art/two.svg#path:1,o.json\n", encoding="utf-8")
    (job,) = read_manifest(path)
    assert job.inputs == (str(tmp_path / "art" / "two.svg") + "#round", str(tmp_path / "art" / "two.svg") + "#path:1")


def test_a_bundled_shape_is_named_as_itself_unless_a_file_of_that_name_is_beside_the_manifest(tmp_path):
    (tmp_path / "star").mkdir()  # a folder (of PNG frames, say) does not hide the bundled star
    (tmp_path / "heart").write_text("0,0\n1,0\n0,1\n")  # a file does, as a file given by path
    path = tmp_path / "m.csv"
    path.write_text("source,target,output\nstar,heart,o.json\n", encoding="utf-8")
    (job,) = read_manifest(path)
    assert job.inputs == ("star", str(tmp_path / "heart"))


def test_a_file_beside_the_manifest_named_like_a_bundled_shape_is_read_with_a_warning(tmp_path):
    (tmp_path / "heart").write_text("0,0\n2,0\n2,2\n0,2\n")  # a square, not the bundled heart
    (tmp_path / "sq.csv").write_text("0,0\n2,0\n2,2\n0,2\n")
    path = tmp_path / "m.csv"
    path.write_text("source,target,output,from\nheart,sq.csv,a.json,csv\n./heart,sq.csv,b.json,csv\n"
                    "heart,sq.csv,c.json,\n", encoding="utf-8")
    first, explicit, _ = read_manifest(path)
    assert first.notes and "heart" in first.notes[0] and "./heart" in first.notes[0]
    assert explicit.notes == ()  # ./heart names the file: nothing to warn of
    results = {r.output: r for r in iter_run(path, tmp_path / "out", workers=0)}
    assert results["a.json"].status == "done" and results["b.json"].status == "done"
    assert any("not the bundled shape" in w for w in results["a.json"].warnings)
    assert not any("bundled" in w for w in results["b.json"].warnings)
    # Read without a format, the file fails: the note says which file was read, and why not the bundled heart.
    assert results["c.json"].status == "failed" and any("not the bundled shape" in w for w in results["c.json"].warnings)
