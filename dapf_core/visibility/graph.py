"""The exact visibility-graph planner: the Euclidean shortest path among polygonal obstacles.

Nodes are the free region's reflex vertices (the obstacles' convex corners: the only places a
shortest path bends) and its pinch points, merged where several rings meet at one point; an edge between two nodes
can only lie on a shortest path when it is tangent at both ends (bitangent). One query solves
start -> goal on the nodes and edges inside the ellipse |s v| + |v g| <= B, growing the bound B
until Dijkstra's answer is within it, which proves it optimal. Node-to-node visibility is
cached on the graph, so when only start or goal moves, a new query reuses it.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from numba import njit

from ..budget import UNLIMITED, Budget
from ..descent.heap import heap_pop, heap_push
from ..geometry.edgegrid import BLOCKED, FREE, segment_status
from ..geometry.freespace import FreeSpace
from ..geometry.predicates import UNSURE_SIGN, orient_or_unsure
from ..result import PlanResult, found_path, not_found

_UNKNOWN, _VISIBLE, _BLOCKED, _DOUBT = 0, 1, 2, 3  # cached pair states (_DOUBT: float filter unsure)
_DENSE_CACHE_LIMIT = 6000  # nodes; beyond it pairs are recomputed per query (memory bound)
_LIST_LIMIT = 4_000_000  # candidates listed per graph at most (int32: 16 MB); nodes past it are scanned
_FIRST_SLACK = 1e-3  # the first bound is the direct distance times (1 + this); the excess doubles per round
_ROUND_POPS = 1 << 16  # node expansions between budget checks


class VisibilityGraph:
    """Reduced visibility graph of one free space, searched lazily and reused across queries.

    Its caches are updated by every query and by `warm`: one caller at a time (a session's
    re-plan thread; `plan` makes a graph of its own unless given a cache)."""

    def __init__(self, free_space: FreeSpace):
        self.free_space = free_space
        # Pinch points (several ring vertices at one place, e.g. obstacles touching at a corner)
        # are nodes too: a path may pass through one from one free sector into another.
        pinch = free_space.vertex_location[1]
        ring = np.flatnonzero(free_space.reflex | pinch)
        coords = free_space.vertices[ring]
        nodes, node_of = np.unique(coords, axis=0, return_inverse=True) if len(ring) else (np.zeros((0, 2)), ring)
        node_of = np.asarray(node_of).reshape(-1)
        self.nodes = np.ascontiguousarray(nodes, dtype=np.float64)  # (N, 2) distinct coordinates
        n = len(nodes)
        # A node stands for one ring vertex (its tangent test), or for several at a pinch point.
        self.node_ring = np.full(n, -1, dtype=np.int64)
        self.node_ring[node_of] = ring
        self.node_pinch = np.zeros(n, dtype=np.bool_)
        self.node_pinch[node_of[pinch[ring]]] = True
        dense = n <= _DENSE_CACHE_LIMIT
        self._cache = np.zeros((n, n), dtype=np.uint8) if dense else np.zeros((0, 0), np.uint8)
        # Each node's bitangent candidates (the nodes w with v -> w tangent at both ends): a node
        # listed is expanded over its list instead of every node in the ellipse. Listing scans
        # every node, so a first query does not list (its scans stay within the ellipse); the
        # nodes it expanded are listed by `warm` (idle time) or when a later query expands them.
        # Kept like the pair cache, up to its node count and _LIST_LIMIT candidates in all.
        self._listed_from = np.zeros(n if dense else 0, dtype=np.int64)
        self._listed = np.full(n if dense else 0, -1, dtype=np.int64)  # list length, -1: not listed yet
        self._pool = (np.empty(1024 if dense else 0, dtype=np.int32), np.zeros(1, dtype=np.int64))
        self._expanded = np.zeros(0, dtype=np.int64)  # the nodes the last query expanded
        self.queries = 0
        self.segment_tests = 0  # visibility tests run (for benchmarks)
        self._last: tuple[np.ndarray, np.ndarray, float] | None = None  # the last answer's start, goal and length

    def warm(self) -> None:
        """Build what every query needs (the free space's edge grid) and list the candidates of the
        nodes the last query expanded (a query near it expands them again), e.g. while the app is idle."""
        _ = self.free_space.edge_grid
        if len(self._listed) and len(self._expanded):
            self._pool = (_list_all(*self.free_space.edge_grid.arrays()[:3], self.node_ring, self.node_pinch, self.nodes,
                                    self._expanded, self._listed_from, self._listed, *self._pool), self._pool[1])

    def shortest_path(self, start, goal, budget: Budget = UNLIMITED) -> PlanResult:
        """Exact shortest free path from start to goal (a PlanResult timed by itself)."""
        t0 = time.perf_counter()
        self.queries += 1
        s = np.asarray(start, dtype=float)
        g = np.asarray(goal, dtype=float)
        fs = self.free_space
        if not fs.point_is_free(s):
            return not_found("start is not in free space", time.perf_counter() - t0)
        if not fs.point_is_free(g):
            return not_found("goal is not in free space", time.perf_counter() - t0)
        if fs.segment_is_free(s, g):
            return found_path(np.array([s, g]), time.perf_counter() - t0, nodes=0, edges=1)
        if not fs.connected(s, g):
            return not_found("goal is not reachable from start", time.perf_counter() - t0)
        to_s = np.hypot(*(self.nodes - s).T)
        to_g = np.hypot(*(self.nodes - g).T)
        direct = float(np.hypot(*(g - s)))
        longest = float(np.max(to_s + to_g)) if len(self.nodes) else 0.0
        bound = direct * (1 + _FIRST_SLACK)
        hint = self._near_last(s, g)
        if hint is not None and hint > bound:  # start or goal dragged a little: begin near the answer
            bound = min(hint, longest * (1 + 1e-9))
        while True:
            budget.check()
            last = bound >= longest
            slack = np.inf if last else bound * (1 + 1e-9)
            inside = np.flatnonzero(to_s + to_g <= slack)
            chain, counts = self._search(s, g, inside, slack, budget, to_g)
            if chain is not None:
                path = np.vstack([s, self.nodes[chain], g]) if len(chain) else np.array([s, g])
                self._last = (s.copy(), g.copy(), float(np.hypot(*np.diff(path, axis=0).T).sum()))
                return found_path(path, time.perf_counter() - t0, nodes=int(len(inside)), edges=int(counts[2]),
                                  tests=int(counts[1]), bound=float(min(slack, longest * (1 + 1e-9))))
            if last:
                return not_found("no path in the visibility graph", time.perf_counter() - t0)
            bound = min(direct + 2.0 * (bound - direct), longest * (1 + 1e-9))

    def _near_last(self, s: np.ndarray, g: np.ndarray) -> float | None:
        """The last answer's length plus how far start and goal moved since, when they moved less
        than a tenth of it (a drag): usually at least the new optimum, so the first ellipse holds
        the answer instead of the ninth. Not a proof: a smaller ellipse that holds no path grows on."""
        if self._last is None:
            return None
        last_s, last_g, length = self._last
        moved = float(np.hypot(*(s - last_s)) + np.hypot(*(g - last_g)))
        return length + moved if moved <= 0.1 * length else None

    def layer(self, start, goal, bound: float, max_edges: int = 4000) -> GraphLayer:
        """What a search within `bound` works on, for drawing: the nodes inside the ellipse
        |s v| + |v g| <= bound, and every visible edge among them (and start and goal) that is
        tangent at both ends. Beyond `max_edges` only the shortest are kept (`truncated`)."""
        s, g = np.asarray(start, dtype=float), np.asarray(goal, dtype=float)
        to_s = np.hypot(*(self.nodes - s).T)
        to_g = np.hypot(*(self.nodes - g).T)
        inside = np.flatnonzero(to_s + to_g <= bound * (1 + 1e-9))
        points = np.vstack([s, g, self.nodes[inside]])
        ids = np.r_[-1, -1, inside].astype(np.int64)
        i, j = np.triu_indices(len(points), k=1)
        grid = self.free_space.edge_grid
        keep = _bitangent(*grid.arrays()[:3], self.node_ring, self.node_pinch, self.nodes, points, ids, i, j)
        i, j = i[keep], j[keep]
        order = np.argsort(np.hypot(*(points[j] - points[i]).T), kind="stable")
        visible, count, truncated = [], 0, False
        chunk = 4 * max_edges
        for first in range(0, len(order), chunk):  # shortest first, until max_edges are visible
            part = order[first : first + chunk]
            part = part[self.free_space.segments_free(points[i[part]], points[j[part]], ends_free=True)]
            visible.append(part)
            count += len(part)
            if count >= max_edges:
                truncated = count > max_edges or first + chunk < len(order)
                break
        picked = np.concatenate(visible)[:max_edges] if visible else np.zeros(0, dtype=np.int64)
        kept_i, kept_j = i[picked], j[picked]
        return GraphLayer((tuple(s), tuple(g)), float(bound), self.nodes[inside],
                          np.stack([points[kept_i], points[kept_j]], axis=1).reshape(-1, 2, 2), bool(truncated))

    def _search(self, s, g, inside, bound, budget: Budget, to_g: np.ndarray):
        """A* from s to g over the bitangent edges among `inside`, within `bound`; (chain, counts).
        `to_g`: each node's distance to g.

        Lazy: an edge's visibility is tested only when the search pops it (it would close its
        end node), so edges that never come up cost nothing. An edge the float filter
        could not decide is taken as visible for the search; every edge of the path found is
        then checked by the exact test, and any that fails is recorded and the search rerun.
        chain is None when no path lies within the bound.
        """
        grid = self.free_space.edge_grid
        doubts: dict[tuple[int, int], bool] = {}
        while True:
            keys = np.array(sorted(doubts), dtype=np.int64).reshape(-1, 2)
            values = np.array([doubts[k] for k in sorted(doubts)], dtype=np.bool_)
            n = len(self.nodes)
            score = np.full(n + 2, np.inf)
            parent = np.full(n + 2, -1, dtype=np.int64)
            closed = np.zeros(n + 2, dtype=np.bool_)
            heap = (np.empty(64, dtype=np.float64), np.empty(64, dtype=np.int64))
            entries = (np.empty(64, dtype=np.int64), np.empty(64, dtype=np.int64), np.empty(64, dtype=np.float64))
            count = np.zeros(2, dtype=np.int64)  # heap size, entries made
            counts = np.zeros(3, dtype=np.int64)  # expansions, tests, visible edges
            scratch = grid.scratch()
            state = 0
            while state == 0:
                budget.check()
                state, heap, entries, pool = _astar(
                    *grid.arrays(), *scratch, self.nodes, self.node_ring, self.node_pinch,
                    np.ascontiguousarray(inside, dtype=np.int64), float(s[0]), float(s[1]), float(g[0]), float(g[1]),
                    np.ascontiguousarray(to_g, dtype=np.float64), float(bound), self._cache, keys[:, 0].copy(),
                    keys[:, 1].copy(), values, score, parent, closed,
                    heap, entries, count, counts, _ROUND_POPS, self._listed_from, self._listed, self._pool[0],
                    self._pool[1], self.queries > 1)
                self._pool = (pool, self._pool[1])
            self._expanded = np.flatnonzero(closed[:n])
            self.segment_tests += int(counts[1])
            if state == _NO_PATH:
                return None, counts
            chain = [n + 1]
            while chain[-1] != n:
                chain.append(int(parent[chain[-1]]))
            chain.reverse()
            points = np.vstack([s, self.nodes[chain[1:-1]], g]) if len(chain) > 2 else np.array([s, g])
            free = self.free_space.segments_free(points[:-1], points[1:], ends_free=True)  # the exact last word
            if free.all():
                self._settle_doubts(chain, free)
                return np.array(chain[1:-1], dtype=np.int64), counts
            for u, v, ok in zip(chain[:-1], chain[1:], free.tolist()):
                doubts[(min(u, v), max(u, v))] = ok
            self._settle_doubts(chain, free)

    def _settle_doubts(self, chain: list[int], free: np.ndarray) -> None:
        """Write the exact answers for node-node edges of a path into the pair cache."""
        n = len(self.nodes)
        if not len(self._cache):
            return
        for u, v, ok in zip(chain[:-1], chain[1:], free.tolist()):
            if u < n and v < n:
                self._cache[min(u, v), max(u, v)] = _VISIBLE if ok else _BLOCKED


_SEARCHING, _FOUND, _NO_PATH = 0, 1, 2


@dataclass(frozen=True, eq=False)
class GraphLayer:
    """The graph a search works on: its ellipse (foci start and goal, |s v| + |v g| <= bound),
    the nodes inside it, and its visible bitangent edges as (k, 2, 2) segments."""

    foci: tuple[tuple[float, float], tuple[float, float]]
    bound: float
    nodes: np.ndarray
    edges: np.ndarray
    truncated: bool  # more edges than asked for: the shortest are kept

    def ellipse(self, points: int = 96) -> np.ndarray:
        """(points + 1, 2) closed outline of the search ellipse."""
        (sx, sy), (gx, gy) = self.foci
        c = np.array([(sx + gx) / 2, (sy + gy) / 2])
        half = np.hypot(gx - sx, gy - sy) / 2
        a = max(self.bound / 2, half)
        b = np.sqrt(max(a * a - half * half, 0.0))
        angle = np.arctan2(gy - sy, gx - sx)
        t = np.linspace(0.0, 2 * np.pi, points + 1)
        x, y = a * np.cos(t), b * np.sin(t)
        return c + np.column_stack([x * np.cos(angle) - y * np.sin(angle), x * np.sin(angle) + y * np.cos(angle)])


@njit(cache=True, nogil=True)
def _bitangent(verts, nxt, prv, node_ring, node_pinch, nodes, points, ids, first, second):
    """Which pairs (points[first[k]], points[second[k]]) are tangent at both ends (ids -1: start
    or goal, tangent to nothing), as a search would consider them."""
    out = np.zeros(len(first), dtype=np.bool_)
    for k in range(len(first)):
        a, b = first[k], second[k]
        ax, ay, bx, by = points[a, 0], points[a, 1], points[b, 0], points[b, 1]
        ok = ids[a] < 0 or _tangent(verts, nxt, prv, node_ring, node_pinch, ids[a], nodes, bx, by)
        out[k] = ok and (ids[b] < 0 or _tangent(verts, nxt, prv, node_ring, node_pinch, ids[b], nodes, ax, ay))
    return out


@njit(cache=True, nogil=True)
def _tangent(verts, nxt, prv, node_ring, node_pinch, k, nodes, wx, wy):
    """Is the line from node k towards w tangent there (both ring neighbours on one side)?

    Always true at pinch points, where the bitangent argument does not hold, and when the
    float filter is unsure (an extra candidate edge is harmless: visibility decides)."""
    if node_pinch[k]:
        return True
    r = node_ring[k]
    vx, vy = nodes[k, 0], nodes[k, 1]
    o_p = orient_or_unsure(vx, vy, wx, wy, verts[prv[r], 0], verts[prv[r], 1])
    o_n = orient_or_unsure(vx, vy, wx, wy, verts[nxt[r], 0], verts[nxt[r], 1])
    if o_p == UNSURE_SIGN or o_n == UNSURE_SIGN:
        return True
    return o_p * o_n >= 0


@njit(cache=True, nogil=True)
def _astar(verts, nxt, prv, turn, pinch, x0, y0, cell, rows, cols, cell_start, cell_edges, stamp, mark, cells,
           nodes, node_ring, node_pinch, inside, sx, sy, gx, gy, to_g, bound, cache, doubt_u, doubt_v, doubt_free,
           score, parent, closed, heap, entries, count, counts, pops, listed_from, listed, pool, pool_used,
           make_lists):
    """Up to `pops` pops of lazy A* (heuristic: the straight distance to g); state in the arrays.

    Node ids: 0 .. N-1 the graph's nodes, N the start, N + 1 the goal. An entry (node, from,
    cost) is pushed for every bitangent candidate edge among the nodes in `inside` whose
    f = cost + distance to g stays within `bound`, untested; a popped entry whose node is still
    open has its edge tested then (cache first), and closes the node if it is visible.
    A node with a list of its bitangent candidates in `pool` (`listed[v]` >= 0) is expanded over
    it instead of over `inside` (the bound on f keeps every pushed node inside the ellipse all the
    same); with `make_lists`, a node not listed yet is listed at its expansion (`_list_candidates`).
    Returns (state, heap, entries, pool): they may have been grown. counts: expansions, tests, edges.
    """
    heap_keys, heap_ids = heap
    ent_node, ent_from, ent_cost = entries
    n = len(nodes)
    start, goal = n, n + 1
    ends_free = n >= 0  # a typed bool, not a literal (one specialisation of segment_status)
    if count[1] == 0:
        ent_node[0], ent_from[0], ent_cost[0] = start, -1, 0.0
        heap_keys[0], heap_ids[0] = np.hypot(gx - sx, gy - sy), 0
        count[0], count[1] = 1, 1
    for _ in range(pops):
        if count[0] == 0:
            return _NO_PATH, (heap_keys, heap_ids), (ent_node, ent_from, ent_cost), pool
        f, e = heap_pop(heap_keys, heap_ids, count)
        v = ent_node[e]
        if closed[v]:
            continue
        u = ent_from[e]
        vx, vy = (sx, sy) if v == start else (gx, gy) if v == goal else (nodes[v, 0], nodes[v, 1])
        if u >= 0:
            ux, uy = (sx, sy) if u == start else (nodes[u, 0], nodes[u, 1])
            lo, hi = min(u, v), max(u, v)
            state = _UNKNOWN
            if hi < n and len(cache):
                state = cache[lo, hi]
            if state == _UNKNOWN:
                counts[1] += 1
                status = segment_status(verts, nxt, prv, turn, pinch, x0, y0, cell, rows, cols, cell_start,
                                        cell_edges, ux, uy, vx, vy, ends_free, stamp, mark, cells)
                state = _VISIBLE if status == FREE else _BLOCKED if status == BLOCKED else _DOUBT
                if hi < n and len(cache):
                    cache[lo, hi] = state
            if state == _DOUBT:  # the exact answer, if the path found needed it already
                for k in range(len(doubt_u)):
                    if doubt_u[k] == lo and doubt_v[k] == hi:
                        state = _VISIBLE if doubt_free[k] else _BLOCKED
            if state == _BLOCKED:
                continue
            counts[2] += 1
        closed[v] = True
        score[v] = ent_cost[e]
        parent[v] = u
        if v == goal:
            return _FOUND, (heap_keys, heap_ids), (ent_node, ent_from, ent_cost), pool
        counts[0] += 1
        base = score[v]
        by_list = v < n and len(listed) > 0 and (listed[v] >= 0 or (make_lists and pool_used[0] < _LIST_LIMIT))
        if by_list and listed[v] < 0:
            pool = _list_candidates(verts, nxt, prv, node_ring, node_pinch, nodes, v, listed_from, listed, pool,
                                    pool_used)
        first, many = (listed_from[v], listed[v]) if by_list else (0, len(inside))
        for m in range(many + 1):
            w = goal if m == many else pool[first + m] if by_list else inside[m]
            if closed[w] or w == v:
                continue
            wx, wy = (gx, gy) if w == goal else (nodes[w, 0], nodes[w, 1])
            h_w = 0.0 if w == goal else to_g[w]
            # Most nodes are turned away by the bound on f: found so from squares first (with a
            # margin far above rounding), the exact f (hypot) only for those that may pass.
            dx, dy, room = wx - vx, wy - vy, bound - base - h_w + 1e-9 * bound
            if room < 0.0 or dx * dx + dy * dy > room * room:
                continue
            if not (by_list and w != goal):  # a listed candidate is tangent at both ends already
                if v != start and not _tangent(verts, nxt, prv, node_ring, node_pinch, v, nodes, wx, wy):
                    continue
                if w != goal and not _tangent(verts, nxt, prv, node_ring, node_pinch, w, nodes, vx, vy):
                    continue
            cand = base + np.hypot(dx, dy)
            f_w = cand + h_w
            if f_w > bound:
                continue
            if count[1] == len(ent_node):
                ent_node, ent_from, ent_cost = _grown(ent_node), _grown(ent_from), _grown(ent_cost)
            if count[0] == len(heap_keys):
                heap_keys, heap_ids = _grown(heap_keys), _grown(heap_ids)
            k = count[1]
            ent_node[k], ent_from[k], ent_cost[k] = w, v, cand
            count[1] = k + 1
            heap_push(heap_keys, heap_ids, count, f_w, k)
    return _SEARCHING, (heap_keys, heap_ids), (ent_node, ent_from, ent_cost), pool


@njit(cache=True, nogil=True)
def _list_candidates(verts, nxt, prv, node_ring, node_pinch, nodes, v, listed_from, listed, pool, pool_used):
    """Append to `pool` the nodes w (in index order) with v -> w tangent at both ends, as the
    search's own test decides it; record where they start and how many. Returns the pool (grown)."""
    vx, vy = nodes[v, 0], nodes[v, 1]
    used = pool_used[0]
    for w in range(len(nodes)):
        if w == v:
            continue
        wx, wy = nodes[w, 0], nodes[w, 1]
        if not _tangent(verts, nxt, prv, node_ring, node_pinch, v, nodes, wx, wy):
            continue
        if not _tangent(verts, nxt, prv, node_ring, node_pinch, w, nodes, vx, vy):
            continue
        if used == len(pool):
            pool = _grown(pool)
        pool[used] = w
        used += 1
    listed_from[v], listed[v] = pool_used[0], used - pool_used[0]
    pool_used[0] = used
    return pool


@njit(cache=True, nogil=True)
def _list_all(verts, nxt, prv, node_ring, node_pinch, nodes, which, listed_from, listed, pool, pool_used):
    """`_list_candidates` for each node of `which` not listed yet. Returns the pool (grown)."""
    for v in which:
        if listed[v] < 0 and pool_used[0] < _LIST_LIMIT:
            pool = _list_candidates(verts, nxt, prv, node_ring, node_pinch, nodes, v, listed_from, listed, pool,
                                    pool_used)
    return pool


@njit(cache=True, nogil=True)
def _grown(values):
    """A copy of `values` in an array twice as long (loops, not slices: they compile faster)."""
    out = np.empty(2 * len(values), dtype=values.dtype)
    for k in range(len(values)):
        out[k] = values[k]
    return out
