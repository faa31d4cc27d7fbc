"""`dapf plan` on grid maps: what to plan for a map file or a Moving AI `.scen` file.

A map (`.map`, ROS `.yaml`, `.pgm`/`.png` image) needs `--start X,Y --goal X,Y` in its world
units; a `.scen` file gives every query, its map found beside it or under `--maps DIR`, and each
query's JSON line gains "published_optimum" and "bucket". Errors are one-line MapErrors.
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # the library is imported when a file is planned, not to build the parser
    from dapf_core.maps.load import MapOptions
    from dapf_core.scenarios.scenario import Scenario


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
    from dapf_core.maps.load import MapOptions

    return MapOptions(threshold=args.threshold, resolution=args.resolution, unknown=args.unknown,
                      corner_cutting=not args.no_corner_cutting)


def plan_jobs(path: str, args: argparse.Namespace, stdin) -> Iterator[tuple[str, Scenario, dict[str, Any]]]:
    """(label, scenario, extra JSON fields) for each plan a file asks for: a scenario JSON (its
    start and goal replaced by --start/--goal if given; "-" reads `stdin`), a map with --start
    and --goal, or each query of a `.scen` file."""
    from dapf_core.maps.grid import MapError, grid_scenario
    from dapf_core.maps.load import SCEN_SUFFIX, is_map_file, load_map, scen_scenarios
    from dapf_core.scenarios.scenario import load_scenario, parse_scenario

    start, goal = parse_point(args.start, "--start"), parse_point(args.goal, "--goal")
    if not is_map_file(path):
        scenario = parse_scenario(stdin.read(), source="<stdin>") if path == "-" else load_scenario(path)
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
