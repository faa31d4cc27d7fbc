"""Quality and speed of DAPF (short and paper fields), pruning, tightening and the VG, side by
side with extremitypathfinder in one run.

    python benchmarks/planners.py [--scenes 10] [--epf /path/to/venv/bin/python] [--epf-jit /path/to/other/bin/python]
                                  [--only 'paper N=200,dense N=200'] [--robot-radius 0,5]

extremitypathfinder 2.7.2 pins numpy < 2, so it runs in its own venv as a subprocess
(benchmarks/epf_runner.py); without --epf its columns are skipped. --epf-jit names a second venv
with numba installed beside it (its JIT). Prints medians, worst cases and time ratios per scene
family: "dapf ms" is the whole DAPF pipeline (free space, field, both descents, pruning,
tightening), "vg ms" one VG query in plan(), "cold ms" one VG query from scratch (free space,
its edge grid and the graph built, nothing cached but the compiled code), "drag ms" a VG
re-query after a small start move. EPF's time is its store + query. Where the grid's shortest
path supplied tight (tried when the descents' tight path is not within 5% of the straight
distance), the row says on how many scenes, with the descents' own tight ratios (median/max).
--robot-radius R (or a comma-separated list, run in turn on the same scenes) plans for a disc of
radius R; scenes whose start or goal lies closer than the largest R to an obstacle are left out
of every radius's rows (counted), and each row ends with its median whole-plan time ("plan ms":
DAPF pipeline + VG) and its ratio to the first radius's on the same scenes.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import shapely

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from dapf_core.field.potential import FieldParams  # noqa: E402
from dapf_core.geometry.configuration import configuration_space  # noqa: E402
from dapf_core.geometry.freespace import build_free_space  # noqa: E402
from dapf_core.run.plan import plan  # noqa: E402
from dapf_core.scenarios.families import family_scene  # noqa: E402
from dapf_core.scenarios.scenario import ScenarioError, load_scenario, with_robot_radius  # noqa: E402
from dapf_core.visibility.graph import VisibilityGraph  # noqa: E402

TRAPS = ["u_trap", "wall_gap", "narrow_passage", "l_shape", "maze", "goal_touching_obstacle", "pinch_wall"]


def families(scenes: int):
    for n in (50, 100, 150, 200):
        yield f"paper N={n}", [family_scene("paper", 100 + k, n) for k in range(scenes)]
    for n in (100, 200):
        yield f"dense N={n}", [family_scene("dense", 200 + k, n) for k in range(scenes)]
    yield "rotated N=100", [family_scene("rotated", 300 + k, 100) for k in range(scenes)]
    root = Path(__file__).resolve().parent.parent / "static_scenarios"
    yield "traps", [load_scenario(root / f"{t}.json") for t in TRAPS]


def epf_times(epf_python: str, scenarios) -> list[dict]:
    jobs = []
    for k, s in enumerate(scenarios):
        region = build_free_space(s).region
        poly = region if region.geom_type == "Polygon" else next(p for p in region.geoms if p.covers(shapely.Point(s.start)))
        poly = shapely.orient_polygons(poly)
        jobs.append(json.dumps({"id": k, "boundary": list(poly.exterior.coords)[:-1],
                                "holes": [list(r.coords)[:-1] for r in poly.interiors], "start": s.start, "goal": s.goal}))
    out = subprocess.run([epf_python, str(Path(__file__).parent / "epf_runner.py")], input="\n".join(jobs),
                         capture_output=True, text=True, check=True)
    return [json.loads(line) for line in out.stdout.splitlines()]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--scenes", type=int, default=10)
    ap.add_argument("--epf", default=None, help="python of a venv with extremitypathfinder installed")
    ap.add_argument("--epf-jit", default=None, help="python of a venv with extremitypathfinder and numba installed")
    ap.add_argument("--only", default=None, help="comma-separated family names to run, e.g. 'paper N=200,dense N=200'")
    ap.add_argument("--robot-radius", default="0", help="disc robot radius, or comma-separated radii run in turn")
    args = ap.parse_args()
    radii = [float(r) for r in args.robot_radius.split(",") if r.strip()]
    print(f"{'family':<14} {'R':>5} {'field':<6} {'raw med':>8} {'pruned med/max':>15} {'tight med/max':>14} {'minima':>7} "
          f"{'dapf ms':>8} {'vg ms':>7} {'cold ms':>8} {'drag ms':>8} {'epf ms':>8} {'epf/cold':>8} {'epf/dapf':>8} "
          f"{'jit ms':>8} {'jit/cold':>8} {'jit/dapf':>8} {'plan ms':>8} {'/ R0':>6}")
    plan(family_scene("paper", 1, 5))  # loads the compiled kernels once, outside every timing
    wanted = {f.strip() for f in args.only.split(",")} if args.only else None
    for name, scenes in families(args.scenes):
        if wanted is not None and name not in wanted:
            continue
        try_all = [(s, [_with_radius(s, r) for r in radii]) for s in scenes]
        kept = [disc for _, disc in try_all if all(d is not None for d in disc)]
        if len(kept) < len(scenes):
            print(f"{name}: {len(scenes) - len(kept)} of {len(scenes)} scenes left out (start or goal closer than "
                  f"R = {max(radii):g} to an obstacle)")
        base_ms: dict[str, float] = {}
        for ri, radius in enumerate(radii):
            _rows(name, radius, [disc[ri] for disc in kept], args, base_ms)


def _with_radius(scenario, radius):
    try:
        return with_robot_radius(scenario, radius) if radius else scenario
    except ScenarioError:
        return None


def _rows(name, radius, scenes, args, base_ms) -> None:
    nan = float("nan")
    if not scenes:
        return
    epf = epf_times(args.epf, scenes) if args.epf and not radius else None
    jit = epf_times(args.epf_jit, scenes) if args.epf_jit and not radius else None
    for field in ("short", "paper"):
        raw, pru, tig, own, mins, t_dapf, t_vg, t_drag, t_cold = [], [], [], [], [], [], [], [], []
        lengths, t_plan = [], []
        for s in scenes:
            t0 = time.perf_counter()
            plans = plan(s, FieldParams(field=field, robot_radius=radius))
            t_plan.append(time.perf_counter() - t0)
            vg = plans.vg.length
            lengths.append(vg)
            raw.append(plans.dapf.length / vg)
            pru.append(plans.pruned.length / vg)
            tig.append(plans.tight.length / vg)
            own.append((plans.tight.stats.get("descent_length", plans.tight.length) / vg,
                        plans.tight.stats.get("descent_from") == "grid"))
            mins.append(plans.dapf.stats["local_minima"])
            t_dapf.append(plans.dapf.seconds + plans.pruned.seconds + plans.tight.seconds)
            t_vg.append(plans.vg.seconds)
            if field == "short":
                t0 = time.perf_counter()  # one query from nothing: free space, edge grid, graph
                graph = VisibilityGraph(build_free_space(configuration_space(s, radius)))
                graph.shortest_path(s.start, s.goal)
                t_cold.append(time.perf_counter() - t0)
                for step in range(1, 11):  # a drag: the same obstacles, the start moved in 10 small steps
                    moved = (s.start[0] + 0.7 * step, s.start[1] + 0.4 * step)
                    t0 = time.perf_counter()
                    graph.shortest_path(moved, s.goal)
                    t_drag.append(time.perf_counter() - t0)
        med = lambda v: float(np.median(v)) if len(v) else nan  # noqa: E731
        dapf_ms, cold_ms = med(t_dapf) * 1000, med(t_cold) * 1000
        peers = []
        for runs in (epf, jit):
            ms = med([e["seconds"] for e in runs if "seconds" in e]) * 1000 if runs else nan
            peers.append(f"{ms:8.0f} {ms / cold_ms:8.0f} {ms / dapf_ms:8.0f}")
        same = ""
        if field == "short":
            for label, runs in (("epf", epf), ("jit", jit)):
                if runs:
                    ok = [e for e in runs if e.get("length")]
                    agree = sum(abs(e["length"] - lengths[e["id"]]) <= 1e-9 * e["length"] for e in ok)
                    same += f"  same length as {label}: {agree}/{len(ok)}"
        routes = sum(taken for _, taken in own)
        if routes:  # the grid's shortest path supplied tight there (pipeline.CERTIFIED): say so
            mine = [r for r, _ in own]
            same += f"  tight from the grid on {routes}/{len(own)} (descents' tight {med(mine):.4f}/{max(mine):.4f})"
        plan_ms = med(t_plan) * 1000
        base = base_ms.setdefault(field, plan_ms)
        same += f" {plan_ms:8.1f} {plan_ms / base:6.2f}"
        print(f"{name:<14} {radius:5g} {field:<6} {med(raw):8.3f} {med(pru):7.4f}/{max(pru):.4f} {med(tig):7.4f}/{max(tig):.4f} "
              f"{med(mins):7.1f} {dapf_ms:8.1f} {med(t_vg) * 1000:7.1f} {cold_ms:8.1f} {med(t_drag) * 1000:8.2f} "
              f"{peers[0]} {peers[1]}{same}", flush=True)


if __name__ == "__main__":
    main()
