"""Live latency of the visualiser: a move reaching the server -> new paths and surface sent.

    python benchmarks/live_latency.py [--scenario static_scenarios/paper_n50.json] [--moves 60]
                                      [--on-request voronoi,rrt_star] [--sampling-time 0.5]
    python benchmarks/live_latency.py --family room-32 [--size 512] [--moves 30]    # a generated map
    python benchmarks/live_latency.py --scenario MAP.map|MAP.pgm|ROS.zip              # a map file

Serves the app on a free loopback port, connects a real headless Chromium tab, then calls the
session's move handlers (what a drag event runs on arrival) for start, obstacle and vertex
moves (a vertex handle's drag: start, one update, end), one at a time, and times each until
the session has sent that state's paths and surface.
Then sends a burst of 100 start moves in one second and counts the re-plans it caused.
`--on-request` runs those planners too, as ticking their layers does (default: none, as the app starts).
A map (a file the upload button takes, or `--family` drawn by dapf_core/maps/generate.py and
written as a `.map`) is read as an upload is, start and goal as the app chooses them; only
start moves are timed there (a map's cells are not dragged one by one), within 2% of its
diagonal.
"""

from __future__ import annotations

import argparse
import sys
import threading
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from dapf.browser import Browser, free_port  # noqa: E402
from dapf.server import App  # noqa: E402
from dapf_core import is_map_upload, upload_scenario  # noqa: E402
from dapf_core.geometry.freespace import build_free_space  # noqa: E402
from dapf_core.maps.generate import family_grid  # noqa: E402
from dapf_core.maps.movingai import write_map  # noqa: E402
from dapf_core.scenarios.scenario import load_scenario  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent


def instrument(session):
    """Record when each serial's paths and surface have been sent."""
    shown: dict[int, float] = {}
    done = threading.Condition()
    real = session.replanner._done
    session.planner_ms = {}  # serial -> each planner's own milliseconds in that re-plan

    def show(request, plans):
        real(request, plans)
        with done:
            shown[request.serial] = time.perf_counter()
            session.planner_ms[request.serial] = {k: r.seconds * 1000 for k, r in plans.results.items()}
            done.notify_all()

    session.replanner._done = show
    return shown, done


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--scenario", default=str(ROOT / "static_scenarios" / "paper_n50.json"))
    ap.add_argument("--moves", type=int, default=60, help="timed moves (a third each: start, obstacle, vertex)")
    ap.add_argument("--on-request", default="", help="on-request planners to run too (comma-separated)")
    ap.add_argument("--sampling-time", type=float, default=0.5, help="their budget, seconds per planner")
    ap.add_argument("--family", default=None, help="plan a generated map of this family (maze-8, room-32, street, ...)")
    ap.add_argument("--size", type=int, default=512, help="with --family: cells a side")
    args = ap.parse_args()
    if args.family:
        import tempfile

        path = Path(tempfile.mkdtemp()) / f"{args.family}-{args.size}.map"
        write_map(path, family_grid(args.family, args.size, 0))
        args.scenario = str(path)
    is_map = is_map_upload(args.scenario)
    scenario = upload_scenario(Path(args.scenario).name, Path(args.scenario).read_bytes()) if is_map \
        else load_scenario(args.scenario)
    kinds = ("start",) if is_map else ("start", "obstacle", "vertex")
    jitter = 0.02 * float(np.hypot(scenario.width, scenario.height)) if is_map else 15.0
    print(f"{scenario.name}: {len(scenario.obstacles)} obstacles, {sum(map(len, scenario.obstacles))} vertices, "
          f"start {scenario.start}, goal {scenario.goal}", flush=True)
    app = App(scenario, port=free_port())
    rng = np.random.default_rng(0)
    try:
        with Browser() as browser:
            page, session = browser.open(app, timeout=600)
            shown, done = instrument(session)
            if args.on_request:
                assert session.change_sampling(args.sampling_time, 0)
                assert session.choose_planners(args.on_request.split(",")), "an on-request planner was refused"
                session.replanner.idle(60)
            free = build_free_space(scenario)
            latencies: dict[str, list[float]] = {"start": [], "obstacle": [], "vertex": []}
            timed: list[int] = []  # the serials timed
            session.replanner.idle(600)  # the first (cold) plan
            for k in range(args.moves):
                kind = kinds[k % len(kinds)]
                if kind == "vertex":  # grabbed first (as a drag's start event); the update is timed
                    index = int(rng.integers(len(session.scenario.obstacles)))
                    vertex = int(rng.integers(len(session.scenario.obstacles[index])))
                    session.drag_vertex(index, vertex, "start")
                t0 = time.perf_counter()
                if kind == "start":
                    while True:
                        xy = np.asarray(scenario.start) + rng.uniform(-jitter, jitter, 2)
                        if free.point_is_free(xy) and scenario.bounds[0] <= xy[0] <= scenario.bounds[2] \
                                and scenario.bounds[1] <= xy[1] <= scenario.bounds[3]:
                            break
                    ok = session.move_endpoint("start", xy)
                elif kind == "obstacle":
                    ok = session.move_obstacle(int(rng.integers(len(session.scenario.obstacles))), *rng.uniform(-3, 3, 2))
                else:
                    xy = np.asarray(session.scenario.obstacles[index][vertex]) + rng.uniform(-2, 2, 2)
                    ok = session.drag_vertex(index, vertex, "update", xy)
                    session.drag_vertex(index, vertex, "end", xy)
                if not ok:  # an invalid place (a vertex through an edge, a square onto the start): not timed
                    continue
                serial = session.serial
                with done:
                    done.wait_for(lambda serial=serial: serial in shown, timeout=120)
                latencies[kind].append(shown[serial] - t0)
                timed.append(serial)
                time.sleep(0.05)
            session.replanner.idle(30)
            runs_before = session.replanner.runs
            target = None
            t_burst = time.perf_counter()
            for k in range(100):
                xy = (scenario.start[0] + 0.2 * k, scenario.start[1] + 0.1 * (k % 5))
                if session.move_endpoint("start", xy):
                    target = xy
                time.sleep(max(0.0, t_burst + (k + 1) * 0.01 - time.perf_counter()))
            session.replanner.idle(60)
            burst = session.replanner.runs - runs_before
            last_ok = (
                target is not None
                and session.shown_serial == session.serial
                and tuple(session.last_plans.vg.path[0]) == tuple(map(float, target))
                and session.shown_scenario == session.scenario
            )
    finally:
        app.stop()
    every = np.array(latencies["start"] + latencies["obstacle"] + latencies["vertex"]) * 1000
    for kind, values in latencies.items():
        v = np.array(values) * 1000
        if not len(v):
            continue
        print(f"{kind:>8} moves: n={len(v)} median {np.median(v):.1f} ms  p95 {np.percentile(v, 95):.1f} ms  max {v.max():.1f} ms")
    split = {k: np.median([session.planner_ms[t][k] for t in timed]) for k in session.planner_ms[timed[0]]}
    print("of which each planner's own median:", ", ".join(f"{k} {v:.1f} ms" for k, v in split.items()))
    print(f"burst: 100 moves in {1.0:.1f} s -> {burst} re-plans")
    print(f"median_ms={np.median(every):.1f} p95_ms={np.percentile(every, 95):.1f} burst_replans={burst} "
          f"last_state_shown={'true' if last_ok else 'false'}")


if __name__ == "__main__":
    main()
