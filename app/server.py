"""The viser server: one Session and one VisualTab per browser tab, and `dapf serve`."""

from __future__ import annotations

import logging
import sys
import threading
import time
from collections.abc import Callable

import viser

from dapf_core import (
    DEFAULT_SCENARIO,
    Scenario,
    ScenarioError,
    bundled_scenario,
    bundled_scenarios,
    with_robot_radius,
)

from .access import FOLLOW, FULL, Access, Limits, new_key
from .classroom import Classroom, Follower, restore
from .cli import missing_extra
from .guard import Guard
from .guide import LessonGuide
from .lesson import Lesson, LessonError, load_lesson
from .scenarios import file_or_bundled
from .session import DEFAULT_TIME_LIMIT, Session
from .view import VisualTab

log = logging.getLogger("dapf.app")
LOOPBACK = ("127.0.0.1", "localhost", "::1")


class App:
    """A viser server whose every client gets its own Session (state) and VisualTab (views)."""

    def __init__(self, scenario: Scenario, host: str = "127.0.0.1", port: int = 8080,
                 time_limit: float | None = DEFAULT_TIME_LIMIT, access: Access | None = None,
                 limits: Limits | None = None, prepare: Callable[[], None] | None = None,
                 lesson: Lesson | None = None):
        self.scenario = scenario
        self.time_limit = time_limit
        self.lesson = lesson  # every new tab opens on its first step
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
        # With a follow key (`dapf serve --present`): the full-key tab presents, follow-key tabs follow.
        self.shown_host = reachable_host(host)  # the address links are printed and shown with
        self.classroom: Classroom | None = None
        # `--present`: every tab with the full key presents as it opens (the lecturer's, taking over);
        # a classroom started from the panel's button is presented only by tabs that press it.
        self.present_on_connect = self.guard.access.follow_key is not None
        self._present_lock = threading.Lock()
        if self.guard.access.follow_key is not None:
            self.classroom = Classroom(self._follow_url(self.guard.access.follow_key), self._fork)
        self.guides: dict[int, LessonGuide] = {}
        self.server.on_client_connect(self._connect)
        self.server.on_client_disconnect(self._disconnect)

    def _connect(self, client: viser.ClientHandle) -> None:
        session = None
        try:
            if self.classroom is not None and self.guard.role(client.client_id) == FOLLOW:
                self.classroom.follow(client.client_id, client, lambda events: VisualTab(client, events, self.scenario_names))
                return
            session = Session(self.scenario, self.time_limit, label=f"tab {client.client_id}",
                              planner=self.guard.planner)
            if self.classroom is not None:
                restore(session, self.classroom.start_state())  # a new presenter takes over where the last one was
            guide = LessonGuide(session, self.lesson)
            tab = VisualTab(client, session, self.scenario_names, lesson=guide, lesson_names=guide.names(),
                            on_present_class=lambda: self.present_class(client.client_id))
            self.sessions[client.client_id], self.tabs[client.client_id] = session, tab
            self.guides[client.client_id] = guide
            session.attach(tab)
            self.guard.joined(client.client_id, session, tab)
            if self.classroom is not None and self.present_on_connect:
                self.classroom.present(client.client_id, session, tab, client)
            guide.attach(tab)
        except Exception:  # one tab's failure must not take the server down
            log.exception("could not start a session for client %s", client.client_id)
            self.sessions.pop(client.client_id, None)
            self.tabs.pop(client.client_id, None)
            self.guides.pop(client.client_id, None)
            if session is not None:
                session.close()  # its worker thread ends too

    def _follow_url(self, follow_key: str) -> str:
        return f"http://{self.shown_host}:{self.server.get_port()}/?follow={follow_key}"

    def present_class(self, client_id: int) -> None:
        """The panel's *Present to the class*: this tab presents from now on (a follow key is made on
        a server started without `--present`); it shows the follow link and its QR code."""
        session, tab = self.sessions.get(client_id), self.tabs.get(client_id)
        if session is None or tab is None or self.guard.role(client_id) != FULL:
            return
        problem = missing_extra("classroom")  # the QR code: checked before anything changes
        if problem is not None:
            tab.show_notice(f"Present to the class: {problem}")
            return
        with self._present_lock:  # two tabs pressing at once make one classroom
            if self.classroom is None:
                follow_key = new_key()
                self.guard.allow_followers(follow_key)
                self.classroom = Classroom(self._follow_url(follow_key), self._fork)
            classroom = self.classroom
        classroom.present(client_id, session, tab, tab.client)
        tab.panel.show_status(f"**presenting**: followers open {classroom.follow_url}")

    def _fork(self, client_id: int, follower: Follower, state: dict | None) -> None:
        """*Make my own copy*: a private session of the presenter's state for a follower's tab."""
        session = Session(self.scenario, self.time_limit, label=f"tab {client_id} (own copy)", planner=self.guard.planner)
        restore(session, state)
        follower.events.target = session
        self.sessions[client_id], self.tabs[client_id] = session, follower.tab
        session.attach(follower.tab)

    def _disconnect(self, client: viser.ClientHandle) -> None:
        if self.classroom is not None:
            self.classroom.left(client.client_id)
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
        self.guard.stop()
        if self.classroom is not None:
            self.classroom.stop()
        for session in list(self.sessions.values()):
            session.close()
        self.server.stop()


def reachable_host(host: str) -> str:
    """The address to print for `host`: itself, or for a wildcard bind this machine's outward one
    (a UDP socket's route lookup; nothing is sent)."""
    if host not in ("0.0.0.0", "::", ""):
        return host
    import socket

    try:
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
            probe.connect(("192.0.2.1", 9))  # TEST-NET-1: a route lookup only
            return str(probe.getsockname()[0])
    except OSError:
        return socket.gethostname()


def serve(path: str | None, host: str = "127.0.0.1", port: int = 8080,
          time_limit: float | None = DEFAULT_TIME_LIMIT, robot_radius: float | None = None, token: str | None = None,
          no_token: bool = False, require_token: bool = False, max_sessions: int = 60, idle_minutes: float = 30.0,
          present: bool = False, lesson_name: str | None = None) -> int:
    """`dapf serve`: validate the file (and the lesson) first (exit 2 on error), then serve until Ctrl-C.

    `robot_radius` (None: the file's) is the disc robot's radius every tab starts with. Off
    loopback (or with `require_token`) a key is needed: `token`, else a random one; the address
    printed once carries it. `no_token` serves without one, with a warning."""
    try:
        scenario = file_or_bundled(path) if path else bundled_scenario(DEFAULT_SCENARIO)
        scenario = with_robot_radius(scenario, robot_radius, source=path or DEFAULT_SCENARIO)
        lesson = load_lesson(lesson_name) if lesson_name else None
    except (ScenarioError, LessonError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    if lesson is not None and not path:
        scenario = lesson.steps[0].scenario
    logging.basicConfig(level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")
    logging.getLogger("websockets").setLevel(logging.WARNING)  # not every connection, only problems
    from dapf_core import prepare_compiled as prepare

    if not no_token and (token is None) and (require_token or host not in LOOPBACK):
        token = new_key()
    if no_token and host not in LOOPBACK:
        print(f"dapf: WARNING: --no-token: anyone who can reach {host} can open sessions, plan and upload",
              file=sys.stderr, flush=True)
    limits = Limits(max_sessions=max_sessions, idle_seconds=idle_minutes * 60.0)
    follow_key = new_key() if present else None
    app = App(scenario, host=host, port=port, time_limit=time_limit, access=Access(token=token, follow_key=follow_key),
              limits=limits, prepare=lambda: prepare(lambda text: print(text, file=sys.stderr, flush=True)),
              lesson=lesson)
    where = "this machine only" if host in LOOPBACK else f"every client that can reach {host}"
    port = app.server.get_port()  # viser moves to the next free port when the one asked for is taken
    address = f"http://{app.shown_host}:{port}/" + (f"?token={token}" if token else "")
    what = f"the lesson {lesson.name}" if lesson is not None else scenario.name
    print(f"dapf: serving {what} at {address} (reachable from {where}"
          f"{', with its token' if token else ''}); Ctrl-C stops", flush=True)
    if app.classroom is not None:
        print(f"dapf: followers open {app.classroom.follow_url} (read-only; shown with a QR code in the presenter's tab)",
              flush=True)
    try:
        while True:
            time.sleep(3600)
    except KeyboardInterrupt:
        app.stop()
    return 0
