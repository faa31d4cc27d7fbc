"""PlanCache: re-planning with cached obstacle work gives exactly the uncached answers."""

import numpy as np
import pytest

from dapf_core.field.potential import FieldParams
from dapf_core.geometry.freespace import build_free_space
from dapf_core.run.plan import PlanCache, plan
from dapf_core.run.planners import PLANNER_NAMES
from dapf_core.scenarios.random import random_scenario
from dapf_core.scenarios.scenario import load_scenario

from .conftest import STATIC, assert_path_valid, obstacle_union


def same_plans(a, b):
    for key in PLANNER_NAMES:
        ra, rb = getattr(a, key), getattr(b, key)
        assert ra.found == rb.found, key
        if ra.found:
            np.testing.assert_array_equal(ra.path, rb.path, err_msg=key)


def test_cache_reuses_obstacle_work_across_endpoint_moves():
    s = random_scenario(60, 7)
    cache = PlanCache()
    rng = np.random.default_rng(3)
    starts = rng.uniform(5, 745, (400, 2))
    free = build_free_space(s).points_free(starts)
    for step, start in enumerate(starts[free][:8]):
        moved = s.with_changes(start=(float(start[0]), float(start[1])))
        before = cache.free_space
        cached = plan(moved, cache=cache)
        if step:
            assert cache.free_space is before  # obstacles unchanged: nothing rebuilt
        if step == 3:
            cache.graph.warm()
        same_plans(cached, plan(moved))
    assert cache.hits == 7


def test_cache_is_emptied_when_obstacles_or_params_change():
    s = load_scenario(STATIC / "u_trap.json")
    cache = PlanCache()
    plan(s, cache=cache)
    fewer = s.with_changes(obstacles=s.obstacles[1:])
    same_plans(plan(fewer, cache=cache), plan(fewer))
    for params in (FieldParams(field="paper"), FieldParams(dh=3.0), FieldParams(p=12)):
        same_plans(plan(s, params, cache=cache), plan(s, params))


@pytest.mark.slow
def test_a_thousand_obstacles_plan_end_to_end():
    """A paper-density scene of 1000 squares: every planner finds a collision-free path, the
    VG's is the shortest, and a drag re-plan through the cache agrees with a fresh plan."""
    s = random_scenario(1000, 0, size=750 * 5 ** 0.5)
    cache = PlanCache()
    plans = plan(s, cache=cache)
    union = obstacle_union(s)
    for key in PLANNER_NAMES:
        result = getattr(plans, key)
        assert result.found, (key, result.reason)
        assert_path_valid(s, result.path, union)
    assert plans.vg.length <= plans.tight.length + 1e-9 <= plans.pruned.length + 2e-9
    assert plans.tight.length <= 1.02 * plans.vg.length
    moved = s.with_changes(start=(s.start[0] + 3.0, s.start[1] + 2.0))
    same_plans(plan(moved, cache=cache), plan(moved))
