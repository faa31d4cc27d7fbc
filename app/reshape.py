"""Reshaping the selected obstacle: its vertices dragged, inserted, deleted; rotated and scaled
about its centroid; duplicated. Each is validated like any edit (refused: a notice, the last
valid scene kept) and is one undo step. A part of `Session`, like `Edits`."""

from __future__ import annotations

import threading
from collections.abc import Callable, Sequence
from typing import Any

from dapf_core import (
    Scenario,
    delete_vertex,
    duplicate_obstacle,
    insert_vertex,
    move_vertex,
    transform_obstacle,
)

from .tabview import TabView


class Reshape:
    """The reshaping events of a session (mixed into Session, whose __init__ calls `init_reshape`)."""

    scenario: Scenario
    selected: int | None
    view: TabView | None
    _lock: threading.RLock
    _refuse: Callable[..., bool]  # Edits
    _clear_error: Callable[[], None]  # Session
    _edit: Callable[..., Scenario | None]  # Edits
    _replace_obstacles: Callable[..., bool]  # Edits
    end_group: Callable[[], None]  # Session
    select: Callable[[int | None], None]  # Edits

    def init_reshape(self) -> None:
        self.vertex: int | None = None  # the selected obstacle's chosen vertex (Delete vertex acts on it)
        self.transform = (0.0, 1.0)  # degrees and factor the panel shows, from `_base`
        self._base: tuple[int, Any] | None = None  # obstacle and its ring when rotate/scale began
        self.vertex_drag: tuple[int, int] | None = None






    def _selected(self) -> int | None:
        if self.selected is None or self.selected >= len(self.scenario.obstacles):
            self._refuse("select an obstacle first (click it)")
            return None
        return self.selected

    def selection_changed(self) -> None:
        """Another obstacle (or none) selected: rotate and scale start again from 0 and 1."""
        self.vertex, self._base, self.transform = None, None, (0.0, 1.0)
        if self.view is not None:
            self.view.show_transform(*self.transform)

    def _reshaped(self, scenario: Scenario | None, index: int, group: Any = None, keep_base: bool = False) -> bool:
        if scenario is None:
            return False
        if not keep_base:
            self._base, self.transform = None, (0.0, 1.0)
            if self.view is not None:
                self.view.show_transform(*self.transform)
        return self._replace_obstacles(scenario, index, group)

    def transform_selected(self, degrees: float, factor: float) -> bool:
        """The selected obstacle rotated by `degrees` and scaled by `factor` about its centroid, both
        from its shape when these controls were first moved (a refused value: the controls go back)."""
        with self._lock:
            index = self._selected()
            if index is None:
                return False
            if self._base is None or self._base[0] != index:
                self._base = (index, self.scenario.obstacles[index])
                self.end_group()
            base = self._base[1]
            scenario = self._edit(lambda: transform_obstacle(self.scenario, index, degrees, factor, base))
            if scenario is None:
                if self.view is not None:
                    self.view.show_transform(*self.transform)
                return False
            self.transform = (float(degrees), float(factor))
            return self._reshaped(scenario, index, ("transform", index), keep_base=True)

    def choose_vertex(self, index: int, vertex: int | None) -> None:
        """A vertex handle clicked: obstacle `index` selected, `vertex` the one Delete vertex removes."""
        with self._lock:
            if self.selected != index:
                self.select(index)
            self.vertex = vertex
            if self.view is not None:
                self.view.show_vertex(vertex)

    def drag_vertex(self, index: int, vertex: int, phase: str, xy: Sequence[float] = (0.0, 0.0)) -> bool:
        """A drag ("start", "update", "end") of obstacle `index`'s vertex to ground point `xy`;
        an invalid place greys the paths until the next valid one, the last valid shape kept."""
        with self._lock:
            if phase == "start":
                if not (0 <= index < len(self.scenario.obstacles) and 0 <= vertex < len(self.scenario.obstacles[index])):
                    return False
                self.end_group()
                self.vertex_drag = (index, vertex)
                self.vertex = vertex
                return True
            if self.vertex_drag != (index, vertex):
                return False
            target = (float(xy[0]), float(xy[1]))
            moved = True
            if self.scenario.obstacles[index][vertex] != target:
                scenario = self._edit(lambda: move_vertex(self.scenario, index, vertex, target), persistent=True)
                moved = self._reshaped(scenario, index, ("vertex", index, vertex))
            if phase == "end":
                self.vertex_drag = None
                self.end_group()
                if not moved:
                    self._clear_error()
                    if self.view is not None:
                        self.view.show_obstacles(self.scenario, self.selected)  # the handle back at its valid place
            return moved

    def insert_vertex_at(self, index: int, edge: int, xy: Sequence[float] | None = None) -> bool:
        """A new vertex on obstacle `index`'s edge `edge` (vertex edge to edge + 1), at `xy` or its middle."""
        with self._lock:
            scenario = self._edit(lambda: insert_vertex(self.scenario, index, edge, xy))
            ok = self._reshaped(scenario, index)
            if ok:
                self.vertex = edge + 1
            return ok

    def delete_vertex(self) -> bool:
        """Remove the chosen vertex of the selected obstacle (never below 3)."""
        with self._lock:
            index = self._selected()
            if index is None:
                return False
            if self.vertex is None:
                return self._refuse("click one of the selected obstacle's vertex handles first")
            vertex = self.vertex
            scenario = self._edit(lambda: delete_vertex(self.scenario, index, vertex))
            ok = self._reshaped(scenario, index)
            if ok:
                self.vertex = None
            return ok

    def duplicate_selected(self) -> bool:
        """A copy of the selected obstacle beside it, selected."""
        with self._lock:
            index = self._selected()
            if index is None:
                return False
            scenario = self._edit(lambda: duplicate_obstacle(self.scenario, index))
            return scenario is not None and self._reshaped(scenario, len(scenario.obstacles) - 1)
