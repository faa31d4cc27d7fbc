"""The paper's experiment (Section 4): seeded random scenes per obstacle count, every planner
timed and measured, written as a CSV of runs, a Markdown report (Tables 1-3 beside the
paper's numbers, success rates) and plots in the style of Figs. 6-9.

The unit of work is one scene (`run_scene`); it runs in this process, in `--jobs` worker
processes or on a Dask cluster through the same `concurrent.futures` interface. Each finished
scene's rows are appended to the CSV at once, so an interrupted run keeps them and `resume`
skips them. The report and plots are computed from the CSV alone.
"""

from __future__ import annotations

import csv
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import Executor, ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path

from ..run.plan import plan
from ..run.planners import PLANNER_NAMES
from ..sampling.options import SamplingOptions
from ..scenarios.params import FieldParams, FieldPreset
from ..scenarios.random import random_scenario
from .report import write_outputs
from .runs import COLUMNS, CSV_NAME, read_runs


@dataclass(frozen=True)
class SceneTask:
    """One random scene of the experiment: `seed` makes it reproducible on any machine."""

    n: int
    index: int
    seed: int

    @property
    def scene(self) -> str:
        return f"n{self.n}-s{self.index}"


def scene_tasks(counts: Iterable[int], scenes: int, seed: int = 0) -> list[SceneTask]:
    """Every (count, scene) pair; scene k of count n uses seed `seed * 1_000_003 + n * 1000 + k`."""
    return [SceneTask(n, k, seed * 1_000_003 + n * 1000 + k) for n in counts for k in range(scenes)]


_warm = False


def run_scene(task: SceneTask, field: FieldPreset = "short", planners: tuple[str, ...] = PLANNER_NAMES,
              sampling_seconds: float = 0.5) -> list[dict]:
    """Plan one scene with `planners` (the sampling ones seeded with the scene's seed, each
    within `sampling_seconds`); one CSV row per planner, with its path's clearance."""
    global _warm
    if not _warm:  # a process's first plan pays one-off costs (imports, caches): keep them out of the times
        plan(random_scenario(20, 1), FieldParams(field=field))
        _warm = True
    scenario = random_scenario(task.n, task.seed)
    plans = plan(scenario, FieldParams(field=field), planners=planners,
                 sampling=SamplingOptions(sampling_seconds, seed=task.seed))
    dapf = plans.results.get("dapf")
    grid = dapf.stats.get("params", {}).get("grid") if dapf is not None and dapf.found else None
    rows = []
    for planner in planners:
        r = getattr(plans, planner)
        rows.append({
            "scene": task.scene, "n": task.n, "seed": task.seed, "planner": planner, "found": int(r.found),
            "length": f"{r.length:.6f}" if r.found else "", "seconds": f"{r.seconds:.6f}",
            "local_minima": r.stats.get("local_minima", 0) if planner == "dapf" else "",
            "grid": f"{grid[0]}x{grid[1]}" if grid and planner == "dapf" else "", "field": field,
            "clearance": f"{plans.clearance(planner):.6f}" if r.found and plans.clearance(planner) is not None else "",
        })
    return rows




def _results(todo: list[SceneTask], field: FieldPreset, jobs: int, executor: str | None,
             planners: tuple[str, ...] = PLANNER_NAMES, sampling_seconds: float = 0.5) -> Iterator[list[dict]]:
    """Rows of each scene as it finishes: inline, in worker processes, or on a Dask cluster."""
    if executor is None and jobs <= 1:
        for task in todo:
            yield run_scene(task, field, planners, sampling_seconds)
        return
    client = None
    if executor is not None:
        from distributed import Client  # optional extra: pip install 'dapf[cluster]'

        client = Client(executor)
        pool: Executor = client.get_executor()
    else:
        pool = ProcessPoolExecutor(max_workers=jobs)
    futures = [pool.submit(run_scene, task, field, planners, sampling_seconds) for task in todo]
    try:
        for future in as_completed(futures):
            yield future.result()
    finally:
        for future in futures:
            future.cancel()
        if client is not None:
            client.close()
        else:
            pool.shutdown(wait=False, cancel_futures=True)


def run_bench(
    counts: Iterable[int],
    scenes: int,
    out: Path,
    seed: int = 0,
    jobs: int = 1,
    field: FieldPreset = "short",
    resume: bool = False,
    executor: str | None = None,
    progress: Callable[[int, int], Callable[[int], None]] | None = None,
    planners: tuple[str, ...] = PLANNER_NAMES,
    sampling_seconds: float = 0.5,
) -> dict:
    """Run (or finish, with `resume`) the experiment into `out`; returns what it did.

    `planners` chooses the rows (default: the default set; add e.g. `rrt_star`, `voronoi`),
    `sampling_seconds` is the budget of each sampling planner per scene.

    `progress(total, already_done)` may return a callback called with the number of scenes
    finished since the last call (a tqdm bar's `update`). Ctrl-C stops it after writing the
    report of the rows finished so far; the exception is re-raised.
    """
    out.mkdir(parents=True, exist_ok=True)
    csv_path = out / CSV_NAME
    tasks = scene_tasks(counts, scenes, seed)
    done = set()
    if resume:
        by_scene: dict[tuple[str, int], set] = {}
        for row in read_runs(csv_path):
            if row["field"] == field:
                by_scene.setdefault((row["scene"], row["seed"]), set()).add(row["planner"])
        done = {key for key, have in by_scene.items() if have >= set(planners)}
    elif csv_path.exists():
        csv_path.unlink()
    todo = [t for t in tasks if (t.scene, t.seed) not in done]
    update = progress(len(tasks), len(tasks) - len(todo)) if progress else (lambda k: None)
    new_file = not csv_path.exists()
    with csv_path.open("a", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=COLUMNS)
        if new_file:
            writer.writeheader()
        try:
            for rows in _results(todo, field, jobs, executor, planners, sampling_seconds):
                writer.writerows(rows)
                f.flush()  # an interrupted run keeps every finished scene
                update(1)
        finally:
            f.flush()
            write_outputs(out)
    return {"scenes": len(tasks), "skipped": len(tasks) - len(todo), "csv": csv_path}



