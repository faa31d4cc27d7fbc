"""plan_all: run DAPF, its pruning and tightening, and the visibility graph on one scenario."""

from __future__ import annotations

import time
from dataclasses import dataclass, replace

from .budget import Budget, TimeLimitReached
from .dapf import dapf_plan
from .field import Field, FieldParams
from .freespace import FreeSpace, build_free_space
from .geometry import polyline_length
from .join import shortest_union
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
    time_limit: float | None = None,
) -> Plans:
    """Plan all four; pass a `cache` (or a cached `free_space`/`graph` of the same obstacles)
    to reuse what does not depend on start and goal.

    Each result's `seconds` is that planner's own time: DAPF and VG each include building the
    free space (each needs it alone); pruning excludes the DAPF run it prunes, tightening
    excludes both. `pruning` chooses the post-processing: "tight" (pruning then tightening),
    "pruned" (the paper's pruning only) or "none". With `time_limit` (seconds), DAPF with its
    post-processing and the VG each stop when their own budget is spent and answer
    found: false, "stopped at the time limit of ... s".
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
    memo = memo if memo is not None else {}  # the second descent reuses the first one's grid
    build_seconds = time.perf_counter() - t0

    t_dapf = time.perf_counter()
    try:
        dapf, field, pruned, tight = _dapf_all(scenario, free_space, params, memo, pruning, Budget.start(time_limit))
        dapf = _add_seconds(dapf, build_seconds)
    except TimeLimitReached as stop:
        field = None
        dapf = not_found(str(stop), build_seconds + time.perf_counter() - t_dapf, local_minima=0)
        pruned, tight = not_found(str(stop)), not_found(str(stop))

    if run_vg:
        t3 = time.perf_counter()
        graph = graph or VisibilityGraph(free_space)
        try:
            vg = graph.shortest_path(scenario.start, scenario.goal, Budget.start(time_limit))
        except TimeLimitReached as stop:
            vg = not_found(str(stop), time.perf_counter() - t3)
        vg = _add_seconds(vg, build_seconds + (time.perf_counter() - t3) - vg.seconds)
    else:
        vg = not_found("not run")
    return Plans(dapf, pruned, tight, vg, field, free_space)


def _dapf_all(scenario, free_space, params, memo, pruning, budget):
    """DAPF (one or two descents) with its pruning and tightening, all within one budget.

    With two descents there are three candidates: each descent's pruned path, and the paper's
    pruning of the shortest walk over both (they cross; the walk may switch at a crossing).
    All are tightened (sharing their worked-out triples) and the candidate with the shortest
    tight path supplies both `pruned` and `tight`, so tight always wraps what pruned wraps
    (among those whose pruned path is no longer than the start's raw path).
    """
    dapf, field = dapf_plan(scenario, free_space, params, memo, budget)
    if not dapf.found:
        return dapf, field, not_found("no DAPF path to prune"), not_found("no DAPF path to tighten")
    raws = [("start", dapf.path)]
    if params.descents_used == 2:
        # The same field with the roles swapped: a descent from the goal often wraps the
        # obstacles on better sides.
        back, _ = dapf_plan(replace(scenario, start=scenario.goal, goal=scenario.start), free_space, params, memo, budget)
        if back.found:
            raws.append(("goal", back.path[::-1].copy()))
        dapf = PlanResult(True, dapf.path, dapf.seconds + back.seconds, {**dapf.stats, "descents": 2}, dapf.reason)
    if pruning == "none":
        return dapf, field, not_found("pruning is off"), not_found("tightening is off")
    t1 = time.perf_counter()
    candidates = [(source, prune(path, free_space, budget)) for source, path in raws]
    if len(candidates) == 2:
        joined = shortest_union([path for _, path in candidates])
        shorter = polyline_length(joined) < min(polyline_length(path) for _, path in candidates) - 1e-9
        if shorter and free_space.path_is_free(joined):  # crossing points are rounded: checked
            candidates.append(("both", prune(joined, free_space, budget)))
    prune_seconds = time.perf_counter() - t1
    if pruning != "tight":
        source, best = min(candidates, key=lambda c: polyline_length(c[1]))
        return dapf, field, found_path(best, prune_seconds, descent_from=source), not_found("tightening is off")
    # The shortest pruned path does not always tighten to the shortest (the L-shaped trap).
    # Only candidates whose pruned path is no longer than the start's raw one: `pruned` is
    # never longer than `dapf` (the start's own candidate always qualifies).
    raw_length = polyline_length(dapf.path) + 1e-9
    candidates = [c for i, c in enumerate(candidates) if i == 0 or polyline_length(c[1]) <= raw_length]
    t2 = time.perf_counter()
    known: dict = {}
    tight_paths = [tighten(path, free_space, budget=budget, known=known) for _, path in candidates]
    tight_seconds = time.perf_counter() - t2
    k = min(range(len(tight_paths)), key=lambda i: polyline_length(tight_paths[i]))
    source = candidates[k][0]
    pruned = found_path(candidates[k][1], prune_seconds, descent_from=source)
    return dapf, field, pruned, found_path(tight_paths[k], tight_seconds, descent_from=source)


def _add_seconds(result: PlanResult, extra: float) -> PlanResult:
    return PlanResult(result.found, result.path, result.seconds + extra, result.stats, result.reason)
