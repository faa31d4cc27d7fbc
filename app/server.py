"""The viser shell: scene and GUI wiring, one Session per browser tab. No planning logic here."""

from __future__ import annotations

import logging
import os
import sys
import threading
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh
import viser

from dapf_core import edit
from dapf_core.field import FieldParams
from dapf_core.generate import random_scenario
from dapf_core.plan import PRUNING, PlanCache, Plans, plan_all
from dapf_core.scenario import Scenario, ScenarioError, dump_scenario, load_scenario, parse_scenario

from .replanner import Replanner
from .surface import colormap, height_at, legend_stops, surface_mesh, world_scale

log = logging.getLogger("dapf.app")
STATIC_DIR = Path(__file__).resolve().parent.parent / "static_scenarios"
DEFAULT_SCENARIO = STATIC_DIR / "u_trap.json"
SURFACE_HEIGHT = 2.0
COLORS = {  # RGB per path layer; the legend in the panel uses the same
    "dapf": (230, 60, 50),
    "pruned": (255, 150, 30),
    "tight": (250, 250, 250),
    "vg": (40, 200, 255),
}
LABELS = {"dapf": "DAPF raw", "pruned": "DAPF pruned", "tight": "DAPF tight", "vg": "visibility graph"}
GREY = (120, 120, 120)
START_COLOR, GOAL_COLOR = (40, 220, 90), (250, 60, 200)
OBSTACLE_COLOR, SELECTED_COLOR = (90, 90, 100), (235, 200, 60)
PRUNING_LABELS = {"tight": "prune + tighten", "pruned": "prune (paper, Fig. 4)", "none": "none (raw only)"}
ANIMATION_SECONDS = 4.0
DEFAULT_TIME_LIMIT = 10.0  # seconds per planner per request in the server (`dapf serve --time-limit`)
CAMERA_PRESETS = {  # name -> (w, h) of the scene -> (look_at, position)
    "oblique": lambda w, h: ((w / 2, h * 0.47, 0.8), (w / 2, -h * 0.32, max(w, h) * 0.78)),
    "top": lambda w, h: ((w / 2, h / 2, 0.8), (w / 2, h * 0.42, max(w, h) * 0.95)),  # a slight tilt: up stays +z
    "side": lambda w, h: ((w / 2, h / 2, 0.8), (-w * 0.2, -h * 0.25, max(w, h) * 0.42)),
}


def static_scenarios() -> dict[str, Path]:
    """The dropdown's choices: only files in static_scenarios/."""
    return {p.stem: p for p in sorted(STATIC_DIR.glob("*.json"))}


def legend_html(low: float | None = None, high: float | None = None, paths: bool = True) -> str:
    """The colour ramp of the surface and the path colours, as a small HTML legend."""
    stops = ", ".join(f"rgb{tuple(int(c) for c in colormap(np.array([t]))[0])} {t * 100:.0f}%" for t in legend_stops())
    span = f"{low:.3g} … {high:.3g}" if low is not None and high is not None else "low … high"
    paths = " ".join(
        f"<span style='white-space:nowrap'><span style='color:rgb{c};text-shadow:0 0 1px #000'>&#9632;</span> {LABELS[k]}</span>"
        for k, c in COLORS.items()
    ) if paths else ""
    return (
        "<div style='font-size:0.8em;line-height:1.5'>"
        f"<div>potential V<sub>total</sub> ({span}; the top 10% clipped)</div>"
        f"<div style='height:10px;border-radius:3px;background:linear-gradient(to right, {stops})'></div>"
        f"<div style='margin-top:4px'>{paths}</div>"
        "<div><span style='color:rgb(255,230,0)'>&#9679;</span> local minimum escaped "
        f"<span style='color:rgb{START_COLOR}'>&#9679;</span> start "
        f"<span style='color:rgb{GOAL_COLOR}'>&#9679;</span> goal</div></div>"
    )


# Planning is CPU-bound and holds the GIL much of the time: with many tabs, more planner
# threads than cores would starve the event loop that receives everyone's drags.
PLANNING_SLOTS = threading.BoundedSemaphore(max(1, os.cpu_count() or 1))


@dataclass
class Request:
    """One re-plan. A drag request has no scenario yet: the worker applies the newest drag targets."""

    scenario: Scenario | None
    params: FieldParams | None
    pruning: str
    serial: int


class Session:
    """One browser tab: its own scenario, parameters, scene and panel."""

    def __init__(self, client: viser.ClientHandle, scenario: Scenario, time_limit: float | None = DEFAULT_TIME_LIMIT):
        self.client = client
        self.scenario = scenario
        self.time_limit = time_limit
        self.serial = 0
        self.shown_serial = -1
        self.shown_scenario: Scenario | None = None
        self.last_plans: Plans | None = None
        self.replans = 0
        self.selected: int | None = None
        self.errors: list[str] = []
        self._drag: tuple[int, np.ndarray, tuple, float] | None = None
        self._drag_targets: dict[str, tuple[float, float]] = {}
        self.drag_events = 0
        self.closed = False
        self._animation = 0  # bumping it stops a running animation
        self.camera_preset = "oblique"
        self.gizmos_visible = True
        self.potential_range: tuple[float, float] | None = None
        self._lock = threading.RLock()  # event callbacks run on viser's thread pool
        self.cache = PlanCache()  # used by the replanner's thread only
        self._build_gui()
        self.replanner = Replanner(self._plan, self._show, self._failed)
        self.set_scenario(scenario, frame_camera=True)

    # ---- GUI -------------------------------------------------------------------------------
    def _build_gui(self) -> None:
        gui = self.client.gui
        names = list(static_scenarios())
        initial = self.scenario.name if self.scenario.name in names else (names[0] if names else "(none)")
        self.status = gui.add_markdown("")
        with gui.add_folder("Scenario"):
            self.dropdown = gui.add_dropdown("Scenario", names or ["(none)"], initial_value=initial)
            self.dropdown.on_update(lambda _: self._load_static(self.dropdown.value))
            self.n_obstacles = gui.add_slider("Obstacles", 0, 200, 1, 50)
            self.seed = gui.add_number("Seed", 0, min=0, max=2**31 - 1, step=1)
            gui.add_button("Generate random scene").on_click(lambda _: self._generate())
            gui.add_button("Download scenario").on_click(lambda _: self._download())
            self.upload = gui.add_upload_button("Load scenario", mime_type="application/json")
            self.upload.on_upload(lambda _: self._uploaded())
        with gui.add_folder("Edit"):
            gui.add_markdown("Drag start, goal or an obstacle. Click an obstacle to select it; Shift+click the ground to add a square.")
            self.endpoint_inputs = {
                which: gui.add_vector2(f"{which.capitalize()} (x, y)", getattr(self.scenario, which), step=1.0)
                for which in ("start", "goal")
            }
            for which, widget in self.endpoint_inputs.items():
                widget.on_update(lambda _, which=which: self._endpoint_typed(which))
            gui.add_button("Add square").on_click(lambda _: self.add_obstacle(None))
            self.delete_button = gui.add_button("Delete selected", disabled=True)
            self.delete_button.on_click(lambda _: self.delete_selected())
            gui.add_button("Clear all obstacles").on_click(lambda _: self.clear_obstacles())
        with gui.add_folder("Planner"):
            self.field_choice = gui.add_dropdown("Field", ["short", "paper"], initial_value="short")
            self.dh = gui.add_number("dh (0 = rule)", 0.0, min=0.0, step=0.1, hint="grid spacing; 0 uses eq. 5 with its clamps")
            self.p = gui.add_number("p (0 = rule)", 0, min=0, max=2000, step=1, hint="perimeter points per obstacle")
            self.k_g = gui.add_number("K_g (0 = rule)", 0.0, min=0.0, step=1e-4, hint="attractive gain, eq. 7")
            self.k_o = gui.add_number("K_o (0 = rule)", 0.0, min=0.0, step=1e-3, hint="obstacle gain, eq. 8")
            self.k_r = gui.add_number("K_r (0 = rule)", 0.0, min=0.0, step=1e-3, hint="start repulsion gain, eq. 9")
            self.cutoff = gui.add_number("cutoff cells", 3.0, min=1.0, max=50.0, step=0.5, hint="short field: repulsion range")
            self.pruning = gui.add_dropdown("Pruning", [PRUNING_LABELS[k] for k in PRUNING], initial_value=PRUNING_LABELS["tight"])
            for widget in (self.field_choice, self.dh, self.p, self.k_g, self.k_o, self.k_r, self.cutoff, self.pruning):
                widget.on_update(lambda _: self.replan())
        with gui.add_folder("Layers"):
            self.layers = {name: gui.add_checkbox(LABELS.get(name, name), True) for name in ("surface", *COLORS)}
            for box in self.layers.values():
                box.on_update(lambda _: self._apply_visibility())
        with gui.add_folder("Play"):
            self.play_path = gui.add_dropdown("Robot follows", [LABELS[k] for k in COLORS], initial_value=LABELS["tight"])
            gui.add_button("Play").on_click(lambda _: self.play())
        self.stats = gui.add_markdown("")
        self.legend = gui.add_html(legend_html())

    def _load_static(self, name: str) -> None:
        path = static_scenarios().get(name)
        if path is None:
            return
        try:
            self.set_scenario(load_scenario(path), frame_camera=True)
        except ScenarioError as exc:
            self._message(f"error: {exc}")

    def _generate(self) -> None:
        try:
            scenario = random_scenario(int(self.n_obstacles.value), int(self.seed.value))
        except (ValueError, OverflowError) as exc:
            self._message(f"error: random scene: {exc}")
            return
        self.set_scenario(scenario, frame_camera=True)

    def _download(self) -> None:
        self.client.send_file_download(f"{self.scenario.name}.json", dump_scenario(self.scenario).encode())

    def _uploaded(self) -> None:
        upload = self.upload.value
        try:
            scenario = parse_scenario(upload.content, source=Path(upload.name).name or "upload")
        except ScenarioError as exc:
            self._message(f"error: {exc}")  # the current scenario stays as it was
            return
        self.set_scenario(scenario, frame_camera=True)

    def _message(self, text: str) -> None:
        self.status.content = text

    def _params_from_widgets(self) -> FieldParams:
        def given(value):
            return float(value) if value and value > 0 else None

        return FieldParams.from_scenario(
            self.scenario, field=self.field_choice.value, dh=given(self.dh.value),
            p=int(self.p.value) if self.p.value and self.p.value > 0 else None,
            k_g=given(self.k_g.value), k_o=given(self.k_o.value), k_r=given(self.k_r.value),
            cutoff_cells=float(self.cutoff.value),
        )

    def _pruning_option(self) -> str:
        return next(k for k, label in PRUNING_LABELS.items() if label == self.pruning.value)

    # ---- scenario and planning ---------------------------------------------------------------
    def set_scenario(self, scenario: Scenario, frame_camera: bool = False) -> None:
        with self._lock:
            self.scenario = scenario
            self.selected = None
            self._drag = None
            self._animation += 1
            if frame_camera:
                self._widgets_from_scenario(scenario)
            self._draw_static()
            if frame_camera:
                self._frame_camera()
                self._frame_pending = True  # again once planned: a new tab's camera state arrives late
            self.replan()

    def _widgets_from_scenario(self, scenario: Scenario) -> None:
        params = scenario.params
        self.field_choice.value = params.get("field", "short")
        for widget, key in ((self.dh, "dh"), (self.p, "p"), (self.k_g, "k_g"), (self.k_o, "k_o"), (self.k_r, "k_r")):
            widget.value = params.get(key) or 0
        self.cutoff.value = params.get("cutoff_cells", 3.0)

    def _try_edit(self, change) -> Scenario | None:
        """Apply an edit; an invalid result keeps the last valid scenario and says why."""
        try:
            return change()
        except ScenarioError as exc:
            text = str(exc)
            self._message(f"error: {text.split(': ', 1)[1] if text.startswith('edit: ') else text}")
            self._grey_paths()
            return None

    def move_endpoint(self, which: str, xy, from_gizmo: bool = False, replan: bool = True) -> bool:
        """Move start or goal; an invalid position keeps the last valid scenario and says why."""
        with self._lock:
            scenario = self._try_edit(lambda: self.scenario.with_endpoint(which, (float(xy[0]), float(xy[1]))))
            if scenario is None:
                return False
            self.scenario = scenario
            self._sync_endpoint_widgets(which, move_gizmo=not from_gizmo)
            if replan:
                self.replan()
            return True

    def _gizmo_moved(self, which: str, position) -> None:
        """A drag event: keep only the newest target; the worker validates and plans it.

        The event thread does no geometry at all, so a flood of drags from many tabs never
        backs up the server's event loop.
        """
        self.drag_events += 1
        self._drag_targets[which] = tuple(float(v) for v in self._to_scenario(position))
        self.replanner.submit(Request(None, None, "", -1))

    def _apply_drag_targets(self) -> bool:
        """In the worker: move start/goal to the newest dragged targets; False if none was valid."""
        with self._lock:
            targets, self._drag_targets = self._drag_targets, {}
            moved = False
            for which, xy in targets.items():
                moved |= self.move_endpoint(which, xy, from_gizmo=True, replan=False)
            return moved

    def _endpoint_typed(self, which: str) -> None:
        value = tuple(float(v) for v in self.endpoint_inputs[which].value)
        if value != tuple(getattr(self.scenario, which)):
            self.move_endpoint(which, value)

    def _sync_endpoint_widgets(self, which: str, move_gizmo: bool) -> None:
        """Keep the typed coordinates and the scene's gizmo on the scenario's start/goal."""
        xy = getattr(self.scenario, which)
        widget = self.endpoint_inputs[which]
        if tuple(float(v) for v in widget.value) != tuple(xy):
            widget.value = xy
        pos = self._xy(xy)[0]
        where = (float(pos[0]), float(pos[1]), SURFACE_HEIGHT + 0.3)
        gizmo = getattr(self, "_endpoint_handles", {}).get(which)
        if move_gizmo and gizmo is not None:
            gizmo.position = where
        marker = getattr(self, "_marker_handles", {}).get(which)
        if marker is not None:
            marker.position = where

    def move_obstacle(self, index: int, dx: float, dy: float, original=None) -> bool:
        """Translate one obstacle (from `original`, its ring when a drag began); re-plan."""
        with self._lock:
            scenario = self._try_edit(lambda: edit.translate_obstacle(self.scenario, index, dx, dy, original))
            if scenario is None:
                return False
            self.scenario = scenario
            self.replan()
            return True

    def add_obstacle(self, center) -> bool:
        """Add a square at `center` (scenario units), or at a free spot near the middle."""
        with self._lock:
            where = center if center is not None else edit.free_spot(self.scenario)
            scenario = self._try_edit(lambda: edit.add_square(self.scenario, where))
            if scenario is None:
                return False
            self._replace_obstacles(scenario, select=len(scenario.obstacles) - 1)
            return True

    def delete_selected(self) -> bool:
        with self._lock:
            if self.selected is None:
                self._message("error: select an obstacle first (click it)")
                return False
            scenario = self._try_edit(lambda: edit.remove_obstacle(self.scenario, self.selected))
            if scenario is None:
                return False
            self._replace_obstacles(scenario, select=None)
            return True

    def clear_obstacles(self) -> bool:
        with self._lock:
            scenario = self._try_edit(lambda: edit.clear_obstacles(self.scenario))
            if scenario is None:
                return False
            self._replace_obstacles(scenario, select=None)
            return True

    def select(self, index: int | None) -> None:
        with self._lock:
            old, self.selected = self.selected, index
            for k in {old, index} - {None}:
                if k < len(self.scenario.obstacles):
                    self._draw_obstacle(k)
            self.delete_button.disabled = index is None

    def _replace_obstacles(self, scenario: Scenario, select: int | None) -> None:
        self.scenario = scenario
        self.selected = select
        self.delete_button.disabled = select is None
        self._draw_obstacles()
        self.replan()

    def replan(self) -> None:
        try:
            params = self._params_from_widgets()
        except (TypeError, ValueError) as exc:
            self._message(f"error: parameters: {exc}")
            return
        self.serial += 1
        self._message("planning...")
        self.replanner.submit(Request(self.scenario, params, self._pruning_option(), self.serial))

    def _plan(self, request: Request) -> Plans | None:
        # Drag targets not yet applied (a drag request, or one replaced by a newer request)
        # are applied first, and the request then plans the session's current state.
        moved = self._apply_drag_targets() if self._drag_targets else False
        if request.scenario is None or moved:
            if request.scenario is None and not moved:
                return None
            with self._lock:
                self.serial += 1
                request.scenario, request.serial = self.scenario, self.serial
                request.params, request.pruning = self._params_from_widgets(), self._pruning_option()
        with PLANNING_SLOTS:
            return plan_all(request.scenario, request.params, cache=self.cache, pruning=request.pruning,
                            time_limit=self.time_limit)

    def _failed(self, request: Request, exc: BaseException) -> None:
        """A planner raised: log it with the scenario that did it, tell this tab, keep going."""
        self.errors.append(f"{type(exc).__name__}: {exc}")
        if self.closed:
            return
        text = dump_scenario(request.scenario or self.scenario).replace("\n", "")
        log.error("planning failed in session %s (%s: %s) on scenario %s%s", self.client.client_id, type(exc).__name__, exc,
                  text[:20_000], " [truncated]" if len(text) > 20_000 else "")
        self._message(f"error: planning failed ({type(exc).__name__}: {exc}); the last paths are kept")
        self._grey_paths()

    def _show(self, request: Request, plans: Plans | None) -> None:
        if plans is None or self.closed:  # an invalid drag (its message is shown), or the tab is gone
            return
        with self.client.atomic():
            self._draw_plans(request.scenario, plans)
        self.replans += 1
        self.last_plans = plans
        self.shown_scenario = request.scenario
        self.shown_serial = request.serial
        if getattr(self, "_frame_pending", False):
            self._frame_pending = False
            self._frame_camera()
        self.stats.content = stats_markdown(plans)
        if plans.field is not None and self.potential_range is not None:
            self.legend.content = legend_html(*self.potential_range)  # the range the surface was drawn with
        if request.serial == self.serial:
            self._message(f"**{request.scenario.name}**: planned")
        if not self.replanner.pending and self.cache.graph is not None:
            self.cache.graph.warm()  # idle: make the next drag's VG queries cheap

    # ---- drawing --------------------------------------------------------------------------------
    def _scale(self) -> float:
        return world_scale(self.scenario.bounds)

    def _xy(self, points) -> np.ndarray:
        b = self.scenario.bounds
        return (np.asarray(points, dtype=float).reshape(-1, 2) - [b[0], b[1]]) * self._scale()

    def _to_scenario(self, world_xy) -> np.ndarray:
        b = self.scenario.bounds
        return np.asarray(world_xy, dtype=float)[:2] / self._scale() + [b[0], b[1]]

    def _draw_static(self) -> None:
        scene = self.client.scene
        s = self.scenario
        b = s.bounds
        w, h = (b[2] - b[0]) * self._scale(), (b[3] - b[1]) * self._scale()
        frame = np.array([[0, 0, 0], [w, 0, 0], [w, h, 0], [0, h, 0]])
        scene.add_line_segments("/bounds", np.stack([frame, np.roll(frame, -1, axis=0)], axis=1), (60, 60, 60), thickness=0.03)
        self._draw_obstacles()
        self._endpoint_handles, self._marker_handles = {}, {}
        for which, color in (("start", START_COLOR), ("goal", GOAL_COLOR)):
            pos = self._xy(getattr(s, which))[0]
            where = (pos[0], pos[1], SURFACE_HEIGHT + 0.3)
            handle = scene.add_transform_controls(
                f"/{which}", scale=0.8, active_axes=(True, True, False), disable_rotations=True, position=where,
                visible=self.gizmos_visible,
            )
            # The marker is its own node, so figures can hide the drag handles and keep it.
            self._marker_handles[which] = scene.add_icosphere(f"/markers/{which}", radius=0.12, color=color, position=where)
            handle.on_update(lambda event, which=which: self._gizmo_moved(which, event.target.position))
            self._endpoint_handles[which] = handle
            self._sync_endpoint_widgets(which, move_gizmo=False)
        if not getattr(self, "_click_registered", False):
            scene.on_click(modifier="shift")(self._shift_click)
            self._click_registered = True

    def _draw_obstacles(self) -> None:
        for handle in getattr(self, "_obstacle_handles", {}).values():
            handle.remove()
        self._obstacle_handles: dict[int, viser.MeshHandle] = {}
        with self.client.atomic():
            for k in range(len(self.scenario.obstacles)):
                self._draw_obstacle(k)

    def _draw_obstacle(self, k: int) -> None:
        old = self._obstacle_handles.pop(k, None)
        if old is not None:
            old.remove()
        try:
            solid = trimesh.creation.extrude_polygon(_shapely_polygon(self._xy(self.scenario.obstacles[k])), SURFACE_HEIGHT * 1.05)
        except Exception:  # triangulation can fail on slivers: skip drawing, never crash
            return
        solid.visual.face_colors = (*(SELECTED_COLOR if k == self.selected else OBSTACLE_COLOR), 255)
        handle = self.client.scene.add_mesh_trimesh(f"/obstacles/{k}", solid)
        handle.on_click(lambda _, k=k: self.select(k))
        handle.on_drag(lambda event, k=k: self._obstacle_dragged(k, event))
        self._obstacle_handles[k] = handle

    def _obstacle_dragged(self, k: int, event) -> None:
        """Drag an obstacle in the ground plane: the pointer's ray meets the grab point's height."""
        with self._lock:
            if event.phase == "start":
                if k >= len(self.scenario.obstacles):
                    return
                self.select(k)
                grab = np.asarray(event.start_position, dtype=float)
                self._drag = (k, grab, self.scenario.obstacles[k], float(grab[2]))
                return
            if self._drag is None or self._drag[0] != k:
                return
            _, grab, original, z = self._drag
            point = self._on_plane(np.asarray(event.end_position, dtype=float), z)
            delta_world = point[:2] - grab[:2]
            delta = delta_world / self._scale()
            if self.move_obstacle(k, float(delta[0]), float(delta[1]), original):
                handle = self._obstacle_handles.get(k)
                if handle is not None and event.phase != "end":
                    handle.position = (float(delta_world[0]), float(delta_world[1]), 0.0)
            if event.phase == "end":
                self._drag = None
                self._draw_obstacle(k)  # rebuilt at its new place, offset reset

    def _on_plane(self, point: np.ndarray, z: float) -> np.ndarray:
        """Where the camera's ray through `point` crosses the horizontal plane at height z."""
        eye = np.asarray(self.client.camera.position, dtype=float)
        ray = point - eye
        if abs(ray[2]) < 1e-9:
            return point
        t = (z - eye[2]) / ray[2]
        return eye + t * ray if t > 0 else point

    def _shift_click(self, event) -> None:
        origin, direction = np.asarray(event.ray_origin, float), np.asarray(event.ray_direction, float)
        if abs(direction[2]) < 1e-9 or (t := -origin[2] / direction[2]) <= 0:
            return
        self.add_obstacle(self._to_scenario(origin + t * direction))

    def _draw_plans(self, scenario: Scenario, plans: Plans) -> None:
        scene = self.client.scene
        xs = ys = z = None
        if plans.field is not None:
            mesh, xs, ys, z, vrange = surface_mesh(plans.field, scenario.bounds, SURFACE_HEIGHT)
            self.surface = scene.add_mesh_trimesh("/surface", mesh)
            if vrange is not None:
                self.potential_range = vrange
        elif getattr(self, "surface", None) is not None:
            self.surface.remove()
            self.surface = None
        self._surface_xyz = (xs, ys, z)
        for handle in getattr(self, "path_handles", {}).values():
            handle.remove()
        self.path_handles = {}
        for key, color in COLORS.items():
            r = getattr(plans, key)
            if not r.found or len(r.path) < 2:
                continue
            pts = self._path_points(key, r.path)
            self.path_handles[key] = scene.add_line_segments(
                f"/paths/{key}", np.stack([pts[:-1], pts[1:]], axis=1), color, thickness=0.06
            )
        for handle in getattr(self, "_minima_handles", []):
            handle.remove()
        self._minima_handles = []
        minima = plans.dapf.stats.get("minima", []) if plans.dapf.found else []
        for k, m in enumerate(minima[:50]):  # where DAPF escaped local minima
            p = self._xy(m)[0]
            self._minima_handles.append(
                scene.add_icosphere(f"/minima/{k}", radius=0.08, color=(255, 230, 0), position=(p[0], p[1], SURFACE_HEIGHT * 1.1))
            )
        self._apply_visibility()

    def _path_points(self, key: str, path: np.ndarray) -> np.ndarray:
        """3D points of a path: the raw DAPF path lies on the surface, the others float above it."""
        xs, ys, z = getattr(self, "_surface_xyz", (None, None, None))
        xy = self._xy(path)
        if key == "dapf" and z is not None:
            lift = height_at(xs, ys, z, path) + 0.04  # on the surface: see it roll downhill
        else:
            lift = np.full(len(xy), SURFACE_HEIGHT * 1.1 + 0.02 * list(COLORS).index(key))
        return np.column_stack([xy, lift])

    def _grey_paths(self) -> None:
        for handle in getattr(self, "path_handles", {}).values():
            handle.colors = np.broadcast_to(np.array(GREY, dtype=np.uint8), handle.colors.shape).copy()

    def _apply_visibility(self) -> None:
        if getattr(self, "surface", None) is not None:
            self.surface.visible = self.layers["surface"].value
        for key, handle in getattr(self, "path_handles", {}).items():
            handle.visible = self.layers[key].value

    def _frame_camera(self, preset: str | None = None) -> None:
        """Point the camera at the whole scene from a preset (see CAMERA_PRESETS)."""
        preset = preset or self.camera_preset
        if preset not in CAMERA_PRESETS:
            raise ValueError(f"camera: unknown preset {preset!r} (known: {', '.join(CAMERA_PRESETS)})")
        self.camera_preset = preset
        b = self.scenario.bounds
        w, h = (b[2] - b[0]) * self._scale(), (b[3] - b[1]) * self._scale()
        look, eye = CAMERA_PRESETS[preset](w, h)
        cam = self.client.camera
        with self.client.atomic():
            cam.up_direction = (0.0, 0.0, 1.0)
            cam.position = eye  # moves look_at along with it ...
            cam.look_at = look  # ... so the target is set after (viser's documented order)

    def show_gizmos(self, visible: bool) -> None:
        """Show or hide the drag handles of start and goal (figures hide them; markers stay)."""
        self.gizmos_visible = visible
        for handle in getattr(self, "_endpoint_handles", {}).values():
            handle.visible = visible

    def show_layers(self, names) -> None:
        """Show only the named layers (surface, dapf, pruned, tight, vg)."""
        unknown = set(names) - set(self.layers)
        if unknown:
            raise ValueError(f"layers: unknown {', '.join(sorted(unknown))} (known: {', '.join(self.layers)})")
        for key, box in self.layers.items():
            box.value = key in names
        self._apply_visibility()

    # ---- animation ------------------------------------------------------------------------------
    def play(self) -> bool:
        """Move a robot marker along the chosen path at constant speed (a thread; a new scene stops it)."""
        key = next(k for k, label in LABELS.items() if label == self.play_path.value)
        plans = self.last_plans
        result = getattr(plans, key) if plans is not None else None
        if result is None or not result.found:
            self._message(f"error: no {LABELS[key]} path to follow")
            return False
        self._animation += 1
        token = self._animation
        pts = self._path_points(key, result.path)
        threading.Thread(target=self._animate, args=(token, pts), daemon=True, name="dapf-play").start()
        return True

    def _animate(self, token: int, pts: np.ndarray) -> None:
        seg = np.linalg.norm(np.diff(pts[:, :2], axis=0), axis=1)
        along = np.r_[0.0, np.cumsum(seg)]
        robot = self.client.scene.add_icosphere("/robot", radius=0.15, color=(255, 255, 255), position=tuple(pts[0] + [0, 0, 0.15]))
        frames = int(ANIMATION_SECONDS * 30)
        try:
            for f in range(frames + 1):
                if token != self._animation:
                    break
                d = along[-1] * f / frames
                position = [np.interp(d, along, pts[:, i]) for i in range(3)]
                robot.position = (position[0], position[1], position[2] + 0.15)
                time.sleep(1 / 30)
            if not self.closed:
                time.sleep(0.5)
        finally:
            if not self.closed:  # a closed tab's scene is gone already
                robot.remove()

    def close(self) -> None:
        self.closed = True
        self._animation += 1
        self.replanner.stop()


def stats_markdown(plans: Plans) -> str:
    """The stats box: per planner found, length, ratio to VG, time, local minima; the values used."""
    vg = plans.vg.length if plans.vg.found else None
    lines = ["| planner | found | length | / VG | ms |", "|---|---|---|---|---|"]
    for key in COLORS:
        r = getattr(plans, key)
        ratio = f"{r.length / vg:.4f}" if r.found and vg else "-"
        length = f"{r.length:.1f}" if r.found else "-"
        lines.append(f"| {LABELS[key]} | {'yes' if r.found else 'no'} | {length} | {ratio} | {r.seconds * 1000:.1f} |")
    minima = plans.dapf.stats.get("local_minima", 0)
    lines.append(f"\nlocal minima escaped: **{minima}**")
    used = plans.dapf.stats.get("params") or (plans.field.used if plans.field is not None else {})
    if used.get("grid"):
        lines.append(
            f"\ngrid {used['grid'][0]} x {used['grid'][1]}, dh {used['dh']:.3g} ({used.get('dh_rule', '')}), "
            f"p {used.get('p')}, K_g {used.get('k_g', 0):.3g}, K_o {used.get('k_o', 0):.3g}, K_r {used.get('k_r', 0):.3g}"
        )
    for key in ("dapf", "vg"):
        r = getattr(plans, key)
        if not r.found:
            lines.append(f"\n{LABELS[key]}: {r.reason}")
    return "\n".join(lines)


def _shapely_polygon(xy: np.ndarray):
    from shapely.geometry import Polygon

    return Polygon(xy)


class App:
    """A viser server whose every client gets its own Session."""

    def __init__(self, scenario: Scenario, host: str = "127.0.0.1", port: int = 8080,
                 time_limit: float | None = DEFAULT_TIME_LIMIT):
        self.scenario = scenario
        self.time_limit = time_limit
        self.server = viser.ViserServer(host=host, port=port, verbose=False)
        self.server.scene.set_up_direction("+z")
        self.server.scene.configure_environment_map(hdri=None)
        self.sessions: dict[int, Session] = {}
        self.server.on_client_connect(self._connect)
        self.server.on_client_disconnect(self._disconnect)

    def _connect(self, client: viser.ClientHandle) -> None:
        try:
            self.sessions[client.client_id] = Session(client, self.scenario, self.time_limit)
        except Exception:  # one tab's failure must not take the server down
            log.exception("could not start a session for client %s", client.client_id)

    def _disconnect(self, client: viser.ClientHandle) -> None:
        session = self.sessions.pop(client.client_id, None)
        if session is not None:
            session.close()

    def stop(self) -> None:
        for session in list(self.sessions.values()):
            session.close()
        self.server.stop()


def serve(path: str | None, host: str = "127.0.0.1", port: int = 8080, time_limit: float | None = DEFAULT_TIME_LIMIT) -> int:
    """`dapf serve`: validate the file first (exit 2 on error), then serve until Ctrl-C."""
    try:
        scenario = load_scenario(path or DEFAULT_SCENARIO)
    except ScenarioError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    logging.basicConfig(level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")
    app = App(scenario, host=host, port=port, time_limit=time_limit)
    where = "this machine only" if host in ("127.0.0.1", "localhost", "::1") else f"every client that can reach {host}"
    port = app.server.get_port()  # viser moves to the next free port when the one asked for is taken
    print(f"dapf: serving {scenario.name} at http://{host}:{port} (reachable from {where}); Ctrl-C stops", flush=True)
    try:
        while True:
            time.sleep(3600)
    except KeyboardInterrupt:
        app.stop()
    return 0
