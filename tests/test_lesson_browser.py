"""The bundled lesson in the real web client (headless Chromium, marked browser): Next advances it
through every step, and each step's caption, layers, camera and replay position reach the page."""


import numpy as np
import pytest

from dapf.guide import replay_position
from dapf.lesson import load_lesson
from dapf.style import CAMERA_PRESETS

from .conftest import require_browser, until

pytestmark = pytest.mark.browser
W, H = 1280, 800



@pytest.fixture(scope="module")
def lesson_tab():
    from dapf.browser import Browser, free_port
    from dapf.server import App

    require_browser()
    lesson = load_lesson("potential-fields")
    app = App(lesson.steps[0].scenario, port=free_port(), lesson=lesson)
    browser = Browser()
    try:
        page, session = browser.open(app, W, H)
        yield lesson, app, page, session
    finally:
        browser.close()
        app.stop()


def camera_direction(client):
    """The direction towards the camera as the client last reported it (unit vector)."""
    d = np.asarray(client.camera.position, dtype=float) - np.asarray(client.camera.look_at, dtype=float)
    return d / np.linalg.norm(d)


def test_next_walks_the_lesson_through_every_step_on_the_client(lesson_tab):
    lesson, app, page, session = lesson_tab
    guide, tab = app.guide_of(session), app.tab_of(session)
    seconds = []
    for k, step in enumerate(lesson.steps):
        if k:
            page.get_by_role("button", name="Next", exact=True).click()  # the lecturer's click
        until(lambda k=k: guide.applied == k, what=f"step {k + 1} applied")
        seconds.append((guide.sent_seconds, guide.seconds))
        # The caption, large on the canvas, with its step counter.
        box = page.wait_for_selector(f"[data-dapf-caption='{k + 1} / {len(lesson.steps)}']", state="visible",
                                     timeout=60_000)
        assert step.caption in box.inner_text()
        assert page.get_by_text(f"step {k + 1} of {len(lesson.steps)}").count() >= 1
        # The step's scenario and layers (the panel's boxes agree).
        assert session.scenario is step.scenario
        want = set(step.layers) if step.layers is not None else None
        if want is not None:
            assert tab.scene.layers == want and set(tab.panel.visible_layers()) == want
        # The camera the client reports looks from the step's preset.
        view_from = np.asarray(CAMERA_PRESETS[step.view].view_from, dtype=float)
        view_from /= np.linalg.norm(view_from)
        until(lambda v=view_from: float(camera_direction(tab.client) @ v) > 0.999, 60, f"step {k + 1}'s {step.view} camera")
        # The replay stands where the step says, and the page holds that frame's marker.
        if step.replay is not None:
            assert tab.timeline is not None and tab.frame_shown is not None
            done = replay_position(tab.timeline, step.replay)
            assert tab.frame_shown.done == done and tab.frame_shown.phase in (step.replay.phase, "done")
            page.wait_for_selector(f"[data-dapf-replay='{done}']", state="attached", timeout=60_000)
        else:
            assert tab.timeline is None
    assert guide.applied == len(lesson.steps) - 1
    presses = guide.presses
    page.get_by_role("button", name="Next", exact=True).click()  # past the end: it stays on the last step
    until(lambda: guide.presses == presses + 1, 30, "the press past the end")
    assert guide.wait(60) and guide.index == guide.applied == len(lesson.steps) - 1
    print("step change seconds, click to scene sent / to plan drawn:",
          ", ".join(f"{a:.2f}/{b:.2f}" for a, b in seconds))


def test_back_returns_and_leaving_keeps_the_scene_editable(lesson_tab):
    lesson, app, page, session = lesson_tab
    guide, tab = app.guide_of(session), app.tab_of(session)
    guide.go(1)
    until(lambda: guide.applied == 1, what="step 2")
    page.get_by_role("button", name="Back", exact=True).click()
    until(lambda: guide.applied == 0, what="back on step 1")
    assert session.scenario is lesson.steps[0].scenario
    guide.leave()
    until(lambda: tab.caption.shown is None, what="the caption gone")
    page.wait_for_selector("[data-dapf-caption]", state="detached", timeout=30_000)
    scenario = session.scenario
    assert session.add_obstacle((20.0, 20.0))  # the lesson's scene is an ordinary one now
    assert len(session.scenario.obstacles) == len(scenario.obstacles) + 1


def test_dapf_shot_lesson_step_writes_that_slide(tmp_path):
    """`--step K` renders the lesson's step K alone, to -o FILE.png or into -o DIR/ by number."""
    import io
    import subprocess
    import sys

    from PIL import Image

    from .conftest import ROOT

    for output, expected in ((str(tmp_path / "one.png"), tmp_path / "one.png"),
                             (str(tmp_path / "deck") + "/", tmp_path / "deck" / "potential-fields-05.png")):
        done = subprocess.run([sys.executable, "-m", "dapf", "shot", "--lesson", "potential-fields", "--step", "5",
                               "-o", output, "--width", "1000", "--height", "640"],
                              capture_output=True, text=True, timeout=600, cwd=ROOT)
        assert done.returncode == 0, done.stderr
        assert done.stdout.splitlines() == [str(expected)]
        img = Image.open(io.BytesIO(expected.read_bytes()))
        assert img.size == (1000, 640)
        assert "[5/8] u_trap (plan)" in done.stderr


def test_presentation_mode_keeps_the_stats_table_inside_the_panel(lesson_tab):
    """At 1280 x 800 with Presentation on, every column of the stats table (the ms last) lies
    inside the panel: nothing wraps off or is cut at its right edge."""
    lesson, app, page, session = lesson_tab
    tab = app.tab_of(session)
    page.get_by_text("Presentation (large text)").click()
    until(lambda: tab.panel.scale > 1.0, 30, "presentation mode")
    measure = """() => {
      const t = [...document.querySelectorAll('table')].find(t => t.textContent.includes('planner'));
      if (!t || !t.textContent.includes('ms')) return null;
      const box = t.closest('.mantine-Paper-root') || document.body;
      const cells = [...t.querySelectorAll('tr:first-child th')].map(c => c.getBoundingClientRect().right);
      const rows = [...t.querySelectorAll('tr')].slice(1).map(r => r.getBoundingClientRect().height);
      const line = parseFloat(getComputedStyle(t).lineHeight) || 1.5 * parseFloat(getComputedStyle(t).fontSize);
      return [Math.max(...cells), t.getBoundingClientRect().right, box.getBoundingClientRect().right,
              t.scrollWidth, t.clientWidth, window.innerWidth, parseFloat(getComputedStyle(t).fontSize),
              Math.max(...rows) / line];
    }"""
    until(lambda: page.evaluate(measure) is not None and page.evaluate(measure)[6] > 13.0, 30, "the enlarged table")
    last_header, table_right, panel_right, scroll, client, width, _, lines = page.evaluate(measure)
    assert last_header <= panel_right + 0.5 and table_right <= panel_right + 0.5 and table_right <= width
    assert scroll <= client + 1
    assert lines < 2.6, f"a row of the table runs to {lines:.1f} lines"  # before: 'visibility graph (optimal)' took 3
    page.get_by_text("Presentation (large text)").click()
    until(lambda: tab.panel.scale == 1.0, 30, "presentation off")
