"""The `dapf` command: argument parsing and printing only (serve | plan | bench | shot)."""

from __future__ import annotations

import argparse
import json
import sys
from typing import Sequence

from .field import FieldParams
from .plan import PLANNERS, plan_all
from .scenario import FIELD_PRESETS, ScenarioError, load_scenario

EXIT_INVALID = 2


def _plan(args: argparse.Namespace) -> int:
    status = 0
    for path in args.files:
        try:
            scenario = load_scenario(path)
            params = FieldParams.from_scenario(scenario, field=args.field, dh=args.dh, p=args.p)
            plans = plan_all(scenario, params, time_limit=args.time_limit)
        except ScenarioError as exc:
            print(f"error: {exc}", file=sys.stderr)
            status = EXIT_INVALID
            continue
        except (ValueError, MemoryError) as exc:
            print(f"error: {path}: {str(exc).splitlines()[0] if str(exc) else type(exc).__name__}", file=sys.stderr)
            status = EXIT_INVALID
            continue
        if args.json:
            doc = {"scenario": path, "name": scenario.name, **plans.to_json()}
            print(json.dumps(doc), flush=True)
        else:
            _print_table(path, scenario.name, plans)
    return status


def _print_table(path: str, name: str, plans) -> None:
    vg = plans.vg.length
    print(f"{path}  ({name})")
    print(f"  {'planner':<8} {'found':<6} {'length':>10} {'/ VG':>7} {'seconds':>9}  notes")
    for key in PLANNERS:
        r = getattr(plans, key)
        length = f"{r.length:10.2f}" if r.found else f"{'-':>10}"
        ratio = f"{r.length / vg:7.4f}" if r.found and vg else f"{'-':>7}"
        notes = r.reason if not r.found else ""
        used = r.stats.get("params") if key == "dapf" and r.found else None
        if used and "grid" in used:
            notes = f"local minima {r.stats['local_minima']}, grid {used['grid'][0]}x{used['grid'][1]}, dh {used['dh']:.3g} ({used['dh_rule']})"
        print(f"  {key:<8} {str(r.found).lower():<6} {length} {ratio} {r.seconds:9.4f}  {notes}")


def _serve(args: argparse.Namespace) -> int:
    from app.server import serve  # the UI shell is imported only when serving

    if not 0 < args.port < 65536:
        print(f"error: --port: must be between 1 and 65535, got {args.port}", file=sys.stderr)
        return EXIT_INVALID
    if args.time_limit is not None and not args.time_limit > 0:
        print(f"error: --time-limit: must be a positive number of seconds, got {args.time_limit}", file=sys.stderr)
        return EXIT_INVALID
    return serve(args.scenario, host=args.host, port=args.port, time_limit=args.time_limit)


def _shot(args: argparse.Namespace) -> int:
    try:
        from app.browser import BrowserMissing, browser_problem
        from app.screenshot import plan_shots, render
    except ImportError as exc:
        print(f"error: dapf shot needs the app's packages ({exc}); pip install -e '.[shot]'", file=sys.stderr)
        return EXIT_INVALID
    try:
        scenarios = [load_scenario(path) for path in args.scenarios]
        layers = [x.strip() for x in args.layers.split(",") if x.strip()] if args.layers else None
        shots = plan_shots(scenarios, [c.strip() for c in args.camera.split(",") if c.strip()], args.output)
    except (ScenarioError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_INVALID
    problem = browser_problem()
    if problem:
        print(f"error: cannot take screenshots: {problem}", file=sys.stderr)
        return EXIT_INVALID
    try:
        written = render(shots, args.width, args.height, layers=layers, panel=args.panel,
                         progress=lambda line: print(line, file=sys.stderr, flush=True))
    except BrowserMissing as exc:
        print(f"error: cannot take screenshots: {exc}", file=sys.stderr)
        return EXIT_INVALID
    except (TimeoutError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    for path in written:
        print(path)
    return 0


def _bench(args: argparse.Namespace) -> int:
    from pathlib import Path

    from .bench import CSV_NAME, REPORT_NAME, run_bench

    try:
        counts = [int(c) for c in args.counts.split(",") if c.strip()]
    except ValueError:
        print(f"error: --counts: expected comma-separated integers, got {args.counts!r}", file=sys.stderr)
        return EXIT_INVALID
    problems = [
        (not counts or any(not 0 <= c <= 2000 for c in counts), f"--counts: each between 0 and 2000, got {args.counts!r}"),
        (args.scenes < 1, f"--scenes: at least 1, got {args.scenes}"),
        (args.jobs < 1, f"--jobs: at least 1, got {args.jobs}"),
    ]
    for bad, message in problems:
        if bad:
            print(f"error: {message}", file=sys.stderr)
            return EXIT_INVALID
    out = Path(args.out)
    bar = None

    def progress(total: int, already: int):
        nonlocal bar
        try:
            from tqdm import tqdm
        except ImportError:  # no bar without the bench extra: a line per tenth instead
            state = {"done": already}

            def update(k: int) -> None:
                state["done"] += k
                if state["done"] % max(1, total // 10) == 0 or state["done"] == total:
                    print(f"{state['done']}/{total} scenes", file=sys.stderr, flush=True)

            return update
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
        print(f"error: {str(exc).splitlines()[0] if str(exc) else type(exc).__name__}", file=sys.stderr)
        return EXIT_INVALID
    finally:
        if bar is not None:
            bar.close()
    skipped = f" ({done['skipped']} already done)" if done["skipped"] else ""
    print(f"{done['scenes']} scenes{skipped}: {out / CSV_NAME}, {out / REPORT_NAME} and plots in {out}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="dapf", description="Dynamic artificial potential field path planning.")
    sub = parser.add_subparsers(dest="command", required=True)

    plan = sub.add_parser("plan", help="plan scenario files and print the four paths")
    plan.add_argument("files", nargs="+", metavar="FILE")
    plan.add_argument("--json", action="store_true", help="one JSON object per line, one per file")
    plan.add_argument("--field", choices=FIELD_PRESETS, default=None, help="potential field preset (default: short)")
    plan.add_argument("--dh", type=float, default=None, help="grid spacing (default: the paper's rule)")
    plan.add_argument("--p", type=int, default=None, help="perimeter points per obstacle (default: by perimeter)")
    plan.add_argument("--time-limit", type=float, default=None, help="seconds each planner may take (default: no limit)")
    plan.set_defaults(run=_plan)

    serve = sub.add_parser("serve", help="start the browser visualiser")
    serve.add_argument("scenario", nargs="?", default=None, help="scenario JSON (default: a bundled one)")
    serve.add_argument("--host", default="127.0.0.1", help="interface to bind (default: 127.0.0.1 only)")
    serve.add_argument("--port", type=int, default=8080)
    serve.add_argument("--time-limit", type=float, default=10.0, help="seconds each planner may take per re-plan (default 10)")
    serve.set_defaults(run=_serve)

    shot = sub.add_parser("shot", help="render scenarios in headless Chromium to PNG")
    shot.add_argument("scenarios", nargs="+", metavar="SCENARIO")
    shot.add_argument("-o", "--output", required=True, help="PNG path (with several scenarios: a directory or a {name} pattern)")
    shot.add_argument("--width", type=int, default=1280)
    shot.add_argument("--height", type=int, default=800)
    shot.add_argument("--camera", default="oblique", help="camera preset(s), comma-separated: oblique, top, side")
    shot.add_argument("--layers", default=None, help="comma-separated layers to show: surface,dapf,pruned,tight,vg (default: all)")
    shot.add_argument("--panel", action="store_true", help="include the GUI panel")
    shot.set_defaults(run=_shot)

    bench = sub.add_parser("bench", help="the paper's experiment: tables, CSV and plots")
    bench.add_argument("--counts", default="10,50,100,150,200")
    bench.add_argument("--scenes", type=int, default=100)
    bench.add_argument("--seed", type=int, default=0)
    bench.add_argument("--jobs", type=int, default=1)
    bench.add_argument("--out", default="bench_out")
    bench.add_argument("--field", choices=FIELD_PRESETS, default="short")
    bench.add_argument("--resume", action="store_true")
    bench.add_argument("--executor", default=None, help="a dask.distributed scheduler address")
    bench.set_defaults(run=_bench)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(args.run(args) or 0)
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
