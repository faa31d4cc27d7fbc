"""The paper's introduction, measured on one scene: OMPL's PRM*, RRT* and Informed RRT* at equal
budgets against DAPF's tight path and the VG's optimum, and the Voronoi roadmap's clearance.

    python benchmarks/sampling.py [--scenario static_scenarios/paper_n200.json] [--seeds 10]
                                  [--budgets dapf,0.5,2]

A budget `dapf` is DAPF's own time on the scene (field, descents, pruning, tightening, free
space included), so the sampling planners get exactly what DAPF needed. Per planner and budget:
success rate over the seeds, median raw and simplified length over the optimum, median seconds.
Needs the sampling extra (pip install 'dapf[sampling]'). Quote `uptime` with the numbers.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from dapf_core.geometry.freespace import build_free_space  # noqa: E402
from dapf_core.run.plan import plan  # noqa: E402
from dapf_core.sampling.clearance import path_clearance  # noqa: E402
from dapf_core.sampling.ompl_planners import sampling_plan  # noqa: E402
from dapf_core.sampling.options import SamplingOptions, ompl_missing  # noqa: E402
from dapf_core.sampling.voronoi import voronoi_plan  # noqa: E402
from dapf_core.scenarios.scenario import load_scenario  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--scenario", default=str(ROOT / "static_scenarios" / "paper_n200.json"))
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--budgets", default="dapf,0.5,2", help="comma-separated seconds, or dapf for DAPF's own time")
    ap.add_argument("--planners", default="prm_star,rrt_star,informed_rrt_star")
    args = ap.parse_args()
    problem = ompl_missing()
    if problem:
        sys.exit(f"error: {problem}")
    s = load_scenario(args.scenario)
    plan(s)  # compiled kernels and caches loaded outside the timings
    plans = plan(s)
    optimum = plans.vg.length
    dapf_seconds = plans.dapf.seconds + plans.pruned.seconds + plans.tight.seconds
    fs = build_free_space(s)
    print(f"{Path(args.scenario).name}: {len(s.obstacles)} obstacles, load {os.getloadavg()[0]:.1f}")
    print(f"  VG (optimum)   length {optimum:8.2f}  seconds {plans.vg.seconds:.4f}  clearance "
          f"{path_clearance(fs, plans.vg.path):.3f}")
    print(f"  DAPF tight     length {plans.tight.length:8.2f}  / opt {plans.tight.length / optimum:.4f}  "
          f"seconds {dapf_seconds:.4f} (raw + pruning + tightening)  clearance {path_clearance(fs, plans.tight.path):.3f}")
    t0 = time.perf_counter()
    vor = voronoi_plan(fs, s.start, s.goal)
    vor_seconds = time.perf_counter() - t0
    if vor.found:
        print(f"  Voronoi        length {vor.length:8.2f}  / opt {vor.length / optimum:.4f}  seconds {vor_seconds:.4f}  "
              f"clearance {vor.stats['clearance']:.3f}  ({vor.stats['nodes']} nodes, spacing {vor.stats['spacing']:.2f})")
    else:
        print(f"  Voronoi        not found: {vor.reason}")
    print(f"\n  {'planner':<18} {'budget s':>8} {'found':>7} {'raw/opt':>8} {'simpl/opt':>9} {'worst simpl':>11} "
          f"{'seconds':>8} {'checks':>7}")
    for budget_name in (b.strip() for b in args.budgets.split(",") if b.strip()):
        budget = dapf_seconds if budget_name == "dapf" else float(budget_name)
        for kind in (k.strip() for k in args.planners.split(",") if k.strip()):
            runs = [sampling_plan(kind, fs, s.start, s.goal, SamplingOptions(budget, seed)) for seed in range(args.seeds)]
            hits = [r for r in runs if r.found]
            raw = [r.length / optimum for r in hits]
            simp = [r.stats["simplified_length"] / optimum for r in hits]
            med = lambda v: float(np.median(v)) if v else float("nan")  # noqa: E731
            print(f"  {kind:<18} {budget:8.3f} {len(hits):>3}/{len(runs):<3} {med(raw):8.4f} {med(simp):9.4f} "
                  f"{max(simp) if simp else float('nan'):11.4f} {med([r.seconds for r in runs]):8.4f} "
                  f"{med([r.stats['checks'] for r in runs]):7.0f}", flush=True)


if __name__ == "__main__":
    main()
