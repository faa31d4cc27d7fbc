"""The tab's 3D scene: bounds, obstacles, start and goal, the potential surface, paths, minima.

Everything drawn at a scenario point stands at the height of the surface there (`height_at`),
so a path ends at its marker and a minimum's dot sits where the descent stopped; with the
surface hidden, or in the plan view, everything lies on the ground. Obstacles stand on the
ground and rise through the sheet to one fixed height. The scene reports what the pointer
does through `SceneEvents`, in scenario units.
"""

from __future__ import annotations

import logging
import threading
import time
from collections.abc import Sequence
from functools import partial
from typing import Any, Protocol

import numpy as np
import trimesh
import viser
from shapely.geometry import Polygon

from dapf_core.plan import Plans
from dapf_core.scenario import Scenario

from . import layers as layer_kinds
from .layers.graph import GraphLayer
from .layers.stack import LayerStack
from .style import (
    CAMERA_PRESETS,
    COLORS,
    GOAL_COLOR,
    GREY,
    LABEL_HEIGHT,
    LINES,
    MINIMUM_COLOR,
    OBSTACLE_COLOR,
    OBSTACLE_TOP,
    OUTLINE,
    PATH_LIFT,
    PATH_THICKNESS,
    ROBOT_COLOR,
    SELECTED_COLOR,
    START_COLOR,
    SURFACE_HEIGHT,
    check_camera,
)
from .surface import SurfaceGrid, drape, surface_grid, surface_mesh
from .world import fit_camera, ray_heightfield, ray_plane, scene_size, to_scenario, to_scene, world_scale

log = logging.getLogger("dapf.app")
MAX_MINIMA_SHOWN = 50
MARKER_RADIUS = 0.13
DASH = {"dashed": (0.22, 0.13), "dotted": (0.05, 0.09)}  # scene units on, off
PANEL_PIXELS = 340  # the control panel's width on the right of the canvas, with its margin
FLAT_OBSTACLE_TOP = 0.12  # obstacles in the plan view (and with the surface hidden): low slabs
BESIDE_OVERVIEW = 860  # canvas pixels the scene keeps when framed beside the overview


class SceneEvents(Protocol):
    """What the scene reports, in scenario units: the session's methods of the same names."""

    def drag_endpoint(self, which: str, xy: Sequence[float]) -> bool: ...
    def drag_obstacle(self, index: int, phase: str, dx: float = 0.0, dy: float = 0.0) -> bool: ...
    def select(self, index: int | None) -> None: ...
    def add_obstacle(self, center: Sequence[float] | None = None) -> bool: ...


def dashes(points: np.ndarray, on: float, off: float) -> np.ndarray:
    """(m, 3) polyline -> (n, 2, 3) segments of its dashes (`on` long, `off` apart, along the line)."""
    segs = np.stack([points[:-1], points[1:]], axis=1)
    if len(segs) == 0:
        return segs
    mid = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(points, axis=0), axis=1))][:-1] + \
        np.linalg.norm(segs[:, 1] - segs[:, 0], axis=1) / 2
    keep = (mid % (on + off)) < on
    return segs[keep] if keep.any() else segs[:1]


class Scene:
    """One tab's scene on `client`; `events` hears the pointer."""

    def __init__(self, client: viser.ClientHandle, events: SceneEvents):
        self.client = client
        self._events = events
        self.scenario: Scenario | None = None  # the scenario whose static parts are drawn
        self.selected: int | None = None
        self.obstacles: dict[int, viser.MeshHandle] = {}
        self.handles: dict[str, viser.TransformControlsHandle] = {}  # drag handles of start and goal
        self.markers: dict[str, viser.IcosphereHandle] = {}  # start's and goal's spheres
        self.marker_parts: dict[str, tuple[Any, Any]] = {}  # their stems and labels
        self.bounds_frame: viser.LineSegmentsHandle | None = None
        self._serial = 0  # makes node names unique: a node replaced under one name twice in quick succession can vanish
        self.endpoints: dict[str, tuple[float, float]] = {}
        self.paths: dict[str, list[Any]] = {}  # each path's nodes: its outline, its line, where it got stuck
        self.path_xyz: dict[str, np.ndarray] = {}  # each drawn path's 3D points (scene units)
        self.minima: list[viser.IcosphereHandle] = []
        self.surface: viser.GlbHandle | None = None
        self.grid: SurfaceGrid | None = None  # the surface of the last plan
        self.potential_range: tuple[float, float] | None = None
        self.drawn: tuple[Scenario, Plans] | None = None  # the last plan shown (redrawn when heights change)
        self.greyed = False
        self.robot: viser.IcosphereHandle | None = None
        self.layers: set[str] = set(layer_kinds.default_toggles())  # the names of the layers shown
        self.camera_preset = "oblique"
        self.panel_pixels = PANEL_PIXELS  # how much of the canvas the panel covers (0: hidden)
        self.overview_pixels = 0  # how much the floating overview covers on the left (0: none)
        self.handles_visible = True
        self.replaying = False  # a replay of the method is on screen: the plan's paths are hidden
        self._drag_grab: tuple[int, np.ndarray] | None = None  # obstacle and the scene point grabbed
        self._pointer_lock = threading.Lock()
        self._camera_sent: np.ndarray | None = None  # the camera position last sent (frame_camera)
        self.stack = LayerStack(self, layer_kinds.REGISTRY)  # the registered layers, drawn alike
        client.scene.on_click(modifier="shift")(self._shift_click)

    def unique(self, name: str) -> str:
        """A fresh node name: drawings are replaced by new nodes under new names, the old removed."""
        self._serial += 1
        return f"{name}-{self._serial}"

    # ---- heights ---------------------------------------------------------------------------
    @property
    def flat(self) -> bool:
        """Everything on the ground: the plan view, or the surface hidden."""
        return CAMERA_PRESETS[self.camera_preset].flat or "surface" not in self.layers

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

    # ---- static parts ----------------------------------------------------------------------
    def show_scenario(self, scenario: Scenario, selected: int | None) -> None:
        """Bounds, obstacles, start and goal of a (new) scenario; the old plan's drawing goes."""
        self.scenario = scenario
        self.drawn = None
        self.grid = None
        self.potential_range = None  # the legend's range is the new plan's, once it comes
        self._hide_plan()
        scene = self.client.scene
        w, h = scene_size(scenario.bounds)
        frame = np.array([[0, 0, 0], [w, 0, 0], [w, h, 0], [0, h, 0]], dtype=float)
        old_frame = self.bounds_frame
        self.bounds_frame = scene.add_line_segments(self.unique("/bounds"), np.stack([frame, np.roll(frame, -1, axis=0)], axis=1),
                                                    (60, 60, 60), thickness=0.03)
        if old_frame is not None:
            old_frame.remove()
        self.show_obstacles(scenario, selected)
        for which in ("start", "goal"):
            self.endpoints[which] = tuple(getattr(scenario, which))  # type: ignore[assignment]
            handle = scene.add_transform_controls(
                f"/{which}", scale=0.8, active_axes=(True, True, False), disable_rotations=True,
                position=self._handle_position(which), visible=self.handles_visible,
            )
            handle.on_update(partial(self._handle_event, which))
            self.handles[which] = handle
        self._make_markers()

    def _handle_position(self, which: str) -> tuple[float, float, float]:
        assert self.scenario is not None
        xy = self.endpoints[which]
        pos = to_scene(self.scenario.bounds, xy)[0]
        return float(pos[0]), float(pos[1]), float(self.height_at(xy)[0] + LABEL_HEIGHT)

    def _marker_base(self, which: str) -> np.ndarray:
        xy = self.endpoints[which]
        return self.scene_xyz(np.array([[*xy, self.height_at(xy)[0]]]))[0]

    def _make_markers(self) -> None:
        """Start and goal: a sphere on the surface, a stem up to its label and drag handle."""
        scene = self.client.scene
        for which, color in (("start", START_COLOR), ("goal", GOAL_COLOR)):
            base = self._marker_base(which)
            old = [self.markers.get(which), *self.marker_parts.get(which, ())]
            self.markers[which] = scene.add_icosphere(self.unique(f"/markers/{which}"), radius=MARKER_RADIUS, color=color,
                                                      position=tuple(base))
            stem = scene.add_line_segments(self.unique(f"/markers/{which}-stem"),
                                           np.array([[[0.0, 0.0, 0.0], [0.0, 0.0, LABEL_HEIGHT]]]), color, thickness=0.025,
                                           position=tuple(base))
            label = scene.add_label(self.unique(f"/markers/{which}-label"), which,
                                    position=tuple(base + [0.0, 0.0, LABEL_HEIGHT + 0.12]), anchor="bottom-center",
                                    font_screen_scale=1.3)
            self.marker_parts[which] = (stem, label)
            for handle in old:
                if handle is not None:
                    handle.remove()

    def _place_markers(self, only: str | None = None) -> None:
        """Move start's and goal's marker, stem and label onto the surface under them."""
        for which in ("start", "goal"):
            if which not in self.markers or only not in (None, which):
                continue
            base = self._marker_base(which)
            stem, label = self.marker_parts[which]
            self.markers[which].position = tuple(base)
            stem.position = tuple(base)
            label.position = tuple(base + [0.0, 0.0, LABEL_HEIGHT + 0.12])

    def show_endpoint(self, which: str, xy: tuple[float, float], move_handle: bool) -> None:
        if self.scenario is None:
            return
        self.endpoints[which] = (float(xy[0]), float(xy[1]))
        self._place_markers(which)
        if move_handle and which in self.handles:
            self.handles[which].position = self._handle_position(which)

    def show_obstacles(self, scenario: Scenario, selected: int | None) -> None:
        self.scenario = scenario
        self.selected = selected
        with self.client.atomic():
            for k in range(len(scenario.obstacles)):
                self._draw_obstacle(k, k == selected)
            for k in [k for k in self.obstacles if k >= len(scenario.obstacles)]:
                self.obstacles.pop(k).remove()

    def show_selection(self, scenario: Scenario, old: int | None, new: int | None) -> None:
        self.scenario = scenario
        self.selected = new
        for k in {old, new} - {None}:
            if k is not None and k < len(scenario.obstacles):
                self._draw_obstacle(k, k == new)

    def _draw_obstacle(self, k: int, selected: bool) -> None:
        """A prism from the ground to OBSTACLE_TOP, flat-shaded so its sides read as sides."""
        assert self.scenario is not None
        ring = Polygon(to_scene(self.scenario.bounds, self.scenario.obstacles[k]))
        top = FLAT_OBSTACLE_TOP if self.flat else OBSTACLE_TOP
        try:
            solid = trimesh.creation.extrude_polygon(ring, top)
        except Exception as exc:  # triangulation can fail on slivers: draw its hull instead, never crash
            log.warning("obstacle %d could not be extruded (%s); drawn as its convex hull", k, exc)
            hull = ring.convex_hull
            solid = trimesh.creation.extrude_polygon(hull if hull.geom_type == "Polygon" and hull.area > 0
                                                     else ring.buffer(1e-3), top)
        handle = self.client.scene.add_mesh_simple(
            self.unique(f"/obstacles/{k}"), np.asarray(solid.vertices, dtype=np.float32),
            np.asarray(solid.faces, dtype=np.uint32), color=SELECTED_COLOR if selected else OBSTACLE_COLOR,
            flat_shading=True, side="double",
        )
        handle.on_click(partial(self.obstacle_clicked, k))
        handle.on_drag(partial(self.obstacle_dragged, k))
        old = self.obstacles.get(k)
        self.obstacles[k] = handle
        if old is not None:
            old.remove()

    def show_obstacle_offset(self, index: int, dx: float, dy: float) -> None:
        """Show obstacle `index` moved by (dx, dy) scenario units while it is dragged."""
        handle = self.obstacles.get(index)
        if handle is not None and self.scenario is not None:
            s = world_scale(self.scenario.bounds)
            handle.position = (float(dx * s), float(dy * s), 0.0)

    # ---- the pointer -----------------------------------------------------------------------
    def _handle_event(self, which: str, event: Any) -> None:
        # viser runs callbacks on a thread pool: two drag events may be handled at once. Reading the
        # handle's position and reporting it under one lock makes the last report the newest place
        # (an older event's callback can no longer report its older position after a newer one).
        with self._pointer_lock:
            self._handle_moved(which, event.target.position)

    def _handle_moved(self, which: str, position: Sequence[float]) -> None:
        if self.scenario is not None:
            self._events.drag_endpoint(which, tuple(float(v) for v in to_scenario(self.scenario.bounds, position)))

    def obstacle_clicked(self, k: int, _: Any) -> None:
        self._events.select(k)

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
        grab = self._drag_grab[1]
        eye = np.asarray(self.client.camera.position, dtype=float)
        end = np.asarray(event.end_position, dtype=float)
        point = ray_plane(eye, end - eye, float(grab[2]))
        point = end if point is None else point
        delta = (point[:2] - grab[:2]) / world_scale(self.scenario.bounds)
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
        where = self.ground_point(event.ray_origin, event.ray_direction)
        if where is not None:
            self._events.add_obstacle(where)

    # ---- results ---------------------------------------------------------------------------
    def show_plans(self, scenario: Scenario, plans: Plans) -> None:
        """The potential surface, every path and the escaped minima of one plan."""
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

    def _hide_plan(self) -> None:
        """Hide the old plan's nodes until a new plan replaces them."""
        for handle in [h for hs in self.paths.values() for h in hs] + self.minima:
            handle.visible = False
        if self.surface is not None:
            self.surface.visible = False
        self.stack.hide("plan")

    def _redraw(self) -> None:
        """Draw the last plan at the current heights (after a plan, a layer or a camera change),
        as new nodes; the old ones are removed after, so the picture never flickers empty."""
        old = [h for hs in self.paths.values() for h in hs] + self.minima + ([self.surface] if self.surface else [])
        self.paths, self.path_xyz, self.minima, self.surface = {}, {}, [], None
        with self.client.atomic():
            old += self._draw_plan()
            for handle in old:
                handle.remove()

    def _draw_plan(self) -> list[Any]:
        """Draw the last plan; the registered layers' old nodes, to be removed."""
        if self.scenario is not None:
            # The markers follow the plan; the drag handles are left alone (moving one here would
            # pull it back from under the pointer: a drag's events report the handle's state).
            self._place_markers()
        if self.drawn is None:
            return []
        scenario, plans = self.drawn
        scene = self.client.scene
        if self.grid is not None:
            self.surface = scene.add_mesh_trimesh(self.unique("/surface"), surface_mesh(self.grid, scenario.bounds, flat=self.flat))
        for key, color in COLORS.items():
            r = plans.results.get(key)
            if r is None:
                continue
            # A planner that stalled (the classic field) shows the walk it took up to where it got stuck.
            path = r.path if r.found else np.asarray(r.stats.get("walk") or np.zeros((0, 2)), dtype=float)
            if len(path) < 2:
                continue
            pts = self.path_points(key, path)
            self.path_xyz[key] = pts
            self.paths[key] = self.draw_line(key, pts, GREY if self.greyed else color)
            stuck = r.stats.get("stuck_at") if not r.found else None
            if stuck is not None:
                p = pts[-1]
                self.paths[key].append(scene.add_icosphere(self.unique(f"/paths/{key}-stuck"), radius=0.11, color=color,
                                                           position=tuple(p)))
                self.paths[key].append(scene.add_label(self.unique(f"/paths/{key}-stuck-label"), "stuck",
                                                       position=tuple(p + [0.0, 0.0, 0.25]), anchor="bottom-center"))
        old = self.stack.redraw("plan", scenario, plans, self.layers)
        minima = plans.dapf.stats.get("minima", []) if plans.dapf.found else []
        for k, m in enumerate(minima[:MAX_MINIMA_SHOWN]):
            p = self.scene_xyz(np.array([[*m, self.height_at(m)[0]]]))[0]
            self.minima.append(scene.add_icosphere(self.unique(f"/minima/{k}"), radius=0.09, color=MINIMUM_COLOR,
                                                   position=tuple(p)))
        self._apply_layers()
        return old

    @property
    def graph_layer(self) -> Any:
        """The visibility graph search drawn (a dapf_core GraphLayer), or None."""
        layer = self.stack["graph"]
        return layer.search if isinstance(layer, GraphLayer) and "graph" in self.layers else None

    def legend_rows(self, figure: bool = False) -> list[str]:
        """The overview's rows of the registered layers on screen (`figure`: for `dapf shot`)."""
        return self.stack.legend(self.drawn[1], self.layers, figure) if self.drawn is not None else []

    def draw_line(self, key: str, pts: np.ndarray, color: tuple[int, int, int]) -> list[Any]:
        scene = self.client.scene
        style = LINES.get(key, "solid")
        thickness = PATH_THICKNESS.get(key, 0.05)
        segs = dashes(pts, *DASH[style]) if style in DASH else np.stack([pts[:-1], pts[1:]], axis=1)
        drawn = []
        if style == "outlined":
            drawn.append(scene.add_line_segments(self.unique(f"/paths/{key}-outline"), segs - [0.0, 0.0, 0.03], OUTLINE,
                                                 thickness=thickness * 1.9))
        drawn.append(scene.add_line_segments(self.unique(f"/paths/{key}"), segs, color, thickness=thickness))
        return drawn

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

    def grey_paths(self) -> None:
        self.greyed = True
        for handles in self.paths.values():
            lines = [h for h in handles if isinstance(h, viser.LineSegmentsHandle)]
            for handle in lines[-1:]:  # the line itself; its outline stays dark
                handle.colors = np.broadcast_to(np.array(GREY, dtype=np.uint8), handle.colors.shape).copy()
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
        """Show only the named layers (surface and the planners' names); heights follow the surface."""
        was_flat, before = self.flat, self.layers
        self.layers = set(layer_kinds.check(list(names)))
        if self.flat != was_flat:
            self._restack()
        elif self.stack.drawn_on_demand(before, self.layers):
            self._redraw()
        else:
            self._apply_layers()

    def _restack(self) -> None:
        """Heights changed (flat or not): obstacles, markers, drag handles and the plan drawn again."""
        if self.scenario is not None:
            self.show_obstacles(self.scenario, self.selected)
            for which, handle in self.handles.items():
                handle.position = self._handle_position(which)
        self._redraw()

    def _apply_layers(self) -> None:
        if self.surface is not None:
            self.surface.visible = "surface" in self.layers
        for key, handles in self.paths.items():
            for handle in handles:
                handle.visible = key in self.layers and not self.replaying
        for handle in self.minima:
            handle.visible = not self.replaying
        self.stack.apply(self.layers, self.replaying)

    def show_replaying(self, on: bool) -> None:
        """While the method is replayed, the plan's own paths and minima step aside (the replay draws its own)."""
        if self.replaying != on:
            self.replaying = on
            self._apply_layers()

    def show_handles(self, visible: bool) -> None:
        """Show or hide the drag handles of start and goal (figures hide them; markers stay)."""
        self.handles_visible = visible
        for handle in self.handles.values():
            handle.visible = visible

    def _await_camera(self, timeout: float = 1.0) -> None:
        """Wait (a little) until the client reports the camera last sent: a new camera sent while the
        client still moves to the previous one can leave it between the two (Oblique, then Plan)."""
        sent, deadline = self._camera_sent, time.monotonic() + timeout
        while sent is not None and time.monotonic() < deadline:
            try:
                here = np.asarray(self.client.camera.position, dtype=float)
            except AssertionError:  # the client has not reported a camera yet
                return
            if np.allclose(here, sent, rtol=1e-3, atol=1e-3):
                return
            time.sleep(0.02)

    def frame_camera(self, preset: str | None = None) -> None:
        """Frame the whole scene from a preset (style.CAMERA_PRESETS) in the canvas beside the panel."""
        was_flat = self.flat
        self.camera_preset = check_camera(preset or self.camera_preset)
        if self.flat != was_flat:
            self._restack()
        if self.scenario is None:
            return
        spec = CAMERA_PRESETS[self.camera_preset]
        w, h = scene_size(self.scenario.bounds)
        top = FLAT_OBSTACLE_TOP if self.flat else OBSTACLE_TOP
        corners = np.array([[x, y, z] for x in (0.0, w) for y in (0.0, h) for z in (0.0, top)])
        cam = self.client.camera
        width, height = int(cam.image_width or 1280), int(cam.image_height or 800)
        # The overview floats over the top left: keep the scene beside it too where the canvas is
        # wide enough to leave the scene BESIDE_OVERVIEW pixels (a projector); on a smaller one it overlaps.
        left = self.overview_pixels if width - self.panel_pixels - self.overview_pixels >= BESIDE_OVERVIEW else 0
        look, eye = fit_camera(corners, spec.view_from, spec.fov, width, height, covered_right=self.panel_pixels,
                               covered_left=left)
        self._await_camera()
        self._camera_sent = np.asarray(eye, dtype=float)
        with self.client.atomic():
            cam.fov = spec.fov
            cam.up_direction = (0.0, 0.0, 1.0)
            cam.position = tuple(eye)  # moves look_at along with it ...
            cam.look_at = tuple(look)  # ... so the target is set after (viser's documented order)
