"""The classic potential field: stalls in the bundled traps where DAPF escapes, reaches the goal in
the open, and never claims a path it did not walk or walks through an obstacle."""

import json

import numpy as np
import pytest
from shapely.geometry import LineString, Point, Polygon

from dapf_core import reference
from dapf_core.field.potential import Field
from dapf_core.geometry.predicates import polyline_length
from dapf_core.run.plan import plan
from dapf_core.run.planners import BY_NAME, PLANNER_NAMES, PLANNERS
from dapf_core.scenarios.params import FieldParams
from dapf_core.scenarios.random import random_scenario
from dapf_core.scenarios.scenario import load_scenario

from .conftest import STATIC, assert_path_valid, obstacle_union


def assert_walk_free(scenario, walk, union):
    """A stalled walk starts exactly at the start, stays in the bounds and enters no obstacle."""
    walk = np.asarray(walk, dtype=float)
    assert tuple(walk[0]) == tuple(scenario.start)
    for a, b in zip(walk[:-1], walk[1:]):
        geom = LineString([a, b]) if tuple(a) != tuple(b) else Point(a)
        assert not geom.relate_pattern(union, "T********"), f"walk segment {a} -> {b} enters an obstacle"


def is_local_minimum(field, point) -> bool:
    """No 8-neighbour of the node at `point` has a lower potential."""
    j = int(np.argmin(np.abs(field.xs - point[0])))
    i = int(np.argmin(np.abs(field.ys - point[1])))
    v = field.potential
    around = v[max(i - 1, 0) : i + 2, max(j - 1, 0) : j + 2]
    return bool(np.isfinite(v[i, j]) and (around >= v[i, j]).all())


def test_classic_is_registered_after_the_graph_in_its_own_style():
    assert PLANNER_NAMES.index("classic") > PLANNER_NAMES.index("vg")  # drawn over the optimum it is compared with
    classic = BY_NAME["classic"]
    others = [p for p in PLANNERS if p.name != "classic"]
    # A style of its own: no other planner shares its colour or its line, so the picture tells them apart.
    assert all(p.color != classic.color for p in others) and all(p.line != classic.line for p in others)
    assert "classic" in classic.label and plan(load_scenario(STATIC / "u_trap.json")).classic.stats["steps"] > 0


@pytest.mark.parametrize("name", ["u_trap", "l_shape"])
def test_classic_stalls_inside_the_trap_where_dapf_escapes(name):
    s = load_scenario(STATIC / f"{name}.json")
    plans = plan(s)
    assert plans.dapf.found and plans.tight.found
    classic = plans.classic
    assert not classic.found and classic.length is None and len(classic.path) == 0
    x, y = classic.stats["stuck_at"]
    assert classic.reason == f"stuck in a local minimum at ({x:.1f}, {y:.1f})"
    # The basin of the trap: inside the obstacle's convex hull, outside the obstacle itself.
    trap = Polygon(s.obstacles[0])
    assert trap.convex_hull.contains(Point(x, y)) and not trap.intersects(Point(x, y))
    assert is_local_minimum(plans.field, (x, y))
    walk = classic.stats["walk"]
    assert tuple(walk[-1]) == (x, y) and classic.stats["steps"] == len(walk) - 2  # start, its node, ... the minimum
    assert_walk_free(s, walk, obstacle_union(s))
    doc = json.loads(json.dumps(plans.to_json()))["classic"]
    assert doc["found"] is False and doc["path"] == [] and doc["stuck_at"] == [x, y] and doc["reason"] == classic.reason


@pytest.mark.parametrize("name", ["u_trap", "l_shape"])
def test_classic_stalls_on_the_paper_field_too(name):
    s = load_scenario(STATIC / f"{name}.json")
    plans = plan(s, FieldParams(field="paper"))
    assert plans.dapf.found and not plans.classic.found and "stuck_at" in plans.classic.stats


@pytest.mark.parametrize("field", ["short", "paper"])
def test_classic_reaches_the_goal_in_the_open(field):
    s = load_scenario(STATIC / "empty.json")
    plans = plan(s, FieldParams(field=field))
    classic = plans.classic
    assert classic.found and plans.dapf.found, classic.reason
    assert_path_valid(s, classic.path)
    assert tuple(classic.path[0]) == tuple(s.start) and tuple(classic.path[-1]) == tuple(s.goal)
    assert classic.length == pytest.approx(polyline_length(classic.path))
    assert plans.vg.length <= classic.length <= plans.vg.length * 1.1  # an 8-neighbour staircase of the segment
    assert "stuck_at" not in classic.stats and classic.stats["steps"] == len(classic.path) - 3


def test_on_paper_scenes_classic_never_collides_nor_claims_a_goal_it_did_not_reach():
    stalled = 0
    for n, seed in [(10, 1), (50, 2), (100, 3), (150, 4), (200, 0), (200, 5), (200, 7)]:
        s = random_scenario(n, seed)
        plans = plan(s)
        classic, union = plans.classic, obstacle_union(s)
        assert plans.dapf.found
        if classic.found:
            assert_path_valid(s, classic.path, union)
            assert tuple(classic.path[-1]) == tuple(s.goal)
        else:
            stalled += 1
            assert classic.reason.startswith("stuck in a local minimum at"), classic.reason
            walk = classic.stats["walk"]
            assert_walk_free(s, walk, union)
            assert tuple(walk[-1]) != tuple(s.goal) and is_local_minimum(plans.field, classic.stats["stuck_at"])
    assert stalled >= 1  # (200, 0) stalls: the scenes exercise both answers


def test_unreachable_and_time_limit_answer_like_dapf():
    s = load_scenario(STATIC / "unreachable.json")
    classic = plan(s).classic
    assert not classic.found and classic.reason == "goal is not reachable from start"
    limited = plan(random_scenario(200, 11), time_limit=1e-4).classic
    assert not limited.found and limited.reason == "stopped at the time limit of 0.0001 s"


def test_start_on_the_goal_is_found_without_a_walk():
    s = load_scenario(STATIC / "empty.json")
    s = s.with_changes(goal=s.start)
    classic = plan(s).classic
    assert classic.found and classic.path.tolist() == [list(s.start), list(s.start)]


def field_of(potential):
    """A Field whose V_total is `potential` (+inf: blocked), for walks on hand-made surfaces."""
    potential = np.asarray(potential, dtype=float)
    ny, nx = potential.shape
    blocked = ~np.isfinite(potential)
    return Field(np.arange(nx, dtype=float), np.arange(ny, dtype=float), blocked, {},
                 obstacle_term=np.where(blocked, 0.0, potential))


def test_the_walk_goes_to_the_lowest_strictly_lower_neighbour_and_stops_where_none_is():
    from dapf_core.descent.classic import compiled_walk

    v = np.array([[5.0, 4.0, 3.0],
                  [4.0, 2.0, 1.0],
                  [3.0, np.inf, 1.0]])
    for walk in (lambda f, a, b: compiled_walk(f, a, b), lambda f, a, b: reference.classic_walk(f.potential, a, b)):
        nodes, reached = walk(field_of(v), (0, 0), (1, 2))
        assert reached and np.asarray(nodes).tolist() == [[0, 0], [1, 1], [1, 2]]  # the lowest, then E before SE
        nodes, reached = walk(field_of(v), (0, 0), (2, 2))
        assert not reached and np.asarray(nodes)[-1].tolist() == [1, 2]  # flat at 1: a minimum, never the blocked node


def test_the_compiled_walk_is_the_reference_walk_step_for_step():
    from dapf_core.descent.classic import compiled_walk
    from dapf_core.descent.dapf import attach_node, dapf_plan
    from dapf_core.geometry.freespace import build_free_space

    for n, seed in ((20, 1), (60, 2), (120, 3), (200, 4)):
        s = random_scenario(n, seed)
        fs = build_free_space(s)
        field = dapf_plan(s, fs, FieldParams())[1]
        a, b = attach_node(field, fs, s.start), attach_node(field, fs, s.goal)
        textbook, reached = reference.classic_walk(field.potential, a, b)
        fast, fast_reached = compiled_walk(field, a, b)
        assert fast.tolist() == [list(n) for n in textbook] and fast_reached == reached
