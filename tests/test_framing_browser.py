"""Camera framing in the real web client (headless Chromium, marked browser): at any device pixel
ratio, page size and text size, the start, the goal and every obstacle land in the part of the
canvas that the control panel, the floating overview and the lesson caption leave free."""

import os
import time
from pathlib import Path

import numpy as np
import pytest

from dapf.lesson import load_lesson
from dapf.style import FLAT_OBSTACLE_TOP, GOAL_COLOR, OBSTACLE_TOP, START_COLOR
from dapf.world import to_scene

from .conftest import require_browser, until
from .pixels import colour_mask, pixels, project_to_pixels

pytestmark = pytest.mark.browser
SHOTS = os.environ.get("DAPF_FRAMING_SHOTS")  # a directory: keep each case's screenshot there (before/after pictures)

# (CSS width, height, the screen's device pixel ratio, viser's rendering ratio, presentation mode)
CASES = {
    "retina": (1280, 800, 2.0, 2.0, False),      # a Retina laptop: viser reports twice the CSS pixels
    "retina-presenting": (1280, 800, 2.0, 2.0, True),
    "slow-gpu": (1280, 800, 1.0, 0.75, True),    # viser lowered its ratio ('Setting DPR to 0.75')
    "projector": (1920, 1080, 1.0, 1.0, True),
    "laptop": (1280, 800, 1.0, 1.0, False),
}

# Each floating window over the canvas, told apart by what it holds.
COVERS_JS = """() => {
  const rect = (el) => { const r = el.getBoundingClientRect(); return [r.left, r.top, r.right, r.bottom]; };
  const canvas = document.querySelector('canvas[data-engine]');
  const out = {canvas: rect(canvas), backing: [canvas.width, canvas.height], covers: {}};
  for (const win of document.querySelectorAll('[data-floating-window]')) {
    const r = win.getBoundingClientRect();
    if (r.width < 1 || r.height < 1 || getComputedStyle(win).visibility === 'hidden') continue;
    const name = win.querySelector('[data-dapf-caption]') ? 'caption'
      : win.textContent.includes('Presentation') ? 'panel'
      : win.textContent.includes('obstacle') ? 'overview' : 'other';
    out.covers[name] = rect(win);
  }
  return out;
}"""



@pytest.fixture(scope="module")
def browser_and_lesson():
    from dapf.browser import Browser

    require_browser()
    browser = Browser()
    try:
        yield browser, load_lesson("potential-fields")
    finally:
        browser.close()


def scene_points(tab, session):
    """{name: (n, 3) scene points}: the start and goal markers, every obstacle's corners, top and
    bottom, and the ground's corners."""
    scenario = session.scenario
    top = FLAT_OBSTACLE_TOP if tab.scene.flat else OBSTACLE_TOP
    points = {w: np.array([tab.scene.markers.spheres[w].position], dtype=float) for w in ("start", "goal")}
    x0, y0, x1, y1 = scenario.bounds
    ground = to_scene(scenario.bounds, [(x0, y0), (x1, y0), (x1, y1), (x0, y1)])
    points["the ground"] = np.column_stack([ground, np.zeros(4)])
    for k, obstacle in enumerate(scenario.obstacles):
        xy = to_scene(scenario.bounds, np.asarray(obstacle, dtype=float))
        points[f"obstacle {k}"] = np.vstack([np.column_stack([xy, np.full(len(xy), z)]) for z in (0.0, top)])
    return points


def settled(page, timeout=120.0) -> bytes:
    """A CSS-pixel screenshot once two consecutive ones are identical."""
    deadline, last = time.time() + timeout, None
    while time.time() < deadline:
        png = page.screenshot(scale="css")
        if png == last:
            return png
        last = png
        time.sleep(0.4)
    raise AssertionError("the page never settled")


@pytest.mark.parametrize("case", list(CASES))
def test_the_scene_is_framed_in_the_free_part_of_the_canvas(browser_and_lesson, case):
    from dapf.browser import free_port
    from dapf.server import App

    browser, lesson = browser_and_lesson
    width, height, device_ratio, dpr, presenting = CASES[case]
    app = App(lesson.steps[0].scenario, port=free_port(), lesson=lesson)
    page = None
    try:
        page, session = browser.open(app, width, height, device_scale_factor=device_ratio, dpr=dpr)
        tab = app.tab_of(session)
        page.wait_for_selector(f"[data-dapf-caption='1 / {len(lesson.steps)}']", state="visible", timeout=120_000)
        # viser reports the canvas in its rendering pixels, not CSS pixels: the case is the one meant.
        until(lambda: tab.client.camera.image_width == round(width * dpr), what="the canvas size at the ratio")
        if presenting:
            tab.present(True)
            page.wait_for_function("w => [...document.querySelectorAll('[data-floating-window]')]"
                                   ".some(e => Math.abs(e.getBoundingClientRect().width - w) < 2)",
                                   arg=int(330 * 1.6), timeout=120_000)
        for preset in ("oblique", "plan", "fit"):
            tab.frame(preset)  # at once, in the layout last measured; framed again if the page's differs
            until(lambda: tab.scene.camera.settled, what="the page's layout measured")
            sent = tab.scene.camera._sent
            until(lambda sent=sent: np.allclose(tab.client.camera.position, sent, atol=1e-3), what=f"the {preset} camera")
            png = settled(page)
            if SHOTS:
                Path(SHOTS).mkdir(parents=True, exist_ok=True)
                Path(SHOTS, f"{case}-{preset}.png").write_bytes(png)
            layout = page.evaluate(COVERS_JS)
            x0, y0, x1, y1 = layout["canvas"]
            covers = layout["covers"]
            assert {"panel", "overview", "caption"} <= set(covers), covers
            assert covers["caption"][2] <= covers["panel"][0] + 1, f"{case}: the caption runs under the panel"
            cam = tab.client.camera
            img = pixels(png)
            for name, pts in scene_points(tab, session).items():
                px = project_to_pixels(cam, pts, x1 - x0, y1 - y0) + [x0, y0]
                assert np.isfinite(px).all(), (case, preset, name)
                inside = (px[:, 0] >= x0) & (px[:, 0] <= x1) & (px[:, 1] >= y0) & (px[:, 1] <= y1)
                assert inside.all(), f"{case} {preset}: {name} leaves the canvas at {px[~inside].round()}"
                for cover, (cx0, cy0, cx1, cy1) in covers.items():
                    under = (px[:, 0] > cx0) & (px[:, 0] < cx1) & (px[:, 1] > cy0) & (px[:, 1] < cy1)
                    assert not under.any(), f"{case} {preset}: {name} under the {cover} at {px[under].round()}"
                if name in ("start", "goal"):  # ... and its marker is drawn there, in the free part
                    x, y = px[0].astype(int) - [int(x0), int(y0)]
                    near = colour_mask(img, START_COLOR if name == "start" else GOAL_COLOR)[y - 10: y + 11, x - 10: x + 11]
                    assert near.sum() >= 5, f"{case} {preset}: no {name}-coloured pixels at {x, y}"
    finally:
        if page is not None:
            page.context.close()
        app.stop()
