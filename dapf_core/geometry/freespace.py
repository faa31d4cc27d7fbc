"""The exact free space: closed bounds minus the interior of the union of the obstacles.

Obstacles that overlap or share an edge are merged (no path slips through a seam); a path may
touch edges and corners and run along the bounds. `segments_free` is exact for float inputs:
the compiled edge-grid test (edgegrid.py) decides almost every segment and defers the rest to
orientation signs with rational fallbacks (exact.py), with sector tests where a segment meets
a vertex. Pruning, tightening, the visibility graph and the tests share it; its necks are
necks.py, its rings rings.py.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
import shapely
from shapely.geometry import box

from ..scenarios.scenario import Scenario
from . import exact, hints, necks
from .edgegrid import FREE, UNSURE, EdgeGrid, build_edge_grid
from .predicates import orient
from .rings import obstacle_polygons, ring_arrays, union_and_region


@dataclass(frozen=True, eq=False)
class FreeSpace:
    """Free region of a scenario with its boundary rings as arrays (free side on the left)."""

    bounds: tuple[float, float, float, float]
    region: shapely.Geometry  # Polygon or MultiPolygon (possibly empty)
    obstacles: shapely.Geometry  # union of the obstacles
    vertices: np.ndarray  # (V, 2) ring vertices, each ring oriented with free space on its left
    next_index: np.ndarray  # (V,) index of the next vertex on the same ring
    prev_index: np.ndarray  # (V,) index of the previous vertex on the same ring
    polygon_index: np.ndarray  # (V,) which polygon of the free region the vertex's ring bounds
    # the obstacles as given (shapely polygons; their union is `obstacles`)
    pieces: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=object))

    @cached_property
    def vertex_location(self) -> tuple[np.ndarray, np.ndarray]:
        """(location id per vertex, is-pinch per vertex): pinch = several ring vertices at one point."""
        if len(self.vertices) == 0:
            return np.zeros(0, np.int64), np.zeros(0, bool)
        _, inverse, counts = np.unique(self.vertices, axis=0, return_inverse=True, return_counts=True)
        inverse = np.asarray(inverse).reshape(-1)
        return inverse, counts[inverse] > 1

    @cached_property
    def pinch_points(self) -> np.ndarray:
        """(P, 2) distinct points where several boundary-ring vertices meet (corner touches)."""
        pinch = self.vertex_location[1]
        if not pinch.any():
            return np.zeros((0, 2))
        return np.unique(self.vertices[pinch], axis=0)

    def neck_points(self, width: float, check: Callable[[], None] = lambda: None) -> np.ndarray:
        """(K, 2) free points in every gap narrower than `width` (see `necks.necks`)."""
        return self.necks(width, check)[0]

    def necks(self, width: float, check: Callable[[], None] = lambda: None) -> tuple[np.ndarray, np.ndarray]:
        """((K, 2) points, (K, 2) directions across) of every gap narrower than `width` (necks.py),
        worked out once per width (the grid's portals and the pull-through ask for the same);
        read-only arrays. `check` is called between batches (a time budget may stop the work)."""
        if width not in self._necks:
            points, across = necks.necks(self, width, check)
            points.flags.writeable = across.flags.writeable = False
            self._necks[width] = (points, across)
        return self._necks[width]

    @cached_property
    def _necks(self) -> dict[float, tuple[np.ndarray, np.ndarray]]:
        return {}

    @cached_property
    def edge_tree(self) -> shapely.STRtree:
        """The boundary edges as line strings in an STRtree (neck and exact-test candidates)."""
        lines = shapely.linestrings(np.stack([self.vertices, self.vertices[self.next_index]], axis=1))
        return shapely.STRtree(lines)

    @cached_property
    def _components(self) -> list[shapely.Geometry]:
        return list(getattr(self.region, "geoms", [self.region])) if not self.region.is_empty else []

    @cached_property
    def turn(self) -> np.ndarray:
        """(V,) int8: exact orientation prev -> vertex -> next (free side on the left: +1 convex)."""
        p, v, n = self.vertices[self.prev_index], self.vertices, self.vertices[self.next_index]
        return orient(p[:, 0], p[:, 1], v[:, 0], v[:, 1], n[:, 0], n[:, 1])

    @cached_property
    def reflex(self) -> np.ndarray:
        """(V,) bool: ring vertices where the free region's angle exceeds 180 degrees.

        These are the obstacles' convex corners inside the bounds: the only places a shortest
        path can bend, hence the visibility graph's nodes.
        """
        return self.turn < 0

    @cached_property
    def edge_grid(self) -> EdgeGrid:
        """The boundary edges bucketed by cell, for the compiled segment and point tests."""
        return build_edge_grid(self.vertices, self.next_index, self.prev_index, self.turn, self.vertex_location[1])

    def points_free(self, points: np.ndarray) -> np.ndarray:
        """(M,) bool: which points lie in the closed free region."""
        points = np.asarray(points, dtype=float).reshape(-1, 2)
        if len(self.vertices) == 0:
            return np.zeros(len(points), dtype=bool)
        status = self.edge_grid.points(points)
        out = status == FREE
        unsure = np.flatnonzero(status == UNSURE)
        if len(unsure):
            out[unsure] = self.points_free_exact(points[unsure])
        return out

    def points_free_exact(self, points: np.ndarray) -> np.ndarray:
        """points_free by GEOS's covers (the reference the compiled test defers to when unsure)."""
        if self.region.is_empty:
            return np.zeros(len(points), dtype=bool)
        return shapely.covers(self.region, shapely.points(points))

    def point_is_free(self, point) -> bool:
        return bool(self.points_free(np.asarray(point, dtype=float)[None])[0])

    def segments_free_exact(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """segments_free in numpy with exact rational fallbacks (exact.py): the reference, and the
        last word wherever the compiled test is unsure."""
        return exact.segments_free_exact(self, a, b)

    @cached_property
    def piece_length(self) -> float:
        """Long query segments are cut into pieces this long so the tree's boxes stay tight."""
        if len(self.vertices) == 0:
            return 1.0
        edge = np.hypot(*(self.vertices[self.next_index] - self.vertices).T)
        diag = float(np.hypot(self.bounds[2] - self.bounds[0], self.bounds[3] - self.bounds[1]))
        return max(2.0 * float(np.median(edge)), diag / 200.0)


    def segments_free(self, a: np.ndarray, b: np.ndarray, ends_free: bool = False) -> np.ndarray:
        """(M,) bool: which closed segments a[i] -> b[i] lie entirely in the free region.

        The compiled edge-grid test decides almost every segment; those its float filter
        cannot, and those through pinch points, go through `segments_free_exact`.
        `ends_free`: the caller knows every end point is free (ring vertices, a free path's points).
        """
        a = np.asarray(a, dtype=float).reshape(-1, 2)
        b = np.asarray(b, dtype=float).reshape(-1, 2)
        if len(self.vertices) == 0:
            return np.zeros(len(a), dtype=bool)
        status = self.edge_grid.segments(a, b, ends_free)
        out = status == FREE
        unsure = np.flatnonzero(status == UNSURE)
        if len(unsure):
            out[unsure] = self.segments_free_exact(a[unsure], b[unsure])
        return out


    def segment_is_free(self, a, b) -> bool:
        return bool(self.segments_free(np.asarray(a, float)[None], np.asarray(b, float)[None])[0])

    def path_is_free(self, path: np.ndarray) -> bool:
        """Is every segment of a (k, 2) polyline free? A single point: is it free?"""
        path = np.asarray(path, dtype=float).reshape(-1, 2)
        if len(path) == 1:
            return self.point_is_free(path[0])
        return bool(self.segments_free(path[:-1], path[1:]).all())


    def connected(self, a, b) -> bool:
        """Are points a and b in one connected part of the free region (pinch points connect)?"""
        if not (self.point_is_free(a) and self.point_is_free(b)):
            return False
        comps = self._components
        if len(comps) == 1:
            return True
        label = self._component_labels
        pa, pb = shapely.points(np.asarray(a, float)), shapely.points(np.asarray(b, float))
        in_a = {label[k] for k, c in enumerate(comps) if c.covers(pa)}
        in_b = {label[k] for k, c in enumerate(comps) if c.covers(pb)}
        return bool(in_a & in_b)

    @cached_property
    def _component_labels(self) -> list[int]:
        comps = self._components
        parent = list(range(len(comps)))

        def find(i: int) -> int:
            while parent[i] != i:
                parent[i] = parent[parent[i]]
                i = parent[i]
            return i

        left, right = shapely.STRtree(comps).query(comps, predicate="intersects")
        for i, j in zip(left.tolist(), right.tolist()):
            parent[find(i)] = find(j)
        return [find(i) for i in range(len(comps))]


def build_free_space(scenario: Scenario) -> FreeSpace:
    """Merge the obstacles and subtract them from the bounds; extract oriented boundary rings."""
    bounds = tuple(float(v) for v in scenario.bounds)
    hint = hints.lookup(scenario.obstacles, bounds)  # a grid map brings its exact union and region
    polygons = obstacle_polygons(scenario.obstacles)
    if hint is not None:
        union, region, labels = hint
    else:
        union, region = union_and_region(box(*bounds), polygons)
    region = shapely.orient_polygons(region, exterior_cw=False)  # free space left of every ring
    shapely.prepare(region)  # point-in-region tests (necks' midpoints) in log time, not a pass over every ring
    vertices, next_index, prev_index, polygon_index = ring_arrays(region)
    free = FreeSpace(bounds, region, union, vertices, next_index, prev_index, polygon_index, polygons)  # type: ignore[arg-type]
    if hint is not None:
        free.__dict__["_component_labels"] = labels  # the cached property, known from the cells
    return free


