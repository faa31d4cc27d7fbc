"""The viser server: one Session and one VisualTab per browser tab, and `dapf serve`."""

from __future__ import annotations

import logging
import sys
import time
from collections.abc import Callable

import viser

from dapf_core.scenarios.bundled import DEFAULT_SCENARIO, bundled_scenario, bundled_scenarios
from dapf_core.scenarios.scenario import Scenario, ScenarioError, load_scenario

from .access import Access, Limits, new_key
from .guard import Guard
from .session import DEFAULT_TIME_LIMIT, Session
from .view import VisualTab

log = logging.getLogger("dapf.app")
LOOPBACK = ("127.0.0.1", "localhost", "::1")


class App:
    """A viser server whose every client gets its own Session (state) and VisualTab (views)."""

    def __init__(self, scenario: Scenario, host: str = "127.0.0.1", port: int = 8080,
                 time_limit: float | None = DEFAULT_TIME_LIMIT, access: Access | None = None,
                 limits: Limits | None = None, prepare: Callable[[], None] | None = None):
        self.scenario = scenario
        self.time_limit = time_limit
        self.scenario_names = list(bundled_scenarios())
        # Every request passes the guard first: keys, the session cap, idle tabs, message rates.
        self.guard = Guard(access or Access(), limits or Limits(), prepare)
        self.server = self.guard.start(host=host, port=port)
        self.server.scene.set_up_direction("+z")
        self.server.scene.configure_environment_map(hdri=None)  # costly in software rendering
        # Without the environment map the default lights leave vertical faces black: an ambient
        # light gives obstacles readable sides.
        self.server.scene.add_light_ambient("/lights/ambient", intensity=0.8)
        self.sessions: dict[int, Session] = {}
        self.tabs: dict[int, VisualTab] = {}
        self.server.on_client_connect(self._connect)
        self.server.on_client_disconnect(self._disconnect)

    def _connect(self, client: viser.ClientHandle) -> None:
        session = None
        try:
            session = Session(self.scenario, self.time_limit, label=f"tab {client.client_id}",
                              planner=self.guard.planner)
            tab = VisualTab(client, session, self.scenario_names)
            self.sessions[client.client_id], self.tabs[client.client_id] = session, tab
            session.attach(tab)
            self.guard.joined(client.client_id, session, tab)
        except Exception:  # one tab's failure must not take the server down
            log.exception("could not start a session for client %s", client.client_id)
            self.sessions.pop(client.client_id, None)
            self.tabs.pop(client.client_id, None)
            if session is not None:
                session.close()  # its worker thread ends too

    def _disconnect(self, client: viser.ClientHandle) -> None:
        session = self.sessions.pop(client.client_id, None)
        self.tabs.pop(client.client_id, None)
        if session is not None:
            session.close()

    def tab_of(self, session: Session) -> VisualTab:
        """The views of a session (tests and `dapf shot` drive both)."""
        return next(self.tabs[k] for k, s in self.sessions.items() if s is session)

    def stop(self) -> None:
        self.guard.stop()
        for session in list(self.sessions.values()):
            session.close()
        self.server.stop()


def serve(path: str | None, host: str = "127.0.0.1", port: int = 8080,
          time_limit: float | None = DEFAULT_TIME_LIMIT, token: str | None = None, no_token: bool = False,
          require_token: bool = False, max_sessions: int = 60, idle_minutes: float = 30.0) -> int:
    """`dapf serve`: validate the file first (exit 2 on error), then serve until Ctrl-C.

    Off loopback (or with `require_token`) a key is needed: `token`, else a random one; the
    address printed once carries it. `no_token` serves without one, with a warning."""
    try:
        scenario = load_scenario(path) if path else bundled_scenario(DEFAULT_SCENARIO)
    except ScenarioError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    logging.basicConfig(level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")
    logging.getLogger("websockets").setLevel(logging.WARNING)  # not every connection, only problems
    from dapf_core.run.compiled import prepare

    if not no_token and (token is None) and (require_token or host not in LOOPBACK):
        token = new_key()
    if no_token and host not in LOOPBACK:
        print(f"dapf: WARNING: --no-token: anyone who can reach {host} can open sessions, plan and upload",
              file=sys.stderr, flush=True)
    limits = Limits(max_sessions=max_sessions, idle_seconds=idle_minutes * 60.0)
    app = App(scenario, host=host, port=port, time_limit=time_limit, access=Access(token=token), limits=limits,
              prepare=lambda: prepare(lambda text: print(text, file=sys.stderr, flush=True)))
    where = "this machine only" if host in LOOPBACK else f"every client that can reach {host}"
    port = app.server.get_port()  # viser moves to the next free port when the one asked for is taken
    address = f"http://{host}:{port}/" + (f"?token={token}" if token else "")
    print(f"dapf: serving {scenario.name} at {address} (reachable from {where}"
          f"{', with its token' if token else ''}); Ctrl-C stops", flush=True)
    try:
        while True:
            time.sleep(3600)
    except KeyboardInterrupt:
        app.stop()
    return 0
