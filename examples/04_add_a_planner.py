"""Add a planner to the registry

Every planner `plan` runs is an entry of the registry `dapf_core.PLANNERS` (a `Planner`: its
key, label, colour and line style, and the run that produces it). A run is a function from a
`dapf_core.PlanContext` (the scenario, its free space, the parameters, the runs done so far) to a
`dapf_core.RunOutput` (the results by key). Here we write the simplest planner there is, the straight
line from start to goal when nothing is in the way, register it, and plan two bundled
scenarios: its answer is printed by `dapf plan`'s own table, beside the others.
"""

import time

import numpy as np

import dapf_core
from dapf.cli import main as dapf_command


def run_straight(ctx: dapf_core.PlanContext) -> dapf_core.RunOutput:
    """The segment start -> goal if it lies in the free space, else no path (and why)."""
    t0 = time.perf_counter()
    start, goal = ctx.scenario.start, ctx.scenario.goal
    if ctx.free_space.segment_is_free(start, goal):
        result = dapf_core.found_path(np.array([start, goal]), time.perf_counter() - t0)
    else:
        result = dapf_core.not_found("the straight line crosses an obstacle", time.perf_counter() - t0)
    return dapf_core.RunOutput({"straight": result}, {})


dapf_core.register(dapf_core.Planner("straight", "straight line", (0, 114, 178), "solid", run="straight"), run_straight)
print("registered:", ", ".join(p.name for p in dapf_core.PLANNERS))

plans = dapf_core.plan(dapf_core.bundled_scenario("empty"))
print(f"on 'empty' the straight line is {plans.straight.length:.2f} long, the visibility graph's {plans.vg.length:.2f}")

files = dapf_core.bundled_scenarios()
dapf_command(["plan", str(files["empty"]), str(files["u_trap"])])  # the CLI's table: the new row is last
