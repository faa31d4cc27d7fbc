"""The tab's GUI panel: widgets to and from parameters and scenario fields, messages, stats, legend.

It reads its widgets only on the event side and tells its owner what the user did through
`PanelEvents`; changes the program makes to a widget (client None) are not the user's and
are not reported back.
"""

from __future__ import annotations

import html
from collections.abc import Callable, Mapping, Sequence
from functools import partial
from pathlib import Path
from typing import Any, Protocol

import viser

from dapf_core import FIELD_PRESETS, UPLOAD_SUFFIXES, FieldParams, Pruning

from . import layers as layer_kinds
from .editpanel import EditControls, EditEvents
from .style import COLORS, LABELS, PRUNING_LABELS, controls_css, legend_html, stats_html

_DEFAULTS = FieldParams()
#: Number widgets of planner parameters: key -> (label, step, hint). 0 in a widget means "by the rule".
_NUMBERS: dict[str, tuple[str, float, str]] = {
    "dh": ("dh (0 = rule)", 0.1, "grid spacing; 0 uses eq. 5 with its clamps"),
    "p": ("p (0 = rule)", 1, "perimeter points per obstacle"),
    "k_g": ("K_g (0 = rule)", 1e-4, "attractive gain, eq. 7"),
    "k_o": ("K_o (0 = rule)", 1e-3, "obstacle gain, eq. 8"),
    "k_r": ("K_r (0 = rule)", 1e-3, "start repulsion gain, eq. 9"),
    "cutoff_cells": ("cutoff cells", 0.5, "short field: repulsion range in cells (1 to 50)"),
}


class PanelEvents(EditEvents, Protocol):
    """What the panel reports: the session's methods of the same names."""

    def choose_scenario(self, name: str) -> bool: ...
    def generate(self, obstacles: int, seed: int) -> bool: ...
    def download(self) -> None: ...
    def upload(self, name: str, content: bytes, resolution: float = 1.0) -> bool: ...
    def move_endpoint(self, which: str, xy: Sequence[float], move_handle: bool = True) -> bool: ...
    def add_obstacle(self, center: Sequence[float] | None = None) -> bool: ...
    def delete_selected(self) -> bool: ...
    def clear_obstacles(self) -> bool: ...
    def change_settings(self, values: Mapping[str, Any], pruning: str) -> bool: ...
    def play(self, key: str) -> bool: ...
    def replay(self) -> bool: ...
    def reload(self) -> None: ...


class ReplayControls(Protocol):
    """The replay's own controls (the tab's view): they act on what is shown, not on the session."""

    def replay_pause(self) -> None: ...
    def replay_resume(self) -> None: ...
    def replay_step(self, events: int) -> None: ...
    def replay_seek(self, done: int) -> None: ...
    def replay_speed(self, speed: float) -> None: ...
    def replay_end(self) -> None: ...
    def replay_to_end(self) -> None: ...


class LessonControls(Protocol):
    """The Lesson folder's controls (a LessonGuide): choose a lesson, Back/Next, leave it."""

    def choose(self, name: str) -> bool: ...
    def step(self, delta: int) -> None: ...
    def leave(self) -> None: ...


NO_LESSON = "(no lesson)"
#: One-click layer sets (the Layers folder's Show buttons); "everything" is every layer with a box.
LAYER_PRESETS: dict[str, tuple[str, ...]] = {
    "classic vs DAPF": ("surface", "classic", "tight"),
    "the method": ("surface", "dapf", "pruned", "tight"),
    "everything": (),
}


def preset_layers(name: str) -> list[str]:
    """The layers of a Show button, among those registered."""
    known = layer_kinds.toggles()
    return [n for n in (LAYER_PRESETS[name] or known) if n in known]
#: The Descents choice: its entries and the `descents` parameter each stands for (None: the field preset's own).
DESCENTS: dict[str, int | None] = {"by the field preset": None, "from the start only": 1, "both (start and goal)": 2}


def _set(widget: Any, value: Any) -> None:
    """Set a widget's value (viser's handle classes declare `value` read-only to type checkers)."""
    widget.value = value


def _click(handler: Callable[[], Any]) -> Callable[[Any], None]:
    """A button callback that runs `handler` (its answer is shown by the session, not returned)."""
    def callback(_: Any) -> None:
        handler()
    return callback


def _by_user(handler: Callable[[], Any]) -> Callable[[Any], None]:
    """A widget callback that runs `handler` for the user's changes only (not the program's)."""
    def callback(event: Any) -> None:
        if getattr(event, "client", None) is not None:
            handler()
    return callback


class Panel:
    """The widgets of one tab, built on `gui`; `events` hears what the user does. The view-only
    controls call back directly: `on_layers(names)` when a layer box changes, `on_camera(preset)`
    for the camera buttons ("fit" frames the current one again), `on_presentation(on)`."""

    def __init__(self, gui: viser.GuiApi, events: PanelEvents, scenario_names: Sequence[str],
                 on_layers: Callable[[list[str]], None], on_camera: Callable[[str], None],
                 on_presentation: Callable[[bool], None], replay: ReplayControls,
                 lesson: LessonControls | None = None, lesson_names: Sequence[str] = (),
                 on_present_class: Callable[[], None] | None = None):
        self._events = events
        self._on_layers = on_layers
        self.names = list(scenario_names) or ["(none)"]
        self.scale = 1.0  # text size: 1 normally, larger in presentation mode
        with gui.add_folder("Lesson"):  # first: what a lecturer reaches for
            self.lesson_choice = gui.add_dropdown("Lesson", [NO_LESSON, *lesson_names], initial_value=NO_LESSON)
            self.lesson_buttons = gui.add_button_group("Step", ["Back", "Next"])
            self.lesson_step = gui.add_markdown("")
            if lesson is not None:
                self.lesson_choice.on_update(_by_user(lambda: self._lesson_chosen(lesson)))
                self.lesson_buttons.on_click(lambda event: lesson.step(-1 if event.target.value == "Back" else 1))
        self.status = gui.add_markdown("")
        self.camera = gui.add_button_group("View", ["Oblique", "Plan", "Fit"])
        self.camera.on_click(lambda event: on_camera(str(event.target.value).lower()))
        self.presentation = gui.add_checkbox("Presentation (large text)", False)
        self.presentation.on_update(_by_user(lambda: on_presentation(bool(self.presentation.value))))
        self.present_class = None  # the button that makes this tab the class's presenter (None: not offered)
        if on_present_class is not None:
            self.present_class = gui.add_button(
                "Present to the class", hint="this tab drives: every laptop that opens the follow link (shown with a "
                "QR code) sees this scene, read-only, as it changes")
            self.present_class.on_click(_click(on_present_class))
        with gui.add_folder("Watch the method"):  # before the stats: in reach at any text size
            gui.add_button("Replay the method", hint="replay step by step: the classic field's walk (with its layer), "
                           "then DAPF's descent, the minima it escapes, the pruning and the tightening"
                           ).on_click(_click(events.replay))
            self.replay_buttons = gui.add_button_group("Replay", ["Play", "Pause", "Step", "End"])
            gui.add_button("Close the replay", hint="back to the plan's own drawing").on_click(
                _click(replay.replay_end))
            self.replay_buttons.on_click(lambda event: self._replay_button(events, replay, str(event.target.value)))
            self.replay_slider = gui.add_slider("Step", 0, 1, 1, 0, disabled=True)
            self.replay_slider.on_update(_by_user(lambda: replay.replay_seek(int(self.replay_slider.value))))
            self.replay_rate = gui.add_slider("Speed", 0.25, 8.0, 0.25, 1.0, hint="1: a descent from the start takes about 10 s")
            self.replay_rate.on_update(_by_user(lambda: replay.replay_speed(float(self.replay_rate.value))))
            self.narration = gui.add_html("")
        self.stats = gui.add_html("")
        # A style sheet for the page's own controls (empty: viser's sizes); presentation mode fills it.
        self.controls_style = gui.add_html("")
        self.legend = gui.add_html(legend_html())
        with gui.add_folder("Scenario"):
            self.scenario_choice = gui.add_dropdown("Scenario", self.names, initial_value=self.names[0])
            self.scenario_choice.on_update(_by_user(self._scenario_chosen))
            gui.add_button("Reload scenario").on_click(_click(events.reload))
            self.n_obstacles = gui.add_slider("Random: obstacles", 0, 200, 1, 50)
            self.n_obstacles.on_update(lambda _: self._clamp_obstacles())  # a typed 915 would leave the slider at 200
            self.seed = gui.add_number("Random: seed", 0, min=0, max=2**31 - 1, step=1)
            gui.add_button("Generate random scene").on_click(_click(self._generate))
            gui.add_button("Download scenario").on_click(_click(events.download))
            self.upload = gui.add_upload_button(
                "Load scenario or map", mime_type=",".join(("application/json", ".json", *UPLOAD_SUFFIXES)),
                hint="a scenario .json, a Moving AI .map, an image (.pgm, .png: dark cells occupied) or a ROS "
                     "map's YAML and image together in one .zip")
            self.upload.on_upload(_click(self._uploaded))
            self.map_resolution = gui.add_number("Image map: cell size", 1.0, min=1e-6, step=0.01,
                                                 hint="the side of an uploaded image's cell in world units "
                                                      "(a .map's cells are 1, a ROS map's come from its YAML)")
        with gui.add_folder("Edit", expand_by_default=False):
            gui.add_markdown("Drag start, goal or an obstacle. Click an obstacle to select it; "
                             "Shift+click the ground to add a square.")
            self.endpoints: dict[str, viser.GuiVector2Handle] = {
                which: gui.add_vector2(f"{which.capitalize()} (x, y)", (0.0, 0.0), step=1.0) for which in ("start", "goal")
            }
            for which, widget in self.endpoints.items():
                widget.on_update(_by_user(partial(self._endpoint_typed, which)))
            gui.add_button("Add square").on_click(_click(events.add_obstacle))
            self.delete_button = gui.add_button("Delete selected", disabled=True)
            self.delete_button.on_click(_click(events.delete_selected))
            gui.add_button("Clear all obstacles").on_click(_click(events.clear_obstacles))
            self.edit = EditControls(gui, events)  # drawing tools, reshaping, undo
        with gui.add_folder("Planner", expand_by_default=False):
            self.field_choice = gui.add_dropdown("Field", list(FIELD_PRESETS), initial_value=_DEFAULTS.field)
            self.numbers = {
                key: gui.add_number(label, 0.0, step=step, hint=hint) for key, (label, step, hint) in _NUMBERS.items()
            }
            self.descents = gui.add_dropdown("Descents", list(DESCENTS), initial_value=next(iter(DESCENTS)),
                                             hint="the paper descends from the start only; the short field also "
                                                  "from the goal, keeping the shorter (the replay shows each)")
            self.pruning = gui.add_dropdown("Pruning", list(PRUNING_LABELS.values()), initial_value=PRUNING_LABELS["tight"])
            self.radius = gui.add_slider("Robot radius", 0.0, 1.0, 0.01, 0.0,
                                         hint="plan for a disc robot: every path keeps this clearance (0: a point)")
            widgets: list[Any] = [self.field_choice, self.descents, self.pruning, self.radius, *self.numbers.values()]
            for widget in widgets:
                widget.on_update(_by_user(self.submit_settings))
        with gui.add_folder("Layers", expand_by_default=False):
            self.layer_presets = gui.add_button_group("Show", list(LAYER_PRESETS))
            self.layer_presets.on_click(lambda event: on_layers(preset_layers(str(event.target.value))))
            labels, ticked = layer_kinds.labels(), layer_kinds.default_toggles()
            self.layers = {name: gui.add_checkbox(labels.get(name, name), name in ticked) for name in layer_kinds.toggles()}
            for box in self.layers.values():
                box.on_update(_by_user(lambda: on_layers(self.visible_layers())))  # not when shown from here
        with gui.add_folder("Robot", expand_by_default=False):
            self.play_path = gui.add_dropdown("Path to follow", [LABELS[k] for k in COLORS], initial_value=LABELS["tight"])
            gui.add_button("Send the robot along it").on_click(_click(lambda: events.play(self._play_key())))

    def _replay_button(self, events: PanelEvents, replay: ReplayControls, which: str) -> None:
        if which == "Play" and self.replay_slider.disabled:  # no replay yet: Play starts one
            events.replay()
            return
        {"Play": replay.replay_resume, "Pause": replay.replay_pause, "Step": lambda: replay.replay_step(1),
         "End": replay.replay_to_end}[which]()

    # ---- from the widgets ------------------------------------------------------------------
    def settings(self) -> tuple[dict[str, Any], str]:
        """The parameter values (None where a widget says 0: by the rule) and the pruning option."""
        values: dict[str, Any] = {"field": self.field_choice.value}
        for key, widget in self.numbers.items():
            number = float(widget.value)
            values[key] = None if number == 0 else (int(number) if key == "p" and number.is_integer() else number)
        values["robot_radius"] = float(self.radius.value)
        values["descents"] = DESCENTS.get(str(self.descents.value))
        pruning = next(k for k, label in PRUNING_LABELS.items() if label == self.pruning.value)
        return values, pruning

    def submit_settings(self) -> bool:
        """Send the widgets' parameters to the owner (what a user's change of one does)."""
        values, pruning = self.settings()
        return self._events.change_settings(values, pruning)

    def visible_layers(self) -> list[str]:
        return [name for name, box in self.layers.items() if box.value]

    def _lesson_chosen(self, lesson: LessonControls) -> None:
        if self.lesson_choice.value == NO_LESSON:
            lesson.leave()
        else:
            lesson.choose(str(self.lesson_choice.value))

    def _play_key(self) -> str:
        return next(k for k, label in LABELS.items() if label == self.play_path.value)

    def _scenario_chosen(self) -> None:
        if self.scenario_choice.value in self.names:  # not the "(edited)" / "(random)" entry itself
            self._events.choose_scenario(self.scenario_choice.value)

    def _endpoint_typed(self, which: str) -> None:
        self._events.move_endpoint(which, tuple(float(v) for v in self.endpoints[which].value))

    def _clamp_obstacles(self) -> None:
        """The obstacle count within its slider's range, so the box and the slider say the same."""
        value = float(self.n_obstacles.value)
        clamped = int(round(min(max(value, self.n_obstacles.min), self.n_obstacles.max)))
        if clamped != value:
            _set(self.n_obstacles, clamped)

    def _generate(self) -> None:
        self._clamp_obstacles()
        if self._events.generate(int(self.n_obstacles.value), int(self.seed.value)):
            _set(self.seed, int(self.seed.value) + 1)  # the next press gives the next scene

    def _uploaded(self) -> None:
        upload = self.upload.value
        self._events.upload(Path(upload.name).name, upload.content, float(self.map_resolution.value))

    # ---- to the widgets --------------------------------------------------------------------
    def show_origin(self, label: str) -> None:
        """Name the current scenario in the choice: a bundled name, or an extra entry for an edited,
        random or uploaded one (choosing a bundled name then loads it again)."""
        options = self.names if label in self.names else [label, *self.names]
        if tuple(self.scenario_choice.options) != tuple(options):
            self.scenario_choice.options = options
        _set(self.scenario_choice, label)

    def show_lesson(self, name: str | None, index: int, total: int, title: str = "") -> None:
        """The lesson chosen and its step number ("step 3 of 8"); None: no lesson."""
        options = tuple(self.lesson_choice.options)
        shown = name if name is not None else NO_LESSON
        if shown not in options:
            self.lesson_choice.options = [*options, shown]
        _set(self.lesson_choice, shown)
        self.lesson_step.content = "" if name is None else f"**{html.escape(title)}**  \nstep {index + 1} of {total}"

    def show_endpoint(self, which: str, xy: tuple[float, float]) -> None:
        """Show a place to two decimals (a dragged handle lands anywhere: 29.1458416... is noise)."""
        shown = (round(float(xy[0]), 2), round(float(xy[1]), 2))
        widget = self.endpoints[which]
        if tuple(float(v) for v in widget.value) != shown:
            _set(widget, shown)

    def show_settings(self, values: Mapping[str, Any], pruning: Pruning) -> None:
        _set(self.field_choice, values.get("field") or _DEFAULTS.field)
        for key, widget in self.numbers.items():
            default = getattr(_DEFAULTS, key) if key == "cutoff_cells" else 0.0
            _set(widget, float(values.get(key) or default))
        radius = float(values.get("robot_radius") or 0.0)
        self.radius.max = max(float(self.radius.max), radius)
        _set(self.radius, radius)
        _set(self.descents, next(label for label, n in DESCENTS.items() if n == values.get("descents")))
        _set(self.pruning, PRUNING_LABELS[pruning])

    def show_radius_range(self, limit: float) -> None:
        """The radius slider spans 0 to half of `limit` (the largest radius the bounds could take)."""
        top = float(f"{limit / 2:.2g}")
        self.radius.max = max(top, float(self.radius.value))
        self.radius.step = float(f"{top / 200:.1g}")

    def show_selection(self, selected: int | None) -> None:
        self.delete_button.disabled = selected is None
        self.edit.show_selection(selected)

    def show_layers(self, names: Sequence[str]) -> None:
        for key, box in self.layers.items():
            _set(box, key in names)

    def show_replay(self, total: int | None) -> None:
        """Replay controls for a timeline of `total` events (None: no replay, the controls disabled)."""
        self.replay_slider.disabled = total is None
        if total is None:
            _set(self.replay_slider, 0)
            self.replay_slider.max = 1
            self.narration.content = ""
        else:
            self.replay_slider.max = max(total, 1)
            _set(self.replay_slider, 0)

    def show_replay_frame(self, done: int, text: str) -> None:
        if int(self.replay_slider.value) != done:
            _set(self.replay_slider, done)
        # The step number rides along as an attribute: `dapf shot` waits for it (the scene's
        # messages of this step were sent before it, on the same connection).
        self.narration.content = (f"<div data-dapf-replay='{done}' style='font-size:{0.9 * self.scale:.2f}em'>"
                                  f"{html.escape(text)}</div>")

    def show_status(self, text: str) -> None:
        self.status.content = text

    def show_error(self, text: str) -> None:
        self.status.content = f"**error:** {html.escape(text)}"

    def present(self, scale: float) -> None:
        """Text at `scale` (1: normal): this panel's own text, and the labels of every button,
        box and field of the page (a style sheet: viser gives its controls one small size)."""
        self.scale = scale
        self.controls_style.content = "" if scale == 1.0 else controls_css(scale)
        if bool(self.presentation.value) != (scale > 1.0):  # set by the program (a follower, a lesson): the box says so
            _set(self.presentation, scale > 1.0)

    def show_stats(self, plans: Any, potential_range: tuple[float, float] | None) -> None:
        self.stats.content = stats_html(plans, self.scale)
        low, high = potential_range or (None, None)
        self.legend.content = legend_html(low, high, scale=self.scale)
