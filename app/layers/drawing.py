"""The drawing layer: the shape being drawn (its points and edges so far) and the selected
obstacle's vertex handles (drag one, click one to choose it, click an edge's middle to insert)."""

from __future__ import annotations

from functools import partial
from typing import Any

import numpy as np

from dapf_core import Plans, Scenario

from ..style import FLAT_OBSTACLE_TOP, OBSTACLE_TOP
from .base import Canvas, Nodes, Source

POINT_COLOR = (213, 94, 0)  # the unfinished shape: vermilion, apart from every path's colour
VERTEX_COLOR, CHOSEN_COLOR, MIDPOINT_COLOR = (40, 40, 40), (213, 94, 0), (255, 255, 255)
HANDLE_RADIUS = 0.11


class DrawingLayer(Nodes):
    """What the canvas's `drawing` (the points placed) and its selected obstacle's vertices show."""

    source: Source = "scenario"

    def __init__(self, canvas: Canvas):
        super().__init__(canvas)
        self.vertex_handles: list[Any] = []  # the selected obstacle's, in ring order
        self.midpoint_handles: list[Any] = []

    def take(self) -> list[Any]:
        self.vertex_handles, self.midpoint_handles = [], []
        return super().take()

    def redraw(self, scenario: Scenario) -> None:
        """Draw again now (the points or the selection changed), the old nodes removed after."""
        old = self.take()
        self.draw(scenario, None)
        for node in old:
            node.remove()

    def _handle_points(self, scenario: Scenario, k: int) -> tuple[np.ndarray, np.ndarray]:
        """Scene points of obstacle k's vertex handles (on its top) and its edges' middles."""
        ring = np.asarray(scenario.obstacles[k], float)
        top = (FLAT_OBSTACLE_TOP if self.canvas.flat else OBSTACLE_TOP) + 0.02
        at = self.canvas.scene_xyz(np.column_stack([ring, np.full(len(ring), top)]))
        return at, (at + np.roll(at, -1, axis=0)) / 2

    def move_handles(self, scenario: Scenario) -> bool:
        """Move the handles drawn to the selected obstacle's vertices, if it still has as many (else False)."""
        k = self.canvas.selected
        if k is None or k >= len(scenario.obstacles) or len(scenario.obstacles[k]) != len(self.vertex_handles):
            return False
        at, mids = self._handle_points(scenario, k)
        for handle, p in zip(self.vertex_handles + self.midpoint_handles, np.vstack([at, mids])):
            handle.position = tuple(float(c) for c in p)
        return True

    def draw(self, scenario: Scenario, plans: Plans | None) -> None:
        canvas = self.canvas
        scene = canvas.client.scene
        points = canvas.drawing
        if points:
            xyz = canvas.surface_xyz(np.asarray(points, float), 0.08)
            for n, p in enumerate(xyz):
                self.nodes.append(scene.add_icosphere(canvas.unique(f"/drawing/point-{n}"), radius=0.09,
                                                      color=POINT_COLOR, position=tuple(p)))
            if len(xyz) > 1:
                self.nodes.append(scene.add_line_segments(canvas.unique("/drawing/edges"),
                                                          np.stack([xyz[:-1], xyz[1:]], axis=1), POINT_COLOR,
                                                          thickness=0.06))
        selected = canvas.selected
        if selected is not None and selected < len(scenario.obstacles) and canvas.handles_visible:
            self._handles(scenario, selected)

    def _handles(self, scenario: Scenario, k: int) -> None:
        canvas = self.canvas
        scene = canvas.client.scene
        at, mids = self._handle_points(scenario, k)
        chosen = canvas.vertex
        for v, p in enumerate(at):
            handle = scene.add_icosphere(canvas.unique(f"/drawing/vertex-{v}"), radius=HANDLE_RADIUS,
                                         color=CHOSEN_COLOR if v == chosen else VERTEX_COLOR, position=tuple(p))
            handle.on_click(partial(canvas.vertex_clicked, k, v))
            handle.on_drag(partial(canvas.vertex_dragged, k, v))
            self.vertex_handles.append(handle)
        for e, p in enumerate(mids):
            handle = scene.add_icosphere(canvas.unique(f"/drawing/edge-{e}"), radius=HANDLE_RADIUS * 0.7,
                                         color=MIDPOINT_COLOR, position=tuple(p))
            handle.on_click(partial(canvas.edge_clicked, k, e))
            self.midpoint_handles.append(handle)
        self.nodes += self.vertex_handles + self.midpoint_handles
