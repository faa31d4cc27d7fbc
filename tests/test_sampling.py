"""OMPL's sampling planners and the Voronoi roadmap: exact collision-freedom, lengths against the
visibility graph's optimum, reproducible seeds, bounded runs on unreachable scenes, clearance
checked against shapely, and a missing extra answered before any work."""

import json
import subprocess
import sys

import numpy as np
import pytest
import shapely
from shapely.geometry import LineString

from dapf_core.geometry.freespace import build_free_space
from dapf_core.run.plan import plan
from dapf_core.run.planners import ON_REQUEST, PLANNER_NAMES, planners_problem
from dapf_core.sampling.clearance import path_clearance
from dapf_core.sampling.options import SamplingOptions
from dapf_core.sampling.voronoi import voronoi_plan
from dapf_core.scenarios.random import random_scenario
from dapf_core.scenarios.scenario import load_scenario
from dapf_core.visibility.graph import VisibilityGraph

from .conftest import STATIC, assert_path_valid, obstacle_union

SAMPLERS = ("prm_star", "rrt_star", "informed_rrt_star")
TRAPS = ("u_trap", "wall_gap", "narrow_passage", "l_shape", "maze", "pinch_wall", "touching_obstacles",
         "goal_touching_obstacle", "bounds_crossing", "empty", "unreachable")
SHORT = SamplingOptions(seconds=60, checks=4000)  # stopped by work: the same answers under any load


def scenes():
    yield from ((name, load_scenario(STATIC / f"{name}.json")) for name in TRAPS)
    yield from ((f"random-{n}-{seed}", random_scenario(n, seed)) for n, seed in ((20, 1), (60, 2)))


SCENES = list(scenes())


def independent_clearance(scenario, path) -> float:
    """shapely's distance from the path's own vertices (as a line) to the obstacles and the outside."""
    line = LineString(path) if len(path) > 1 else shapely.Point(path[0])
    return float(shapely.distance(line, obstacle_union(scenario)))


@pytest.fixture(scope="module")
def optimum():
    """Each scene's free space and the VG's optimal length (None when unreachable)."""
    out = {}
    for name, s in SCENES:
        fs = build_free_space(s)
        vg = VisibilityGraph(fs).shortest_path(s.start, s.goal)
        out[name] = (fs, vg)
    return out


@pytest.mark.parametrize("kind", SAMPLERS)
def test_sampling_paths_are_free_and_never_shorter_than_the_optimum(kind, optimum):
    pytest.importorskip("ompl")
    from dapf_core.sampling.ompl_planners import sampling_plan

    found = 0
    for name, s in SCENES:
        fs, vg = optimum[name]
        r = sampling_plan(kind, fs, s.start, s.goal, SHORT)
        assert r.stats["seed"] == 0 and r.stats["checks"] > 0
        if not r.found:
            assert "within the budget" in r.reason, (name, r.reason)
            continue
        found += 1
        assert vg.found, name  # nothing is found where the optimum says there is no path
        simplified = np.asarray(r.stats["simplified_path"])
        for path, length in ((r.path, r.length), (simplified, r.stats["simplified_length"])):
            assert_path_valid(s, path)  # shapely's check, independent of dapf's predicates
            assert fs.path_is_free(path)
            assert length >= vg.length * (1 - 1e-12), (name, length, vg.length)
        assert r.stats["simplified_length"] <= r.length * (1 + 1e-12)
        assert r.stats["clearance"] == pytest.approx(independent_clearance(s, r.path), rel=1e-9, abs=1e-9)
    assert found >= len(SCENES) // 2  # most scenes are easy within the budget


@pytest.mark.parametrize("kind", SAMPLERS)
def test_the_same_seed_gives_the_same_path(kind):
    pytest.importorskip("ompl")
    from dapf_core.sampling.ompl_planners import sampling_plan

    s = load_scenario(STATIC / "u_trap.json")
    fs = build_free_space(s)
    capped = SamplingOptions(seconds=60, seed=7, checks=3000)  # stopped by work, not by the clock
    a, b = (sampling_plan(kind, fs, s.start, s.goal, capped) for _ in range(2))
    other = sampling_plan(kind, fs, s.start, s.goal, SamplingOptions(seconds=60, seed=8, checks=3000))
    assert a.found and b.found and other.found
    np.testing.assert_array_equal(a.path, b.path)
    assert a.stats["simplified_path"] == b.stats["simplified_path"]
    assert a.stats["checks"] == b.stats["checks"] and a.stats["vertices"] == b.stats["vertices"]
    assert a.path.shape != other.path.shape or not np.array_equal(a.path, other.path)


@pytest.mark.parametrize("kind", SAMPLERS)
def test_unreachable_goal_is_not_found_within_the_budget(kind):
    pytest.importorskip("ompl")
    from dapf_core.sampling.ompl_planners import sampling_plan

    s = load_scenario(STATIC / "unreachable.json")
    r = sampling_plan(kind, build_free_space(s), s.start, s.goal, SamplingOptions(seconds=0.1))
    assert not r.found and r.reason == "no path found within the budget of 0.1 s"
    assert r.stats["checks"] > 0 and r.to_json()["path"] == []
    inside = np.mean(s.obstacles[0], axis=0)  # a start inside an obstacle
    r = sampling_plan(kind, build_free_space(s), inside, s.goal, SamplingOptions(seconds=0.1))
    assert not r.found and r.reason == "start is not in free space"


def test_voronoi_paths_are_free_with_the_clearance_shapely_measures(optimum):
    found = 0
    for name, s in SCENES:
        fs, vg = optimum[name]
        r = voronoi_plan(fs, s.start, s.goal)
        if not vg.found:
            assert not r.found, name
            continue
        if not r.found:  # only a pinch point joins the two sides: no clearance to keep there
            assert name == "pinch_wall" and "does not join" in r.reason, (name, r.reason)
            continue
        found += 1
        assert_path_valid(s, r.path)
        assert fs.path_is_free(r.path)
        assert r.length >= vg.length * (1 - 1e-12)
        clearance = r.stats["clearance"]
        assert clearance == pytest.approx(independent_clearance(s, r.path), rel=1e-9, abs=1e-9), name
        assert clearance == pytest.approx(path_clearance(fs, r.path))
        assert clearance >= independent_clearance(s, vg.path) - 1e-9, name  # never closer than the VG's
    assert found >= len(SCENES) - 2


def test_voronoi_keeps_the_widest_way():
    """Two ways round a wall, one through a 10-wide gap and one round a 100-wide side: the
    roadmap takes the wide way (greater clearance, though longer) and reports that clearance."""
    s = load_scenario(STATIC / "empty.json")
    x0, y0, x1, y1 = s.bounds
    mx, my = (x0 + x1) / 2, (y0 + y1) / 2
    wall = [[(mx - 5, y0), (mx + 5, y0), (mx + 5, my - 5), (mx - 5, my - 5)],
            [(mx - 5, my + 5), (mx + 5, my + 5), (mx + 5, y1 - 100), (mx - 5, y1 - 100)]]
    s = s.with_changes(obstacles=wall, start=(x0 + 50, my), goal=(x1 - 50, my))
    fs = build_free_space(s)
    r = voronoi_plan(fs, s.start, s.goal)
    assert r.found and r.stats["clearance"] > 45  # the top way (100 wide), not the gap (10 wide)
    assert r.stats["clearance"] == pytest.approx(independent_clearance(s, r.path), rel=1e-9)
    assert r.path[:, 1].max() > y1 - 100


def test_plan_runs_the_on_request_planners_only_when_named():
    s = load_scenario(STATIC / "u_trap.json")
    assert tuple(plan(s).results) == PLANNER_NAMES  # the default (and the app's) set is unchanged
    plans = plan(s, planners=["voronoi", "vg"])
    assert tuple(plans.results) == ("vg", "voronoi")  # in the registry's order
    assert plans.voronoi.found and plans.voronoi.to_json()["clearance"] > 0
    with pytest.raises(ValueError, match="planners: unknown planner 'nope'"):
        plan(s, planners=["nope"])


def test_plan_json_has_the_issue_keys(capsys):
    pytest.importorskip("ompl")
    from dapf.cli import main

    names = [p.name for p in ON_REQUEST]
    code = main(["plan", str(STATIC / "wall_gap.json"), "--json", "--planners", ",".join(names + ["vg"]),
                 "--sampling-time", "60", "--sampling-checks", "6000", "--seed", "5"])
    out = capsys.readouterr()
    assert code == 0 and out.err == ""
    doc = json.loads(out.out)
    assert set(doc) == {"scenario", "name", "vg", *names}
    for name in names:
        r = doc[name]
        assert {"found", "length", "seconds", "path", "clearance"} <= set(r), name
        assert r["found"] and r["path"][0] == list(doc["vg"]["path"][0]) and r["length"] >= doc["vg"]["length"] - 1e-9
    for name in SAMPLERS:
        assert doc[name]["seed"] == 5 and doc[name]["simplified_length"] <= doc[name]["length"] + 1e-9


def test_the_sampling_planners_print_nothing_of_ompl():
    pytest.importorskip("ompl")
    out = subprocess.run([sys.executable, "-m", "dapf", "plan", str(STATIC / "u_trap.json"), "--planners",
                          "prm_star,rrt_star,informed_rrt_star", "--sampling-time", "0.1"],
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 0 and out.stderr == ""  # no OMPL log, no binding messages at exit
    assert [line.split()[0] for line in out.stdout.splitlines()[2:]] == list(SAMPLERS)


def test_a_missing_extra_is_named_before_any_work(monkeypatch, capsys):
    import dapf_core.run.plan as plan_module
    from dapf.cli import main

    monkeypatch.setitem(sys.modules, "ompl", None)  # as if OMPL were not installed
    problem = planners_problem(["vg", "rrt_star"])
    assert problem == "rrt_star: this needs the sampling extra (ompl missing): pip install 'dapf[sampling]'"
    s = load_scenario(STATIC / "u_trap.json")
    with pytest.raises(ValueError, match=r"pip install 'dapf\[sampling\]'"):
        plan(s, planners=["prm_star"])
    assert plan(s, planners=["voronoi"]).voronoi.found  # the roadmap needs no extra

    def no_work(*args, **kwargs):
        raise AssertionError("planned before the options were checked")

    monkeypatch.setattr(plan_module, "plan", no_work)
    code = main(["plan", str(STATIC / "u_trap.json"), "--planners", "rrt_star"])
    err = capsys.readouterr().err
    assert code == 2 and err == ("error: --planners: rrt_star: this needs the sampling extra (ompl missing): "
                                 "pip install 'dapf[sampling]'\n")
    monkeypatch.undo()
    monkeypatch.setitem(sys.modules, "ompl", None)
    code = main(["plan", str(STATIC / "u_trap.json"), "--planners", "all", "--json"])
    out = capsys.readouterr()
    assert code == 0 and "prm_star, rrt_star, informed_rrt_star left out" in out.err
    assert set(json.loads(out.out)) == {"scenario", "name", *PLANNER_NAMES, "voronoi"}


@pytest.mark.parametrize("kind", SAMPLERS)
def test_the_tree_or_roadmap_kept_for_display_is_free_and_holds_the_path(kind):
    pytest.importorskip("ompl")
    from dapf_core.sampling.ompl_planners import sampling_search

    s = load_scenario(STATIC / "u_trap.json")
    fs = build_free_space(s)
    result, graph = sampling_search(kind, fs, s.start, s.goal, SamplingOptions(seconds=60, checks=3000))
    assert result.found and len(graph.nodes) == result.stats["vertices"] and len(graph.edges)
    a, b = graph.nodes[graph.edges[:, 0]], graph.nodes[graph.edges[:, 1]]
    assert fs.segments_free_exact(a, b).all()  # every edge passed the exact motion check
    assert (graph.edges[:, 0] < graph.edges[:, 1]).all() and len(np.unique(graph.edges, axis=0)) == len(graph.edges)
    nodes = {tuple(p) for p in graph.nodes}
    assert all(tuple(p) in nodes for p in result.path)  # the path runs over the graph's own nodes


def test_the_voronoi_roadmap_kept_for_display_keeps_its_clearance():
    from dapf_core.sampling.voronoi import voronoi_search

    s = load_scenario(STATIC / "maze.json")
    fs = build_free_space(s)
    result, roadmap = voronoi_search(fs, s.start, s.goal)
    assert result.found and len(roadmap.edges) == result.stats["edges"]
    a, b = roadmap.nodes[roadmap.edges[:, 0]], roadmap.nodes[roadmap.edges[:, 1]]
    assert fs.segments_free_exact(a, b).all() and (roadmap.clearance > 0).all()
    union = obstacle_union(s)
    for k in np.random.default_rng(0).choice(len(a), 50, replace=False):
        assert roadmap.clearance[k] == pytest.approx(shapely.distance(LineString([a[k], b[k]]), union), rel=1e-9)
