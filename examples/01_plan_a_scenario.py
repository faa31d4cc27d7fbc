"""Plan a scenario and print the table

Load the bundled U-trap scenario, run every registered planner on it with `dapf_core.plan`,
and print one line per planner: whether it found a path, its length, the length over the
visibility graph's (the exact optimum, so every ratio is at least 1) and its own time. This is
what `dapf plan static_scenarios/u_trap.json` prints, written out in a dozen lines.
"""

import dapf_core

dapf_core.prepare_compiled()  # compiles the inner loops on a first run after install (once), so the times below are the planners'
scenario = dapf_core.bundled_scenario("u_trap")
plans = dapf_core.plan(scenario)
optimum = plans.vg.length

print(f"{scenario.name}: {len(scenario.obstacles)} obstacle(s), start {scenario.start}, goal {scenario.goal}")
print(f"{'planner':<28} {'found':<6} {'length':>9} {'/ VG':>7} {'ms':>8}")
for planner in dapf_core.PLANNERS:
    result = plans[planner.name]
    length = f"{result.length:9.2f}" if result.found else f"{'-':>9}"
    ratio = f"{result.length / optimum:7.4f}" if result.found else f"{'-':>7}"
    print(f"{planner.label:<28} {str(result.found).lower():<6} {length} {ratio} {result.seconds * 1000:8.1f}"
          f"  {result.reason}")

print(f"local minima DAPF escaped: {plans.dapf.stats['local_minima']}; "
      f"its tight path is {plans.tight.length / optimum - 1:.2%} longer than the optimum")
