"""The obstacles layer: each obstacle a prism standing on the ground, which the pointer can click and drag.

A scene of more obstacles than an edited scene holds (a grid map's thousands of polygons) is one
mesh in one scene node instead (prisms.py): a node per polygon would swamp the client. Its
obstacles are then not clicked or dragged one by one; start and goal still are.
"""

from __future__ import annotations

import logging
from functools import partial
from typing import Any

import mapbox_earcut
import numpy as np
import viser
from shapely.geometry import Polygon
from shapely.geometry.polygon import orient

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


def prism(ring: Polygon, top: float) -> tuple[np.ndarray, np.ndarray]:
    """(vertices float32, faces uint32) of `ring` extruded from the ground to `top`: its
    triangulation (earcut) at both ends and a wall on each edge of its rings, built directly (a
    trimesh extrusion costs several times as much, which 200 obstacles drawn at once feel)."""
    ring = orient(ring, 1.0)  # the outside counter-clockwise, holes clockwise: walls face out
    loops = [np.asarray(r.coords, dtype=float)[:-1] for r in (ring.exterior, *ring.interiors)]
    flat = np.vstack(loops)
    ends = np.cumsum([len(loop) for loop in loops]).astype(np.uint32)
    tris = mapbox_earcut.triangulate_float64(flat, ends).astype(np.int64).reshape(-1, 3)
    if not len(tris):
        raise ValueError("no triangles")
    a, b, c = flat[tris[:, 0]], flat[tris[:, 1]], flat[tris[:, 2]]
    cw = ((b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0]) < 0
    tris[cw] = tris[cw][:, ::-1]  # every triangle counter-clockwise (its normal up)
    starts = np.r_[0, ends[:-1]].astype(np.int64)
    p = np.arange(len(flat))
    q = np.concatenate([np.r_[np.arange(s + 1, e), s] for s, e in zip(starts, ends.astype(np.int64))])
    n = len(flat)
    vertices = np.vstack([np.column_stack([flat, np.zeros(n)]), np.column_stack([flat, np.full(n, top)])])
    faces = np.vstack([tris[:, ::-1], tris + n, np.column_stack([p, q, q + n]), np.column_stack([p, q + n, p + n])])
    return vertices.astype(np.float32), faces.astype(np.uint32)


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

    def reheight(self) -> bool:
        """The plan view's low slabs, or full height again: each prism (or the one mesh) scaled in
        height, none redrawn."""
        scale = self._scale()
        for handle in self.solids.values():
            handle.scale = scale
        if self.mesh is not None:
            self.mesh.scale = scale
        return True

    def _scale(self) -> tuple[float, float, float]:
        return 1.0, 1.0, (FLAT_OBSTACLE_TOP if self.canvas.flat else OBSTACLE_TOP) / OBSTACLE_TOP

    def _draw_mesh(self, scenario: Scenario) -> None:
        """All of `scenario`'s obstacles as one flat-shaded mesh (drawn once per obstacle set)."""
        if self.mesh is not None and self._mesh_of is scenario.obstacles:
            return
        canvas = self.canvas
        vertices, faces = prism_mesh([to_scene(scenario.bounds, ring) for ring in scenario.obstacles], OBSTACLE_TOP)
        handle = canvas.client.scene.add_mesh_simple(canvas.unique("/obstacles/all"), vertices, faces,
                                                     color=OBSTACLE_COLOR, flat_shading=True, side="double",
                                                     scale=self._scale())
        old, self.mesh, self._mesh_of = self.mesh, handle, scenario.obstacles
        if old is not None:
            old.remove()

    def draw_one(self, scenario: Scenario, k: int) -> None:
        """A prism from the ground to OBSTACLE_TOP (scaled down to a slab when flat), flat-shaded so
        its sides read as sides (replacing obstacle k's). In a scene drawn as one mesh: that mesh,
        drawn again if the obstacles changed."""
        if merged(scenario):
            self._draw_mesh(scenario)
            return
        canvas = self.canvas
        ring = Polygon(to_scene(scenario.bounds, scenario.obstacles[k]))
        try:
            vertices, faces = prism(ring, OBSTACLE_TOP)
        except Exception as exc:  # triangulation can fail on slivers: draw its hull instead, never crash
            log.warning("obstacle %d could not be extruded (%s); drawn as its convex hull", k, exc)
            hull = ring.convex_hull
            vertices, faces = prism(hull if hull.geom_type == "Polygon" and hull.area > 0 else ring.buffer(1e-3),
                                    OBSTACLE_TOP)
        handle = canvas.client.scene.add_mesh_simple(
            canvas.unique(f"/obstacles/{k}"), vertices, faces,
            color=SELECTED_COLOR if k == canvas.selected else OBSTACLE_COLOR, flat_shading=True, side="double",
            scale=self._scale(),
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
