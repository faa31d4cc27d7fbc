"""gridpath's search in plain Python: A* over the grid and its extra links, the specification
`dapf_core.descent.gridpath.grid_shortest_path` is tested against.

The graph: every free node (i, j) of the grid, joined to its free 8-neighbours by a move that
costs its length (dx across, dy up, sqrt(dx^2 + dy^2) diagonally); extra vertices (points,
such as neck waypoints); and links a -> via... -> b (passages through necks, segments to and
between the neck points) that cost their polyline's length, either way.

A* (Hart, Nilsson and Raphael, 1968) takes the vertex of least f = g + h, where g is the
length of the best way found to it and h the straight distance to the goal. h never
overestimates, and no edge is shorter than the straight segment between its ends, so the
first time a vertex is taken its g is final: when the goal is taken, its way is a shortest one.
Ties in f go to the lower vertex number (node (i, j): i * nx + j; point k: ny * nx + k), as
in the compiled heap, so both return the same path, not just one as short.
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Iterable, Sequence
from typing import NamedTuple

import numpy as np

from .descent import EIGHT

Vertex = tuple[int, int] | int  # a grid node (i, j), or k: the extra point points[k]
Link = tuple[Vertex, Vertex, Sequence]  # (a, b, the via points from a to b)


class Found(NamedTuple):
    """A shortest way: its vertices from start to goal, its length, and its world points
    (each link's via points in between)."""

    vertices: list[Vertex]
    length: float
    points: np.ndarray


def grid_a_star(blocked: np.ndarray, xs: np.ndarray, ys: np.ndarray, start: tuple[int, int], goal: tuple[int, int],
                points: np.ndarray | None = None, links: Iterable[Link] = ()) -> Found | None:
    """A shortest way from node `start` to node `goal` over the free nodes of the grid (node
    (i, j) at (xs[j], ys[i]), `blocked` (ny, nx)), the extra `points` (k, 2) and `links`;
    None if they do not join the two."""
    ny, nx = blocked.shape
    extra = np.zeros((0, 2)) if points is None else np.asarray(points, dtype=float).reshape(-1, 2)

    def number(v: Vertex) -> int:
        return v[0] * nx + v[1] if isinstance(v, tuple) else ny * nx + v

    def xy(v: Vertex) -> tuple[float, float]:
        return (float(xs[v[1]]), float(ys[v[0]])) if isinstance(v, tuple) else (float(extra[v, 0]), float(extra[v, 1]))

    dx = float(xs[1] - xs[0]) if len(xs) > 1 else 0.0
    dy = float(ys[1] - ys[0]) if len(ys) > 1 else 0.0
    move = {(di, dj): dx if di == 0 else dy if dj == 0 else math.sqrt(dx * dx + dy * dy) for di, dj in EIGHT}

    linked: dict[Vertex, list[tuple[Vertex, np.ndarray, float]]] = {}  # u -> (w, via points u to w, length)
    backwards = []
    for a, b, via in links:
        between = np.asarray(via, dtype=float).reshape(-1, 2)
        length = _length(np.vstack([xy(a), between, xy(b)]))  # one length, both ways
        linked.setdefault(a, []).append((b, between, length))
        backwards.append((b, a, between[::-1], length))
    for b, a, back, length in backwards:  # each link the other way, after all the forward ones
        linked.setdefault(b, []).append((a, back, length))

    def neighbours(u: Vertex):
        if isinstance(u, tuple):
            for di, dj in EIGHT:
                i, j = u[0] + di, u[1] + dj
                if 0 <= i < ny and 0 <= j < nx and not blocked[i, j]:
                    yield (i, j), np.zeros((0, 2)), move[di, dj]
        yield from linked.get(u, [])

    gx, gy = xy(goal)

    def h(v: Vertex) -> float:  # the straight distance to the goal
        x, y = xy(v)
        return math.sqrt((x - gx) * (x - gx) + (y - gy) * (y - gy))

    g = {start: 0.0}  # the best length found so far to each vertex
    came_from: dict[Vertex, tuple[Vertex, np.ndarray]] = {}  # vertex -> (previous vertex, via points between)
    taken: set[Vertex] = set()
    heap = [(h(start), number(start), start)]
    while heap:
        _, _, u = heapq.heappop(heap)
        if u in taken:  # an older, longer entry
            continue
        taken.add(u)
        if u == goal:
            return _way(start, goal, came_from, g[goal], xy)
        for w, via, length in neighbours(u):
            d = g[u] + length
            if w not in taken and d < g.get(w, math.inf):
                g[w] = d
                came_from[w] = (u, via)
                heapq.heappush(heap, (d + h(w), number(w), w))
    return None


def _length(polyline: np.ndarray) -> float:
    """The Euclidean length of a (k, 2) polyline."""
    return float(np.hypot(*np.diff(polyline, axis=0).T).sum())


def _way(start, goal, came_from, length: float, xy) -> Found:
    """The vertices and world points from start to goal, following came_from back."""
    vertices, pieces = [goal], [np.array([xy(goal)])]
    while vertices[-1] != start:
        previous, via = came_from[vertices[-1]]
        pieces.append(via)
        vertices.append(previous)
        pieces.append(np.array([xy(previous)]))
    return Found(vertices[::-1], length, np.vstack(pieces[::-1]))
