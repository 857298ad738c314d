"""Manifest columns become keyword arguments of read, morph and save; bad ones are refused by name."""

import pytest

from shapemorph.batch import Job, JobError
from shapemorph.batch.options import settings
from shapemorph.batch.tasks import plan
from shapemorph.io import RenderOptions


def test_columns_go_to_the_call_that_takes_them_with_text_converted():
    s = settings([("from", "svg"), ("threshold", "0.4"), ("invert", "yes"), ("max-vertices", "5000"),
                  ("open", "true"), ("method", "linear"), ("size_correction", "0"), ("alpha-max", "150"),
                  ("dmin", "0.02"), ("weights", "1,0.5,0"), ("smooth", "auto"), ("contour-pairs", "0:1,1:-1"),
                  ("frames", "7"), ("to", "gif"), ("animate", "false"), ("easing", "ease-in-out"),
                  ("size", "64x48"), ("fps", "10"), ("fill", "#ff0000"), ("stroke-width", "2")])
    assert s.read == {"fmt": "svg", "threshold": 0.4, "invert": True, "max_vertices": 5000}
    assert s.open is True
    assert s.morph == {"method": "linear", "size_correction": 0.0, "alpha_max_deg": 150.0, "d_min_rel": 0.02,
                       "weights": (1.0, 0.5, 0.0), "smooth": "auto", "contour_pairs": ((0, 1), (1, -1))}
    assert s.save == {"frames": 7, "fmt": "gif", "animate": False, "easing": "ease-in-out",
                      "options": RenderOptions(size=(64, 48), fps=10.0, fill="#ff0000", stroke_width=2.0)}


def test_json_values_are_taken_as_they_are():
    s = settings([("frames", 5), ("invert", True), ("weights", [1, 0, 0]), ("size", [32, 32]),
                  ("contour_pairs", [[0, 0], [1, 2]]), ("smooth", 0.5)])
    assert s.save["frames"] == 5 and s.read["invert"] is True and s.morph["weights"] == (1.0, 0.0, 0.0)
    assert s.save["options"].size == (32, 32) and s.morph["contour_pairs"] == ((0, 0), (1, 2))
    assert s.morph["smooth"] == 0.5


def test_any_keyword_of_morph_or_its_matching_options_passes_by_its_own_name():
    s = settings([("link_weight", "0.5"), ("matcher", "paper"), ("skip_cost", "0.3"), ("max-feature-rel", "null")])
    assert s.morph == {"link_weight": 0.5, "matcher": "paper", "skip_cost": 0.3, "max_feature_rel": None}


def test_the_mirror_switch_reads_like_the_command_lines_either_way():
    assert settings([("no-mirror", "yes")]).morph == {"mirror": False}
    assert settings([("no-mirror", "no")]).morph == {"mirror": True}
    assert settings([("mirror", "off")]).morph == {"mirror": False}
    assert settings([("no-mirror", True)]).morph == {"mirror": False}
    assert settings([("no-tangent-warp", "yes")]).morph == {"tangent_warp": False}
    assert settings([("tangent-warp", "off")]).morph == {"tangent_warp": False}


@pytest.mark.parametrize("column, value, words", [
    ("colour", "red", "no option --colour"),
    ("figure", "f.png", "not an option of batch jobs"),
    ("frames", "many", "expected a number"),
    ("frames", "2.5", "expected a whole number"),
    ("invert", "maybe", "expected true or false"),
    ("size", "64", "expected WIDTHxHEIGHT"),
    ("contour-pairs", "0-1", "contour index pairs"),
    ("fps", "-3", "fps must be a positive number"),
])
def test_a_bad_column_is_refused_naming_it(column, value, words):
    with pytest.raises(JobError) as info:
        settings([(column, value)])
    assert words in str(info.value) and "\n" not in str(info.value)
    if column != "fps":
        assert repr(column) in str(info.value)


def test_one_option_given_twice_is_refused():
    with pytest.raises(JobError, match="given twice"):
        settings([("size-correction", "0.1"), ("size_correction", "0.2")])


def test_pins_in_text_and_json_read_alike_and_go_to_their_segment_of_a_chain():
    text, data = settings([("pin", "0,0:1,1; 2,3:4,5")]), settings([("pin", [[[0, 0], [1, 1]], [[2, 3], [4, 5]]])])
    assert text.morph["pins"] == data.morph["pins"] == (((0.0, 0.0), (1.0, 1.0)), ((2.0, 3.0), (4.0, 5.0)))
    chain = settings([("pin", "1@0,0:1,1 0,0:2,2 0@3,3:4,4")], keys=3)
    assert chain.morph["pins"] == {0: (((0.0, 0.0), (2.0, 2.0)), ((3.0, 3.0), (4.0, 4.0))), 1: (((0.0, 0.0), (1.0, 1.0)),)}
    for options, keys, words in (([("pin", "1@0,0:1,1")], 2, "needs a chain"), ([("pin", "2@0,0:1,1")], 3, "segment 2"),
                                 ([("pin", "0,0")], 2, "X0,Y0:X1,Y1")):
        with pytest.raises(JobError, match=words) as info:
            settings(options, keys=keys)
        assert "column 'pin'" in str(info.value)


def test_chain_options_go_to_sequence_and_pair_options_stay_with_pairs():
    assert settings([("key-times", "0,0.3,1"), ("timing", "hold")], keys=3).morph == {
        "key_times": (0.0, 0.3, 1.0), "timing": "hold"}
    with pytest.raises(JobError, match="'key-times': needs a chain of three or more inputs"):
        settings([("key-times", "0,1")])
    with pytest.raises(JobError, match="'contour-pairs': is for two inputs, not a chain"):
        settings([("contour-pairs", "0:0")], keys=3)


def test_the_key_changes_with_what_shapes_the_output_and_only_with_that(tmp_path):
    job = Job(("a.json", "b.json"), "x.json", (("frames", "5"),))
    key = plan(job, str(tmp_path), "1.0").key
    assert plan(job, str(tmp_path / "elsewhere"), "1.0").key == key  # the folder may move
    assert plan(Job(("a.json", "b.json"), "x.json", (("frames", 5),)), str(tmp_path), "1.0").key == key
    for other in (Job(("a.json", "b.json"), "x.json", (("frames", "6"),)), Job(("a.json", "c.json"), "x.json"),
                  Job(("a.json", "b.json"), "y.json", (("frames", "5"),))):
        assert plan(other, str(tmp_path), "1.0").key != key
    assert plan(job, str(tmp_path), "1.1").key != key


@pytest.mark.parametrize("output", ["/abs.json", "../up.json", ".", ".shapemorph-batch/x.json", "batch-report.csv"])
def test_outputs_must_stay_inside_the_folder(tmp_path, output):
    with pytest.raises(JobError, match="output"):
        plan(Job(("a.json", "b.json"), output), str(tmp_path))
