"""Replay a trace

`plan(scenario, trace=True)` records each DAPF descent step by step: the grid nodes in the
order the walk took them, each one's parent, and every local minimum it escaped. This script
replays the descent from the start of the U-trap in the terminal: at ten moments it prints
where the walk is, how long the path behind it is (rebuilt from the parent chain) and how many
nodes wait on its frontier; then it tells where the walk got stuck and where it spilled over.
The app draws the same record ("Replay the descent" in `dapf serve`'s panel).
"""

import numpy as np

import dapf_core

scenario = dapf_core.bundled_scenario("u_trap")
plans = dapf_core.plan(scenario, trace=True)
trace = plans.dapf.traces[0]  # the descent from the start (a second one, from the goal, may follow)
print(f"descent from the {trace.source}: {trace.steps} steps on a {trace.shape[0]} x {trace.shape[1]} grid, "
      f"reached the goal: {trace.reached}")

for step in np.linspace(0, trace.steps - 1, 10).astype(int):
    x, y = trace.point(tuple(trace.visits[step]))
    behind = trace.points(trace.visits[trace.chain_to(step)])  # the raw path from the start to here
    length = float(np.hypot(*np.diff(behind, axis=0).T).sum())
    print(f"  step {step:5d}: at ({x:6.1f}, {y:6.1f}), path behind {length:7.1f} long, "
          f"frontier {len(trace.frontier_at(step + 1)):4d} nodes")  # after taking this node

for n, escape in enumerate(trace.escapes, 1):
    x, y = trace.point(escape.at)
    print(f"local minimum {n} at ({x:.1f}, {y:.1f}), step {escape.step}: the walk filled the basin", end="")
    if escape.spill_at is None:
        print(" and reached the goal before spilling over")
    else:
        sx, sy = trace.point(escape.spill_at)
        print(f" and spilled over the rim at ({sx:.1f}, {sy:.1f}) at step {escape.spill_step}")

# The parent chain of the last step, with the exact start and goal joined on, is DAPF's raw path.
raw = np.vstack([scenario.start, trace.points(trace.visits[trace.chain_to(trace.steps - 1)]), scenario.goal])
same = raw.shape == plans.dapf.path.shape and np.allclose(raw, plans.dapf.path)
print(f"rebuilt raw path: {len(raw)} points, the same as plans.dapf.path: {same}")
