"""Benchmark a family

A family is a set of scenes made the same way: here six random scenes in the paper's setting
(750 x 750, 40 square obstacles, start and goal near opposite corners), each from its own seed,
so anyone gets the same scenes. Every planner runs on every scene; the table gives how often
it found a path, its median and worst length over the visibility graph's optimum (1 is
optimal) and its median time. `dapf bench` runs the paper's full experiment the same way.
"""

import statistics

import dapf_core

dapf_core.prepare_compiled()  # compile (first run after install) or load the inner loops now, outside every time below
scenes = [dapf_core.random_scenario(40, seed) for seed in range(6)]

ratios = {p.name: [] for p in dapf_core.PLANNERS}
times = {p.name: [] for p in dapf_core.PLANNERS}
for scene in scenes:
    plans = dapf_core.plan(scene)
    for name, result in plans.results.items():
        times[name].append(result.seconds * 1000)
        if result.found:
            ratios[name].append(result.length / plans.vg.length)

print(f"family: {len(scenes)} random scenes with 40 obstacles each")
print(f"{'planner':<8} {'found':>6} {'median / VG':>12} {'worst / VG':>11} {'median ms':>10}")
for name in ratios:
    found = f"{len(ratios[name])}/{len(scenes)}"
    median = f"{statistics.median(ratios[name]):12.4f}" if ratios[name] else f"{'-':>12}"
    worst = f"{max(ratios[name]):11.4f}" if ratios[name] else f"{'-':>11}"
    print(f"{name:<8} {found:>6} {median} {worst} {statistics.median(times[name]):10.1f}")
