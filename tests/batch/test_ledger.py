"""The records that let a rerun skip what is done: full records, and start records of interrupted jobs."""

import os
import time

from shapemorph.batch import Job
from shapemorph.batch.ledger import input_stats, is_up_to_date, record_done, record_start
from shapemorph.batch.tasks import plan


def _task(tmp_path, output="o.json", frames="5"):
    (tmp_path / "a.json").write_text("a")
    (tmp_path / "b.json").write_text("b")
    return plan(Job((str(tmp_path / "a.json"), str(tmp_path / "b.json")), output, (("frames", frames),)),
                str(tmp_path / "out"), "1")


def _write(path, text="x"):
    path = str(path).rstrip("/")
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as f:
        f.write(text)


def test_a_full_record_holds_while_inputs_and_outputs_stay_as_recorded(tmp_path):
    task = _task(tmp_path)
    inputs = input_stats(task)
    assert not is_up_to_date(task, inputs)
    _write(task.outputs[0])
    assert record_done(task, inputs) and is_up_to_date(task, inputs)
    assert not is_up_to_date(_task(tmp_path, frames="6"), inputs)  # other options: another key
    _write(task.outputs[0], "changed by hand")
    assert not is_up_to_date(task, inputs)
    (tmp_path / "a.json").write_text("a, edited")
    assert input_stats(task) != inputs


def test_a_start_record_counts_only_an_output_put_in_place_after_it(tmp_path):
    task = _task(tmp_path)
    inputs = input_stats(task)
    _write(task.outputs[0], "from an earlier run")
    time.sleep(0.01)
    record_start(task, inputs)  # then interrupted before the output was replaced
    assert not is_up_to_date(task, inputs)
    time.sleep(0.01)
    _write(task.outputs[0], "put in place after the start")  # then interrupted before record_done
    assert is_up_to_date(task, inputs)
    assert not is_up_to_date(task, [[1, 1], [1, 1]])


def test_a_folder_of_frames_needs_the_full_record(tmp_path):
    task = _task(tmp_path, output="frames/")
    inputs = input_stats(task)
    record_start(task, inputs)
    time.sleep(0.01)
    os.makedirs(task.outputs[0])
    assert not is_up_to_date(task, inputs)
    assert record_done(task, inputs) and is_up_to_date(task, inputs)


def test_an_svg_element_pick_is_out_of_date_when_its_file_changes(tmp_path):
    svg = tmp_path / "two.svg"
    svg.write_text("<svg/>")
    task = plan(Job((f"{svg}#round", f"{svg}#square"), "o.json", ()), str(tmp_path / "out"), "1")
    inputs = input_stats(task)
    assert inputs[0] is not None and inputs[0] == inputs[1]
    time.sleep(0.01)
    svg.write_text("<svg>edited</svg>")
    assert input_stats(task) != inputs
