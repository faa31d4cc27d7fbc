"""The `dapf` command: argument parsing and printing only (plan | serve | shot | bench).

Nothing heavy is imported before the arguments are parsed, so `dapf --help` answers at once;
each command checks the optional packages it needs before it does any work. Machine output
(`--json` lines, the files `dapf shot` wrote) goes to stdout alone, everything else to stderr.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
import sys
from collections.abc import Sequence

from dapf_core import FIELD_PRESETS  # stdlib only: cheap before parsing

EXIT_INVALID = 2
EXTRAS = {  # extra -> the modules it brings, for the one-line "install this" error
    "bench": ("matplotlib", "tqdm"),
    "shot": ("playwright", "PIL"),
    "cluster": ("distributed",),
}


def _version() -> str:
    from dapf_core import __version__

    return __version__


def _error(message: str) -> int:
    print(f"error: {message}", file=sys.stderr)
    return EXIT_INVALID


def _importable(module: str) -> bool:
    try:
        return importlib.util.find_spec(module) is not None
    except (ImportError, ValueError):  # a parent that fails to import, or a module blocked in sys.modules
        return False


def missing_extra(extra: str) -> str | None:
    """The one-line error when an optional dependency group is not installed, else None."""
    missing = [m for m in EXTRAS[extra] if not _importable(m)]
    if not missing:
        return None
    return f"this needs the {extra} extra ({', '.join(missing)} missing): pip install 'dapf[{extra}]'"


# ---- dapf plan -------------------------------------------------------------------------------
def _plan(args: argparse.Namespace) -> int:
    from dapf_core import FieldParams, ParameterError, ScenarioError, load_scenario, parse_scenario, plan

    try:  # the options are checked once, before any file
        FieldParams(field=args.field or "short", dh=args.dh, p=args.p)
        if args.time_limit is not None and not args.time_limit > 0:
            raise ParameterError("time-limit", f"must be a positive number of seconds, got {args.time_limit}")
    except ParameterError as exc:
        return _error(f"--{exc.field.replace('_', '-')}: {exc.problem}")
    if args.files.count("-") > 1:
        return _error("-: standard input can be read only once")
    from dapf_core import prepare_compiled as prepare

    prepare()  # compiles the kernels on a first run after install (and says so on stderr if that is slow)
    status = 0
    for path in args.files:
        try:
            if path == "-":
                scenario = parse_scenario(sys.stdin.buffer.read(), source="<stdin>")
            else:
                scenario = load_scenario(path)
            params = FieldParams.from_scenario(scenario, field=args.field, dh=args.dh, p=args.p)
            plans = plan(scenario, params, time_limit=args.time_limit, trace=args.trace)
        except (ScenarioError, ParameterError) as exc:
            print(f"error: {exc}", file=sys.stderr)
            status = EXIT_INVALID
            continue
        except (ValueError, MemoryError) as exc:
            print(f"error: {path}: {str(exc).splitlines()[0] if str(exc) else type(exc).__name__}", file=sys.stderr)
            status = EXIT_INVALID
            continue
        if args.json:
            print(json.dumps({"scenario": path, "name": scenario.name, **plans.to_json()}), flush=True)
        else:
            _print_table(path, scenario.name, plans)
    return status


def _print_table(path: str, name: str, plans) -> None:
    vg = plans.vg.length
    print(f"{path}  ({name})")
    print(f"  {'planner':<8} {'found':<6} {'length':>10} {'/ VG':>7} {'seconds':>9}  notes")
    for key, r in plans.results.items():
        length = f"{r.length:10.2f}" if r.found else f"{'-':>10}"
        ratio = f"{r.length / vg:7.4f}" if r.found and vg else f"{'-':>7}"
        notes = r.reason if not r.found else ""
        used = r.stats.get("params") if key == "dapf" and r.found else None
        if used and "grid" in used:
            notes = (f"local minima {r.stats['local_minima']}, grid {used['grid'][0]}x{used['grid'][1]}, "
                     f"dh {used['dh']:.3g} ({used['dh_rule']})")
        print(f"  {key:<8} {str(r.found).lower():<6} {length} {ratio} {r.seconds:9.4f}  {notes}", flush=True)
    for trace in plans.dapf.traces:  # --trace: the descents' story, one line per escaped minimum
        count = len(trace.escapes)
        print(f"  descent from the {trace.source}: {trace.steps} nodes taken, {count} local minim{'um' if count == 1 else 'a'}")
        for n, e in enumerate(trace.escapes, 1):
            x, y = trace.point(e.at)
            spill = "reached the goal before spilling over" if e.spill_at is None else \
                "spilled over at ({:.2f}, {:.2f}) at step {}".format(*trace.point(e.spill_at), e.spill_step)
            print(f"    local minimum {n} at ({x:.2f}, {y:.2f}), step {e.step}: filled the basin, {spill}")


# ---- dapf serve ------------------------------------------------------------------------------
def _serve(args: argparse.Namespace) -> int:
    if not 0 < args.port < 65536:
        return _error(f"--port: must be between 1 and 65535, got {args.port}")
    if args.time_limit is not None and not args.time_limit > 0:
        return _error(f"--time-limit: must be a positive number of seconds, got {args.time_limit}")
    from .server import serve

    return serve(args.scenario, host=args.host, port=args.port, time_limit=args.time_limit, lesson_name=args.lesson)


# ---- dapf shot (shotcmd.py) -----------------------------------------------------------------
def _shot(args: argparse.Namespace) -> int:
    from .shotcmd import shot

    return shot(args)


# ---- dapf bench ------------------------------------------------------------------------------
def _bench(args: argparse.Namespace) -> int:
    try:
        counts = [int(c) for c in args.counts.split(",") if c.strip()]
    except ValueError:
        return _error(f"--counts: expected comma-separated integers, got {args.counts!r}")
    problems = [
        (not counts or any(not 0 <= c <= 2000 for c in counts), f"--counts: each between 0 and 2000, got {args.counts!r}"),
        (args.scenes < 1, f"--scenes: at least 1, got {args.scenes}"),
        (args.jobs < 1, f"--jobs: at least 1, got {args.jobs}"),
    ]
    for bad, message in problems:
        if bad:
            return _error(message)
    for extra, needed in (("bench", True), ("cluster", args.executor is not None)):
        problem = missing_extra(extra) if needed else None
        if problem:
            return _error(problem)
    from pathlib import Path

    from tqdm import tqdm

    from dapf_core import placement_problem

    for count in counts:  # a count the scenes cannot hold fails now, not after minutes of sampling
        problem = placement_problem(count)
        if problem:
            return _error(f"--counts: {problem}")

    from dapf_core import CSV_NAME, REPORT_NAME, run_bench

    out = Path(args.out)
    bar = None

    def progress(total: int, already: int):
        nonlocal bar
        bar = tqdm(total=total, initial=already, unit="scene", desc="dapf bench", file=sys.stderr)
        return bar.update

    try:
        done = run_bench(counts, args.scenes, out, seed=args.seed, jobs=args.jobs, field=args.field,
                         resume=args.resume, executor=args.executor, progress=progress)
    except KeyboardInterrupt:
        if bar is not None:
            bar.close()
        print(f"interrupted: the finished scenes are kept in {out / CSV_NAME}; rerun with --resume to finish",
              file=sys.stderr)
        return 130
    except (OSError, ImportError, ValueError) as exc:
        if bar is not None:
            bar.close()
        return _error(str(exc).splitlines()[0] if str(exc) else type(exc).__name__)
    finally:
        if bar is not None:
            bar.close()
    skipped = f" ({done['skipped']} already done)" if done["skipped"] else ""
    print(f"{done['scenes']} scenes{skipped}: {out / CSV_NAME}, {out / REPORT_NAME} and plots in {out}")
    return 0


# ---- the parser ------------------------------------------------------------------------------
class _DefaultsOnce(argparse.ArgumentDefaultsHelpFormatter):
    """Adds "(default: X)" to an option's help only where the help does not say its default
    already and there is one to say (not None, not a flag's False)."""

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        if "default" in text or action.default in (None, False, argparse.SUPPRESS):
            return text
        return super()._get_help_string(action) or text


def build_parser() -> argparse.ArgumentParser:
    fmt = _DefaultsOnce
    parser = argparse.ArgumentParser(prog="dapf", description="Dynamic artificial potential field path planning: "
                                     "DAPF, its pruning and tightening, and the exact visibility graph.")
    parser.add_argument("--version", action="version", version=f"dapf {_version()}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    plan_cmd = sub.add_parser("plan", help="plan scenario files and print the four paths", formatter_class=fmt,
                              description="Plan each scenario file with every planner.")
    plan_cmd.add_argument("files", nargs="+", metavar="FILE", help="scenario JSON files; - reads one from standard input")
    plan_cmd.add_argument("--json", action="store_true", help="print one JSON object per line, one per file")
    plan_cmd.add_argument("--field", choices=FIELD_PRESETS, default=None,
                          help="potential field preset (default: the file's, else short)")
    plan_cmd.add_argument("--dh", type=float, default=None, help="grid spacing (default: the paper's rule)")
    plan_cmd.add_argument("--p", type=int, default=None, help="perimeter points per obstacle (default: by perimeter)")
    plan_cmd.add_argument("--time-limit", type=float, default=None, help="seconds each planner may take (default: none)")
    plan_cmd.add_argument("--trace", action="store_true",
                          help="record DAPF's descents step by step (with --json: dapf.trace, dapf.trace_from_goal)")
    plan_cmd.set_defaults(run=_plan)

    serve_cmd = sub.add_parser("serve", help="start the browser visualiser", formatter_class=fmt,
                               description="Serve the visualiser; every browser tab is its own session.")
    serve_cmd.add_argument("scenario", nargs="?", default=None, help="scenario JSON (default: the bundled u_trap)")
    serve_cmd.add_argument("--host", default="127.0.0.1", help="interface to bind; anything but loopback exposes the app")
    serve_cmd.add_argument("--port", type=int, default=8080, help="port (the next free one if taken)")
    serve_cmd.add_argument("--time-limit", type=float, default=10.0, help="seconds each planner may take per re-plan")
    serve_cmd.add_argument("--lesson", default=None, metavar="NAME|FILE",
                           help="open every tab on a lesson's first step (bundled: potential-fields)")
    serve_cmd.set_defaults(run=_serve)

    shot_cmd = sub.add_parser("shot", help="render scenarios in headless Chromium to PNG", formatter_class=fmt,
                              description="Render the real web client headlessly (needs dapf[shot] and Chromium).")
    shot_cmd.add_argument("scenarios", nargs="*", metavar="SCENARIO", help="scenario JSON files (none with --lesson)")
    shot_cmd.add_argument("--lesson", default=None, metavar="NAME|FILE",
                          help="a slide deck: one PNG per step of a lesson (bundled: potential-fields) into -o DIR/; "
                               "--step K renders step K (from 1) alone")
    shot_cmd.add_argument("-o", "--output", required=True,
                          help="PNG path; with several shots a directory or a {name}/{camera} pattern")
    shot_cmd.add_argument("--width", type=int, default=None, help="page width in pixels (default: 1280; 960 with --replay)")
    shot_cmd.add_argument("--height", type=int, default=None, help="page height in pixels (default: 800; 600 with --replay)")
    shot_cmd.add_argument("--camera", default=None,
                          help="camera preset(s), comma-separated: oblique, plan (or top), side (default: oblique)")
    shot_cmd.add_argument("--layers", default=None,
                          help="comma-separated layers to show, named as in the panel: surface, the planners' names, "
                               "graph, ... (default: those ticked at start; an unknown name lists the known ones)")
    shot_cmd.add_argument("--panel", action="store_true", help="include the GUI panel and drag handles")
    shot_cmd.add_argument("--browser", default=None,
                          help="Chromium executable (default: $DAPF_CHROMIUM, /usr/bin/chromium, Playwright's own)")
    shot_cmd.add_argument("--replay", action="store_true",
                          help="record the replay of the method (descents, escapes, pruning, tightening) as a .gif or .mp4")
    shot_cmd.add_argument("--frames", type=int, default=None, help="frames of a --replay animation (default: 24)")
    shot_cmd.add_argument("--fps", type=float, default=None, help="frames per second of a --replay animation (default: 6)")
    shot_cmd.add_argument("--hold", type=float, default=None, metavar="S",
                          help="seconds the last frame of a --replay animation stays before it loops (default: 2)")
    shot_cmd.add_argument("--step", type=int, default=None,
                          help="render the replay after K steps as a PNG (the app's replay slider at K); "
                               "with --lesson, the lesson's step K")
    shot_cmd.set_defaults(run=_shot)

    bench_cmd = sub.add_parser("bench", help="the paper's experiment: tables, CSV and plots", formatter_class=fmt,
                               description="Seeded random scenes per obstacle count, every planner timed "
                                           "(needs dapf[bench]).")
    bench_cmd.add_argument("--counts", default="10,50,100,150,200", help="obstacle counts, comma-separated")
    bench_cmd.add_argument("--scenes", type=int, default=100, help="scenes per count")
    bench_cmd.add_argument("--seed", type=int, default=0, help="base seed of the scenes")
    bench_cmd.add_argument("--jobs", type=int, default=1, help="worker processes")
    bench_cmd.add_argument("--out", default="bench_out", help="output directory")
    bench_cmd.add_argument("--field", choices=FIELD_PRESETS, default="short", help="potential field preset")
    bench_cmd.add_argument("--resume", action="store_true", help="skip the scenes already in OUT/runs.csv")
    bench_cmd.add_argument("--executor", default=None,
                           help="a dask.distributed scheduler address, e.g. tcp://host:8786 (needs dapf[cluster])")
    bench_cmd.set_defaults(run=_bench)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(args.run(args) or 0)
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # `dapf plan ... | head`: the reader left; end quietly
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 0


if __name__ == "__main__":
    sys.exit(main())
