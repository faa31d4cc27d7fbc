"""The configuration-space layer: for a disc robot of radius R > 0, the obstacles grown by R and
the bounds shrunk by R, translucent over the obstacles themselves: where the robot's centre may go."""

from __future__ import annotations

import html
import logging

import numpy as np
import trimesh
from shapely.geometry import Polygon

from dapf_core import Plans, Scenario

from ..style import FLAT_OBSTACLE_TOP, OBSTACLE_TOP, SPACE_COLOR, SPACE_OPACITY
from ..world import to_scene
from .base import Nodes

log = logging.getLogger("dapf.app")


class SpaceLayer(Nodes):
    """The plan's configuration space (`plans.space`), drawn only when it differs from the scenario."""

    def draw(self, scenario: Scenario, plans: Plans | None) -> None:
        space = plans.space if plans is not None else None
        if space is None or space == scenario or not space.obstacles:
            return
        canvas, scene = self.canvas, self.canvas.client.scene
        top = (FLAT_OBSTACLE_TOP if canvas.flat else OBSTACLE_TOP) * 0.98  # just under the obstacles' tops
        for k, ring in enumerate(space.obstacles):
            polygon = Polygon(to_scene(scenario.bounds, ring))
            try:
                solid = trimesh.creation.extrude_polygon(polygon, top)
            except Exception as exc:  # a sliver that cannot be triangulated: leave it out, never crash
                log.warning("grown obstacle %d could not be drawn (%s)", k, exc)
                continue
            self.nodes.append(scene.add_mesh_simple(
                canvas.unique(f"/space/{k}"), np.asarray(solid.vertices, dtype=np.float32),
                np.asarray(solid.faces, dtype=np.uint32), color=SPACE_COLOR, opacity=SPACE_OPACITY, side="double",
                cast_shadow=False, receive_shadow=False))
        x0, y0, x1, y1 = space.bounds
        frame = np.array(to_scene(scenario.bounds, [(x0, y0), (x1, y0), (x1, y1), (x0, y1), (x0, y0)]), dtype=float)
        pts = np.column_stack([frame, np.full(len(frame), 0.01)])
        self.nodes.append(scene.add_line_segments(canvas.unique("/space/bounds"), np.stack([pts[:-1], pts[1:]], axis=1),
                                                  SPACE_COLOR, thickness=0.03))

    def legend(self, plans: Plans, figure: bool) -> str | None:
        radius = plans.dapf.stats.get("params", {}).get("robot_radius", 0.0) if "dapf" in plans.results else 0.0
        if not radius:
            return None
        swatch = "rgba({},{},{},0.6)".format(*SPACE_COLOR)
        return (f"<span style='white-space:nowrap'><span style='display:inline-block;width:28px;height:10px;"
                f"background:{swatch}'></span> {html.escape(f'configuration space: obstacles grown by R = {radius:g}')}</span>")
