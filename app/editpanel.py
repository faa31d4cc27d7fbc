"""The Edit folder's drawing and reshaping controls: the tools, their hint and Finish, the wall's
thickness and the snap step, rotate / scale / duplicate / delete vertex of the selected
obstacle, Undo and Redo (also Ctrl+Z and Ctrl+Shift+Z, through viser's command hotkeys)."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, Protocol

import viser

TOOL_BUTTONS = {"Square": "square", "Rectangle": "rectangle", "Polygon": "polygon", "Wall": "wall"}


class EditEvents(Protocol):
    """What these controls report: the session's methods of the same names."""

    def set_tool(self, tool: str | None) -> bool: ...
    def finish(self) -> bool: ...
    def set_drawing(self, thickness: float | None = None, snap: float | None = None) -> bool: ...
    def undo(self) -> bool: ...
    def redo(self) -> bool: ...
    def transform_selected(self, degrees: float, factor: float) -> bool: ...
    def duplicate_selected(self) -> bool: ...
    def delete_vertex(self) -> bool: ...


def _user(handler: Callable[[], Any]) -> Callable[[Any], None]:
    """A widget callback for the user's changes only (client None: the program set the value)."""
    def callback(event: Any) -> None:
        if getattr(event, "client", None) is not None:
            handler()
    return callback


def _button(handler: Callable[[str], Any]) -> Callable[[Any], None]:
    """A button group's callback: `handler` gets the button's text (its answer is the session's to show)."""
    def callback(event: Any) -> None:
        handler(str(event.target.value))
    return callback


def _command(handler: Callable[[], Any]) -> Callable[[Any], None]:
    def callback(_: Any) -> None:
        handler()
    return callback


class EditControls:
    """Built inside the panel's Edit folder on `gui`; `events` hears them."""

    def __init__(self, gui: viser.GuiApi, events: EditEvents):
        self.hint = gui.add_markdown("")
        self.tools = gui.add_button_group("Draw", list(TOOL_BUTTONS))
        self.tools.on_click(_button(lambda name: events.set_tool(TOOL_BUTTONS[name])))
        self.shape = gui.add_button_group("Shape", ["Finish", "Stop drawing"])
        self.shape.on_click(_button(lambda name: events.finish() if name == "Finish" else events.set_tool(None)))
        self.thickness = gui.add_number("Wall thickness", 0.0, min=0.0, step=0.5, hint="0: 2% of the scene's shorter side")
        self.thickness.on_update(_user(lambda: events.set_drawing(thickness=float(self.thickness.value) or None)))
        self.snap = gui.add_number("Snap to grid", 0.0, min=0.0, step=1.0, hint="grid step for clicks; 0: off")
        self.snap.on_update(_user(lambda: events.set_drawing(snap=float(self.snap.value))))
        self.undo = gui.add_button("Undo", disabled=True, hint="Ctrl+Z")
        self.undo.on_click(_command(events.undo))
        self.redo = gui.add_button("Redo", disabled=True, hint="Ctrl+Shift+Z")
        self.redo.on_click(_command(events.redo))
        self.rotate = gui.add_slider("Rotate (deg)", -180.0, 180.0, 1.0, 0.0, disabled=True)
        self.scale = gui.add_slider("Scale (x)", 0.2, 5.0, 0.05, 1.0, disabled=True)
        for slider in (self.rotate, self.scale):
            slider.on_update(_user(lambda: events.transform_selected(float(self.rotate.value), float(self.scale.value))))
        self.selected_buttons = gui.add_button_group("Selected", ["Duplicate", "Delete vertex"])
        self.selected_buttons.on_click(
            _button(lambda name: events.duplicate_selected() if name == "Duplicate" else events.delete_vertex()))
        # Hotkeys reach the server as commands of viser's command palette (Ctrl/Cmd+K lists them).
        gui.add_command("Undo", hotkey="Z", modifier="cmd/ctrl").on_trigger(_command(events.undo))
        gui.add_command("Redo", hotkey="Z", modifier="cmd/ctrl+shift").on_trigger(_command(events.redo))

    def show_tool(self, tool: str | None, hint: str) -> None:
        name = next((label for label, key in TOOL_BUTTONS.items() if key == tool), None)
        self.hint.content = f"**{name}:** {hint}" if name else hint

    def show_drawing(self, placed: int, thickness: float) -> None:
        if float(self.thickness.value) == 0.0:
            self.thickness.hint = f"0: 2% of the scene's shorter side ({thickness:.3g} here)"

    def show_history(self, can_undo: bool, can_redo: bool) -> None:
        self.undo.disabled, self.redo.disabled = not can_undo, not can_redo

    def show_transform(self, degrees: float, factor: float) -> None:
        for slider, value in ((self.rotate, degrees), (self.scale, factor)):
            if float(slider.value) != value:
                slider.value = value  # type: ignore[misc]

    def show_selection(self, selected: int | None) -> None:
        self.rotate.disabled = self.scale.disabled = selected is None
