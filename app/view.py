"""One tab's views on a viser client: the panel, the scene and the overlay, as a session's TabView."""

from __future__ import annotations

import functools
import html
import threading
from collections.abc import Callable, Mapping, Sequence
from typing import Any, Protocol

import numpy as np
import viser

from dapf_core import Plans, Pruning, SamplingOptions, Scenario

from . import layers as layer_kinds
from .camera import PANEL_PIXELS
from .caption import Caption
from .layers.replay import ReplayLayer
from .lesson import Lesson
from .panel import LessonControls, Panel, PanelEvents
from .replay import ReplayClock
from .sampling_controls import SamplingControls, SamplingEvents
from .scene import Scene, SceneEvents
from .style import legend_html, replay_legend_html
from .timeline import Frame, Timeline

PRESENTATION_SCALE = 1.6
OVERVIEW_WIDTH = 330  # the floating overview's width in pixels at normal text size


def _locked(method):
    """Run a view method under the tab's lock: the session's worker draws plans while viser's
    threads handle the view-only controls (layers, camera, presentation); never both at once.
    The session calls its views holding its own lock, so the order is always session, then view."""
    @functools.wraps(method)
    def run(self, *args, **kwargs):
        with self._lock:
            return method(self, *args, **kwargs)
    return run


class TabEvents(PanelEvents, SceneEvents, SamplingEvents, Protocol):
    """Everything a tab's views report (a session has all these methods)."""


def overlay_html(scenario: Scenario, potential_range, scale: float,
                 narration: str | None = None, layer_rows: Sequence[str] = (), replay_sources: Sequence[str] = (),
                 origin: str | None = None) -> str:
    """The live overlay, large enough to read from the back of a room: the scenario's name; during
    a replay, what the method is doing now; the legend rows of the layers shown (each path's length
    and ratio to the optimum, the minima escaped, what the VG searched, ...) and the colour ramp.
    `origin` names the scene as the scenario choice does ("u_trap (edited)"; default: its name)."""
    n = len(scenario.obstacles)
    title = html.escape(origin or scenario.name)
    rows = [f"<div style='font-size:1.15em'><b>{title}</b> &middot; {n} obstacle{'' if n == 1 else 's'}</div>"]
    if narration:
        rows.append(f"<div style='margin:4px 0;padding:4px 6px;background:#fff3d6;border-radius:4px'>{html.escape(narration)}</div>")
        rows.append(replay_legend_html(replay_sources))
    rows += [f"<div>{row}</div>" for row in layer_rows]
    low, high = potential_range or (None, None)
    return (f"<div style='font-size:{scale:.2f}em;line-height:1.4'>" + "".join(rows)
            + legend_html(low, high, paths=False) + "</div>")


class VisualTab:
    """The panel, the scene and the overlay of one client; `events` (the session) hears them."""

    def __init__(self, client: viser.ClientHandle, events: TabEvents, scenario_names: Sequence[str],
                 lesson: LessonControls | None = None, lesson_names: Sequence[str] = (),
                 on_present_class: Callable[[], None] | None = None):
        self.client = client
        self._lock = threading.RLock()
        self.scene = Scene(client, events)
        self._events = events
        self.panel = Panel(client.gui, events, scenario_names, on_layers=self.choose_layers,
                           on_camera=self.frame, on_presentation=self.present, replay=self,
                           lesson=lesson, lesson_names=lesson_names, on_present_class=on_present_class)
        self.sampling = SamplingControls(client.gui, events, self.panel.layers, layer_kinds.unavailable())
        self.caption = Caption(client.gui)
        self.scene.camera.on_layout = self._layout_measured  # the page measured: the caption clear of the panel
        self.overlay = client.gui.add_panel()
        with self.overlay.add_tab("Overview"):
            self.overlay_text = client.gui.add_html("")
        self.overlay.float(x=12, y=12, width=OVERVIEW_WIDTH)
        self.scene.camera.overview_pixels = OVERVIEW_WIDTH + 24
        self.scenario: Scenario | None = None
        self.plans: Plans | None = None
        self.notification: Any = None  # the error notification on screen, if any
        self.replay_layer = self.scene.stack.get("replay", ReplayLayer)
        self.replay_clock = ReplayClock(self._replay_frame)
        self.timeline: Timeline | None = None
        self.frame_shown: Frame | None = None  # the replay's state on screen (tests and shots wait for it)
        self.narration: str | None = None
        self.origin: str | None = None  # the scenario choice's entry for the scene on screen
        self.lesson_shown: tuple[Lesson | None, int] = (None, -1)  # the lesson and step on screen (followers mirror it)
        self._replay_flat = False  # the heights the replay's drawing was made at
        self._frame_when_planned = False  # a new tab's canvas size arrives late: frame again once planned

    # ---- view-only controls ----------------------------------------------------------------
    @_locked
    def frame(self, preset: str) -> None:
        """A camera button: a preset, or "fit" (the current preset, framed again)."""
        self.scene.frame_camera(None if preset == "fit" else preset)
        self._refresh_replay()

    @_locked
    def present(self, on: bool) -> None:
        """Presentation mode: large text in the panel and the overlay."""
        scale = PRESENTATION_SCALE if on else 1.0
        self.panel.present(scale)
        self.client.gui.configure_theme(control_width="large" if on else "medium")
        self.scene.camera.panel_pixels = int(PANEL_PIXELS * (1.35 if on else 1.0))
        self.overlay.float(x=12, y=12, width=int(OVERVIEW_WIDTH * scale))
        self.scene.camera.overview_pixels = int(OVERVIEW_WIDTH * scale) + 24
        self.replay_layer.label_scale = 1.2 * scale
        self.scene.rescale_labels(scale)
        self._fit_caption()
        self.caption.rescale(scale)
        self._refresh_text()
        self.scene.frame_camera()
        if self.frame_shown is not None:  # the narration and the markers' labels at the new size and camera
            self.panel.show_replay_frame(self.frame_shown.done, self.frame_shown.text)
            self.replay_layer.marks_changed()
            self.replay_layer.show(self.frame_shown, self.scene.layers)

    def choose_layers(self, names: Sequence[str]) -> None:
        """The user's layer boxes: shown at once; the session runs the on-request planners they show
        (called outside the view's lock: the session's lock comes first)."""
        self.show_layers(names)
        self._events.choose_planners(layer_kinds.planners_of(names))

    @_locked
    def show_layers(self, names: Sequence[str]) -> None:
        """Show only the named layers, and tick the panel's boxes to match."""
        self.scene.show_layers(names)
        self.panel.show_layers(names)
        self._refresh_replay()
        self._refresh_text()

    def _refresh_replay(self) -> None:
        """A replay on screen follows the layers and the heights (plan view, surface hidden)."""
        if self.timeline is None or self.frame_shown is None or self.scenario is None:
            return
        if self.scene.flat != self._replay_flat:
            self._replay_flat = self.scene.flat
            self.replay_layer.load(self.scenario, self.timeline)  # its points at the new heights
        self.replay_layer.show(self.frame_shown, self.scene.layers)

    def _refresh_text(self) -> None:
        if self.scenario is not None:
            self.overlay_text.content = overlay_html(self.scenario, self.scene.potential_range, self.panel.scale,
                                                     self.narration, self.scene.legend_rows(),
                                                     tuple(self.timeline.traces) if self.timeline else (), self.origin)
        if self.plans is not None:
            self.panel.show_stats(self.plans, self.scene.potential_range)

    @_locked
    def show_lesson(self, lesson: Lesson | None, index: int) -> None:
        """A lesson's step: its number in the panel and its caption large on the canvas (None: no lesson)."""
        self.lesson_shown = (lesson, index if lesson is not None else -1)
        if lesson is None:
            self.panel.show_lesson(None, -1, 0)
            self.caption.show(None)
            return
        self.panel.show_lesson(lesson.name, index, len(lesson.steps), lesson.title)
        self._fit_caption()
        self.caption.show(lesson.steps[index].caption, f"{index + 1} / {len(lesson.steps)}")

    def _fit_caption(self) -> bool:
        """The caption no wider than the canvas left of the control panel (a 1280-pixel page in
        presentation mode has room for less than its presentation width), as the page last measured
        it; True if its limit changed (the caller places it)."""
        room = self.scene.camera.room_left_of_panel()
        limit = None if room is None else max(240, int(room) - 36)
        changed, self.caption.max_width = limit != self.caption.max_width, limit
        return changed

    def _layout_measured(self) -> bool:
        """The page reported a new layout: the caption on screen placed again if its room changed
        (True: a window moved)."""
        if not self._fit_caption() or self.caption.shown is None:
            return False
        self.caption.rescale(self.caption.scale)
        return True

    # ---- the replay (its clock calls back from its own thread: no view lock held around it) --
    def show_replay(self, scenario: Scenario, plans: Plans, play: bool = True) -> None:
        """Replay a traced plan of the state on screen, from its first step, playing (`play`
        False: paused there, for a follower whose position the presenter sets); the classic
        field's walk comes first while its layer is shown."""
        timeline = Timeline(plans, classic="classic" in self.scene.layers)
        self.replay_clock.load(None)
        with self._lock:
            self.timeline = timeline
            self.replay_layer.load(scenario, timeline)
            self._replay_flat = self.scene.flat
            self.scene.show_replaying(True)
            self.panel.show_replay(timeline.total)
        self.replay_clock.load(timeline)
        self.replay_clock.seek(0)
        if play:
            self.replay_clock.play()

    def end_replay(self) -> None:
        """Back to the plan's own drawing."""
        self.replay_clock.load(None)
        with self._lock:
            self.timeline = self.frame_shown = None
            self.narration = None
            self.replay_layer.clear()
            self.scene.show_replaying(False)
            self.panel.show_replay(None)
            self._refresh_text()

    def replay_pause(self) -> None:
        self.replay_clock.pause()

    def replay_resume(self) -> None:
        self.replay_clock.play()

    def replay_step(self, events: int) -> None:
        self.replay_clock.step(events)

    def replay_seek(self, done: int) -> None:
        self.replay_clock.seek(done)

    def replay_speed(self, speed: float) -> None:
        self.replay_clock.speed = max(0.05, float(speed))

    def replay_end(self) -> None:
        self.end_replay()

    def replay_to_end(self) -> None:
        """The replay's last frame (the End button): the method's result, the replay still open."""
        timeline = self.timeline
        if timeline is not None:
            self.replay_clock.seek(timeline.total)

    @_locked
    def _replay_frame(self, done: int) -> None:
        if self.timeline is None:
            return
        frame = self.timeline.at(done)
        self.replay_layer.show(frame, self.scene.layers)
        self.scene.show_replaying(not frame.final)
        self.narration = frame.text
        self.panel.show_replay_frame(done, frame.text)
        self._refresh_text()
        self.frame_shown = frame

    # ---- TabView ---------------------------------------------------------------------------
    @_locked
    def show_scenario(self, scenario: Scenario, selected: int | None, frame_camera: bool) -> None:
        self.scenario, self.plans = scenario, None
        with self.client.atomic():
            self.scene.show_scenario(scenario, selected)
        self.panel.show_selection(selected)
        self.panel.show_radius_range(min(scenario.width, scenario.height) / 2)
        for which in ("start", "goal"):
            self.panel.show_endpoint(which, getattr(scenario, which))
        self._refresh_text()
        if frame_camera:
            self.scene.frame_camera()
            self._frame_when_planned = True

    @_locked
    def show_origin(self, label: str) -> None:
        """Where the scenario came from ("u_trap", "u_trap (edited)"): the choice and the overview say it."""
        self.origin = label
        self.panel.show_origin(label)
        self._refresh_text()

    @_locked
    def show_obstacles(self, scenario: Scenario, selected: int | None) -> None:
        self.scenario = scenario
        self.scene.show_obstacles(scenario, selected)
        self.panel.show_selection(selected)

    @_locked
    def show_selection(self, scenario: Scenario, old: int | None, new: int | None) -> None:
        self.scene.show_selection(scenario, old, new)
        self.panel.show_selection(new)

    @_locked
    def show_endpoint(self, which: str, xy: tuple[float, float], move_handle: bool) -> None:
        self.scene.show_endpoint(which, xy, move_handle)
        self.panel.show_endpoint(which, xy)

    @_locked
    def show_obstacle_offset(self, index: int, dx: float, dy: float) -> None:
        self.scene.show_obstacle_offset(index, dx, dy)

    @_locked
    def show_settings(self, values: Mapping[str, Any], pruning: Pruning) -> None:
        self.panel.show_settings(values, pruning)

    @_locked
    def show_sampling(self, options: SamplingOptions) -> None:
        self.sampling.show(options)

    @_locked
    def show_planning(self) -> None:
        if self.notification is None and self.panel.status.content != "planning...":  # once per burst of drags
            self.panel.show_status("planning...")

    @_locked
    def show_plans(self, scenario: Scenario, plans: Plans, current: bool) -> None:
        self.scenario, self.plans = scenario, plans
        for which in ("start", "goal"):  # the markers and coordinates of the state these paths are of
            xy = (float(getattr(scenario, which)[0]), float(getattr(scenario, which)[1]))
            self.scene.endpoints[which] = xy
            self.panel.show_endpoint(which, xy)
        self.scene.show_plans(scenario, plans)
        if self._frame_when_planned:
            self._frame_when_planned = False
            self.scene.frame_camera()
        self._refresh_text()
        if current and self.notification is None:
            self.panel.show_status(f"**{html.escape(scenario.name)}**: planned")

    @_locked
    def show_error(self, text: str | None) -> None:
        """An error stays on screen (in the panel and as a notification) until the next valid state."""
        if self.notification is not None:
            self.notification.remove()
            self.notification = None
        if text is None:
            self.panel.show_status("")
            self.scene.restore_paths()
            return
        self.panel.show_error(text)
        self.notification = self.client.add_notification("Not applied", text, color="red", with_close_button=True,
                                                         auto_close_seconds=None)

    @_locked
    def show_notice(self, text: str) -> None:
        """A refused change that left nothing invalid on screen: said in the panel and briefly in a notification."""
        if self.notification is None:
            self.panel.show_status(f"**not applied:** {html.escape(text)}")
        self.client.add_notification("Not applied", text, color="yellow", with_close_button=True, auto_close_seconds=8.0)

    @_locked
    def grey_paths(self) -> None:
        self.scene.grey_paths()

    @_locked
    def path_points(self, key: str, path: np.ndarray) -> np.ndarray:
        return self.scene.path_points(key, path)

    @_locked
    def show_robot(self, position: tuple[float, float, float] | None) -> None:
        self.scene.show_robot(position)

    @_locked
    def show_tool(self, tool: str | None, hint: str) -> None:
        """The active drawing tool and its hint; while one is active the floating overview is folded
        away, so that no click meant for the ground lands on it."""
        self.panel.edit.show_tool(tool, hint)
        self.scene.show_tool(tool)
        if tool is None:
            self.overlay.expand()
        else:
            self.overlay.minimize()

    @_locked
    def show_drawing(self, tool: str | None, points: Sequence[tuple[float, float]], thickness: float) -> None:
        self.scene.show_drawing(points)
        self.panel.edit.show_drawing(len(points), thickness)

    @_locked
    def show_history(self, can_undo: bool, can_redo: bool) -> None:
        self.panel.edit.show_history(can_undo, can_redo)

    @_locked
    def show_transform(self, degrees: float, factor: float) -> None:
        self.panel.edit.show_transform(degrees, factor)

    @_locked
    def show_vertex(self, vertex: int | None) -> None:
        self.scene.show_vertex(vertex)

    @_locked
    def send_file(self, name: str, content: bytes) -> None:
        self.client.send_file_download(name, content)
