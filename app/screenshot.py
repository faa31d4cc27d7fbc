"""Headless renders of the real web client: scenario files -> PNGs (`dapf shot`).

One app on a free loopback port and one headless Chromium serve every shot of a call: each
scenario is loaded into the same tab, each camera preset framed in turn. A shot is taken
when the tab has planned and two consecutive frames are identical (never a blind sleep). A
legend (colour ramp, path colours, lengths) is overlaid on the page; the GUI panel is
hidden unless asked for. Everything is shut down on return, on error and on Ctrl-C.
"""

from __future__ import annotations

import html
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

from dapf_core.scenario import Scenario

from .browser import Browser, free_port
from .scene import PANEL_PIXELS
from .server import App
from .style import COLORS, LABELS, check_camera, legend_html, swatch_svg
from .world import project

SETTLE_TIMEOUT = 90.0


@dataclass(frozen=True)
class Shot:
    scenario: Scenario
    camera: str
    output: Path


def plan_shots(scenarios: Sequence[Scenario], cameras: Sequence[str], output: str) -> list[Shot]:
    """Output names: OUT itself for one shot; for several, OUT as a directory (ends with /
    or exists as one), a pattern with {name} and {camera}, or OUT-<name>-<camera>.png."""
    for camera in cameras:
        try:
            check_camera(camera)
        except ValueError as exc:
            raise ValueError(f"--{exc}") from None
    pairs = [(s, c) for s in scenarios for c in cameras]
    out = Path(output)
    if len(pairs) == 1 and not output.endswith("/") and not out.is_dir():
        return [Shot(pairs[0][0], pairs[0][1], out)]
    shots = []
    for k, (s, c) in enumerate(pairs):
        name = s.name or f"scenario{k}"
        if output.endswith("/") or out.is_dir():
            path = out / f"{name}-{c}.png"
        elif "{name}" in output or "{camera}" in output:
            path = Path(output.format(name=name, camera=c))
        else:
            path = out.with_name(f"{out.stem}-{name}-{c}{out.suffix or '.png'}")
        shots.append(Shot(s, c, path))
    if len({s.output for s in shots}) != len(shots):
        raise ValueError(f"-o: {output!r} gives several shots the same file name; use {{name}} and {{camera}}")
    return shots


def render(
    shots: Sequence[Shot],
    width: int = 1280,
    height: int = 800,
    layers: Sequence[str] | None = None,
    panel: bool = False,
    progress: Callable[[str], None] = lambda _: None,
) -> list[Path]:
    """Render every shot with one server and one browser; returns the PNG paths written."""
    if not shots:
        return []
    app = App(shots[0].scenario, port=free_port())
    written = []
    try:
        with Browser() as browser:
            page, session = browser.open(app, width, height)
            tab = app.tab_of(session)
            for k, shot in enumerate(shots):
                progress(f"[{k + 1}/{len(shots)}] {shot.scenario.name} ({shot.camera}) -> {shot.output}")
                if session.scenario is not shot.scenario:
                    session.set_scenario(shot.scenario, frame_camera=True)
                if layers is not None:
                    tab.show_layers(layers)
                tab.scene.show_handles(panel)  # drag handles only with the panel, i.e. for UI pictures
                tab.scene.panel_pixels = PANEL_PIXELS if panel else 0  # frame the scene beside the panel, if shown
                tab.scene.frame_camera(shot.camera)
                wait_planned(session)
                decorate(page, session, tab, panel)
                png = settled_screenshot(page)
                shot.output.parent.mkdir(parents=True, exist_ok=True)
                shot.output.write_bytes(png)
                written.append(shot.output)
    finally:
        app.stop()
    return written


def wait_planned(session, timeout: float = SETTLE_TIMEOUT) -> None:
    deadline = time.time() + timeout
    while time.time() < deadline:
        if session.replanner.idle(0.5) and session.shown_serial == session.serial:
            return
    raise TimeoutError(f"{session.scenario.name}: planning did not finish within {timeout:.0f} s")


def settled_screenshot(page, timeout: float = SETTLE_TIMEOUT, interval: float = 0.4) -> bytes:
    """A page screenshot once the canvas shows colour and two consecutive frames are identical."""
    deadline = time.time() + timeout
    last = None
    while time.time() < deadline:
        png = page.screenshot()
        if png == last and _colourful(png):
            return png
        last = png
        time.sleep(interval)
    raise TimeoutError(f"the rendered page did not settle within {timeout:.0f} s")


def _colourful(png: bytes) -> bool:
    """Some saturated pixels (a drawn scene, not the blank or washed-out first frames)."""
    import io

    import numpy as np
    from PIL import Image

    rgb = np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(np.int16)
    return float(((rgb.max(axis=2) - rgb.min(axis=2)) > 60).mean()) > 0.002


_OVERLAY_SCRIPT = """
([legend, hidePanel]) => {
  let box = document.getElementById('dapf-overlay');
  if (!box) {
    box = document.createElement('div');
    box.id = 'dapf-overlay';
    box.style.cssText = 'position:fixed;left:12px;top:12px;z-index:1000;max-width:340px;padding:8px 10px;' +
      'background:rgba(255,255,255,0.88);border-radius:6px;font:13px sans-serif;color:#222;pointer-events:none';
    document.body.appendChild(box);
  }
  box.innerHTML = legend;
  if (!document.getElementById('dapf-panel-style')) {
    // A rule, not an inline style: React may re-mount the panel after a re-plan.
    const style = document.createElement('style');
    style.id = 'dapf-panel-style';
    style.textContent = 'body.dapf-hide-panel .mantine-Paper-root:has(.mantine-Button-root) { visibility: hidden !important; }';
    document.head.appendChild(style);
  }
  document.body.classList.toggle('dapf-hide-panel', hidePanel);
  return 0;
}
"""


def decorate(page, session, tab, panel: bool) -> None:
    """Overlay the legend and the scenario's path lengths (in place of the live overlay, which
    floats over the canvas); hide the GUI panel unless wanted."""
    tab.overlay.visible = False
    plans = session.last_plans
    rows = []
    vg = plans.vg.length if plans is not None and plans.vg.found else None
    for key in COLORS:
        r = plans.results.get(key) if plans is not None else None
        if r is None or not r.found or key not in tab.scene.layers:
            continue
        ratio = f" ({r.length / vg:.3f}x)" if vg else ""
        rows.append(f"{swatch_svg(key)} {html.escape(LABELS[key])}: {r.length:.1f}{ratio}")
    minima = plans.dapf.stats.get("local_minima", 0) if plans is not None and plans.dapf.found else 0
    low, high = tab.scene.potential_range or (None, None)
    n = len(session.scenario.obstacles)
    title = f"<b>{html.escape(session.scenario.name)}</b> &middot; {n} obstacle{'' if n == 1 else 's'}"
    legend = (
        f"<div>{title}</div><div style='margin:4px 0'>{'<br>'.join(rows)}</div>"
        f"<div style='font-size:0.9em'>local minima escaped: {minima}</div>"
        + legend_html(low, high, paths=False)
    )
    page.evaluate(_OVERLAY_SCRIPT, [legend, not panel])


def project_to_pixels(camera, points, width: int, height: int):
    """Pixel coordinates of world points as the client's perspective camera sees them.

    `camera` is a viser CameraHandle (position, look_at, up_direction, fov = vertical field of
    view in radians); the canvas fills the page. Points behind the camera come back as NaN.
    """
    return project(points, camera.position, camera.look_at, camera.up_direction, float(camera.fov), width, height)
