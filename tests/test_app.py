"""The visualiser through a real headless browser: sessions plan, moves re-plan, bad moves keep state."""

import time

import numpy as np
import pytest
from shapely.geometry import Polygon

from .conftest import STATIC, assert_path_valid, served_in_browser, surface_shown

pytestmark = pytest.mark.browser


@pytest.fixture
def served():
    with served_in_browser("u_trap") as (app, page, session):
        yield app, session, page


def status(app, session) -> str:
    return app.tab_of(session).panel.status.content


def second_tab(app, page, session):
    """Open another tab on the same server; its session once it has planned."""
    other = page.context.new_page()
    other.goto(page.url)
    deadline = time.time() + 60
    while len(app.sessions) < 2 and time.time() < deadline:
        time.sleep(0.1)
    assert len(app.sessions) == 2
    second = [s for s in app.sessions.values() if s is not session][0]
    assert second.replanner.idle(60)
    return second


def test_page_connects_plans_and_replans_on_moves(served):
    app, session, page = served
    plans = session.last_plans
    assert plans is not None and plans.vg.found and plans.dapf.found
    stats = app.tab_of(session).panel.stats.content
    assert "visibility graph (optimal)</td><td style='padding:1px 3px;text-align:right;white-space:nowrap'>yes" in stats
    first = plans.vg.length

    assert session.move_endpoint("start", (120.0, 300.0))
    assert session.replanner.idle(60)
    moved = session.last_plans
    assert moved.vg.path[0].tolist() == [120.0, 300.0]
    assert_path_valid(session.scenario, moved.vg.path)
    assert moved.vg.length != pytest.approx(first)

    # Into the obstacle: refused with a message, the last valid scenario and paths are kept.
    serial = session.shown_serial
    assert not session.move_endpoint("start", (300.0, 240.0))
    assert "inside obstacle" in status(app, session)
    assert session.scenario.start == (120.0, 300.0)
    assert session.shown_serial == serial
    assert app.tab_of(session).panel.endpoints["start"].value == (120.0, 300.0)  # the widget went back


def test_a_burst_of_moves_is_latest_wins(served):
    app, session, page = served
    before = session.replanner.runs
    targets = [(100.0 + k, 300.0 + (k % 7)) for k in range(60)]
    for xy in targets:
        session.move_endpoint("start", xy)
    assert session.replanner.idle(60)
    runs = session.replanner.runs - before
    assert 1 <= runs < len(targets)
    assert session.last_plans.vg.path[0].tolist() == list(targets[-1])


def test_each_tab_is_its_own_session(served):
    app, session, page = served
    second = second_tab(app, page, session)
    session.move_endpoint("goal", (640.0, 380.0))
    assert session.replanner.idle(60)
    assert second.scenario.goal == (650.0, 375.0)
    assert session.scenario.goal == (640.0, 380.0)


def test_surface_colours_reach_the_screen(served):
    app, session, page = served
    # Some of the colour ramp (viridis-like: green-teal, purple) is drawn somewhere in the canvas,
    # once the frame shows the planned state (a loaded machine takes longer to draw it).
    assert surface_shown(session, page) > 0.01


def test_obstacles_move_add_delete_and_clear(served):
    app, session, page = served
    s0 = session.scenario
    n = len(s0.obstacles)
    # Move the U's bottom bar down by 40: the plan follows the new obstacles.
    assert session.move_obstacle(0, 0.0, -40.0)
    assert session.replanner.idle(60)
    moved = session.scenario.obstacles[0]
    assert np.allclose(np.array(moved) - np.array(s0.obstacles[0]), [0.0, -40.0])
    assert session.shown_scenario.obstacles == session.scenario.obstacles
    assert_path_valid(session.scenario, session.last_plans.vg.path)
    assert_path_valid(session.scenario, session.last_plans.tight.path)
    # Onto the start: refused, nothing changes.
    before = session.scenario
    sx, sy = before.start
    inner = Polygon(before.obstacles[0]).representative_point()
    cx, cy = inner.x, inner.y
    assert not session.move_obstacle(0, sx - cx, sy - cy)
    assert "start" in status(app, session) and session.scenario is before
    # Add (free spot and a given point), select, delete, clear.
    assert session.add_obstacle(None)
    assert len(session.scenario.obstacles) == n + 1 and session.selected == n
    assert session.add_obstacle((600.0, 600.0))
    assert len(session.scenario.obstacles) == n + 2
    session.select(0)
    assert session.delete_selected()
    assert len(session.scenario.obstacles) == n + 1 and session.selected is None
    assert not session.delete_selected()
    assert session.clear_obstacles()
    assert session.replanner.idle(60)
    plans = session.last_plans
    assert session.scenario.obstacles == () and len(plans.vg.path) == 2
    assert plans.vg.length == pytest.approx(np.hypot(*np.subtract(session.scenario.goal, session.scenario.start)))


def test_parameter_widgets_reach_the_planner(served):
    app, session, page = served
    panel = app.tab_of(session).panel
    panel.numbers["dh"].value = 5.0
    panel.field_choice.value = "paper"
    panel.pruning.value = "prune (paper, Fig. 4)"
    assert panel.submit_settings()  # what a user's change of any of them does
    assert session.replanner.idle(60)
    plans = session.last_plans
    used = plans.dapf.stats["params"]
    assert used["dh"] == pytest.approx(5.0) and used["field"] == "paper"
    assert plans.pruned.found and not plans.tight.found
    assert "dh 5" in panel.stats.content
    panel.pruning.value = "none (raw only)"
    assert panel.submit_settings()
    assert session.replanner.idle(60)
    assert session.last_plans.dapf.found and not session.last_plans.pruned.found
    # A value the planner refuses: one line naming it, the widget back to the last accepted value.
    panel.numbers["cutoff_cells"].value = 0.1
    assert not panel.submit_settings()
    assert "cutoff_cells" in status(app, session) and panel.numbers["cutoff_cells"].value == 3.0


def test_play_animates_a_robot_along_the_path(served):
    app, session, page = served
    tab = app.tab_of(session)
    seen = []
    real = tab.show_robot

    def spy(position):
        seen.append(position)
        real(position)

    tab.show_robot = spy  # the session calls its view's method
    assert session.play("tight")
    deadline = time.time() + 20
    while len(seen) < 10 and time.time() < deadline:
        time.sleep(0.05)
    path = tab.path_points("tight", session.last_plans.tight.path)
    assert len(seen) >= 10 and np.allclose(seen[0][:2], path[0, :2])
    assert tab.scene.robot.handle is not None
    # The robot moves forward along the path: its distance from the start only grows.
    along = [np.hypot(*(np.array(p[:2]) - path[0, :2])) for p in seen[:10]]
    assert along == sorted(along) and along[-1] > along[0]
    session.set_scenario(session.scenario)  # a new scene stops the animation and removes the robot
    assert session.playback.wait(5) and seen[-1] is None and tab.scene.robot.handle is None


def test_a_planner_that_raises_shows_in_its_own_tab_and_the_others_carry_on(served, caplog):
    app, session, page = served
    second = second_tab(app, page, session)
    real = session.replanner._work

    def boom(request):
        raise RuntimeError("boom")

    session.replanner._work = boom
    kept = session.last_plans
    assert session.move_endpoint("start", (110.0, 310.0))
    assert session.replanner.idle(60)
    assert "planning failed (RuntimeError: boom)" in status(app, session)
    assert session.last_plans is kept and session.errors == ["RuntimeError: boom"]
    assert any("u_trap" in r.getMessage() and "boom" in r.getMessage() for r in caplog.records)  # logged with its scenario
    assert second.move_endpoint("goal", (640.0, 360.0))
    assert second.replanner.idle(60)
    assert second.last_plans.vg.path[-1].tolist() == [640.0, 360.0] and "planned" in status(app, second)
    session.replanner._work = real  # the tab recovers on its next change
    assert session.move_endpoint("start", (115.0, 315.0))
    assert session.replanner.idle(60)
    assert session.last_plans.vg.path[0].tolist() == [115.0, 315.0]


def test_dragging_the_gizmo_is_deferred_to_the_worker_and_latest_wins(served):
    app, session, page = served
    scale = 10.0 / 750.0
    scene = app.tab_of(session).scene
    for k in range(40):  # what viser calls for each TransformControlsUpdate message
        scene._handle_moved("start", (100.0 * scale + k * 0.01, 300.0 * scale, 2.3))
    assert session.replanner.idle(60)
    x = (100.0 * scale + 39 * 0.01) / scale
    assert session.scenario.start[0] == pytest.approx(x) and session.shown_scenario == session.scenario
    assert session.last_plans.vg.path[0][0] == pytest.approx(x)
    scene._handle_moved("start", (300.0 * scale, 240.0 * scale, 2.3))  # into the obstacle
    assert session.replanner.idle(60)
    assert "inside obstacle" in status(app, session) and session.scenario.start[0] == pytest.approx(x)


def test_uploads_are_validated_and_a_bad_one_keeps_the_scenario(served, tmp_path):
    from types import SimpleNamespace

    from viser._gui_handles import UploadedFile

    app, session, page = served
    panel = app.tab_of(session).panel
    before = session.scenario
    real = panel.upload
    for name, content, fragment in (
        ("../../etc/evil.json", b'{"bounds": [0, 0, 1, 1], "start": [0, 0], "goal": [1, 1], "obstacles": [], "x": 1}', "unknown"),
        ("huge.json", b" " * (3 * 1024 * 1024), "exceed the limit"),
        ("nan.json", b'{"bounds": [0, 0, NaN, 1]}', "NaN"),
    ):
        panel.upload = SimpleNamespace(value=UploadedFile(name, content))
        panel._uploaded()
        assert fragment in status(app, session) and session.scenario is before
        assert "/" not in status(app, session).split(":")[1]  # the user's path is not echoed back as a path
    maze = (STATIC / "maze.json").read_bytes()
    panel.upload = SimpleNamespace(value=UploadedFile("mine.json", maze))
    panel._uploaded()
    assert session.replanner.idle(60)
    assert session.scenario.name == "maze" and session.last_plans.vg.found
    panel.upload = real
