"""Lesson files: the bundled lesson is valid and true to its scenes, files round-trip, and every
bad file is refused with one line naming the step and the field."""

import json

import pytest

from dapf.lesson import LessonError, bundled_lessons, dump_lesson, lesson_to_dict, load_lesson, parse_lesson
from dapf_core import plan

GOOD_STEP = {"scenario": "u_trap", "caption": "The classic walk stops in the U."}


def lesson(*steps, **top):
    return json.dumps({"name": "t", "title": "T", "steps": list(steps), **top})


def test_the_bundled_lesson_loads_and_round_trips():
    assert "potential-fields" in bundled_lessons()
    lesson_ = load_lesson("potential-fields")
    assert lesson_.title == "Why potential fields get stuck, and how DAPF escapes"
    assert parse_lesson(dump_lesson(lesson_)) == lesson_
    assert lesson_to_dict(parse_lesson(dump_lesson(lesson_))) == lesson_to_dict(lesson_)


def test_the_bundled_lesson_says_what_its_scenes_show():
    """The captions claim things of the scenes: the classic walk stuck in the U and the L, DAPF
    escaping with one descent, the tight path equal to the optimum in the U. Each claim holds."""
    steps = load_lesson("potential-fields").steps
    for step in steps[:2]:
        plans = plan(step.scenario)
        assert not plans.classic.found and "stuck" in plans.classic.reason and plans.dapf.found
    one_descent = plan(steps[2].scenario, trace=True)
    assert one_descent.dapf.found and one_descent.dapf.stats["local_minima"] >= 1
    assert [t.source for t in one_descent.dapf.traces] == ["start"]  # the paper's story: one descent
    assert one_descent.dapf.traces[0].escapes[0].spill_at is not None  # it fills the basin and spills over
    optimum = plan(steps[6].scenario)
    assert optimum.tight.length == pytest.approx(optimum.vg.length, rel=1e-9)
    dense = plan(steps[-1].scenario)
    assert len(steps[-1].scenario.obstacles) == 200 and all(plans_found for plans_found in
                                                            (dense.dapf.found, dense.tight.found, dense.vg.found))


def test_inline_and_family_scenarios_and_every_optional_field_round_trip():
    inline = {"bounds": [0, 0, 100, 100], "start": [5, 5], "goal": [95, 95], "obstacles": [[[40, 40], [60, 40], [60, 60]]]}
    text = lesson(
        {**GOOD_STEP, "view": "top", "layers": ["surface", "classic"], "params": {"descents": 1, "field": "paper"},
         "replay": {"phase": "prune", "at": 0.25}},
        {"scenario": inline, "caption": "Inline."},
        {"scenario": {"family": "maze", "seed": 4}, "caption": "A maze."},
    )
    parsed = parse_lesson(text)
    assert parsed.steps[0].view == "plan" and parsed.steps[0].replay.at == 0.25
    assert dict(parsed.steps[0].scenario.params) == {"descents": 1, "field": "paper"}
    assert parsed.steps[1].scenario.goal == (95.0, 95.0) and parsed.steps[2].scenario.name.startswith("maze")
    assert parse_lesson(dump_lesson(parsed)) == parsed


@pytest.mark.parametrize("text, where", [
    ("", "file"),
    ("[1, 2]", "file"),
    ('{"name": "t", "steps": [], "x": 1}', "x"),
    (lesson(), "steps"),
    (lesson({"scenario": "u_trap"}), "steps[0]"),
    (lesson(GOOD_STEP, {"scenario": "nope", "caption": "c"}), "steps[1].scenario"),
    (lesson({**GOOD_STEP, "view": "fisheye"}), "steps[0].view"),
    (lesson({**GOOD_STEP, "layers": ["surface", "lasers"]}), "steps[0].layers"),
    (lesson({**GOOD_STEP, "params": {"descents": 3}}), "steps[0].params.descents"),
    (lesson({**GOOD_STEP, "params": {"warp": 1}}), "steps[0].params.warp"),
    (lesson({**GOOD_STEP, "replay": {"phase": "dance"}}), "steps[0].replay"),
    (lesson({**GOOD_STEP, "replay": {"phase": "start", "at": 2}}), "steps[0].replay.at"),
    (lesson({**GOOD_STEP, "caption": "x" * 401}), "steps[0].caption"),
    (lesson({**GOOD_STEP, "caption": "  "}), "steps[0].caption"),
    (lesson({**GOOD_STEP, "colour": "red"}), "steps[0].colour"),
    (lesson({"scenario": {"family": "mystery"}, "caption": "c"}), "steps[0].scenario.family"),
    (lesson({"scenario": {"family": "paper", "n": -1}, "caption": "c"}), "steps[0].scenario.n"),
    (lesson({"scenario": {"bounds": [0, 0, 1, 1], "start": [5, 5], "goal": [0, 0], "obstacles": []}, "caption": "c"}),
     "steps[0].scenario.start"),
    ('{"name": "t", "name": "u", "steps": []}', "file"),
    ('{"name": NaN}', "file"),
])
def test_a_bad_lesson_is_one_line_naming_the_step_and_field(text, where):
    with pytest.raises(LessonError) as info:
        parse_lesson(text, source="bad.json")
    message = str(info.value)
    assert info.value.where == where and message.startswith(f"bad.json: {where}: ") and "\n" not in message


def test_a_missing_lesson_names_the_bundled_ones(tmp_path):
    with pytest.raises(LessonError, match="potential-fields"):
        load_lesson(str(tmp_path / "nothing.json"))
    big = tmp_path / "big.json"
    big.write_bytes(b" " * 4_000_001)
    with pytest.raises(LessonError, match="limit"):
        load_lesson(str(big))
