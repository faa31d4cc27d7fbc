"""Planning on grid maps in Moving AI's families, at 512 x 512 (or --size), measured cold.

    python benchmarks/maps.py [--families maze-1,room-8,...] [--size 512] [--queries 5] [--time-limit 60]

Per family, in a fresh process (so its peak memory is its own): the project's generator
(dapf_core/maps/generate.py) draws the map, it is written as a Moving AI `.map`, then read and
polygonised (`load_s`: read + polygonise + the cell-by-cell check); `--queries` random queries
between cells an 8-connected path joins are planned by `plan` without a cache, each one cold
(`dapf_s`: DAPF with pruning and tightening, `vg_s`: one VG query, both including the free
space they build; medians over the queries). Prints per family
`family=<f> load_s=<x> dapf_s=<y> vg_s=<z> rss_mb=<m> tight_worst=<t>` (tight_worst: the
worst tight / VG length; rss_mb: the process's peak resident memory) and what was not found.
Targets (issue 25): load <= 2 s, DAPF <= 1 s, VG <= 0.3 s, memory <= 1.5 GB, tight_worst <= 1.02.
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from dapf_core.maps.generate import FAMILIES  # noqa: E402


def one(family: str, size: int, queries: int, seed: int, time_limit: float) -> dict:
    """Load and plan one family's map in this process; returns its figures."""
    from dapf_core.maps.generate import family_grid, make_queries
    from dapf_core.maps.grid import grid_scenario
    from dapf_core.maps.load import load_map
    from dapf_core.maps.movingai import write_map
    from dapf_core.run.compiled import prepare
    from dapf_core.run.plan import plan

    prepare()
    grid = family_grid(family, size, seed)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / f"{grid.name}.map"
        write_map(path, grid)
        t0 = time.perf_counter()
        geometry = load_map(path)
        load_s = time.perf_counter() - t0
    rows = []
    for q in make_queries(grid, queries, path.name, seed + 1):
        scenario = grid_scenario(geometry, *q.endpoints(), family)
        plans = plan(scenario, time_limit=time_limit)
        d, p, t, v = plans.dapf, plans.pruned, plans.tight, plans.vg
        rows.append({"dapf_s": d.seconds + p.seconds + t.seconds, "vg_s": v.seconds, "vg_found": v.found,
                     "tight_found": t.found, "ratio": t.length / v.length if t.found and v.found else None,
                     "vg_over_optimum": v.length / q.optimum if v.found and q.optimum else None,
                     "reason": d.reason or v.reason})
    ratios = [r["ratio"] for r in rows if r["ratio"] is not None]
    return {"family": family, "load_s": load_s, "dapf_s": float(np.median([r["dapf_s"] for r in rows])),
            "dapf_max_s": max(r["dapf_s"] for r in rows), "vg_s": float(np.median([r["vg_s"] for r in rows])),
            "vg_max_s": max(r["vg_s"] for r in rows),
            "rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
            "tight_worst": max(ratios) if ratios else float("nan"), "tight_median": float(np.median(ratios)) if ratios else float("nan"),
            "not_found": [r["reason"] for r in rows if not (r["vg_found"] and r["tight_found"])],
            "obstacles": len(geometry.obstacles), "vertices": sum(len(o) for o in geometry.obstacles),
            "vg_over_optimum": float(np.median([r["vg_over_optimum"] for r in rows if r["vg_over_optimum"]] or [float("nan")]))}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--families", default=",".join(FAMILIES))
    ap.add_argument("--size", type=int, default=512)
    ap.add_argument("--queries", type=int, default=5)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--time-limit", type=float, default=60.0, help="seconds each planner may take per query")
    ap.add_argument("--one", default=None, help=argparse.SUPPRESS)  # the per-family child process
    args = ap.parse_args()
    if args.one is not None:
        print(json.dumps(one(args.one, args.size, args.queries, args.seed, args.time_limit)))
        return
    for family in args.families.split(","):
        out = subprocess.run([sys.executable, __file__, "--one", family, "--size", str(args.size), "--queries",
                              str(args.queries), "--seed", str(args.seed), "--time-limit", str(args.time_limit)],
                             capture_output=True, text=True)
        if out.returncode:
            print(f"family={family} failed: {(out.stderr.strip().splitlines() or ['?'])[-1]}", flush=True)
            continue
        r = json.loads(out.stdout.splitlines()[-1])
        missing = f"  NOT FOUND {len(r['not_found'])}: {r['not_found'][0]}" if r["not_found"] else ""
        print(f"family={family} load_s={r['load_s']:.3f} dapf_s={r['dapf_s']:.3f} vg_s={r['vg_s']:.3f} "
              f"rss_mb={r['rss_mb']:.0f} tight_worst={r['tight_worst']:.4f}  (max dapf {r['dapf_max_s']:.2f} s, "
              f"max vg {r['vg_max_s']:.2f} s, tight median {r['tight_median']:.4f}, vg/8-conn {r['vg_over_optimum']:.3f}, "
              f"{r['obstacles']} polygons, {r['vertices']} vertices){missing}", flush=True)


if __name__ == "__main__":
    main()
