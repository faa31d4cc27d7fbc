"""The viser server: one Session and one VisualTab per browser tab, and `dapf serve`."""

from __future__ import annotations

import logging
import sys
import time

import viser

from dapf_core import DEFAULT_SCENARIO, Scenario, ScenarioError, bundled_scenario, bundled_scenarios, load_scenario

from .guide import LessonGuide
from .lesson import Lesson, LessonError, load_lesson
from .session import DEFAULT_TIME_LIMIT, Session
from .view import VisualTab

log = logging.getLogger("dapf.app")
LOOPBACK = ("127.0.0.1", "localhost", "::1")


class App:
    """A viser server whose every client gets its own Session (state) and VisualTab (views)."""

    def __init__(self, scenario: Scenario, host: str = "127.0.0.1", port: int = 8080,
                 time_limit: float | None = DEFAULT_TIME_LIMIT, lesson: Lesson | None = None):
        self.scenario = scenario
        self.time_limit = time_limit
        self.lesson = lesson  # every new tab opens on its first step
        self.scenario_names = list(bundled_scenarios())
        self.server = viser.ViserServer(host=host, port=port, verbose=False)
        self.server.scene.set_up_direction("+z")
        self.server.scene.configure_environment_map(hdri=None)  # costly in software rendering
        # Without the environment map the default lights leave vertical faces black: an ambient
        # light gives obstacles readable sides.
        self.server.scene.add_light_ambient("/lights/ambient", intensity=0.8)
        self.sessions: dict[int, Session] = {}
        self.tabs: dict[int, VisualTab] = {}
        self.guides: dict[int, LessonGuide] = {}
        self.server.on_client_connect(self._connect)
        self.server.on_client_disconnect(self._disconnect)

    def _connect(self, client: viser.ClientHandle) -> None:
        session = None
        try:
            session = Session(self.scenario, self.time_limit, label=f"tab {client.client_id}")
            guide = LessonGuide(session, self.lesson)
            tab = VisualTab(client, session, self.scenario_names, lesson=guide, lesson_names=guide.names())
            self.sessions[client.client_id], self.tabs[client.client_id] = session, tab
            self.guides[client.client_id] = guide
            session.attach(tab)
            guide.attach(tab)
        except Exception:  # one tab's failure must not take the server down
            log.exception("could not start a session for client %s", client.client_id)
            self.sessions.pop(client.client_id, None)
            self.tabs.pop(client.client_id, None)
            self.guides.pop(client.client_id, None)
            if session is not None:
                session.close()  # its worker thread ends too

    def _disconnect(self, client: viser.ClientHandle) -> None:
        session = self.sessions.pop(client.client_id, None)
        self.tabs.pop(client.client_id, None)
        self.guides.pop(client.client_id, None)
        if session is not None:
            session.close()

    def guide_of(self, session: Session) -> LessonGuide:
        """The lesson guide of a session's tab."""
        return next(self.guides[k] for k, s in self.sessions.items() if s is session)

    def tab_of(self, session: Session) -> VisualTab:
        """The views of a session (tests and `dapf shot` drive both)."""
        return next(self.tabs[k] for k, s in self.sessions.items() if s is session)

    def stop(self) -> None:
        for session in list(self.sessions.values()):
            session.close()
        self.server.stop()


def serve(path: str | None, host: str = "127.0.0.1", port: int = 8080,
          time_limit: float | None = DEFAULT_TIME_LIMIT, lesson_name: str | None = None) -> int:
    """`dapf serve`: validate the file (and the lesson) first (exit 2 on error), then serve until Ctrl-C."""
    try:
        scenario = load_scenario(path) if path else bundled_scenario(DEFAULT_SCENARIO)
        lesson = load_lesson(lesson_name) if lesson_name else None
    except (ScenarioError, LessonError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    if lesson is not None and not path:
        scenario = lesson.steps[0].scenario
    logging.basicConfig(level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")
    logging.getLogger("websockets").setLevel(logging.WARNING)  # not every connection, only problems
    app = App(scenario, host=host, port=port, time_limit=time_limit, lesson=lesson)
    where = "this machine only" if host in LOOPBACK else f"every client that can reach {host}"
    port = app.server.get_port()  # viser moves to the next free port when the one asked for is taken
    what = f"the lesson {lesson.name}" if lesson is not None else scenario.name
    print(f"dapf: serving {what} at http://{host}:{port} (reachable from {where}); Ctrl-C stops", flush=True)
    try:
        while True:
            time.sleep(3600)
    except KeyboardInterrupt:
        app.stop()
    return 0
