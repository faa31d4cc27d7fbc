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
from typing import Any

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
from .pointer import Pointer, SceneEvents
from .robot import RobotMarker, robot_radius
from .style import LABEL_HEIGHT, PATH_LIFT, SURFACE_HEIGHT
from .surface import SurfaceGrid, drape, surface_grid
from .world import CameraView, scene_size, to_scene, world_scale


class Scene(Pointer):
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
        self.robot = RobotMarker(client, self.unique)
        self.layers: set[str] = set(layer_kinds.default_toggles())  # the names of the layers shown
        self.camera = Camera(client)
        self.handles_visible = True
        self.label_scale = 1.0  # the labels' size: the presentation scale in presentation mode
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
    def camera_view(self) -> CameraView | None:
        """The camera as last framed (labels are placed on screen in it)."""
        return self.camera.view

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

    # ---- results ---------------------------------------------------------------------------
    def rescale_labels(self, scale: float) -> None:
        """The scene's labels (start, goal, a stalled walk's "stuck") at `scale` times their size."""
        if scale == self.label_scale:
            return
        self.label_scale = scale
        if self.scenario is not None:
            self._redraw_scenario()
        self._redraw()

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
        """The Play robot at a scene position (None removes it): a disc of the plan's robot radius."""
        plans = self.drawn[1] if self.drawn is not None else None
        self.robot.show(position, robot_radius(plans) * self.scale)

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
            with self.client.atomic():
                for node in self.stack.reheight("scenario", self.scenario, None, self.layers):
                    node.remove()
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
        """Show or hide the drag handles of start, goal and vertices (figures hide them; markers stay)."""
        self.handles_visible = visible
        for handle in self.handles.values():
            handle.visible = visible
        if self.scenario is not None:
            self.edit.redraw(self.scenario)  # and the selected obstacle's vertex handles

    def frame_camera(self, preset: str | None = None) -> None:
        """Frame the whole scene from a preset (style.CAMERA_PRESETS) in the canvas beside the panel."""
        was_flat = self.flat
        self.camera.choose(preset)
        if self.flat != was_flat:
            self._restack()
        if self.scenario is not None:
            self.camera.frame(self.scenario.bounds, self.flat)
