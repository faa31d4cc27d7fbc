"""Presenter and followers against the real server (127.0.0.1, websocket clients speaking viser's protocol)."""

from __future__ import annotations

import time

import msgspec
import pytest
import viser
from websockets.sync.client import connect

from dapf.access import Access
from dapf.browser import free_port
from dapf.server import App
from dapf.style import SURFACE_HEIGHT
from dapf.world import world_scale
from dapf_core.scenarios.bundled import bundled_scenario

from .loadtest import _camera_message

TOKEN, FOLLOW = "lecturer-key", "student-key"
PROTOCOL = [f"viser-v{viser.__version__}"]


def _wait(condition, seconds: float = 60.0) -> bool:
    deadline = time.time() + seconds
    while time.time() < deadline:
        if condition():
            return True
        time.sleep(0.02)
    return condition()


class Tab:
    """A websocket client that keeps reading (as a browser would) on the main thread's demand."""

    def __init__(self, port: int, query: str):
        self.ws = connect(f"ws://127.0.0.1:{port}/?{query}", subprotocols=PROTOCOL, max_size=None)
        self.ws.send(_camera_message())
        import threading

        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self):
        try:
            for _ in self.ws:
                pass
        except Exception:
            pass

    def close(self):
        self.ws.close()


@pytest.fixture
def room():
    app = App(bundled_scenario("u_trap"), port=free_port(), access=Access(token=TOKEN, follow_key=FOLLOW))
    tabs: list[Tab] = []

    def open_tab(query: str) -> int:
        known = set(app.sessions) | set(app.classroom.followers)
        tabs.append(Tab(app.server.get_port(), query))
        assert _wait(lambda: set(app.sessions) | set(app.classroom.followers) != known)
        return next(iter((set(app.sessions) | set(app.classroom.followers)) - known))

    yield app, open_tab, tabs
    for t in tabs:
        t.close()
    app.stop()


def test_a_follower_mirrors_the_presenter_and_cannot_edit(room):
    app, open_tab, tabs = room
    presenter_id = open_tab(f"token={TOKEN}")
    presenter = app.sessions[presenter_id]
    assert _wait(lambda: presenter.last_plans is not None)
    follower_id = open_tab(f"follow={FOLLOW}")
    assert follower_id not in app.sessions  # a follower plans nothing of its own
    follower = app.classroom.followers[follower_id]
    assert _wait(lambda: follower.tab.plans is presenter.last_plans)
    assert follower.tab.scenario == presenter.shown_scenario

    # The presenter moves the start: the follower shows the same new plans.
    before = presenter.scenario.start
    target = (before[0] + 3.0, before[1])
    assert presenter.move_endpoint("start", target)
    assert _wait(lambda: presenter.shown_serial == presenter.serial and presenter.last_plans is not None
                 and tuple(presenter.shown_scenario.start) == target)
    assert _wait(lambda: follower.tab.plans is presenter.last_plans)
    assert follower.tab.scene.endpoints["start"] == target

    # Layers, camera preset: mirrored.
    presenter_tab = app.tabs[presenter_id]
    presenter_tab.show_layers(["surface", "dapf"])
    presenter_tab.frame("plan")
    assert _wait(lambda: follower.tab.scene.layers == {"surface", "dapf"} and follower.tab.scene.camera.preset == "plan")

    # The follower's key used to edit: its drag of the start marker is refused, the presenter's scene is untouched.
    scale = world_scale(presenter.scenario.bounds)
    owner = follower.tab.client.scene._owner_id
    tabs[1].ws.send(msgspec.msgpack.encode({"type": "TransformControlsUpdateMessage", "name": "/start",
                                            "wxyz": [1.0, 0.0, 0.0, 0.0], "owner": owner,
                                            "position": [(target[0] + 20) * scale, target[1] * scale, SURFACE_HEIGHT + 0.3]}))
    assert _wait(lambda: follower.events._noticed > 0)
    assert tuple(presenter.scenario.start) == target and presenter.replanner.idle(30)
    assert tuple(presenter.scenario.start) == target
    assert follower.events.target is None and follower_id not in app.sessions


def test_the_follower_mirrors_the_replay_position(room):
    app, open_tab, _ = room
    presenter_id = open_tab(f"token={TOKEN}")
    presenter, presenter_tab = app.sessions[presenter_id], app.tabs[presenter_id]
    assert _wait(lambda: presenter.last_plans is not None and presenter.shown_serial == presenter.serial)
    follower = app.classroom.followers[open_tab(f"follow={FOLLOW}")]
    assert presenter.replay()
    presenter_tab.replay_seek(7)
    assert _wait(lambda: follower.tab.timeline is not None and follower.tab.frame_shown is not None
                 and follower.tab.frame_shown.done == 7)
    assert follower.tab.timeline.plans is presenter_tab.timeline.plans
    presenter_tab.replay_seek(3)
    assert _wait(lambda: follower.tab.frame_shown is not None and follower.tab.frame_shown.done == 3)


def test_presenter_leaving_keeps_the_followers_state_and_a_new_one_takes_over(room):
    app, open_tab, tabs = room
    first = open_tab(f"token={TOKEN}")
    presenter = app.sessions[first]
    assert _wait(lambda: presenter.last_plans is not None)
    assert presenter.add_obstacle((10.0, 80.0))
    assert _wait(lambda: presenter.shown_serial == presenter.serial and presenter.shown_scenario == presenter.scenario)
    edited = presenter.scenario
    follower = app.classroom.followers[open_tab(f"follow={FOLLOW}")]
    assert _wait(lambda: follower.tab.scenario == edited and follower.tab.plans is presenter.last_plans)
    shown = follower.tab.plans
    tabs[0].close()
    assert _wait(lambda: first not in app.sessions and app.classroom.presenter is None)
    time.sleep(0.3)  # a few mirror rounds with nobody presenting: nothing changes
    assert follower.tab.plans is shown and follower.tab.scenario == edited
    second = open_tab(f"token={TOKEN}")  # takes over from the last state
    successor = app.sessions[second]
    assert successor.scenario.obstacles == edited.obstacles and successor.edited
    assert _wait(lambda: successor.last_plans is not None and follower.tab.plans is successor.last_plans)


def test_make_my_own_copy_forks_a_private_session(room):
    app, open_tab, _ = room
    presenter = app.sessions[open_tab(f"token={TOKEN}")]
    assert _wait(lambda: presenter.last_plans is not None)
    follower_id = open_tab(f"follow={FOLLOW}")
    follower = app.classroom.followers[follower_id]
    assert _wait(lambda: follower.tab.plans is presenter.last_plans)
    app.classroom.fork(follower_id)
    own = app.sessions[follower_id]
    assert follower_id not in app.classroom.followers and own is not presenter
    assert own.scenario == presenter.scenario and own.values == presenter.values
    assert _wait(lambda: own.last_plans is not None)
    # Its edits now change its own scene only.
    assert follower.events.add_obstacle((10.0, 80.0))
    assert len(own.scenario.obstacles) == len(presenter.scenario.obstacles) + 1


def test_a_follow_key_never_gets_full_use(room):
    app, open_tab, _ = room
    fid = open_tab(f"token={FOLLOW}")  # the follow key offered as the token is still a follower
    assert fid in app.classroom.followers and fid not in app.sessions


def test_cli_present_prints_the_follow_link_and_it_admits_a_follower():
    import subprocess
    import sys
    import urllib.request

    port = free_port()
    proc = subprocess.Popen([sys.executable, "-m", "dapf", "serve", "--port", str(port), "--present", "--token", TOKEN],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        lines: list[str] = []
        deadline = time.time() + 120
        while time.time() < deadline and not any("followers open" in line for line in lines):
            lines.append(proc.stdout.readline())
        follow = next(line for line in lines if "followers open" in line).split()[3]
        assert follow.startswith(f"http://127.0.0.1:{port}/?follow=") and TOKEN not in follow
        with urllib.request.urlopen(follow, timeout=30) as response:
            assert response.status == 200 and "dapf_" in response.headers["Set-Cookie"]
    finally:
        proc.terminate()
        proc.communicate(timeout=30)


def test_the_presenter_tab_shows_the_follow_link_as_a_qr_code(room):
    from dapf.classroom import qr_svg

    app, open_tab, _ = room
    presenter_id = open_tab(f"token={TOKEN}")
    url = app.classroom.follow_url
    assert f"follow={FOLLOW}" in url and TOKEN not in url
    assert _wait(lambda: presenter_id in app.classroom.follow_html)
    shown = app.classroom.follow_html[presenter_id].content
    assert qr_svg(url) in shown and url in shown and TOKEN not in shown
    assert qr_svg(url) != qr_svg(url.replace(FOLLOW, "other-key"))  # the code depends on the link


def test_the_follower_mirrors_the_lesson_step(room):
    app, open_tab, _ = room
    presenter_id = open_tab(f"token={TOKEN}")
    presenter = app.sessions[presenter_id]
    assert _wait(lambda: presenter.last_plans is not None)
    follower = app.classroom.followers[open_tab(f"follow={FOLLOW}")]
    guide = app.guide_of(presenter)
    assert guide.choose("potential-fields")
    guide.step(+1)
    step = guide.lesson.steps[1]
    assert _wait(lambda: follower.tab.lesson_shown[1] == 1)
    assert follower.tab.lesson_shown[0] is guide.lesson
    assert follower.tab.caption.shown == step.caption
    assert f"step 2 of {len(guide.lesson.steps)}" in follower.tab.panel.lesson_step.content
    assert guide.wait(120) and _wait(lambda: follower.tab.scenario.obstacles == step.scenario.obstacles)
    guide.leave()  # out of the lesson: the follower's caption goes too
    assert _wait(lambda: follower.tab.lesson_shown == (None, -1) and follower.tab.caption.shown is None)


@pytest.mark.parametrize("token", [TOKEN, None])
def test_the_panel_button_makes_a_plain_server_a_classroom(token):
    app = App(bundled_scenario("u_trap"), port=free_port(), access=Access(token=token))
    tabs: list[Tab] = []
    try:
        assert app.classroom is None
        tabs.append(Tab(app.server.get_port(), f"token={token}" if token else ""))
        assert _wait(lambda: len(app.sessions) == 1)
        presenter_id = next(iter(app.sessions))
        presenter, tab = app.sessions[presenter_id], app.tabs[presenter_id]
        assert tab.panel.present_class is not None  # the button is offered to a full tab
        app.present_class(presenter_id)
        url = app.classroom.follow_url
        follow_key = url.split("follow=")[1]
        assert url.startswith(f"http://127.0.0.1:{app.server.get_port()}/?follow=") and follow_key != token
        assert presenter_id in app.classroom.follow_html and "this machine only" in app.classroom.follow_html[presenter_id].content
        app.present_class(presenter_id)  # pressed again: still one link panel, the same key
        assert app.classroom.follow_url == url
        assert _wait(lambda: presenter.last_plans is not None)
        tabs.append(Tab(app.server.get_port(), f"follow={follow_key}"))
        assert _wait(lambda: len(app.classroom.followers) == 1)
        follower = next(iter(app.classroom.followers.values()))
        assert follower.tab.panel.present_class is None  # a follower cannot take the room over
        assert _wait(lambda: follower.tab.plans is presenter.last_plans)
        assert not follower.events.add_obstacle((10.0, 80.0))  # read-only
        assert len(presenter.scenario.obstacles) == len(bundled_scenario("u_trap").obstacles)
    finally:
        for t in tabs:
            t.close()
        app.stop()


def test_after_the_button_only_a_tab_that_presses_it_presents(monkeypatch):
    app = App(bundled_scenario("u_trap"), port=free_port(), access=Access(token=None))
    tabs: list[Tab] = []
    try:
        def open_full() -> int:
            known = set(app.sessions)
            tabs.append(Tab(app.server.get_port(), ""))
            assert _wait(lambda: set(app.sessions) != known)
            return next(iter(set(app.sessions) - known))

        first = open_full()
        # Without the classroom extra (the QR code) the press changes nothing and says why.
        monkeypatch.setattr("dapf.server.missing_extra", lambda extra: f"this needs the {extra} extra")
        app.present_class(first)
        assert app.classroom is None and app.guard.access.follow_key is None
        monkeypatch.undo()
        app.present_class(first)
        assert app.classroom.presenter[0] == first
        second = open_full()  # a student opening the plain address does not take the room over
        assert app.classroom.presenter[0] == first and second not in app.classroom.follow_html
        app.tabs[second].present(True)  # ... nor does anything its own tab does reach the followers
        app.present_class(second)  # pressing it does: the link moves to that tab
        assert app.classroom.presenter[0] == second
        assert set(app.classroom.follow_html) == {second} and set(app.classroom.follow_panels) == {second}
        follow_key = app.classroom.follow_url.split("follow=")[1]
        tabs.append(Tab(app.server.get_port(), f"follow={follow_key}"))
        assert _wait(lambda: len(app.classroom.followers) == 1)
        follower = next(iter(app.classroom.followers.values()))
        # The presenter's presentation mode reaches the follower, its box ticked to match.
        assert _wait(lambda: follower.tab.panel.scale > 1.0 and follower.tab.panel.presentation.value is True)
    finally:
        for t in tabs:
            t.close()
        app.stop()
