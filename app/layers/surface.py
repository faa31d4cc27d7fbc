"""The potential surface layer: the plan's field as a viridis sheet (flat: a heat map on the
ground) with its contour lines and, three times as thick, the rim of each trap's basin:
a local minimum's bowl reads on the sheet itself, not only in the replay's tint."""

from __future__ import annotations

import numpy as np

from dapf_core import Plans, Scenario

from ..style import CONTOUR_COLOR, CONTOUR_LIFT, CONTOUR_THICKNESS, RIM_COLOR, RIM_THICKNESS
from ..surface import contour_lines, rim_lines, surface_mesh
from .base import Nodes


class SurfaceLayer(Nodes):
    """The sheet of the scene's grid (worked out by the scene: every height follows it) and its contours."""

    def draw(self, scenario: Scenario, plans: Plans | None) -> None:
        grid = self.canvas.grid
        if grid is None:
            return
        scene = self.canvas.client.scene
        self.nodes.append(scene.add_mesh_trimesh(
            self.canvas.unique("/surface"), surface_mesh(grid, scenario.bounds, flat=self.canvas.flat)))
        for name, segs, color, thickness, lift in (
                ("contours", contour_lines(grid), CONTOUR_COLOR, CONTOUR_THICKNESS, CONTOUR_LIFT),
                ("rims", rim_lines(grid), RIM_COLOR, RIM_THICKNESS, CONTOUR_LIFT * 1.2)):
            if len(segs):
                pts = self.canvas.surface_xyz(segs.reshape(-1, 2), lift).reshape(-1, 2, 3).astype(np.float32)
                self.nodes.append(scene.add_line_segments(self.canvas.unique(f"/surface-{name}"), pts, color,
                                                          thickness=thickness))
