"""The visibility graph layer: the VG's search, drawn over the sheet (a teaching layer, off by default).

The nodes inside the search's final ellipse, their visible bitangent edges (the shortest
MAX_GRAPH_EDGES) and the ellipse, worked out once per plan from the plan's own graph.
"""

from __future__ import annotations

import html
from typing import Any

import numpy as np

from dapf_core import Plans, Scenario, VisibilityGraph

from ..style import GRAPH_COLOR, graph_text, swatch_svg
from ..surface import drape
from .base import DASH, Canvas, Nodes, dashes

MAX_GRAPH_EDGES = 4000  # the graph layer draws at most this many edges (the shortest)
GRAPH_PIECES = 6  # each graph edge is draped over the sheet in this many pieces
GRAPH_LIFT = 0.2  # the graph layer floats this far above the sheet, over the paths


class GraphLayer(Nodes):
    """The VG's search of each plan; `search` is what was drawn (a dapf_core GraphLayer), or None."""

    only_when_shown = True  # working it out costs a search over the graph: only while its box is ticked

    def __init__(self, canvas: Canvas):
        super().__init__(canvas)
        self._of: tuple[Plans, Any] | None = None  # the plan whose search was worked out, and it

    @property
    def search(self) -> Any:
        return self._of[1] if self._of is not None and self.nodes else None

    def draw(self, scenario: Scenario, plans: Plans | None) -> None:
        vg = plans.vg if plans is not None else None
        if plans is None or vg is None or not vg.found or "bound" not in vg.stats:
            return
        if self._of is None or self._of[0] is not plans:
            graph = plans.graph if plans.graph is not None else VisibilityGraph(plans.free_space)
            self._of = (plans, graph.layer(scenario.start, scenario.goal, vg.stats["bound"], max_edges=MAX_GRAPH_EDGES))
        layer, canvas = self._of[1], self.canvas
        scene = canvas.client.scene
        if len(layer.nodes):
            self.nodes.append(scene.add_point_cloud(canvas.unique("/graph/nodes"), canvas.surface_xyz(layer.nodes, GRAPH_LIFT),
                                                    GRAPH_COLOR, point_size=0.09, point_shape="circle", point_shading="flat"))
        if len(layer.edges):
            t = np.linspace(0.0, 1.0, GRAPH_PIECES + 1)
            pts = layer.edges[:, :1, :] + t[None, :, None] * (layer.edges[:, 1:, :] - layer.edges[:, :1, :])
            xyz = canvas.surface_xyz(pts.reshape(-1, 2), GRAPH_LIFT).reshape(len(pts), GRAPH_PIECES + 1, 3)
            segs = np.stack([xyz[:, :-1], xyz[:, 1:]], axis=2).reshape(-1, 2, 3)
            self.nodes.append(scene.add_line_segments(canvas.unique("/graph/edges"), segs, GRAPH_COLOR, thickness=0.012))
        outline = canvas.surface_xyz(drape(layer.ellipse(), canvas.grid, 0.0)[:, :2], GRAPH_LIFT)
        self.nodes.append(scene.add_line_segments(canvas.unique("/graph/ellipse"), dashes(outline, *DASH["dashed"]),
                                                  GRAPH_COLOR, thickness=0.03))

    def legend(self, plans: Plans, figure: bool) -> str | None:
        search = self.search
        return None if search is None else f"{swatch_svg('vg')} {html.escape(graph_text(search))}"
