"""`dapf bench`: the paper's experiment (or a Moving AI scenario file), its options checked first."""

from __future__ import annotations

import argparse
import sys

from .cli import error, missing_extra


def bench_command(args: argparse.Namespace) -> int:
    if args.scen is not None:  # a Moving AI scenario file instead of random scenes
        from .mapplan import scen_bench

        return scen_bench(args, error, missing_extra)
    try:
        counts = [int(c) for c in args.counts.split(",") if c.strip()]
    except ValueError:
        return error(f"--counts: expected comma-separated integers, got {args.counts!r}")
    problems = [
        (not counts or any(not 0 <= c <= 2000 for c in counts), f"--counts: each between 0 and 2000, got {args.counts!r}"),
        (args.scenes < 1, f"--scenes: at least 1, got {args.scenes}"),
        (args.jobs < 1, f"--jobs: at least 1, got {args.jobs}"),
        (not args.sampling_time > 0, f"--sampling-time: must be a positive number of seconds, got {args.sampling_time}"),
    ]
    for bad, message in problems:
        if bad:
            return error(message)
    for extra, needed in (("bench", True), ("cluster", args.executor is not None)):
        problem = missing_extra(extra) if needed else None
        if problem:
            return error(problem)
    from dapf_core import PLANNER_NAMES, planners_problem

    planners = tuple(n.strip() for n in args.planners.split(",") if n.strip()) if args.planners else PLANNER_NAMES
    problem = planners_problem(planners) if planners else "name at least one planner"
    if problem:
        return error(f"--planners: {problem}")
    from pathlib import Path

    from tqdm import tqdm

    from dapf_core import placement_problem

    for count in counts:  # a count the scenes cannot hold fails now, not after minutes of sampling
        problem = placement_problem(count)
        if problem:
            return error(f"--counts: {problem}")

    from dapf_core import CSV_NAME, REPORT_NAME, run_bench

    out = Path(args.out)
    bar = None

    def progress(total: int, already: int):
        nonlocal bar
        bar = tqdm(total=total, initial=already, unit="scene", desc="dapf bench", file=sys.stderr)
        return bar.update

    try:
        done = run_bench(counts, args.scenes, out, seed=args.seed, jobs=args.jobs, field=args.field,
                         resume=args.resume, executor=args.executor, progress=progress, planners=planners,
                         sampling_seconds=args.sampling_time)
    except KeyboardInterrupt:
        if bar is not None:
            bar.close()
        print(f"interrupted: the finished scenes are kept in {out / CSV_NAME}; rerun with --resume to finish",
              file=sys.stderr)
        return 130
    except (OSError, ImportError, ValueError) as exc:
        if bar is not None:
            bar.close()
        return error(str(exc).splitlines()[0] if str(exc) else type(exc).__name__)
    finally:
        if bar is not None:
            bar.close()
    skipped = f" ({done['skipped']} already done)" if done["skipped"] else ""
    print(f"{done['scenes']} scenes{skipped}: {out / CSV_NAME}, {out / REPORT_NAME} and plots in {out}")
    return 0
