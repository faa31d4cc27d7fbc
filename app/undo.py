"""Undo and redo for a tab: every valid change recorded as a step, any step restored exactly.

A part of `Session` (which holds the state, the lock and the re-plan cycle; `history.py` is the
pure history itself), kept here so each file holds one concept.
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Mapping
from typing import Any

from dapf_core import FieldParams, Scenario

from .history import History
from .tabview import TabView


class Undo:
    """The undo events of a session (mixed into Session, whose __init__ sets these attributes)."""

    scenario: Scenario
    values: Mapping[str, Any]
    pruning: Any
    params: FieldParams
    origin: str
    original: Scenario
    edited: bool
    selected: int | None
    view: TabView | None
    history: History
    _drag_ring: tuple[int, Any] | None
    _lock: threading.RLock

    # Provided by the other parts of Session (annotations only: nothing here shadows them).
    _refuse: Callable[..., bool]  # Edits
    _set_scenario: Callable[..., None]  # Session: (scenario, frame_camera)
    _changed: Callable[[], None]  # Session: re-plan
    selection_changed: Callable[[], None]  # Reshape
    drop_last_point: Callable[[], bool]  # Tools

    def _state(self) -> tuple:
        """What an undo step restores: the scenario, the parameters and where the scenario came from."""
        return (self.scenario, tuple(sorted(self.values.items())), self.pruning, self.origin, self.original, self.edited)

    def _record(self, group: Any = None) -> None:
        """The state changed validly: the one before it becomes an undo step (a `group` of events: one step)."""
        self.history.record(self._state(), group)
        if self.view is not None:
            self.view.show_history(self.history.can_undo, self.history.can_redo)

    def end_group(self) -> None:
        """A drag or a slider let go: the next change is an undo step of its own."""
        with self._lock:
            self.history.close_group()

    def undo(self) -> bool:
        """Back to the state before the last edit (an unfinished drawing loses its last point first)."""
        with self._lock:
            if self.drop_last_point():
                return True
            return self._restore(self.history.undo(), "nothing to undo")

    def redo(self) -> bool:
        with self._lock:
            return self._restore(self.history.redo(), "nothing to redo")

    def _restore(self, state: tuple | None, empty: str) -> bool:
        if state is None:
            return self._refuse(empty)
        scenario, values, pruning, self.origin, self.original, self.edited = state
        self.values, self.pruning = dict(values), pruning
        self.params = FieldParams.from_values(self.values)
        if self.view is not None:
            self.view.show_settings(self.values, self.pruning)
        if scenario.bounds != self.scenario.bounds:  # another scene (a load undone): drawn and framed afresh
            self._set_scenario(scenario, frame_camera=True)
        else:  # drawn in place, the selection kept where it still exists
            self.scenario, self._drag_ring = scenario, None
            if self.selected is not None and self.selected >= len(scenario.obstacles):
                self.selected = None
            self.selection_changed()
            if self.view is not None:
                self.view.show_obstacles(scenario, self.selected)
                for which in ("start", "goal"):
                    self.view.show_endpoint(which, getattr(scenario, which), True)
                self.view.show_origin(self.origin_label)  # type: ignore[attr-defined]
            self._changed()
        if self.view is not None:
            self.view.show_history(self.history.can_undo, self.history.can_redo)
        return True
