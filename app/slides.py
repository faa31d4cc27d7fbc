"""A lesson as a slide deck (`dapf shot --lesson`): one PNG per step of the real web client.

One app and one headless Chromium tab apply each step the way the Lesson folder's Next does
(scenario, parameters, layers, camera, replay position) and take the page once the step is
planned, its replay frame and its caption are on the page and two frames are identical. The
live overview gives way to the shots' legend (screenshot.decorate), the caption stays.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path

from .browser import Browser, free_port
from .camera import PANEL_PIXELS
from .lesson import Lesson
from .screenshot import LEGEND_BESIDE_FROM, LEGEND_PIXELS, SETTLE_TIMEOUT, decorate, settled_screenshot
from .server import App

STEP_TIMEOUT = 180.0  # seconds one step may take to plan and draw


def slide_paths(lesson: Lesson, output: str, steps: Sequence[int]) -> list[Path]:
    """Where each of `steps` (0-based) goes: OUT itself for one step named .png, else
    OUT/<lesson>-<NN>.png (NN the step number from 01)."""
    out = Path(output)
    if len(steps) == 1 and output.lower().endswith(".png") and not out.is_dir():
        return [out]
    return [out / f"{lesson.name}-{k + 1:02d}.png" for k in steps]


def render_lesson(lesson: Lesson, paths: Sequence[Path], steps: Sequence[int], width: int = 1280, height: int = 800,
                  panel: bool = False, progress: Callable[[str], None] = lambda _: None) -> list[Path]:
    """Render steps `steps` (0-based) of `lesson` to `paths`; returns the paths written."""
    app = App(lesson.steps[steps[0]].scenario, port=free_port())
    written = []
    try:
        with Browser() as browser:
            page, session = browser.open(app, width, height)
            tab, guide = app.tab_of(session), app.guide_of(session)
            tab.scene.show_handles(panel)
            beside = not panel and width >= LEGEND_BESIDE_FROM
            # (The overview is hidden in shots: the legend replaces it.)
            tab.scene.camera.keep_clear(PANEL_PIXELS if panel else LEGEND_PIXELS if beside else 0)
            guide.lesson = lesson
            for k, path in zip(steps, paths):
                progress(f"[{k + 1}/{len(lesson.steps)}] {lesson.steps[k].scenario.name} ({lesson.steps[k].view}) -> {path}")
                guide.go(k)
                if not guide.wait(STEP_TIMEOUT) or guide.applied != k:
                    raise TimeoutError(f"{lesson.name} step {k + 1}: not planned and drawn within {STEP_TIMEOUT:.0f} s")
                page.wait_for_selector(f"[data-dapf-caption='{k + 1} / {len(lesson.steps)}']", state="visible",
                                       timeout=SETTLE_TIMEOUT * 1000)
                if tab.frame_shown is not None:  # the replay's frame of this step is on the page
                    page.wait_for_selector(f"[data-dapf-replay='{tab.frame_shown.done}']", state="attached",
                                           timeout=SETTLE_TIMEOUT * 1000)
                decorate(page, session, tab, panel, beside)
                path.parent.mkdir(parents=True, exist_ok=True)
                path.write_bytes(settled_screenshot(page, interval=0.2))
                written.append(path)
    finally:
        app.stop()
    return written
