"""An on-request planner's tree or roadmap (RRT*'s tree, PRM*'s or the Voronoi roadmap), drawn
over the sheet in the planner's colour like the VG's graph layer (a teaching layer, off by default).

It draws what the plan's run kept for display (`Plans.extras[key]`: anything with `nodes` (N, 2)
and `edges` (E, 2) node indices), at most MAX_ROADMAP_EDGES edges.
"""

from __future__ import annotations

import html

import numpy as np

from dapf_core import Plans, Scenario

from ..style import COLORS, dot_html
from .base import Canvas, Nodes

MAX_ROADMAP_EDGES = 20000  # drawn at most (the first ones); the legend says how many there were
ROADMAP_PIECES = 3  # each edge is draped over the sheet in this many pieces
ROADMAP_LIFT = 0.015  # under every path (their lifts start at 0.03): the planner's path reads over its tree
TINT = 0.45  # the edges are the planner's colour this far towards white, so its path (full colour) stands out


def lighter(color: tuple[int, int, int], share: float = TINT) -> tuple[int, int, int]:
    """`color` mixed with white (`share` of white): the same hue, paler."""
    r, g, b = (round(c + (255 - c) * share) for c in color)
    return r, g, b


def edge_pieces(nodes: np.ndarray, edges: np.ndarray, pieces: int) -> np.ndarray:
    """(E, pieces + 1, 2) scenario points along each edge (its ends included), to drape over the sheet."""
    a, b = nodes[edges[:, 0]], nodes[edges[:, 1]]
    t = np.linspace(0.0, 1.0, pieces + 1)
    return a[:, None, :] + t[None, :, None] * (b - a)[:, None, :]


class RoadmapLayer(Nodes):
    """Planner `planner`'s tree or roadmap of each plan, kept under `key` in the plan's extras."""

    only_when_shown = True  # thousands of edges: drawn only while its box is ticked

    def __init__(self, canvas: Canvas, key: str, planner: str, title: str):
        super().__init__(canvas)
        self.key, self.planner, self.title = key, planner, title  # title: the legend's name ("RRT* tree")
        self.counts: tuple[int, int] | None = None  # nodes and edges of the drawing on screen

    def draw(self, scenario: Scenario, plans: Plans | None) -> None:
        self.counts = None
        graph = plans.extras.get(self.key) if plans is not None else None
        if graph is None:
            return
        nodes = np.asarray(graph.nodes, dtype=float).reshape(-1, 2)
        edges = np.asarray(graph.edges, dtype=np.int64).reshape(-1, 2)
        self.counts = (len(nodes), len(edges))
        canvas, color = self.canvas, COLORS[self.planner]
        scene = canvas.client.scene
        if len(nodes):
            self.nodes.append(scene.add_point_cloud(canvas.unique(f"/roadmaps/{self.key}/nodes"),
                                                    canvas.surface_xyz(nodes, ROADMAP_LIFT), color, point_size=0.035,
                                                    point_shape="circle", point_shading="flat"))
        shown = edges[:MAX_ROADMAP_EDGES]
        if len(shown):
            pts = edge_pieces(nodes, shown, ROADMAP_PIECES)
            xyz = canvas.surface_xyz(pts.reshape(-1, 2), ROADMAP_LIFT).reshape(len(pts), ROADMAP_PIECES + 1, 3)
            segs = np.stack([xyz[:, :-1], xyz[:, 1:]], axis=2).reshape(-1, 2, 3)
            self.nodes.append(scene.add_line_segments(canvas.unique(f"/roadmaps/{self.key}/edges"), segs,
                                                      lighter(color), thickness=0.012))

    def legend(self, plans: Plans, figure: bool) -> str | None:
        if self.counts is None or not self.nodes:
            return None
        n, e = self.counts
        more = f" ({MAX_ROADMAP_EDGES} shown)" if e > MAX_ROADMAP_EDGES else ""
        return f"{dot_html(COLORS[self.planner])} {html.escape(f'{self.title}: {n} nodes, {e} edges{more}')}"
