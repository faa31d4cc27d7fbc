"""The drawing tools of a tab (wall, polygon, rectangle, square): one active at a time, fed the
ground points of clicks; what they build is added like any edit (refused: a notice, the points
placed so far kept). A part of `Session`, like `Edits`."""

from __future__ import annotations

import math
import threading
from collections.abc import Callable, Sequence
from typing import Any

from dapf_core import (
    Scenario,
    add_ring,
    default_wall_thickness,
    polygon_ring,
    rectangle_ring,
    snap_point,
    wall_ring,
)

from .tabview import TabView

TOOLS = ("square", "rectangle", "polygon", "wall")
HINTS = {
    None: "Drag start, goal or an obstacle; click an obstacle to select it; Shift+click the ground adds a square.",
    "square": "Click the ground: a square there (Shift+click does it with any tool).",
    "rectangle": "Click two opposite corners, or drag a box in the Plan view.",
    "polygon": "Click the vertices in order; click the first again, or Finish, to close it.",
    "wall": "Click the wall's corners (a U: 4 clicks); Finish ends it.",
}
CLOSE_FRACTION = 0.02  # a polygon click this close to its first vertex (of the scene's shorter side) closes it


class Tools:
    """The drawing tools of a session (mixed into Session, whose __init__ calls `init_tools`)."""

    scenario: Scenario
    view: TabView | None
    _lock: threading.RLock
    _refuse: Callable[..., bool]  # Edits
    _edit: Callable[..., Scenario | None]  # Edits
    _replace_obstacles: Callable[..., bool]  # Edits
    add_obstacle: Callable[..., bool]  # Edits

    def init_tools(self) -> None:
        self.tool: str | None = None  # the active tool (None: the pointer drags and selects)
        self.points: list[tuple[float, float]] = []  # the unfinished shape's points, scenario units
        self.wall_thickness: float | None = None  # None: default_wall_thickness of the scenario
        self.snap_step = 0.0  # 0: clicks land where they are; else on a grid this far apart





    @property
    def thickness(self) -> float:
        return self.wall_thickness if self.wall_thickness is not None else default_wall_thickness(self.scenario)

    def set_tool(self, tool: str | None) -> bool:
        """Make `tool` the active one (None: none); an unfinished shape is dropped."""
        with self._lock:
            if tool is not None and tool not in TOOLS:
                return self._refuse(f"tool: unknown {tool!r} (known: {', '.join(TOOLS)})")
            self.tool, self.points = tool, []
            if self.view is not None:
                self.view.show_tool(tool, HINTS[tool])
            self._show_points()
            return True

    def set_drawing(self, thickness: float | None = None, snap: float | None = None) -> bool:
        """The wall's thickness (> 0) and the snapping step (>= 0, 0: off); a bad value is refused."""
        with self._lock:
            if thickness is not None:
                if not (math.isfinite(thickness) and thickness > 0):
                    return self._refuse(f"wall thickness: must be a positive number, got {thickness:g}")
                self.wall_thickness = float(thickness)
            if snap is not None:
                if not (math.isfinite(snap) and snap >= 0):
                    return self._refuse(f"snap: must be a number >= 0, got {snap:g}")
                self.snap_step = float(snap)
            return True

    def _show_points(self) -> None:
        if self.view is not None:
            self.view.show_drawing(self.tool, tuple(self.points), self.thickness)

    def ground_click(self, xy: Sequence[float] | None, shift: bool = False) -> bool:
        """A click at ground point `xy` (None: the pointer showed no ground, e.g. above the horizon)
        for the active tool (`shift`: a square whatever the tool)."""
        with self._lock:
            if self.tool is None and not shift:
                return False
            if xy is None:
                return self._refuse("the click missed the ground (it pointed above the horizon): click on the "
                                    "ground or the surface; nothing was added")
            point = snap_point(self.scenario, xy, self.snap_step)
            x0, y0, x1, y1 = self.scenario.bounds
            if not (x0 <= point[0] <= x1 and y0 <= point[1] <= y1):
                return self._refuse(f"the click at ({point[0]:.2f}, {point[1]:.2f}) lies outside the bounds; "
                                    "nothing was added")
            if shift or self.tool == "square":
                return self.add_obstacle(point)
            if self.tool == "rectangle" and self.points:
                return self._build(lambda: rectangle_ring(self.points[0], point))
            if self.tool == "polygon" and self.points and self._near_first(point):
                return self.finish()
            self.points.append(point)
            self._show_points()
            return True

    def _near_first(self, point: tuple[float, float]) -> bool:
        first = self.points[0]
        return math.dist(first, point) <= CLOSE_FRACTION * min(self.scenario.width, self.scenario.height)

    def rectangle(self, a: Sequence[float] | None, b: Sequence[float] | None) -> bool:
        """A box dragged on the screen, its corners' ground points (None: off the ground)."""
        with self._lock:
            if a is None or b is None:
                return self._refuse("the box's corners missed the ground: drag it over the ground; nothing was added")
            pa = snap_point(self.scenario, a, self.snap_step)
            pb = snap_point(self.scenario, b, self.snap_step)
            self.points = []
            return self._build(lambda: rectangle_ring(pa, pb))

    def finish(self) -> bool:
        """Finish the shape under way (a wall, a polygon); refused: a notice, its points kept."""
        with self._lock:
            if self.tool == "wall":
                thickness = self.thickness
                return self._build(lambda: wall_ring(self.points, thickness))
            if self.tool == "polygon":
                return self._build(lambda: polygon_ring(self.points))
            if self.tool == "rectangle":
                return self._refuse(f"rectangle: click its second corner ({len(self.points)} of 2 placed)")
            return self._refuse("nothing to finish: choose Wall or Polygon and click on the ground")

    def _build(self, ring: Callable[[], Any]) -> bool:
        scenario = self._edit(lambda: add_ring(self.scenario, ring()))
        if scenario is None:
            return False
        self.points = []
        self._show_points()
        return self._replace_obstacles(scenario, len(scenario.obstacles) - 1)

    def drop_last_point(self) -> bool:
        """Undo while drawing: the last point placed goes (True if there was one)."""
        if not self.points:
            return False
        self.points.pop()
        self._show_points()
        return True
