"""The shortest path over DAPF's own grid and its passages (a tightening candidate, pipeline.py).

The greedy descent may take a far door (thin-walled rooms, mazes), and tightening only moves a
path within its homotopy class, changing sides at necks alone. This search finds the shortest
way over the same grid the descent walked: 8-connected moves between free nodes (free by
construction, `blocked_mask`) cost their Euclidean length, each of the descent's passages
(portals.py) a -> via points -> b its polyline's length. The neck waypoints `pull_through`
uses (neck points and the obstacle corners near them) are vertices of the graph too
(`NeckGraph`): joined to the nearest node that sees each one in each quadrant around it, and
to each other by free segments up to `link` long, so a slit through a thin wall (jamb to jamb,
seen from neither side as one neck) is a way through. Pruned and tightened, that path is the candidate that takes the near door.

It is Dijkstra's search ordered by distance plus the straight distance to the goal's node (A*:
that bound is consistent here, no edge being shorter than the segment between its ends), so it
settles an ellipse around start and goal rather than the whole grid. Compiled (`_search`) and
run in slices with the budget checked between them, like the descent (the README's Measured
section gives what compiling it buys).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple

import numpy as np
from numba import njit
from scipy.spatial import cKDTree

from ..budget import UNLIMITED, Budget
from ..field.portals import nearest_seeing_nodes
from ..field.potential import Field
from ..geometry.freespace import FreeSpace
from ..geometry.predicates import polyline_length
from .chain import parent_chain
from .dapf import DescentSetup
from .heap import heap_pop, heap_push
from .walk import padded_grid

_SLICE = 1 << 17  # pops between budget checks
_HEAP, _DONE, _STARTED, _FULL = 0, 1, 2, 3  # state: heap size first (heap.py)
_REACHED, _EXHAUSTED = 1, 2


class NeckGraph(NamedTuple):
    """Neck waypoints as extra vertices of a grid: `points` (K, 2); `nodes` (E, 3) rows (k, i, j),
    point k joined to node (i, j) by a free segment; `links` (L, 2) point pairs joined by one."""

    points: np.ndarray
    nodes: np.ndarray
    links: np.ndarray


def neck_graph(field: Field, points: np.ndarray, free_space: FreeSpace, link: float,
               check: Callable[[], None] = lambda: None) -> NeckGraph:
    """`points` (the neck waypoints: neck points and the corners near them, `neck_waypoints`) with
    the nearest node that sees each one in each quadrant around it, and their free links up to
    `link` long (a slit's mouths and jambs, the bends of a narrow corridor)."""
    points = np.asarray(points, dtype=float).reshape(-1, 2)
    xs, ys = field.xs, field.ys
    nodes = np.zeros((0, 3), dtype=np.int64)
    if len(points) and len(xs) > 1 and len(ys) > 1:
        def quadrant(k: np.ndarray, ni: np.ndarray, nj: np.ndarray) -> np.ndarray:
            return 2 * (xs[nj] >= points[k, 0]) + (ys[ni] >= points[k, 1])

        sides = nearest_seeing_nodes(points, xs, ys, field.blocked, quadrant, free_space, check, min_keys=1)
        nodes = np.array([(k, i, j) for k, seen in sides.items() for i, j in seen], dtype=np.int64).reshape(-1, 3)
    pairs = cKDTree(points).query_pairs(link, output_type="ndarray").reshape(-1, 2) if len(points) else np.zeros((0, 2), int)
    if len(pairs):
        check()
        pairs = pairs[free_space.segments_free(points[pairs[:, 0]], points[pairs[:, 1]])]
    return NeckGraph(points, nodes, pairs.astype(np.int64))


def grid_shortest_path(setup: DescentSetup, start, goal, necks: NeckGraph | None = None,
                       budget: Budget = UNLIMITED) -> np.ndarray | None:
    """A shortest path start -> goal (world points, through the setup's lead-in and lead-out)
    over the setup's grid, its passages and `necks` (None if they do not join its end nodes)."""
    field = setup.field
    padded = padded_grid(field, setup.start, setup.goal)
    width, size = padded.width, padded.size
    necks = necks if necks is not None else NeckGraph(np.zeros((0, 2)), np.zeros((0, 3), np.int64), np.zeros((0, 2), np.int64))
    xs, ys = field.xs, field.ys
    ex = np.ascontiguousarray(necks.points[:, 0], dtype=np.float64)
    ey = np.ascontiguousarray(necks.points[:, 1], dtype=np.float64)
    # Extra edges (both directions): passages (via their points), neck-node and neck-neck segments.
    vias = [np.asarray(v, dtype=float).reshape(-1, 2) for _, _, v in setup.passages]
    vias += [v[::-1] for v in vias]
    pa = np.array([(ai + 1) * width + aj + 1 for (ai, aj), _, _ in setup.passages], dtype=np.int64)
    pb = np.array([(bi + 1) * width + bj + 1 for _, (bi, bj), _ in setup.passages], dtype=np.int64)
    plen = np.array([polyline_length(np.vstack([(xs[a[1]], ys[a[0]]), v, (xs[b[1]], ys[b[0]])]))
                     for (a, b, _), v in zip(setup.passages, vias)], dtype=np.float64)
    k, ni, nj = necks.nodes.T
    nn = (ni + 1) * width + nj + 1
    nlen = np.hypot(xs[nj] - necks.points[k, 0], ys[ni] - necks.points[k, 1])
    la, lb = necks.links.T
    llen = np.hypot(*(necks.points[la] - necks.points[lb]).T)
    none = np.full(len(nn) + len(la), -1, dtype=np.int64)
    src = np.concatenate([pa, pb, nn, size + k, size + la, size + lb])
    dst = np.concatenate([pb, pa, size + k, nn, size + lb, size + la])
    length = np.concatenate([plen, plen, nlen, nlen, llen, llen])
    via = np.concatenate([np.arange(2 * len(pa)), none, none])
    order = np.argsort(src, kind="stable")
    edges = tuple(np.ascontiguousarray(a[order]) for a in (src, dst, length, via))

    total = size + len(ex)
    dist = np.full(total, np.inf)
    parent = np.full(total, -1, dtype=np.int64)
    via_of = np.full(total, -1, dtype=np.int64)
    done = np.zeros(total, dtype=np.bool_)
    room = 8 + (int(np.unique(src, return_counts=True)[1].max()) if len(src) else 0)  # one pop's pushes at most
    capacity = size // 4 + 64 + room  # lazy deletion may push a node more than once: grown when full
    heap_v, heap_n = np.empty(capacity), np.empty(capacity, dtype=np.int64)
    state = np.zeros(4, dtype=np.int64)
    blocked = np.ascontiguousarray(field.blocked)
    fx, fy = np.ascontiguousarray(xs, dtype=np.float64), np.ascontiguousarray(ys, dtype=np.float64)
    while True:
        budget.check()
        _search(blocked, fx, fy, ex, ey, width, size, padded.start, padded.goal, *edges, dist, parent, via_of, done,
                heap_v, heap_n, state, room, _SLICE)
        if state[_DONE]:
            break
        if state[_FULL]:
            state[_FULL] = 0
            heap_v = np.concatenate([heap_v, np.empty(len(heap_v))])
            heap_n = np.concatenate([heap_n, np.empty(len(heap_n), dtype=np.int64)])
    if state[_DONE] != _REACHED:
        return None
    points: list = []
    for n, u in enumerate(parent_chain(parent, padded.goal).tolist()):
        if n and via_of[u] >= 0:
            points.extend(vias[via_of[u]])
        if u >= size:
            points.append(necks.points[u - size])
        else:
            i = u // width - 1
            points.append((xs[u - (i + 1) * width - 1], ys[i]))
    return np.vstack([start, setup.lead_in, np.asarray(points, dtype=float).reshape(-1, 2), setup.lead_out, goal])


@njit(cache=True, nogil=True)
def _xy(xs, ys, ex, ey, width, size, node):
    """A vertex's point: a padded grid node's, or neck node - size's."""
    if node >= size:
        return ex[node - size], ey[node - size]
    i = node // width - 1
    return xs[node - (i + 1) * width - 1], ys[i]


@njit(cache=True, nogil=True)
def _search(blocked, xs, ys, ex, ey, width, size, s, g, edge_from, edge_to, edge_len, edge_via, dist, parent, via_of,
            done, heap_v, heap_n, state, room, pops):
    """Up to `pops` pops of the search; all of its state lives in the arrays passed.

    Keys are distance + the straight distance to the goal's node. Returns early with
    state[_FULL] set when the heap has fewer than `room` free entries (the caller grows it and
    calls again); state[_DONE] becomes _REACHED or _EXHAUSTED. parent[start] stays -1;
    via_of[v] is the extra edge's via index that reached v (-1: none, or a grid move).
    """
    ny, nx = blocked.shape
    gx, gy = _xy(xs, ys, ex, ey, width, size, g)
    if not state[_STARTED]:
        state[_STARTED] = 1
        dist[s] = 0.0
        sx, sy = _xy(xs, ys, ex, ey, width, size, s)
        heap_push(heap_v, heap_n, state, np.sqrt((sx - gx) ** 2 + (sy - gy) ** 2), s)
    di = (0, 0, 1, -1, 1, 1, -1, -1)
    dj = (1, -1, 0, 0, 1, -1, 1, -1)
    step_x = xs[1] - xs[0] if len(xs) > 1 else 0.0  # a uniform grid: each move's length is one of three
    step_y = ys[1] - ys[0] if len(ys) > 1 else 0.0
    diagonal = np.sqrt(step_x * step_x + step_y * step_y)
    steps = (step_x, step_x, step_y, step_y, diagonal, diagonal, diagonal, diagonal)
    for _ in range(pops):
        if state[_HEAP] == 0:
            state[_DONE] = _EXHAUSTED
            return
        if state[_HEAP] + room > len(heap_v):
            state[_FULL] = 1
            return
        _, u = heap_pop(heap_v, heap_n, state)
        if done[u]:
            continue
        done[u] = True
        if u == g:
            state[_DONE] = _REACHED
            return
        if u < size:
            i = u // width - 1
            j = u - (i + 1) * width - 1
            for m in range(8):
                ii, jj = i + di[m], j + dj[m]
                if ii < 0 or ii >= ny or jj < 0 or jj >= nx or blocked[ii, jj]:
                    continue
                w = (ii + 1) * width + jj + 1
                d = dist[u] + steps[m]
                if not done[w] and d < dist[w]:
                    dist[w], parent[w], via_of[w] = d, u, -1
                    heap_push(heap_v, heap_n, state, d + np.sqrt((xs[jj] - gx) ** 2 + (ys[ii] - gy) ** 2), w)
        k = np.searchsorted(edge_from, u)  # the first extra edge from u (edge_from is sorted)
        while k < len(edge_from) and edge_from[k] == u:
            w = edge_to[k]
            d = dist[u] + edge_len[k]
            if not done[w] and d < dist[w]:
                wx, wy = _xy(xs, ys, ex, ey, width, size, w)
                dist[w], parent[w], via_of[w] = d, u, edge_via[k]
                heap_push(heap_v, heap_n, state, d + np.sqrt((wx - gx) ** 2 + (wy - gy) ** 2), w)
            k += 1
