"""Fair planning slots: a light tab's start drags while a heavy tab keeps re-planning a big scene.

    python benchmarks/fair_planning.py [--obstacles 2000] [--moves 15]

Two sessions (no server, no views: their re-plan cycle only). The light one (u_trap) moves its
start `--moves` times and waits for each plan; its median latency is measured alone, then while
the heavy one (a random scene of `--obstacles`) re-plans without pause and replays (a second planning thread), once with the fair slots
(app/slots.py) and once with a plain semaphore of as many slots (what the app had before).
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import threading
import time
from contextlib import contextmanager
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))


class PlainSlots:
    """The old behaviour: a bounded semaphore, any thread may take any free slot, barging allowed."""

    def __init__(self, count: int):
        self._semaphore = threading.BoundedSemaphore(count)

    @contextmanager
    def slot(self, owner):
        with self._semaphore:
            yield


def light_latency(light, moves: int) -> float:
    times = []
    x0, y0 = light.scenario.start
    for k in range(moves):
        t0 = time.perf_counter()
        light.move_endpoint("start", (x0 + (k % 5), y0 + (k % 3)))
        while light.shown_serial != light.serial:
            time.sleep(0.002)
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--obstacles", type=int, default=2000)
    ap.add_argument("--moves", type=int, default=15)
    args = ap.parse_args()

    import dapf.session as session_module
    from dapf.session import Session
    from dapf.slots import FairSlots
    from dapf_core.run.compiled import prepare
    from dapf_core.scenarios.bundled import bundled_scenario
    from dapf_core.scenarios.random import random_scenario

    prepare()
    # Bigger than the paper's 750 x 750 so that --obstacles of its sizes fit.
    heavy_scene = random_scenario(args.obstacles, 1, size=750.0 * max(1.0, (args.obstacles / 800) ** 0.5))
    cores = os.cpu_count() or 1
    results = {}
    for label, slots in (("fair slots", FairSlots(cores)), ("plain semaphore", PlainSlots(cores))):
        session_module.PLANNING_SLOTS = slots  # type: ignore[assignment]
        light = Session(bundled_scenario("u_trap"), label="light")
        light.replan()
        light.replanner.idle(120)
        light_latency(light, 3)  # warm its caches
        alone = light_latency(light, args.moves)
        heavy = Session(heavy_scene, label="heavy")
        busy = threading.Event()
        busy.set()

        def churn(heavy=heavy, busy=busy):
            while busy.is_set():
                heavy.replan()  # and again, as soon as it is planned
                heavy.replanner.idle(300)

        def replaying(heavy=heavy, busy=busy):  # its replay plans too, on a second thread (as Session.replay)
            from dapf_core.run.plan import plan

            while busy.is_set():
                with session_module.PLANNING_SLOTS.slot(heavy):
                    plan(heavy_scene, heavy.params, time_limit=10.0)

        worker = threading.Thread(target=churn, daemon=True)
        worker.start()
        second = threading.Thread(target=replaying, daemon=True)
        second.start()
        deadline = time.monotonic() + 300
        while heavy.replans < 1 and time.monotonic() < deadline:
            time.sleep(0.05)  # the heavy tab's first plan (its caches built): from now on it re-plans back to back
        loaded = light_latency(light, args.moves)
        busy.clear()
        heavy.close()
        light.close()
        worker.join(300)
        second.join(300)
        results[label] = (alone, loaded, heavy.replans)
    print(f"load: {os.getloadavg()[0]:.2f} (1-min), cores: {cores}; heavy scene: {args.obstacles} obstacles")
    for label, (alone, loaded, replans) in results.items():
        print(f"{label:>16}: light drag->plan median {1000 * alone:.0f} ms alone, {1000 * loaded:.0f} ms beside "
              f"the heavy tab ({loaded / alone:.1f}x; heavy plans finished meanwhile: {replans})")


if __name__ == "__main__":
    main()
