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

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from .budget import UNLIMITED, Budget
from .freespace import FreeSpace
from .geometry import orient
from .result import PlanResult, found_path, not_found

_UNKNOWN, _VISIBLE, _BLOCKED = 0, 1, 2
_DENSE_CACHE_LIMIT = 6000  # nodes; beyond it pairs are recomputed per query (memory bound)
_PAIR_BLOCK = 200_000  # pairs formed or tested at a time (bounded memory, budget checked between)
_PAIR_TABLE_LIMIT = 2500  # ring vertices; up to it the bitangent pairs are listed once per graph


class VisibilityGraph:
    """Reduced visibility graph of one free space, filled lazily and reused across queries."""

    def __init__(self, free_space: FreeSpace):
        self.free_space = free_space
        # Pinch points (several ring vertices at one place, e.g. obstacles touching at a corner)
        # are nodes too: a path may pass through one from one free sector into another.
        pinch = free_space._location[1]
        ring = np.flatnonzero(free_space.reflex | pinch)
        self._pinch = pinch[ring]
        coords = free_space.vertices[ring]
        nodes, node_of = np.unique(coords, axis=0, return_inverse=True) if len(ring) else (np.zeros((0, 2)), ring)
        self.ring_vertex = ring  # (R,) ring-vertex index of each reflex vertex
        self.node_of = np.asarray(node_of).reshape(-1)  # (R,) merged node id of each reflex vertex
        self.nodes = nodes  # (N, 2) distinct coordinates
        n = len(nodes)
        self._cache = np.zeros((n, n), dtype=np.uint8) if n <= _DENSE_CACHE_LIMIT else None
        self._endpoint_cache: dict[tuple[float, float], dict[int, bool]] = {}
        self._pair_table: tuple[np.ndarray, ...] | None = None
        self.queries = 0
        self.segment_tests = 0  # visibility tests run (for benchmarks)

    def _tangent(self, which: np.ndarray, towards: np.ndarray) -> np.ndarray:
        """Is the line from each node vertex (index into ring_vertex) towards a point tangent there?

        Always true at pinch points, where the bitangent argument does not hold.
        """
        fs = self.free_space
        ring_idx = self.ring_vertex[which]
        v = fs.vertices[ring_idx]
        p = fs.vertices[fs.prev_index[ring_idx]]
        n = fs.vertices[fs.next_index[ring_idx]]
        o_p = orient(v[:, 0], v[:, 1], towards[:, 0], towards[:, 1], p[:, 0], p[:, 1])
        o_n = orient(v[:, 0], v[:, 1], towards[:, 0], towards[:, 1], n[:, 0], n[:, 1])
        return (o_p.astype(np.int16) * o_n >= 0) | self._pinch[which]

    def _node_pairs_visible(self, i: np.ndarray, j: np.ndarray, budget: Budget = UNLIMITED) -> np.ndarray:
        """Visibility of node pairs (i < j), through the cache."""
        if self._cache is None:
            self.segment_tests += len(i)
            return self._segments_free_in_blocks(self.nodes[i], self.nodes[j], budget)
        state = self._cache[i, j]
        unknown = np.flatnonzero(state == _UNKNOWN)
        if len(unknown):
            ui, uj = i[unknown], j[unknown]
            self.segment_tests += len(unknown)
            free = self._segments_free_in_blocks(self.nodes[ui], self.nodes[uj], budget)
            state = state.copy()
            state[unknown] = np.where(free, _VISIBLE, _BLOCKED)
            self._cache[ui, uj] = state[unknown]
        return state == _VISIBLE

    def _segments_free_in_blocks(self, a: np.ndarray, b: np.ndarray, budget: Budget) -> np.ndarray:
        """segments_free in blocks, checking the budget between them."""
        out = np.zeros(len(a), dtype=bool)
        for k in range(0, len(a), _PAIR_BLOCK):
            budget.check()
            out[k : k + _PAIR_BLOCK] = self.free_space.segments_free(a[k : k + _PAIR_BLOCK], b[k : k + _PAIR_BLOCK])
        return out

    def _endpoint_visible(self, point: np.ndarray, node_ids: np.ndarray) -> np.ndarray:
        """Visibility from a start or goal point to nodes, cached per point (a few recent ones)."""
        key = (float(point[0]), float(point[1]))
        known = self._endpoint_cache.setdefault(key, {})
        if len(self._endpoint_cache) > 4:
            self._endpoint_cache.pop(next(iter(self._endpoint_cache)))
        missing = np.array([k for k in node_ids.tolist() if k not in known], dtype=np.int64)
        if len(missing):
            self.segment_tests += len(missing)
            free = self.free_space.segments_free(np.repeat(point[None], len(missing), axis=0), self.nodes[missing])
            known.update(zip(missing.tolist(), free.tolist()))
        return np.array([known[k] for k in node_ids.tolist()], dtype=bool)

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

        rv = self.ring_vertex
        pos = fs.vertices[rv]
        to_s = np.hypot(*(pos - s).T)
        to_g = np.hypot(*(pos - g).T)
        direct = float(np.hypot(*(g - s)))
        bound = direct * 1.02
        longest = float(np.max(to_s + to_g)) if len(rv) else 0.0
        while True:
            budget.check()
            slack = bound * (1 + 1e-9)
            inside = np.flatnonzero(to_s + to_g <= slack)
            result = self._solve(s, g, inside, to_s, to_g, slack, budget)
            if result is not None:
                length, path_nodes, n_edges = result
                if length <= slack:
                    path = np.vstack([s, self.nodes[path_nodes], g]) if len(path_nodes) else np.array([s, g])
                    return found_path(path, time.perf_counter() - t0, nodes=int(len(inside)), edges=n_edges)
                bound = length  # the path found bounds the optimum: one more round proves it
            elif bound == np.inf:
                return not_found("no path in the visibility graph", time.perf_counter() - t0)
            elif bound >= longest:
                bound = np.inf  # every node is inside: a last, unrestricted round decides
            else:
                bound = min(direct + 3.0 * (bound - direct), longest * (1 + 1e-9))

    def warm(self) -> None:
        """List every bitangent pair of distinct nodes once (ring a, ring b, length, node lo, node hi).

        They do not depend on start or goal, so later queries (a drag) only filter this table by
        their ellipse. Call it while idle to make the next query fast; skipped on huge graphs.
        """
        if self._pair_table is None and len(self.ring_vertex) <= _PAIR_TABLE_LIMIT:
            inside = np.arange(len(self.ring_vertex))
            a, b = np.triu_indices(len(inside), 1)
            self._pair_table = self._bitangent_filter(inside, a, b)

    def _pairs_in_ellipse(self, inside, to_s, to_g, bound, budget: Budget = UNLIMITED):
        """Bitangent node pairs among the nodes inside the ellipse (for graphs too big to tabulate).

        Pairs are formed a block of rows at a time, so memory stays bounded on huge graphs.
        """
        ds, dg = to_s[inside], to_g[inside]
        pos = self.free_space.vertices[self.ring_vertex[inside]]
        m = len(inside)
        rows = max(1, _PAIR_BLOCK // max(m, 1))
        out = []
        for r0 in range(0, m, rows):
            budget.check()
            ia = np.arange(r0, min(m, r0 + rows))
            a = np.repeat(ia, m)
            b = np.tile(np.arange(m), len(ia))
            keep = b > a
            a, b = a[keep], b[keep]
            length = np.hypot(*(pos[a] - pos[b]).T)
            ok = np.minimum(ds[a] + dg[b], ds[b] + dg[a]) + length <= bound
            _, _, length, lo, hi = self._bitangent_filter(inside, a[ok], b[ok])
            out.append((lo, hi, length))
        if not out:
            return np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0)
        lo, hi, length = (np.concatenate(x) for x in zip(*out))
        # Blocks dedup pinch copies within themselves only: once more over all of them.
        _, first = np.unique(lo * len(self.nodes) + hi, return_index=True)
        return lo[first], hi[first], length[first]

    def _bitangent_filter(self, inside, a, b):
        """Keep the pairs (positions a, b in `inside`) tangent at both ends, one per node pair."""
        pos = self.free_space.vertices[self.ring_vertex[inside]]
        ok = self._tangent(inside[a], pos[b]) & self._tangent(inside[b], pos[a])
        a, b = inside[a[ok]], inside[b[ok]]
        na, nb = self.node_of[a], self.node_of[b]
        differ = na != nb
        a, b, na, nb = a[differ], b[differ], na[differ], nb[differ]
        # Copies of a pinch node repeat pairs: keep one (coo -> csr would sum their weights).
        lo, hi = np.minimum(na, nb), np.maximum(na, nb)
        _, first = np.unique(lo * len(self.nodes) + hi, return_index=True)
        a, b, lo, hi = a[first], b[first], lo[first], hi[first]
        length = np.hypot(*(self.nodes[lo] - self.nodes[hi]).T)
        return a, b, length, lo, hi

    def _solve(self, s, g, inside, to_s, to_g, bound, budget: Budget = UNLIMITED):
        """Dijkstra on the graph restricted to the ellipse; (length, node ids, edge count) or None."""
        rv = self.ring_vertex[inside]
        # Node-node candidate edges: bitangent and able to lie on a path within the bound.
        # A lone query filters the pairs inside its ellipse; once the graph is reused (a drag),
        # listing every bitangent pair once (~0.1 s at 200 obstacles) makes each query cheap.
        if self.queries > 1:
            self.warm()
        if self._pair_table is not None:
            a, b, length, lo, hi = self._pair_table
            ok = np.minimum(to_s[a] + to_g[b], to_s[b] + to_g[a]) + length <= bound
            lo, hi, length = lo[ok], hi[ok], length[ok]
        else:
            lo, hi, length = self._pairs_in_ellipse(inside, to_s, to_g, bound, budget)
        vis = self._node_pairs_visible(lo, hi, budget)
        na, nb, length = lo[vis], hi[vis], length[vis]
        # Start and goal edges: tangent at the node end only.
        start_ok = self._tangent(inside, np.repeat(s[None], len(rv), axis=0))
        goal_ok = self._tangent(inside, np.repeat(g[None], len(rv), axis=0))
        s_nodes = np.unique(self.node_of[inside[start_ok]])
        g_nodes = np.unique(self.node_of[inside[goal_ok]])
        s_nodes = s_nodes[self._endpoint_visible(s, s_nodes)]
        g_nodes = g_nodes[self._endpoint_visible(g, g_nodes)]
        if not len(s_nodes) or not len(g_nodes):
            return None
        # Local numbering: 0 = start, 1 = goal, then the nodes used.
        used = np.unique(np.concatenate([na, nb, s_nodes, g_nodes]))
        local = {int(k): i + 2 for i, k in enumerate(used.tolist())}
        lookup = np.vectorize(local.__getitem__, otypes=[np.int64])
        rows = [lookup(na), np.zeros(len(s_nodes), np.int64), lookup(g_nodes)]
        cols = [lookup(nb), lookup(s_nodes), np.ones(len(g_nodes), np.int64)]
        weights = [
            length,
            np.hypot(*(self.nodes[s_nodes] - s).T),
            np.hypot(*(self.nodes[g_nodes] - g).T),
        ]
        size = len(used) + 2
        weight = np.maximum(np.concatenate(weights), 1e-300)  # csgraph drops explicit zeros
        graph = coo_matrix((weight, (np.concatenate(rows), np.concatenate(cols))), shape=(size, size)).tocsr()
        dist, pred = dijkstra(graph, directed=False, indices=0, return_predecessors=True)
        if not np.isfinite(dist[1]):
            return None
        chain = []
        k = int(pred[1])
        while k > 0:
            chain.append(int(used[k - 2]))
            k = int(pred[k])
        chain.reverse()
        path = np.vstack([s, self.nodes[chain], g]) if chain else np.array([s, g])
        return float(np.hypot(*np.diff(path, axis=0).T).sum()), np.array(chain, dtype=np.int64), int(graph.nnz)


def visibility_plan(
    free_space: FreeSpace, start, goal, graph: VisibilityGraph | None = None, budget: Budget = UNLIMITED
) -> PlanResult:
    """Plan with the visibility graph (a fresh one unless a cached `graph` is passed)."""
    t0 = time.perf_counter()
    graph = graph or VisibilityGraph(free_space)
    result = graph.shortest_path(start, goal, budget)
    return PlanResult(result.found, result.path, time.perf_counter() - t0, result.stats, result.reason)
