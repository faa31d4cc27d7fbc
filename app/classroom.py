"""Presenter and followers: the lecturer's tab drives, every follower tab shows the same, read-only.

The presenter is an ordinary tab (its Session and VisualTab). A follower has a VisualTab but no
session of its own: a mirror thread reads the presenter's public state ten times a second
(scenario, plans, parameters, layers, camera preset, presentation mode, lesson step, replay and its
position)
and draws what changed in each follower, so nothing is planned twice. A follower's edits reach
`ReadOnly`, which refuses them with a notice and puts its screen back; *Make my own copy* forks
the state into a private session of that tab. When the presenter's tab closes the followers
keep the last state; the next tab with the full key takes over from it.
"""

from __future__ import annotations

import html
import logging
import threading
import time
from collections.abc import Callable
from typing import Any
from urllib.parse import urlsplit

from dapf_core import Scenario

log = logging.getLogger("dapf.app")
MIRROR_PERIOD = 0.1  # seconds between two looks at the presenter's state
READ_ONLY = "following the presenter (read-only): *Make my own copy* to try it yourself"


def restore(session: Any, state: dict[str, Any] | None) -> None:
    """Give a session not yet attached the presenter's state (its scenario, where it came from,
    its parameters): a new presenter taking over, a follower's own copy."""
    if state is None:
        return
    from dapf_core import FieldParams

    session.scenario = state["scenario"]
    session.original, session.origin, session.edited = state["original"], state["origin"], state["edited"]
    session.values = dict(state["values"])
    session.params = FieldParams.from_values(session.values)
    session.pruning = state["pruning"]


def qr_svg(text: str) -> str:
    """An inline SVG QR code of `text` (segno, the `classroom` extra)."""
    import segno

    return str(segno.make(text, error="m").svg_inline(scale=4, border=2, dark="#000", light="#fff"))


class ReadOnly:
    """A follower tab's events: refused with a notice (at most every few seconds) until the tab
    forks, then forwarded to its own session."""

    def __init__(self, refused: Callable[[], None]):
        self.target: Any = None
        self._refused = refused
        self._noticed = 0.0

    def __getattr__(self, name: str) -> Callable[..., Any]:
        target = self.__dict__.get("target")
        if target is not None:
            return getattr(target, name)
        return self._refuse

    def _refuse(self, *args: Any, **kwargs: Any) -> bool:
        self._refused()
        return False

    def notice_due(self) -> bool:
        now = time.monotonic()
        if now - self._noticed > 3.0:
            self._noticed = now
            return True
        return False


class Follower:
    """One follower tab: its views, the presenter state drawn in it so far, its copy button."""

    def __init__(self, client_id: int, client: Any, make_tab: Callable[[Any], Any], on_copy: Callable[[int], None]):
        self.client_id = client_id
        self.events = ReadOnly(self._refused)
        self.tab = make_tab(self.events)
        self.applied: dict[str, Any] = {}
        self.lock = threading.Lock()
        self.note = client.gui.add_markdown(f"**{html.escape(READ_ONLY)}**", order=-1001)
        self.copy = client.gui.add_button("Make my own copy", order=-1000)
        self.copy.on_click(lambda _: on_copy(client_id))
        self.tab.panel.show_status("waiting for the presenter's scene")

    def _refused(self) -> None:
        if self.events.notice_due():
            self.tab.show_notice(READ_ONLY)
        with self.lock:  # redraw the scene as the presenter has it (a dragged handle goes back)
            self.applied.pop("obstacles", None)
            self.applied.pop("endpoints", None)


class Classroom:
    """The presenter (one client id), the followers, and the mirror between them."""

    def __init__(self, follow_url: str, fork_session: Callable[[int, Follower, dict[str, Any] | None], None]):
        self.follow_url = follow_url
        self.fork_session = fork_session  # gives a forked follower's tab its own session (the app does)
        self.presenter: tuple[int, Any, Any] | None = None  # (client id, session, tab)
        self.last: dict[str, Any] | None = None  # the presenter's last state (kept when it leaves)
        self.followers: dict[int, Follower] = {}
        self.mirrored = 0  # follower updates drawn (benchmarks read it)
        self.follow_html: dict[int, Any] = {}  # presenter client id -> the HTML with the link and QR code
        self.follow_panels: dict[int, Any] = {}  # ... and the floating panel holding it
        self._lock = threading.RLock()
        self._stopped = threading.Event()
        self._rounds = 0
        self._thread = threading.Thread(target=self._loop, daemon=True, name="dapf-mirror")
        self._thread.start()

    def stop(self) -> None:
        self._stopped.set()

    # ---- who is who ------------------------------------------------------------------------
    def start_state(self) -> dict[str, Any] | None:
        """The state a new presenter takes over (the last one's), or None for a fresh start."""
        with self._lock:
            return self.last

    def present(self, client_id: int, session: Any, tab: Any, client: Any) -> None:
        """This tab is the presenter from now on; it shows the follow link and its QR code."""
        with self._lock:
            previous = self.presenter
            self.presenter = (client_id, session, tab)
            if previous is not None and previous[0] != client_id:  # taken over: the link leaves the old tab
                self.follow_html.pop(previous[0], None)
                old_panel = self.follow_panels.pop(previous[0], None)
                if old_panel is not None:
                    old_panel.remove()
                    previous[2].panel.show_status("another tab presents now")
            if client_id in self.follow_html:
                return  # already shows the link
        link = html.escape(self.follow_url)
        local = urlsplit(self.follow_url).hostname in ("127.0.0.1", "localhost", "::1")
        where = ("<div style='font-size:0.8em'>served to this machine only: start <code>dapf serve --host 0.0.0.0"
                 "</code> for the room's laptops</div>") if local else ""
        panel = client.gui.add_panel()
        with panel.add_tab("Follow"):
            self.follow_html[client_id] = client.gui.add_html(f"<div style='text-align:center'>{qr_svg(self.follow_url)}"
                                f"<div style='font-size:0.8em;word-break:break-all'>follow: <a href='{link}'>{link}</a>"
                                f"</div>{where}</div>")
        panel.float(x=12, y=-12, width=240)  # the canvas's bottom-left corner, clear of the overview
        with self._lock:
            self.follow_panels[client_id] = panel

    def follow(self, client_id: int, client: Any, make_tab: Callable[[Any], Any]) -> Follower:
        follower = Follower(client_id, client, make_tab, self.fork)
        with self._lock:
            self.followers[client_id] = follower
        return follower

    def left(self, client_id: int) -> None:
        with self._lock:
            self.followers.pop(client_id, None)
            self.follow_html.pop(client_id, None)
            self.follow_panels.pop(client_id, None)
            if self.presenter is not None and self.presenter[0] == client_id:
                self.presenter = None  # the followers keep the last state

    def fork(self, client_id: int) -> None:
        """*Make my own copy*: the follower's tab gets a private session of the state it shows."""
        with self._lock:
            follower = self.followers.pop(client_id, None)
            state = self.last
        if follower is None:
            return
        with follower.lock:
            follower.copy.remove()
            follower.note.remove()
            self.fork_session(client_id, follower, state)

    # ---- the mirror ------------------------------------------------------------------------
    def snapshot(self) -> dict[str, Any] | None:
        """The presenter's state to mirror, read from its session and views (public attributes)."""
        with self._lock:
            presenter = self.presenter
        if presenter is None:
            return self.last
        _, session, tab = presenter
        timeline = tab.timeline
        frame = tab.frame_shown
        state = {
            "generation": session.generation, "scenario": session.scenario, "shown": session.shown_scenario,
            "plans": session.last_plans, "values": dict(session.values), "pruning": session.pruning,
            "origin": session.origin, "original": session.original, "edited": session.edited,
            "origin_label": session.origin_label, "layers": sorted(tab.scene.layers),
            "preset": tab.scene.camera.preset, "presenting": tab.panel.scale > 1.0, "lesson": tab.lesson_shown,
            "timeline": timeline, "done": frame.done if frame is not None and timeline is not None else None,
        }
        with self._lock:
            self.last = state
        return state

    def _loop(self) -> None:
        while not self._stopped.wait(MIRROR_PERIOD):
            try:
                state = self.snapshot()
                if state is None:
                    continue
                with self._lock:
                    followers = list(self.followers.values())
                if followers:  # a different follower first each round: the wait for a round is shared out
                    self._rounds += 1
                    start = self._rounds % len(followers)
                    followers = followers[start:] + followers[:start]
                for follower in followers:
                    self._apply(follower, state)
            except Exception:  # a drawing problem in one follower must not stop the mirror
                log.exception("mirroring the presenter failed")

    def _apply(self, follower: Follower, state: dict[str, Any]) -> None:
        with follower.lock:
            if follower.events.target is not None:
                return  # forked meanwhile
            tab, done = follower.tab, follower.applied
            scenario: Scenario = state["shown"] or state["scenario"]
            changed = False
            if done.get("generation") != state["generation"]:
                tab.show_scenario(scenario, None, True)
                done.update(generation=state["generation"], obstacles=scenario.obstacles, plans=None, timeline=None)
                changed = True
            if done.get("origin") != state["origin_label"]:
                tab.show_origin(state["origin_label"])
                done["origin"] = state["origin_label"]
            if done.get("obstacles") != scenario.obstacles:
                tab.show_obstacles(scenario, None)
                done["obstacles"] = scenario.obstacles
                changed = True
            if done.get("endpoints") != (scenario.start, scenario.goal):
                for which in ("start", "goal"):
                    xy = getattr(scenario, which)
                    tab.show_endpoint(which, (float(xy[0]), float(xy[1])), True)
                done["endpoints"] = (scenario.start, scenario.goal)
            if done.get("settings") != (state["values"], state["pruning"]):
                tab.show_settings(state["values"], state["pruning"])
                done["settings"] = (state["values"], state["pruning"])
            if state["plans"] is not None and done.get("plans") is not state["plans"] and state["shown"] is not None:
                tab.show_plans(state["shown"], state["plans"], True)
                done["plans"] = state["plans"]
                changed = True
            if done.get("layers") != state["layers"]:
                tab.show_layers(state["layers"])
                done["layers"] = state["layers"]
            if done.get("presenting") != state["presenting"]:
                tab.present(state["presenting"])
                done["presenting"] = state["presenting"]
                done.pop("preset", None)
            if done.get("lesson") is not state["lesson"]:
                tab.show_lesson(*state["lesson"])  # the step's caption and number (its scene comes as any scene)
                done["lesson"] = state["lesson"]
            if done.get("preset") != state["preset"]:
                tab.frame(state["preset"])
                done["preset"] = state["preset"]
            self._apply_replay(tab, done, state)
            if changed:
                self.mirrored += 1

    def _apply_replay(self, tab: Any, done: dict[str, Any], state: dict[str, Any]) -> None:
        timeline = state["timeline"]
        if done.get("timeline") is not timeline:
            if timeline is None:
                tab.end_replay()
            else:
                tab.show_replay(state["shown"] or state["scenario"], timeline.plans, play=False)
            done["timeline"], done["done"] = timeline, None
        if timeline is not None and state["done"] is not None and done.get("done") != state["done"]:
            tab.replay_seek(state["done"])
            done["done"] = state["done"]
            self.mirrored += 1
