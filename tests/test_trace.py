"""Descent traces: what the compiled walk records agrees with the library's plain reading of Fig. 2
(dapf_core/reference/descent.py), holds the raw path in order, counts the escapes the result
reports and places them in the traps."""

import json
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from shapely.geometry import Point, Polygon

from dapf_core.descent.dapf import attach_node, dapf_descent
from dapf_core.field.potential import Field
from dapf_core.reference import dapf_descent as reference_descent
from dapf_core.run.plan import plan
from dapf_core.scenarios.params import FieldParams
from dapf_core.scenarios.random import random_scenario
from dapf_core.scenarios.scenario import load_scenario

from .conftest import STATIC, examples


def traced(scenario):
    plans = plan(scenario, trace=True)
    assert plans.dapf.found
    by_source = {t.source: t for t in plans.dapf.traces}
    return plans, by_source


@pytest.mark.parametrize("name", ["u_trap", "l_shape", "paper_n50", "maze", "pinch_wall", "empty"])
def test_the_trace_is_the_walk_of_fig2_step_by_step(name):
    scenario = load_scenario(STATIC / f"{name}.json")
    plans, traces = traced(scenario)
    field: Field = plans.field
    trace = traces["start"]
    s = attach_node(field, plans.free_space, scenario.start)
    g = attach_node(field, plans.free_space, scenario.goal)
    setup = dapf_descent(scenario, plans.free_space, FieldParams.from_scenario(scenario))[2]  # its passages
    assert setup is not None and (setup.start, setup.goal) == (s, g)
    ref = reference_descent(field.potential, s, g, [(a, b) for a, b, _ in setup.passages])
    visits = np.array([(j, i) for i, j in ref.visits])  # the trace's nodes are (ix, iy)
    parents = np.array(ref.parents)
    assert tuple(trace.visits[0]) == (s[1], s[0])  # it starts at the start's node
    assert trace.reached and tuple(trace.visits[-1]) == (g[1], g[0])
    np.testing.assert_array_equal(trace.visits, visits)
    np.testing.assert_array_equal(trace.parents, parents)
    # The frontier at a step is what the reference had reached and not yet taken by then.
    for k in (0, 1, len(visits) // 3, len(visits) - 1):
        taken = {tuple(v) for v in visits[:k]}
        reached = {tuple(visits[0])} | {tuple(visits[t]) for t in range(len(visits)) if 0 <= parents[t] < k}
        frontier = {tuple(v) for v in trace.frontier_at(k)}
        assert reached - taken <= frontier, f"step {k}: frontier misses nodes"
        assert not frontier & taken, f"step {k}: a taken node is still on the frontier"


@pytest.mark.parametrize("name", ["u_trap", "l_shape", "maze", "narrow_passage", "wall_gap", "paper_n100"])
def test_the_raw_path_is_the_parent_chain_inside_the_visit_order(name):
    scenario = load_scenario(STATIC / f"{name}.json")
    plans, traces = traced(scenario)
    trace = traces["start"]
    chain = trace.chain_to(trace.steps - 1)
    assert chain[0] == 0 and np.all(np.diff(chain) > 0), "the raw path's nodes are taken in order"
    on_grid = trace.points(trace.visits[chain])
    raw = plans.dapf.path
    # Every node of the chain is a point of the raw path, in the same order (passages add via points).
    where = [int(np.flatnonzero(np.all(np.isclose(raw, p, rtol=0, atol=1e-9), axis=1))[0]) for p in on_grid]
    assert where == sorted(where)
    assert len(trace.escapes) == plans.dapf.stats["local_minima"]
    for e in trace.escapes:
        assert trace.point(e.at) in {tuple(p) for p in map(tuple, plans.dapf.stats["minima"])}
        if e.spill_at is not None:
            assert e.step <= e.spill_step < trace.steps and e.spill_potential >= e.basin_potential


@pytest.mark.parametrize("name", ["u_trap", "l_shape"])
def test_the_escapes_lie_inside_the_traps_basins(name):
    scenario = load_scenario(STATIC / f"{name}.json")
    plans, traces = traced(scenario)
    trap = Polygon(np.vstack([o for o in scenario.obstacles])).convex_hull  # the trap's walls span its basin
    first = traces["start"].escapes[0]
    assert trap.contains(Point(traces["start"].point(first.at))), "the start's descent got stuck outside the trap"
    for trace in traces.values():
        assert trace.escapes, f"the descent from the {trace.source} escaped no minimum in {name}"
        assert all(e.spill_at is not None and e.spill_step > e.step for e in trace.escapes)
    # The basin the start's descent filled between getting stuck and spilling over (on the start's
    # field, plans.field): nothing in it is lower than its minimum or higher than the rim, and the
    # minimum is a true local minimum of the grid.
    v, trace = plans.field.potential, traces["start"]
    for e in trace.escapes:
        ix, iy = trace.visits[e.step - 1 : e.spill_step + 1].T
        assert v[iy, ix].min() == pytest.approx(e.basin_potential)
        assert v[iy, ix].max() == pytest.approx(e.spill_potential)
        j, i = e.at
        assert np.all(v[max(i - 1, 0) : i + 2, max(j - 1, 0) : j + 2] >= v[i, j])


@settings(max_examples=examples(25), deadline=None)
@given(seed=st.integers(0, 2**31 - 1))
def test_traces_of_random_scenes_are_consistent(seed):
    scenario = random_scenario(40, seed=seed)
    plans = plan(scenario, trace=True)
    if not plans.dapf.found or not plans.dapf.traces:
        return
    untraced = plan(scenario)
    assert untraced.dapf.traces == ()
    np.testing.assert_array_equal(untraced.dapf.path, plans.dapf.path)  # recording changes nothing
    for trace in plans.dapf.traces:
        assert trace.parents[0] == -1 and np.all(trace.parents[1:] < np.arange(1, trace.steps))
        assert np.all(trace.seen_at < trace.steps)
        assert len({tuple(v) for v in trace.visits}) == trace.steps  # each node is taken once
        assert not {tuple(v) for v in trace.seen} & {tuple(v) for v in trace.visits}
        assert [e.step for e in trace.escapes] == sorted(e.step for e in trace.escapes)


def test_plan_json_trace_from_the_command_line(tmp_path):
    out = subprocess.run([sys.executable, "-m", "dapf", "plan", "--json", "--trace", str(STATIC / "u_trap.json")],
                         capture_output=True, text=True, check=True)
    doc = json.loads(out.stdout)["dapf"]
    trace = doc["trace"]
    assert trace["from"] == "start" and doc["trace_from_goal"]["from"] == "goal"
    assert trace["steps"] == len(trace["visits"]) == doc["visited"]
    origin, spacing = np.array(trace["grid"]["origin"]), np.array(trace["grid"]["spacing"])
    first = origin + np.array(trace["visits"][0]) * spacing
    assert np.hypot(*(first - doc["path"][0])) <= np.hypot(*spacing) * 2  # its first node is the start's
    assert len(trace["escapes"]) == doc["local_minima"] >= 1
    e = trace["escapes"][0]
    assert e["at"] == pytest.approx(list(origin + np.array(e["at_node"]) * spacing))
    assert e["at"] in doc["minima"]  # where it got stuck, as the result reports it
    assert e["spill_at"] == pytest.approx(list(origin + np.array(e["spill_node"]) * spacing))
    assert set(e) >= {"at", "basin_potential", "spill_at", "step"}
    plain = json.loads(subprocess.run([sys.executable, "-m", "dapf", "plan", "--json", str(STATIC / "u_trap.json")],
                                      capture_output=True, text=True, check=True).stdout)
    assert "trace" not in plain["dapf"]
