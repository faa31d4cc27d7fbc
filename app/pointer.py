"""What the pointer does in a tab's scene: drags of start's and goal's handles, of obstacles and of
vertex handles, clicks for the drawing tools (the ground point under the pointer, exactly as a
Shift+click's square) and the rectangle tool's box; reported through `SceneEvents` in scenario
units. A part of `Scene` (which holds the scenario, the surface and the client)."""

from __future__ import annotations

import threading
from collections.abc import Sequence
from typing import Any, Protocol

import numpy as np
import viser

from dapf_core import Scenario

from .surface import SurfaceGrid
from .world import ray_heightfield, ray_plane, screen_ray, to_scenario, world_scale


class SceneEvents(Protocol):
    """What the scene reports, in scenario units: the session's methods of the same names."""

    def drag_endpoint(self, which: str, xy: Sequence[float]) -> bool: ...
    def drag_obstacle(self, index: int, phase: str, dx: float = 0.0, dy: float = 0.0) -> bool: ...
    def select(self, index: int | None) -> None: ...
    def add_obstacle(self, center: Sequence[float] | None = None) -> bool: ...
    def ground_click(self, xy: Sequence[float] | None, shift: bool = False) -> bool: ...
    def rectangle(self, a: Sequence[float] | None, b: Sequence[float] | None) -> bool: ...
    def drag_vertex(self, index: int, vertex: int, phase: str, xy: Sequence[float] = (0.0, 0.0)) -> bool: ...
    def choose_vertex(self, index: int, vertex: int | None) -> None: ...
    def insert_vertex_at(self, index: int, edge: int, xy: Sequence[float] | None = None) -> bool: ...
    def end_group(self) -> None: ...


class Pointer:
    """The pointer's part of the scene (mixed into Scene, whose __init__ sets these attributes)."""

    client: viser.ClientHandle
    scenario: Scenario | None
    grid: SurfaceGrid | None
    tool: str | None
    _events: SceneEvents
    _pointer_lock: threading.Lock
    _drag_grab: tuple[int, np.ndarray] | None
    _vertex_grab: tuple[int, int, np.ndarray, np.ndarray] | None

    @property
    def flat(self) -> bool:
        raise NotImplementedError  # Scene

    def show_tool(self, tool: str | None) -> None:
        """The active tool: plain clicks go to it; the rectangle tool also takes a box dragged on the canvas."""
        if (tool == "rectangle") != (self.tool == "rectangle"):
            if tool == "rectangle":
                self.client.scene.on_rect_select()(self._rect_selected)
            else:
                self.client.scene.remove_rect_select_callback(self._rect_selected)
        self.tool = tool

    def _handle_event(self, which: str, event: Any) -> None:
        # viser runs callbacks on a thread pool: two drag events may be handled at once. Reading the
        # handle's position and reporting it under one lock makes the last report the newest place
        # (an older event's callback can no longer report its older position after a newer one).
        with self._pointer_lock:
            self._handle_moved(which, event.target.position)
            if getattr(event, "phase", None) == "end":
                self._events.end_group()  # the next drag is an undo step of its own

    def _handle_moved(self, which: str, position: Sequence[float]) -> None:
        if self.scenario is not None:
            self._events.drag_endpoint(which, tuple(float(v) for v in to_scenario(self.scenario.bounds, position)))

    def obstacle_clicked(self, k: int, _: Any) -> None:
        if self.tool is None:  # while drawing, a click on an obstacle is a point of the shape (_plain_click)
            self._events.select(k)

    def vertex_clicked(self, k: int, v: int, _: Any) -> None:
        if self.tool is None:
            self._events.choose_vertex(k, v)

    def edge_clicked(self, k: int, e: int, _: Any) -> None:
        if self.tool is None:
            self._events.insert_vertex_at(k, e)

    def vertex_dragged(self, k: int, v: int, event: Any) -> None:
        """Drag a vertex handle: the vertex follows the pointer's ray in the grab point's plane."""
        if self.scenario is None or k >= len(self.scenario.obstacles) or v >= len(self.scenario.obstacles[k]):
            return
        if event.phase == "start":
            self._vertex_grab = (k, v, np.asarray(self.scenario.obstacles[k][v], float),
                                 np.asarray(event.start_position, dtype=float))
            self._events.drag_vertex(k, v, "start")
            return
        if self._vertex_grab is None or self._vertex_grab[:2] != (k, v):
            return
        delta = self._drag_delta(self._vertex_grab[3], event.end_position)
        xy = self._vertex_grab[2] + delta
        phase = "end" if event.phase == "end" else "update"
        if phase == "end":
            self._vertex_grab = None
        self._events.drag_vertex(k, v, phase, (float(xy[0]), float(xy[1])))

    def _drag_delta(self, grab: np.ndarray, end_position: Any) -> np.ndarray:
        """Scenario units the pointer moved from the grab point, in the grab point's horizontal plane."""
        assert self.scenario is not None
        eye = np.asarray(self.client.camera.position, dtype=float)
        end = np.asarray(end_position, dtype=float)
        point = ray_plane(eye, end - eye, float(grab[2]))
        point = end if point is None else point
        return (point[:2] - grab[:2]) / world_scale(self.scenario.bounds)

    def obstacle_dragged(self, k: int, event: Any) -> None:
        """Drag an obstacle in the ground plane: the pointer's ray meets the grab point's height."""
        if self.scenario is None:
            return
        if event.phase == "start":
            self._drag_grab = (k, np.asarray(event.start_position, dtype=float))
            self._events.drag_obstacle(k, "start")
            return
        if self._drag_grab is None or self._drag_grab[0] != k:
            return
        delta = self._drag_delta(self._drag_grab[1], event.end_position)
        phase = "end" if event.phase == "end" else "update"
        if phase == "end":
            self._drag_grab = None
        self._events.drag_obstacle(k, phase, float(delta[0]), float(delta[1]))

    def ground_point(self, origin, direction) -> tuple[float, float] | None:
        """The scenario point a pointer ray shows: where it meets the visible surface (or the ground)."""
        if self.scenario is None:
            return None
        hit = None
        if not self.flat and self.grid is not None:
            b = self.scenario.bounds
            s = world_scale(b)
            hit = ray_heightfield(origin, direction, (self.grid.xs - b[0]) * s, (self.grid.ys - b[1]) * s, self.grid.z)
        if hit is None:
            hit = ray_plane(origin, direction, 0.0)
        if hit is None:
            return None
        xy = to_scenario(self.scenario.bounds, hit)
        return float(xy[0]), float(xy[1])

    def _shift_click(self, event: Any) -> None:
        self._events.ground_click(self.ground_point(event.ray_origin, event.ray_direction), shift=True)

    def _plain_click(self, event: Any) -> None:
        if self.tool is not None:
            self._events.ground_click(self.ground_point(event.ray_origin, event.ray_direction))

    def screen_ground(self, u: float, v: float) -> tuple[float, float] | None:
        """The scenario point under canvas point (u, v) (0 to 1, from the top left)."""
        cam = self.client.camera
        direction = screen_ray(cam.position, cam.look_at, cam.up_direction, float(cam.fov), float(cam.aspect), u, v)
        return self.ground_point(np.asarray(cam.position, dtype=float), direction)

    def _rect_selected(self, event: Any) -> None:
        (u0, v0), (u1, v1) = event.screen_min, event.screen_max
        self._events.rectangle(self.screen_ground(u0, v0), self.screen_ground(u1, v1))
