"""The viser shell: scene and GUI wiring, one Session per browser tab. No planning logic here."""

from __future__ import annotations

import logging
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh
import viser

from dapf_core.field import FieldParams
from dapf_core.generate import random_scenario
from dapf_core.plan import Plans, plan_all
from dapf_core.scenario import Scenario, ScenarioError, dump_scenario, load_scenario, parse_scenario

from .replanner import Replanner
from .surface import height_at, surface_mesh, world_scale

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
GREY = (120, 120, 120)


def static_scenarios() -> dict[str, Path]:
    """The dropdown's choices: only files in static_scenarios/."""
    return {p.stem: p for p in sorted(STATIC_DIR.glob("*.json"))}


@dataclass
class Request:
    scenario: Scenario
    params: FieldParams
    serial: int


class Session:
    """One browser tab: its own scenario, parameters, scene and panel."""

    def __init__(self, client: viser.ClientHandle, scenario: Scenario):
        self.client = client
        self.scenario = scenario
        self.serial = 0
        self.shown_serial = -1
        self.last_plans: Plans | None = None
        self.replans = 0
        self._build_gui()
        self.replanner = Replanner(self._plan, self._show, self._failed)
        self.set_scenario(scenario, frame_camera=True)

    # ---- GUI -------------------------------------------------------------------------------
    def _build_gui(self) -> None:
        gui = self.client.gui
        names = list(static_scenarios())
        initial = self.scenario.name if self.scenario.name in names else (names[0] if names else "")
        self.dropdown = gui.add_dropdown("Scenario", names or ["(none)"], initial_value=initial or None)
        self.dropdown.on_update(lambda _: self._load_static(self.dropdown.value))
        self.field_choice = gui.add_dropdown("Field", ["short", "paper"], initial_value=self.scenario.params.get("field", "short"))
        self.field_choice.on_update(lambda _: self.replan())
        with gui.add_folder("Random scene"):
            self.n_obstacles = gui.add_slider("Obstacles", 0, 200, 1, 50)
            self.seed = gui.add_number("Seed", 0, min=0, step=1)
            gui.add_button("Generate").on_click(lambda _: self._generate())
        with gui.add_folder("Layers"):
            self.layers = {name: gui.add_checkbox(name, True) for name in ("surface", *COLORS)}
            for box in self.layers.values():
                box.on_update(lambda _: self._apply_visibility())
        self.status = gui.add_markdown("")
        self.stats = gui.add_markdown("")
        self.legend = gui.add_markdown(
            "**Legend** " + " ".join(f"<span style='color:rgb{c}'>&#9632; {n}</span>" for n, c in COLORS.items())
        )
        gui.add_button("Download scenario").on_click(lambda _: self._download())
        self.upload = gui.add_upload_button("Load scenario", mime_type="application/json")
        self.upload.on_upload(lambda _: self._uploaded())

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
        except ValueError as exc:
            self._message(f"error: {exc}")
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

    # ---- scenario and planning ---------------------------------------------------------------
    def set_scenario(self, scenario: Scenario, frame_camera: bool = False) -> None:
        self.scenario = scenario
        self._draw_static()
        if frame_camera:
            self._frame_camera()
        self.replan()

    def move_endpoint(self, which: str, xy) -> bool:
        """Move start or goal; an invalid position keeps the last valid scenario and says why."""
        try:
            scenario = self.scenario.with_changes(**{which: (float(xy[0]), float(xy[1]))})
        except ScenarioError as exc:
            self._message(f"error: {str(exc).split(': ', 1)[1]}")
            self._grey_paths()
            return False
        self.scenario = scenario
        self.replan()
        return True

    def replan(self) -> None:
        self.serial += 1
        params = FieldParams.from_scenario(self.scenario, field=self.field_choice.value)
        self._message("planning...")
        self.replanner.submit(Request(self.scenario, params, self.serial))

    def _plan(self, request: Request) -> Plans:
        return plan_all(request.scenario, request.params)

    def _failed(self, request: Request, exc: BaseException) -> None:
        self._message(f"error: planning failed ({type(exc).__name__}: {exc}); the last paths are kept")
        self._grey_paths()

    def _show(self, request: Request, plans: Plans) -> None:
        self.replans += 1
        self.last_plans = plans
        self.shown_serial = request.serial
        with self.client.atomic():
            self._draw_plans(request.scenario, plans)
        vg = plans.vg.length
        lines = ["| planner | found | length | / VG | ms |", "|---|---|---|---|---|"]
        for key in COLORS:
            r = getattr(plans, key)
            ratio = f"{r.length / vg:.4f}" if r.found and vg else "-"
            length = f"{r.length:.1f}" if r.found else "-"
            lines.append(f"| {key} | {'yes' if r.found else 'no'} | {length} | {ratio} | {r.seconds * 1000:.1f} |")
        minima = plans.dapf.stats.get("local_minima", 0)
        lines.append(f"\nlocal minima escaped: {minima}")
        if not plans.dapf.found:
            lines.append(f"\n{plans.dapf.reason}")
        self.stats.content = "\n".join(lines)
        self._message(f"**{request.scenario.name}**: planned")

    # ---- drawing --------------------------------------------------------------------------------
    def _xy(self, points) -> np.ndarray:
        b = self.scenario.bounds
        return (np.asarray(points, dtype=float).reshape(-1, 2) - [b[0], b[1]]) * world_scale(b)

    def _draw_static(self) -> None:
        scene = self.client.scene
        s = self.scenario
        b = s.bounds
        w, h = (b[2] - b[0]) * world_scale(b), (b[3] - b[1]) * world_scale(b)
        frame = np.array([[0, 0, 0], [w, 0, 0], [w, h, 0], [0, h, 0]])
        scene.add_line_segments("/bounds", np.stack([frame, np.roll(frame, -1, axis=0)], axis=1), (60, 60, 60), thickness=0.03)
        for handle in getattr(self, "_obstacle_handles", []):
            handle.remove()
        self._obstacle_handles = []
        for k, ring in enumerate(s.obstacles):
            xy = self._xy(ring)
            try:
                solid = trimesh.creation.extrude_polygon(_shapely_polygon(xy), SURFACE_HEIGHT * 1.05)
            except Exception:  # triangulation can fail on slivers: skip drawing, never crash
                continue
            solid.visual.face_colors = (90, 90, 100, 255)
            self._obstacle_handles.append(scene.add_mesh_trimesh(f"/obstacles/{k}", solid))
        for which, color in (("start", (40, 220, 90)), ("goal", (250, 60, 200))):
            pos = self._xy(getattr(s, which))[0]
            handle = scene.add_transform_controls(
                f"/{which}", scale=0.8, active_axes=(True, True, False), disable_rotations=True,
                position=(pos[0], pos[1], SURFACE_HEIGHT + 0.3),
            )
            scene.add_icosphere(f"/{which}/marker", radius=0.12, color=color)
            handle.on_update(lambda event, which=which: self._dragged(which, event.target.position))

    def _dragged(self, which: str, position) -> None:
        b = self.scenario.bounds
        xy = np.asarray(position[:2]) / world_scale(b) + [b[0], b[1]]
        self.move_endpoint(which, xy)

    def _draw_plans(self, scenario: Scenario, plans: Plans) -> None:
        scene = self.client.scene
        xs = ys = z = None
        if plans.field is not None:
            mesh, xs, ys, z = surface_mesh(plans.field, scenario.bounds, SURFACE_HEIGHT)
            self.surface = scene.add_mesh_trimesh("/surface", mesh)
        for handle in getattr(self, "path_handles", {}).values():
            handle.remove()
        self.path_handles = {}
        for key, color in COLORS.items():
            r = getattr(plans, key)
            if not r.found or len(r.path) < 2:
                continue
            xy = self._xy(r.path)
            if key == "dapf" and z is not None:
                lift = height_at(xs, ys, z, r.path) + 0.04  # on the surface: see it roll downhill
            else:
                lift = np.full(len(xy), SURFACE_HEIGHT * 1.1 + 0.02 * list(COLORS).index(key))
            pts = np.column_stack([xy, lift])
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

    def _grey_paths(self) -> None:
        for key, handle in getattr(self, "path_handles", {}).items():
            handle.colors = np.broadcast_to(np.array(GREY, dtype=np.uint8), handle.colors.shape).copy()

    def _apply_visibility(self) -> None:
        if getattr(self, "surface", None) is not None:
            self.surface.visible = self.layers["surface"].value
        for key, handle in getattr(self, "path_handles", {}).items():
            handle.visible = self.layers[key].value

    def _frame_camera(self) -> None:
        b = self.scenario.bounds
        w, h = (b[2] - b[0]) * world_scale(b), (b[3] - b[1]) * world_scale(b)
        cam = self.client.camera
        cam.up_direction = (0.0, 0.0, 1.0)
        cam.look_at = (w / 2, h / 2, 0.5)
        cam.position = (w / 2, -h * 0.75, max(w, h) * 1.25)

    def close(self) -> None:
        self.replanner.stop()


def _shapely_polygon(xy: np.ndarray):
    from shapely.geometry import Polygon

    return Polygon(xy)


class App:
    """A viser server whose every client gets its own Session."""

    def __init__(self, scenario: Scenario, host: str = "127.0.0.1", port: int = 8080):
        self.scenario = scenario
        self.server = viser.ViserServer(host=host, port=port, verbose=False)
        self.server.scene.set_up_direction("+z")
        self.server.scene.configure_environment_map(hdri=None)
        self.sessions: dict[int, Session] = {}
        self.server.on_client_connect(self._connect)
        self.server.on_client_disconnect(self._disconnect)

    def _connect(self, client: viser.ClientHandle) -> None:
        self.sessions[client.client_id] = Session(client, self.scenario)

    def _disconnect(self, client: viser.ClientHandle) -> None:
        session = self.sessions.pop(client.client_id, None)
        if session is not None:
            session.close()

    def stop(self) -> None:
        for session in self.sessions.values():
            session.close()
        self.server.stop()


def serve(path: str | None, host: str = "127.0.0.1", port: int = 8080) -> int:
    """`dapf serve`: validate the file first (exit 2 on error), then serve until Ctrl-C."""
    try:
        scenario = load_scenario(path or DEFAULT_SCENARIO)
    except ScenarioError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    logging.basicConfig(level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")
    app = App(scenario, host=host, port=port)
    where = "this machine only" if host in ("127.0.0.1", "localhost", "::1") else f"every client that can reach {host}"
    print(f"dapf: serving {scenario.name} at http://{host}:{port} (reachable from {where}); Ctrl-C stops", flush=True)
    try:
        while True:
            time.sleep(3600)
    except KeyboardInterrupt:
        app.stop()
    return 0
