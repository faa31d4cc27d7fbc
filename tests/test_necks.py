"""DAPF is complete at any neck width and offset: generated slits, rooms and pinches.

On every scene: DAPF's `found` equals the exact free space's connectivity, every path is
collision-free by the exact test (and by an independent shapely check), and the VG's length
bounds DAPF's (raw, pruned, tight) from below; tight is within the issue's floor, 1.10 times it.
Where the greedy descent takes a far door, tight comes from the shortest path over DAPF's own
grid and passages (gridpath.py), never from the VG.
"""

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from dapf_core.budget import UNLIMITED
from dapf_core.geometry.freespace import build_free_space
from dapf_core.paths.pipeline import CERTIFIED, PipelineMemo, dapf_pipeline
from dapf_core.run.plan import plan
from dapf_core.scenarios.families import NECK_FAMILIES, family_scene
from dapf_core.scenarios.params import FieldParams
from dapf_core.scenarios.random import random_scenario
from dapf_core.scenarios.scenario import Scenario, scenario_from_dict
from dapf_core.visibility import graph as visibility

from .conftest import assert_path_valid, examples


def check_complete(s: Scenario) -> None:
    plans = plan(s)
    fs = plans.free_space
    connected = fs.connected(s.start, s.goal)
    assert plans.vg.found == connected
    assert plans.dapf.found == connected, plans.dapf.reason
    assert plans.pruned.found == plans.tight.found == connected
    if not connected:
        return
    for key in ("dapf", "pruned", "tight", "vg"):
        path = getattr(plans, key).path
        assert fs.path_is_free(path), key
        assert_path_valid(s, path)
    vg = plans.vg.length
    assert vg <= plans.tight.length * (1 + 1e-9) <= plans.pruned.length * (1 + 1e-9) <= plans.dapf.length * (1 + 2e-9)
    assert plans.tight.length <= 1.10 * vg * (1 + 1e-9)


@pytest.mark.parametrize("family", NECK_FAMILIES)
@settings(max_examples=examples(100), deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**32 - 1))
def test_generated_neck_scenes_are_complete(family, seed):
    """10 scenes per family in the quick profile, 100 in the thorough one (make test)."""
    check_complete(family_scene(family, seed))


def slit(x0: float, right: float, offset: float = 0.0) -> Scenario:
    """The issue's scene: a wall y in [375, 376] across 750 x 750 with a slit [x0, right]."""
    o = offset
    return scenario_from_dict({
        "bounds": [o, o, o + 750, o + 750], "start": [o + 375, o + 100], "goal": [o + 425, o + 650],
        "obstacles": [[[o, o + 375], [o + x0, o + 375], [o + x0, o + 376], [o, o + 376]],
                      [[right, o + 375], [o + 750, o + 375], [o + 750, o + 376], [right, o + 376]]],
    })


@pytest.mark.parametrize("x0", [399.9, 400.0, 400.3, 400.6, 401.0, 300.0, 450.0])
@pytest.mark.parametrize("width", [0.1, 1e-3, 1e-6])
def test_slit_off_the_grid_columns_is_found(x0, width):
    check_complete(slit(x0, x0 + width))


@pytest.mark.parametrize("offset", [0.0, 1e7])
def test_gap_one_ulp_wide_is_found_near_and_far_from_the_origin(offset):
    left = offset + 400.3
    s = slit(400.3, float(np.nextafter(left, np.inf)), offset)
    check_complete(s)
    assert plan(s).dapf.found


def test_triangle_apex_one_ulp_short_of_an_edge_is_a_gap():
    """A wall [0, 400] x [375, 385] and a triangle from the right bound whose apex stops one
    float step short of the wall's right edge: the only way through is that ulp."""
    apex = float(np.nextafter(400.0, np.inf))
    for tip, connected in ((apex, True), (400.0, True), (399.0, False)):  # one ulp short, touching, overlapping
        s = scenario_from_dict({
            "bounds": [0, 0, 750, 750], "start": [200, 100], "goal": [600, 650],
            "obstacles": [[[0, 375], [400, 375], [400, 385], [0, 385]], [[750, 300], [750, 450], [tip, 380]]],
        })
        check_complete(s)
        assert plan(s).dapf.found == connected


@pytest.mark.parametrize(("family", "seed"), [("rooms", 56), ("rooms", 1), ("maze", 73), ("maze", 80)])
def test_tight_takes_the_near_door_from_the_grid(family, seed):
    """Scenes where the descents take a far door (their tight/VG 1.85, 1.82, 2.08, 1.77): tight
    is the grid's shortest path, pruned and tightened (within 1% of the VG), free by the exact
    test; `pruned` is still the descents' own."""
    s = family_scene(family, seed)
    plans = plan(s)
    tight, vg = plans.tight, plans.vg
    assert tight.stats["descent_from"] == "grid" and tight.stats["descent_length"] > 1.5 * vg.length
    assert tight.stats["grid_length"] == pytest.approx(tight.length)
    assert tight.length <= 1.01 * vg.length
    assert plans.pruned.stats["descent_from"] in ("start", "goal", "both")
    assert plans.pruned.length >= tight.stats["descent_length"] * (1 - 1e-9)
    assert plans.free_space.path_is_free(tight.path)
    assert np.array_equal(tight.path[0], s.start) and np.array_equal(tight.path[-1], s.goal)
    check_complete(s)


@pytest.mark.parametrize(("family", "seed"), [("rooms", 56), ("maze", 73), ("maze", 80)])
def test_the_grid_candidate_does_not_ask_the_vg(family, seed, monkeypatch):
    """On scenes whose grid joins start and goal without the route's passages, DAPF's whole
    pipeline (both descents, pruning, tightening, the grid's shortest path) runs with the VG
    disabled and gives the same tight path."""
    s = family_scene(family, seed)
    before = plan(s)
    assert not before.dapf.stats["routed"]

    def refuse(*args, **kwargs):
        raise AssertionError("DAPF asked the visibility graph")

    monkeypatch.setattr(visibility.VisibilityGraph, "shortest_path", refuse)
    _, _, _, tight = dapf_pipeline(s, build_free_space(s), FieldParams.from_scenario(s), PipelineMemo(), "tight", UNLIMITED)
    assert tight.stats["descent_from"] == "grid"
    np.testing.assert_array_equal(tight.path, before.tight.path)


@pytest.mark.parametrize("seed", [100, 101, 102])
def test_certified_tight_paths_skip_the_grid(seed):
    """Open random scenes: the descents' tight path is within CERTIFIED of the straight
    distance (a lower bound), so the grid's shortest path is not even tried."""
    s = random_scenario(200, seed)
    tight = plan(s).tight
    assert tight.length <= CERTIFIED * float(np.hypot(*np.subtract(s.goal, s.start)))
    assert tight.stats["descent_from"] != "grid" and "grid_length" not in tight.stats
    assert tight.stats["descent_length"] == tight.length


def test_necks_in_batches_are_the_necks_at_once_and_a_budget_can_stop_them(monkeypatch):
    """Necks are looked for a batch of vertices at a time with `check` between batches (a time
    limit stops a map's thousands of corridors there); batches change nothing found."""
    from dapf_core.budget import Budget, TimeLimitReached
    from dapf_core.geometry import necks as neck_module
    from dapf_core.scenarios.random import random_scenario as scene

    fs = build_free_space(scene(120, 4))
    whole = neck_module.necks(fs, 6.0)
    calls = []
    monkeypatch.setattr(neck_module, "_BATCH_VERTICES", 7)
    batched = neck_module.necks(fs, 6.0, check=lambda: calls.append(1))
    assert len(calls) == -(-len(fs.vertices) // 7) and len(whole[0]) > 10
    assert np.array_equal(whole[0], batched[0]) and np.array_equal(whole[1], batched[1])
    spent = Budget(1.0, deadline=0.0)  # already spent
    with pytest.raises(TimeLimitReached):
        build_free_space(scene(120, 4)).necks(6.0, spent.check)
