"""The introduction's methods in the app: a planner runs only while one of its layers is shown,
its tree or roadmap is drawn as a layer, a missing extra greys its layers, a re-plan with it does
not hold up the tab's events; one browser test that ticking the Voronoi layer draws its path."""

import sys
import threading
import time
from contextlib import contextmanager
from types import SimpleNamespace

import numpy as np
import pytest

from dapf import layers
from dapf.layers.roadmap import ROADMAP_LIFT, ROADMAP_PIECES, lighter
from dapf.sampling_controls import SamplingControls
from dapf.scene import Scene
from dapf.session import Session
from dapf.style import COLORS, stats_html
from dapf.world import to_scene
from dapf_core import PLANNER_NAMES, SamplingOptions, load_scenario, plan

from .conftest import STATIC, assert_path_valid, served_in_browser
from .test_layers import Events, FakeClient, live
from .test_session import FakeView

# Stopped by motion checks (with a budget it never reaches): the same run on any machine, under any load.
CAPPED = SamplingOptions(seconds=120, seed=0, checks=3000)
INSTALL = "this needs the sampling extra (ompl missing): pip install 'dapf[sampling]'"


class Recording:
    """The real `plan`, recording the keyword arguments of each call."""

    def __init__(self, gate=None):
        self.calls = []
        self.gate = gate  # (started, release): a plan with on-request planners waits for release

    def __call__(self, *args, **kwargs):
        self.calls.append(kwargs)
        if self.gate is not None and kwargs.get("planners"):
            started, release = self.gate
            started.set()
            assert release.wait(120)
        return plan(*args, **kwargs)


@pytest.fixture
def tab():
    planner = Recording()
    s = Session(load_scenario(STATIC / "u_trap.json"), planner=planner)
    view = FakeView()
    s.attach(view)
    assert s.replanner.idle(60)
    yield s, view, planner
    s.close()


def latest(view):
    return view.plans[-1][0], view.plans[-1][1]


def test_ticking_the_rrt_star_tree_runs_it_and_unticking_stops_it(tab):
    pytest.importorskip("ompl")
    s, view, planner = tab
    assert "planners" not in planner.calls[-1] and "rrt_star" not in latest(view)[1].results  # off: the default plan
    s.sampling = CAPPED
    assert s.choose_planners(layers.planners_of(["surface", "tight", "rrt_star_graph"]))
    assert s.on_request == ("rrt_star",) and s.replanner.idle(120)
    scenario, plans = latest(view)
    assert planner.calls[-1]["planners"] == (*PLANNER_NAMES, "rrt_star") and planner.calls[-1]["sampling"] == CAPPED
    r = plans.rrt_star
    assert r.found and r.stats["seed"] == 0 and plans.tight.found
    assert_path_valid(scenario, r.path)
    assert np.isclose(r.length, np.linalg.norm(np.diff(r.path, axis=0), axis=1).sum())
    tree = plans.extras["rrt_star_graph"]
    assert len(tree.nodes) == r.stats["vertices"] and {tuple(p) for p in r.path} <= {tuple(p) for p in tree.nodes}

    # A drag re-plans it too, from the new start; the same seed and cap give the same tree again.
    assert s.move_endpoint("start", (100.0, 300.0)) and s.replanner.idle(120)
    scenario, moved = latest(view)
    assert tuple(moved.rrt_star.path[0]) == (100.0, 300.0)
    assert_path_valid(scenario, moved.rrt_star.path)
    assert s.move_endpoint("start", (100.0, 375.0)) and s.replanner.idle(120)
    assert np.array_equal(latest(view)[1].rrt_star.path, r.path)

    # Unticked: the next re-plan is the default plan again, without it.
    calls = len(planner.calls)
    assert s.choose_planners(layers.planners_of(["surface", "tight"]))
    assert s.on_request == () and s.replanner.idle(60)
    assert len(planner.calls) == calls + 1 and "planners" not in planner.calls[-1]
    assert "rrt_star" not in latest(view)[1].results and "rrt_star_graph" not in latest(view)[1].extras
    # Ticking layers that need no on-request planner plans nothing.
    assert s.choose_planners(layers.planners_of(["surface", "graph", "vg"])) and s.replanner.idle(60)
    assert len(planner.calls) == calls + 1


def test_the_budget_and_seed_apply_and_a_bad_one_is_put_back(tab):
    s, view, planner = tab
    calls = len(planner.calls)
    assert s.change_sampling(1.5, 7) and s.sampling == SamplingOptions(1.5, 7)
    assert s.replanner.idle(60) and len(planner.calls) == calls  # nothing on request: no re-plan for it
    assert not s.change_sampling(0.0, 7)
    assert view.notice == "sampling-time: must be a positive number of seconds, got 0.0"
    assert ("show_sampling", (SamplingOptions(1.5, 7),)) in view.calls and s.sampling == SamplingOptions(1.5, 7)
    s.choose_planners(["voronoi"])
    assert s.replanner.idle(60) and planner.calls[-1]["sampling"] == SamplingOptions(1.5, 7)
    assert s.change_sampling(0.5, 3) and s.replanner.idle(60)
    assert planner.calls[-1]["sampling"] == SamplingOptions(0.5, 3) and latest(view)[1].voronoi.found


class FakeGui:
    """The few GUI calls the sampling controls make."""

    def __init__(self):
        self.widgets = []

    @contextmanager
    def add_folder(self, label, expand_by_default=True):
        yield

    def _widget(self, label, *args, **kwargs):
        widget = SimpleNamespace(label=label, content=label, value=args[-1] if args else None, on_update=lambda cb: cb)
        self.widgets.append(widget)
        return widget

    add_markdown = add_slider = add_number = _widget


def test_without_the_extra_its_layers_are_greyed_and_refused_and_voronoi_still_runs(tab, monkeypatch):
    s, view, planner = tab
    monkeypatch.setitem(sys.modules, "ompl", None)  # as if OMPL were not installed
    sampling = {"prm_star", "rrt_star", "informed_rrt_star"}
    assert set(layers.unavailable()) == sampling | {f"{k}_graph" for k in sampling}
    assert layers.unavailable()["rrt_star_graph"] == f"rrt_star: {INSTALL}"

    boxes = {name: SimpleNamespace(label=label, disabled=False, hint=None) for name, label in layers.labels().items()}
    controls = SamplingControls(FakeGui(), s, boxes, layers.unavailable())
    greyed = {name for name, box in boxes.items() if box.disabled}
    assert greyed == set(layers.unavailable())  # Voronoi's boxes stay usable
    assert boxes["rrt_star"].label == "RRT* (OMPL) (not installed)" and INSTALL in boxes["rrt_star"].hint
    assert "pip install 'dapf[sampling]'" in controls.note.content

    calls = len(planner.calls)
    assert not s.choose_planners(["rrt_star"])
    assert view.notice == f"rrt_star: {INSTALL}" and s.on_request == ()
    assert s.replanner.idle(60) and len(planner.calls) == calls  # refused before any work
    assert not s.choose_planners(layers.planners_of(["rrt_star_graph", "voronoi_roadmap"]))
    assert s.on_request == ("voronoi",) and s.replanner.idle(60)
    scenario, plans = latest(view)
    assert plans.voronoi.found and "rrt_star" not in plans.results
    assert_path_valid(scenario, plans.voronoi.path)


def test_a_replan_with_an_on_request_planner_does_not_hold_up_the_tabs_events():
    started, release = threading.Event(), threading.Event()
    planner = Recording((started, release))
    s = Session(load_scenario(STATIC / "u_trap.json"), planner=planner)
    view = FakeView()
    try:
        s.attach(view)
        assert s.replanner.idle(60)
        shown = len(view.plans)
        s.choose_planners(["voronoi"])
        assert started.wait(60)  # the worker is inside the plan with the Voronoi roadmap, held there
        for k in range(5):  # meanwhile every drag is answered on the event side and taken at once
            assert s.drag_endpoint("start", (100.0, 360.0 - 10 * k))
            assert s.scenario.start == (100.0, 360.0 - 10 * k) and s.drag_events == k + 1
        assert s.replanner.pending and len(view.plans) == shown
        release.set()
        assert s.replanner.idle(120)
        # Latest wins: the held plan, then one plan of the newest state (with the Voronoi path from it).
        assert len(view.plans) == shown + 2
        scenario, plans = latest(view)
        assert scenario.start == (100.0, 320.0) and tuple(plans.voronoi.path[0]) == (100.0, 320.0)
    finally:
        release.set()
        s.close()


@pytest.fixture(scope="module")
def planned():
    pytest.importorskip("ompl")
    scenario = load_scenario(STATIC / "u_trap.json")
    return scenario, plan(scenario, planners=(*PLANNER_NAMES, "rrt_star", "voronoi"), sampling=CAPPED)


def test_the_tree_and_roadmap_layers_draw_every_edge_on_the_sheet(planned):
    scenario, plans = planned
    scene = Scene(FakeClient(), Events())
    scene.show_scenario(scenario, None)
    scene.show_plans(scenario, plans)
    assert live(scene, "rrt_star_graph") == [] and live(scene, "voronoi_roadmap") == []  # off: not even drawn
    assert not any(n.visible for n in live(scene, "voronoi"))  # its path is drawn, hidden until ticked

    scene.show_layers([*layers.default_toggles(), "rrt_star_graph", "voronoi", "voronoi_roadmap"])
    assert any(n.visible for n in live(scene, "voronoi"))
    for key, planner in (("rrt_star_graph", "rrt_star"), ("voronoi_roadmap", "voronoi")):
        graph = plans.extras[key]
        cloud, lines = live(scene, key)
        assert cloud.kind == "add_point_cloud" and lines.kind == "add_line_segments"
        assert cloud.visible and lines.visible and tuple(cloud.args[2]) == COLORS[planner]
        assert tuple(lines.args[2]) == lighter(COLORS[planner])  # paler: the planner's own path reads over it
        points = cloud.args[1]
        assert np.allclose(points[:, :2], to_scene(scenario.bounds, graph.nodes))
        assert np.allclose(points[:, 2], scene.height_at(graph.nodes) + ROADMAP_LIFT) and points[:, 2].max() > 0.5
        segs = lines.args[1].reshape(len(graph.edges), ROADMAP_PIECES, 2, 3)
        a, b = graph.nodes[graph.edges[:, 0]], graph.nodes[graph.edges[:, 1]]
        assert np.allclose(segs[:, 0, 0, :2], to_scene(scenario.bounds, a))  # each edge from its first node ...
        assert np.allclose(segs[:, -1, 1, :2], to_scene(scenario.bounds, b))  # ... to its second, in pieces
        assert np.allclose(segs[:, 1:, 0], segs[:, :-1, 1])  # joined end to end
        row = f"{layers.labels()[key]}: {len(graph.nodes)} nodes, {len(graph.edges)} edges"
        assert any(row in r for r in scene.legend_rows())

    scene.show_layers(list(layers.default_toggles()))
    assert not any(n.visible for n in live(scene, "rrt_star_graph"))


def test_the_stats_give_clearance_and_say_not_found_within_the_budget():
    pytest.importorskip("ompl")
    scenario = load_scenario(STATIC / "u_trap.json")
    plans = plan(scenario, planners=(*PLANNER_NAMES, "rrt_star", "voronoi"), sampling=SamplingOptions(checks=5))
    text = stats_html(plans)
    assert not plans.rrt_star.found and "RRT* (OMPL): no path found within the budget of 5 motion checks" in text
    assert ">clearance</th>" in text and f">{plans.voronoi.stats['clearance']:.2f}</td>" in text
    assert f">{plans.voronoi.length / plans.vg.length:.3f}</td>" in text
    assert ">clearance</th>" not in stats_html(plan(scenario))  # the default set: as before


@pytest.mark.browser
def test_ticking_the_voronoi_layer_in_the_browser_draws_its_path():
    from dapf.screenshot import settled_screenshot, wait_planned

    from .pixels import pixels, project_to_pixels

    width, height = 1000, 700
    with served_in_browser("u_trap", width, height) as (app, page, session):
        view = app.tab_of(session)
        view.frame("plan")
        wait_planned(session)

        def grey_near_path(img, path):
            """Share of points along the projected path with a pixel of the Voronoi grey within 4 px."""
            pts = view.path_points("voronoi", path)
            dense = np.concatenate([np.linspace(p, q, 20, endpoint=False) for p, q in zip(pts[:-1], pts[1:])])
            px = project_to_pixels(view.client.camera, dense, width, height)
            rgb = img.astype(int)
            grey = (np.ptp(rgb, axis=2) < 14) & (rgb.min(axis=2) > 110) & (rgb.max(axis=2) < 215)
            found = [grey[int(y) - 4: int(y) + 5, int(x) - 4: int(x) + 5].any() for x, y in px
                     if 4 <= x < width - 4 and 4 <= y < height - 4]
            return float(np.mean(found))

        path = plan(session.scenario, planners=["voronoi"]).voronoi.path  # where its path will be drawn
        before = grey_near_path(pixels(settled_screenshot(page)), path)
        page.get_by_text("Layers", exact=True).click()
        page.locator("label", has_text="Voronoi roadmap (max clearance)").click()  # the layer's box in the panel
        deadline = time.time() + 60
        while session.on_request != ("voronoi",) and time.time() < deadline:  # the click's event reaches the session
            time.sleep(0.05)
        wait_planned(session, 120)
        assert session.on_request == ("voronoi",) and session.last_plans.voronoi.found
        assert np.array_equal(session.last_plans.voronoi.path, path)
        after = grey_near_path(pixels(settled_screenshot(page)), path)
        assert before < 0.2 and after > 0.6, (before, after)


def test_dapf_shot_refuses_a_sampling_layer_without_the_extra_before_any_work(monkeypatch, capsys, tmp_path):
    from dapf.cli import main

    monkeypatch.setitem(sys.modules, "ompl", None)
    code = main(["shot", str(STATIC / "u_trap.json"), "--layers", "surface,rrt_star_graph", "-o", str(tmp_path / "x.png")])
    assert code == 2 and capsys.readouterr().err == f"error: --layers: rrt_star_graph: rrt_star: {INSTALL}\n"
    assert not (tmp_path / "x.png").exists()


class GuideView(FakeView):
    """A FakeView that a lesson guide can drive too (no replay, the camera only recorded)."""

    timeline = None

    def frame(self, preset):
        self.calls.append(("frame", (preset,)))

    def replay_seek(self, done):
        self.calls.append(("replay_seek", (done,)))


def test_a_lesson_steps_layers_run_their_on_request_planners(tab):
    """A step showing an on-request layer runs its planner in the step's own plan, as ticking the
    box does; the next step without it plans without it again."""
    from dapf.guide import LessonGuide
    from dapf.lesson import lesson_from_dict

    s, view, planner = tab
    lesson = lesson_from_dict({"name": "t", "title": "T", "steps": [
        {"scenario": "u_trap", "view": "plan", "layers": ["surface", "tight", "voronoi"], "caption": "Voronoi."},
        {"scenario": "l_shape", "view": "plan", "layers": ["surface", "tight"], "caption": "Without."}]})
    guide_view = GuideView()
    s.view = guide_view  # the guide and the session speak to the same tab
    guide = LessonGuide(s, lesson)
    guide.attach(guide_view)
    assert guide.wait(120) and guide.applied == 0 and s.replanner.idle(120)
    assert s.on_request == ("voronoi",)
    assert ("show_layers", (["surface", "tight", "voronoi"],)) in guide_view.calls
    scenario, plans, _ = guide_view.plans[-1]
    assert scenario is lesson.steps[0].scenario
    assert planner.calls[-1]["planners"] == (*PLANNER_NAMES, "voronoi")
    assert plans.voronoi.found
    assert_path_valid(scenario, plans.voronoi.path)
    # The step's scene was planned once, with the planner already in it (no plan of it without).
    assert all("voronoi" in p.results for sc, p, _ in guide_view.plans if sc is scenario)

    guide.step(+1)
    assert guide.wait(120) and guide.applied == 1 and s.replanner.idle(60)
    assert s.on_request == () and "planners" not in planner.calls[-1]
    scenario, plans, _ = guide_view.plans[-1]
    assert scenario is lesson.steps[1].scenario and "voronoi" not in plans.results
