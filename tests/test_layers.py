"""Scene layers through the registry, with a fake viser client and no browser: a layer added
in one place is drawn from each plan, follows the layer toggles and a replay, and is cleared."""

from contextlib import contextmanager

import numpy as np
import pytest

from dapf import layers
from dapf.layers import LayerKind
from dapf.layers.base import Nodes
from dapf.scene import Scene
from dapf.view import overlay_html
from dapf.world import to_scene
from dapf_core import load_scenario, plan

from .conftest import STATIC


class FakeNode:
    """A scene node as viser returns it: its arguments, whether it is shown and whether removed."""

    def __init__(self, kind, args, kwargs):
        self.kind, self.args, self.kwargs = kind, args, kwargs
        self.visible = kwargs.get("visible", True)
        self.position = kwargs.get("position", (0.0, 0.0, 0.0))
        self.removed = False

    def remove(self):
        assert not self.removed, f"{self.kind} {self.args[0]} removed twice"
        self.removed = True

    def on_click(self, callback):
        return callback

    on_drag = on_update = on_click


class FakeSceneApi:
    def __init__(self):
        self.nodes = []

    def on_click(self, modifier=None):
        return lambda callback: callback

    def __getattr__(self, name):
        if not name.startswith("add_"):
            raise AttributeError(name)

        def add(*args, **kwargs):
            node = FakeNode(name, args, kwargs)
            self.nodes.append(node)
            return node
        return add


class FakeClient:
    def __init__(self):
        self.scene = FakeSceneApi()

    @contextmanager
    def atomic(self):
        yield


class Events:
    def drag_endpoint(self, which, xy):
        return True

    def drag_obstacle(self, index, phase, dx=0.0, dy=0.0):
        return True

    def select(self, index):
        pass

    def add_obstacle(self, center=None):
        return True


class Waypoints(Nodes):
    """The trivial layer of the test: a dot at each waypoint of the optimal path, on the surface."""

    def draw(self, scenario, plans):
        if plans is not None and plans.vg.found:
            self.nodes.append(self.canvas.client.scene.add_point_cloud(
                self.canvas.unique("/waypoints"), self.canvas.surface_xyz(plans.vg.path, 0.1), (255, 0, 0), point_size=0.05))

    def legend(self, plans, figure):
        return f"waypoints: {len(plans.vg.path)}"


@pytest.fixture
def registered(monkeypatch):
    monkeypatch.setattr(layers, "REGISTRY", [*layers.REGISTRY, LayerKind("waypoints", Waypoints, "the optimum's waypoints")])


@pytest.fixture(scope="module")
def planned():
    scenario = load_scenario(STATIC / "u_trap.json")
    return scenario, plan(scenario)


def live(scene, name):
    return [n for n in scene.stack[name].nodes if not n.removed]


def test_a_registered_layer_is_drawn_toggled_and_cleared(registered, planned):
    scenario, plans = planned
    assert "waypoints" in layers.toggles() and "waypoints" in layers.default_toggles()
    assert layers.labels()["waypoints"] == "the optimum's waypoints"
    assert layers.check(["surface", "waypoints"]) == ["surface", "waypoints"]
    scene = Scene(FakeClient(), Events())
    assert "waypoints" in scene.layers  # ticked by default, like the panel's box
    scene.show_scenario(scenario, None)
    assert live(scene, "waypoints") == []  # nothing until a plan
    scene.show_plans(scenario, plans)

    (dots,) = live(scene, "waypoints")
    points = dots.args[1]
    assert dots.visible and np.allclose(points[:, :2], to_scene(scenario.bounds, plans.vg.path))
    assert np.allclose(points[:, 2], scene.height_at(plans.vg.path) + 0.1)  # on the sheet, not the ground
    assert points[:, 2].max() > 0.5
    row = f"waypoints: {len(plans.vg.path)}"
    assert row in scene.legend_rows() and row in overlay_html(scenario, None, 1.0, layer_rows=scene.legend_rows())

    # The toggle path (the panel's box calls show_layers): hidden, its legend row gone, then back.
    others = [name for name in layers.default_toggles() if name != "waypoints"]
    scene.show_layers(others)
    assert not dots.visible and not dots.removed and row not in scene.legend_rows()
    scene.show_layers([*others, "waypoints"])
    assert dots.visible and row in scene.legend_rows()

    # It does not step aside for a replay; the plan's paths do.
    scene.show_replaying(True)
    assert dots.visible and not any(n.visible for n in live(scene, "dapf"))
    scene.show_replaying(False)
    assert all(n.visible for n in live(scene, "dapf"))

    # The next plan clears it and draws it again; with the surface hidden it lies on the ground.
    scene.show_layers(["dapf", "waypoints"])
    assert dots.removed
    (flat,) = live(scene, "waypoints")
    assert np.allclose(flat.args[1][:, 2], 0.1)
    scene.show_plans(scenario, plans)
    assert flat.removed and len(live(scene, "waypoints")) == 1

    # A new scenario hides the old plan's drawing until its own plan comes.
    scene.show_scenario(scenario.with_endpoint("start", (110.0, 310.0)), None)
    assert not any(n.visible for n in live(scene, "waypoints"))


def test_an_unknown_layer_is_refused_naming_the_known_ones():
    scene = Scene(FakeClient(), Events())
    with pytest.raises(ValueError, match=r"layers: unknown nope \(known: surface, dapf, .*graph\)"):
        scene.show_layers(["surface", "nope"])


def test_the_configuration_space_is_drawn_for_a_disc_robot_only(planned):
    from dapf_core import FieldParams

    scenario, point_plans = planned
    scene = Scene(FakeClient(), Events())
    scene.show_scenario(scenario, None)
    scene.show_plans(scenario, point_plans)
    assert live(scene, "space") == [] and not any("configuration space" in row for row in scene.legend_rows())
    disc = plan(scenario, FieldParams.from_scenario(scenario, robot_radius=12.0))
    scene.show_plans(scenario, disc)
    drawn = live(scene, "space")
    meshes = [n for n in drawn if n.kind == "add_mesh_simple"]
    assert len(meshes) == len(disc.space.obstacles) and all(0 < m.kwargs["opacity"] < 1 for m in meshes)
    # Each grown obstacle lies where the space says, in scene units, and covers its original.
    for mesh, ring in zip(meshes, disc.space.obstacles):
        xy = mesh.args[1][:, :2]
        want = to_scene(scenario.bounds, ring)
        assert np.allclose(xy.min(axis=0), want.min(axis=0)) and np.allclose(xy.max(axis=0), want.max(axis=0))
    (frame,) = [n for n in drawn if n.kind == "add_line_segments"]  # the shrunk bounds
    corner = to_scene(scenario.bounds, [disc.space.bounds[:2]])[0]
    assert np.allclose(frame.args[1][:, :, :2].reshape(-1, 2).min(axis=0), corner)
    assert any("grown by R = 12" in row for row in scene.legend_rows())
    scene.show_layers([name for name in layers.default_toggles() if name != "space"])
    assert not any(n.visible for n in live(scene, "space"))


def test_the_play_robot_is_a_disc_of_the_robot_radius(planned):
    from dapf_core import FieldParams

    scenario, point_plans = planned
    scene = Scene(FakeClient(), Events())
    scene.show_scenario(scenario, None)
    scene.show_plans(scenario, point_plans)
    scene.show_robot((1.0, 1.0, 0.5))
    assert scene.robot.handle.kind == "add_icosphere"
    scene.show_robot(None)
    disc_plans = plan(scenario, FieldParams.from_scenario(scenario, robot_radius=12.0))
    scene.show_plans(scenario, disc_plans)
    scene.show_robot((1.0, 1.0, 0.5))
    disc = scene.robot.handle
    assert disc.kind == "add_mesh_simple"
    spread = np.hypot(*disc.args[1][:, :2].T).max()  # the disc's radius in scene units
    assert spread == pytest.approx(12.0 * scene.scale, rel=1e-6)
    scene.show_robot((2.0, 1.0, 0.5))
    assert scene.robot.handle is disc and disc.position[:2] == (2.0, 1.0)  # moved, not drawn again
    scene.show_robot(None)
    assert disc.removed and scene.robot.handle is None


def test_a_stuck_classic_walk_keeps_its_legend_row_in_figures(planned):
    """`dapf shot`'s legend (figure rows) names the classic field where its walk is drawn, stuck,
    and leaves out only planners that drew nothing."""
    scenario, plans = planned
    assert not plans.classic.found and plans.classic.stats.get("stuck_at") is not None
    scene = Scene(FakeClient(), Events())
    scene.show_scenario(scenario, None)
    scene.show_plans(scenario, plans)
    steps = len(plans.classic.stats["walk"]) - 1
    for figure in (True, False):
        rows = [r for r in scene.legend_rows(figure=figure) if "classic potential field" in r]
        assert len(rows) == 1 and f"classic potential field: stuck after {steps} steps" in rows[0]
    assert live(scene, "classic")  # and its walk is what is drawn


def test_the_overview_names_an_edited_scene_as_edited(planned):
    scenario, _ = planned
    assert "<b>u_trap</b>" in overlay_html(scenario, None, 1.0)
    edited = overlay_html(scenario.with_changes(obstacles=()), None, 1.0, origin="u_trap (edited)")
    assert "<b>u_trap (edited)</b> &middot; 0 obstacles" in edited


def test_an_obstacle_is_a_closed_prism_and_the_plan_view_lowers_it_in_place(planned):
    import trimesh
    from shapely.geometry import Polygon

    from dapf.layers.obstacles import prism
    from dapf.style import FLAT_OBSTACLE_TOP, OBSTACLE_TOP

    scenario, plans = planned
    ring = Polygon(to_scene(scenario.bounds, scenario.obstacles[0]))
    vertices, faces = prism(ring, 2.0)
    mesh = trimesh.Trimesh(vertices, faces)
    assert mesh.is_watertight and mesh.is_winding_consistent
    assert mesh.volume == pytest.approx(ring.area * 2.0, rel=1e-5)  # positive: every face looks outwards
    holed = Polygon([(0, 0), (4, 0), (4, 4), (0, 4)], [[(1, 1), (1, 3), (3, 3), (3, 1)]])
    assert trimesh.Trimesh(*prism(holed, 1.0)).volume == pytest.approx(12.0)

    scene = Scene(FakeClient(), Events())
    scene.show_scenario(scenario, None)
    (solid,) = live(scene, "obstacles") or list(scene.stack["obstacles"].solids.values())
    assert not scene.flat
    scene.show_layers(["dapf"])  # the surface hidden: everything on the ground, the prism a slab
    assert scene.flat and not solid.removed  # the same node ...
    assert solid.scale == pytest.approx((1.0, 1.0, FLAT_OBSTACLE_TOP / OBSTACLE_TOP))  # ... lowered
    scene.show_layers(["surface", "dapf"])
    assert solid.scale == pytest.approx((1.0, 1.0, 1.0)) and not solid.removed
