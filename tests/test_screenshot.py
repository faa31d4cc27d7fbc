"""Screenshots of the real web client, checked by their pixels (headless Chromium, marked browser)."""

import os
import subprocess
import sys
import time

import numpy as np
import pytest

from dapf.cli import main
from dapf.world import to_scene

from .conftest import ROOT, STATIC, served_in_browser
from .pixels import colour_mask, distance_to_polyline, pixels, shot

pytestmark = pytest.mark.browser
W, H = 900, 640


@pytest.fixture(scope="module")
def tab():
    with served_in_browser("wall_gap", W, H) as (app, page, session):
        yield page, session, app.tab_of(session)


def projected_path(session, view, key):
    from .pixels import project_to_pixels

    pts = view.path_points(key, session.last_plans[key].path)
    # Densify so that checks along the path sample it every few pixels.
    dense = np.concatenate([np.linspace(p, q, 30, endpoint=False) for p, q in zip(pts[:-1], pts[1:])] + [pts[-1:]])
    return project_to_pixels(view.client.camera, dense, W, H)


def assert_path_drawn(img, session, view, key, rgb):
    mask = colour_mask(img, rgb)
    ys, xs = np.nonzero(mask)
    assert len(xs) > 50, f"{key}: hardly any pixels of its colour on screen"
    poly = projected_path(session, view, key)
    assert np.isfinite(poly).all()
    # Where its colour is, the path is (tone mapping blurs edges: a few pixels of slack) ...
    near = distance_to_polyline(np.column_stack([xs, ys]).astype(float), poly) < 10
    assert near.mean() > 0.9, f"{key}: only {near.mean():.0%} of its pixels lie on the projected path"
    # ... and along the projected path its colour is found (a few samples may be hidden).
    samples = poly[:: max(1, len(poly) // 60)]
    found = [mask[max(0, int(y) - 5): int(y) + 6, max(0, int(x) - 5): int(x) + 6].any() for x, y in samples]
    assert np.mean(found) > 0.8, f"{key}: its colour is missing along {1 - np.mean(found):.0%} of the projected path"
    return poly


def test_surface_and_each_path_are_where_they_should_be(tab):
    from dapf.style import COLORS

    from .pixels import project_to_pixels

    page, session, view = tab
    surface = shot(page, session, view, ["surface"])
    cam = view.client.camera
    b = session.scenario.bounds
    scale = 10.0 / max(b[2] - b[0], b[3] - b[1])
    w, h = (b[2] - b[0]) * scale, (b[3] - b[1]) * scale
    box = np.array([[x, y, z] for x in (0, w) for y in (0, h) for z in (0, 2.0)])  # the surface's 3D box
    corners = project_to_pixels(cam, box, W, H)
    x0, x1 = int(corners[:, 0].min()), int(corners[:, 0].max())
    y0, y1 = int(corners[:, 1].min()), int(corners[:, 1].max())
    colourful = (surface.max(axis=2) - surface.min(axis=2)) > 40
    assert colourful[max(y0, 0): y1, max(x0, 0): x1].mean() > 0.4  # the surface fills the projected bounds
    # Nothing of it lies left of them (below the legend overlay, above the axes gizmo).
    assert colourful[220: H - 90, : max(0, x0 - 20)].mean() < 0.01
    assert colour_mask(surface, COLORS["dapf"]).sum() < 30  # path colours are absent with their layers off
    # The colour ramp runs the right way: low potential (purple-blue) at the goal, high (yellow) at the start.
    sx, sy = project_to_pixels(cam, np.append(to_scene(session.scenario.bounds, session.scenario.start)[0], 1.0), W, H)[0]
    gx, gy = project_to_pixels(cam, np.append(to_scene(session.scenario.bounds, session.scenario.goal)[0], 1.0), W, H)[0]

    def around(x, y):
        patch = surface[int(y) - 25: int(y) + 26, int(x) - 25: int(x) + 26].reshape(-1, 3)
        return patch[(patch.max(axis=1) - patch.min(axis=1)) > 40].mean(axis=0)  # the surface's pixels only

    r, g, bl = around(gx, gy)
    assert bl > g, f"goal neighbourhood should be purple-blue, got {(r, g, bl)}"
    r, g, bl = around(sx, sy)
    assert g > bl and r > bl, f"start neighbourhood should be yellow-green, got {(r, g, bl)}"

    vg = shot(page, session, view, ["vg"])
    poly = assert_path_drawn(vg, session, view, "vg", COLORS["vg"])
    start, goal = poly[0], poly[-1]
    ys, xs = np.nonzero(colour_mask(vg, COLORS["vg"]))
    inside = (xs >= min(start[0], goal[0]) - 10) & (xs <= max(start[0], goal[0]) + 10)
    assert inside.mean() > 0.9  # the VG path's pixels lie between start and goal

    raw = shot(page, session, view, ["surface", "dapf"])
    assert_path_drawn(raw, session, view, "dapf", COLORS["dapf"])
    pruned = shot(page, session, view, ["pruned"])
    assert_path_drawn(pruned, session, view, "pruned", COLORS["pruned"])


def test_moving_the_goal_in_the_gui_changes_the_next_screenshot(tab):
    from dapf.style import COLORS

    page, session, view = tab
    before = shot(page, session, view, ["vg"])
    old_goal = session.scenario.goal
    new_goal = (old_goal[0], old_goal[1] - 150.0)
    # Open the panel's Edit folder and type the new y into its "Goal (x, y)" field, as a person would.
    from dapf.screenshot import decorate


    decorate(page, session, view, panel=True)  # the figure shots hid the panel
    page.get_by_text("Edit", exact=True).click()
    page.locator("text=Goal (x, y)").wait_for(state="visible")
    page.evaluate("""(y) => {
        for (const el of document.querySelectorAll('input')) {
            let p = el.parentElement;
            for (let i = 0; i < 6 && p; i++, p = p.parentElement) {
                if (p.textContent.includes('Goal (x, y)') && !p.textContent.includes('Start (x, y)')) {
                    el.setAttribute('data-dapf', 'goal-' + (el.value === String(y) ? 'y' : 'x')); break;
                }
            }
        }
        return 0;
    }""", int(old_goal[1]))
    field = page.locator("[data-dapf=goal-y]")
    field.fill(str(int(new_goal[1])))
    field.press("Enter")
    deadline = time.time() + 30
    while session.scenario.goal != new_goal and time.time() < deadline:
        time.sleep(0.1)
    assert session.scenario.goal == new_goal
    after = shot(page, session, view, ["vg"])
    assert session.last_plans.vg.path[-1].tolist() == list(new_goal)
    assert_path_drawn(after, session, view, "vg", COLORS["vg"])
    changed = colour_mask(before, COLORS["vg"]) != colour_mask(after, COLORS["vg"])
    assert changed.sum() > 200


def processes_with(tag: bytes) -> int:
    """Live processes whose command line holds `tag` (a browser of one run, by DAPF_BROWSER_TAG)."""
    count = 0
    for pid in os.listdir("/proc"):
        if pid.isdigit():
            try:
                with open(f"/proc/{pid}/cmdline", "rb") as f:
                    count += tag in f.read()
            except OSError:
                pass
    return count


def test_dapf_shot_writes_two_different_pngs_and_leaves_nothing_running(tmp_path):
    from dapf.browser import browser_problem

    if browser_problem():
        pytest.skip(f"BROWSER TESTS SKIPPED: {browser_problem()}")
    # The tag marks a run's browser process: seen while it runs, gone once it is closed (in its own
    # process: this one already drives a browser for the module's tab).
    probe = f"probe-{os.getpid()}-{time.time_ns()}"
    code = ("import sys\nfrom dapf.browser import Browser\nfrom tests.test_screenshot import processes_with\n"
            f"with Browser():\n    print(processes_with({f'--dapf-tag={probe}'.encode()!r}))\n")
    seen = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, cwd=ROOT,
                          env={**os.environ, "DAPF_BROWSER_TAG": probe})
    assert seen.returncode == 0 and int(seen.stdout.split()[-1]) >= 1, seen.stderr
    assert processes_with(f"--dapf-tag={probe}".encode()) == 0
    tag = f"shot-test-{os.getpid()}-{time.time_ns()}"
    out = tmp_path / "{name}.png"
    # As a user runs it: its own process (and its own Playwright, apart from this module's tab).
    done = subprocess.run([sys.executable, "-m", "dapf", "shot", str(STATIC / "u_trap.json"),
                           str(STATIC / "maze.json"), "-o", str(out), "--width", "640", "--height", "420"],
                          capture_output=True, text=True, timeout=300, cwd=ROOT,
                          env={**os.environ, "DAPF_BROWSER_TAG": tag})
    assert done.returncode == 0, done.stderr
    a, b = pixels((tmp_path / "u_trap.png").read_bytes()), pixels((tmp_path / "maze.png").read_bytes())
    assert a.shape == b.shape == (420, 640, 3)
    assert (np.abs(a - b).sum(axis=2) > 30).mean() > 0.05
    for img in (a, b):
        assert ((img.max(axis=2) - img.min(axis=2)) > 60).mean() > 0.05  # colour, not a blank page
    assert processes_with(f"--dapf-tag={tag}".encode()) == 0  # its browser is gone
    assert done.stdout.splitlines() == [str(tmp_path / "u_trap.png"), str(tmp_path / "maze.png")]  # nothing else
    assert "[2/2] maze" in done.stderr  # progress, one line per shot


def test_dapf_shot_bad_input_is_one_line(tmp_path, capsys):
    assert main(["shot", str(STATIC / "u_trap.json"), "-o", str(tmp_path / "x.png"), "--camera", "fisheye"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "fisheye" in err


def test_a_gif_holds_its_last_frame_and_does_not_band(tmp_path):
    """write_animation: the last frame stays `hold` seconds; a smooth ramp (the surface) comes
    back without bands (locally averaged, within a few levels of the original), while the
    fixed colours (a path) come back exactly."""
    import io

    import numpy as np
    from PIL import Image, ImageSequence

    from dapf.screenshot import write_animation
    from dapf.style import COLORS
    from dapf.viridis import VIRIDIS

    h, w = 120, 400
    ramp = np.linspace(0, 255, w)  # viridis across the width, between its table's entries
    lo = np.floor(ramp).astype(int)
    frac = (ramp - lo)[:, None]
    row = VIRIDIS[lo] * (1 - frac) + VIRIDIS[np.minimum(lo + 1, 255)] * frac
    pngs, originals = [], []
    for k in range(4):
        img = np.repeat(row[None], h, axis=0) * (0.85 + 0.05 * k)  # shaded a little differently per frame
        img[50:56, 20 + 40 * k: 140 + 40 * k] = COLORS["tight"]
        img = img.clip(0, 255).astype(np.uint8)
        originals.append(img.astype(float))
        buf = io.BytesIO()
        Image.fromarray(img).save(buf, format="PNG")
        pngs.append(buf.getvalue())
    out = tmp_path / "a.gif"
    write_animation(pngs, out, fps=5, hold=2.5)
    gif = Image.open(out)
    durations, frames = [], []
    for frame in ImageSequence.Iterator(gif):
        durations.append(frame.info["duration"])
        frames.append(np.asarray(frame.convert("RGB")).astype(float))
    assert durations == [200, 200, 200, 2500]

    def box(a, r=4):  # the mean over (2r+1)^2 pixels: what the eye sees of dither
        c = np.cumsum(np.cumsum(np.pad(a, ((r + 1, r), (r + 1, r), (0, 0)), mode="edge"), 0), 1)
        n = 2 * r + 1
        return (c[n:, n:] - c[:-n, n:] - c[n:, :-n] + c[:-n, :-n]) / n**2

    for got, want in zip(frames, originals):
        sheet = np.r_[0:40, 70:h]  # rows of the ramp alone
        assert np.abs(box(got[sheet]) - box(want[sheet]))[5:-5, 5:-5].max() < 4.0
        line = np.all(want == COLORS["tight"], axis=2)
        assert np.array_equal(got[line], want[line])
