"""`dapf plan` on grid maps: what to plan for a map file or a Moving AI `.scen` file.

A map (`.map`, ROS `.yaml`, `.pgm`/`.png` image) needs `--start X,Y --goal X,Y` in its world
units; a `.scen` file gives every query, its map found beside it or under `--maps DIR`, and each
query's JSON line gains "published_optimum" and "bucket". Errors are one-line MapErrors.
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # the library is imported when a file is planned, not to build the parser
    from dapf_core import MapOptions, Scenario


def parse_point(text: str | None, flag: str) -> tuple[float, float] | None:
    """'X,Y' as a pair of finite numbers (None stays None); ValueError '--flag: ...' otherwise."""
    if text is None:
        return None
    parts = text.split(",")
    try:
        x, y = (float(p) for p in parts)
    except ValueError:
        raise ValueError(f"{flag}: expected X,Y (two numbers), got {text!r}") from None
    if not (math.isfinite(x) and math.isfinite(y)):
        raise ValueError(f"{flag}: expected finite numbers, got {text!r}")
    return x, y


def map_options(args: argparse.Namespace) -> MapOptions:
    from dapf_core import MapOptions

    return MapOptions(threshold=args.threshold, resolution=args.resolution, unknown=args.unknown,
                      corner_cutting=not args.no_corner_cutting)


def plan_jobs(path: str, args: argparse.Namespace, stdin) -> Iterator[tuple[str, Scenario, dict[str, Any]]]:
    """(label, scenario, extra JSON fields) for each plan a file asks for: a scenario JSON (its
    start and goal replaced by --start/--goal if given; "-" reads `stdin`), a map with --start
    and --goal, or each query of a `.scen` file."""
    from dapf_core import SCEN_SUFFIX, MapError, grid_scenario, is_map_file, load_map, parse_scenario, scen_scenarios

    from .scenarios import file_or_bundled

    start, goal = parse_point(args.start, "--start"), parse_point(args.goal, "--goal")
    if not is_map_file(path):
        scenario = parse_scenario(stdin.read(), source="<stdin>") if path == "-" else file_or_bundled(path)
        for which, point in (("start", start), ("goal", goal)):
            scenario = scenario.with_endpoint(which, point, source=path) if point else scenario
        yield path, scenario, {}
        return
    options = map_options(args)
    if Path(path).suffix.lower() == SCEN_SUFFIX:
        for number, (query, scenario) in enumerate(scen_scenarios(path, args.maps, options), 1):
            yield f"{path}#{number}", scenario, {"published_optimum": query.optimum, "bucket": query.bucket}
        return
    if start is None or goal is None:
        raise MapError(path, "a map needs --start X,Y and --goal X,Y (in its world units)", "start" if start is None else "goal")
    yield path, grid_scenario(load_map(path, options), start, goal, path), {}


def add_map_options(parser: argparse.ArgumentParser) -> None:
    """The `dapf plan` options for maps."""
    parser.add_argument("--start", default=None, help="X,Y: start in the map's world units (maps; overrides a JSON's)")
    parser.add_argument("--goal", default=None, help="X,Y: goal in the map's world units (maps; overrides a JSON's)")
    parser.add_argument("--maps", default=None, help="directory of the maps a .scen file names (default: beside it)")
    parser.add_argument("--threshold", type=float, default=0.5, help="image maps: darker than this share of white is occupied")
    parser.add_argument("--resolution", type=float, default=1.0, help="image maps: cell side in world units")
    parser.add_argument("--unknown", choices=("occupied", "free"), default="occupied", help="ROS maps: what unknown cells are")
    parser.add_argument("--no-corner-cutting", action="store_true",
                        help="seal corners where occupied cells meet diagonally (Moving AI's rule)")


def scen_bench(args: argparse.Namespace, error: Callable[[str], int], missing_extra: Callable[[str], str | None]) -> int:
    """`dapf bench --scen FILE.scen [--maps DIR]`: the CSV and the per-bucket report in --out."""
    import sys

    if args.jobs < 1:
        return error(f"--jobs: at least 1, got {args.jobs}")
    if args.time_limit is not None and not args.time_limit > 0:
        return error(f"--time-limit: must be a positive number of seconds, got {args.time_limit}")
    for extra, needed in (("bench", True), ("cluster", args.executor is not None)):
        problem = missing_extra(extra) if needed else None
        if problem:
            return error(problem)
    from tqdm import tqdm

    from dapf_core import SCEN_CSV_NAME as CSV_NAME, SCEN_REPORT_NAME as REPORT_NAME, MapError, run_scen_bench

    bars: list = []

    def progress(total: int):
        bars.append(tqdm(total=total, unit="query", desc="dapf bench --scen", file=sys.stderr))
        return bars[0].update

    out = Path(args.out)
    try:
        done = run_scen_bench(args.scen, out, args.maps, jobs=args.jobs, executor=args.executor, field=args.field,
                              time_limit=args.time_limit, progress=progress)
    except MapError as exc:
        return error(str(exc))
    except (OSError, ImportError, ValueError) as exc:
        return error(str(exc).splitlines()[0] if str(exc) else type(exc).__name__)
    finally:
        for bar in bars:
            bar.close()
    print(f"{done['queries']} queries: {out / CSV_NAME} and {out / REPORT_NAME}")
    return 0


def add_scen_bench_options(parser: argparse.ArgumentParser) -> None:
    """The `dapf bench` options for a Moving AI scenario file."""
    parser.add_argument("--scen", default=None, help="plan every query of this Moving AI .scen file instead of random scenes")
    parser.add_argument("--maps", default=None, help="with --scen: directory of its maps (default: beside it)")
    parser.add_argument("--time-limit", type=float, default=None, help="with --scen: seconds each planner may take per query")
