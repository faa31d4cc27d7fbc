"""An occupancy grid in world units, its limits, its one-line error, and its Scenario.

Every reader (ros.py, movingai.py, image.py) produces an `OccupancyGrid`; `grid_scenario` turns
it into a `Scenario` whose obstacles are the exact polygonisation of the occupied cells
(polygonise.py), checked cell by cell before it is returned.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import shapely

from ..geometry import hints
from ..scenarios.scenario import Scenario, ScenarioError
from .polygonise import PolygonError, check_polygons, polygonise
from .region import grid_geometry

#: Documented map limits (README "Limits"): a header beyond them is refused before any allocation.
MAX_MAP_SIDE = 8192
MAX_MAP_CELLS = 4096 * 4096
MAX_MAP_FILE_BYTES = 64_000_000


class MapError(ScenarioError):
    """A map file is refused: str() is the one line '<file>: <field>: <problem>'."""

    def __init__(self, source: str, problem: str, field: str = "file") -> None:
        super().__init__(source, field, problem)


def check_size(source: str, width: int, height: int) -> None:
    """Refuse a map size outside the limits (before anything of that size is allocated)."""
    if width <= 0 or height <= 0:
        raise MapError(source, f"size must be positive, got {width} x {height}")
    if width > MAX_MAP_SIDE or height > MAX_MAP_SIDE or width * height > MAX_MAP_CELLS:
        raise MapError(source, f"{width} x {height} cells exceed the limit ({MAX_MAP_SIDE} a side, "
                               f"{MAX_MAP_CELLS} cells)")


def read_bytes(source: str, path) -> bytes:
    """A map file's bytes, refusing one over the size limit; an OSError becomes a MapError."""
    import os

    try:
        size = os.path.getsize(path)
        if size > MAX_MAP_FILE_BYTES:
            raise MapError(source, f"{size} bytes exceed the limit {MAX_MAP_FILE_BYTES}")
        with open(path, "rb") as handle:
            return handle.read()
    except OSError as exc:
        raise MapError(source, exc.strerror or str(exc)) from None


@dataclass(frozen=True, eq=False)
class OccupancyGrid:
    """Occupied cells `occupied[j, i]` (row j, column i) of side `resolution` world units; cell
    (i, j) covers [x0 + i r, x0 + (i+1) r] x [y0 + j r, y0 + (j+1) r] with (x0, y0) = `origin`,
    rotated by `yaw` (radians) about the origin. `name` is the map's (file stem)."""

    occupied: np.ndarray
    resolution: float = 1.0
    origin: tuple[float, float] = (0.0, 0.0)
    yaw: float = 0.0
    name: str = "map"

    @property
    def width(self) -> int:
        return int(self.occupied.shape[1])

    @property
    def height(self) -> int:
        return int(self.occupied.shape[0])

    def to_world(self, points) -> np.ndarray:
        """(N, 2) grid coordinates (cell units, from the grid's corner) to world coordinates."""
        p = np.asarray(points, float) * self.resolution
        if self.yaw:
            c, s = math.cos(self.yaw), math.sin(self.yaw)
            p = np.stack([c * p[:, 0] - s * p[:, 1], s * p[:, 0] + c * p[:, 1]], axis=1)
        return p + np.asarray(self.origin, float)

    def to_grid(self, points) -> np.ndarray:
        """(N, 2) world coordinates back to grid coordinates (cell units)."""
        p = np.asarray(points, float) - np.asarray(self.origin, float)
        if self.yaw:
            c, s = math.cos(self.yaw), math.sin(self.yaw)
            p = np.stack([c * p[:, 0] + s * p[:, 1], -s * p[:, 0] + c * p[:, 1]], axis=1)
        return p / self.resolution

    def cell_centre(self, i: int, j: int) -> tuple[float, float]:
        x, y = self.to_world([[i + 0.5, j + 0.5]])[0]
        return float(x), float(y)


@dataclass(frozen=True, eq=False)
class MapGeometry:
    """A grid's polygons in world units: the scenario bounds and obstacle rings (computed once
    per map; every query on it reuses them)."""

    grid: OccupancyGrid
    bounds: tuple[float, float, float, float]
    obstacles: tuple[tuple[tuple[float, float], ...], ...]


def map_geometry(grid: OccupancyGrid, source: str, corner_cutting: bool = True) -> MapGeometry:
    """The exact polygons of `grid`'s occupied cells in world units, checked cell by cell.

    With `corner_cutting` off, two occupied cells meeting only at a corner are sealed there
    (the free cells either side are not joined through the corner, Moving AI's rule): the
    corner gets a small diamond obstacle (half-diagonal 1/64 of a cell) overlapping both.
    """
    occ = np.asarray(grid.occupied, dtype=bool)
    verts, starts = polygonise(occ)
    try:
        check_polygons(verts, starts, occ)
    except PolygonError as exc:  # a bug, not bad input: still one line
        raise MapError(source, f"polygonisation failed its check: {exc}", "obstacles") from None
    if not corner_cutting:
        seals = _seals(occ)
        verts = np.concatenate([verts, *seals]) if seals else verts
        starts = np.concatenate([starts, starts[-1] + 4 * np.arange(1, len(seals) + 1)])
    corners = grid.to_world([[0, 0], [grid.width, 0], [grid.width, grid.height], [0, grid.height]])
    bounds = (float(corners[:, 0].min()), float(corners[:, 1].min()), float(corners[:, 0].max()), float(corners[:, 1].max()))
    world = grid.to_world(verts)
    points = list(zip(world[:, 0].tolist(), world[:, 1].tolist()))
    obstacles = [tuple(points[a:b]) for a, b in zip(starts[:-1].tolist(), starts[1:].tolist())]
    if grid.yaw:  # the bounds' corners outside the rotated map are unknown: obstacles
        obstacles.extend(tuple(map(tuple, t.tolist())) for t in _outside_corners(corners, bounds))
    obstacles_tuple = tuple(obstacles)
    if corner_cutting and not grid.yaw:  # the free space takes the union and region from the cells
        hints.register(obstacles_tuple, bounds, lambda: _world_geometry(grid))
    return MapGeometry(grid, bounds, obstacles_tuple)


def _world_geometry(grid: OccupancyGrid) -> tuple:
    union, region, labels = grid_geometry(grid.occupied)
    union = shapely.transform(union, grid.to_world)
    hints.register_box_test(union, lambda xs, ys, hx, hy: boxes_meet_cells(grid, xs, ys, hx, hy))
    return union, shapely.transform(region, grid.to_world), labels


def boxes_meet_cells(grid: OccupancyGrid, xs, ys, hx: float, hy: float) -> np.ndarray:
    """bool[len(ys), len(xs)]: does the closed box of half-sides hx, hy around node (xs[j], ys[i])
    meet an occupied cell (closed)? By a summed-area table of the cells (an unrotated grid);
    a margin of 1e-7 cell widens the box, so rounding can only block a node, never free it."""
    r, (x0, y0) = grid.resolution, grid.origin
    occ = np.asarray(grid.occupied, bool)
    table = np.zeros((occ.shape[0] + 1, occ.shape[1] + 1), np.int64)
    table[1:, 1:] = occ.cumsum(0).cumsum(1)

    def window(values, origin, half, count):
        u = (np.asarray(values, float) - origin) / r
        a = half / r + 1e-7
        lo = np.clip(np.ceil(u - a - 1.0), 0, count).astype(np.int64)
        hi = np.clip(np.floor(u + a), -1, count - 1).astype(np.int64) + 1  # exclusive
        return lo, np.maximum(hi, lo)

    i0, i1 = window(xs, x0, hx, occ.shape[1])
    j0, j1 = window(ys, y0, hy, occ.shape[0])
    count = (table[j1[:, None], i1[None, :]] - table[j0[:, None], i1[None, :]]
             - table[j1[:, None], i0[None, :]] + table[j0[:, None], i0[None, :]])
    return count > 0


def grid_scenario(geometry: MapGeometry, start, goal, source: str, description: str = "") -> Scenario:
    """The Scenario of a map's geometry with `start` and `goal` in world units; a one-line
    MapError if an endpoint lies outside the map or only touches occupied cells."""
    grid, bounds = geometry.grid, geometry.bounds
    points = []
    for label, xy in (("start", start), ("goal", goal)):
        x, y = float(xy[0]), float(xy[1])
        if not (math.isfinite(x) and math.isfinite(y)) or not (bounds[0] <= x <= bounds[2] and bounds[1] <= y <= bounds[3]):
            raise MapError(source, f"({x:g}, {y:g}) lies outside the map {[round(b, 9) for b in bounds]}", label)
        problem = _endpoint_problem(grid, x, y)
        if problem:
            raise MapError(source, f"({x:g}, {y:g}) {problem}", label)
        points.append((x, y))
    return Scenario(grid.name, bounds, points[0], points[1], geometry.obstacles, description)  # type: ignore[arg-type]


def _endpoint_problem(grid: OccupancyGrid, x: float, y: float) -> str | None:
    """Why a world point cannot be an endpoint (None if it touches a free cell of the map)."""
    u, v = grid.to_grid([[x, y]])[0]
    tol = 1e-9 * max(grid.width, grid.height)
    columns = {int(math.floor(u + tol)), int(math.floor(u - tol))}
    rows = {int(math.floor(v + tol)), int(math.floor(v - tol))}
    inside = [(i, j) for i in columns for j in rows if 0 <= i < grid.width and 0 <= j < grid.height]
    if not inside:
        return "lies outside the map's cells"
    if all(grid.occupied[j, i] for i, j in inside):
        i, j = inside[0]
        return f"lies in occupied cell ({i}, {j})"
    return None


def _seals(occ: np.ndarray) -> list[np.ndarray]:
    """A small diamond at every corner where two occupied cells meet only diagonally."""
    a, b, c, d = occ[:-1, :-1], occ[:-1, 1:], occ[1:, :-1], occ[1:, 1:]  # SW, SE, NW, NE of vertex (i+1, j+1)
    diagonal = (a & d & ~b & ~c) | (b & c & ~a & ~d)
    e = 1.0 / 64.0
    out = []
    for j, i in np.argwhere(diagonal):
        x, y = i + 1.0, j + 1.0
        out.append(np.array([[x + e, y], [x, y + e], [x - e, y], [x, y - e]]))
    return out


def _outside_corners(corners: np.ndarray, bounds) -> list[np.ndarray]:
    """The four triangles of the bounding box outside a rotated map rectangle."""
    xmin, ymin, xmax, ymax = bounds
    box = np.array([[xmin, ymin], [xmax, ymin], [xmax, ymax], [xmin, ymax]])
    out = []
    for k in range(4):
        a, b = corners[k], corners[(k + 1) % 4]
        # the box corner on the outer side of edge a->b (the map lies to its left)
        side = (b[0] - a[0]) * (box[:, 1] - a[1]) - (b[1] - a[1]) * (box[:, 0] - a[0])
        q = box[int(np.argmin(side))]
        if side.min() < 0:
            out.append(np.array([a, q, b]))
    return out
