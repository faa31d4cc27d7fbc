"""Scenario <-> scene coordinates and pointer rays, as pure functions.

The scene draws a scenario in scene units: the bounds' lower-left corner at the origin and the
longer side 10 units long, so every scenario, whatever its units, fills the same view.
"""

from __future__ import annotations

import numpy as np

Bounds = tuple[float, float, float, float]


def world_scale(bounds: Bounds) -> float:
    """Scene units per scenario unit: the longer side of the bounds becomes 10 scene units."""
    return 10.0 / max(bounds[2] - bounds[0], bounds[3] - bounds[1])


def scene_size(bounds: Bounds) -> tuple[float, float]:
    """(width, height) of the bounds in scene units."""
    s = world_scale(bounds)
    return (bounds[2] - bounds[0]) * s, (bounds[3] - bounds[1]) * s


def to_scene(bounds: Bounds, points) -> np.ndarray:
    """(n, 2) scenario points -> (n, 2) scene x, y."""
    return (np.asarray(points, dtype=float).reshape(-1, 2) - [bounds[0], bounds[1]]) * world_scale(bounds)


def to_scenario(bounds: Bounds, scene_xy) -> np.ndarray:
    """A scene point (x, y[, z]) -> its scenario (x, y)."""
    return np.asarray(scene_xy, dtype=float)[:2] / world_scale(bounds) + [bounds[0], bounds[1]]


def ray_plane(origin, direction, z: float) -> np.ndarray | None:
    """Where the ray origin + t direction (t > 0) meets the horizontal plane at height z, if it does."""
    origin, direction = np.asarray(origin, dtype=float), np.asarray(direction, dtype=float)
    if abs(direction[2]) < 1e-12:
        return None
    t = (z - origin[2]) / direction[2]
    return origin + t * direction if t > 0 else None
