import json
import math

import pytest
from hypothesis import given, settings, strategies as st

from dapf_core.scenarios.scenario import (
    ScenarioError,
    dump_scenario,
    load_scenario,
    parse_scenario,
    save_scenario,
    scenario_from_dict,
)

from .conftest import STATIC, examples

GOOD = {"name": "t", "bounds": [0, 0, 100, 100], "start": [10, 10], "goal": [90, 90],
        "obstacles": [[[40, 40], [60, 40], [60, 60], [40, 60]]]}


def doc(**changes):
    d = json.loads(json.dumps(GOOD))
    d.update(changes)
    return d


def reject(text_or_doc, *fragments):
    text = text_or_doc if isinstance(text_or_doc, str) else json.dumps(text_or_doc)
    with pytest.raises(ScenarioError) as info:
        parse_scenario(text, source="case.json")
    message = str(info.value)
    assert "\n" not in message and message.startswith("case.json: ")
    for fragment in fragments:
        assert fragment in message, message
    return message


def test_valid_document_loads():
    s = parse_scenario(json.dumps(GOOD), "x.json")
    assert s.start == (10.0, 10.0) and len(s.obstacles) == 1


@pytest.mark.parametrize("text", ["", "   \n", "{", "[1, 2", "nul"])
def test_not_json_or_empty(text):
    reject(text, "file")


def test_bare_nan_and_infinity_rejected():
    reject('{"bounds": [0, 0, NaN, 1], "start": [0,0], "goal": [1,1], "obstacles": []}', "NaN")
    reject('{"bounds": [0, 0, 1, 1], "start": [Infinity, 0], "goal": [1,1], "obstacles": []}', "Infinity")
    reject('{"bounds": [0, 0, 1, 1], "start": [1e400, 0], "goal": [1, 1], "obstacles": []}', "start[0]", "finite")


@pytest.mark.parametrize("field", ["bounds", "start", "goal", "obstacles"])
def test_missing_field(field):
    d = doc()
    del d[field]
    reject(d, field, "missing")


@pytest.mark.parametrize("changes, where", [
    ({"bounds": [0, 0, 100]}, "bounds"),
    ({"bounds": "big"}, "bounds"),
    ({"start": [1, "2"]}, "start[1]"),
    ({"start": [True, 2]}, "start[0]"),
    ({"goal": {"x": 1}}, "goal"),
    ({"obstacles": {"a": 1}}, "obstacles"),
    ({"obstacles": [[[0, 0], [1, 0], "x"]]}, "obstacles[0][2]"),
    ({"name": 5}, "name"),
    ({"colour": "red"}, "colour"),
    ({"params": {"dh": "small"}}, "params.dh"),
    ({"params": {"field": "weird"}}, "params.field"),
    ({"params": {"dh": -1}}, "params.dh"),
])
def test_wrong_types_name_the_field(changes, where):
    reject(doc(**changes), where)


def test_degenerate_polygons():
    reject(doc(obstacles=[[[0, 0], [1, 1], [0, 0]]]), "obstacles[0]", "3 distinct")
    reject(doc(obstacles=[[[0, 0], [1, 1], [2, 2]]]), "obstacles[0]", "zero area")
    reject(doc(obstacles=[[[0, 0], [10, 10], [10, 0], [0, 10]]]), "obstacles[0]", "not simple")


def test_bounds_size_and_endpoints():
    reject(doc(bounds=[0, 0, 0, 10]), "bounds", "positive")
    reject(doc(bounds=[10, 0, 0, 10]), "bounds", "positive")
    reject(doc(start=[-1, 5]), "start", "outside")
    reject(doc(goal=[50, 101]), "goal", "outside")
    reject(doc(start=[50, 50]), "start", "inside obstacle 0")
    # On the edge or a vertex: allowed.
    parse_scenario(json.dumps(doc(start=[40, 50], goal=[60, 60])), "x.json")


def test_endpoint_on_a_seam_between_touching_obstacles_is_inside():
    two = [[[0, 0], [10, 0], [10, 10], [0, 10]], [[10, 0], [20, 0], [20, 10], [10, 10]]]
    reject(doc(obstacles=two, start=[10, 5]), "start", "seam")


def test_endpoint_on_the_bounds_under_a_flush_obstacle_is_refused_and_the_rest_plans():
    """The loader and the planners agree on what is free: a bounds corner (or edge) covered by
    an obstacle lying flush along the bounds has no free space around it."""
    from dapf_core.run.plan import plan
    from dapf_core.scenarios.scenario import Scenario

    corner = [[[0, 0], [10, 0], [10, 10], [0, 10]]]
    reject(doc(obstacles=corner, start=[0, 0]), "start", "flush")
    reject(doc(obstacles=corner, goal=[5, 0]), "goal", "flush")
    s = scenario_from_dict(doc(obstacles=corner, start=[0, 10], goal=[10, 0]))  # the obstacle's free corners
    plans = plan(s)
    assert plans.dapf.found and plans.vg.found
    with pytest.raises(ScenarioError, match="start: .*flush"):
        Scenario("t", (0.0, 0.0, 100.0, 100.0), (50.0, 50.0), (90.0, 90.0),
                 tuple(tuple(map(tuple, r)) for r in corner)).with_endpoint("start", (0.0, 3.0))


def test_file_errors_name_the_file(tmp_path):
    missing = tmp_path / "nope.json"
    with pytest.raises(ScenarioError, match="nope.json: file:"):
        load_scenario(missing)
    empty = tmp_path / "empty.json"
    empty.write_text("")
    with pytest.raises(ScenarioError, match="empty.json: file: empty file"):
        load_scenario(empty)
    binary = tmp_path / "bin.json"
    binary.write_bytes(b"\xff\xfe\x00")
    with pytest.raises(ScenarioError, match="UTF-8"):
        load_scenario(binary)


def test_deep_nesting_is_an_error_not_a_crash():
    reject("[" * 100000 + "]" * 100000, "file")
    reject(doc(start=[[[[[[1]]]]], 2]), "start[0]")


def test_duplicate_keys_rejected():
    reject('{"bounds": [0,0,1,1], "bounds": [0,0,2,2], "start": [0,0], "goal": [1,1], "obstacles": []}', "duplicate")


def test_every_static_scenario_round_trips(tmp_path):
    files = sorted(STATIC.glob("*.json"))
    assert len(files) >= 12
    for path in files:
        s = load_scenario(path)
        out = tmp_path / path.name
        save_scenario(s, out)
        assert load_scenario(out) == s
        assert json.loads(out.read_text()) == json.loads(dump_scenario(s))


coord = st.floats(min_value=-1e4, max_value=1e4, allow_nan=False, allow_infinity=False)


@st.composite
def scenario_docs(draw):
    x0, y0 = draw(coord), draw(coord)
    w, h = draw(st.floats(0.5, 1e4)), draw(st.floats(0.5, 1e4))
    obstacles = []
    for _ in range(draw(st.integers(0, 4))):
        cx, cy = draw(st.floats(x0, x0 + w)), draw(st.floats(y0, y0 + h))
        r = draw(st.floats(0.01, w / 4 + 0.01))
        n = draw(st.integers(3, 7))
        obstacles.append([[cx + r * math.cos(2 * math.pi * k / n), cy + r * math.sin(2 * math.pi * k / n)] for k in range(n)])
    start = [draw(st.floats(x0, x0 + w)), draw(st.floats(y0, y0 + h))]
    goal = [draw(st.floats(x0, x0 + w)), draw(st.floats(y0, y0 + h))]
    return {"name": "h", "bounds": [x0, y0, x0 + w, y0 + h], "start": start, "goal": goal, "obstacles": obstacles}


@settings(max_examples=examples(200), deadline=None)
@given(scenario_docs())
def test_generated_documents_validate_or_fail_cleanly_and_round_trip(d):
    try:
        s = scenario_from_dict(d, "gen")
    except ScenarioError as exc:
        assert "\n" not in str(exc)
        return
    again = parse_scenario(dump_scenario(s), "gen")
    assert again == s
