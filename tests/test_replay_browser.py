"""The replay in the real web client (headless Chromium, marked browser): the step slider tints
one cell per step, and `dapf shot --replay` records an animation that ends on the raw path."""

import io
import subprocess
import sys
import time

import numpy as np
import pytest

from dapf.style import COLORS, DESCENT_TINTS

from .conftest import ROOT, STATIC, served_in_browser
from .pixels import colour_mask, distance_to_polyline, pixels

pytestmark = pytest.mark.browser
W, H = 900, 640
TINT_HUE_TOLERANCE = 6.0  # orange (41 degrees) stays clear of viridis's yellow end (54)


@pytest.fixture(scope="module")
def replaying():
    with served_in_browser("u_trap", W, H) as (app, page, session):
        view = app.tab_of(session)
        view.scene.show_handles(False)
        view.scene.camera.panel_pixels = view.scene.camera.overview_pixels = 0
        view.show_layers(["surface"])
        view.frame("plan")
        from dapf.screenshot import wait_planned


        wait_planned(session)
        assert session.replay()
        view.replay_clock.pause()
        yield page, session, view


def shown_at(page, view, done):
    """A settled screenshot of the replay after `done` steps (waits for the step's marker)."""
    from dapf.screenshot import decorate, settled_screenshot


    view.replay_clock.seek(done)
    decorate(page, session_of[id(view)], view, panel=False)
    page.wait_for_selector(f"[data-dapf-replay='{done}']", state="attached", timeout=90_000)
    img = pixels(settled_screenshot(page, interval=0.0))
    x, y, w, h = page.evaluate("() => { const r = document.getElementById('dapf-overlay').getBoundingClientRect();"
                               " return [r.x, r.y, r.width, r.height]; }")
    img[int(y): int(y + h) + 2, int(x): int(x + w) + 2] = 255  # the legend is not the scene
    return img


session_of = {}  # view -> its session (filled by the tests from the fixture)


def test_the_step_slider_tints_one_cell_per_step(replaying):
    from .pixels import project_to_pixels

    page, session, view = replaying
    session_of[id(view)] = session
    trace = view.timeline.traces["start"]
    early, late = 150, 600
    assert late < trace.steps
    tint = {k: colour_mask(shown_at(page, view, k), DESCENT_TINTS["start"], TINT_HUE_TOLERANCE).sum() for k in (early, late)}
    # One cell's area on screen: two nodes a cell apart, projected.
    a, b = trace.points(np.array([[40, 40], [41, 40]]))
    ends = view.scene.surface_xyz(np.array([a, b]), 0.0)
    cell = float(np.linalg.norm(np.diff(project_to_pixels(view.client.camera, ends, W, H), axis=0)))
    expected = (late - early) * (0.95 * cell) ** 2
    change = tint[late] - tint[early]
    assert 0.6 * expected < change < 1.4 * expected, f"{change} tinted pixels for {late - early} steps ({expected:.0f} expected)"
    # The slider moves with the replay, and back: fewer cells again.
    assert int(view.panel.replay_slider.value) == late
    assert colour_mask(shown_at(page, view, early), DESCENT_TINTS["start"], TINT_HUE_TOLERANCE).sum() < tint[late]


def test_the_last_frame_shows_the_raw_path(replaying):
    from .pixels import project_to_pixels

    page, session, view = replaying
    session_of[id(view)] = session
    view.show_layers(["surface", "dapf"])
    img = shown_at(page, view, view.timeline.total)
    assert view.frame_shown.final
    raw = session.last_plans.dapf.path
    pts = view.path_points("dapf", raw)
    poly = project_to_pixels(view.client.camera, pts, W, H)
    mask = colour_mask(img, COLORS["dapf"])
    ys, xs = np.nonzero(mask)
    assert len(xs) > 100, "hardly any of the raw path's colour on screen"
    near = distance_to_polyline(np.column_stack([xs, ys]).astype(float), poly) < 10
    assert near.mean() > 0.85, f"only {near.mean():.0%} of the raw path's colour lies on its projection"


def test_dapf_shot_replay_writes_the_frames_asked_for(tmp_path):
    from PIL import Image, ImageSequence

    from dapf.browser import browser_problem

    if browser_problem():
        pytest.skip(f"BROWSER TESTS SKIPPED: {browser_problem()}")
    out = tmp_path / "u_trap.gif"
    done = subprocess.run([sys.executable, "-m", "dapf", "shot", str(STATIC / "u_trap.json"), "--replay", "--frames", "20",
                           "--fps", "5", "-o", str(out), "--width", "900", "--height", "520"],
                          capture_output=True, text=True, timeout=600, cwd=ROOT)
    assert done.returncode == 0, done.stderr
    assert done.stdout.splitlines() == [str(out)]
    gif = Image.open(io.BytesIO(out.read_bytes()))
    frames = [np.asarray(f.convert("RGB")).astype(int) for f in ImageSequence.Iterator(gif)]
    assert len(frames) == 20 and frames[0].shape == (520, 900, 3)
    assert gif.info.get("duration") == 200
    changed = [(np.abs(a - b).sum(axis=2) > 30).mean() > 1e-4 for a, b in zip(frames[:-1], frames[1:])]
    assert sum(changed) >= 15, f"only {sum(changed)} of 19 frames differ from the one before"
    # The tint grows over the descent: more of it in the middle than at the start.
    tint = [colour_mask(f, DESCENT_TINTS["start"], TINT_HUE_TOLERANCE).sum() for f in frames]
    assert tint[8] > tint[1] + 50
    # The last frame is the end: the raw path's colour is on screen.
    assert colour_mask(frames[-1], COLORS["dapf"]).sum() > 100


def test_the_graph_layer_draws_the_searched_edges_where_they_are(replaying):
    from dapf.screenshot import decorate, settled_screenshot
    from dapf.style import GRAPH_COLOR

    from .pixels import project_to_pixels

    page, session, view = replaying
    view.end_replay()
    view.show_layers(["graph"])  # on white: the viridis sheet has blues of the same hue
    layer = view.scene.graph_layer
    assert layer is not None and len(layer.edges) >= 5
    decorate(page, session, view, panel=False)
    x, y, w, h = page.evaluate("() => { const r = document.getElementById('dapf-overlay').getBoundingClientRect();"
                               " return [r.x, r.y, r.width, r.height]; }")
    deadline = time.time() + 90
    while True:  # the layer's nodes reach the page some frames after they are sent: wait for them
        img = pixels(settled_screenshot(page))
        img[int(y): int(y + h) + 2, int(x): int(x + w) + 2] = 255
        ys, xs = np.nonzero(colour_mask(img, GRAPH_COLOR))
        if len(xs) > 100 or time.time() > deadline:
            break
    assert len(xs) > 100, "the graph layer never reached the screen"
    here = np.column_stack([xs, ys]).astype(float)
    near = np.full(len(here), np.inf)
    for a, b in layer.edges:
        ends = view.scene.surface_xyz(np.array([a, b]), 0.2)
        near = np.minimum(near, distance_to_polyline(here, project_to_pixels(view.client.camera, ends, W, H)))
    ellipse = project_to_pixels(view.client.camera, view.scene.surface_xyz(layer.ellipse(), 0.2), W, H)
    near = np.minimum(near, distance_to_polyline(here, ellipse))
    assert (near < 8).mean() > 0.85, f"only {(near < 8).mean():.0%} of the graph's colour lies on its edges or ellipse"


def test_the_replay_follows_the_view_and_the_layers(replaying):
    from dapf.layers.replay import CELL_LIFT

    page, session, view = replaying
    view.show_layers(["surface"])
    if view.timeline is None:
        assert session.replay()
    view.replay_clock.pause()
    view.replay_clock.seek(700)
    flat = view.replay_layer.cells["start"][:, 2].copy()
    assert np.allclose(flat, CELL_LIFT, atol=1e-3)  # the plan view: on the ground
    view.frame("oblique")
    raised = view.replay_layer.cells["start"][:, 2]
    assert raised.max() > 0.5 and view.frame_shown.done == 700  # on the sheet now, the same step
    assert sum(n for _, n, _ in view.replay_layer.blocks["start"]) == 700
    view.show_layers(["surface"])
    view.replay_clock.seek(view.timeline.traces["start"].steps)  # the start's descent has arrived
    assert "raw-start" not in view.replay_layer.lines  # its layer is off: no raw path
    view.show_layers(["surface", "dapf"])
    assert "raw-start" in view.replay_layer.lines
