"""The drawing tools, reshaping and undo/redo of a session, with fake views and no browser."""

import pytest
from shapely.geometry import LineString, Polygon

from dapf.history import History
from dapf.session import Session
from dapf_core import Scenario, wall_ring

from .conftest import assert_path_valid
from .test_session import FakeView

U = [(30.0, 70.0), (30.0, 30.0), (70.0, 30.0), (70.0, 70.0)]


def empty():
    return Scenario("empty", (0.0, 0.0, 100.0, 100.0), (50.0, 50.0), (50.0, 5.0))


@pytest.fixture
def session():
    s = Session(empty())
    view = FakeView()
    s.attach(view)
    assert s.replanner.idle(60)
    yield s, view
    s.close()


def planned(s):
    assert s.replanner.idle(60)
    return s.last_plans


def test_a_u_wall_is_four_clicks_and_finish(session):
    s, view = session
    assert s.set_tool("wall")
    assert ("show_tool", ("wall", "Click the wall's corners (a U: 4 clicks); Finish ends it.")) in view.calls
    for p in U:
        assert s.ground_click(p)
    assert s.points == U and not s.scenario.obstacles  # drawn as it goes, added at Finish
    drawing = [c for c in view.calls if c[0] == "show_drawing"][-1]
    assert drawing[1][:2] == ("wall", tuple(U))
    assert s.finish()
    assert len(s.scenario.obstacles) == 1 and s.points == [] and s.selected == 0
    wall = Polygon(s.scenario.obstacles[0])
    assert wall.area == pytest.approx(s.thickness * LineString(U).length)
    assert s.thickness == pytest.approx(2.0)  # 2% of the scene's side
    plans = planned(s)
    assert_path_valid(s.scenario, plans.tight.path)
    assert not plans.classic.found  # the start sits inside the U: the classic field is stuck in it


def test_bad_drawing_input_is_refused_and_keeps_what_was_drawn(session):
    s, view = session
    s.set_tool("wall")
    s.ground_click((10.0, 10.0))
    assert not s.finish()
    assert view.notice == "wall: needs at least 2 distinct corners, got 1" and s.points == [(10.0, 10.0)]
    assert not s.ground_click(None)  # a click above the horizon
    assert "missed the ground" in view.notice and s.points == [(10.0, 10.0)]
    assert not s.ground_click((150.0, 10.0))
    assert "outside the bounds" in view.notice and s.points == [(10.0, 10.0)]
    s.set_tool("polygon")
    s.ground_click((10.0, 10.0))
    s.ground_click((30.0, 10.0))
    assert not s.ground_click((10.0, 10.5))  # on the first vertex after two: closing is refused
    assert view.notice == "polygon: needs at least 3 distinct vertices, got 2"
    assert s.points == [(10.0, 10.0), (30.0, 10.0)] and not s.scenario.obstacles
    s.ground_click((30.0, 30.0))
    s.ground_click((10.0, 30.0))
    s.ground_click((20.0, 5.0))  # crossing the first edge back: a bow tie
    assert not s.finish() and "its edges cross" in view.notice and len(s.points) == 5
    assert s.undo()  # while drawing, undo takes the last point back
    assert len(s.points) == 4
    assert s.ground_click((10.2, 10.0))  # on the first vertex: closed
    assert s.scenario.obstacles == (((10.0, 10.0), (30.0, 10.0), (30.0, 30.0), (10.0, 30.0)),)


def test_rectangle_by_two_clicks_or_a_box_and_square_and_snapping(session):
    s, view = session
    s.set_tool("rectangle")
    s.ground_click((20.0, 80.0))
    assert s.ground_click((10.0, 70.0))
    assert s.scenario.obstacles[-1] == ((10.0, 70.0), (20.0, 70.0), (20.0, 80.0), (10.0, 80.0))
    assert s.rectangle((60.0, 10.0), (80.0, 20.0))
    assert s.scenario.obstacles[-1] == ((60.0, 10.0), (80.0, 10.0), (80.0, 20.0), (60.0, 20.0))
    assert not s.rectangle((40.0, 40.0), (60.0, 60.0))  # covers the start
    assert view.notice.startswith("start:") and len(s.scenario.obstacles) == 2
    s.set_tool("square")
    assert s.ground_click((85.0, 50.0))
    assert len(s.scenario.obstacles) == 3
    s.set_drawing(snap=5.0)
    s.set_tool("polygon")
    for p in ((11.0, 41.0), (24.0, 39.0), (21.0, 52.0)):
        s.ground_click(p)
    s.finish()
    assert s.scenario.obstacles[-1] == ((10.0, 40.0), (25.0, 40.0), (20.0, 50.0))
    assert not s.set_drawing(thickness=-1.0) and "wall thickness" in view.notice


def test_reshaping_the_selected_obstacle(session):
    s, view = session
    s.set_tool("rectangle")
    s.rectangle((10.0, 10.0), (20.0, 20.0))
    assert s.selected == 0
    assert s.transform_selected(90.0, 1.0) and s.transform_selected(90.0, 2.0)  # both from the shape as selected
    assert Polygon(s.scenario.obstacles[0]).area == pytest.approx(400.0)
    assert s.transform == (90.0, 2.0)
    assert not s.transform_selected(0.0, 9.0)  # would cover the start
    assert view.notice.startswith("start:") and Polygon(s.scenario.obstacles[0]).area == pytest.approx(400.0)
    assert s.duplicate_selected() and s.selected == 1 and len(s.scenario.obstacles) == 2
    assert s.drag_vertex(1, 0, "start")
    ring = s.scenario.obstacles[1]
    assert s.drag_vertex(1, 0, "update", (ring[0][0] - 3, ring[0][1] - 3))
    assert not s.drag_vertex(1, 0, "update", (ring[2][0] + 5, ring[2][1] + 5))  # a bow tie: greyed, kept
    assert view.error and view.greyed
    assert s.drag_vertex(1, 0, "end", (ring[2][0] + 5, ring[2][1] + 5)) is False
    assert s.error is None and s.scenario.obstacles[1][0] == (ring[0][0] - 3, ring[0][1] - 3)
    assert s.insert_vertex_at(1, 0) and len(s.scenario.obstacles[1]) == 5
    s.choose_vertex(1, 1)
    assert s.delete_vertex() and len(s.scenario.obstacles[1]) == 4
    s.choose_vertex(1, 0)
    s.delete_vertex()
    s.choose_vertex(1, 0)
    assert not s.delete_vertex() and "at least 3 vertices" in view.notice
    plans = planned(s)
    assert_path_valid(s.scenario, plans.tight.path)


def test_undo_restores_the_exact_previous_state_after_every_kind_of_edit(session):
    s, view = session
    steps = []

    def step(edit):
        before = (s.scenario, dict(s.values), s.pruning)
        assert edit() is not False
        after = (s.scenario, dict(s.values), s.pruning)
        assert after != before
        steps.append((before, after))

    step(lambda: s.add_obstacle((20.0, 20.0)))
    step(lambda: s.drag_obstacle(0, "start") and s.drag_obstacle(0, "update", 1.0, 0.0)
         and s.drag_obstacle(0, "update", 3.0, 2.0) and s.drag_obstacle(0, "end", 3.0, 2.0))  # one drag, one step
    step(lambda: s.set_tool("wall") and all(s.ground_click(p) for p in U[:2]) and s.finish())
    step(lambda: s.set_tool("polygon") and all(s.ground_click(p) for p in ((80, 10), (90, 10), (85, 20))) and s.finish())
    step(lambda: s.set_tool("rectangle") and s.rectangle((80.0, 80.0), (90.0, 90.0)))
    step(lambda: s.drag_vertex(3, 0, "start") and s.drag_vertex(3, 0, "end", (78.0, 78.0)))
    step(lambda: s.transform_selected(30.0, 1.1) and s.transform_selected(45.0, 1.2))  # a slider moved: one step
    step(lambda: s.duplicate_selected())
    step(lambda: s.delete_selected())
    step(lambda: s.drag_endpoint("start", (45.0, 45.0)) and s.drag_endpoint("start", (44.0, 45.0)))
    step(lambda: s.move_endpoint("goal", (55.0, 90.0)))
    step(lambda: s.change_settings({"field": "short"}, "tight"))
    step(lambda: s.clear_obstacles())
    step(lambda: s.generate(5, 1))
    step(lambda: s.choose_scenario("u_trap"))
    for before, _after in reversed(steps):
        assert s.undo()
        assert (s.scenario, dict(s.values), s.pruning) == before
    assert not s.undo() and view.notice == "nothing to undo"
    for _before, after in steps:
        assert s.redo()
        assert (s.scenario, dict(s.values), s.pruning) == after
    assert not s.redo()
    s.undo()
    s.undo()
    assert s.history.can_redo
    s.add_obstacle((10.0, 90.0))  # a new edit: the redo stack goes
    assert not s.history.can_redo and not s.redo()
    plans = planned(s)
    assert_path_valid(s.scenario, plans.tight.path)


def test_a_hundred_and_more_steps_are_kept(session):
    s, _ = session
    scenes = [s.scenario]
    for k in range(120):
        assert s.move_endpoint("goal", (10.0 + 0.5 * k, 95.0))
        scenes.append(s.scenario)
    for k in range(120):
        assert s.undo()
        assert s.scenario == scenes[-2 - k]
    assert s.scenario == scenes[0]


def test_history_groups_and_depth():
    h = History(0, depth=3)
    assert h.record(1) and not h.record(1)  # a repeat is no step
    assert h.record(2, "drag") and not h.record(3, "drag")  # one drag, one step
    h.close_group()
    assert h.record(4, "drag")
    h.record(5)
    assert list(h.past) == [1, 3, 4]  # the oldest went
    assert h.undo() == 4 and h.redo() == 5 and h.redo() is None
    with pytest.raises(ValueError, match="depth"):
        History(0, depth=0)


def test_wall_thickness_is_used(session):
    s, _ = session
    s.set_drawing(thickness=5.0)
    s.set_tool("wall")
    s.ground_click((10.0, 10.0))
    s.ground_click((40.0, 10.0))
    s.finish()
    assert s.scenario.obstacles[0] == wall_ring([(10.0, 10.0), (40.0, 10.0)], 5.0)
