"""`dapf bench --scen`: every planner on every query of a Moving AI `.scen` file, reported the
way Sturtevant's benchmark is: per bucket, each planner's length over the published 8-connected
optimum (any-angle paths come out below 1), its time and how often it found a path, and where a
planner's path was longer than the grid optimum.

Queries go out in chunks (each worker reads and polygonises the map once per chunk and plans
its queries with one PlanCache), inline, in worker processes or on a Dask cluster.
"""

from __future__ import annotations

import csv
from collections.abc import Callable, Iterator
from concurrent.futures import Executor, ProcessPoolExecutor, as_completed
from pathlib import Path

import numpy as np

from ..run.planners import PLANNER_NAMES

CSV_NAME = "scen_runs.csv"
REPORT_NAME = "scen_report.md"
COLUMNS = ["query", "bucket", "map", "planner", "found", "length", "seconds", "published_optimum", "over_optimum"]
CHUNK = 25  # queries per task


def run_queries(scen: str, maps_dir: str | None, numbers: list[int], field: str, time_limit: float | None) -> list[dict]:
    """The rows of the queries `numbers` (1-based) of a `.scen` file: one per query and planner."""
    from ..maps.load import scen_scenarios
    from ..run.plan import PlanCache, plan
    from ..scenarios.params import FieldParams

    wanted, rows, cache = set(numbers), [], PlanCache()
    for number, (query, scenario) in enumerate(scen_scenarios(scen, maps_dir), 1):
        if number not in wanted:
            continue
        plans = plan(scenario, FieldParams.from_scenario(scenario, field=field), time_limit=time_limit, cache=cache)
        for name in PLANNER_NAMES:
            r = plans[name]
            rows.append({"query": number, "bucket": query.bucket, "map": query.map, "planner": name,
                         "found": r.found, "length": r.length if r.found else None, "seconds": r.seconds,
                         "published_optimum": query.optimum,
                         "over_optimum": float(r.length or 0.0) / query.optimum if r.found and query.optimum > 0 else None})
    return rows


def _results(scen: str, maps_dir: str | None, chunks: list[list[int]], field: str, time_limit: float | None,
             jobs: int, executor: str | None) -> Iterator[list[dict]]:
    if executor is None and jobs <= 1:
        for chunk in chunks:
            yield run_queries(scen, maps_dir, chunk, field, time_limit)
        return
    client = None
    if executor is not None:
        from distributed import Client  # optional extra: pip install 'dapf[cluster]'

        client = Client(executor)
        pool: Executor = client.get_executor()
    else:
        pool = ProcessPoolExecutor(max_workers=jobs)
    futures = [pool.submit(run_queries, scen, maps_dir, chunk, field, time_limit) for chunk in chunks]
    try:
        for future in as_completed(futures):
            yield future.result()
    finally:
        if client is not None:
            client.close()
        else:
            pool.shutdown(wait=False, cancel_futures=True)


def run_scen_bench(scen, out: Path, maps_dir=None, jobs: int = 1, executor: str | None = None, field: str = "short",
                   time_limit: float | None = None, progress: Callable[[int], Callable[[int], object]] | None = None) -> dict:
    """Plan every query of `scen`, write OUT/scen_runs.csv and OUT/scen_report.md; returns counts.
    Every query is checked against its map first (a one-line MapError)."""
    from ..maps.load import scen_scenarios

    scen, maps = str(scen), None if maps_dir is None else str(maps_dir)
    count = sum(1 for _ in scen_scenarios(scen, maps))  # reads and checks every query and map now
    chunks = [list(range(a, min(a + CHUNK, count + 1))) for a in range(1, count + 1, CHUNK)]
    out.mkdir(parents=True, exist_ok=True)
    rows: list[dict] = []
    step = progress(count) if progress else None
    for chunk_rows in _results(scen, maps, chunks, field, time_limit, jobs, executor):
        rows.extend(chunk_rows)
        if step:
            step(len({r["query"] for r in chunk_rows}))
    rows.sort(key=lambda r: (r["query"], PLANNER_NAMES.index(r["planner"])))
    with open(out / CSV_NAME, "w", newline="") as handle:
        writer = csv.DictWriter(handle, COLUMNS)
        writer.writeheader()
        writer.writerows(rows)
    (out / REPORT_NAME).write_text(report(rows, scen), encoding="utf-8")
    return {"queries": count, "rows": len(rows)}


def report(rows: list[dict], scen: str = "") -> str:
    """Markdown: per bucket and planner, length / published optimum (mean, worst), found and time."""
    lines = [f"# {Path(scen).name or 'scenario'}: length over the published optimum, per bucket", "",
             "The published optimum is the shortest 8-connected grid path (no corner cutting); an any-angle path "
             "is at most as long, so its ratio is at most 1. `> grid` counts paths longer than the grid optimum. "
             "Times reuse each map's free space and visibility graph across its queries (one PlanCache per task).", "",
             "| bucket | planner | queries | found | mean length / optimum | worst | > grid | median s |",
             "|---:|---|---:|---:|---:|---:|---:|---:|"]
    longer: list[str] = []
    for bucket in sorted({r["bucket"] for r in rows}):
        for name in PLANNER_NAMES:
            group = [r for r in rows if r["bucket"] == bucket and r["planner"] == name]
            if not group:
                continue
            ratios = [r["over_optimum"] for r in group if r["over_optimum"] is not None]
            over = [r for r in group if r["over_optimum"] is not None and r["over_optimum"] > 1 + 1e-9]
            mean = f"{np.mean(ratios):.4f}" if ratios else "-"
            worst = f"{max(ratios):.4f}" if ratios else "-"
            lines.append(f"| {bucket} | {name} | {len(group)} | {sum(r['found'] for r in group)} | {mean} | {worst} | "
                         f"{len(over)} | {np.median([r['seconds'] for r in group]):.4f} |")
            longer.extend(f"- query {r['query']} (bucket {bucket}): {name} {r['length']:.4f} > grid optimum "
                          f"{r['published_optimum']:.4f} ({r['over_optimum']:.4f})" for r in over)
    lines += ["", "## Paths longer than the grid optimum", ""]
    lines += longer or ["None: every path found is at most the published 8-connected optimum."]
    return "\n".join(lines) + "\n"
