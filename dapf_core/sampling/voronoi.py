"""A maximum-clearance roadmap: the medial graph of the free space from a Voronoi diagram of
densely sampled boundary points (the paper's "Voronoi diagram" family).

The Voronoi ridges of the boundary samples that lie in free space (dapf's exact segment test)
and keep a positive distance from the boundary approximate the free space's medial axis.
Start and goal join the nearest roadmap nodes they see; the answer is the path of greatest
clearance (the widest bottleneck over the graph), and the shortest one among those. Its
`clearance` is the least distance of the path to any obstacle or the bounds.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import connected_components, dijkstra
from scipy.spatial import cKDTree

from ..budget import UNLIMITED, Budget
from ..geometry.freespace import FreeSpace
from ..result import PlanResult, found_path, not_found
from .clearance import path_clearance, segments_clearance

SAMPLES_PER_DIAGONAL = 500  # boundary samples per length of the bounds' diagonal
_JOIN_NEIGHBOURS = 32  # roadmap nodes tried first when joining start or goal


@dataclass(frozen=True, eq=False)
class Roadmap:
    """Nodes (N, 2), edges (E, 2) node indices, and each edge's clearance (E,)."""

    nodes: np.ndarray
    edges: np.ndarray
    clearance: np.ndarray
    spacing: float


def boundary_samples(free_space: FreeSpace, spacing: float) -> np.ndarray:
    """(K, 2) distinct points along every boundary ring, at most `spacing` apart, corners included."""
    a, b = free_space.vertices, free_space.vertices[free_space.next_index]
    pieces = np.maximum(1, np.ceil(np.hypot(*(b - a).T) / spacing).astype(np.int64))
    owner = np.repeat(np.arange(len(a)), pieces)
    k = np.arange(len(owner)) - np.repeat(np.cumsum(pieces) - pieces, pieces)
    t = (k / pieces[owner])[:, None]
    return np.unique(a[owner] + t * (b - a)[owner], axis=0)


def build_roadmap(free_space: FreeSpace, spacing: float | None = None, budget: Budget = UNLIMITED) -> Roadmap:
    """The medial roadmap of `free_space`: Voronoi ridges of the boundary samples that are free
    and keep a positive clearance. `spacing` defaults to the bounds' diagonal / SAMPLES_PER_DIAGONAL."""
    from scipy.spatial import Voronoi

    x0, y0, x1, y1 = free_space.bounds
    h = float(spacing) if spacing else float(np.hypot(x1 - x0, y1 - y0)) / SAMPLES_PER_DIAGONAL
    empty = Roadmap(np.zeros((0, 2)), np.zeros((0, 2), np.int64), np.zeros(0), h)
    if len(free_space.vertices) == 0:
        return empty
    sites = boundary_samples(free_space, h)
    if len(sites) < 4:
        return empty
    vor = Voronoi(sites)
    budget.check()
    ridges = np.array([r for r in vor.ridge_vertices if r[0] >= 0 and r[1] >= 0], dtype=np.int64).reshape(-1, 2)
    ridges = ridges[ridges[:, 0] != ridges[:, 1]]
    free_vertex = free_space.points_free(vor.vertices)
    ridges = ridges[free_vertex[ridges].all(axis=1)]
    a, b = vor.vertices[ridges[:, 0]], vor.vertices[ridges[:, 1]]
    keep = np.any(a != b, axis=1)
    keep[keep] = free_space.segments_free(a[keep], b[keep], ends_free=True)
    budget.check()
    ridges, a, b = ridges[keep], a[keep], b[keep]
    clearance = segments_clearance(free_space, a, b)
    keep = clearance > 0
    ridges, clearance = ridges[keep], clearance[keep]
    used, index = np.unique(ridges, return_inverse=True)
    return Roadmap(vor.vertices[used], index.reshape(-1, 2).astype(np.int64), clearance, h)


def _joins(free_space: FreeSpace, roadmap: Roadmap, tree: cKDTree, point: np.ndarray) -> np.ndarray:
    """Indices of roadmap nodes `point` sees: among the nearest first, then all by distance."""
    n = len(roadmap.nodes)
    k = min(_JOIN_NEIGHBOURS, n)
    _, near = tree.query(point, k=k)
    near = np.atleast_1d(near)
    seen = near[free_space.segments_free(np.repeat(point[None], len(near), axis=0), roadmap.nodes[near])]
    if len(seen) or k == n:
        return seen
    order = np.argsort(np.hypot(*(roadmap.nodes - point).T))
    for lo in range(0, n, 1024):
        chunk = order[lo:lo + 1024]
        seen = chunk[free_space.segments_free(np.repeat(point[None], len(chunk), axis=0), roadmap.nodes[chunk])]
        if len(seen):
            return seen
    return seen


def voronoi_plan(free_space: FreeSpace, start, goal, budget: Budget = UNLIMITED,
                 roadmap: Roadmap | None = None) -> PlanResult:
    """The maximum-clearance path start -> goal over the medial roadmap (built unless given).

    Stats: clearance (the path's), nodes and edges of the roadmap, spacing of its samples.
    """
    return voronoi_search(free_space, start, goal, budget, roadmap)[0]


def voronoi_search(free_space: FreeSpace, start, goal, budget: Budget = UNLIMITED,
                   roadmap: Roadmap | None = None) -> tuple[PlanResult, Roadmap | None]:
    """`voronoi_plan`'s result and the roadmap it searched (None when it built none)."""
    t0 = time.perf_counter()
    s, g = np.asarray(start, dtype=float), np.asarray(goal, dtype=float)
    for name, p in (("start", s), ("goal", g)):
        if not free_space.point_is_free(p):
            return not_found(f"{name} is not in free space", time.perf_counter() - t0, clearance=None), roadmap
    if not free_space.connected(s, g):
        return not_found("goal is not reachable from start", time.perf_counter() - t0, clearance=None), roadmap
    roadmap = roadmap if roadmap is not None else build_roadmap(free_space, budget=budget)
    stats = {"nodes": len(roadmap.nodes), "edges": len(roadmap.edges), "spacing": roadmap.spacing}
    n = len(roadmap.nodes)
    edges, clear = [roadmap.edges], [roadmap.clearance]
    ends = {"start": n, "goal": n + 1}
    if n:
        tree = cKDTree(roadmap.nodes)
        for name, p in (("start", s), ("goal", g)):
            seen = _joins(free_space, roadmap, tree, p)
            edges.append(np.column_stack([np.full(len(seen), ends[name]), seen]))
            clear.append(segments_clearance(free_space, np.repeat(p[None], len(seen), axis=0), roadmap.nodes[seen]))
    if free_space.segment_is_free(s, g):
        edges.append(np.array([[n, n + 1]]))
        clear.append(segments_clearance(free_space, s[None], g[None]))
    budget.check()
    all_edges, all_clear = np.concatenate(edges).astype(np.int64), np.concatenate(clear)
    points = np.vstack([roadmap.nodes, s, g])
    weight = np.maximum(np.hypot(*(points[all_edges[:, 0]] - points[all_edges[:, 1]]).T), 1e-300)
    size = n + 2

    def graph(floor: float) -> csr_matrix:
        keep = all_clear >= floor
        e = all_edges[keep]
        return csr_matrix((weight[keep], (e[:, 0], e[:, 1])), shape=(size, size))

    def joined(floor: float) -> bool:
        _, label = connected_components(graph(floor), directed=False)
        return bool(label[n] == label[n + 1])

    levels = np.unique(all_clear)
    if not len(levels) or not joined(float(levels[0])):
        return not_found("the roadmap does not join start and goal (a passage narrower than its sampling)",
                         time.perf_counter() - t0, clearance=None, **stats), roadmap
    lo, hi = 0, len(levels) - 1  # the widest bottleneck: the largest level that still joins them
    while lo < hi:
        mid = (lo + hi + 1) // 2
        if joined(float(levels[mid])):
            lo = mid
        else:
            hi = mid - 1
    budget.check()
    dist, pred = dijkstra(graph(float(levels[lo])), directed=False, indices=n, return_predecessors=True)
    order = [n + 1]
    while order[-1] != n:
        order.append(int(pred[order[-1]]))
    path = points[order[::-1]]
    path[0], path[-1] = s, g
    return found_path(path, time.perf_counter() - t0, clearance=path_clearance(free_space, path), **stats), roadmap
