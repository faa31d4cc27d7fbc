"""plan_all: run DAPF, its pruning and tightening, and the visibility graph on one scenario."""

from __future__ import annotations

import time
from dataclasses import dataclass

from .dapf import dapf_plan
from .field import Field, FieldParams
from .freespace import FreeSpace, build_free_space
from .prune import prune, tighten
from .result import PlanResult, found_path, not_found
from .scenario import Scenario
from .visibility import VisibilityGraph

PLANNERS = ("dapf", "pruned", "tight", "vg")
PRUNING = ("tight", "pruned", "none")  # both passes, the paper's pruning only, neither


@dataclass(frozen=True, eq=False)
class Plans:
    """The four answers for one scenario, plus what the app draws (field grid, free space)."""

    dapf: PlanResult
    pruned: PlanResult
    tight: PlanResult
    vg: PlanResult
    field: Field | None
    free_space: FreeSpace

    def to_json(self) -> dict:
        return {name: getattr(self, name).to_json() for name in PLANNERS}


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
        self.memo: dict = {}
        self.hits = 0

    def prepare(self, scenario: Scenario) -> None:
        key = (tuple(scenario.bounds), scenario.obstacles)
        if key == self._key:
            self.hits += 1
            return
        self._key = key
        self.free_space = build_free_space(scenario)
        self.graph = VisibilityGraph(self.free_space)
        self.memo = {}


def plan_all(
    scenario: Scenario,
    params: FieldParams | None = None,
    *,
    free_space: FreeSpace | None = None,
    graph: VisibilityGraph | None = None,
    run_vg: bool = True,
    cache: PlanCache | None = None,
    pruning: str = "tight",
) -> Plans:
    """Plan all four; pass a `cache` (or a cached `free_space`/`graph` of the same obstacles)
    to reuse what does not depend on start and goal.

    Each result's `seconds` is that planner's own time: DAPF and VG each include building the
    free space (each needs it alone); pruning excludes the DAPF run it prunes, tightening
    excludes both. `pruning` chooses the post-processing: "tight" (pruning then tightening),
    "pruned" (the paper's pruning only) or "none".
    """
    if pruning not in PRUNING:
        raise ValueError(f"pruning: unknown option {pruning!r} (known: {', '.join(PRUNING)})")
    params = params or FieldParams.from_scenario(scenario)
    t0 = time.perf_counter()
    memo = None
    if cache is not None:
        cache.prepare(scenario)
        free_space, graph, memo = cache.free_space, cache.graph, cache.memo
    free_space = free_space or build_free_space(scenario)
    build_seconds = time.perf_counter() - t0

    dapf, field = dapf_plan(scenario, free_space, params, memo)
    dapf = _add_seconds(dapf, build_seconds)
    if dapf.found and pruning != "none":
        t1 = time.perf_counter()
        pruned_path = prune(dapf.path, free_space)
        pruned = found_path(pruned_path, time.perf_counter() - t1)
        if pruning == "tight":
            t2 = time.perf_counter()
            tight = found_path(tighten(pruned_path, free_space), time.perf_counter() - t2)
        else:
            tight = not_found("tightening is off")
    elif dapf.found:
        pruned = not_found("pruning is off")
        tight = not_found("tightening is off")
    else:
        pruned = not_found("no DAPF path to prune")
        tight = not_found("no DAPF path to tighten")

    if run_vg:
        t3 = time.perf_counter()
        graph = graph or VisibilityGraph(free_space)
        vg = graph.shortest_path(scenario.start, scenario.goal)
        vg = _add_seconds(vg, build_seconds + (time.perf_counter() - t3) - vg.seconds)
    else:
        vg = not_found("not run")
    return Plans(dapf, pruned, tight, vg, field, free_space)


def _add_seconds(result: PlanResult, extra: float) -> PlanResult:
    return PlanResult(result.found, result.path, result.seconds + extra, result.stats, result.reason)
