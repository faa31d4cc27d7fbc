"""The Play robot's marker: a small sphere for a point robot, a flat disc of its radius for a disc robot."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import trimesh
import viser

from dapf_core import Plans

from .style import ROBOT_COLOR


def robot_radius(plans: Plans | None) -> float:
    """The robot radius a plan was made for (0: a point robot, or no plan)."""
    if plans is None or "dapf" not in plans.results:
        return 0.0
    return float(plans.results["dapf"].stats.get("params", {}).get("robot_radius", 0.0) or 0.0)


class RobotMarker:
    """One robot on a client's scene, moved along a path; `show(None, ...)` removes it."""

    def __init__(self, client: viser.ClientHandle, unique: Callable[[str], str]):
        self.client = client
        self.unique = unique
        self.handle: Any = None
        self.size = 0.0  # the disc radius it was drawn with (scene units; 0: the sphere)

    def show(self, position: tuple[float, float, float] | None, radius: float) -> None:
        """At `position` (scene units), a disc of `radius` scene units (0: a sphere)."""
        if position is None or (self.handle is not None and radius != self.size):
            if self.handle is not None:
                self.handle.remove()
                self.handle = None
            if position is None:
                return
        where = (position[0], position[1], position[2] + (0.02 if radius else 0.15))
        if self.handle is not None:
            self.handle.position = where
            return
        self.size = radius
        scene = self.client.scene
        if radius:
            disc = trimesh.creation.cylinder(radius=radius, height=0.04, sections=48)
            self.handle = scene.add_mesh_simple(self.unique("/robot"), np.asarray(disc.vertices, dtype=np.float32),
                                                np.asarray(disc.faces, dtype=np.uint32), color=ROBOT_COLOR, position=where)
        else:
            self.handle = scene.add_icosphere(self.unique("/robot"), radius=0.15, color=ROBOT_COLOR, position=where)
