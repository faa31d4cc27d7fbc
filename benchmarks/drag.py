"""What a drag costs: all four planners re-planned in-process after one small change.

    python benchmarks/drag.py SCENARIO [--moves 30] [--profile] [--robot-radius R]

Start and goal moves (alternating, a few units each, everything else unchanged) re-plan with
the `PlanCache` warm, as the app does: the free space, grids, obstacle term and the VG's
node-pair visibility are reused. Obstacle moves shift one
obstacle by a few units: a new free space, grid and field, a cold VG. Prints per-planner
medians and, last, `drag_median_ms=<x> obstacle_median_ms=<y>`. With --robot-radius every plan
is for a disc of radius R (moves that bring start or goal closer than R are skipped, as the app
refuses them).
"""

from __future__ import annotations

import argparse
import cProfile
import pstats
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from dapf_core.geometry.freespace import build_free_space  # noqa: E402
from dapf_core.run.plan import PlanCache, plan  # noqa: E402
from dapf_core.scenarios.edit import translate_obstacle  # noqa: E402
from dapf_core.scenarios.scenario import ScenarioError, load_scenario, with_robot_radius  # noqa: E402


def endpoint_moves(scenario, count: int, rng) -> list:
    """`count` scenarios with start or goal (alternating) moved by up to 8 units, staying free."""
    free = build_free_space(scenario)
    out = []
    while len(out) < count:
        which = "start" if len(out) % 2 == 0 else "goal"
        xy = np.asarray(getattr(scenario, which)) + rng.uniform(-8, 8, 2)
        if free.point_is_free(xy):
            try:
                out.append(scenario.with_changes(**{which: (float(xy[0]), float(xy[1]))}))
            except ScenarioError:
                continue
    return out


def obstacle_moves(scenario, count: int, rng) -> list:
    """`count` scenarios with one random obstacle moved by up to 3 units (still valid)."""
    out = []
    while len(out) < count:
        k = int(rng.integers(len(scenario.obstacles)))
        try:
            out.append(translate_obstacle(scenario, k, *rng.uniform(-3, 3, 2)))
        except ScenarioError:
            continue
    return out


def timed(scenario, cache) -> tuple[float, dict]:
    t0 = time.perf_counter()
    plans = plan(scenario, cache=cache)
    total = time.perf_counter() - t0
    assert plans.vg.found and plans.tight.found, scenario.name
    return total, {name: getattr(plans, name).seconds for name in ("dapf", "pruned", "tight", "vg")}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("scenario")
    ap.add_argument("--moves", type=int, default=30, help="timed moves of each kind")
    ap.add_argument("--profile", action="store_true", help="print a cProfile of the endpoint moves")
    ap.add_argument("--robot-radius", type=float, default=None, help="plan for a disc of this radius (default: the file's)")
    args = ap.parse_args()
    scenario = with_robot_radius(load_scenario(args.scenario), args.robot_radius)
    rng = np.random.default_rng(0)
    cache = PlanCache()
    timed(scenario, cache)  # cold: builds everything the drags reuse
    cache.graph.warm()  # what the app does while idle after a plan
    moves = endpoint_moves(scenario, args.moves, rng)
    timed(moves[0], cache)  # the first re-plan pays one-off costs (row caches, compilation)
    profiler = cProfile.Profile() if args.profile else None
    drag, parts = [], []
    for moved in moves:
        if profiler:
            profiler.enable()
        total, part = timed(moved, cache)
        if profiler:
            profiler.disable()
        drag.append(total)
        parts.append(part)
    obstacle = []
    for moved in obstacle_moves(scenario, max(5, args.moves // 3), rng):
        cache = PlanCache()  # a new obstacle set empties the cache anyway; this keeps the runs apart
        total, _ = timed(moved, cache)
        obstacle.append(total)
    ms = lambda v: 1000 * float(np.median(v))  # noqa: E731
    radius = scenario.params.get("robot_radius", 0)
    print(f"{scenario.name}: {len(scenario.obstacles)} obstacles, robot radius {radius:g}, {len(drag)} endpoint moves, "
          f"{len(obstacle)} obstacle moves")
    print("endpoint move, median ms per planner: "
          + "  ".join(f"{name} {ms([p[name] for p in parts]):.1f}" for name in ("dapf", "pruned", "tight", "vg")))
    print(f"endpoint move p95 {1000 * float(np.percentile(drag, 95)):.1f} ms, obstacle move p95 "
          f"{1000 * float(np.percentile(obstacle, 95)):.1f} ms")
    if profiler:
        pstats.Stats(profiler).sort_stats("cumulative").print_stats(30)
    print(f"drag_median_ms={ms(drag):.1f} obstacle_median_ms={ms(obstacle):.1f}")


if __name__ == "__main__":
    main()
