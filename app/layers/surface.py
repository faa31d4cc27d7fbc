"""The potential surface layer: the plan's field as a viridis sheet (flat: a heat map on the ground)."""

from __future__ import annotations

from dapf_core import Plans, Scenario

from ..surface import surface_mesh
from .base import Nodes


class SurfaceLayer(Nodes):
    """The sheet of the scene's grid (worked out by the scene: every height follows it)."""

    def draw(self, scenario: Scenario, plans: Plans | None) -> None:
        grid = self.canvas.grid
        if grid is not None:
            self.nodes.append(self.canvas.client.scene.add_mesh_trimesh(
                self.canvas.unique("/surface"), surface_mesh(grid, scenario.bounds, flat=self.canvas.flat)))
