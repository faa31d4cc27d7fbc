"""The planner registry: one entry per planner, naming it, drawing it and saying how it runs.

A planner run (`Planner.run`) takes one `PlanContext` and returns the `PlanResult`s it
produces, by name: the DAPF run yields the raw descent and its pruned and tight paths, the
visibility graph one path, the classic potential field (classic.py) its steepest descent on the
DAPF run's field. Runs go in the order their planners first appear; a run sees the outputs of
the runs before it (`PlanContext.earlier`). `plan` (plan.py), `dapf plan`, the bench and the app iterate over
`PLANNERS`, so a new planner is its own module plus one entry here, or, from outside the
package, one `register(planner, run)` call before planning (examples/04_add_a_planner.py).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field as dataclass_field
from typing import Any, Literal

from ..budget import Budget, TimeLimitReached
from ..descent.classic import classic_plan
from ..geometry.freespace import FreeSpace
from ..paths.pipeline import PipelineMemo, dapf_pipeline
from ..result import PlanResult, not_found
from ..scenarios.params import FieldParams, Pruning
from ..scenarios.scenario import Scenario
from ..visibility.graph import VisibilityGraph


@dataclass(frozen=True)
class PlanContext:
    """What one plan gives every planner run: the scenario and its free space, the parameters,
    the pruning option, the time limit, what may be reused across plans (`memo`, `graph`), the
    time spent building the free space (each planner counts it in its own time), the outputs
    of the runs already done in this plan, by run key (`earlier`, filled in as they finish), and
    whether to record DAPF's descents (`trace`)."""

    scenario: Scenario
    free_space: FreeSpace
    params: FieldParams
    pruning: Pruning
    time_limit: float | None
    memo: PipelineMemo
    graph: VisibilityGraph | None
    build_seconds: float
    earlier: Mapping[str, RunOutput] = dataclass_field(default_factory=dict)
    trace: bool = False  # record DAPF's descents step by step (DescentTrace)


@dataclass(frozen=True)
class RunOutput:
    """A planner run's results by name, and what it leaves for display (e.g. the DAPF field)."""

    results: Mapping[str, PlanResult]
    extras: Mapping[str, Any]


LineStyle = Literal["solid", "dashed", "dotted", "outlined"]


@dataclass(frozen=True)
class Planner:
    """One path a plan answers: its key (`dapf plan --json`, `Plans`), label and display style
    (a colour of the Okabe-Ito palette, told apart by colour-blind viewers and on projectors, and
    a line style), and the run that produces it (several planners may share one run)."""

    name: str
    label: str
    color: tuple[int, int, int]
    line: LineStyle
    run: str  # the key of the run in RUNS


def run_dapf(ctx: PlanContext) -> RunOutput:
    """DAPF with its pruning and tightening; its field is kept for the app's surface."""
    t0 = time.perf_counter()
    try:
        dapf, field, pruned, tight = dapf_pipeline(ctx.scenario, ctx.free_space, ctx.params, ctx.memo, ctx.pruning,
                                                   Budget.start(ctx.time_limit), ctx.trace)
    except TimeLimitReached as stop:
        seconds = ctx.build_seconds + time.perf_counter() - t0
        return RunOutput({"dapf": not_found(str(stop), seconds, local_minima=0), "pruned": not_found(str(stop)),
                          "tight": not_found(str(stop))}, {"field": None})
    return RunOutput({"dapf": dapf.plus_seconds(ctx.build_seconds), "pruned": pruned, "tight": tight},
                     {"field": field})


def run_vg(ctx: PlanContext) -> RunOutput:
    """The exact visibility graph's shortest path (reusing a cached graph of the same obstacles);
    the graph is kept for display (the app's graph layer)."""
    t0 = time.perf_counter()
    graph = ctx.graph or VisibilityGraph(ctx.free_space)  # not DAPF's route graph: a cold VG is timed alone
    try:
        vg = graph.shortest_path(ctx.scenario.start, ctx.scenario.goal, Budget.start(ctx.time_limit))
    except TimeLimitReached as stop:
        vg = not_found(str(stop))
    return RunOutput({"vg": vg.with_seconds(ctx.build_seconds + time.perf_counter() - t0)}, {"graph": graph})


def run_classic(ctx: PlanContext) -> RunOutput:
    """The classic potential field: steepest descent, no memory, on the DAPF run's field.

    The field comes from the DAPF run of this plan (run before it); run alone, it runs DAPF
    first. Its time is the descent alone (the field is DAPF's, timed there). Without a field
    (goal unreachable, time limit, no grid joins start and goal) it answers DAPF's reason.
    """
    dapf_out = ctx.earlier.get("dapf") or run_dapf(ctx)
    t0 = time.perf_counter()
    grid, dapf = dapf_out.extras.get("field"), dapf_out.results["dapf"]
    if grid is None and not dapf.found:
        return RunOutput({"classic": not_found(dapf.reason or "no potential field to descend", steps=0)}, {})
    try:
        classic = classic_plan(ctx.scenario, ctx.free_space, grid, Budget.start(ctx.time_limit))
    except TimeLimitReached as stop:
        classic = not_found(str(stop), time.perf_counter() - t0, steps=0)
    return RunOutput({"classic": classic}, {})


RUNS: dict[str, Callable[[PlanContext], RunOutput]] = {"dapf": run_dapf, "vg": run_vg, "classic": run_classic}

PLANNERS: list[Planner] = [  # grown in place by `register`, so every importer sees the new entry
    Planner("dapf", "DAPF raw", (213, 94, 0), "solid", "dapf"),  # vermillion
    Planner("pruned", "DAPF pruned", (200, 60, 160), "dashed", "dapf"),  # reddish purple, saturated for projectors
    Planner("tight", "DAPF tight", (255, 255, 255), "outlined", "dapf"),  # white, black outline
    Planner("vg", "visibility graph (optimal)", (86, 180, 233), "dashed", "vg"),  # sky blue
    Planner("classic", "classic potential field", (240, 228, 66), "dotted", "classic"),  # yellow
]
PLANNER_NAMES: tuple[str, ...] = tuple(p.name for p in PLANNERS)  # the built-in planners (the bench's columns)
BY_NAME: dict[str, Planner] = {p.name: p for p in PLANNERS}


def register(planner: Planner, run: Callable[[PlanContext], RunOutput] | None = None) -> None:
    """Add `planner` after the registered ones: `plan`, `dapf plan` (its table and --json) then answer it.

    `run` is stored as the run `planner.run` names; omit it to share a registered run (a second
    path of the same run's results). Raises ValueError for a taken name or run key, or an unknown run.
    """
    if planner.name in BY_NAME:
        raise ValueError(f"planner: {planner.name!r} is already registered")
    if run is not None and planner.run in RUNS:
        raise ValueError(f"run: {planner.run!r} is already registered")
    if run is None and planner.run not in RUNS:
        raise ValueError(f"run: {planner.run!r} is not registered; pass its run function")
    if run is not None:
        RUNS[planner.run] = run
    PLANNERS.append(planner)
    BY_NAME[planner.name] = planner
