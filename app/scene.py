"""The tab's 3D scene: bounds, obstacles, start and goal, the potential surface, paths, minima.

It draws what it is given and reports what the pointer does through `SceneEvents`, in
scenario units (drags of start, goal and obstacles, clicks on obstacles and on the ground).
"""

from __future__ import annotations

import logging
from collections.abc import Sequence
from functools import partial
from typing import Any, Protocol

import numpy as np
import trimesh
import viser
from shapely.geometry import Polygon

from dapf_core.plan import Plans
from dapf_core.scenario import Scenario

from .style import (
    CAMERA_PRESETS,
    COLORS,
    GOAL_COLOR,
    GREY,
    LAYERS,
    MINIMUM_COLOR,
    OBSTACLE_COLOR,
    ROBOT_COLOR,
    SELECTED_COLOR,
    START_COLOR,
    SURFACE_HEIGHT,
    check_camera,
    check_layers,
)
from .surface import height_at, surface_mesh
from .world import ray_plane, scene_size, to_scenario, to_scene

log = logging.getLogger("dapf.app")
MARKER_HEIGHT = SURFACE_HEIGHT + 0.3
PATH_HEIGHT = SURFACE_HEIGHT * 1.1
MAX_MINIMA_SHOWN = 50


class SceneEvents(Protocol):
    """What the scene reports, in scenario units: the session's methods of the same names."""

    def drag_endpoint(self, which: str, xy: Sequence[float]) -> bool: ...
    def drag_obstacle(self, index: int, phase: str, dx: float = 0.0, dy: float = 0.0) -> bool: ...
    def select(self, index: int | None) -> None: ...
    def add_obstacle(self, center: Sequence[float] | None = None) -> bool: ...


class Scene:
    """One tab's scene on `client`; `events` hears the pointer."""

    def __init__(self, client: viser.ClientHandle, events: SceneEvents):
        self.client = client
        self._events = events
        self.scenario: Scenario | None = None  # the scenario whose static parts are drawn
        self.obstacles: dict[int, viser.GlbHandle] = {}
        self.handles: dict[str, viser.TransformControlsHandle] = {}  # drag handles of start and goal
        self.markers: dict[str, viser.IcosphereHandle] = {}
        self.paths: dict[str, viser.LineSegmentsHandle] = {}
        self.minima: list[viser.IcosphereHandle] = []
        self.surface: viser.GlbHandle | None = None
        self.surface_grid: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None  # xs, ys, heights drawn
        self.potential_range: tuple[float, float] | None = None
        self.robot: viser.IcosphereHandle | None = None
        self.layers: set[str] = set(LAYERS)
        self.camera_preset = "oblique"
        self.handles_visible = True
        self._drag_grab: tuple[int, np.ndarray] | None = None  # obstacle and the scene point grabbed
        client.scene.on_click(modifier="shift")(self._shift_click)

    # ---- static parts ----------------------------------------------------------------------
    def show_scenario(self, scenario: Scenario, selected: int | None) -> None:
        """Bounds, obstacles, start and goal of a (new) scenario."""
        self.scenario = scenario
        scene = self.client.scene
        w, h = scene_size(scenario.bounds)
        frame = np.array([[0, 0, 0], [w, 0, 0], [w, h, 0], [0, h, 0]], dtype=float)
        scene.add_line_segments("/bounds", np.stack([frame, np.roll(frame, -1, axis=0)], axis=1), (60, 60, 60),
                                thickness=0.03)
        self.show_obstacles(scenario, selected)
        for which, color in (("start", START_COLOR), ("goal", GOAL_COLOR)):
            where = self._marker_position(getattr(scenario, which))
            handle = scene.add_transform_controls(
                f"/{which}", scale=0.8, active_axes=(True, True, False), disable_rotations=True, position=where,
                visible=self.handles_visible,
            )
            handle.on_update(partial(self._handle_event, which))
            self.handles[which] = handle
            # The marker is its own node, so figures can hide the drag handles and keep it.
            self.markers[which] = scene.add_icosphere(f"/markers/{which}", radius=0.12, color=color, position=where)

    def _marker_position(self, xy: Sequence[float]) -> tuple[float, float, float]:
        assert self.scenario is not None
        pos = to_scene(self.scenario.bounds, xy)[0]
        return float(pos[0]), float(pos[1]), MARKER_HEIGHT

    def show_endpoint(self, which: str, xy: tuple[float, float], move_handle: bool) -> None:
        if self.scenario is None or which not in self.markers:
            return
        where = self._marker_position(xy)
        self.markers[which].position = where
        if move_handle:
            self.handles[which].position = where

    def show_obstacles(self, scenario: Scenario, selected: int | None) -> None:
        self.scenario = scenario
        for handle in self.obstacles.values():
            handle.remove()
        self.obstacles = {}
        with self.client.atomic():
            for k in range(len(scenario.obstacles)):
                self._draw_obstacle(k, k == selected)

    def show_selection(self, scenario: Scenario, old: int | None, new: int | None) -> None:
        self.scenario = scenario
        for k in {old, new} - {None}:
            if k is not None and k < len(scenario.obstacles):
                self._draw_obstacle(k, k == new)

    def _draw_obstacle(self, k: int, selected: bool) -> None:
        assert self.scenario is not None
        old = self.obstacles.pop(k, None)
        if old is not None:
            old.remove()
        ring = to_scene(self.scenario.bounds, self.scenario.obstacles[k])
        try:
            solid = trimesh.creation.extrude_polygon(Polygon(ring), SURFACE_HEIGHT * 1.05)
        except Exception as exc:  # triangulation can fail on slivers: draw its hull instead, never crash
            log.warning("obstacle %d could not be extruded (%s); drawn as its convex hull", k, exc)
            hull = Polygon(ring).convex_hull
            hull = hull if hull.geom_type == "Polygon" and hull.area > 0 else Polygon(ring).buffer(1e-3)
            solid = trimesh.creation.extrude_polygon(hull, SURFACE_HEIGHT * 1.05)
        solid.visual = trimesh.visual.ColorVisuals(solid, face_colors=(*(SELECTED_COLOR if selected else OBSTACLE_COLOR), 255))
        handle = self.client.scene.add_mesh_trimesh(f"/obstacles/{k}", solid)
        handle.on_click(partial(self._obstacle_clicked, k))
        handle.on_drag(partial(self._obstacle_dragged, k))
        self.obstacles[k] = handle

    def show_obstacle_offset(self, index: int, dx: float, dy: float) -> None:
        """Show obstacle `index` moved by (dx, dy) scenario units while it is dragged."""
        handle = self.obstacles.get(index)
        if handle is not None and self.scenario is not None:
            offset = to_scene(self.scenario.bounds, [self.scenario.bounds[0] + dx, self.scenario.bounds[1] + dy])[0]
            handle.position = (float(offset[0]), float(offset[1]), 0.0)

    # ---- the pointer -----------------------------------------------------------------------
    def _handle_event(self, which: str, event: Any) -> None:
        self._handle_moved(which, event.target.position)

    def _handle_moved(self, which: str, position: Sequence[float]) -> None:
        if self.scenario is not None:
            self._events.drag_endpoint(which, tuple(float(v) for v in to_scenario(self.scenario.bounds, position)))

    def _obstacle_clicked(self, k: int, _: Any) -> None:
        self._events.select(k)

    def _obstacle_dragged(self, k: int, event: Any) -> None:
        """Drag an obstacle in the ground plane: the pointer's ray meets the grab point's height."""
        if self.scenario is None:
            return
        if event.phase == "start":
            self._drag_grab = (k, np.asarray(event.start_position, dtype=float))
            self._events.drag_obstacle(k, "start")
            return
        if self._drag_grab is None or self._drag_grab[0] != k:
            return
        grab = self._drag_grab[1]
        eye = np.asarray(self.client.camera.position, dtype=float)
        end = np.asarray(event.end_position, dtype=float)
        point = ray_plane(eye, end - eye, float(grab[2]))
        point = end if point is None else point
        delta = (point[:2] - grab[:2]) * (self.scenario.width / scene_size(self.scenario.bounds)[0])
        phase = "end" if event.phase == "end" else "update"
        if phase == "end":
            self._drag_grab = None
        self._events.drag_obstacle(k, phase, float(delta[0]), float(delta[1]))

    def _shift_click(self, event) -> None:
        if self.scenario is None:
            return
        hit = ray_plane(event.ray_origin, event.ray_direction, 0.0)
        if hit is not None:
            self._events.add_obstacle(tuple(float(v) for v in to_scenario(self.scenario.bounds, hit)))

    # ---- results ---------------------------------------------------------------------------
    def show_plans(self, scenario: Scenario, plans: Plans) -> None:
        """The potential surface, every path and the escaped minima of one plan."""
        scene = self.client.scene
        if plans.field is not None:
            mesh, xs, ys, z, vrange = surface_mesh(plans.field, scenario.bounds, SURFACE_HEIGHT)
            self.surface = scene.add_mesh_trimesh("/surface", mesh)
            self.surface_grid = (xs, ys, z)
            if vrange is not None:
                self.potential_range = vrange
        elif self.surface is not None:
            self.surface.remove()
            self.surface, self.surface_grid = None, None
        for handle in self.paths.values():
            handle.remove()
        self.paths = {}
        for key, color in COLORS.items():
            r = plans[key]
            if not r.found or len(r.path) < 2:
                continue
            pts = self.path_points(key, r.path, scenario)
            self.paths[key] = scene.add_line_segments(
                f"/paths/{key}", np.stack([pts[:-1], pts[1:]], axis=1), color, thickness=0.06)
        for minimum in self.minima:
            minimum.remove()
        self.minima = []
        minima = plans.dapf.stats.get("minima", []) if plans.dapf.found else []
        for k, m in enumerate(minima[:MAX_MINIMA_SHOWN]):
            p = to_scene(scenario.bounds, m)[0]
            self.minima.append(scene.add_icosphere(
                f"/minima/{k}", radius=0.08, color=MINIMUM_COLOR, position=(float(p[0]), float(p[1]), PATH_HEIGHT)))
        self._apply_layers()

    def path_points(self, key: str, path: np.ndarray, scenario: Scenario | None = None) -> np.ndarray:
        """3D points of a path: the raw DAPF path lies on the surface, the others float above it."""
        scenario = scenario or self.scenario
        assert scenario is not None
        xy = to_scene(scenario.bounds, path)
        if key == "dapf" and self.surface_grid is not None:
            xs, ys, z = self.surface_grid
            lift = height_at(xs, ys, z, path) + 0.04  # on the surface: see it roll downhill
        else:
            lift = np.full(len(xy), PATH_HEIGHT + 0.02 * list(COLORS).index(key))
        return np.column_stack([xy, lift])

    def grey_paths(self) -> None:
        for handle in self.paths.values():
            handle.colors = np.broadcast_to(np.array(GREY, dtype=np.uint8), handle.colors.shape).copy()

    def show_robot(self, position: tuple[float, float, float] | None) -> None:
        if position is None:
            if self.robot is not None:
                self.robot.remove()
                self.robot = None
            return
        where = (position[0], position[1], position[2] + 0.15)
        if self.robot is None:
            self.robot = self.client.scene.add_icosphere("/robot", radius=0.15, color=ROBOT_COLOR, position=where)
        else:
            self.robot.position = where

    # ---- what is shown and from where ------------------------------------------------------
    def show_layers(self, names: Sequence[str]) -> None:
        """Show only the named layers (surface and the planners' names)."""
        self.layers = set(check_layers(list(names)))
        self._apply_layers()

    def _apply_layers(self) -> None:
        if self.surface is not None:
            self.surface.visible = "surface" in self.layers
        for key, handle in self.paths.items():
            handle.visible = key in self.layers

    def show_handles(self, visible: bool) -> None:
        """Show or hide the drag handles of start and goal (figures hide them; markers stay)."""
        self.handles_visible = visible
        for handle in self.handles.values():
            handle.visible = visible

    def frame_camera(self, preset: str | None = None) -> None:
        """Point the camera at the whole scene from a preset (see style.CAMERA_PRESETS)."""
        self.camera_preset = check_camera(preset or self.camera_preset)
        if self.scenario is None:
            return
        look, eye = CAMERA_PRESETS[self.camera_preset](*scene_size(self.scenario.bounds))
        cam = self.client.camera
        with self.client.atomic():
            cam.up_direction = (0.0, 0.0, 1.0)
            cam.position = eye  # moves look_at along with it ...
            cam.look_at = look  # ... so the target is set after (viser's documented order)
