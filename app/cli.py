"""The `dapf` command: argument parsing and printing only (plan | serve | shot | bench).

Nothing heavy is imported before the arguments are parsed, so `dapf --help` answers at once;
each command checks the optional packages it needs before it does any work. Machine output
(`--json` lines, the files `dapf shot` wrote) goes to stdout alone, everything else to stderr.
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import sys
from collections.abc import Sequence

from dapf_core import FIELD_PRESETS  # stdlib only: cheap before parsing

from .room_options import add_room_arguments, room_problem  # stdlib only too

EXIT_INVALID = 2
EXTRAS = {  # extra -> the modules it brings, for the one-line "install this" error
    "bench": ("matplotlib", "tqdm"),
    "shot": ("playwright", "PIL"),
    "cluster": ("distributed",),
    "sampling": ("ompl",),
    "classroom": ("segno",),
}


def _version() -> str:
    from dapf_core import __version__

    return __version__


def error(message: str) -> int:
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


# ---- dapf plan (plancmd.py) ------------------------------------------------------------------
def _plan(args: argparse.Namespace) -> int:
    from .plancmd import plan_command

    return plan_command(args)



# ---- dapf serve ------------------------------------------------------------------------------
def _serve(args: argparse.Namespace) -> int:
    if not 0 < args.port < 65536:
        return error(f"--port: must be between 1 and 65535, got {args.port}")
    if args.time_limit is not None and not args.time_limit > 0:
        return error(f"--time-limit: must be a positive number of seconds, got {args.time_limit}")
    from .plancmd import radius_problem

    problem = radius_problem(args)
    token = args.token or os.environ.get("DAPF_TOKEN") or None
    extra = missing_extra("classroom") if args.present else None
    problem = problem or room_problem(args, token) or (f"--present: {extra}" if extra else None)
    if problem:
        return error(problem)
    from .server import serve

    return serve(args.scenario, host=args.host, port=args.port, time_limit=args.time_limit,
                 robot_radius=args.robot_radius, token=token, no_token=args.no_token, require_token=args.require_token,
                 max_sessions=args.max_sessions, idle_minutes=args.idle_minutes, present=args.present,
                 lesson_name=args.lesson)


# ---- dapf shot (shotcmd.py) -----------------------------------------------------------------
def _shot(args: argparse.Namespace) -> int:
    from .shotcmd import shot

    return shot(args)


# ---- dapf bench (benchcmd.py) ----------------------------------------------------------------
def _bench(args: argparse.Namespace) -> int:
    from .benchcmd import bench_command

    return bench_command(args)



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
    plan_cmd.add_argument("files", nargs="+", metavar="FILE",
                          help="scenario JSON files or bundled scenarios' names (- reads one from standard input), "
                               "maps (.map, ROS .yaml, .pgm, .png) "
                               "or Moving AI .scen files")
    plan_cmd.add_argument("--json", action="store_true", help="print one JSON object per line, one per file")
    plan_cmd.add_argument("--field", choices=FIELD_PRESETS, default=None,
                          help="potential field preset (default: the file's, else short)")
    plan_cmd.add_argument("--dh", type=float, default=None, help="grid spacing (default: the paper's rule)")
    plan_cmd.add_argument("--p", type=int, default=None, help="perimeter points per obstacle (default: by perimeter)")
    plan_cmd.add_argument("--time-limit", type=float, default=None, help="seconds each planner may take (default: none)")
    plan_cmd.add_argument("--trace", action="store_true",
                          help="record DAPF's descents step by step (with --json: dapf.trace, dapf.trace_from_goal)")
    plan_cmd.add_argument("--planners", default=None, metavar="LIST",
                          help="comma-separated planners to run, or all: dapf,pruned,tight,vg,classic (the default set), "
                               "prm_star,rrt_star,informed_rrt_star (need dapf[sampling]), voronoi")
    plan_cmd.add_argument("--sampling-time", type=float, default=0.5, metavar="S",
                          help="seconds each sampling planner (PRM*, RRT*, Informed RRT*) may search")
    plan_cmd.add_argument("--sampling-checks", type=int, default=None, metavar="N",
                          help="also stop a sampling planner after N motion checks (a seeded run then repeats exactly)")
    plan_cmd.add_argument("--seed", type=int, default=0, help="seed of the sampling planners' random numbers")
    plan_cmd.add_argument("--robot-radius", type=float, default=None, metavar="R",
                          help="plan for a disc robot of radius R (every path keeps that clearance; default: the file's, else 0)")
    from .mapplan import add_map_options, add_scen_bench_options

    add_map_options(plan_cmd)
    plan_cmd.set_defaults(run=_plan)

    serve_cmd = sub.add_parser("serve", help="start the browser visualiser", formatter_class=fmt,
                               description="Serve the visualiser; every browser tab is its own session.")
    serve_cmd.add_argument("scenario", nargs="?", default=None,
                           help="scenario JSON or a bundled scenario's name (default: the bundled u_trap)")
    serve_cmd.add_argument("--host", default="127.0.0.1", help="interface to bind; anything but loopback exposes the app")
    serve_cmd.add_argument("--port", type=int, default=8080, help="port (the next free one if taken)")
    serve_cmd.add_argument("--time-limit", type=float, default=10.0, help="seconds each planner may take per re-plan")
    serve_cmd.add_argument("--robot-radius", type=float, default=None, metavar="R",
                          help="plan for a disc robot of radius R (every path keeps that clearance; default: the file's, else 0)")
    add_room_arguments(serve_cmd)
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
    shot_cmd.add_argument("--robot-radius", type=float, default=None, metavar="R",
                          help="plan for a disc robot of radius R (every path keeps that clearance; default: the file's, else 0)")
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
    bench_cmd.add_argument("--planners", default=None, metavar="LIST",
                           help="comma-separated planners (default: dapf,pruned,tight,vg,classic); add prm_star, rrt_star, "
                                "informed_rrt_star (dapf[sampling]) and voronoi for the introduction's table")
    bench_cmd.add_argument("--sampling-time", type=float, default=0.5, metavar="S",
                           help="seconds each sampling planner may search per scene (seeded with the scene's seed)")
    add_scen_bench_options(bench_cmd)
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
