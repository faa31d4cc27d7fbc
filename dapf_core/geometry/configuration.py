"""The configuration space of a disc robot of radius R: the scene a point robot plans in instead.

Free space for the disc is the bounds shrunk by R minus the obstacles grown by R (their
Minkowski sum with the disc). Each arc of that sum is replaced by the tangent segments of a
circumscribed polygon, so a grown obstacle contains the true sum (grown by R plus a few ulps,
so rounding cannot cut into it) and no point of it lies farther than 1.01 R from the original
(at most `SIDE_TURN` of arc per side: 1/cos(SIDE_TURN/2) = 1.0086). Every planner then plans a
point in the grown scene through the same exact predicates, and each path keeps a clearance of
R. A grown obstacle that encloses a pocket (a hole) is cut into hole-free pieces: the pieces
touch along the cut, and the free space merges touching obstacles.
"""

from __future__ import annotations

import math
from dataclasses import replace
from functools import lru_cache
from typing import TYPE_CHECKING, Any

import numpy as np
import shapely
from shapely.geometry import LineString, Point, Polygon, box
from shapely.ops import split

if TYPE_CHECKING:
    from ..scenarios.scenario import Ring, Scenario

SIDE_TURN = 2.0 * math.pi / 24.0  # the most arc one circumscribed side replaces
_ULPS = 16.0 * np.finfo(float).eps


def growth(radius: float, magnitude: Any) -> Any:
    """The radius actually grown by: R, plus enough for rounding at coordinates of `magnitude`."""
    return radius * (1.0 + 1e-12) + _ULPS * (magnitude + radius)


def shrunk_bounds(bounds: tuple[float, float, float, float], radius: float) -> tuple[float, float, float, float]:
    """The bounds less R (and the rounding margin) on every side; empty-or-inverted when R is too big."""
    r = growth(radius, max(abs(v) for v in bounds))
    return (bounds[0] + r, bounds[1] + r, bounds[2] - r, bounds[3] - r)


def radius_limit(bounds: tuple[float, float, float, float]) -> float:
    """Radii at or above half the bounds' shorter side leave no free space at all."""
    return min(bounds[2] - bounds[0], bounds[3] - bounds[1]) / 2.0


def _arc(v: np.ndarray, n1: np.ndarray, n2: np.ndarray, r: np.ndarray, ends: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """The circumscribed polygon's vertices around each v[i] from v + r n1 to v + r n2
    (counter-clockwise, turns in [0, pi)): the tangent-line crossings, and with `ends` the
    tangent points at both ends (where the edges' strips end; a corner that does not turn gives
    one). Without `ends` they are left out: each lies on the line from its crossing to the next
    corner's, and a corner that does not turn gives nothing. All corners' in one array, in order,
    and the count per corner."""
    turn = np.arctan2(n1[:, 0] * n2[:, 1] - n1[:, 1] * n2[:, 0], np.einsum("ij,ij->i", n1, n2))
    k = np.where(turn > 0, np.ceil(turn / SIDE_TURN), 0).astype(np.int64)  # sides per corner
    count = np.where(k > 0, k + 2, 1) if ends else k
    owner = np.repeat(np.arange(len(v)), count)
    slot = np.arange(len(owner)) - np.repeat(np.cumsum(count) - count, count) + (0 if ends else 1)
    step = turn / np.maximum(k, 1)
    angle = np.arctan2(n1[:, 1], n1[:, 0])[owner] + (slot - 0.5) * step[owner]
    reach = (r / np.cos(step / 2.0))[owner]
    out = v[owner] + reach[:, None] * np.column_stack([np.cos(angle), np.sin(angle)])
    if ends:
        first, last = slot == 0, slot == count[owner] - 1
        out[first] = v[owner[first]] + r[owner[first], None] * n1[owner[first]]
        out[last] = v[owner[last]] + r[owner[last], None] * n2[owner[last]]  # exactly where the strips end
    return out, count


def _prepared(ring: Ring) -> np.ndarray:
    """The ring's vertices, repeated ones dropped, counter-clockwise (the outward normal on each edge's right)."""
    pts = np.asarray(ring, dtype=float)
    pts = pts[np.any(pts != np.roll(pts, 1, axis=0), axis=1)]
    x, y = pts[:, 0], pts[:, 1]
    return pts[::-1].copy() if float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y)) < 0 else pts


def _normals(pts: np.ndarray, nxt: np.ndarray, prv: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(outward unit normal of the edge leaving each vertex, of the edge reaching it, turn sign there)."""
    d = pts[nxt] - pts
    normal = np.column_stack([d[:, 1], -d[:, 0]]) / np.hypot(d[:, 0], d[:, 1])[:, None]
    turn = d[prv, 0] * d[:, 1] - d[prv, 1] * d[:, 0]
    return normal, normal[prv], turn


def _ring_index(sizes: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(start per ring, ring per vertex, next vertex, previous vertex) of rings laid end to end."""
    start = np.cumsum(sizes) - sizes
    owner = np.repeat(np.arange(len(sizes)), sizes)
    local = np.arange(len(owner)) - start[owner]
    return start, owner, start[owner] + (local + 1) % sizes[owner], start[owner] + (local - 1) % sizes[owner]


def _grow_all(obstacles: tuple[Ring, ...], radius: float) -> tuple[Ring, ...]:
    """Every obstacle grown (hole-free rings, in order): convex ones in one vectorised pass."""
    if not obstacles:
        return ()
    sizes = np.array([len(r) for r in obstacles])
    pts = np.concatenate([np.asarray(r, dtype=float) for r in obstacles])
    _, owner, _, prv = _ring_index(sizes)
    keep = np.any(pts != pts[prv], axis=1)  # repeated vertices dropped
    if not keep.all():
        pts, sizes = pts[keep], np.bincount(owner[keep], minlength=len(obstacles))
    start, owner, nxt, prv = _ring_index(sizes)
    area = np.add.reduceat(pts[:, 0] * pts[nxt, 1] - pts[nxt, 0] * pts[:, 1], start)
    local = np.arange(len(owner)) - start[owner]
    flip = area[owner] < 0  # clockwise rings reversed: the outward normal on each edge's right
    pts = pts[np.where(flip, start[owner] + sizes[owner] - 1 - local, np.arange(len(owner)))]
    normal, before, turn = _normals(pts, nxt, prv)
    convex = np.minimum.reduceat(turn, start) >= 0
    reach = growth(radius, np.maximum.reduceat(np.abs(pts).max(axis=1), start))
    mask = convex[owner]
    out, count = _arc(pts[mask], before[mask], normal[mask], reach[owner[mask]], ends=False)
    split_at = np.cumsum(np.bincount(owner[mask], count, minlength=len(obstacles)).astype(np.int64))[:-1]
    per_ring = np.split(out, split_at)
    return tuple(g for k in range(len(obstacles))
                 for g in ((_as_ring(per_ring[k]),) if convex[k] else _grow_concave(obstacles[k], float(reach[k]))))


def grown_rings(ring: Ring, radius: float) -> tuple[Ring, ...]:
    """Obstacle `ring` grown by `radius` (circumscribed arcs) as hole-free vertex rings (usually one)."""
    return _grow_all((ring,), float(radius))


@lru_cache(maxsize=1024)
def _grow_concave(ring: Ring, r: float) -> tuple[Ring, ...]:
    """A non-convex ring grown by r: the union of P, each edge's outward strip and each convex
    corner's circumscribed sector, cut into hole-free pieces (kept per ring: a drag moves one)."""
    pts = _prepared(ring)
    n = len(pts)
    nxt, prv = (np.arange(n) + 1) % n, (np.arange(n) - 1) % n
    normal, before, turn = _normals(pts, nxt, prv)
    after = pts[nxt]
    pieces = [Polygon(pts), *shapely.polygons(np.stack([pts, after, after + r * normal, pts + r * normal], axis=1))]
    corner = np.flatnonzero(turn > 0)
    arcs, count = _arc(pts[corner], before[corner], normal[corner], np.full(len(corner), r))
    for v, arc in zip(pts[corner], np.split(arcs, np.cumsum(count)[:-1])):
        pieces.append(Polygon([v, *arc]))
    grown = shapely.union_all(pieces)
    parts = [p for p in getattr(grown, "geoms", [grown]) if isinstance(p, Polygon) and not p.is_empty]
    return tuple(_as_ring(np.asarray(piece.exterior.coords)[:-1])
                 for part in parts for piece in _without_holes(part, pieces[0], r))


def _as_ring(points: np.ndarray) -> Ring:
    keep = np.any(points != np.roll(points, 1, axis=0), axis=1)
    return tuple(map(tuple, points[keep].tolist()))  # type: ignore[arg-type]


def _without_holes(polygon: Polygon, original: Polygon, r: float) -> list[Polygon]:
    """`polygon` (P grown by r) cut by vertical lines through its pockets until no piece has one.

    A pocket is a hole farther than r from P (free space for the disc). Holes nearer are
    rounding slivers between the pieces inside the disc sum: filled. A cut that leaves as many
    pockets (a degenerate sliver) fills them too, rather than loop."""
    holes = [h for h in polygon.interiors if original.distance(Polygon(h).representative_point()) >= r * (1 - 1e-9)]
    polygon = Polygon(polygon.exterior, holes)
    if not holes:
        return [polygon]
    x = Polygon(holes[0]).representative_point().x
    _, y0, _, y1 = polygon.bounds
    cut = split(polygon, LineString([(x, y0 - 1.0 - abs(y0)), (x, y1 + 1.0 + abs(y1))]))
    parts = [part for part in cut.geoms if isinstance(part, Polygon)]
    if len(parts) < 2 or sum(len(part.interiors) for part in parts) >= len(holes):
        return [Polygon(polygon.exterior)]
    return [piece for part in parts for piece in _without_holes(part, original, r)]


@lru_cache(maxsize=16)
def _grown(obstacles: tuple[Ring, ...], radius: float) -> tuple[tuple[Ring, ...], np.ndarray, shapely.STRtree]:
    rings = _grow_all(obstacles, radius)
    polygons = _polygons(rings)
    return rings, polygons, shapely.STRtree(polygons)


def _polygons(rings: tuple[Ring, ...]) -> np.ndarray:
    if not rings:
        return np.zeros(0, dtype=object)
    index = np.repeat(np.arange(len(rings)), [len(r) for r in rings])
    return shapely.polygons(shapely.linearrings(np.concatenate([np.asarray(r) for r in rings]), indices=index))


def grown_obstacles(obstacles: tuple[Ring, ...], radius: float) -> tuple[Ring, ...]:
    """Every obstacle grown by `radius`, as hole-free rings (the configuration-space obstacles)."""
    return _grown(obstacles, float(radius))[0]


def clearance(bounds: tuple[float, float, float, float], obstacles: tuple[Ring, ...], geometry) -> tuple[float, str]:
    """(distance, what) from a point or path (shapely geometry) to the nearest of the obstacles
    and the bounds' edges: `what` is "obstacle k" or "the bounds"."""
    outer = box(*bounds).exterior
    best, what = float(shapely.distance(outer, geometry)), "the bounds"
    if obstacles:
        polygons, tree = _originals(obstacles)
        index, distance = tree.query_nearest(geometry, return_distance=True, all_matches=False)
        if len(index) and float(distance[0]) < best:
            best, what = float(distance[0]), f"obstacle {int(index[-1])}"
    return best, what


@lru_cache(maxsize=16)
def _originals(obstacles: tuple[Ring, ...]) -> tuple[np.ndarray, shapely.STRtree]:
    polygons = _polygons(obstacles)
    return polygons, shapely.STRtree(polygons)


def path_clearance(bounds: tuple[float, float, float, float], obstacles: tuple[Ring, ...], path: np.ndarray) -> float:
    """The least distance from a path ((k, 2) vertices) to the obstacles and the bounds' edges.

    To the bounds, the least over the vertices (inside a box the distance to its edges is least
    at a segment's end); to the obstacles, exact distances of the segment-obstacle pairs the tree
    finds within a reach that doubles until some pair is found (the nearest pair is then among them)."""
    path = np.asarray(path, dtype=float).reshape(-1, 2)
    x0, y0, x1, y1 = bounds
    inside = ((path[:, 0] >= x0) & (path[:, 0] <= x1) & (path[:, 1] >= y0) & (path[:, 1] <= y1)).all()
    if not inside or len(path) < 2:
        geometry = Point(path[0]) if len(path) == 1 else LineString(path)
        return clearance(bounds, obstacles, geometry)[0]
    best = float(np.min([path[:, 0] - x0, x1 - path[:, 0], path[:, 1] - y0, y1 - path[:, 1]]))
    if obstacles:
        segments = shapely.linestrings(np.stack([path[:-1], path[1:]], axis=1))
        polygons, tree = _originals(obstacles)
        reach = 1e-3 * (x1 - x0 + y1 - y0)
        while True:
            seg, poly = tree.query(segments, predicate="dwithin", distance=min(reach, best))
            if len(seg) or reach >= best:
                break
            reach *= 4.0
        if len(seg):
            best = min(best, float(shapely.distance(segments[seg], polygons[poly]).min()))
    return best


def radius_problem(bounds: tuple[float, float, float, float], obstacles: tuple[Ring, ...],
                   endpoints: dict[str, tuple[float, float]], radius: float) -> tuple[str, str] | None:
    """(field, one-line problem) when a disc of `radius` cannot stand at the named endpoints in
    this scene (or the radius does not fit the bounds), else None. An endpoint is refused when
    it lies outside the shrunk bounds or strictly inside a grown obstacle (closer than R, or
    within the circumscribed polygon's sliver beyond R at a corner); the problem gives its clearance."""
    if not (math.isfinite(radius) and radius >= 0):
        return "robot_radius", f"must be a finite number of 0 or more, got {radius!r}"
    if radius == 0:
        return None
    limit = radius_limit(bounds)
    if radius >= limit:
        return "robot_radius", f"{radius:g} is not below half the bounds' shorter side ({limit:g})"
    inner = shrunk_bounds(bounds, radius)
    rings, polygons, tree = _grown(obstacles, float(radius))
    for label, (x, y) in endpoints.items():
        point = Point(x, y)
        inside = inner[0] <= x <= inner[2] and inner[1] <= y <= inner[3]
        if inside and len(rings):
            touching = tree.query(point, predicate="intersects")
            covering = shapely.union_all(polygons[touching]) if len(touching) else Polygon()
            inside = not covering.contains(point)
        if not inside:
            distance, what = clearance(bounds, obstacles, point)
            why = "closer than the robot radius" if distance < radius else \
                "inside the grown corner (up to 1.01 R) of the robot radius"
            return label, f"({x:g}, {y:g}) is {distance:.6g} from {what}: {why} {radius:g}"
    return None


def configuration_space(scenario: Scenario, radius: float) -> Scenario:
    """The scenario a point robot plans in for a disc of `radius`: the bounds shrunk and the
    obstacles grown by it (start, goal, name and params kept). The radius is assumed checked
    (`radius_problem`); 0 gives `scenario` itself."""
    if radius == 0:
        return scenario
    return replace(scenario, bounds=shrunk_bounds(scenario.bounds, radius),
                   obstacles=grown_obstacles(scenario.obstacles, radius))
