"""What recording DAPF's descents costs: a whole plan with and without `trace=True`, side by side.

    python benchmarks/trace_cost.py [static_scenarios/paper_n200.json] [--repeats 30]

Runs the two alternately (so machine load falls on both alike) and prints the median of each,
their ratio, the trace's size as `dapf plan --json --trace` writes it, and the load average.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from dapf_core.run.plan import plan  # noqa: E402
from dapf_core.scenarios.scenario import load_scenario  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenario", nargs="?", default=str(Path(__file__).parent.parent / "static_scenarios/paper_n200.json"))
    ap.add_argument("--repeats", type=int, default=30)
    args = ap.parse_args()
    scenario = load_scenario(args.scenario)
    plan(scenario, trace=True)  # compile and warm
    times: dict[bool, list[float]] = {False: [], True: []}
    for _ in range(args.repeats):
        for trace in (False, True):
            t0 = time.perf_counter()
            plan(scenario, trace=trace)
            times[trace].append(time.perf_counter() - t0)
    plain, traced = (statistics.median(times[k]) * 1e3 for k in (False, True))
    plans = plan(scenario, trace=True)
    size = sum(len(json.dumps(t.to_json())) for t in plans.dapf.traces)
    steps = sum(t.steps for t in plans.dapf.traces)
    print(f"{Path(args.scenario).name}: plan {plain:.1f} ms, with trace {traced:.1f} ms "
          f"(x{traced / plain:.3f}); trace {steps} steps, {size / 1e3:.0f} kB of JSON "
          f"({size / max(steps, 1):.0f} B/step); load {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
