"""Drawing and reshaping on the real client (headless Chromium): clicks land where they point."""

import time

import numpy as np
import pytest
from shapely.geometry import Polygon

from dapf.camera import PANEL_PIXELS
from dapf.screenshot import settled_screenshot, wait_planned
from dapf.style import OBSTACLE_COLOR, SELECTED_COLOR

from .conftest import assert_path_valid, served_in_browser
from .pixels import colour_mask, pixels, project_to_pixels

pytestmark = pytest.mark.browser
W, H = 1100, 700


def wait_for(condition, timeout=60.0):
    deadline = time.time() + timeout
    while time.time() < deadline:
        if condition():
            return True
        time.sleep(0.05)
    return False


@pytest.fixture(scope="module")
def empty_plan_view():
    """The u_trap tab with its obstacles cleared, seen from above (everything on the ground)."""
    with served_in_browser("u_trap", W, H) as (app, page, session):
        view = app.tab_of(session)
        assert session.clear_obstacles()
        reports = []  # the cameras the client reports (the server's handle shows what it sent before that)
        view.client.camera.on_update(lambda cam: reports.append(looking_down(view)))
        view.frame("plan")
        assert wait_for(lambda: reports and reports[-1], 120), "the client never reported the plan view"
        wait_planned(session)
        settled_screenshot(page)
        yield app, page, session, view


def looking_down(view):
    """The client's camera (as it last reported it) looks straight down: the plan view."""
    cam = view.client.camera
    d = np.asarray(cam.look_at, float) - np.asarray(cam.position, float)
    return bool(np.linalg.norm(d[:2]) < 0.01 * abs(d[2]))  # the plan preset tilts a hair (its up vector)


def shows_current(session):
    """The tab shows the plan of the scenario as it is now (the edit's re-plan has been drawn)."""
    with session._lock:
        return session.shown_scenario == session.scenario and session.shown_serial == session.serial


def pixel_of(view, xy, z=0.0):
    """Where the scenario point `xy` at scene height `z` is on the page."""
    p = view.scene.scene_xyz(np.array([[xy[0], xy[1], z]]))
    return project_to_pixels(view.client.camera, p, W, H)[0]


def on_canvas(page, u, v):
    """The page point (u, v) reaches the 3D canvas (no panel or overview over it)."""
    return page.evaluate("([x, y]) => document.elementFromPoint(x, y).tagName", [float(u), float(v)]) == "CANVAS"


def obstacle_mask(img):
    """The obstacles' pixels (grey, or the selected one's colour) on the canvas beside the panel."""
    grey = np.abs(img - np.array(OBSTACLE_COLOR)).max(axis=2) < 30
    return (grey | colour_mask(img, SELECTED_COLOR))[:, : W - PANEL_PIXELS]


def test_a_u_drawn_with_the_wall_tool_traps_the_classic_field(empty_plan_view):
    app, page, session, view = empty_plan_view
    assert session.set_tool("wall")
    corners = [(250.0, 560.0), (470.0, 560.0), (470.0, 190.0), (250.0, 190.0)]  # a cup open to the start's side
    for k, corner in enumerate(corners):
        u, v = pixel_of(view, corner)
        # While a tool is active the floating overview is folded away: every corner is on the canvas.
        assert wait_for(lambda u=u, v=v: on_canvas(page, u, v)), f"corner {k + 1} is under the overview or panel"
        page.mouse.click(float(u), float(v))
        assert wait_for(lambda k=k: len(session.points) == k + 1), f"click {k + 1} placed no corner"
        placed = np.array(session.points[-1])
        assert np.hypot(*(placed - corner)) < 0.01 * session.scenario.width  # the ground point under the pointer
    page.get_by_text("Edit", exact=True).click()  # the panel's Edit folder, where Finish is
    page.get_by_role("button", name="Finish").click()
    assert wait_for(lambda: len(session.scenario.obstacles) == 1), "Finish added no wall"
    assert wait_for(lambda: shows_current(session), 120), "the wall was never planned"
    plans = session.last_plans
    assert_path_valid(session.scenario, plans.tight.path)
    assert not plans.classic.found  # stuck in the cup
    wall = Polygon(session.scenario.obstacles[0])
    assert wall.is_valid and wall.contains(Polygon(wall.exterior).representative_point())
    session.set_tool(None)


def test_dragging_a_vertex_replans_and_undo_restores_the_picture(empty_plan_view):
    app, page, session, view = empty_plan_view
    assert session.scenario.obstacles, "needs the wall of the test before"
    session.select(0)
    wait_planned(session)
    before_scene, before_img = session.scenario, obstacle_mask(pixels(settled_screenshot(page)))
    replans = session.replans
    handles = view.scene.edit.vertex_handles
    px = project_to_pixels(view.client.camera, np.array([h.position for h in handles]), W, H)
    centre = pixel_of(view, Polygon(session.scenario.obstacles[0]).centroid.coords[0])
    away = [40 * (p - centre) / np.linalg.norm(p - centre) for p in px]  # outwards: the wall stays simple
    shown = [k for k, (u, v) in enumerate(px) if on_canvas(page, u, v) and on_canvas(page, *(px[k] + away[k]))]
    assert shown, "no vertex handle of the wall is on the canvas"
    k = shown[0]
    (u, v), (du, dv) = px[k], away[k]
    old = np.array(session.scenario.obstacles[0][k])
    page.mouse.move(float(u), float(v))
    page.mouse.down()
    for step in range(1, 9):
        page.mouse.move(float(u + du * step / 8), float(v + dv * step / 8))
    page.mouse.up()
    assert wait_for(lambda: session.scenario.obstacles[0][k] != tuple(old)), "the vertex did not follow"
    assert wait_for(lambda: session.vertex_drag is None), "the drag never ended"
    assert wait_for(lambda: shows_current(session), 120), "the drag was never planned"
    assert session.error is None and session.replans > replans and session.shown_scenario == session.scenario
    moved = np.array(session.scenario.obstacles[0][k])
    mu, mv = pixel_of(view, moved)
    assert np.hypot(mu - (u + du), mv - (v + dv)) < 6  # where the pointer let go (ground vs top: a few pixels)
    dragged_img = obstacle_mask(pixels(settled_screenshot(page)))
    moved = tuple(float(c) for c in moved)
    page.mouse.click(5, H - 5)  # the canvas has the focus for the hotkey
    page.keyboard.press("Control+z")
    assert wait_for(lambda: session.scenario == before_scene), "Ctrl+Z did not undo the drag"
    assert wait_for(lambda: shows_current(session), 120), "the undone state was never planned"
    undone_img = obstacle_mask(pixels(settled_screenshot(page)))

    def changed(a, b):
        return int((a ^ b).sum())

    assert changed(before_img, dragged_img) > 200  # the drag changed the picture ...
    assert changed(before_img, undone_img) < 0.1 * changed(before_img, dragged_img)  # ... undo put it back
    page.keyboard.press("Control+Shift+z")
    assert wait_for(lambda: session.scenario.obstacles[0][k] == tuple(moved)), "Ctrl+Shift+Z did not redo the drag"


def test_a_rectangle_dragged_in_the_plan_view_lands_where_it_was_dragged(empty_plan_view):
    app, page, session, view = empty_plan_view
    assert looking_down(view)
    assert session.set_tool("rectangle")
    # The overview folds away in the same message stream that turns the box gesture on: once it
    # is gone from under (170, 200), the client takes a drag as a box.
    assert wait_for(lambda: on_canvas(page, 170, 200)), "the overview never folded away"
    count = len(session.scenario.obstacles)
    a, b = pixel_of(view, (560.0, 640.0)), pixel_of(view, (700.0, 520.0))
    page.mouse.move(float(a[0]), float(a[1]))
    page.mouse.down()
    for t in np.linspace(0, 1, 12)[1:]:
        page.mouse.move(float(a[0] + t * (b[0] - a[0])), float(a[1] + t * (b[1] - a[1])))
    page.mouse.up()
    assert wait_for(lambda: len(session.scenario.obstacles) == count + 1), "the box added nothing"
    ring = np.array(session.scenario.obstacles[-1])
    corners = np.array([pixel_of(view, p) for p in ring])
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    assert np.abs(corners.min(axis=0) - lo).max() < 3 and np.abs(corners.max(axis=0) - hi).max() < 3
    session.set_tool(None)
