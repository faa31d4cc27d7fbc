"""DAPF on scenes with necks narrower than any grid: completeness, quality and time per family.

    python benchmarks/necks.py [--scenes 100] [--seed 0] [--only slit,maze]

Families (dapf_core/scenarios/necks.py, registered in scenarios/families.py): walls with one slit (one ulp to a few units, straight or
bent), thin-walled rooms with doors, pinches between nested obstacles, thin-walled mazes; all
at random scales (1e-3 .. 1e6) and offsets (up to 1e7). Prints, per family: how often DAPF's
`found` agrees with the exact free space's connectivity, tight / VG length (median, worst), on
how many scenes tight came from the grid's shortest path (the candidate tried where the
descents' tight path is not within 5% of the straight distance) and the worst of the descents'
own tight paths (before that candidate), DAPF's time (field + descents, median, worst),
tightening's (pruning excluded; median, worst) and the most
obstacles seen, with the load average of the machine while it ran (timings on a shared machine
are noisy: compare medians). One small plan first loads the compiled kernels, outside every
timing (as planners.py does).
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from dapf_core.run.plan import plan  # noqa: E402
from dapf_core.scenarios.families import NECK_FAMILIES, family_scene  # noqa: E402
from dapf_core.scenarios.random import random_scenario  # noqa: E402


def measure(family: str, seeds: range) -> dict:
    agree, free, ratios, own, seconds, tight_s, obstacles, routed, grid = 0, 0, [], [], [], [], 0, 0, 0
    for seed in seeds:
        s = family_scene(family, seed)
        plans = plan(s)
        connected = plans.free_space.connected(s.start, s.goal)
        agree += plans.dapf.found == connected
        if plans.dapf.found:
            free += plans.free_space.path_is_free(plans.dapf.path) and plans.free_space.path_is_free(plans.tight.path)
            routed += bool(plans.dapf.stats.get("routed"))
        else:
            free += 1
        if plans.tight.found and plans.vg.found and plans.vg.length > 0:
            ratios.append(plans.tight.length / plans.vg.length)
            own.append(plans.tight.stats.get("descent_length", plans.tight.length) / plans.vg.length)
            grid += plans.tight.stats.get("descent_from") == "grid"
        seconds.append(plans.dapf.seconds)
        tight_s.append(plans.tight.seconds)
        obstacles = max(obstacles, len(s.obstacles))
    r = np.array(ratios) if ratios else np.array([np.nan])
    o = np.array(own) if own else np.array([np.nan])
    return {
        "scenes": len(seeds), "agree": agree, "free": free, "routed": routed,
        "tight_med": float(np.median(r)), "tight_max": float(np.max(r)), "grid": grid, "own_max": float(np.max(o)),
        "dapf_med": float(np.median(seconds)), "dapf_max": float(np.max(seconds)),
        "tight_s_med": float(np.median(tight_s)), "tight_s_max": float(np.max(tight_s)), "obstacles_max": obstacles,
    }


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenes", type=int, default=100)
    parser.add_argument("--seed", type=int, default=0, help="first seed; scene k of a family uses seed + k")
    parser.add_argument("--only", default=",".join(NECK_FAMILIES))
    args = parser.parse_args(argv)
    print(f"load average before: {' '.join(f'{v:.2f}' for v in os.getloadavg())}")
    print("| family | scenes | found agrees | paths free | routed | tight/VG med | tight/VG worst | tight from grid "
          "| descents' tight/VG worst | DAPF s med | DAPF s worst | tight s med | tight s worst | obstacles max |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    plan(random_scenario(5, 1))  # loads the compiled kernels once, outside every timing
    t0 = time.perf_counter()
    for family in args.only.split(","):
        m = measure(family, range(args.seed, args.seed + args.scenes))
        print(f"| {family} | {m['scenes']} | {100 * m['agree'] / m['scenes']:.0f}% | {m['free']}/{m['scenes']} "
              f"| {m['routed']} | {m['tight_med']:.4f} | {m['tight_max']:.4f} | {m['grid']} | {m['own_max']:.4f} "
              f"| {m['dapf_med']:.3f} "
              f"| {m['dapf_max']:.3f} | {m['tight_s_med']:.3f} | {m['tight_s_max']:.3f} | {m['obstacles_max']} |",
              flush=True)
    print(f"load average after: {' '.join(f'{v:.2f}' for v in os.getloadavg())}; {time.perf_counter() - t0:.0f} s")


if __name__ == "__main__":
    main()
