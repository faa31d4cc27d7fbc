"""DAPF with its post-processing: one or two descents, pruning, the joined walk, tightening."""

from __future__ import annotations

import time
from dataclasses import replace

import numpy as np

from ..budget import Budget
from ..descent.dapf import DescentMemo, dapf_descent, dapf_plan
from ..descent.gridpath import NeckGraph, grid_shortest_path, neck_graph
from ..field.portals import NECK_CELLS
from ..field.potential import Field
from ..geometry.freespace import FreeSpace
from ..geometry.necks import neck_waypoints
from ..geometry.predicates import polyline_length
from ..result import PlanResult, found_path, not_found
from ..scenarios.params import FieldParams, Pruning
from ..scenarios.scenario import Scenario
from .join import shortest_union
from .prune import prune
from .pull import pull_through
from .tighten import TautMemo, tighten

_LINK_NECKS = 10.0  # neck points up to this many neck widths apart may be joined (a slit's two mouths)
# A tight path at most this many times the straight start-goal distance (a lower bound on every
# path) is within that factor of the optimum; a longer one is compared with the grid's shortest path.
CERTIFIED = 1.05


class PipelineMemo(DescentMemo):
    """A DescentMemo plus what the post-processing keeps with the obstacles: the neck waypoints
    for pull-through (by neck width) and those points as grid vertices (by grid)."""

    def __init__(self) -> None:
        super().__init__()
        self.necks: dict[float, np.ndarray] = {}
        self.neck_graphs: dict[tuple, NeckGraph] = {}


def dapf_pipeline(
    scenario: Scenario, free_space: FreeSpace, params: FieldParams, memo: PipelineMemo, pruning: Pruning, budget: Budget,
    trace: bool = False,
) -> tuple[PlanResult, Field | None, PlanResult, PlanResult]:
    """DAPF (one or two descents) with its pruning and tightening, all within one budget.

    With two descents there are three candidates: each descent's pruned path, and the paper's
    pruning of the shortest walk over both (they cross; the walk may switch at a crossing).
    All are tightened (sharing their worked-out triples) and the candidate with the shortest
    tight path supplies both `pruned` and `tight` (among those whose pruned path is no longer
    than the start's raw path); `tight` may then change sides at a neck (`pull_through`).
    Last, when that tight path is longer than CERTIFIED times the straight start-goal distance
    (so not certified near-optimal by that lower bound: the descent may have taken a far door),
    the shortest path over the same grid and passages (gridpath.py), pruned and tightened the
    same way, supplies `tight` when it is shorter and free (`descent_from` "grid"; `pruned`
    stays the descents'). `tight.stats["descent_length"]` is the descents' tight length, and
    `grid_length` the grid candidate's, when it ran.
    With `trace`, the DAPF result carries each descent's DescentTrace (`traces`).
    """
    dapf, field, setup = dapf_descent(scenario, free_space, params, memo, budget, trace="start" if trace else None)
    if not dapf.found:
        return dapf, field, not_found("no DAPF path to prune"), not_found("no DAPF path to tighten")
    raws = [("start", dapf.path)]
    if params.descents_used == 2:
        # The same field with the roles swapped: a descent from the goal often wraps the
        # obstacles on better sides.
        back, _ = dapf_plan(replace(scenario, start=scenario.goal, goal=scenario.start), free_space, params, memo, budget,
                            trace="goal" if trace else None)
        if back.found:
            raws.append(("goal", back.path[::-1].copy()))
        dapf = replace(dapf, seconds=dapf.seconds + back.seconds, stats={**dapf.stats, "descents": 2},
                       traces=dapf.traces + back.traces)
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
    worked = TautMemo()
    tight_paths = [tighten(path, free_space, budget=budget, memo=worked) for _, path in candidates]
    k = min(range(len(tight_paths)), key=lambda i: polyline_length(tight_paths[i]))
    source = candidates[k][0]

    def neck_points(width: float):
        if width not in memo.necks:
            memo.necks[width] = neck_waypoints(free_space, width, _LINK_NECKS * width, budget.check)
        return memo.necks[width]

    def through_necks(path):  # change sides at a neck the path goes around, when shorter
        if field is None:
            return path
        width = NECK_CELLS * max(field.spacing)
        pulled = pull_through(path, free_space, neck_points(width), _LINK_NECKS * width, budget)
        if pulled is not path:
            pulled = tighten(pulled, free_space, budget=budget, memo=worked)
        return pulled if polyline_length(pulled) < polyline_length(path) else path

    best = through_necks(tight_paths[k])
    descent_length, tight_from, tried = polyline_length(best), source, {}
    if setup is not None and descent_length > CERTIFIED * float(np.hypot(*np.subtract(scenario.goal, scenario.start))):
        key = (setup.field.spacing, setup.field.shape)  # the neck graph of the grid, kept with it
        if key not in memo.neck_graphs:
            width = NECK_CELLS * max(setup.field.spacing)
            memo.neck_graphs[key] = neck_graph(setup.field, neck_points(width), free_space, _LINK_NECKS * width,
                                               budget.check)
        # The near door the greedy descent may have missed:
        grid = grid_shortest_path(setup, scenario.start, scenario.goal, memo.neck_graphs[key], budget)
        if grid is not None:
            grid = prune(grid, free_space, budget)
            grid = through_necks(tighten(grid, free_space, budget=budget, memo=worked))
            grid = prune(grid, free_space, budget)  # a waypoint tightening left may now be in sight
            tried = {"grid_length": polyline_length(grid)}
            if polyline_length(grid) < descent_length * (1 - 1e-9) and free_space.path_is_free(grid):
                best, tight_from = grid, "grid"
    tight_seconds = time.perf_counter() - t2
    pruned = found_path(candidates[k][1], prune_seconds, descent_from=source)
    extra = {"tightening": _tightening_passes(candidates[k][1], best, free_space, worked)} if trace else {}
    return dapf, field, pruned, found_path(best, tight_seconds, descent_from=tight_from, descent_length=descent_length,
                                           **tried, **extra)


def _tightening_passes(pruned, tight, free_space: FreeSpace, worked: TautMemo) -> list[list[list[float]]]:
    """The pruned path pulled taut pass by pass, ending at `tight` (for a replay; the worked-out
    triples make it cheap to redo)."""
    passes: list = []
    tighten(pruned, free_space, memo=worked, passes=passes)
    if not passes or passes[-1].shape != tight.shape or not (passes[-1] == tight).all():
        passes.append(tight)  # changed sides at a neck after the passes, or the grid's path won
    return [p.tolist() for p in passes]
