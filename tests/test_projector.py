"""The picture reads true (headless Chromium): what points at a place is drawn at that place."""

import time

import numpy as np
import pytest
from shapely.geometry import Polygon

from dapf.style import FLAT_OBSTACLE_TOP, GOAL_COLOR, OBSTACLE_COLOR
from dapf_core.scenarios.scenario import load_scenario

from .conftest import STATIC, served_in_browser
from .pixels import colour_mask, project_to_pixels, shot

pytestmark = pytest.mark.browser
W, H = 960, 640


def wait_for(condition, timeout=60.0):
    deadline = time.time() + timeout
    while time.time() < deadline:
        if condition():
            return True
        time.sleep(0.05)
    return False


@pytest.fixture(scope="module")
def u_trap():
    with served_in_browser("u_trap", W, H) as (app, page, session):
        yield app, page, session, app.tab_of(session)


@pytest.mark.parametrize("camera", ["oblique", "plan"])
def test_the_goal_marker_sits_where_the_raw_path_ends(u_trap, camera):
    app, page, session, view = u_trap
    img = shot(page, session, view, ["surface", "dapf"], camera)
    end = view.path_points("dapf", session.last_plans.dapf.path)[-1]
    marker = np.array(view.scene.markers.spheres["goal"].position)
    (ex, ey), (mx, my) = project_to_pixels(view.client.camera, np.array([end, marker]), W, H)
    assert np.hypot(ex - mx, ey - my) < 4, (camera, (ex, ey), (mx, my))
    # On screen, the goal's colour is drawn right there.
    near = colour_mask(img, GOAL_COLOR)[int(my) - 8: int(my) + 9, int(mx) - 8: int(mx) + 9]
    assert near.sum() >= 5, f"{camera}: no goal-coloured pixels at the path's end"
    # Each escaped minimum's dot sits on the surface where the descent stopped.
    for m, dot in zip(session.last_plans.dapf.stats["minima"], view.scene.stack["minima"].nodes):
        assert np.allclose(dot.position[2], view.scene.height_at(m)[0], atol=1e-6)


def test_with_the_surface_hidden_everything_lies_on_the_ground(u_trap):
    app, page, session, view = u_trap
    view.frame("oblique")
    view.show_layers(["dapf", "vg"])
    try:
        assert view.scene.flat
        for key in ("dapf", "vg"):
            z = view.path_points(key, session.last_plans[key].path)[:, 2]
            assert z.max() < 0.2  # each path its own small lift above the ground
        assert view.scene.markers.spheres["goal"].position[2] == pytest.approx(0.0)
    finally:
        view.show_layers(["surface", "dapf", "pruned", "tight", "vg"])
    assert not view.scene.flat and view.scene.markers.spheres["goal"].position[2] > 0.0


def test_a_shift_click_adds_a_square_where_the_surface_was_clicked(u_trap):
    app, page, session, view = u_trap
    shot(page, session, view, ["surface", "dapf", "pruned", "tight", "vg"], "oblique")
    before = len(session.scenario.obstacles)
    target = np.array([600.0, 160.0])  # free ground, in front of the U
    point = np.append(view.scene.scene_xyz(np.array([[*target, view.scene.height_at(target)[0]]]))[0], [])
    u, v = project_to_pixels(view.client.camera, point, W, H)[0]
    page.keyboard.down("Shift")
    page.mouse.click(float(u), float(v))
    page.keyboard.up("Shift")
    assert wait_for(lambda: len(session.scenario.obstacles) == before + 1), "the click added nothing"
    centre = np.array(Polygon(session.scenario.obstacles[-1]).centroid.coords[0])
    assert np.hypot(*(centre - target)) < 0.02 * session.scenario.width  # in scenario units: near the target
    # ... and drawn back on the surface it projects onto the clicked pixel.
    back = view.scene.scene_xyz(np.array([[*centre, view.scene.height_at(centre)[0]]]))
    bu, bv = project_to_pixels(view.client.camera, back, W, H)[0]
    assert np.hypot(bu - u, bv - v) < 4
    assert session.delete_selected() and session.replanner.idle(60)


def test_a_refused_typed_value_is_put_back_and_leaves_the_paths_coloured(u_trap):
    app, page, session, view = u_trap
    assert session.replanner.idle(60)
    from dapf.screenshot import decorate


    decorate(page, session, view, panel=True)  # the figure shots hid the panel
    page.get_by_text("Edit", exact=True).click()
    page.locator("text=Start (x, y)").wait_for(state="visible")
    page.evaluate("""() => {
        for (const el of document.querySelectorAll('input')) {
            let p = el.parentElement;
            for (let i = 0; i < 6 && p; i++, p = p.parentElement) {
                if (p.textContent.includes('Start (x, y)') && !p.textContent.includes('Goal (x, y)')) {
                    if (!document.querySelector('[data-dapf=start-x]')) el.setAttribute('data-dapf', 'start-x');
                    break;
                }
            }
        }
        return 0;
    }""")
    field = page.locator("[data-dapf=start-x]")
    field.fill("415")  # inside the U's right-hand bar
    field.press("Enter")
    assert wait_for(lambda: "inside obstacle" in view.panel.status.content)
    assert wait_for(lambda: field.input_value() == "100")  # the widget shows the last valid value again
    assert session.scenario.start == (100.0, 375.0) and session.error is None and not view.scene.greyed
    field.fill("120")
    field.press("Enter")
    # Planned and shown (the event is handled on viser's thread: wait for the state, not the clock).
    assert wait_for(lambda: session.shown_scenario is not None and session.shown_scenario.start == (120.0, 375.0))
    assert wait_for(lambda: "planned" in view.panel.status.content) and not view.scene.greyed
    session.move_endpoint("start", (100.0, 375.0))
    assert session.replanner.idle(60)


def test_the_plan_view_shows_square_obstacles_as_squares(u_trap):
    app, page, session, view = u_trap
    session.set_scenario(load_scenario(STATIC / "paper_n200.json"))
    img = shot(page, session, view, [], "plan")
    grey = (np.abs(img - np.array(OBSTACLE_COLOR)).max(axis=2) < 40)
    checked = 0
    for ring in session.scenario.obstacles[:60]:
        corners = np.array(ring)
        top = np.column_stack([view.scene.scene_xyz(np.column_stack([corners, np.zeros(len(corners))]))[:, :2],
                               np.full(len(corners), FLAT_OBSTACLE_TOP)])
        px = project_to_pixels(view.client.camera, top, W, H)
        sides = np.linalg.norm(np.roll(px, -1, axis=0) - px, axis=1)
        under_overlay = px[:, 0].min() < 360 and px[:, 1].min() < 200  # the legend, blanked by shot()
        if sides.min() < 8 or px[:, 0].max() > W - 90 or px[:, 1].max() > H - 90 or under_overlay:
            continue  # too small to judge, or under the corner axes or the legend
        assert sides.max() / sides.min() < 1.06  # a square stays a square ...
        edge = np.roll(px, -1, axis=0) - px
        cosines = np.abs((edge * np.roll(edge, -1, axis=0)).sum(axis=1)) / (sides * np.roll(sides, -1))
        assert cosines.max() < 0.05  # ... with right angles
        inner = Polygon(px).buffer(-2)
        xs, ys = np.meshgrid(np.arange(int(px[:, 0].min()), int(px[:, 0].max()) + 1),
                             np.arange(int(px[:, 1].min()), int(px[:, 1].max()) + 1))
        inside = np.array([inner.contains(Polygon([(x, y), (x + 1, y), (x + 1, y + 1), (x, y + 1)]).centroid)
                           for x, y in zip(xs.ravel(), ys.ravel())])
        if inside.sum() < 10:
            continue
        assert grey[ys.ravel()[inside], xs.ravel()[inside]].mean() > 0.9  # and it is drawn there, filled
        checked += 1
    assert checked >= 20
