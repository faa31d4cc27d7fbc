"""The tab's 3D scene: the bounds, the drag handles and the camera, the registered layers
(dapf.layers: obstacles, markers, the potential surface, paths, minima, graph, replay) and what
the pointer does.

Everything drawn at a scenario point stands at the height of the surface there (`height_at`),
so a path ends at its marker and a minimum's dot sits where the descent stopped; with the
surface hidden, or in the plan view, everything lies on the ground. The scene reports what the
pointer does through `SceneEvents`, in scenario units.
"""

from __future__ import annotations

import threading
from collections.abc import Sequence
from functools import partial
from typing import Any, Protocol

import numpy as np
import viser

from dapf_core import Plans, Scenario

from . import layers as layer_kinds
from .camera import Camera
from .layers.drawing import DrawingLayer
from .layers.graph import GraphLayer
from .layers.markers import MarkersLayer
from .layers.obstacles import ObstaclesLayer
from .layers.stack import LayerStack
from .style import LABEL_HEIGHT, PATH_LIFT, ROBOT_COLOR, SURFACE_HEIGHT
from .surface import SurfaceGrid, drape, surface_grid
from .world import ray_heightfield, ray_plane, scene_size, screen_ray, to_scenario, to_scene, world_scale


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


class Scene:
    """One tab's scene on `client`; `events` hears the pointer."""

    def __init__(self, client: viser.ClientHandle, events: SceneEvents):
        self.client = client
        self._events = events
        self.scenario: Scenario | None = None  # the scenario whose static parts are drawn
        self.selected: int | None = None
        self.handles: dict[str, viser.TransformControlsHandle] = {}  # drag handles of start and goal
        self.bounds_frame: viser.LineSegmentsHandle | None = None
        self._serial = 0  # makes node names unique: a node replaced under one name twice in quick succession can vanish
        self.endpoints: dict[str, tuple[float, float]] = {}
        self.grid: SurfaceGrid | None = None  # the surface of the last plan
        self.potential_range: tuple[float, float] | None = None
        self.drawn: tuple[Scenario, Plans] | None = None  # the last plan shown (redrawn when heights change)
        self.greyed = False
        self.robot: viser.IcosphereHandle | None = None
        self.layers: set[str] = set(layer_kinds.default_toggles())  # the names of the layers shown
        self.camera = Camera(client)
        self.handles_visible = True
        self.replaying = False  # a replay of the method is on screen: the layers that step aside are hidden
        self._drag_grab: tuple[int, np.ndarray] | None = None  # obstacle and the scene point grabbed
        self._vertex_grab: tuple[int, int, np.ndarray, np.ndarray] | None = None  # obstacle, vertex, its place, grab point
        self.tool: str | None = None  # the active drawing tool (plain clicks go to it)
        self.drawing: tuple[tuple[float, float], ...] = ()  # the unfinished shape's points
        self.vertex: int | None = None  # the selected obstacle's chosen vertex
        self._pointer_lock = threading.Lock()
        self.stack = LayerStack(self, layer_kinds.REGISTRY)  # one of each registered layer, drawn alike
        self.obstacles = self.stack.get("obstacles", ObstaclesLayer)  # the layers the scene's own calls move
        self.markers = self.stack.get("markers", MarkersLayer)
        self.edit = self.stack.get("drawing", DrawingLayer)
        client.scene.on_click(modifier="shift")(self._shift_click)
        client.scene.on_click()(self._plain_click)

    def unique(self, name: str) -> str:
        """A fresh node name: drawings are replaced by new nodes under new names, the old removed."""
        self._serial += 1
        return f"{name}-{self._serial}"

    # ---- heights ---------------------------------------------------------------------------
    @property
    def flat(self) -> bool:
        """Everything on the ground: the plan view, or the surface hidden."""
        return self.camera.flat or "surface" not in self.layers

    def height_at(self, points) -> np.ndarray:
        """Scene height of the surface under scenario points (0 where it is flat or absent)."""
        points = np.asarray(points, dtype=float).reshape(-1, 2)
        if self.flat or self.grid is None:
            return np.zeros(len(points))
        return self.grid.height_at(points)

    def surface_xyz(self, points, lift: float) -> np.ndarray:
        """Scene points `lift` above the surface (or the ground, when flat) at scenario points."""
        points = np.asarray(points, dtype=float).reshape(-1, 2)
        return self.scene_xyz(np.column_stack([points, self.height_at(points) + lift]))

    @property
    def scale(self) -> float:
        """Scene units per scenario unit."""
        return world_scale(self.scenario.bounds) if self.scenario is not None else 1.0

    def scene_xyz(self, xy_z: np.ndarray) -> np.ndarray:
        """Scene points of (n, 3) scenario x, y and scene height z."""
        assert self.scenario is not None
        return np.column_stack([to_scene(self.scenario.bounds, xy_z[:, :2]), xy_z[:, 2]])

    def path_points(self, key: str, path: np.ndarray, scenario: Scenario | None = None) -> np.ndarray:
        """The 3D scene points a path is drawn through: on the surface (a little above it, each
        planner at its own lift so coinciding paths stay visible), or on the ground when flat."""
        scenario = scenario or self.scenario
        assert scenario is not None
        lift = PATH_LIFT.get(key, 0.05)
        draped = drape(path, self.grid, lift)  # cut as finely as the sheet (the dashes need it too)
        if self.flat:
            draped[:, 2] = lift
        return np.column_stack([to_scene(scenario.bounds, draped[:, :2]), draped[:, 2]])

    # ---- the scenario ----------------------------------------------------------------------
    def show_scenario(self, scenario: Scenario, selected: int | None) -> None:
        """Bounds, drag handles and the scenario's layers of a (new) scenario; the old plan's drawing goes."""
        self.scenario, self.selected = scenario, selected
        self.drawn = None
        self.grid = None
        self.potential_range = None  # the legend's range is the new plan's, once it comes
        self.stack.hide("plan")  # until a new plan replaces them
        scene = self.client.scene
        w, h = scene_size(scenario.bounds)
        frame = np.array([[0, 0, 0], [w, 0, 0], [w, h, 0], [0, h, 0]], dtype=float)
        old_frame = self.bounds_frame
        self.bounds_frame = scene.add_line_segments(self.unique("/bounds"), np.stack([frame, np.roll(frame, -1, axis=0)], axis=1),
                                                    (60, 60, 60), thickness=0.03)
        if old_frame is not None:
            old_frame.remove()
        for which in ("start", "goal"):
            self.endpoints[which] = tuple(getattr(scenario, which))  # type: ignore[assignment]
            handle = scene.add_transform_controls(
                f"/{which}", scale=0.8, active_axes=(True, True, False), disable_rotations=True,
                position=self._handle_position(which), visible=self.handles_visible,
            )
            handle.on_update(partial(self._handle_event, which))
            self.handles[which] = handle
        self._redraw_scenario()

    def _redraw_scenario(self) -> None:
        assert self.scenario is not None
        with self.client.atomic():
            for node in self.stack.redraw("scenario", self.scenario, None, self.layers):
                node.remove()

    def _handle_position(self, which: str) -> tuple[float, float, float]:
        assert self.scenario is not None
        xy = self.endpoints[which]
        pos = to_scene(self.scenario.bounds, xy)[0]
        return float(pos[0]), float(pos[1]), float(self.height_at(xy)[0] + LABEL_HEIGHT)

    def show_endpoint(self, which: str, xy: tuple[float, float], move_handle: bool) -> None:
        if self.scenario is None:
            return
        self.endpoints[which] = (float(xy[0]), float(xy[1]))
        self.markers.place(which)
        if move_handle and which in self.handles:
            self.handles[which].position = self._handle_position(which)

    def show_obstacles(self, scenario: Scenario, selected: int | None) -> None:
        """Obstacles edited: those that changed (or changed selection) drawn again; while a vertex is
        dragged its handles move in place (a handle removed under the pointer would end the drag)."""
        before, was = self.scenario, self.selected
        self.scenario, self.selected = scenario, selected
        with self.client.atomic():
            if before is None or before.bounds != scenario.bounds or len(before.obstacles) != len(scenario.obstacles):
                self.obstacles.show(scenario)
            else:
                redraw = {k for k, (a, b) in enumerate(zip(before.obstacles, scenario.obstacles)) if a != b}
                redraw |= {k for k in (was, selected) if k is not None and k < len(scenario.obstacles)}
                for k in sorted(redraw):
                    self.obstacles.draw_one(scenario, k)
            if self._vertex_grab is None or not self.edit.move_handles(scenario):
                self.edit.redraw(scenario)

    def show_selection(self, scenario: Scenario, old: int | None, new: int | None) -> None:
        self.scenario, self.selected = scenario, new
        self.vertex = None
        for k in {old, new} - {None}:
            if k is not None and k < len(scenario.obstacles):
                self.obstacles.draw_one(scenario, k)
        self.edit.redraw(scenario)

    # ---- drawing ---------------------------------------------------------------------------
    def show_tool(self, tool: str | None) -> None:
        """The active tool: plain clicks go to it; the rectangle tool also takes a box dragged on the canvas."""
        if (tool == "rectangle") != (self.tool == "rectangle"):
            if tool == "rectangle":
                self.client.scene.on_rect_select()(self._rect_selected)
            else:
                self.client.scene.remove_rect_select_callback(self._rect_selected)
        self.tool = tool

    def show_drawing(self, points: Sequence[tuple[float, float]]) -> None:
        self.drawing = tuple(points)
        if self.scenario is not None:
            self.edit.redraw(self.scenario)

    def show_vertex(self, vertex: int | None) -> None:
        self.vertex = vertex
        if self.scenario is not None:
            self.edit.redraw(self.scenario)

    def show_obstacle_offset(self, index: int, dx: float, dy: float) -> None:
        """Show obstacle `index` moved by (dx, dy) scenario units while it is dragged."""
        if self.scenario is not None:
            s = world_scale(self.scenario.bounds)
            self.obstacles.offset(index, float(dx * s), float(dy * s))

    # ---- the pointer -----------------------------------------------------------------------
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

    # ---- results ---------------------------------------------------------------------------
    def show_plans(self, scenario: Scenario, plans: Plans) -> None:
        """Every plan layer (the potential surface, each path, the escaped minima, ...) of one plan."""
        first = self.drawn is None  # the first plan of this scenario: its handles go up to the sheet's height
        self.drawn = (scenario, plans)
        self.greyed = False
        if plans.field is not None:
            self.grid = surface_grid(plans.field, SURFACE_HEIGHT)
            if self.grid.vrange is not None:
                self.potential_range = self.grid.vrange
        else:
            self.grid = None
        self._redraw()
        if first:
            for which, handle in self.handles.items():
                handle.position = self._handle_position(which)

    def _redraw(self) -> None:
        """Draw the last plan at the current heights (after a plan, a layer or a camera change),
        as new nodes; the old ones are removed after, so the picture never flickers empty."""
        with self.client.atomic():
            if self.scenario is not None:
                # The markers follow the plan; the drag handles are left alone (moving one here would
                # pull it back from under the pointer: a drag's events report the handle's state).
                self.markers.place()
            if self.drawn is None:
                return
            old = self.stack.redraw("plan", *self.drawn, self.layers)
            self._apply_layers()
            for node in old:
                node.remove()

    @property
    def graph_layer(self) -> Any:
        """The visibility graph search drawn (a dapf_core GraphLayer), or None."""
        layer = self.stack["graph"]
        return layer.search if isinstance(layer, GraphLayer) and "graph" in self.layers else None

    def legend_rows(self, figure: bool = False) -> list[str]:
        """The overview's rows of the layers on screen (`figure`: for `dapf shot`'s legend)."""
        return self.stack.legend(self.drawn[1], self.layers, figure) if self.drawn is not None else []

    def grey_paths(self) -> None:
        self.greyed = True
        self.stack.grey()

    def restore_paths(self) -> None:
        """Undo grey_paths: the paths in their own colours again."""
        if self.greyed:
            self.greyed = False
            self._redraw()

    def show_robot(self, position: tuple[float, float, float] | None) -> None:
        if position is None:
            if self.robot is not None:
                self.robot.remove()
                self.robot = None
            return
        where = (position[0], position[1], position[2] + 0.15)
        if self.robot is None:
            self.robot = self.client.scene.add_icosphere(self.unique("/robot"), radius=0.15, color=ROBOT_COLOR, position=where)
        else:
            self.robot.position = where

    # ---- what is shown and from where ------------------------------------------------------
    def show_layers(self, names: Sequence[str]) -> None:
        """Show only the named layers (layers.toggles()); heights follow the surface."""
        was_flat, before = self.flat, self.layers
        self.layers = set(layer_kinds.check(list(names)))
        if self.flat != was_flat:
            self._restack()
        elif self.stack.drawn_on_demand(before, self.layers):
            self._redraw()
        else:
            self._apply_layers()

    def _restack(self) -> None:
        """Heights changed (flat or not): the scenario's layers, the drag handles and the plan drawn again."""
        if self.scenario is not None:
            self._redraw_scenario()
            for which, handle in self.handles.items():
                handle.position = self._handle_position(which)
        self._redraw()

    def _apply_layers(self) -> None:
        self.stack.apply(self.layers, self.replaying)

    def show_replaying(self, on: bool) -> None:
        """While the method is replayed, the layers that step aside (the plan's paths and minima) are hidden."""
        if self.replaying != on:
            self.replaying = on
            self._apply_layers()

    def show_handles(self, visible: bool) -> None:
        """Show or hide the drag handles of start and goal (figures hide them; markers stay)."""
        self.handles_visible = visible
        for handle in self.handles.values():
            handle.visible = visible

    def frame_camera(self, preset: str | None = None) -> None:
        """Frame the whole scene from a preset (style.CAMERA_PRESETS) in the canvas beside the panel."""
        was_flat = self.flat
        self.camera.choose(preset)
        if self.flat != was_flat:
            self._restack()
        if self.scenario is not None:
            self.camera.frame(self.scenario.bounds, self.flat)
