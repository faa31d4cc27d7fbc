"""Drawn shapes and reshaping edits: a wall from a polyline, a polygon or a rectangle from clicks,
rotate / scale / vertex edits / duplicate of one obstacle. Each edit returns a new, re-validated
Scenario or raises ScenarioError with one line naming the field and the problem."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from shapely.geometry import LineString, Polygon
from shapely.validation import explain_validity

from .scenario import Ring, Scenario, ScenarioError

MITRE_LIMIT = 4.0  # a joint's mitre may reach this many half-thicknesses from its corner, else it is bevelled


def _fail(field: str, problem: str) -> ScenarioError:
    return ScenarioError("edit", field, problem)


def _points(points: Sequence[Sequence[float]], field: str) -> np.ndarray:
    """Finite (n, 2) points with consecutive repeats dropped."""
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    if not np.isfinite(pts).all():
        raise _fail(field, "every point must be finite")
    keep = np.r_[True, np.any(np.diff(pts, axis=0) != 0, axis=1)] if len(pts) else np.zeros(0, bool)
    return pts[keep]


def _as_ring(pts: np.ndarray) -> Ring:
    return tuple((float(x), float(y)) for x, y in pts)


def default_wall_thickness(scenario: Scenario) -> float:
    """A wall that reads well on screen and leaves gaps to plan through: 2% of the shorter side."""
    return 0.02 * min(scenario.width, scenario.height)


def wall_ring(points: Sequence[Sequence[float]], thickness: float, mitre_limit: float = MITRE_LIMIT) -> Ring:
    """The outline of a wall `thickness` wide along the polyline `points` (>= 2 distinct), its joints
    mitred; a joint whose mitre would reach beyond `mitre_limit` half-thicknesses is bevelled."""
    if not (math.isfinite(thickness) and thickness > 0):
        raise _fail("wall thickness", f"must be a positive number, got {thickness!r}")
    if not (math.isfinite(mitre_limit) and mitre_limit >= 1):
        raise _fail("mitre limit", f"must be at least 1, got {mitre_limit!r}")
    pts = _points(points, "wall")
    if len(pts) < 2:
        raise _fail("wall", f"needs at least 2 distinct corners, got {len(pts)}")
    if not LineString(pts).is_simple:
        raise _fail("wall", "its centre line crosses itself")
    h = thickness / 2
    d = np.diff(pts, axis=0)
    d /= np.linalg.norm(d, axis=1)[:, None]
    n = np.column_stack([-d[:, 1], d[:, 0]])  # left normals
    left, right = [pts[0] + h * n[0]], [pts[0] - h * n[0]]
    for k in range(1, len(pts) - 1):
        n0, n1, p = n[k - 1], n[k], pts[k]
        turn = d[k - 1, 0] * d[k, 1] - d[k - 1, 1] * d[k, 0]  # > 0: a left turn (the left side is inner)
        m = n0 + n1
        cos_half = float(np.linalg.norm(m)) / 2  # cos of half the turn: the mitre reaches h / cos_half
        if cos_half < 1e-9:
            raise _fail("wall", f"corner {k} folds straight back on itself")
        mitre = p + h * m / np.linalg.norm(m) / cos_half
        mitre_r = p - h * m / np.linalg.norm(m) / cos_half
        if abs(turn) < 1e-12:  # straight on: one point each side
            left.append(mitre)
            right.append(mitre_r)
        elif 1 / cos_half <= mitre_limit:
            left.append(mitre)
            right.append(mitre_r)
        elif turn > 0:  # outer side (right) bevelled, inner side (left) mitred
            left.append(mitre)
            right += [p - h * n0, p - h * n1]
        else:
            left += [p + h * n0, p + h * n1]
            right.append(mitre_r)
    left.append(pts[-1] + h * n[-1])
    right.append(pts[-1] - h * n[-1])
    ring = np.array(left + right[::-1])
    polygon = Polygon(ring)
    if not polygon.is_valid or polygon.area <= 0:
        raise _fail("wall", "too thick for its corners: its sides would cross (space the corners further apart)")
    return _as_ring(ring)


def polygon_ring(points: Sequence[Sequence[float]]) -> Ring:
    """A simple polygon's ring from its vertices in order, or ScenarioError saying why not."""
    pts = _points(points, "polygon")
    if len(pts) > 1 and np.all(pts[0] == pts[-1]):
        pts = pts[:-1]
    if len({(float(x), float(y)) for x, y in pts}) < 3:
        raise _fail("polygon", f"needs at least 3 distinct vertices, got {len({tuple(p) for p in pts.tolist()})}")
    polygon = Polygon(pts)
    if polygon.convex_hull.area == 0:
        raise _fail("polygon", "has zero area (its vertices are collinear)")
    if not polygon.is_valid:
        raise _fail("polygon", f"its edges cross ({explain_validity(polygon).split('[')[0].strip().lower()})")
    return _as_ring(pts)


def rectangle_ring(a: Sequence[float], b: Sequence[float]) -> Ring:
    """The axis-aligned rectangle with opposite corners `a` and `b`."""
    (x0, x1), (y0, y1) = sorted((float(a[0]), float(b[0]))), sorted((float(a[1]), float(b[1])))
    if not all(map(math.isfinite, (x0, x1, y0, y1))):
        raise _fail("rectangle", "corners must be finite")
    if x1 - x0 <= 0 or y1 - y0 <= 0:
        raise _fail("rectangle", f"has zero area ({x1 - x0:g} x {y1 - y0:g}): drag or click two opposite corners")
    return ((x0, y0), (x1, y0), (x1, y1), (x0, y1))


def add_ring(scenario: Scenario, ring: Sequence[Sequence[float]]) -> Scenario:
    """The scenario with one more obstacle, validated (covering start or goal is refused)."""
    return scenario.with_changes(obstacles=(*scenario.obstacles, _as_ring(np.asarray(ring, float))))


def _index(scenario: Scenario, index: int) -> int:
    if not 0 <= index < len(scenario.obstacles):
        raise _fail(f"obstacles[{index}]", f"no such obstacle ({len(scenario.obstacles)} in the scenario)")
    return index


def replace_ring(scenario: Scenario, index: int, ring: Sequence[Sequence[float]]) -> Scenario:
    """The scenario with obstacle `index`'s ring replaced, validated."""
    obstacles = list(scenario.obstacles)
    obstacles[_index(scenario, index)] = _as_ring(np.asarray(ring, float))
    return scenario.with_changes(obstacles=tuple(obstacles))


def ring_centroid(ring: Sequence[Sequence[float]]) -> tuple[float, float]:
    """The area centroid of a ring (what rotate and scale turn about)."""
    c = Polygon(ring).centroid
    return float(c.x), float(c.y)


def rotated_ring(ring: Sequence[Sequence[float]], degrees: float) -> Ring:
    """`ring` turned by `degrees` (counter-clockwise) about its centroid."""
    if not math.isfinite(degrees):
        raise _fail("rotation", f"must be a finite number of degrees, got {degrees!r}")
    pts = np.asarray(ring, float)
    c = np.array(ring_centroid(ring))
    a = math.radians(degrees)
    rot = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
    return _as_ring((pts - c) @ rot.T + c)


def scaled_ring(ring: Sequence[Sequence[float]], factor: float) -> Ring:
    """`ring` scaled by `factor` (> 0) about its centroid."""
    if not (math.isfinite(factor) and factor > 0):
        raise _fail("scale", f"must be a positive number, got {factor!r}")
    pts = np.asarray(ring, float)
    c = np.array(ring_centroid(ring))
    return _as_ring((pts - c) * factor + c)


def transform_obstacle(scenario: Scenario, index: int, degrees: float = 0.0, factor: float = 1.0,
                       original: Sequence[Sequence[float]] | None = None) -> Scenario:
    """Obstacle `index` rotated by `degrees` and scaled by `factor` about its centroid, both measured
    from `original` (its ring when the controls were set; default: now)."""
    base = original if original is not None else scenario.obstacles[_index(scenario, index)]
    return replace_ring(scenario, index, scaled_ring(rotated_ring(base, degrees), factor))


def _vertex(ring: Ring, vertex: int, index: int) -> int:
    if not 0 <= vertex < len(ring):
        raise _fail(f"obstacles[{index}]", f"no vertex {vertex} (it has {len(ring)})")
    return vertex


def move_vertex(scenario: Scenario, index: int, vertex: int, xy: Sequence[float]) -> Scenario:
    """Obstacle `index` with vertex `vertex` moved to `xy`."""
    ring = list(scenario.obstacles[_index(scenario, index)])
    ring[_vertex(scenario.obstacles[index], vertex, index)] = (float(xy[0]), float(xy[1]))
    return replace_ring(scenario, index, ring)


def insert_vertex(scenario: Scenario, index: int, edge: int, xy: Sequence[float] | None = None) -> Scenario:
    """Obstacle `index` with a new vertex on edge `edge` (vertex edge -> edge + 1), at `xy` (default: its middle)."""
    ring = list(scenario.obstacles[_index(scenario, index)])
    _vertex(scenario.obstacles[index], edge, index)
    a, b = np.asarray(ring[edge]), np.asarray(ring[(edge + 1) % len(ring)])
    point = (a + b) / 2 if xy is None else np.asarray(xy, float)
    ring.insert(edge + 1, (float(point[0]), float(point[1])))
    return replace_ring(scenario, index, ring)


def delete_vertex(scenario: Scenario, index: int, vertex: int) -> Scenario:
    """Obstacle `index` without vertex `vertex`; never fewer than 3 vertices."""
    ring = list(scenario.obstacles[_index(scenario, index)])
    _vertex(scenario.obstacles[index], vertex, index)
    if len(ring) <= 3:
        raise _fail(f"obstacles[{index}]", "a polygon keeps at least 3 vertices (delete the obstacle instead)")
    del ring[vertex]
    return replace_ring(scenario, index, ring)


def duplicate_obstacle(scenario: Scenario, index: int) -> Scenario:
    """A copy of obstacle `index` appended, set beside it (the first of a few offsets that is valid)."""
    ring = np.asarray(scenario.obstacles[_index(scenario, index)], float)
    w, h = np.ptp(ring, axis=0)
    step = max(w, h) * 1.2
    problem: ScenarioError | None = None
    for dx, dy in ((step, 0), (0, -step), (-step, 0), (0, step), (step, -step)):
        try:
            return add_ring(scenario, ring + [dx, dy])
        except ScenarioError as exc:
            problem = problem or exc
    assert problem is not None
    raise problem


def snap_point(scenario: Scenario, xy: Sequence[float], step: float) -> tuple[float, float]:
    """`xy` moved to the nearest node of a grid `step` apart from the bounds' corner, kept in the bounds
    (`step` 0: unchanged)."""
    if not (math.isfinite(step) and step >= 0):
        raise _fail("snap", f"must be a number >= 0, got {step!r}")
    x, y = float(xy[0]), float(xy[1])
    if step == 0:
        return x, y
    x0, y0, x1, y1 = scenario.bounds
    sx = min(max(x0 + round((x - x0) / step) * step, x0), x1)
    sy = min(max(y0 + round((y - y0) / step) * step, y0), y1)
    return float(sx), float(sy)
