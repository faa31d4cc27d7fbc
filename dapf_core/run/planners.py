"""The planner registry: one entry per planner, naming it, drawing it and saying how it runs.

A planner run (`Planner.run`) takes one `PlanContext` and returns the `PlanResult`s it
produces, by name: the DAPF run yields the raw descent and its pruned and tight paths, the
visibility graph one path, the classic potential field (classic.py) its steepest descent on the
DAPF run's field. Runs go in the order their planners first appear; a run sees the outputs of
the runs before it (`PlanContext.earlier`). `plan` (plan.py), `dapf plan`, the bench and the app iterate over
`PLANNERS`, so a new planner is its own module plus one entry here, or, from outside the
package, one `register(planner, run)` call before planning (examples/04_add_a_planner.py).
`ON_REQUEST` holds the planners that run only when named (`plan(planners=...)`): OMPL's
sampling planners (extra `sampling`) and the Voronoi roadmap.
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
from ..sampling.ompl_planners import sampling_search
from ..sampling.options import EXTRA as SAMPLING_EXTRA, SamplingOptions, ompl_missing
from ..sampling.voronoi import voronoi_search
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
    sampling: SamplingOptions = SamplingOptions()  # budget and seed of the OMPL planners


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
    extra: str | None = None  # the optional dependency group it needs (None: always available)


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


def run_ompl(kind: str) -> Callable[[PlanContext], RunOutput]:
    """The run of one OMPL planner (sampling/ompl_planners.py) within its budget, capped by the
    plan's time limit; its tree or roadmap is kept for display (`<kind>_graph`, a SearchGraph)."""

    def run(ctx: PlanContext) -> RunOutput:
        seconds = min(ctx.sampling.seconds, ctx.time_limit or ctx.sampling.seconds)
        result, graph = sampling_search(kind, ctx.free_space, ctx.scenario.start, ctx.scenario.goal, ctx.sampling,
                                        seconds)
        return RunOutput({kind: result.plus_seconds(ctx.build_seconds)}, {f"{kind}_graph": graph})

    return run


def run_voronoi(ctx: PlanContext) -> RunOutput:
    """The maximum-clearance path over the Voronoi roadmap of the boundary (sampling/voronoi.py);
    the roadmap is kept for display (`voronoi_roadmap`)."""
    t0 = time.perf_counter()
    try:
        result, roadmap = voronoi_search(ctx.free_space, ctx.scenario.start, ctx.scenario.goal,
                                         Budget.start(ctx.time_limit))
    except TimeLimitReached as stop:
        result, roadmap = not_found(str(stop), time.perf_counter() - t0, clearance=None), None
    return RunOutput({"voronoi": result.plus_seconds(ctx.build_seconds)}, {"voronoi_roadmap": roadmap})


RUNS: dict[str, Callable[[PlanContext], RunOutput]] = {
    "dapf": run_dapf, "vg": run_vg, "classic": run_classic,
    "prm_star": run_ompl("prm_star"), "rrt_star": run_ompl("rrt_star"),
    "informed_rrt_star": run_ompl("informed_rrt_star"), "voronoi": run_voronoi,
}

PLANNERS: list[Planner] = [  # grown in place by `register`, so every importer sees the new entry
    Planner("dapf", "DAPF raw", (213, 94, 0), "solid", "dapf"),  # vermillion
    Planner("pruned", "DAPF pruned", (200, 60, 160), "dashed", "dapf"),  # reddish purple, saturated for projectors
    Planner("tight", "DAPF tight", (255, 255, 255), "outlined", "dapf"),  # white, black outline
    Planner("vg", "visibility graph (optimal)", (86, 180, 233), "dashed", "vg"),  # sky blue
    Planner("classic", "classic potential field", (240, 228, 66), "dotted", "classic"),  # yellow
]
# Planners that run only when asked for (`plan(planners=...)`, `dapf plan --planners`): each
# costs its budget (0.5 s by default) or a roadmap build, too slow for every drag in the app.
ON_REQUEST: tuple[Planner, ...] = (
    Planner("prm_star", "PRM* (OMPL)", (230, 159, 0), "dashed", "prm_star", SAMPLING_EXTRA),  # orange
    Planner("rrt_star", "RRT* (OMPL)", (0, 158, 115), "solid", "rrt_star", SAMPLING_EXTRA),  # bluish green
    Planner("informed_rrt_star", "Informed RRT* (OMPL)", (0, 114, 178), "dotted", "informed_rrt_star",
            SAMPLING_EXTRA),  # blue
    Planner("voronoi", "Voronoi roadmap (max clearance)", (160, 160, 160), "dashed", "voronoi"),  # grey
)
PLANNER_NAMES: tuple[str, ...] = tuple(p.name for p in PLANNERS)  # the built-in default set (the bench's columns)
ALL_PLANNERS: list[Planner] = [*PLANNERS, *ON_REQUEST]  # grown by `register` too
BY_NAME: dict[str, Planner] = {p.name: p for p in ALL_PLANNERS}


def all_names() -> tuple[str, ...]:
    """Every planner's key: the default set, those on request, and any registered since."""
    return tuple(p.name for p in ALL_PLANNERS)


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
    ALL_PLANNERS.append(planner)
    BY_NAME[planner.name] = planner


def available(names: tuple[str, ...] | None = None) -> tuple[str, ...]:
    """Those of `names` (default: every planner) whose extra is installed."""
    missing = ompl_missing()
    return tuple(n for n in (names if names is not None else all_names())
                 if not (BY_NAME[n].extra == SAMPLING_EXTRA and missing))


def planners_problem(names) -> str | None:
    """Why the planners `names` cannot run (an unknown name, a missing extra), else None."""
    unknown = [n for n in names if n not in BY_NAME]
    if unknown:
        return f"unknown planner {unknown[0]!r} (known: {', '.join(all_names())})"
    needs = [n for n in names if BY_NAME[n].extra == SAMPLING_EXTRA]
    missing = ompl_missing() if needs else None
    if missing:
        return f"{', '.join(needs)}: {missing}"
    return None
