"""Headless renders of the real web client: scenario files -> PNGs (`dapf shot`).

One app on a free loopback port and one headless Chromium serve every shot of a call: each
scenario is loaded into the same tab, each camera preset framed in turn. A shot is taken
when the tab has planned and two consecutive frames are identical (never a blind sleep). A
legend (colour ramp, path colours, lengths) is overlaid on the page; the GUI panel is
hidden unless asked for. A replay shot (`--replay`, `--step`) replays the method in the same tab
and records its frames as an animation, or one step as a PNG. Everything is shut down on
return, on error and on Ctrl-C.
"""

from __future__ import annotations

import html
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

from dapf_core import Scenario

from .browser import Browser, free_port
from .camera import PANEL_PIXELS
from .server import App
from .style import (
    COLORS,
    DESCENT_TINTS,
    FRONTIER_COLOR,
    GOAL_COLOR,
    GOAL_RAW_COLOR,
    GRAPH_COLOR,
    GREY,
    MINIMUM_COLOR,
    OBSTACLE_COLOR,
    OUTLINE,
    ROBOT_COLOR,
    SPILL_COLOR,
    START_COLOR,
    check_camera,
    legend_html,
    replay_legend_html,
)

SETTLE_TIMEOUT = 90.0


@dataclass(frozen=True)
class Replay:
    """A shot of the method's replay: `frames` frames at `fps` (an animation), or, with `step`,
    the still after that many replay events."""

    frames: int = 24
    fps: float = 6.0
    step: int | None = None
    hold: float = 2.0  # seconds the last frame stays before the animation loops


@dataclass(frozen=True)
class Shot:
    scenario: Scenario
    camera: str
    output: Path
    replay: Replay | None = None


def plan_shots(scenarios: Sequence[Scenario], cameras: Sequence[str], output: str, replay: Replay | None = None) -> list[Shot]:
    """Output names: OUT itself for one shot; for several, OUT as a directory (ends with /
    or exists as one), a pattern with {name} and {camera}, or OUT-<name>-<camera>.png (.gif
    for a replay animation)."""
    suffix = ".gif" if replay is not None and replay.step is None else ".png"
    for camera in cameras:
        try:
            check_camera(camera)
        except ValueError as exc:
            raise ValueError(f"--{exc}") from None
    pairs = [(s, c) for s in scenarios for c in cameras]
    out = Path(output)
    if len(pairs) == 1 and not output.endswith("/") and not out.is_dir():
        return [Shot(pairs[0][0], pairs[0][1], out, replay)]
    shots = []
    for k, (s, c) in enumerate(pairs):
        name = s.name or f"scenario{k}"
        if output.endswith("/") or out.is_dir():
            path = out / f"{name}-{c}{suffix}"
        elif "{name}" in output or "{camera}" in output:
            path = Path(output.format(name=name, camera=c))
        else:
            path = out.with_name(f"{out.stem}-{name}-{c}{out.suffix or suffix}")
        shots.append(Shot(s, c, path, replay))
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
                    tab.choose_layers(layers)  # an on-request planner's layer runs it too
                tab.scene.show_handles(panel)  # drag handles only with the panel, i.e. for UI pictures
                # Frame the scene beside what covers the canvas on the right: the panel if shown, else the
                # legend (on a page wide enough for both; on a narrow one the legend lies over its top left).
                beside = not panel and width >= LEGEND_BESIDE_FROM
                # (The live overview is hidden in shots: the legend replaces it.)
                tab.scene.camera.keep_clear(PANEL_PIXELS if panel else LEGEND_PIXELS if beside else 0)
                tab.scene.frame_camera(shot.camera)
                wait_planned(session)
                shot.output.parent.mkdir(parents=True, exist_ok=True)
                if shot.replay is None:
                    decorate(page, session, tab, panel, beside)
                    shot.output.write_bytes(settled_screenshot(page))
                else:
                    pngs = replay_frames(page, session, tab, shot.replay, panel, progress, beside)
                    if shot.replay.step is not None:
                        shot.output.write_bytes(pngs[0])
                    else:
                        write_animation(pngs, shot.output, shot.replay.fps, shot.replay.hold)
                    tab.end_replay()
                written.append(shot.output)
    finally:
        app.stop()
    return written


def replay_frames(page, session, tab, replay: Replay, panel: bool, progress: Callable[[str], None],
                  legend_beside: bool = True) -> list[bytes]:
    """The replay of the tab's plan in the real client: one settled PNG per frame (or the one step).

    Each frame is seeked on the replay clock; the shot waits until the page holds that step's
    marker (sent after the step's scene messages, on the same connection), then for two
    identical frames."""
    name = session.scenario.name
    plans = session.last_plans
    if plans is None or not plans.dapf.found:
        raise ValueError(f"{name}: nothing to replay: {plans.dapf.reason if plans is not None else 'not planned'}")
    if not session.replay() or tab.timeline is None:
        raise ValueError(f"{name}: nothing to replay (DAPF needed no grid for this path)")
    tab.replay_clock.pause()
    total = tab.timeline.total
    if replay.step is not None and replay.step > total:
        progress(f"{name}: --step {replay.step} is past the replay's end ({total} steps); the end is shown")
    picks = [min(replay.step, total)] if replay.step is not None else tab.timeline.frames(replay.frames)
    pngs = []
    for i, done in enumerate(picks):
        tab.replay_clock.seek(done)
        decorate(page, session, tab, panel, legend_beside)
        page.wait_for_selector(f"[data-dapf-replay='{done}']", state="attached", timeout=SETTLE_TIMEOUT * 1000)
        pngs.append(settled_screenshot(page, interval=0.0))  # the marker says the step is there: no pause
        if len(picks) > 1:
            progress(f"  frame {i + 1}/{len(picks)} (step {done} of {total})")
    return pngs


def write_animation(pngs: Sequence[bytes], output: Path, fps: float, hold: float = 2.0) -> None:
    """Frames to a looping GIF (Pillow), or an MP4 (imageio with its ffmpeg plugin); the last
    frame stays `hold` seconds (at least one frame's time), so a slide can be read before it loops."""
    import io

    import numpy as np
    from PIL import Image

    frames = [Image.open(io.BytesIO(png)).convert("RGB") for png in pngs]
    if output.suffix.lower() == ".mp4":
        import imageio.v2 as imageio

        with imageio.get_writer(output, fps=fps, macro_block_size=1) as writer:
            for frame in [*frames, *[frames[-1]] * max(0, round(hold * fps) - 1)]:
                writer.append_data(np.asarray(frame))  # type: ignore[attr-defined]
        return
    # One palette for every frame (no flicker), made of the fixed colours of the picture (paths,
    # markers, tints: never lost to the surface's many shades) and the frames' own most common rest.
    fixed = sorted({(0, 0, 0), (255, 255, 255), OUTLINE, GREY, OBSTACLE_COLOR, START_COLOR, GOAL_COLOR, MINIMUM_COLOR,
                    ROBOT_COLOR, SPILL_COLOR, GOAL_RAW_COLOR, GRAPH_COLOR, FRONTIER_COLOR, *COLORS.values(),
                    *DESCENT_TINTS.values()})
    sample = Image.new("RGB", (frames[0].width, frames[0].height * min(len(frames), 6)))
    for k, frame in enumerate(frames[:: max(1, len(frames) // 6)][:6]):
        sample.paste(frame, (0, k * frames[0].height))
    rest = (sample.quantize(colors=256 - len(fixed), method=Image.Quantize.MEDIANCUT).getpalette() or [])[: 3 * (256 - len(fixed))]
    palette = Image.new("P", (1, 1))
    palette.putpalette([c for rgb in fixed for c in rgb] + rest)
    # Dithered: the surface's smooth ramp would band in 256 colours; the fixed colours are in the
    # palette exactly, so paths and markers take no dither noise.
    coded = [f.quantize(palette=palette, dither=Image.Dither.FLOYDSTEINBERG) for f in frames]
    step = round(1000 / fps)
    durations = [step] * (len(coded) - 1) + [max(step, round(1000 * hold))]
    coded[0].save(output, save_all=True, append_images=coded[1:], duration=durations, loop=0, disposal=1)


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


LEGEND_PIXELS = 350  # the legend's width with its margin, at the right of the canvas when the panel is hidden
LEGEND_BESIDE_FROM = 900  # pages at least this wide put the legend beside the scene

_OVERLAY_SCRIPT = """
([legend, hidePanel, right]) => {
  let box = document.getElementById('dapf-overlay');
  if (!box) {
    box = document.createElement('div');
    box.id = 'dapf-overlay';
    box.style.cssText = 'position:fixed;top:12px;z-index:1000;width:316px;padding:8px 10px;' +
      'background:rgba(255,255,255,0.88);border-radius:6px;font:13px sans-serif;color:#222;pointer-events:none';
    document.body.appendChild(box);
  }
  // Beside the scene, not over it: on the right where the hidden panel would be, else on the left.
  box.style.left = right ? '' : '12px';
  box.style.right = right ? '12px' : '';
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


def decorate(page, session, tab, panel: bool, right: bool | None = None) -> None:
    """Overlay the legend and the scenario's path lengths (in place of the live overlay, which
    floats over the canvas), on the right (default: when the panel is hidden) or the left; hide
    the GUI panel unless wanted."""
    tab.overlay.visible = False
    plans = session.last_plans
    rows = tab.scene.legend_rows(figure=True)  # the layers shown: each path's length, what the VG searched
    minima = plans.dapf.stats.get("local_minima", 0) if plans is not None and plans.dapf.found else 0
    if tab.narration:  # a replay: what the method is doing in this frame, and its symbols
        rows.insert(0, f"<div style='margin:2px 0 6px;padding:4px 6px;background:#fff3d6;border-radius:4px'>"
                       f"{html.escape(tab.narration)}</div>")
        if tab.timeline is not None:
            rows.append(replay_legend_html(tuple(tab.timeline.traces)))
    low, high = tab.scene.potential_range or (None, None)
    n = len(session.scenario.obstacles)
    title = f"<b>{html.escape(session.scenario.name)}</b> &middot; {n} obstacle{'' if n == 1 else 's'}"
    legend = (
        f"<div>{title}</div><div style='margin:4px 0'>{'<br>'.join(rows)}</div>"
        f"<div style='font-size:0.9em'>local minima escaped: {minima}</div>"
        + legend_html(low, high, paths=False)
    )
    page.evaluate(_OVERLAY_SCRIPT, [legend, not panel, (not panel) if right is None else right])
