"""`dapf plan`: the planner and radius options checked, then every file (or map query) planned and printed.

Imported by the CLI only after the arguments are parsed. `--json` lines go to stdout alone.
"""

from __future__ import annotations

import argparse
import json
import sys

from .cli import EXIT_INVALID, error, missing_extra


def plan_command(args: argparse.Namespace) -> int:
    from dapf_core import FieldParams, ParameterError, ScenarioError, plan, with_robot_radius

    try:  # the options are checked once, before any file
        FieldParams(field=args.field or "short", dh=args.dh, p=args.p, robot_radius=radius_or_zero(args))
        if args.time_limit is not None and not args.time_limit > 0:
            raise ParameterError("time-limit", f"must be a positive number of seconds, got {args.time_limit}")
    except ParameterError as exc:
        return error(f"--{exc.field.replace('_', '-')}: {exc.problem}")
    if args.files.count("-") > 1:
        return error("-: standard input can be read only once")
    chosen, sampling, problem = planner_options(args)
    if problem:
        return error(problem)
    from .mapplan import parse_point, plan_jobs

    try:
        parse_point(args.start, "--start"), parse_point(args.goal, "--goal")
    except ValueError as exc:
        return error(str(exc))
    from dapf_core import prepare_compiled as prepare

    prepare()  # compiles the kernels on a first run after install (and says so on stderr if that is slow)
    from dapf_core import PlanCache

    status = 0
    for path in args.files:
        cache = PlanCache() if path.endswith(".scen") else None  # one map: its free space and graph once
        try:
            jobs = plan_jobs(path, args, sys.stdin.buffer)
            for label, scenario, extra in jobs:
                scenario = with_robot_radius(scenario, args.robot_radius, source=label)
                params = FieldParams.from_scenario(scenario, field=args.field, dh=args.dh, p=args.p)
                plans = plan(scenario, params, time_limit=args.time_limit, trace=args.trace, cache=cache, planners=chosen,
                             sampling=sampling)
                if args.json:
                    print(json.dumps({"scenario": label, "name": scenario.name, **extra, **plans.to_json()}), flush=True)
                else:
                    print_table(label, scenario.name, plans)
                    if extra:
                        print(f"  published optimum {extra['published_optimum']:.4f} (8-connected), bucket {extra['bucket']}")
        except (ScenarioError, ParameterError) as exc:
            print(f"error: {exc}", file=sys.stderr)
            status = EXIT_INVALID
        except (ValueError, MemoryError) as exc:
            print(f"error: {path}: {str(exc).splitlines()[0] if str(exc) else type(exc).__name__}", file=sys.stderr)
            status = EXIT_INVALID
    return status


def planner_options(args: argparse.Namespace):
    """(planner names or None for the default set, SamplingOptions, problem) from the options."""
    from dapf_core import SamplingOptions, all_names, available_planners as available, planners_problem

    chosen = None
    if args.planners is not None:
        names = [n.strip() for n in args.planners.split(",") if n.strip()]
        if names == ["all"]:
            names = list(available())
            left_out = [n for n in all_names() if n not in names]
            if left_out:
                print(f"note: {', '.join(left_out)} left out: {missing_extra('sampling')}", file=sys.stderr)
        problem = planners_problem(names) if names else f"name at least one planner ({', '.join(all_names())}) or all"
        if problem:
            return None, None, f"--planners: {problem}"
        chosen = names
    try:
        sampling = SamplingOptions(args.sampling_time, args.seed, args.sampling_checks)
    except ValueError as exc:
        return None, None, f"--{exc}"
    return chosen, sampling, None


def radius_or_zero(args: argparse.Namespace) -> float:
    return args.robot_radius if args.robot_radius is not None else 0.0


def radius_problem(args: argparse.Namespace) -> str | None:
    """The one-line error of a --robot-radius that no scene takes (negative, NaN, infinite)."""
    from dapf_core import ParameterError, check_parameter

    try:
        check_parameter("robot_radius", args.robot_radius)
    except ParameterError as exc:
        return f"--robot-radius: {exc.problem}"
    return None


def print_table(path: str, name: str, plans) -> None:
    vg = plans.results["vg"].length if "vg" in plans.results else None
    width = max(8, *(len(key) for key in plans.results))
    radius = plans.results["dapf"].stats.get("params", {}).get("robot_radius", 0.0) if "dapf" in plans.results else 0.0
    print(f"{path}  ({name})" + (f"  robot radius {radius:g}" if radius else ""))
    print(f"  {'planner':<{width}} {'found':<6} {'length':>10} {'/ VG':>7} {'seconds':>9} {'clearance':>9}  notes")
    for key, r in plans.results.items():
        length = f"{r.length:10.2f}" if r.found else f"{'-':>10}"
        ratio = f"{r.length / vg:7.4f}" if r.found and vg else f"{'-':>7}"
        least = plans.clearance(key)
        clear = f"{least:9.3f}" if least is not None else f"{'-':>9}"
        notes = r.reason if not r.found else ""
        if r.found and r.stats.get("clearance") is not None:
            simplified = r.stats.get("simplified_length")
            notes = (f"seed {r.stats['seed']}, simplified {simplified:.2f}, " if simplified is not None else "") + \
                f"clearance {r.stats['clearance']:.3g}"
        used = r.stats.get("params") if key == "dapf" and r.found else None
        if used and "grid" in used:
            notes = (f"local minima {r.stats['local_minima']}, grid {used['grid'][0]}x{used['grid'][1]}, "
                     f"dh {used['dh']:.3g} ({used['dh_rule']})")
        print(f"  {key:<{width}} {str(r.found).lower():<6} {length} {ratio} {r.seconds:9.4f} {clear}  {notes}", flush=True)
    traces = plans.results["dapf"].traces if "dapf" in plans.results else ()
    for trace in traces:  # --trace: the descents' story, one line per escaped minimum
        count = len(trace.escapes)
        print(f"  descent from the {trace.source}: {trace.steps} nodes taken, {count} local minim{'um' if count == 1 else 'a'}")
        for n, e in enumerate(trace.escapes, 1):
            x, y = trace.point(e.at)
            spill = "reached the goal before spilling over" if e.spill_at is None else \
                "spilled over at ({:.2f}, {:.2f}) at step {}".format(*trace.point(e.spill_at), e.spill_step)
            print(f"    local minimum {n} at ({x:.2f}, {y:.2f}), step {e.step}: filled the basin, {spill}")
