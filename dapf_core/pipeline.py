"""DAPF with its post-processing: one or two descents, pruning, the joined walk, tightening."""

from __future__ import annotations

import time
from dataclasses import replace

from .budget import Budget
from .dapf import dapf_plan
from .field import Field, FieldParams, GridMemo
from .freespace import FreeSpace
from .geometry import polyline_length
from .join import shortest_union
from .params import Pruning
from .portals import NECK_CELLS
from .prune import TautMemo, neck_waypoints, prune, pull_through, tighten
from .result import PlanResult, found_path, not_found
from .scenario import Scenario

_LINK_NECKS = 10.0  # neck points up to this many neck widths apart may be joined (a slit's two mouths)


def dapf_pipeline(
    scenario: Scenario, free_space: FreeSpace, params: FieldParams, memo: GridMemo, pruning: Pruning, budget: Budget,
    trace: bool = False,
) -> tuple[PlanResult, Field | None, PlanResult, PlanResult]:
    """DAPF (one or two descents) with its pruning and tightening, all within one budget.

    With two descents there are three candidates: each descent's pruned path, and the paper's
    pruning of the shortest walk over both (they cross; the walk may switch at a crossing).
    All are tightened (sharing their worked-out triples) and the candidate with the shortest
    tight path supplies both `pruned` and `tight` (among those whose pruned path is no longer
    than the start's raw path); `tight` may then change sides at a neck (`pull_through`).
    With `trace`, the DAPF result carries each descent's DescentTrace (`traces`).
    """
    dapf, field = dapf_plan(scenario, free_space, params, memo, budget, trace="start" if trace else None)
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
    best = tight_paths[k]
    if field is not None:  # change sides at a neck the descent went around, when shorter
        width = NECK_CELLS * max(field.spacing)
        if width not in memo.necks:
            memo.necks[width] = neck_waypoints(free_space, width, _LINK_NECKS * width)
        pulled = pull_through(best, free_space, memo.necks[width], _LINK_NECKS * width, budget)
        if pulled is not best:
            pulled = tighten(pulled, free_space, budget=budget, memo=worked)
            best = pulled if polyline_length(pulled) < polyline_length(best) else best
    tight_seconds = time.perf_counter() - t2
    pruned = found_path(candidates[k][1], prune_seconds, descent_from=source)
    extra = {"tightening": _tightening_passes(candidates[k][1], best, free_space, worked)} if trace else {}
    return dapf, field, pruned, found_path(best, tight_seconds, descent_from=source, **extra)


def _tightening_passes(pruned, tight, free_space: FreeSpace, worked: TautMemo) -> list[list[list[float]]]:
    """The pruned path pulled taut pass by pass, ending at `tight` (for a replay; the worked-out
    triples make it cheap to redo)."""
    passes: list = []
    tighten(pruned, free_space, memo=worked, passes=passes)
    if not passes or passes[-1].shape != tight.shape or not (passes[-1] == tight).all():
        passes.append(tight)  # changed sides at a neck after the passes
    return [p.tolist() for p in passes]
