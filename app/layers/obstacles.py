"""The obstacles layer: each obstacle a prism standing on the ground, which the pointer can click and drag.

A scene of more obstacles than an edited scene holds (a grid map's thousands of polygons) is one
mesh in one scene node instead (prisms.py): a node per polygon would swamp the client. Its
obstacles are then not clicked or dragged one by one; start and goal still are.
"""

from __future__ import annotations

import logging
from functools import partial
from typing import Any

import numpy as np
import trimesh
import viser
from shapely.geometry import Polygon

from dapf_core import Plans, Scenario

from ..prisms import prism_mesh
from ..style import FLAT_OBSTACLE_TOP, OBSTACLE_COLOR, OBSTACLE_TOP, SELECTED_COLOR
from ..world import to_scene
from .base import Canvas, Nodes, Source

log = logging.getLogger("dapf.app")
MERGE_OBSTACLES = 400  # more obstacles than this (or MERGE_VERTICES vertices) are drawn as one mesh
MERGE_VERTICES = 20_000


def merged(scenario: Scenario) -> bool:
    """Whether `scenario`'s obstacles are drawn as one mesh (a grid map's), not one node each."""
    return len(scenario.obstacles) > MERGE_OBSTACLES or sum(map(len, scenario.obstacles)) > MERGE_VERTICES


class ObstaclesLayer(Nodes):
    """The scenario's obstacles (the selected one in its own colour); clicks and drags go to the canvas."""

    source: Source = "scenario"

    def __init__(self, canvas: Canvas):
        super().__init__(canvas)
        self.solids: dict[int, viser.MeshHandle] = {}  # obstacle index -> its prism
        self.mesh: viser.MeshHandle | None = None  # all obstacles as one mesh (a scene of many)
        self._mesh_of: tuple | None = None  # the obstacles that mesh shows

    def draw(self, scenario: Scenario, plans: Plans | None) -> None:
        if merged(scenario):
            self._draw_mesh(scenario)
            return
        for k in range(len(scenario.obstacles)):
            self.draw_one(scenario, k)

    def take(self) -> list[Any]:
        solids, self.solids = list(self.solids.values()), {}
        if self.mesh is not None:
            solids.append(self.mesh)
            self.mesh, self._mesh_of = None, None
        return solids

    def set_visible(self, visible: bool) -> None:
        for handle in self.solids.values():
            handle.visible = visible
        if self.mesh is not None:
            self.mesh.visible = visible

    def show(self, scenario: Scenario) -> None:
        """Every obstacle of `scenario` drawn again in place (the old nodes removed one by one)."""
        if merged(scenario):
            for k in list(self.solids):
                self.solids.pop(k).remove()
            self._draw_mesh(scenario)
            return
        if self.mesh is not None:
            self.mesh.remove()
            self.mesh, self._mesh_of = None, None
        for k in range(len(scenario.obstacles)):
            self.draw_one(scenario, k)
        for k in [k for k in self.solids if k >= len(scenario.obstacles)]:
            self.solids.pop(k).remove()

    def _draw_mesh(self, scenario: Scenario) -> None:
        """All of `scenario`'s obstacles as one flat-shaded mesh (drawn once per obstacle set)."""
        if self.mesh is not None and self._mesh_of is scenario.obstacles:
            return
        canvas = self.canvas
        top = FLAT_OBSTACLE_TOP if canvas.flat else OBSTACLE_TOP
        vertices, faces = prism_mesh([to_scene(scenario.bounds, ring) for ring in scenario.obstacles], top)
        handle = canvas.client.scene.add_mesh_simple(canvas.unique("/obstacles/all"), vertices, faces,
                                                     color=OBSTACLE_COLOR, flat_shading=True, side="double")
        old, self.mesh, self._mesh_of = self.mesh, handle, scenario.obstacles
        if old is not None:
            old.remove()

    def draw_one(self, scenario: Scenario, k: int) -> None:
        """A prism from the ground to OBSTACLE_TOP, flat-shaded so its sides read as sides (replacing obstacle k's).
        In a scene drawn as one mesh: that mesh, drawn again if the obstacles changed."""
        if merged(scenario):
            self._draw_mesh(scenario)
            return
        canvas = self.canvas
        ring = Polygon(to_scene(scenario.bounds, scenario.obstacles[k]))
        top = FLAT_OBSTACLE_TOP if canvas.flat else OBSTACLE_TOP
        try:
            solid = trimesh.creation.extrude_polygon(ring, top)
        except Exception as exc:  # triangulation can fail on slivers: draw its hull instead, never crash
            log.warning("obstacle %d could not be extruded (%s); drawn as its convex hull", k, exc)
            hull = ring.convex_hull
            solid = trimesh.creation.extrude_polygon(hull if hull.geom_type == "Polygon" and hull.area > 0
                                                     else ring.buffer(1e-3), top)
        handle = canvas.client.scene.add_mesh_simple(
            canvas.unique(f"/obstacles/{k}"), np.asarray(solid.vertices, dtype=np.float32),
            np.asarray(solid.faces, dtype=np.uint32), color=SELECTED_COLOR if k == canvas.selected else OBSTACLE_COLOR,
            flat_shading=True, side="double",
        )
        handle.on_click(partial(canvas.obstacle_clicked, k))
        handle.on_drag(partial(canvas.obstacle_dragged, k))
        old = self.solids.get(k)
        self.solids[k] = handle
        if old is not None:
            old.remove()

    def offset(self, index: int, x: float, y: float) -> None:
        """Show obstacle `index` moved by (x, y) scene units while it is dragged."""
        handle = self.solids.get(index)
        if handle is not None:
            handle.position = (x, y, 0.0)
