"""A robot with a size: every planner keeps a clearance of R, checked with shapely on the paths."""

import json
import math
import subprocess
import sys

import numpy as np
import pytest
import shapely
from hypothesis import HealthCheck, given, settings, strategies as st
from shapely.geometry import LineString, Point, Polygon, box

from dapf_core.geometry.configuration import configuration_space, grown_obstacles, grown_rings
from dapf_core.run.plan import plan
from dapf_core.run.planners import PLANNER_NAMES
from dapf_core.scenarios.params import FieldParams, ParameterError
from dapf_core.scenarios.scenario import (
    Scenario,
    ScenarioError,
    load_scenario,
    scenario_from_dict,
    scenario_to_dict,
    with_robot_radius,
)

from .conftest import STATIC, assert_path_valid, complete_planners, examples
from .test_visibility import brute_force_length

TOL = 1 - 1e-9


def true_clearance(scenario, path):
    """Least distance from the path to the original obstacles and the bounds' edges (shapely only)."""
    path = np.asarray(path, dtype=float)
    line = LineString(path) if len(path) > 1 else Point(path[0])
    outer = box(*scenario.bounds).exterior.distance(line)
    if not scenario.obstacles:
        return outer
    return min(outer, shapely.unary_union([Polygon(o) for o in scenario.obstacles]).distance(line))


def assert_keeps_clearance(scenario, plans, radius):
    for name in PLANNER_NAMES:
        r = plans[name]
        if not r.found:
            assert r.stats["clearance"] is None
            continue
        assert_path_valid(scenario, r.path)
        distance = true_clearance(scenario, r.path)
        assert distance >= radius * TOL, f"{name}: clearance {distance} below the radius {radius}"
        assert r.stats["clearance"] == pytest.approx(distance, rel=1e-9, abs=1e-12)
    assert plans.dapf.stats["params"]["robot_radius"] == radius


def with_radius(scenario, radius):
    return plan(scenario, FieldParams.from_scenario(scenario, robot_radius=radius))


def square(x, y, s):
    return [[x, y], [x + s, y], [x + s, y + s], [x, y + s]]


# ---- the grown obstacles -------------------------------------------------------------------
@pytest.mark.parametrize("name", ["u_trap", "maze", "l_shape", "rotated_n60", "paper_n10"])
@pytest.mark.parametrize("radius", [0.5, 7.0, 40.0])
def test_grown_obstacles_contain_the_disc_sum_and_reach_at_most_1_01_r(name, radius):
    """Each grown obstacle covers the original, its boundary keeps >= R from it (so it holds the
    whole Minkowski sum) and no vertex of it lies farther than 1.01 R."""
    for ring in load_scenario(STATIC / f"{name}.json").obstacles:
        original = Polygon(ring)
        grown = shapely.unary_union([Polygon(g) for g in grown_rings(ring, radius)])
        assert all(Polygon(g).is_valid and not Polygon(g).interiors for g in grown_rings(ring, radius))
        assert grown.covers(original)
        assert grown.boundary.distance(original) >= radius
        far = max(original.distance(Point(p)) for g in grown_rings(ring, radius) for p in g)
        assert far <= 1.01 * radius


def test_a_pocket_that_closes_stays_free_and_unreachable():
    """A C whose mouth (4 wide) closes for R = 3 grows into pieces around the pocket, not over it:
    start in the pocket, goal outside: no planner finds a path."""
    c = [[30, 30], [70, 30], [70, 70], [30, 70], [30, 52], [34, 52], [34, 66], [66, 66], [66, 34], [34, 34],
         [34, 48], [30, 48]]
    rings = grown_rings(tuple(map(tuple, c)), 3.0)
    assert len(rings) >= 2
    assert not any(Polygon(g).contains(Point(50, 50)) for g in rings)
    doc = {"bounds": [0, 0, 100, 100], "start": [50, 50], "goal": [10, 10], "obstacles": [c]}
    s = scenario_from_dict(doc)
    assert with_radius(s, 1.0).vg.found  # the mouth is 4 wide: a disc of 1 leaves
    plans = with_radius(s, 3.0)
    assert not any(plans[n].found for n in PLANNER_NAMES)


# ---- every planner keeps R -------------------------------------------------------------------
@pytest.mark.parametrize("name, radii", [
    ("u_trap", [5.0, 20.0]), ("maze", [3.0]), ("paper_n50", [4.0]), ("narrow_passage", [1.0, 3.0]),
    ("rotated_n60", [2.5]), ("l_shape", [10.0]),
])
def test_every_planner_keeps_a_clearance_of_r(name, radii):
    base = load_scenario(STATIC / f"{name}.json")
    point = with_radius(base, 0.0)
    for radius in radii:
        try:
            scenario = with_robot_radius(base, radius)
        except ScenarioError:
            continue  # start or goal too close for this radius (tested below)
        plans = plan(scenario)  # the radius from the scenario's params
        assert_keeps_clearance(scenario, plans, radius)
        if plans.vg.found:
            assert plans.vg.length >= point.vg.length - 1e-9  # a disc never finds a shorter way
            assert all(plans[n].found for n in complete_planners())


def reference_length(scenario, grow, shrink, quad_segs):
    """The independent reference VG (shapely-checked, dense) on shapely-buffered obstacles."""
    x0, y0, x1, y1 = scenario.bounds
    obstacles = tuple(tuple(Polygon(o).buffer(grow, quad_segs=quad_segs).exterior.coords)[:-1]
                      for o in scenario.obstacles)
    return brute_force_length(Scenario("ref", (x0 + shrink, y0 + shrink, x1 - shrink, y1 - shrink),
                                       scenario.start, scenario.goal, obstacles))


@pytest.mark.parametrize("obstacles, start, goal, radius", [
    ([square(40, 40, 20)], (10, 50), (90, 52), 5.0),
    ([square(20, 30, 15), square(55, 45, 15), [[40, 10], [60, 20], [45, 30]]], (5, 5), (95, 95), 4.0),
    ([square(30, 0, 10), square(30, 30, 10), square(60, 55, 10)], (10, 20), (90, 70), 6.0),
])
def test_vg_length_lies_between_the_inscribed_and_circumscribed_optima(obstacles, start, goal, radius):
    """Inscribed: buffer(R) has its vertices on the circle (inside the disc sum); circumscribed:
    buffer(1.01 R / cos(pi / 32)) with 8 segments a quarter holds every point within 1.01 R."""
    s = scenario_from_dict({"bounds": [0, 0, 100, 100], "start": list(start), "goal": list(goal),
                            "obstacles": obstacles, "params": {"robot_radius": radius}})
    plans = plan(s)
    assert_keeps_clearance(s, plans, radius)
    low = reference_length(s, radius, radius, 8)
    high = reference_length(s, 1.01 * radius / math.cos(math.pi / 32), 1.01 * radius, 8)
    assert low is not None and high is not None
    assert low * (1 - 1e-9) <= plans.vg.length <= high * (1 + 1e-9)
    assert high - low < 0.05 * low  # the sandwich is tight enough to mean something


@pytest.mark.parametrize("radius", [1.0, 4.0])
def test_a_gap_of_2r_plus_eps_passes_and_2r_minus_eps_does_not(radius):
    eps = 1e-6 * radius
    for gap, passes in ((2 * radius + eps, True), (2 * radius - eps, False)):
        low, high = 50 - gap / 2, 50 + gap / 2
        wall = [[[45, 0], [55, 0], [55, low], [45, low]], [[45, high], [55, high], [55, 100], [45, 100]]]
        s = scenario_from_dict({"bounds": [0, 0, 100, 100], "start": [20, 50], "goal": [80, 50], "obstacles": wall,
                                "params": {"robot_radius": radius}})
        plans = plan(s)
        assert_keeps_clearance(s, plans, radius)
        names = complete_planners()
        assert [plans[n].found for n in names] == [passes] * len(names), {n: plans[n].reason for n in names}
        if passes:
            assert plans.vg.length == pytest.approx(60.0, rel=1e-9)


def test_a_pinch_point_closes_for_any_positive_radius():
    obstacles = [square(30, 30, 20), square(50, 50, 20)]  # touching at (50, 50)
    doc = {"bounds": [0, 0, 100, 100], "start": [30, 70], "goal": [70, 30], "obstacles": obstacles}
    s = scenario_from_dict(doc)
    through = with_radius(s, 0.0).vg
    assert through.found and through.length == pytest.approx(2 * math.hypot(20, 20))
    around = with_radius(s, 0.01)
    assert_keeps_clearance(s, around, 0.01)
    assert around.vg.found and around.vg.length > through.length + 10


@st.composite
def scenes_and_radii(draw):
    obstacles = []
    for _ in range(draw(st.integers(1, 6))):
        x, y = draw(st.floats(0, 9)), draw(st.floats(0, 9))
        if draw(st.booleans()):
            w, h = draw(st.floats(0.3, 3)), draw(st.floats(0.3, 3))
            obstacles.append([[x, y], [x + w, y], [x + w, y + h], [x, y + h]])
        else:
            pts = [[x + draw(st.floats(-2, 2)), y + draw(st.floats(-2, 2))] for _ in range(draw(st.integers(3, 5)))]
            if not Polygon(pts).is_valid or Polygon(pts).area < 0.1:
                continue
            obstacles.append(pts)
    ends = [[draw(st.floats(0, 10)), draw(st.floats(0, 10))] for _ in range(2)]
    return {"bounds": [0, 0, 10, 10], "start": ends[0], "goal": ends[1], "obstacles": obstacles,
            "params": {"robot_radius": draw(st.floats(0.01, 1.5))}}


@settings(max_examples=examples(150), deadline=None, suppress_health_check=[HealthCheck.filter_too_much])
@given(scenes_and_radii())
def test_random_scenes_and_radii_keep_the_clearance(doc):
    try:
        s = scenario_from_dict(doc)
    except ScenarioError as exc:
        assert exc.field in ("start", "goal", "params.robot_radius", "obstacles") or exc.field.startswith("obstacles")
        return
    radius = doc["params"]["robot_radius"]
    plans = plan(s)
    assert_keeps_clearance(s, plans, radius)
    space = configuration_space(s, radius)
    low = brute_force_length(space)  # the exact optimum in the grown scene (shapely-checked)
    assert plans.vg.found == (low is not None)
    if low is not None:
        assert plans.vg.length == pytest.approx(low, rel=1e-9, abs=1e-9)
        assert all(plans[n].found for n in complete_planners())


# ---- bad input -------------------------------------------------------------------------------
@pytest.mark.parametrize("value, fragment", [
    (-1.0, "0 or more"), (float("nan"), "0 or more"), (float("inf"), "0 or more"), (True, "got a boolean"),
    ("5", "got a string"),
])
def test_bad_radius_values_are_one_line(value, fragment):
    with pytest.raises(ParameterError) as caught:
        FieldParams(robot_radius=value)
    assert caught.value.field == "robot_radius" and fragment in str(caught.value) and "\n" not in str(caught.value)
    doc = {"bounds": [0, 0, 100, 100], "start": [10, 10], "goal": [90, 90], "obstacles": [],
           "params": {"robot_radius": value}}
    with pytest.raises(ScenarioError) as refused:
        scenario_from_dict(doc, source="x.json")
    assert str(refused.value).startswith("x.json: params.robot_radius: ") and fragment in str(refused.value)


@pytest.mark.parametrize("radius", [50.0, 50.5, 1e9])
def test_a_radius_of_half_the_scene_or_more_is_refused(radius):
    doc = {"bounds": [0, 0, 100, 300], "start": [50, 150], "goal": [50, 160], "obstacles": [],
           "params": {"robot_radius": radius}}
    with pytest.raises(ScenarioError) as refused:
        scenario_from_dict(doc, source="x.json")
    assert str(refused.value) == f"x.json: params.robot_radius: {radius:g} is not below half the bounds' shorter side (50)"
    doc["params"]["robot_radius"] = 49.0
    assert plan(scenario_from_dict(doc)).vg.found


def test_start_or_goal_closer_than_r_is_refused_naming_the_point_and_its_clearance():
    doc = {"bounds": [0, 0, 100, 100], "start": [10, 50], "goal": [90, 50], "obstacles": [square(40, 40, 20)],
           "params": {"robot_radius": 12.0}}
    with pytest.raises(ScenarioError) as refused:
        scenario_from_dict(doc, source="x.json")
    assert str(refused.value) == "x.json: start: (10, 50) is 10 from the bounds: closer than the robot radius 12"
    doc["params"]["robot_radius"] = 5.0
    s = scenario_from_dict(doc)
    with pytest.raises(ScenarioError) as moved:
        s.with_endpoint("goal", (63, 50))
    assert str(moved.value) == "edit: goal: (63, 50) is 3 from obstacle 0: closer than the robot radius 5"
    # Beyond R but inside the circumscribed corner (at most 1.01 R): refused, saying so.
    corner = (60 + 5.02 * math.cos(math.radians(37.5)), 60 + 5.02 * math.sin(math.radians(37.5)))  # a side's crossing
    with pytest.raises(ScenarioError) as sliver:
        s.with_endpoint("goal", corner)
    assert "is 5.02 from obstacle 0: inside the grown corner (up to 1.01 R) of the robot radius 5" in str(sliver.value)
    assert s.with_endpoint("goal", (65.5, 50)).goal == (65.5, 50)
    with pytest.raises(ScenarioError, match="plan: start: "):
        plan(s, FieldParams(robot_radius=11.0))  # a radius given to plan() alone is checked too


def test_cli_radius_option_json_and_errors(tmp_path):
    def run(*args):
        return subprocess.run([sys.executable, "-m", "dapf", *args], capture_output=True, text=True, timeout=300)

    out = run("plan", str(STATIC / "u_trap.json"), "--json", "--robot-radius", "5")
    assert out.returncode == 0, out.stderr
    doc = json.loads(out.stdout)
    assert doc["dapf"]["params"]["robot_radius"] == 5.0
    scenario = load_scenario(STATIC / "u_trap.json")
    for name in PLANNER_NAMES:
        if doc[name]["found"]:
            assert doc[name]["clearance"] >= 5.0 * TOL
            assert doc[name]["clearance"] == pytest.approx(true_clearance(scenario, doc[name]["path"]), rel=1e-9)
        else:
            assert doc[name]["clearance"] is None
    point = json.loads(run("plan", str(STATIC / "u_trap.json"), "--json").stdout)
    assert point["dapf"]["params"]["robot_radius"] == 0.0 and point["vg"]["clearance"] == pytest.approx(0.0, abs=1e-9)
    near = tmp_path / "near.json"
    near.write_text(json.dumps({**scenario_to_dict(scenario), "start": [100, 375]}))
    for args, line in (
        (["plan", str(near), "--robot-radius", "-1"], "error: --robot-radius: must be a finite number of 0 or more, got -1.0"),
        (["plan", str(near), "--robot-radius", "nan"], "error: --robot-radius: must be a finite number of 0 or more, got nan"),
        (["plan", str(near), "--robot-radius", "400"],
         f"error: {near}: params.robot_radius: 400 is not below half the bounds' shorter side (375)"),
        (["plan", str(near), "--robot-radius", "120"],
         f"error: {near}: start: (100, 375) is 100 from the bounds: closer than the robot radius 120"),
        (["serve", str(near), "--robot-radius", "-3"], "error: --robot-radius: must be a finite number of 0 or more, got -3.0"),
        (["serve", str(near), "--robot-radius", "120"],
         f"error: {near}: start: (100, 375) is 100 from the bounds: closer than the robot radius 120"),
        (["shot", str(near), "-o", str(tmp_path / "x.png"), "--robot-radius", "-1"],
         "error: --robot-radius: must be a finite number of 0 or more, got -1.0"),
        (["shot", str(near), "-o", str(tmp_path / "x.png"), "--robot-radius", "400"],
         f"error: {near}: params.robot_radius: 400 is not below half the bounds' shorter side (375)"),
    ):
        out = run(*args)
        assert out.returncode == 2 and out.stderr.strip() == line, out.stderr


def test_grown_obstacles_reaching_outside_the_shrunk_bounds_still_block():
    """An obstacle flush with the bounds grows past the shrunk bounds: the corridor beside it is
    what is left of the free space, and the path keeps R from both."""
    doc = {"bounds": [0, 0, 100, 100], "start": [10, 10], "goal": [10, 90],
           "obstacles": [[[0, 40], [80, 40], [80, 60], [0, 60]]], "params": {"robot_radius": 6.0}}
    s = scenario_from_dict(doc)
    assert grown_obstacles(s.obstacles, 6.0)
    plans = plan(s)
    assert_keeps_clearance(s, plans, 6.0)
    assert plans.vg.found and min(plans.vg.path[:, 0].max(), 200) >= 86.0 - 1e-9  # around the right end


# ---- the app's session (fake views) ----------------------------------------------------------
def test_the_panel_radius_reaches_the_plans_and_bad_ones_keep_the_old():
    from dapf.session import Session
    from dapf.style import stats_html

    from .test_session import FakeView

    s = Session(load_scenario(STATIC / "u_trap.json"))  # start (100, 375): 100 from the bounds
    view = FakeView()
    s.attach(view)
    try:
        assert s.replanner.idle(60)
        values = dict(s.values)
        assert s.change_settings({**values, "robot_radius": 20.0}, "tight") and s.replanner.idle(60)
        scenario, plans, _ = view.plans[-1]
        assert scenario.params["robot_radius"] == 20.0 and plans.dapf.stats["params"]["robot_radius"] == 20.0
        assert_keeps_clearance(scenario, plans, 20.0)
        least = min(plans[n].stats["clearance"] for n in PLANNER_NAMES if plans[n].found)
        assert f"robot: a disc of radius <b>20</b> (least clearance of the paths {least:.3g})" in stats_html(plans)
        for radius, line in ((-1.0, "parameters: robot_radius: must be a finite number of 0 or more, got -1.0"),
                             (400.0, "parameters: params.robot_radius: 400 is not below half the bounds' shorter side (375)"),
                             (120.0, "parameters: start: (100, 375) is 100 from the bounds: closer than the robot radius 120")):
            assert not s.change_settings({**values, "robot_radius": radius}, "tight")
            assert view.notice == line and s.params.robot_radius == 20.0 and view.settings[0]["robot_radius"] == 20.0
        assert not s.move_endpoint("start", (10.0, 375.0))  # with R = 20, 10 from the bounds
        assert view.notice == "start: (10, 375) is 10 from the bounds: closer than the robot radius 20"
        assert s.change_settings({**values, "robot_radius": 0.0}, "tight") and s.move_endpoint("start", (10.0, 375.0))
        assert s.change_settings({**values, "robot_radius": 5.0}, "tight")
        s.reload()  # the file's start has room for R = 5: the radius stays
        assert s.scenario.start == (100.0, 375.0) and s.scenario.params["robot_radius"] == 5.0
        assert s.move_endpoint("start", (150.0, 600.0)) and s.move_endpoint("goal", (600.0, 600.0))
        assert s.change_settings({**values, "robot_radius": 120.0}, "tight")  # both have 125 or more
        s.reload()  # start back at 100 from the bounds: too close for 120, so the file's radius (none) applies
        assert s.params.robot_radius == 0.0 and view.settings[0]["robot_radius"] == 0.0 and s.replanner.idle(60)
        assert view.plans[-1][1].dapf.stats["params"]["robot_radius"] == 0.0 and s.errors == []
    finally:
        s.close()


@pytest.mark.parametrize("ring, radius", [
    (((-0.8848689818774034, 0.6075457884690163), (1.7839486300425227, 1.2172315236207862),
      (-0.8591929025119303, -1.0875769745538513), (1.0865818447530682, 0.8205139177471601)), 1.2967666019196524),
])
def test_a_rounding_sliver_inside_the_disc_sum_is_filled_not_cut_forever(ring, radius):
    """The union of this notched quad's pieces leaves a hole of area 1e-17 (rounding) inside the
    disc sum: it is filled (it is no pocket), and the grown obstacle keeps its guarantees."""
    rings = grown_rings(ring, radius)
    grown = shapely.unary_union([Polygon(g) for g in rings])
    assert all(Polygon(g).is_valid and not Polygon(g).interiors for g in rings)
    assert grown.boundary.distance(Polygon(ring)) >= radius
    assert max(Polygon(ring).distance(Point(p)) for g in rings for p in g) <= 1.01 * radius


@pytest.mark.browser
def test_the_radius_slider_in_the_real_app_plans_for_the_disc_and_refuses_what_does_not_fit():
    from .conftest import served_in_browser

    with served_in_browser("u_trap") as (app, page, session):
        panel = app.tab_of(session).panel
        assert panel.radius.max >= 150 and panel.radius.value == 0.0  # a quarter of the 750-wide bounds
        panel.radius.value = 20.0
        assert panel.submit_settings() and session.replanner.idle(60)
        plans = session.last_plans
        assert_keeps_clearance(session.scenario, plans, 20.0)
        assert "robot: a disc of radius <b>20</b>" in panel.stats.content
        panel.radius.value = 120.0  # the start (100, 375) is 100 from the bounds
        assert not panel.submit_settings()
        assert "start: (100, 375) is 100 from the bounds: closer than the robot radius 120" in panel.status.content
        assert panel.radius.value == 20.0 and session.params.robot_radius == 20.0
