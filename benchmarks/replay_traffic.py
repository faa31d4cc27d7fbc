"""What a replay of the method sends to a browser: bytes per step and per frame, at default speed.

    python benchmarks/replay_traffic.py [static_scenarios/u_trap.json] [--speed 1]

Serves the scenario, connects one client speaking viser's protocol (tests/loadtest.py), lets it
plan, then replays the method (Session.replay) and counts the websocket bytes received until the
replay ends: per replay step, per clock frame (the most in one frame), the replay's duration
against the timeline's own, and the load average.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from dapf_core.scenarios.scenario import load_scenario  # noqa: E402
from tests.loadtest import Client  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenario", nargs="?", default=str(ROOT / "static_scenarios/u_trap.json"))
    ap.add_argument("--speed", type=float, default=1.0)
    args = ap.parse_args()
    from dapf.browser import free_port
    from dapf.replay import FPS
    from dapf.server import App

    scenario = load_scenario(args.scenario)
    port = free_port()
    app = App(scenario, port=port)
    client = Client(0, f"ws://127.0.0.1:{port}")
    try:
        client.open()
        deadline = time.time() + 120
        while not app.sessions and time.time() < deadline:
            time.sleep(0.02)
        (sid, session), = app.sessions.items()
        session.replanner.idle(120)
        tab = app.tabs[sid]
        time.sleep(1.0)  # the first plan's drawing has gone out
        frames: list[int] = []
        shown = tab.replay_clock._show

        def counted(done: int) -> None:  # bytes the client has received when each frame is drawn
            frames.append(client.received_bytes)
            shown(done)

        tab.replay_clock._show = counted
        tab.replay_clock.speed = args.speed
        before = client.received_bytes
        t0 = time.perf_counter()
        assert session.replay(), "nothing to replay"
        tab.replay_clock.wait(600)
        seconds = time.perf_counter() - t0
        time.sleep(0.5)  # the last frame's messages arrive
        total = client.received_bytes - before
        steps = tab.timeline.total
        per_frame = [b - a for a, b in zip(frames[:-1], frames[1:])]
        expected = sum(tab.timeline.seconds_per_event(k) for k in range(steps)) / args.speed
        print(f"{Path(args.scenario).name}: {steps} steps in {seconds:.1f} s (timeline {expected:.1f} s at speed "
              f"{args.speed:g}), {len(frames)} frames at up to {FPS} fps; {total / 1e3:.0f} kB received, "
              f"{total / steps:.0f} B/step, most in one frame {max(per_frame, default=0) / 1e3:.1f} kB; "
              f"load {os.getloadavg()[0]:.2f}")
    finally:
        client.close()
        app.stop()


if __name__ == "__main__":
    main()
