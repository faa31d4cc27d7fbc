"""Many real websocket clients dragging at once: the server must hold, and every tab end right.

Each client speaks viser's own protocol (the `viser-v<version>` subprotocol, msgpack
messages): it sends the camera message a browser sends on connect, drains everything the
server streams to it, and drags its start marker by sending the TransformControlsUpdate
messages a browser sends while a gizmo is dragged (~20 per second). Used by the test suite
and by `benchmarks/load_sessions.py`; binds and connects on 127.0.0.1 only.
"""

from __future__ import annotations

import math
import os
import threading
import time
import urllib.request
from dataclasses import dataclass, field

import msgspec
import viser
import zstandard
from websockets.sync.client import connect

from dapf.browser import free_port
from dapf.server import App
from dapf.style import SURFACE_HEIGHT
from dapf.world import world_scale


def rss_mb() -> float:
    """This process's resident memory (Linux /proc), in MB."""
    with open(f"/proc/{os.getpid()}/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
    return math.nan


def _camera_message() -> bytes:
    return msgspec.msgpack.encode({
        "type": "ViewerCameraMessage", "wxyz": [1.0, 0.0, 0.0, 0.0], "position": [5.0, -5.0, 10.0], "fov": 1.3,
        "near": 0.01, "far": 1000.0, "image_height": 700, "image_width": 1000, "look_at": [5.0, 5.0, 0.0],
        "up_direction": [0.0, 0.0, 1.0],
    })


def _payload(frame: bytes) -> bytes:
    """The msgpack part of one viser frame: [8 B size][8 B compressed size][zstd msgpack][binary buffers]."""
    size, compressed = int.from_bytes(frame[:8], "little"), int.from_bytes(frame[8:16], "little")
    return zstandard.ZstdDecompressor().decompress(frame[16:16 + compressed], max_output_size=size)


def gui_messages(url: str, seconds: float = 5.0) -> bytes:
    """The (decompressed msgpack) messages a fresh client receives from `url` in its first `seconds`."""
    received = []
    with connect(url, subprotocols=[f"viser-v{viser.__version__}"], max_size=None, open_timeout=30) as ws:
        ws.send(_camera_message())
        deadline = time.time() + seconds
        while time.time() < deadline:
            try:
                message = ws.recv(timeout=max(0.05, deadline - time.time()))
            except TimeoutError:
                break
            received.append(_payload(message) if isinstance(message, bytes) else message.encode())
    return b"".join(received)


@dataclass
class Client:
    """One fake browser tab: a websocket, a reader thread, and the drags it sent."""

    index: int
    url: str
    received_bytes: int = 0
    sent: int = 0
    errors: list = field(default_factory=list)
    last_target: tuple | None = None

    def open(self) -> None:
        self.ws = connect(self.url, subprotocols=[f"viser-v{viser.__version__}"], max_size=None, open_timeout=30)
        self.ws.send(_camera_message())
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self) -> None:
        try:
            for message in self.ws:
                self.received_bytes += len(message)
        except Exception as exc:  # closed at the end: only unexpected errors count
            if not getattr(self, "_closing", False):
                self.errors.append(repr(exc))

    def drag(self, owner: str, scale: float, centre, seconds: float, rate: float = 20.0) -> None:
        """Drag the start marker round a small circle (scenario units) at `rate` events/s."""
        t0 = time.perf_counter()
        k = 0
        while time.perf_counter() - t0 < seconds:
            angle = 0.7 * k + self.index
            target = (centre[0] + 12.0 * math.cos(angle), centre[1] + 12.0 * math.sin(angle))
            position = [target[0] * scale, target[1] * scale, SURFACE_HEIGHT + 0.3]
            self.ws.send(msgspec.msgpack.encode({"type": "TransformControlsUpdateMessage", "name": "/start",
                                                 "wxyz": [1.0, 0.0, 0.0, 0.0], "position": position, "owner": owner}))
            self.sent += 1
            self.last_target = target
            k += 1
            time.sleep(max(0.0, t0 + k / rate - time.perf_counter()))

    def close(self) -> None:
        self._closing = True
        self.ws.close()


def run_load(scenario, sessions: int = 20, seconds: float = 10.0, rate: float = 20.0) -> dict:
    """Serve `scenario`, connect `sessions` clients, drag them all for `seconds`; the figures."""
    port = free_port()
    app = App(scenario, port=port)
    url = f"ws://127.0.0.1:{port}"
    before = rss_mb()
    clients = [Client(k, url) for k in range(sessions)]
    probes: list[float] = []
    served = 0  # page loads answered with the page
    try:
        # One at a time, so each client is known to own the session that appeared when it joined:
        # its drags must name that tab's scene (viser drops a message naming another tab's).
        by_client = {}
        deadline = time.time() + 120
        for c in clients:
            known = set(app.sessions)
            c.open()
            while time.time() < deadline and not set(app.sessions) - known:
                time.sleep(0.02)
            new = set(app.sessions) - known
            if new:
                by_client[new.pop()] = c
        held = len(app.sessions)
        for session in app.sessions.values():
            session.replanner.idle(120)
        connected = rss_mb()
        b = scenario.bounds
        scale = world_scale(b)
        threads = []
        for cid, c in by_client.items():
            owner = app.tabs[cid].client.scene._owner_id  # echoed by a real client from the node messages
            threads.append(threading.Thread(target=c.drag, args=(owner, scale, scenario.start, seconds, rate)))
        for t in threads:
            t.start()
        # While they drag: the HTTP side keeps answering (a new visitor can load the page).
        t_end = time.perf_counter() + seconds
        while time.perf_counter() < t_end:
            t0 = time.perf_counter()
            with urllib.request.urlopen(f"http://127.0.0.1:{port}/", timeout=30) as response:
                served += response.status == 200 and b"<html" in response.read().lower()
            probes.append(time.perf_counter() - t0)
            time.sleep(0.5)
        for t in threads:
            t.join()
        # Every drag a client sent reaches its session (under load the last ones may still be on
        # their way), then every session finishes planning: wait for that state, not the clock.
        deadline, handled, still = time.time() + 120, -1, time.time()
        while time.time() < deadline and any(app.sessions[cid].drag_events < c.sent for cid, c in by_client.items()):
            now = sum(app.sessions[cid].drag_events for cid in by_client)
            if now != handled:
                handled, still = now, time.time()
            elif time.time() - still > 20:  # nothing handled for 20 s: what is left never will be
                break
            time.sleep(0.05)
        for session in app.sessions.values():
            session.replanner.idle(120)
        time.sleep(0.5)
        correct = 0
        handled = 0
        replans = 0
        errors = [e for c in clients for e in c.errors]
        for cid, c in by_client.items():
            session = app.sessions[cid]
            handled += session.drag_events
            replans += session.replans
            errors += session.errors
            target = c.last_target
            shown = session.last_plans.vg.path[0] if session.last_plans is not None else None
            if (target is not None and shown is not None and session.shown_serial == session.serial
                    and abs(shown[0] - target[0]) < 1e-6 and abs(shown[1] - target[1]) < 1e-6
                    and session.shown_scenario == session.scenario):
                correct += 1
        during = rss_mb()
    finally:
        for c in clients:
            try:
                c.close()
            except Exception:
                pass
        deadline = time.time() + 30
        while app.sessions and time.time() < deadline:
            time.sleep(0.1)
        left = len(app.sessions)
        app.stop()
    return {
        "sessions_held": held, "events_sent": sum(c.sent for c in clients), "events_received": handled,
        "replans": replans, "sessions_with_own_last_state": correct, "errors": errors,
        "http_probes": len(probes),
        "http_probes_served": served,
        "http_probe_ms_max": max(probes) * 1000 if probes else math.nan,
        "http_probe_ms_median": sorted(probes)[len(probes) // 2] * 1000 if probes else math.nan,
        "rss_mb_before": before, "rss_mb_connected": connected, "rss_mb_after_drags": during,
        "rss_mb_after_disconnect": rss_mb(), "sessions_left_after_disconnect": left,
    }
