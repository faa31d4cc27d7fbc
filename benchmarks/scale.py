"""How planning time and memory grow with the number of obstacles, at the paper's density.

    python benchmarks/scale.py [--sizes 500,1000,2000] [--seeds 3]

Each size N gets a seeded paper-style scene (axis-aligned squares of side 10-30, at least 4
apart, start and goal near opposite corners) in a square whose side grows as 750 sqrt(N / 200),
so the density stays that of the paper's N = 200 in 750 x 750. Each is planned once, cold, by
`plan` in a fresh process (so its peak memory is its own), for seeds 0 .. `--seeds` - 1
(medians over them are printed: scenes differ, and the machine is shared). Prints per size
`n=<N> dapf_s=<x> vg_s=<y> total_s=<z> rss_mb=<m>` (dapf_s: DAPF with pruning and tightening,
vg_s: one VG query, both including the free space they build; rss_mb: the process's peak
resident memory) and, last, the exponents k of time ~ N^k fitted over the sizes.
"""

from __future__ import annotations

import argparse
import json
import math
import resource
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from dapf_core.scenarios.random import PAPER_SIZE, random_scenario  # noqa: E402


def scene(n: int, seed: int):
    return random_scenario(n, seed, size=PAPER_SIZE * math.sqrt(n / 200.0), name=f"scale_n{n}_s{seed}")


def one(n: int, seed: int) -> dict:
    """Plan one scene in this process; returns its figures."""
    from dapf_core.run.plan import plan

    s = scene(n, seed)
    plan(random_scenario(5, 1))  # loads the compiled kernels (a one-off per process)
    t0 = time.perf_counter()
    plans = plan(s)
    total = time.perf_counter() - t0
    assert plans.vg.found and plans.tight.found, s.name
    return {"n": n, "dapf_s": plans.dapf.seconds + plans.pruned.seconds + plans.tight.seconds,
            "vg_s": plans.vg.seconds, "total_s": total, "rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
            "tight_over_vg": plans.tight.length / plans.vg.length, "vg_nodes": plans.vg.stats.get("nodes")}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", default="500,1000,2000")
    ap.add_argument("--seeds", type=int, default=3, help="scenes per size (one fresh process each); medians")
    ap.add_argument("--seed", type=int, default=0, help=argparse.SUPPRESS)  # the child's scene
    ap.add_argument("--one", type=int, default=None, help=argparse.SUPPRESS)  # the per-size child process
    args = ap.parse_args()
    if args.one is not None:
        print(json.dumps(one(args.one, args.seed)))
        return
    rows = []
    for n in (int(v) for v in args.sizes.split(",")):
        runs = []
        for seed in range(args.seeds):
            out = subprocess.run([sys.executable, __file__, "--one", str(n), "--seed", str(seed)],
                                 capture_output=True, text=True, check=True)
            runs.append(json.loads(out.stdout.splitlines()[-1]))
        row = {key: float(np.median([r[key] for r in runs])) for key in runs[0]}
        rows.append(row)
        print(f"n={n} dapf_s={row['dapf_s']:.3f} vg_s={row['vg_s']:.3f} total_s={row['total_s']:.3f} "
              f"rss_mb={row['rss_mb']:.0f}  (tight/vg {row['tight_over_vg']:.4f}, vg nodes {row['vg_nodes']:.0f})", flush=True)
    if len(rows) >= 2:
        logn = np.log([r["n"] for r in rows])
        fit = {key: float(np.polyfit(logn, np.log([r[key] for r in rows]), 1)[0]) for key in ("dapf_s", "vg_s", "total_s")}
        print("exponent " + " ".join(f"{key}~N^{k:.2f}" for key, k in fit.items()))


if __name__ == "__main__":
    main()
