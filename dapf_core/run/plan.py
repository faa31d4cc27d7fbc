"""plan: every registered planner on one scenario, sharing the free space and a cache."""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field as dataclass_field, replace
from typing import Any

from ..field.potential import Field
from ..geometry.configuration import configuration_space, path_clearance, radius_problem
from ..geometry.freespace import FreeSpace, build_free_space
from ..paths.pipeline import PipelineMemo
from ..result import PlanResult
from ..sampling.options import SamplingOptions
from ..scenarios.params import FieldParams, Pruning, check_pruning
from ..scenarios.scenario import Scenario, ScenarioError
from ..visibility.graph import VisibilityGraph
from .planners import ALL_PLANNERS, PLANNERS, RUNS, PlanContext, RunOutput, planners_problem


@dataclass(frozen=True, eq=False)
class Plans:
    """Every planner's answer for one scenario (`plans.vg`, `plans["vg"]`), plus what the app
    draws: the DAPF field grid (None when no grid was built), the free space and the visibility
    graph the VG searched, the scenario the planners saw (`space`: for a disc robot the
    configuration space, bounds shrunk and obstacles grown; else the scenario itself), and every
    run's display extras by key (`extras`: e.g. `rrt_star_graph`, an OMPL planner's tree or
    roadmap with `nodes` (N, 2) and `edges` (E, 2); `voronoi_roadmap`)."""

    results: Mapping[str, PlanResult]
    field: Field | None
    free_space: FreeSpace
    graph: VisibilityGraph | None = None  # the VG run's graph (the cache's, when one was given)
    space: Scenario | None = None
    extras: Mapping[str, Any] = dataclass_field(default_factory=dict)  # what each run kept for display

    def __getitem__(self, name: str) -> PlanResult:
        return self.results[name]

    def __getattr__(self, name: str) -> PlanResult:
        results = self.__dict__.get("results")
        if results is not None and name in results:
            return results[name]
        raise AttributeError(name)

    def to_json(self) -> dict[str, Any]:
        """The `dapf plan --json` form: one object per planner, in the registry's order, each with
        its path's clearance (computed here for a point robot's plan, which does not keep it)."""
        out = {}
        for name, result in self.results.items():
            if "clearance" not in result.stats:
                result = replace(result, stats={**result.stats, "clearance": self.clearance(name)})
            out[name] = result.to_json()
        return out

    def clearance(self, name: str) -> float | None:
        """Planner `name`'s path's least distance to the obstacles and bounds (None: not found)."""
        result = self.results[name]
        if "clearance" in result.stats or not result.found or self.space is None:
            return result.stats.get("clearance")
        return path_clearance(self.space.bounds, self.space.obstacles, result.path)


class PlanCache:
    """What depends only on bounds and obstacles, kept across plans while they stay the same.

    The free space, the visibility graph (its node-pair visibility), the grids and the field's
    obstacle term: a drag of start or goal then re-plans without rebuilding any of them. Any
    change of bounds or obstacles empties it. Not thread-safe: one per session.
    """

    def __init__(self) -> None:
        self._key: tuple | None = None
        self.free_space: FreeSpace | None = None
        self.graph: VisibilityGraph | None = None
        self.grids = PipelineMemo()
        self.hits = 0  # plans that reused everything (tests read it)

    def prepare(self, scenario: Scenario) -> tuple[FreeSpace, VisibilityGraph, PipelineMemo]:
        """The free space, graph and grid memo of `scenario`'s obstacles (rebuilt when they changed)."""
        key = (tuple(scenario.bounds), scenario.obstacles)
        if key != self._key or self.free_space is None or self.graph is None:
            self._key = key
            self.free_space = build_free_space(scenario)
            self.graph = VisibilityGraph(self.free_space)
            self.grids = PipelineMemo()
            self.grids.route_graph = self.graph  # DAPF's routed passages search the same graph
        else:
            self.hits += 1
        return self.free_space, self.graph, self.grids


def plan(
    scenario: Scenario,
    params: FieldParams | None = None,
    *,
    pruning: Pruning = "tight",
    time_limit: float | None = None,
    cache: PlanCache | None = None,
    trace: bool = False,
    planners: Sequence[str] | None = None,
    sampling: SamplingOptions | None = None,
) -> Plans:
    """Run every planner of the registry on `scenario`; returns their `Plans`.

    `params` defaults to the scenario file's own (else the paper's rules). `pruning` chooses the
    post-processing of DAPF: "tight" (pruning then tightening), "pruned" (the paper's pruning
    only) or "none". With `time_limit` (seconds), each planner run stops when its own budget is
    spent and answers found: false, "stopped at the time limit of ... s". A `cache` (one per
    caller, e.g. per app tab) reuses what does not depend on start and goal. With `trace`,
    `plans.dapf.traces` records each DAPF descent step by step (trace.py). `planners` names
    the planners to run (default: `PLANNERS`; the on-request ones of `ON_REQUEST` only when
    named; ValueError for an unknown name or a missing extra); `sampling` sets the budget and
    seed of OMPL's planners.

    Each result's `seconds` is that planner's own time: DAPF and VG each include building the
    free space (each needs it alone); pruning excludes the DAPF run it prunes, tightening
    excludes both.

    With `params.robot_radius` R > 0 every planner plans in the configuration space of a disc of
    radius R (configuration.py; its growing counts in the build time); a radius that does not
    fit the scene, or start or goal closer than R to an obstacle or the bounds, raises
    ScenarioError. Each result's `stats["clearance"]` is its path's least distance to the
    original obstacles and bounds (None when not found); DAPF's `params` report the radius.
    """
    pruning = check_pruning(pruning)
    chosen = tuple(dict.fromkeys(planners)) if planners is not None else tuple(p.name for p in PLANNERS)  # registered ones too
    problem = planners_problem(chosen)
    if problem:
        raise ValueError(f"planners: {problem}")
    selected = [p for p in ALL_PLANNERS if p.name in chosen]
    params = params or FieldParams.from_scenario(scenario)
    t0 = time.perf_counter()
    original, radius = scenario, float(params.robot_radius)
    if radius > 0:
        too_close = radius_problem(scenario.bounds, scenario.obstacles, {"start": scenario.start, "goal": scenario.goal},
                                   radius)
        if too_close is not None:
            raise ScenarioError("plan", too_close[0], too_close[1])
        scenario = configuration_space(scenario, radius)
    if cache is not None:
        free_space, graph, memo = cache.prepare(scenario)
    else:
        free_space, graph, memo = build_free_space(scenario), None, PipelineMemo()  # the second descent reuses the grid
    done: dict[str, RunOutput] = {}  # each run sees the runs before it (classic descends DAPF's field)
    ctx = PlanContext(scenario, free_space, params, pruning, time_limit, memo, graph, time.perf_counter() - t0, done,
                      trace, sampling or SamplingOptions())
    results: dict[str, PlanResult] = {}
    extras: dict[str, Any] = {}
    for run_name in dict.fromkeys(p.run for p in selected):
        out = done[run_name] = RUNS[run_name](ctx)
        results.update(out.results)
        extras.update(out.extras)
    ordered = {p.name: results[p.name] for p in selected}
    if radius > 0:  # the margin a disc robot keeps (for a point robot `to_json` works it out when asked)
        ordered = {name: _with_clearance(r, original) for name, r in ordered.items()}
    if "dapf" in ordered:
        dapf = ordered["dapf"]
        ordered["dapf"] = replace(dapf, stats={**dapf.stats, "params": {**dapf.stats.get("params", {}), "robot_radius": radius}})
    return Plans(ordered, extras.get("field"), free_space, extras.get("graph"), scenario, extras)


def _with_clearance(result: PlanResult, scenario: Scenario) -> PlanResult:
    """`result` with its path's clearance from `scenario`'s obstacles and bounds in its stats."""
    distance = path_clearance(scenario.bounds, scenario.obstacles, result.path) if result.found else None
    return replace(result, stats={**result.stats, "clearance": distance})

