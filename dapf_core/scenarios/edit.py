"""Scenario edits for interactive tools: each returns a new, re-validated Scenario or raises ScenarioError."""

from __future__ import annotations

import math

import numpy as np
from shapely.geometry import Point, Polygon

from .scenario import Scenario, ScenarioError


def _obstacle_index(scenario: Scenario, index: int) -> int:
    if not 0 <= index < len(scenario.obstacles):
        raise ScenarioError("edit", f"obstacles[{index}]", f"no such obstacle ({len(scenario.obstacles)} in the scenario)")
    return index


def translate_obstacle(scenario: Scenario, index: int, dx: float, dy: float, original=None) -> Scenario:
    """Move one obstacle by (dx, dy); `original` is its ring before a drag began (default: now)."""
    ring = np.asarray(original if original is not None else scenario.obstacles[_obstacle_index(scenario, index)], float)
    moved = tuple((float(x), float(y)) for x, y in ring + [dx, dy])
    obstacles = list(scenario.obstacles)
    obstacles[_obstacle_index(scenario, index)] = moved
    return scenario.with_changes(obstacles=tuple(obstacles))


def remove_obstacle(scenario: Scenario, index: int) -> Scenario:
    obstacles = list(scenario.obstacles)
    del obstacles[_obstacle_index(scenario, index)]
    return scenario.with_changes(obstacles=tuple(obstacles))


def clear_obstacles(scenario: Scenario) -> Scenario:
    return scenario.with_changes(obstacles=())


def default_square_side(scenario: Scenario) -> float:
    """A square that reads well on screen: 5% of the shorter side of the bounds."""
    return 0.05 * min(scenario.width, scenario.height)


def add_square(scenario: Scenario, center, side: float | None = None) -> Scenario:
    """Add an axis-aligned square centred at `center` (clipped into the bounds)."""
    side = default_square_side(scenario) if side is None else float(side)
    if not (math.isfinite(side) and side > 0):
        raise ScenarioError("edit", "side", f"must be a positive number, got {side!r}")
    x0, y0, x1, y1 = scenario.bounds
    h = side / 2
    cx = min(max(float(center[0]), x0 + h), x1 - h) if x1 - x0 > side else (x0 + x1) / 2
    cy = min(max(float(center[1]), y0 + h), y1 - h) if y1 - y0 > side else (y0 + y1) / 2
    ring = ((cx - h, cy - h), (cx + h, cy - h), (cx + h, cy + h), (cx - h, cy + h))
    return scenario.with_changes(obstacles=(*scenario.obstacles, ring))


def free_spot(scenario: Scenario, side: float | None = None) -> tuple[float, float]:
    """A centre near the middle of the bounds where a new square covers neither start nor goal."""
    side = default_square_side(scenario) if side is None else float(side)
    x0, y0, x1, y1 = scenario.bounds
    cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
    keep_clear = [Point(scenario.start).buffer(side), Point(scenario.goal).buffer(side)]
    for radius in np.linspace(0, 0.5 * max(x1 - x0, y1 - y0), 12):
        for angle in np.linspace(0, 2 * math.pi, 16, endpoint=False):
            x, y = cx + radius * math.cos(angle), cy + radius * math.sin(angle)
            square = Polygon.from_bounds(x - side / 2, y - side / 2, x + side / 2, y + side / 2)
            if x0 <= x <= x1 and y0 <= y <= y1 and not any(square.intersects(c) for c in keep_clear):
                return x, y
    return cx, cy

