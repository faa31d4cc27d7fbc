"""A classroom on one server: one presenter replaying u_trap while N followers watch.

    python benchmarks/classroom.py [--followers 40] [--cap 60] [--seconds 20]

The server (`App` with a token and a follow key, as `dapf serve --present` makes it) runs in this
process; the presenter's and the followers' websocket clients run in a child process (so their
decoding does not share the server's GIL), speaking viser's protocol (tests/loadtest.py) on
127.0.0.1. Every replay step shows in a tab as narration tagged `data-dapf-replay='N'`; the delay
of step N is the time a follower's client received it minus the time the presenter's did.
Prints the median and p95 delay, the share of steps each follower saw (the mirror draws the
newest step: a follower may skip steps the presenter passed within one mirror period), memory
per follower (server process RSS growth / followers) and whether the session cap refuses
connection cap + 1.
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import os
import re
import statistics
import sys
import threading
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

STEP = re.compile(rb"data-dapf-replay='(\d+)'")


def _clients(port: int, token: str, follow: str, followers: int, seconds: float, ready, go, done, out) -> None:
    """Child process: the presenter's and the followers' clients; puts {name: {step: first arrival}}."""
    import viser
    from websockets.sync.client import connect

    from tests.loadtest import _camera_message, _payload

    frames: dict[str, list[tuple[float, bytes]]] = {}
    recording = threading.Event()
    sockets = []

    def read(name: str, ws) -> None:
        kept = frames.setdefault(name, [])
        try:
            for message in ws:  # kept raw with their arrival time, decoded after the window
                if recording.is_set() and isinstance(message, bytes):
                    kept.append((time.time(), message))
        except Exception:
            pass

    names = ["presenter"] + [f"follower {k}" for k in range(followers)]
    for name in names:
        query = f"token={token}" if name == "presenter" else f"follow={follow}"
        ws = connect(f"ws://127.0.0.1:{port}/?{query}", subprotocols=[f"viser-v{viser.__version__}"],
                     max_size=None, open_timeout=60)
        ws.send(_camera_message())
        sockets.append(ws)
        threading.Thread(target=read, args=(name, ws), daemon=True).start()
        time.sleep(0.05)
    ready.set()
    go.wait(300)
    recording.set()
    time.sleep(seconds)
    recording.clear()
    seen: dict[str, dict[int, float]] = {}
    for name, kept in list(frames.items()):
        steps = seen.setdefault(name, {})
        for arrival, message in kept:
            for match in STEP.finditer(_payload(message)):
                steps.setdefault(int(match.group(1)), arrival)
    out.put(seen)
    done.wait(600)  # the parent probes the cap while these stay connected
    for ws in sockets:
        ws.close()


def _rss_mb() -> float:
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
    return float("nan")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--followers", type=int, default=40)
    ap.add_argument("--cap", type=int, default=60)
    ap.add_argument("--seconds", type=float, default=20.0, help="seconds of replay measured")
    args = ap.parse_args()

    import viser
    from websockets.exceptions import InvalidStatus
    from websockets.sync.client import connect

    from dapf.access import Access, Limits
    from dapf.browser import free_port
    from dapf.server import App
    from dapf_core.run.compiled import prepare
    from dapf_core.scenarios.bundled import bundled_scenario

    prepare()
    token, follow = "bench-token", "bench-follow"
    app = App(bundled_scenario("u_trap"), port=free_port(), access=Access(token=token, follow_key=follow),
              limits=Limits(max_sessions=args.cap))
    assert app.classroom is not None
    port = app.server.get_port()
    ctx = mp.get_context("spawn")
    ready, go, done, out = ctx.Event(), ctx.Event(), ctx.Event(), ctx.Queue()
    before = _rss_mb()
    child = ctx.Process(target=_clients, args=(port, token, follow, args.followers, args.seconds, ready, go, done, out))
    child.start()
    try:
        ready.wait(600)
        deadline = time.time() + 120
        while time.time() < deadline and (len(app.classroom.followers) < args.followers or not app.sessions):
            time.sleep(0.1)
        presenter = next(iter(app.sessions.values()))
        presenter.replanner.idle(120)
        while time.time() < deadline and presenter.last_plans is None:
            time.sleep(0.1)
        time.sleep(2.0)  # the mirror draws the plans in every follower
        connected = _rss_mb()
        cpu0, wall0 = os.times(), time.time()
        go.set()
        assert presenter.replay(), "the presenter could not start the replay"
        results = out.get(timeout=args.seconds + 300)
        cpu1, wall1 = os.times(), time.time()
        after = _rss_mb()
        # The cap: fill it up to --cap connections, then one more must be refused.
        extra, refused = [], None
        try:
            while len(app.guard.gate.admitted) < args.cap:
                ws = connect(f"ws://127.0.0.1:{port}/?token={token}", subprotocols=[f"viser-v{viser.__version__}"],
                             open_timeout=60)
                extra.append(ws)
            try:
                connect(f"ws://127.0.0.1:{port}/?token={token}", subprotocols=[f"viser-v{viser.__version__}"],
                        open_timeout=60).close()
                refused = "admitted (cap broken)"
            except InvalidStatus as exc:
                refused = f"refused with HTTP {exc.response.status_code}"
        finally:
            held = len(app.guard.gate.admitted)
            for ws in extra:
                ws.close()
    finally:
        done.set()
        child.join(60)
        app.stop()

    lead = results.get("presenter", {})
    delays, shares = [], []
    for name, steps in results.items():
        if name == "presenter":
            continue
        matched = [steps[n] - lead[n] for n in steps if n in lead]
        delays += matched
        shares.append(len(matched) / max(1, len(lead)))
    delays.sort()

    print(f"load: {os.getloadavg()[0]:.2f} (1-min average at the end), cores: {os.cpu_count()}")
    print(f"followers: {args.followers}; replay steps the presenter's client received: {len(lead)}")
    if delays:
        p95 = delays[min(len(delays) - 1, int(0.95 * len(delays)))]
        print(f"step delay presenter -> follower: median {1000 * statistics.median(delays):.0f} ms, "
              f"p95 {1000 * p95:.0f} ms, max {1000 * delays[-1]:.0f} ms ({len(delays)} step arrivals)")
        print(f"share of the presenter's steps each follower saw: median {statistics.median(shares):.2f}, "
              f"min {min(shares):.2f}")
    print(f"server RSS: {before:.0f} MB before, {connected:.0f} MB with the tabs connected, {after:.0f} MB after "
          f"the replay; per follower {(connected - before) / max(1, args.followers):.1f} MB "
          f"(includes the presenter's session)")
    busy = (cpu1.user + cpu1.system - cpu0.user - cpu0.system) / max(1e-9, wall1 - wall0)
    print(f"server process CPU during the replay: {busy:.2f} cores")
    print(f"session cap {args.cap}: {held} connections held, connection {args.cap + 1} {refused}")


if __name__ == "__main__":
    main()
