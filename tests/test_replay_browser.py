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
        view.scene.camera.keep_clear(0)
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


def test_the_replays_labels_overlap_neither_each_other_nor_a_marker(replaying):
    """Both descents done, every minimum and rim is marked (the start's and the goal's spill at
    or beside one node): in the plan view and the oblique one, the label boxes projected with the
    camera the client reports overlap no other label (start's and goal's too) nor any marker."""
    from dapf.labels import box_distance, boxes_overlap, label_size
    from dapf.layers.replay import ENDPOINT_LABEL_SCALE

    from .pixels import project_to_pixels

    page, session, view = replaying
    session_of[id(view)] = session
    view.show_layers(["surface"])
    layer = view.replay_layer
    done = sum(trace.steps for trace in view.timeline.traces.values())
    try:
        for camera in ("plan", "oblique"):
            view.frame(camera)
            shown_at(page, view, done)
            sent = np.asarray(view.scene.camera.view.position)
            deadline = time.time() + 60
            while not np.allclose(view.client.camera.position, sent, atol=1e-3) and time.time() < deadline:
                time.sleep(0.05)
            cam = view.client.camera
            marks = dict(layer.marks)
            assert len(marks) >= 4, sorted(marks)  # minimum and spill of both descents
            boxes, markers = [], []
            for key, (sphere, label) in marks.items():
                (cx, cy), = project_to_pixels(cam, np.array([label.position]), W, H)
                w, h = label_size(layer.label_of[key][0], layer.label_scale)
                boxes.append((cx - w / 2, cy - h / 2, cx + w / 2, cy + h / 2))
                markers.append(sphere.position)
            for which, sphere in view.scene.markers.spheres.items():
                markers.append(sphere.position)
                (tx, ty), = project_to_pixels(cam, np.array([view.scene.markers.parts[which][1].position]), W, H)
                w, h = label_size(which, ENDPOINT_LABEL_SCALE)
                boxes.append((tx - w / 2, ty - h, tx + w / 2, ty))
            for i, a in enumerate(boxes):
                for b in boxes[i + 1:]:
                    assert not boxes_overlap(a, b), f"{camera}: labels at {a} and {b} overlap"
            for (mx, my) in project_to_pixels(cam, np.array(markers), W, H):
                for box in boxes:
                    assert box_distance(box, (mx, my)) > 5, f"{camera}: a label {box} covers the marker at {(mx, my)}"
    finally:
        view.frame("plan")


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
    frames, durations = [], []
    for f in ImageSequence.Iterator(gif):
        frames.append(np.asarray(f.convert("RGB")).astype(int))
        durations.append(f.info["duration"])
    assert len(frames) == 20 and frames[0].shape == (520, 900, 3)
    assert durations == [200] * 19 + [2000]  # the last frame held 2 s (--hold's default) before the loop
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


def test_the_classic_walk_is_drawn_step_by_step_to_where_it_is_stuck(replaying):
    """With the classic layer shown the replay starts with the classic field's walk: after k
    steps its line is the walk's first k + 1 points on screen (none of the rest), then the
    point where it stopped is marked "stuck: no lower neighbour"."""
    from .pixels import project_to_pixels

    page, session, view = replaying
    session_of[id(view)] = session
    view.end_replay()
    view.show_layers(["classic"])  # on white: the viridis sheet has the classic path's yellow
    assert session.replay()
    view.replay_clock.pause()
    walk = view.timeline.classic_walk
    steps = len(walk) - 1
    assert view.timeline.phases[0] == ("classic", steps) and steps >= 10
    x, y = session.last_plans.classic.stats["stuck_at"]
    np.testing.assert_allclose(walk[-1], (x, y))
    counts = []
    for k in (steps // 3, steps):
        img = shown_at(page, view, k)
        frame = view.frame_shown
        assert frame.phase == "classic" and frame.classic_steps == k + 1
        np.testing.assert_array_equal(view.replay_layer.lines["classic"][0], walk[: k + 1])
        mask = colour_mask(img, COLORS["classic"])
        mask[-90:, :90] = False  # the axes' gizmo has a yellow centre
        ys, xs = np.nonzero(mask)
        here = np.column_stack([xs, ys]).astype(float)
        drawn = project_to_pixels(view.client.camera, view.path_points("classic", walk[: k + 1]), W, H)
        near = distance_to_polyline(here, drawn) < 8
        assert len(xs) > 30 and near.mean() > 0.85, f"step {k}: {near.mean():.0%} of the yellow lies on the walk so far"
        if k < steps:  # the walk's last stretch is not drawn yet
            rest = project_to_pixels(view.client.camera, view.path_points("classic", walk[k + 3:]), W, H)
            far = distance_to_polyline(here, rest) > 8 + distance_to_polyline(here, drawn)
            assert far.mean() > 0.5 or len(walk) - k < 6
            assert not view.replay_layer.stuck and view.replay_layer.walker is not None
        counts.append(len(xs))
    assert counts[1] > counts[0]
    assert view.replay_layer.stuck and view.replay_layer.walker is None
    assert "no lower neighbour" in view.frame_shown.text
    assert view.replay_layer.stuck[1].text == "stuck: no lower neighbour"
    view.replay_clock.seek(steps + 1)  # then DAPF descends the same field, the walk staying drawn
    assert view.frame_shown.phase == "start" and "classic" in view.replay_layer.lines
    view.end_replay()


def test_end_jumps_to_the_end_and_a_show_preset_ticks_its_layers(replaying):
    """Clicked on the real panel: *End* shows the replay's last frame (the replay stays open),
    *Close the replay* ends it, and a Show preset shows its layers with their boxes ticked."""
    from dapf.panel import preset_layers

    page, session, view = replaying
    page.evaluate("() => document.body.classList.remove('dapf-hide-panel')")  # a shot's fixture hid the panel
    view.show_layers(["surface", "dapf"])
    if view.timeline is None:
        assert session.replay()
    view.replay_clock.seek(5)
    deadline = time.time() + 60
    page.get_by_role("button", name="End", exact=True).click()
    while not (view.frame_shown is not None and view.frame_shown.done == view.timeline.total) and time.time() < deadline:
        time.sleep(0.05)
    assert view.frame_shown.final and view.timeline is not None and not view.replay_clock.playing
    page.get_by_role("button", name="Close the replay", exact=True).click()
    while view.timeline is not None and time.time() < deadline:
        time.sleep(0.05)
    assert view.timeline is None
    page.get_by_text("Layers", exact=True).click()  # open the folder
    page.get_by_role("button", name="classic vs DAPF", exact=True).click()
    want = set(preset_layers("classic vs DAPF"))
    while view.scene.layers != want and time.time() < deadline:
        time.sleep(0.05)
    assert view.scene.layers == want and set(view.panel.visible_layers()) == want
