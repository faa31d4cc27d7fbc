"""The access gate against the real server (127.0.0.1 only, the token asked for there).

Refused requests (no token, a wrong one, the token only in the Referer, a websocket without it)
must get 403 and never make a session, while the server keeps serving the right key.
"""

from __future__ import annotations

import os
import random
import socket
import subprocess
import sys
import threading
import time
import urllib.error
import urllib.request

import pytest
import viser
from websockets.exceptions import ConnectionClosed, InvalidStatus
from websockets.sync.client import connect

from dapf.access import Access, Limits
from dapf.browser import free_port
from dapf.server import App
from dapf_core.scenarios.bundled import bundled_scenario

from .loadtest import _camera_message, gui_messages

TOKEN = "right-token-123"
PROTOCOL = [f"viser-v{viser.__version__}"]


@pytest.fixture
def app():
    served = App(bundled_scenario("u_trap"), port=free_port(), access=Access(token=TOKEN))
    yield served
    served.stop()


def _get(url: str, headers: dict | None = None) -> tuple[int, bytes, dict]:
    request = urllib.request.Request(url, headers=headers or {})
    try:
        with urllib.request.urlopen(request, timeout=30) as response:
            return response.status, response.read(), dict(response.headers)
    except urllib.error.HTTPError as exc:
        return exc.code, exc.read(), dict(exc.headers)


def _wait(condition, seconds: float = 30.0) -> bool:
    deadline = time.time() + seconds
    while time.time() < deadline:
        if condition():
            return True
        time.sleep(0.02)
    return condition()


def _refused(url: str, headers: dict | None = None) -> int:
    try:
        with connect(url, subprotocols=PROTOCOL, additional_headers=headers, open_timeout=30) as ws:
            ws.send(_camera_message())
    except InvalidStatus as exc:
        return exc.response.status_code
    return 101


def test_http_without_the_right_token_is_refused_and_the_right_one_served(app):
    base = f"http://127.0.0.1:{app.server.get_port()}"
    for url, headers in ((f"{base}/", None), (f"{base}/?token=wrong", None), (f"{base}/?token=", None),
                         (f"{base}/", {"Referer": f"{base}/?token={TOKEN}"}),  # only in the Referer
                         (f"{base}/?token={TOKEN[:-1]}", None), (f"{base}/index.html", None)):
        status, body, _ = _get(url, headers)
        assert status == 403, url
        assert TOKEN.encode() not in body and b"<title>Viser" not in body
    status, body, headers = _get(f"{base}/?token={TOKEN}")
    assert status == 200 and b"<title>Viser</title>" in body
    cookie = headers["Set-Cookie"]
    assert cookie.startswith(f"dapf_{app.server.get_port()}={TOKEN};") and "HttpOnly" in cookie
    # The cookie alone (what the browser sends next) is enough; a wrong cookie is not.
    assert _get(f"{base}/", {"Cookie": f"dapf_{app.server.get_port()}={TOKEN}"})[0] == 200
    assert _get(f"{base}/", {"Cookie": f"dapf_{app.server.get_port()}=nope"})[0] == 403
    assert _get(f"{base}/", {"Cookie": f"dapf_1={TOKEN}"})[0] == 403  # another port's cookie


def test_websocket_without_the_token_is_refused_and_makes_no_session(app):
    port = app.server.get_port()
    url = f"ws://127.0.0.1:{port}"
    assert _refused(url) == 403
    assert _refused(f"{url}/?token=wrong") == 403
    assert _refused(url, {"Referer": f"http://127.0.0.1:{port}/?token={TOKEN}"}) == 403
    assert _refused(url, {"Cookie": f"dapf_{port}=wrong"}) == 403
    assert app.sessions == {}
    # The server still serves the right key, by query parameter and by cookie.
    assert len(gui_messages(f"{url}/?token={TOKEN}", seconds=2)) > 1000  # the GUI streamed to it
    assert _wait(lambda: app.sessions == {})
    with connect(url, subprotocols=PROTOCOL, additional_headers={"Cookie": f"dapf_{port}={TOKEN}"}) as ws:
        ws.send(_camera_message())
        assert _wait(lambda: len(app.sessions) == 1)
        session = next(iter(app.sessions.values()))
        assert _wait(lambda: session.last_plans is not None, 120)  # planned: it reached a session


def test_fuzzed_bytes_from_an_unauthenticated_client_never_reach_a_session(app):
    port = app.server.get_port()
    rng = random.Random(7)
    calls = []
    app.server.on_client_connect(lambda client: calls.append(client.client_id))
    for k in range(40):
        with socket.create_connection(("127.0.0.1", port), timeout=10) as raw:
            handshake = (f"GET /?token=x{k} HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nUpgrade: websocket\r\n"
                         f"Connection: Upgrade\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n"
                         f"Sec-WebSocket-Version: 13\r\nSec-WebSocket-Protocol: {PROTOCOL[0]}\r\n\r\n").encode()
            frames = bytes(rng.randrange(256) for _ in range(rng.randrange(1, 2000)))
            raw.settimeout(10)
            if k % 2 == 0:  # a handshake with a wrong token, then websocket-looking frames anyway
                raw.sendall(handshake)
                answer = raw.recv(200)
                assert answer.startswith(b"HTTP/1.1 403"), answer
            try:
                raw.sendall(frames)
                raw.recv(200)
            except (TimeoutError, ConnectionError):
                pass
    assert calls == [] and app.sessions == {}
    assert app.guard.gate.refused >= 20
    # ... and the server goes on serving a client with the token.
    with connect(f"ws://127.0.0.1:{port}/?token={TOKEN}", subprotocols=PROTOCOL) as ws:
        ws.send(_camera_message())
        assert _wait(lambda: len(app.sessions) == 1)


def test_loopback_without_a_token_stays_open():
    served = App(bundled_scenario("u_trap"), port=free_port())
    try:
        status, body, headers = _get(f"http://127.0.0.1:{served.server.get_port()}/")
        assert status == 200 and "Set-Cookie" not in headers
    finally:
        served.stop()


def test_the_session_cap_refuses_past_it_with_a_page_saying_so():
    served = App(bundled_scenario("u_trap"), port=free_port(), limits=Limits(max_sessions=2))
    port = served.server.get_port()
    url = f"ws://127.0.0.1:{port}"
    try:
        first = connect(url, subprotocols=PROTOCOL)
        second = connect(url, subprotocols=PROTOCOL)
        for ws in (first, second):
            ws.send(_camera_message())
        assert _wait(lambda: len(served.sessions) == 2)
        assert _refused(url) == 503
        status, body, _ = _get(f"http://127.0.0.1:{port}/")
        assert status == 503 and b"is full" in body and b"2 sessions" in body
        first.close()
        assert _wait(lambda: len(served.guard.gate.admitted) == 1)
        with connect(url, subprotocols=PROTOCOL) as third:  # a freed place is taken again
            third.send(_camera_message())
            assert _wait(lambda: len(served.sessions) == 2)
        second.close()
    finally:
        served.stop()


def test_an_idle_tab_is_closed_and_its_session_dropped():
    served = App(bundled_scenario("u_trap"), port=free_port(), limits=Limits(idle_seconds=0.6))
    try:
        with connect(f"ws://127.0.0.1:{served.server.get_port()}", subprotocols=PROTOCOL) as ws:
            ws.send(_camera_message())
            assert _wait(lambda: len(served.sessions) == 1)
            session = next(iter(served.sessions.values()))
            closed = None
            deadline = time.time() + 30
            while time.time() < deadline and closed is None:
                try:
                    ws.recv(timeout=1)
                except TimeoutError:
                    continue
                except ConnectionClosed as exc:
                    closed = exc
            assert closed is not None and closed.rcvd is not None and closed.rcvd.code == 1002
            assert "idle" in closed.rcvd.reason
        assert _wait(lambda: served.sessions == {}) and session.closed
        assert served.guard.idle_closed == 1
    finally:
        served.stop()


def test_a_client_over_its_message_rate_is_slowed_not_dropped():
    rate, burst = 40.0, 10.0
    served = App(bundled_scenario("u_trap"), port=free_port(),
                 limits=Limits(events_per_second=rate, event_burst=burst))
    try:
        with connect(f"ws://127.0.0.1:{served.server.get_port()}", subprotocols=PROTOCOL) as ws:
            t0 = time.monotonic()
            for _ in range(81):
                ws.send(_camera_message())
            admission = next(iter(served.guard.gate.admitted.values()))
            seen = []
            while admission.messages < 81 and time.monotonic() - t0 < 60:
                seen.append((time.monotonic() - t0, admission.messages))
                time.sleep(0.05)
            # Never more than the burst plus the rate times the time elapsed (+1: the message in hand).
            assert all(n <= burst + rate * t + 1 for t, n in seen), seen
            assert admission.messages == 81 and admission.throttled > 0  # all of them arrived, slowed
    finally:
        served.stop()


def test_the_gate_refuses_a_viser_it_was_not_written_for(monkeypatch):
    from dapf import vhook

    monkeypatch.setattr(vhook.viser, "__version__", "1.2.0")
    with pytest.raises(vhook.ViserChanged, match="1.2.0"):
        App(bundled_scenario("u_trap"), port=free_port())


def test_cli_prints_the_tokened_address_once_and_asks_for_it():
    port = free_port()
    env = dict(os.environ, DAPF_TOKEN="from-the-environment")
    proc = subprocess.Popen([sys.executable, "-m", "dapf", "serve", "--host", "127.0.0.1", "--port", str(port),
                             "--require-token"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    try:
        line = ""
        deadline = time.time() + 120
        while time.time() < deadline and "serving" not in line:
            line = proc.stdout.readline()
        assert f"http://127.0.0.1:{port}/?token=from-the-environment" in line
        assert _get(f"http://127.0.0.1:{port}/")[0] == 403
        assert _get(f"http://127.0.0.1:{port}/?token=from-the-environment")[0] == 200
    finally:
        proc.terminate()
        out, err = proc.communicate(timeout=30)
    assert "from-the-environment" not in out + err  # printed once, never logged again


def test_cli_refuses_contradictory_or_bad_access_flags():
    for args, field in ((["--no-token", "--token", "x"], "--no-token"), (["--max-sessions", "0"], "--max-sessions"),
                        (["--idle-minutes", "0"], "--idle-minutes"), (["--token", " "], "--token"),
                        (["--token", "a;b=c"], "--token")):
        proc = subprocess.run([sys.executable, "-m", "dapf", "serve", *args], capture_output=True, text=True, timeout=60)
        assert proc.returncode == 2 and proc.stderr.startswith(f"error: {field}") and "Traceback" not in proc.stderr


def test_a_tab_joining_during_the_warm_up_says_preparing_and_plans_once_ready():
    release = threading.Event()
    started = threading.Event()

    def prepare():
        started.set()
        release.wait(60)

    served = App(bundled_scenario("u_trap"), port=free_port(), prepare=prepare)
    try:
        assert started.wait(10)
        with connect(f"ws://127.0.0.1:{served.server.get_port()}", subprotocols=PROTOCOL) as ws:
            ws.send(_camera_message())
            assert _wait(lambda: len(served.sessions) == 1)
            client_id, session = next(iter(served.sessions.items()))
            tab = served.tabs[client_id]
            assert _wait(lambda: "preparing" in tab.panel.status.content)
            assert session.last_plans is None and not served.guard.ready.is_set()
            release.set()
            assert _wait(lambda: session.last_plans is not None, 120)
            assert _wait(lambda: "planned" in tab.panel.status.content)
    finally:
        release.set()
        served.stop()
