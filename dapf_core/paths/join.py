"""The shortest walk over the union of several start-to-goal polylines.

Two descents of the same field often take the better side of different obstacles. Where
their paths cross (or share a vertex) the walk may switch from one to the other, so the
union's shortest start-to-goal walk is never longer than either and often shorter than both.
Every piece of it lies on one of the given paths, so it stays in their free space up to the
rounding of the crossing points (callers check it).
"""

from __future__ import annotations

import heapq

import numpy as np


def shortest_union(paths: list[np.ndarray]) -> np.ndarray:
    """Shortest walk from paths[0][0] to paths[0][-1] along the given (k, 2) polylines.

    All paths share their first and last point. Nodes: the paths' vertices (equal
    coordinates are one node) and the proper crossings of segments of different paths.
    """
    paths = [np.asarray(p, dtype=float).reshape(-1, 2) for p in paths]
    starts = np.concatenate([p[:-1] for p in paths])
    ends = np.concatenate([p[1:] for p in paths])
    owner = np.concatenate([np.full(len(p) - 1, k) for k, p in enumerate(paths)])
    nodes: dict[tuple[float, float], int] = {}

    def node(point) -> int:
        return nodes.setdefault((float(point[0]), float(point[1])), len(nodes))

    # Per segment: (parameter along it, node) for its ends and every crossing on it.
    stops: list[list[tuple[float, int]]] = [[(0.0, node(a)), (1.0, node(b))] for a, b in zip(starts, ends)]
    d = ends - starts
    i, j = np.triu_indices(len(starts), 1)
    other = owner[i] != owner[j]
    i, j = i[other], j[other]
    den = d[i, 0] * d[j, 1] - d[i, 1] * d[j, 0]
    w = starts[j] - starts[i]
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (w[:, 0] * d[j, 1] - w[:, 1] * d[j, 0]) / den
        u = (w[:, 0] * d[i, 1] - w[:, 1] * d[i, 0]) / den
    hit = (den != 0) & (t > 0) & (t < 1) & (u > 0) & (u < 1)
    for a, b, ta, ub in zip(i[hit].tolist(), j[hit].tolist(), t[hit].tolist(), u[hit].tolist()):
        k = node(starts[a] + ta * d[a])
        stops[a].append((ta, k))
        stops[b].append((ub, k))
    xy = np.array(list(nodes.keys()))
    rows, cols = [], []
    for along in stops:
        along.sort()
        for (_, p), (_, q) in zip(along, along[1:]):
            if p != q:
                rows.append(p)
                cols.append(q)
    if not rows:  # every segment has zero length: start and goal coincide
        return np.asarray(paths[0], dtype=float)
    pairs = np.unique(np.sort(np.column_stack([rows, cols]), axis=1), axis=0)  # a shared piece once
    weight = np.hypot(*(xy[pairs[:, 0]] - xy[pairs[:, 1]]).T)
    source, target = node(paths[0][0]), node(paths[0][-1])
    parent = _dijkstra(len(xy), pairs.tolist(), weight.tolist(), source)
    walk = [target]
    while walk[-1] != source:
        walk.append(parent[walk[-1]])
    return xy[walk[::-1]]


def _dijkstra(n: int, pairs: list[list[int]], weight: list[float], source: int) -> list[int]:
    """Parents of the shortest-path tree from `source` over undirected weighted edges (a few hundred)."""
    adjacent: list[list[tuple[int, float]]] = [[] for _ in range(n)]
    for (p, q), w in zip(pairs, weight):
        adjacent[p].append((q, w))
        adjacent[q].append((p, w))
    dist = [float("inf")] * n
    parent = [-1] * n
    dist[source] = 0.0
    heap = [(0.0, source)]
    while heap:
        d, u = heapq.heappop(heap)
        if d > dist[u]:
            continue
        for v, w in adjacent[u]:
            if d + w < dist[v]:
                dist[v], parent[v] = d + w, u
                heapq.heappush(heap, (d + w, v))
    return parent
