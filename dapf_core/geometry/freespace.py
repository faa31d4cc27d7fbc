"""The exact free space: closed bounds minus the interior of the union of the obstacles.

Obstacles that overlap or share an edge are merged (no path slips through a seam); a path may
touch edges and corners and run along the bounds. `segments_free` is exact for float inputs:
it reduces to orientation signs (`geometry.orient`) on the free region's boundary rings, with
sector tests where a segment meets a vertex, so it handles grazing, collinear overlaps and
diagonals through corners. Pruning, tightening, the visibility graph and the tests share it.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
import shapely
from shapely.geometry import Polygon, box

from ..scenarios.scenario import Scenario
from . import hints
from .edgegrid import FREE, UNSURE, EdgeGrid, build_edge_grid
from .predicates import ORIENT_ERRBOUND as _ERRBOUND, orient, strictly_between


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

    @cached_property
    def _location(self) -> tuple[np.ndarray, np.ndarray]:
        """(location id per vertex, is-pinch per vertex): pinch = several ring vertices at one point."""
        if len(self.vertices) == 0:
            return np.zeros(0, np.int64), np.zeros(0, bool)
        _, inverse, counts = np.unique(self.vertices, axis=0, return_inverse=True, return_counts=True)
        inverse = np.asarray(inverse).reshape(-1)
        return inverse, counts[inverse] > 1

    @cached_property
    def pinch_points(self) -> np.ndarray:
        """(P, 2) distinct points where several boundary-ring vertices meet (corner touches)."""
        pinch = self._location[1]
        if not pinch.any():
            return np.zeros((0, 2))
        return np.unique(self.vertices[pinch], axis=0)

    def neck_points(self, width: float) -> np.ndarray:
        """(K, 2) free points in every gap narrower than `width` (see `necks`)."""
        return self.necks(width)[0]

    def necks(self, width: float) -> tuple[np.ndarray, np.ndarray]:
        """((K, 2) points, (K, 2) directions across) of every gap narrower than `width`: the
        pinch points, and the midpoint between a ring vertex and the nearest point of a ring
        edge near it (the narrowest place of a gap between polygons is always at a vertex of
        one of them). The direction is the neck's crossing line (from one obstacle to the other;
        at a pinch, a line between its free sectors): the two mouths lie on either side of it."""
        verts, nxt = self.vertices, self.next_index
        if len(verts) == 0:
            return np.zeros((0, 2)), np.zeros((0, 2))
        vi, ei = self._edge_tree.query(shapely.points(verts), predicate="dwithin", distance=width)
        keep = (ei != vi) & (nxt[ei] != vi)  # not the vertex's own edges
        vi, ei = vi[keep], ei[keep]
        v, a, b = verts[vi], verts[ei], verts[nxt[ei]]
        d = b - a
        t = np.clip(np.einsum("ij,ij->i", v - a, d) / np.maximum(np.einsum("ij,ij->i", d, d), 1e-300), 0.0, 1.0)
        q = a + t[:, None] * d
        mid = (v + q) / 2.0
        # A neck's midpoint lies inside the free region; one on its boundary is a short edge's,
        # unless the gap is too narrow for any float between its sides (one ulp): then it
        # rounds onto a side, and the whole crossing segment must be free.
        rounded = (np.all(mid == v, axis=1) | np.all(mid == q, axis=1)) & np.any(v != q, axis=1)
        keep = shapely.contains_xy(self.region, mid[:, 0], mid[:, 1]) | rounded
        mid, v, q = mid[keep], v[keep], q[keep]
        keep = self.segments_free(v, np.where(rounded[keep][:, None], q, mid))
        points = np.concatenate([self.pinch_points, mid[keep]])
        across = np.concatenate([self._pinch_across, (q - v)[keep]])
        if not len(points):
            return points, across
        # Near-duplicates (the same gap seen from both sides) are one neck.
        _, first = np.unique(np.round(points / max(width / 4, 1e-12)), axis=0, return_index=True)
        first = np.sort(first)
        return points[first], across[first]

    @cached_property
    def _pinch_across(self) -> np.ndarray:
        """(P, 2) per pinch point: a crossing line, normal to the bisector of one ring vertex's
        free sector there minus another's (which points from one free sector to the other)."""
        location, pinch = self._location
        if not pinch.any():
            return np.zeros((0, 2))
        idx = np.flatnonzero(pinch)
        order = np.lexsort((idx, location[idx]))  # by location (the order of pinch_points), then vertex
        idx = idx[order]
        loc = location[idx]
        first = np.r_[True, loc[1:] != loc[:-1]]
        one, other = idx[first], idx[np.flatnonzero(first) + 1]
        towards = self._bisector(one) - self._bisector(other)
        return np.column_stack([-towards[:, 1], towards[:, 0]])

    def _bisector(self, vi: np.ndarray) -> np.ndarray:
        """(n, 2) unit-ish direction into the free sector at ring vertices vi."""
        v = self.vertices[vi]
        dn = self.vertices[self.next_index[vi]] - v
        dp = self.vertices[self.prev_index[vi]] - v
        dn /= np.hypot(*dn.T)[:, None]
        dp /= np.hypot(*dp.T)[:, None]
        b = dn + dp
        flat = np.hypot(*b.T) < 1e-12
        b[flat] = np.column_stack([-dn[flat, 1], dn[flat, 0]])  # straight: the left normal
        b[self.reflex[vi] & ~flat] *= -1.0
        return b

    @cached_property
    def _edge_tree(self) -> shapely.STRtree:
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
        return build_edge_grid(self.vertices, self.next_index, self.prev_index, self.turn, self._location[1])

    def points_free(self, points: np.ndarray) -> np.ndarray:
        """(M,) bool: which points lie in the closed free region."""
        points = np.asarray(points, dtype=float).reshape(-1, 2)
        if len(self.vertices) == 0:
            return np.zeros(len(points), dtype=bool)
        status = self.edge_grid.points(points)
        out = status == FREE
        unsure = np.flatnonzero(status == UNSURE)
        if len(unsure):
            out[unsure] = self._points_free_exact(points[unsure])
        return out

    def _points_free_exact(self, points: np.ndarray) -> np.ndarray:
        """points_free by GEOS's covers (the reference the compiled test defers to when unsure)."""
        if self.region.is_empty:
            return np.zeros(len(points), dtype=bool)
        return shapely.covers(self.region, shapely.points(points))

    def point_is_free(self, point) -> bool:
        return bool(self.points_free(np.asarray(point, dtype=float)[None])[0])

    @cached_property
    def _piece_length(self) -> float:
        """Long query segments are cut into pieces this long so the tree's boxes stay tight."""
        if len(self.vertices) == 0:
            return 1.0
        edge = np.hypot(*(self.vertices[self.next_index] - self.vertices).T)
        diag = float(np.hypot(self.bounds[2] - self.bounds[0], self.bounds[3] - self.bounds[1]))
        return max(2.0 * float(np.median(edge)), diag / 200.0)

    def _candidate_pairs(self, a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(segment, edge) index pairs whose boxes meet (may repeat; callers OR the results)."""
        length = np.hypot(*(b - a).T)
        pieces = np.maximum(1, np.ceil(length / self._piece_length).astype(np.int64))
        owner = np.repeat(np.arange(len(a)), pieces)
        first = np.cumsum(pieces) - pieces
        k = np.arange(len(owner)) - first[owner]
        t0 = (k / pieces[owner])[:, None]
        t1 = ((k + 1) / pieces[owner])[:, None]
        d = (b - a)[owner]
        starts = a[owner] + t0 * d
        ends = np.where(t1 == 1.0, b[owner], a[owner] + t1 * d)
        # Boxes a hair larger than the pieces: rounding at piece joints must not lose a vertex.
        pad = 1e-9 * (1.0 + np.maximum(np.abs(starts).max(axis=1), np.abs(ends).max(axis=1)))
        lo, hi = np.minimum(starts, ends) - pad[:, None], np.maximum(starts, ends) + pad[:, None]
        piece_idx, edge_idx = self._edge_tree.query(shapely.box(lo[:, 0], lo[:, 1], hi[:, 0], hi[:, 1]))
        return owner[piece_idx], edge_idx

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

    def segments_free_exact(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """segments_free in numpy with exact rational fallbacks: the reference, and the last word
        wherever the compiled test is unsure."""
        a = np.asarray(a, dtype=float).reshape(-1, 2)
        b = np.asarray(b, dtype=float).reshape(-1, 2)
        free = self._points_free_exact(a) & self._points_free_exact(b)
        todo = np.flatnonzero(free & np.any(a != b, axis=1))
        if len(self.vertices) == 0 or len(todo) == 0:
            return free
        seg, edge = self._candidate_pairs(a[todo], b[todo])
        seg = todo[seg]
        # Phase 1, floats with Shewchuk's error bound: certain proper crossings block at once.
        p = self.vertices[edge]
        q = self.vertices[self.next_index[edge]]
        sa, sb = a[seg], b[seg]
        signs, certain = [], np.ones(len(seg), dtype=bool)
        for u, v, w in ((sa, sb, p), (sa, sb, q), (p, q, sa), (p, q, sb)):
            left = (u[:, 0] - w[:, 0]) * (v[:, 1] - w[:, 1])
            right = (u[:, 1] - w[:, 1]) * (v[:, 0] - w[:, 0])
            det = left - right
            certain &= np.abs(det) > _ERRBOUND * (np.abs(left) + np.abs(right))
            signs.append(det > 0)
        crossing = certain & (signs[0] != signs[1]) & (signs[2] != signs[3])
        blocked = np.zeros(len(a), dtype=bool)
        blocked[seg[crossing]] = True
        # Phase 2, exact: touching or collinear pairs of segments not yet known to be blocked.
        rest = np.flatnonzero(~certain & ~blocked[seg])
        if len(rest):
            hit = self._blocked_pairs(a, b, seg[rest], edge[rest])
            blocked[seg[rest][hit]] = True
        return free & ~blocked

    def segment_is_free(self, a, b) -> bool:
        return bool(self.segments_free(np.asarray(a, float)[None], np.asarray(b, float)[None])[0])

    def path_is_free(self, path: np.ndarray) -> bool:
        """Is every segment of a (k, 2) polyline free? A single point: is it free?"""
        path = np.asarray(path, dtype=float).reshape(-1, 2)
        if len(path) == 1:
            return self.point_is_free(path[0])
        return bool(self.segments_free(path[:-1], path[1:]).all())

    def _blocked_pairs(self, a, b, seg_idx, edge_idx) -> np.ndarray:
        """For candidate (segment, boundary edge) pairs: does this edge show the segment blocked?"""
        ax, ay = a[seg_idx, 0], a[seg_idx, 1]
        bx, by = b[seg_idx, 0], b[seg_idx, 1]
        p = self.vertices[edge_idx]
        q = self.vertices[self.next_index[edge_idx]]
        px, py, qx, qy = p[:, 0], p[:, 1], q[:, 0], q[:, 1]

        o_abp = orient(ax, ay, bx, by, px, py)
        o_abq = orient(ax, ay, bx, by, qx, qy)
        o_pqa = orient(px, py, qx, qy, ax, ay)
        o_pqb = orient(px, py, qx, qy, bx, by)
        blocked = (o_abp * o_abq < 0) & (o_pqa * o_pqb < 0)  # proper crossing

        # The edge's start vertex p lies strictly inside the segment: test both directions.
        on_seg = (o_abp == 0) & strictly_between(px, py, ax, ay, bx, by)
        pinch_hits: list = []  # (pair, direction end, blocked by this copy) at pinch points, resolved below
        if on_seg.any():
            k = np.flatnonzero(on_seg)
            vi = edge_idx[k]
            for wx, wy, end in ((bx, by, 1), (ax, ay, 0)):
                hit = self._into_blocked(vi, wx[k], wy[k])
                self._apply_sectors(blocked, k, vi, hit, end, pinch_hits)

        # A segment end on the vertex p: the segment must leave p through the free sector.
        for ex, ey, ox, oy in ((ax, ay, bx, by), (bx, by, ax, ay)):
            at_vertex = (ex == px) & (ey == py)
            if at_vertex.any():
                k = np.flatnonzero(at_vertex)
                hit = self._into_blocked(edge_idx[k], ox[k], oy[k])
                self._apply_sectors(blocked, k, edge_idx[k], hit, 1 if ex is ax else 0, pinch_hits)
            # A segment end strictly inside the edge: the other end must not be on its blocked side.
            o_end = o_pqa if ex is ax else o_pqb
            o_other = o_pqb if ex is ax else o_pqa
            inside_edge = (o_end == 0) & strictly_between(ex, ey, px, py, qx, qy)
            blocked |= inside_edge & (o_other < 0)
        if pinch_hits:
            self._resolve_pinches(blocked, seg_idx, pinch_hits)
        return blocked

    def _apply_sectors(self, blocked, k, vi, hit, end, pinch_hits) -> None:
        """OR sector results into `blocked`, except at pinch points (kept for _resolve_pinches)."""
        location, pinch = self._location
        plain = ~pinch[vi]
        blocked[k[plain]] |= hit[plain]
        if not plain.all():
            for pair, v, h in zip(k[~plain].tolist(), vi[~plain].tolist(), hit[~plain].tolist()):
                pinch_hits.append((pair, end, v, h))

    def _resolve_pinches(self, blocked, seg_idx, pinch_hits) -> None:
        """At a point shared by several rings, a direction is free when some free-region polygon
        there has it free in all its rings (rings of one polygon intersect, polygons unite)."""
        location, _ = self._location
        groups: dict[tuple[int, int, int], dict[int, bool]] = {}
        pair_of: dict[tuple[int, int, int], list[int]] = {}
        for pair, end, v, h in pinch_hits:
            key = (int(seg_idx[pair]), end, int(location[v]))
            polys = groups.setdefault(key, {})
            poly = int(self.polygon_index[v])
            polys[poly] = polys.get(poly, False) or h
            pair_of.setdefault(key, []).append(pair)
        for key, polys in groups.items():
            if all(polys.values()):
                blocked[pair_of[key]] = True

    def _into_blocked(self, vi: np.ndarray, wx: np.ndarray, wy: np.ndarray) -> np.ndarray:
        """Does the ray from ring vertex vi towards w start into the blocked side (strictly)?"""
        v = self.vertices[vi]
        p = self.vertices[self.prev_index[vi]]
        n = self.vertices[self.next_index[vi]]
        vx, vy, px, py, nx, ny = v[:, 0], v[:, 1], p[:, 0], p[:, 1], n[:, 0], n[:, 1]
        turn = orient(px, py, vx, vy, nx, ny)
        o_vnw = orient(vx, vy, nx, ny, wx, wy)
        o_vwp = orient(vx, vy, wx, wy, px, py)
        o_vpw = orient(vx, vy, px, py, wx, wy)
        o_vwn = orient(vx, vy, wx, wy, nx, ny)
        convex_free = ~((o_vnw >= 0) & (o_vwp >= 0))  # free angle < 180: blocked outside it
        reflex_free = (o_vpw > 0) & (o_vwn > 0)  # free angle > 180: blocked inside the wedge
        straight = o_vnw < 0
        same = (wx == vx) & (wy == vy)
        return np.where(turn > 0, convex_free, np.where(turn < 0, reflex_free, straight)) & ~same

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
    if hint is not None:
        union, region, labels = hint
    else:
        union, region = _union_and_region(box(*bounds), _polygons(scenario.obstacles))
    region = shapely.orient_polygons(region, exterior_cw=False)  # free space left of every ring
    vertices, next_index, prev_index, polygon_index = _ring_arrays(region)
    free = FreeSpace(bounds, region, union, vertices, next_index, prev_index, polygon_index)  # type: ignore[arg-type]
    if hint is not None:
        free.__dict__["_component_labels"] = labels  # the cached property, known from the cells
    return free


def _polygons(rings) -> np.ndarray:
    """The obstacles as an array of shapely polygons, built in one vectorised call."""
    if not rings:
        return np.zeros(0, dtype=object)
    coords = np.concatenate([np.asarray(r, dtype=float) for r in rings])
    index = np.repeat(np.arange(len(rings)), [len(r) for r in rings])
    return shapely.polygons(shapely.linearrings(coords, indices=index))


def _union_and_region(outer, polygons: np.ndarray):
    """(union of the obstacles, bounds minus it). Obstacles that neither meet each other nor the
    bounds' edges are their own union and the region's holes: no overlay needed."""
    if not len(polygons):
        return Polygon(), outer
    left, right = shapely.STRtree(polygons).query(polygons, predicate="intersects")
    if not (left != right).any() and shapely.contains_properly(outer, polygons).all():
        union = polygons[0] if len(polygons) == 1 else shapely.multipolygons(polygons)
        holes = shapely.get_exterior_ring(polygons)
        return union, shapely.polygons(outer.exterior, holes=holes)
    union = shapely.unary_union(polygons)
    return union, shapely.difference(outer, union)


def _ring_arrays(region) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Every ring of the region as (vertices, next, prev, polygon id), repeated points dropped.

    Exactly collinear vertices stay: one may be a pinch with another ring.
    """
    parts = np.asarray(shapely.get_parts(region))
    parts = parts[shapely.get_type_id(parts) == 3] if len(parts) else parts  # polygons only
    parts = parts[~shapely.is_empty(parts)] if len(parts) else parts
    empty = (np.zeros((0, 2)), *(np.zeros(0, dtype=np.int64),) * 3)
    if not len(parts):
        return empty  # type: ignore[return-value]
    rings, ring_owner = shapely.get_rings(parts, return_index=True)
    coords, ring_of = shapely.get_coordinates(rings, return_index=True)
    last = np.r_[ring_of[1:] != ring_of[:-1], True]  # each ring repeats its first point last
    coords, ring_of = coords[~last], ring_of[~last]
    first = np.r_[True, ring_of[1:] != ring_of[:-1]]
    start = np.flatnonzero(first)
    size = np.diff(np.r_[start, len(ring_of)])
    prev = np.arange(len(coords)) - 1
    prev[start] = start + size - 1
    keep = np.any(coords != coords[prev], axis=1)  # drop repeated points
    coords, ring_of = coords[keep], ring_of[keep]
    size = np.bincount(ring_of, minlength=len(rings))
    coords, ring_of = coords[size[ring_of] >= 3], ring_of[size[ring_of] >= 3]
    if not len(coords):
        return empty  # type: ignore[return-value]
    first = np.r_[True, ring_of[1:] != ring_of[:-1]]
    start = np.flatnonzero(first)
    size = np.diff(np.r_[start, len(ring_of)])
    begin = np.repeat(start, size)
    end = begin + np.repeat(size, size)
    idx = np.arange(len(coords))
    next_index = np.where(idx + 1 == end, begin, idx + 1)
    prev_index = np.where(idx == begin, end - 1, idx - 1)
    return coords, next_index, prev_index, ring_owner[ring_of].astype(np.int64)
