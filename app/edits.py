"""What a tab's edits mean: start, goal and obstacles moved, added, removed, selected; a refused
edit keeps the last valid scenario and says why. A part of `Session` (which holds the state,
the lock and the re-plan cycle), kept here so each file holds one concept."""

from __future__ import annotations

import threading
from collections.abc import Callable, Sequence
from typing import Any

from dapf_core import Scenario, ScenarioError, add_square, clear_obstacles, free_spot, remove_obstacle, translate_obstacle

from .tabview import TabView


class Edits:
    """The edit events of a session (mixed into Session, whose __init__ sets these attributes)."""

    scenario: Scenario
    selected: int | None
    view: TabView | None
    error: str | None
    drag_events: int
    _drag_ring: tuple[int, Any] | None
    _lock: threading.RLock
    selection_changed: Callable[[], None]  # Reshape: rotate and scale start again

    def _edited(self, group: Any = None) -> None:
        raise NotImplementedError  # Session: the scenario was edited, re-plan it (an undo step of `group`)

    def end_group(self) -> None:
        raise NotImplementedError  # Session: a drag ended, the next edit is an undo step of its own

    def _clear_error(self) -> None:
        raise NotImplementedError  # Session: a valid state, the error shown goes

    def _refuse(self, text: str, persistent: bool = False) -> bool:
        """A refused change; the last valid state stays. While the screen shows something invalid
        (`persistent`: a handle dragged into an obstacle, paths of a failed plan) the message and
        greyed paths stay until the next valid state; otherwise (a typed value, put back; a bad
        file) the message is a notice and nothing is greyed."""
        if self.view is None:
            return False
        if persistent:
            self.error = text
            self.view.show_error(text)
            self.view.grey_paths()
        else:
            self.view.show_notice(text)
        return False

    def _edit(self, change: Callable[[], Scenario], persistent: bool = False) -> Scenario | None:
        try:
            return change()
        except ScenarioError as exc:
            self._refuse(f"{exc.field}: {exc.problem}" if exc.source == "edit" else str(exc), persistent)
            return None

    def move_endpoint(self, which: str, xy: Sequence[float], move_handle: bool = True, group: Any = None) -> bool:
        """Move start or goal (typed or by the API; `move_handle` False: by its drag handle, which
        stays where the pointer left it); an invalid place is refused and the widget and the
        marker go back to the last valid place."""
        with self._lock:
            # A drag's marker and typed coordinates follow the plans shown (show_plans), not each
            # of its events: at hundreds of events a second the event side only validates.
            shown = self.view if move_handle else None
            target = (float(xy[0]), float(xy[1]))
            if target == tuple(getattr(self.scenario, which)):  # unchanged: nothing to plan, no error to keep
                self._clear_error()
                if shown is not None:
                    shown.show_endpoint(which, target, move_handle)
                return True
            scenario = self._edit(lambda: self.scenario.with_endpoint(which, target), persistent=not move_handle)
            if scenario is None:
                if shown is not None:
                    shown.show_endpoint(which, getattr(self.scenario, which), move_handle)
                return False
            self.scenario = scenario
            if shown is not None:
                shown.show_endpoint(which, target, move_handle)
            self._edited(group)
            return True

    def drag_endpoint(self, which: str, xy: Sequence[float]) -> bool:
        """A drag event of start's or goal's handle: validated here (cheap), planned by the worker.
        `drag_events` counts the events handled (a waiter seeing the count has seen their effect)."""
        with self._lock:
            moved = self.move_endpoint(which, xy, move_handle=False, group=("endpoint", which))
            self.drag_events += 1
            return moved

    def move_obstacle(self, index: int, dx: float, dy: float, original: Any = None, dragging: bool = False) -> bool:
        """Translate one obstacle by (dx, dy) from `original` (its ring when a drag began; default now)."""
        with self._lock:
            scenario = self._edit(lambda: translate_obstacle(self.scenario, index, dx, dy, original), dragging)
            if scenario is None:
                return False
            if scenario.obstacles != self.scenario.obstacles:  # a drag's end repeats its last move: nothing new
                self.scenario = scenario
                self._edited(("obstacle", index) if dragging else None)
            return True

    def drag_obstacle(self, index: int, phase: str, dx: float = 0.0, dy: float = 0.0) -> bool:
        """A drag of obstacle `index` ("start", "update" or "end") by (dx, dy) from where it began."""
        with self._lock:
            if phase == "start":
                if not 0 <= index < len(self.scenario.obstacles):
                    return False
                self.select(index)
                self.end_group()  # each drag is an undo step of its own
                self._drag_ring = (index, self.scenario.obstacles[index])
                return True
            if self._drag_ring is None or self._drag_ring[0] != index:
                return False
            moved = self.move_obstacle(index, dx, dy, self._drag_ring[1], dragging=True)
            if phase == "end":
                self.end_group()
            if phase == "end" and not moved:
                self._clear_error()  # dropped where it may not go: back at its last valid place, nothing invalid shown
            if self.view is not None:
                if phase == "end":
                    self._drag_ring = None
                    self.view.show_obstacles(self.scenario, self.selected)  # redrawn in place, offset reset
                elif moved:
                    self.view.show_obstacle_offset(index, dx, dy)
            return moved

    def add_obstacle(self, center: Sequence[float] | None = None) -> bool:
        """Add a square at `center` (scenario units), or at a free spot near the middle; selects it."""
        with self._lock:
            where = center if center is not None else free_spot(self.scenario)
            scenario = self._edit(lambda: add_square(self.scenario, where))
            return scenario is not None and self._replace_obstacles(scenario, len(scenario.obstacles) - 1)

    def delete_selected(self) -> bool:
        with self._lock:
            if self.selected is None:
                return self._refuse("select an obstacle first (click it)")
            index = self.selected
            scenario = self._edit(lambda: remove_obstacle(self.scenario, index))
            return scenario is not None and self._replace_obstacles(scenario, None)

    def clear_obstacles(self) -> bool:
        with self._lock:
            scenario = self._edit(lambda: clear_obstacles(self.scenario))
            return scenario is not None and self._replace_obstacles(scenario, None)

    def _replace_obstacles(self, scenario: Scenario, select: int | None, group: Any = None) -> bool:
        if select != self.selected:
            self.selection_changed()
        self.scenario = scenario
        self.selected = select
        if self.view is not None:
            self.view.show_obstacles(scenario, select)
        self._edited(group)
        return True

    def select(self, index: int | None) -> None:
        """Select obstacle `index` (None: nothing); out-of-range indices select nothing."""
        with self._lock:
            if index is not None and not 0 <= index < len(self.scenario.obstacles):
                index = None
            old, self.selected = self.selected, index
            if old != index:
                self.selection_changed()
            if self.view is not None and old != index:
                self.view.show_selection(self.scenario, old, index)
