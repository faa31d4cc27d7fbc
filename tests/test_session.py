"""The session's decisions, with fake views and no browser: edits, refusals, latest-wins, selection."""

import threading

import numpy as np
import pytest

from dapf.session import Session
from dapf_core.run.plan import plan
from dapf_core.scenarios.scenario import load_scenario

from .conftest import STATIC, assert_path_valid


class FakeView:
    """Records what the session asks its views to show."""

    def __init__(self):
        self.calls = []
        self.error = None
        self.notice = None
        self.greyed = 0
        self.plans = []
        self.endpoints = {}
        self.settings = None
        self.robot = []

    def __getattr__(self, name):  # any other show_* call is just recorded
        if name.startswith("show_"):
            return lambda *args, **kw: self.calls.append((name, args))
        raise AttributeError(name)

    def show_endpoint(self, which, xy, move_handle):
        self.endpoints[which] = tuple(xy)

    def show_settings(self, values, pruning):
        self.settings = (dict(values), pruning)

    def show_plans(self, scenario, plans, current):
        self.plans.append((scenario, plans, current))

    def show_error(self, text):
        self.error = text

    def show_notice(self, text):
        self.notice = text

    def grey_paths(self):
        self.greyed += 1

    def path_points(self, key, path):
        return np.column_stack([path, np.zeros(len(path))])

    def show_robot(self, position):
        self.robot.append(position)

    def send_file(self, name, content):
        self.calls.append(("send_file", (name, content)))

    def end_replay(self):
        self.calls.append(("end_replay", ()))


@pytest.fixture
def session():
    s = Session(load_scenario(STATIC / "u_trap.json"))
    view = FakeView()
    s.attach(view)
    assert s.replanner.idle(60)
    yield s, view
    s.close()


def test_attach_draws_and_plans_the_scenario(session):
    s, view = session
    assert view.calls[0][0] == "show_scenario" and view.calls[0][1][2] is True  # framed
    assert len(view.plans) == 1 and view.plans[0][2]  # the current state, planned once
    scenario, plans, _ = view.plans[0]
    assert scenario is s.scenario and s.shown_serial == s.serial
    assert_path_valid(scenario, plans.tight.path)


def test_a_refused_typed_edit_puts_the_widget_back_and_greys_nothing(session):
    s, view = session
    before, serial = s.scenario, s.serial
    assert not s.move_endpoint("start", (415.0, 375.0))  # inside the U's right-hand bar
    assert s.scenario is before and s.serial == serial
    assert "inside obstacle" in view.notice and view.greyed == 0 and view.error is None
    assert view.endpoints["start"] == before.start  # the typed widget goes back to the valid place
    assert not s.move_obstacle(0, *(np.subtract(before.start, (260.0, 240.0))))
    assert "start" in view.notice and s.scenario is before


def test_a_drag_into_an_obstacle_greys_until_a_valid_or_unchanged_place(session):
    s, view = session
    before, serial = s.scenario, s.serial
    assert not s.drag_endpoint("start", (415.0, 375.0))
    assert "inside obstacle" in view.error and view.greyed == 1 and s.scenario is before and s.serial == serial
    assert "start" not in view.endpoints  # a drag's marker follows the plans shown, not each event
    # Dragged back onto the old place: nothing to plan, but the error goes (the stuck-error bug).
    assert s.drag_endpoint("start", before.start)
    assert view.error is None and s.error is None and s.serial == serial
    # Into it again, then to a new valid place: the error goes and the new state is planned.
    assert not s.drag_endpoint("goal", (415.0, 375.0)) and view.error is not None
    assert s.drag_endpoint("goal", (640.0, 380.0))
    assert view.error is None and s.replanner.idle(60)
    assert view.plans[-1][0].goal == (640.0, 380.0) and view.plans[-1][1].vg.path[-1].tolist() == [640.0, 380.0]
    # An obstacle dragged onto the start: the same.
    assert s.drag_obstacle(0, "start")
    assert not s.drag_obstacle(0, "update", *(np.subtract(before.start, (260.0, 240.0))))
    assert "start" in view.error


def test_a_burst_of_changes_is_planned_latest_wins():
    gate, entered = threading.Event(), threading.Event()
    planned = []

    def slow_plan(scenario, params, **kw):
        entered.set()
        gate.wait(30)
        planned.append(scenario.start)
        return plan(scenario, params, **kw)

    s = Session(load_scenario(STATIC / "empty.json"), planner=slow_plan)
    view = FakeView()
    s.attach(view)
    assert entered.wait(30)  # the first plan has started and waits at the gate
    targets = [(100.0 + k, 200.0) for k in range(50)]
    for xy in targets:
        assert s.drag_endpoint("start", xy)
    gate.set()
    assert s.replanner.idle(60)
    # The first state, then only the newest: never the 48 in between.
    assert planned == [load_scenario(STATIC / "empty.json").start, targets[-1]]
    assert s.shown_scenario == s.scenario and view.plans[-1][2]
    assert s.drag_events == 50
    s.close()


def test_selection_delete_add_and_clear(session):
    s, view = session
    n = len(s.scenario.obstacles)
    assert not s.delete_selected() and "select an obstacle" in view.notice
    s.select(0)
    assert s.selected == 0 and ("show_selection", (s.scenario, None, 0)) in view.calls
    s.select(99)  # out of range selects nothing
    assert s.selected is None
    assert s.add_obstacle((600.0, 600.0)) and s.selected == n and len(s.scenario.obstacles) == n + 1
    assert view.error is None
    assert s.delete_selected() and s.selected is None and len(s.scenario.obstacles) == n
    assert s.clear_obstacles() and s.scenario.obstacles == ()
    assert s.replanner.idle(60)
    assert view.plans[-1][1].vg.length == pytest.approx(np.hypot(*np.subtract(s.scenario.goal, s.scenario.start)))


def test_an_obstacle_drag_moves_from_where_it_began(session):
    s, view = session
    ring = np.array(s.scenario.obstacles[0])
    assert s.drag_obstacle(0, "start") and s.selected == 0
    for step in range(1, 6):
        assert s.drag_obstacle(0, "update", 0.0, 2.0 * step)
    assert s.drag_obstacle(0, "end", 0.0, 10.0)
    assert np.allclose(np.array(s.scenario.obstacles[0]) - ring, [0.0, 10.0])  # not 2+4+...+10
    assert not s.drag_obstacle(0, "update", 0.0, 50.0)  # the drag has ended


def test_settings_are_validated_in_one_place_and_a_refusal_keeps_the_old(session):
    s, view = session
    serial = s.serial
    assert not s.change_settings({"field": "short", "dh": -5.0}, "tight")
    assert "dh" in view.notice and s.serial == serial and s.params.dh is None
    assert view.settings[0].get("dh") is None  # the panel is put back to the accepted values
    assert not s.change_settings({"field": "short"}, "sideways")
    assert "pruning" in view.notice
    assert s.change_settings({"field": "paper", "dh": 5.0}, "pruned")
    assert s.replanner.idle(60)
    plans = view.plans[-1][1]
    assert plans.dapf.stats["params"]["dh"] == pytest.approx(5.0) and plans.pruned.found and not plans.tight.found


def test_loading_keeps_the_users_preset_unless_the_file_names_one(session):
    s, view = session
    assert s.change_settings({"field": "paper"}, "tight")
    assert s.choose_scenario("maze") and s.scenario.name == "maze"
    assert s.params.field == "paper" and view.settings[0]["field"] == "paper"
    assert not s.choose_scenario("no_such_scene") and "no_such_scene" in view.notice and s.scenario.name == "maze"
    assert not s.upload("bad.json", b"{") and "bad.json: file: not valid JSON" in view.notice
    assert s.generate(5, 3) and len(s.scenario.obstacles) == 5 and view.error is None


def test_a_planner_failure_is_logged_shown_and_recovered_from(caplog):
    calls = []

    def flaky(scenario, params, **kw):
        calls.append(scenario)
        if len(calls) == 2:
            raise RuntimeError("boom")
        return plan(scenario, params, **kw)

    s = Session(load_scenario(STATIC / "u_trap.json"), planner=flaky)
    view = FakeView()
    s.attach(view)
    assert s.replanner.idle(60)
    kept = s.last_plans
    assert s.move_endpoint("start", (110.0, 310.0)) and s.replanner.idle(60)
    assert "planning failed (RuntimeError: boom)" in view.error and s.last_plans is kept
    assert s.errors == ["RuntimeError: boom"] and any("boom" in r.getMessage() for r in caplog.records)
    assert s.move_endpoint("start", (115.0, 315.0)) and s.replanner.idle(60)
    assert view.error is None and s.last_plans.vg.path[0].tolist() == [115.0, 315.0]
    s.close()


def test_play_runs_one_robot_at_a_time_and_a_new_scene_stops_it(session):
    s, view = session
    s.playback.seconds = 0.5
    assert s.play("tight")
    assert s.play("vg")  # replaces the first one: its robot is removed before the new one shows
    assert s.playback.wait(10)
    assert view.robot[-1] is None
    nones = [k for k, p in enumerate(view.robot) if p is None]
    assert len(nones) == 2  # two animations, each removed its robot once
    first_vg = view.robot[nones[0] + 1]
    assert np.allclose(first_vg[:2], s.last_plans.vg.path[0])
    assert not s.play("nonsense") and "nonsense" in view.notice


def test_the_scenario_choice_names_where_the_scene_came_from_and_reload_restores_it(session):
    s, view = session

    def origin():
        return [args[0] for name, args in view.calls if name == "show_origin"][-1]

    assert origin() == "u_trap"
    assert s.move_endpoint("start", (110.0, 300.0)) and origin() == "u_trap (edited)"
    assert s.add_obstacle((600.0, 600.0)) and origin() == "u_trap (edited)"
    s.reload()
    assert s.scenario == load_scenario(STATIC / "u_trap.json") and origin() == "u_trap"
    assert s.generate(7, 4) and origin() == "random: 7 obstacles, seed 4"
    generated = s.scenario
    assert s.clear_obstacles() and origin() == "random: 7 obstacles, seed 4 (edited)"
    s.reload()
    assert s.scenario == generated
    assert s.upload("../x/mine.json", (STATIC / "maze.json").read_bytes()) and origin() == "mine.json (uploaded)"
    assert s.choose_scenario("u_trap") and origin() == "u_trap"  # the same name again loads it again


def test_the_robot_walks_a_stuck_classic_field_to_where_it_stopped():
    s = Session(load_scenario(STATIC / "u_trap.json"))
    view = FakeView()
    s.attach(view)
    try:
        assert s.replanner.idle(60)
        walk = np.asarray(s.last_plans.classic.stats["walk"])
        assert not s.last_plans.classic.found and s.play("classic")
        assert s.playback.wait(60)
        points = [p for p in view.robot if p is not None]
        assert len(points) >= 2
        assert np.allclose(points[-1][:2], view.path_points("classic", walk)[-1][:2])  # it stops where the walk did
    finally:
        s.close()


def test_an_edited_scene_says_so_in_its_name_and_downloaded_file():
    import json

    s = Session(load_scenario(STATIC / "u_trap.json"))
    view = FakeView()
    s.attach(view)
    try:
        s.download()
        name, content = view.calls[-1][1]
        assert name == "u_trap.json" and json.loads(content)["name"] == "u_trap"
        assert s.clear_obstacles()
        assert ("show_origin", ("u_trap (edited)",)) in view.calls  # the choice and the overview
        s.download()
        name, content = view.calls[-1][1]
        doc = json.loads(content)
        assert name == "u_trap-edited.json" and doc["name"] == "u_trap-edited" and doc["obstacles"] == []
        assert doc["description"] == "edited in the app from u_trap"
        s.reload()
        s.download()
        assert view.calls[-1][1][0] == "u_trap.json"
    finally:
        s.close()
