"""Hostile input and limits: the loader only returns a Scenario or raises a one-line ScenarioError;
planners stay within their limits and say so."""

import copy
import json
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from dapf_core.run.plan import plan
from dapf_core.run.planners import PLANNER_NAMES
from dapf_core.scenarios.params import FieldParams, ParameterError
from dapf_core.scenarios.random import random_scenario
from dapf_core.scenarios.scenario import (
    MAX_FILE_BYTES,
    MAX_OBSTACLES,
    MAX_VERTICES,
    Scenario,
    ScenarioError,
    dump_scenario,
    load_scenario,
    parse_scenario,
    scenario_from_dict,
)

from .conftest import STATIC, assert_path_valid, complete_planners, examples

VALID = [json.loads((STATIC / f"{name}.json").read_text()) for name in ("u_trap", "touching_obstacles", "empty", "maze")]

junk = st.recursive(
    st.none() | st.booleans() | st.integers(-(10**30), 10**30) | st.floats(allow_nan=True, allow_infinity=True)
    | st.text(max_size=8) | st.sampled_from([1e308, -1e308, 5e-324, 10**400, "NaN", [], {}, [[]], [[[]]]]),
    lambda children: st.lists(children, max_size=5) | st.dictionaries(st.text(max_size=6), children, max_size=5),
    max_leaves=30,
)


def check_loader(text):
    """The one contract: a valid Scenario or a one-line ScenarioError, nothing else."""
    try:
        s = parse_scenario(text, "fuzz")
    except ScenarioError as exc:
        message = str(exc)
        assert message.startswith("fuzz: ") and "\n" not in message and len(message) < 400
        return None
    assert isinstance(s, Scenario)
    x0, y0, x1, y1 = s.bounds
    assert x0 < x1 and y0 < y1 and all(math.isfinite(v) for v in s.bounds)
    assert x0 <= s.start[0] <= x1 and y0 <= s.start[1] <= y1
    assert len(s.obstacles) <= MAX_OBSTACLES and sum(map(len, s.obstacles)) <= MAX_VERTICES
    return s


def paths_into(doc, prefix=()):
    """Every path to a value inside a JSON document."""
    yield prefix
    if isinstance(doc, dict):
        for k, v in doc.items():
            yield from paths_into(v, prefix + (k,))
    elif isinstance(doc, list):
        for k, v in enumerate(doc):
            yield from paths_into(v, prefix + (k,))


@st.composite
def mutated_documents(draw):
    def fresh_junk():  # copies: sampled lists are shared between examples and must not be mutated
        return copy.deepcopy(draw(junk))

    doc = copy.deepcopy(draw(st.sampled_from(VALID)))
    for _ in range(draw(st.integers(1, 3))):
        paths = list(paths_into(doc))
        where = draw(st.sampled_from(paths))
        action = draw(st.sampled_from(["replace", "delete", "add", "nest", "scale"]))
        if not where:
            doc = fresh_junk() if action == "replace" else doc
            continue
        parent = doc
        for key in where[:-1]:
            parent = parent[key]
        key = where[-1]
        if action == "replace":
            parent[key] = fresh_junk()
        elif action == "delete":
            del parent[key]
        elif action == "add" and isinstance(parent, dict):
            parent[draw(st.text(max_size=6))] = fresh_junk()
        elif action == "add" and isinstance(parent, list):
            parent.insert(key, fresh_junk())
        elif action == "nest":
            parent[key] = [parent[key]]
        elif action == "scale" and isinstance(parent[key], (int, float)) and not isinstance(parent[key], bool):
            parent[key] = parent[key] * draw(st.sampled_from([0, -1, 1e-12, 1e12, 1e300, math.nan, math.inf]))
    return doc


@settings(max_examples=examples(2500), deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(mutated_documents())
def test_fuzz_mutated_documents_only_validate_or_fail_cleanly(doc):
    text = json.dumps(doc, allow_nan=True)
    s = check_loader(text)
    if s is not None:  # whatever was accepted round-trips exactly
        assert parse_scenario(dump_scenario(s), "fuzz") == s


@settings(max_examples=examples(1500), deadline=None)
@given(junk)
def test_fuzz_random_documents_only_validate_or_fail_cleanly(doc):
    check_loader(json.dumps(doc, allow_nan=True))


@settings(max_examples=examples(800), deadline=None)
@given(st.binary(max_size=300) | st.text(max_size=300))
def test_fuzz_random_bytes_only_validate_or_fail_cleanly(data):
    check_loader(data)


@pytest.mark.parametrize("text, fragment", [
    ("[" * 100_000 + "]" * 100_000, "nested too deeply"),
    ('{"bounds": ' + "[" * 5000 + "]" * 5000 + "}", "nested too deeply|bounds"),
    (" " * (MAX_FILE_BYTES + 1), "exceed the limit"),
    (b"\xff\xfe{}", "not UTF-8"),
    ('{"bounds": [0, 0, 1, 1], "start": [0, 0], "goal": [1, 1], "obstacles": [], "bad\\nkey": 1}', r"bad\\nkey: unknown field"),
    ('{"bounds": [0, 0, 1, 1], "start": [0, 0], "goal": [1, 1], "obstacles": [], "' + "k" * 5000 + '": 1}',
     r"k\.\.\.: unknown field"),
    ('{"bounds": [0, 0, 1e999, 1], "start": [0, 0], "goal": [1, 1], "obstacles": []}', "bounds"),
    ('{"bounds": [0, 0, ' + "9" * 400 + ', 1], "start": [0, 0], "goal": [1, 1], "obstacles": []}', "bounds"),
])
def test_hostile_files_fail_with_one_line(text, fragment):
    with pytest.raises(ScenarioError, match=fragment) as info:
        parse_scenario(text, "hostile")
    assert "\n" not in str(info.value)


def test_limits_on_obstacles_and_vertices_are_enforced():
    square = [[0, 0], [1, 0], [1, 1], [0, 1]]
    base = {"bounds": [0, 0, 10, 10], "start": [5, 5], "goal": [6, 6]}
    with pytest.raises(ScenarioError, match="obstacles: 2001 obstacles exceed the limit 2000"):
        scenario_from_dict({**base, "obstacles": [square] * (MAX_OBSTACLES + 1)})
    ring = [[math.cos(t), math.sin(t)] for t in np.linspace(0, 2 * math.pi, MAX_VERTICES + 1, endpoint=False)]
    with pytest.raises(ScenarioError, match="vertices exceed the limit"):
        scenario_from_dict({**base, "obstacles": [ring]})


def test_huge_bounds_coarsen_the_grid_with_a_notice_instead_of_allocating_it():
    doc = {"bounds": [0, 0, 1e6, 1e6], "start": [1e4, 1e4], "goal": [9.9e5, 9.9e5],
           "obstacles": [[[4e5, 4e5], [6e5, 4e5], [6e5, 6e5], [4e5, 6e5]]]}
    s = scenario_from_dict(doc)
    plans = plan(s, FieldParams(max_cells=200_000, dh=1.0))  # 1e12 nodes asked for
    used = plans.dapf.stats["params"]
    assert used["grid"][0] * used["grid"][1] <= 200_000 * 1.01
    assert "cell cap" in used["dh_rule"]
    assert_path_valid(s, plans.tight.path)


def test_time_limit_stops_every_planner_with_a_clear_answer():
    s = random_scenario(200, 11)
    plans = plan(s, time_limit=1e-4)
    for key in PLANNER_NAMES:
        r = getattr(plans, key)
        assert not r.found and r.reason == "stopped at the time limit of 0.0001 s", (key, r.reason)
    # A generous limit changes nothing.
    free = plan(s, time_limit=120)
    assert all(getattr(free, k).found for k in complete_planners())
    assert free.classic.found or free.classic.reason.startswith("stuck in a local minimum")
    with pytest.raises(ValueError, match="time_limit"):
        plan(s, time_limit=-1)


def test_scenario_files_on_disk_fail_cleanly(tmp_path):
    missing = tmp_path / "nope.json"
    with pytest.raises(ScenarioError, match="nope.json: file: No such file"):
        load_scenario(missing)
    big = tmp_path / "big.json"
    big.write_bytes(b" " * (MAX_FILE_BYTES + 10))
    with pytest.raises(ScenarioError, match="exceed the limit"):
        load_scenario(big)
    with pytest.raises(ScenarioError, match="file"):
        load_scenario(tmp_path)  # a directory


@settings(max_examples=examples(150), deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(mutated_documents())
def test_whatever_the_loader_accepts_plans_without_raising(doc):
    s = check_loader(json.dumps(doc, allow_nan=True))
    if s is None:
        return
    try:
        params = FieldParams.from_scenario(s, max_cells=20_000)
    except (TypeError, ValueError) as exc:  # pragma: no cover - the loader vets params
        pytest.fail(f"accepted params do not build: {exc}")
    plans = plan(s, params, time_limit=10)
    for key in PLANNER_NAMES:
        r = getattr(plans, key)
        if r.found:
            assert_path_valid(s, r.path)
        else:
            assert r.reason


@pytest.mark.parametrize("params, fragment", [
    ({"p": 10**6}, "params.p: 1000000 exceeds the limit 2000"),
    ({"max_cells": 10**8}, "params.max_cells: 100000000 exceeds the limit 4e\\+06"),
    ({"cutoff_cells": 1e4}, "params.cutoff_cells"),
    ({"dh": -1}, "params.dh: must be a positive"),
    ({"cutoff_cells": 0.1}, "params.cutoff_cells: 0.1 is below the minimum 1"),
])
def test_parameters_that_would_exhaust_memory_are_refused(params, fragment):
    doc = dict(VALID[0], params=params)
    with pytest.raises(ScenarioError, match=fragment) as refused:
        scenario_from_dict(doc, source="s.json")
    key, value = next(iter(params.items()))
    # The error is structured: no caller parses its text.
    assert (refused.value.source, refused.value.field) == ("s.json", f"params.{key}")
    assert str(refused.value) == f"s.json: params.{key}: {refused.value.problem}"
    # The same validator answers for the API (and the CLI and the panel), with the same problem.
    with pytest.raises(ParameterError) as direct:
        FieldParams(**params)
    assert direct.value.field == key and direct.value.problem == refused.value.problem
