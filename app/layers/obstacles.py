"""The obstacles layer: each obstacle a prism standing on the ground, which the pointer can click and drag."""

from __future__ import annotations

import logging
from functools import partial
from typing import Any

import numpy as np
import trimesh
import viser
from shapely.geometry import Polygon

from dapf_core import Plans, Scenario

from ..style import FLAT_OBSTACLE_TOP, OBSTACLE_COLOR, OBSTACLE_TOP, SELECTED_COLOR
from ..world import to_scene
from .base import Canvas, Nodes, Source

log = logging.getLogger("dapf.app")


class ObstaclesLayer(Nodes):
    """The scenario's obstacles (the selected one in its own colour); clicks and drags go to the canvas."""

    source: Source = "scenario"

    def __init__(self, canvas: Canvas):
        super().__init__(canvas)
        self.solids: dict[int, viser.MeshHandle] = {}  # obstacle index -> its prism

    def draw(self, scenario: Scenario, plans: Plans | None) -> None:
        for k in range(len(scenario.obstacles)):
            self.draw_one(scenario, k)

    def take(self) -> list[Any]:
        solids, self.solids = list(self.solids.values()), {}
        return solids

    def set_visible(self, visible: bool) -> None:
        for handle in self.solids.values():
            handle.visible = visible

    def show(self, scenario: Scenario) -> None:
        """Every obstacle of `scenario` drawn again in place (the old nodes removed one by one)."""
        for k in range(len(scenario.obstacles)):
            self.draw_one(scenario, k)
        for k in [k for k in self.solids if k >= len(scenario.obstacles)]:
            self.solids.pop(k).remove()

    def draw_one(self, scenario: Scenario, k: int) -> None:
        """A prism from the ground to OBSTACLE_TOP, flat-shaded so its sides read as sides (replacing obstacle k's)."""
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
