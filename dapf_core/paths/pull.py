"""Pull-through: let a taut path change sides at the free space's necks only.

Pinch points and gaps narrower than the grid resolves may have been gone around by the
descent; the shortest way over the path's own segments and free segments to and between neck
waypoints (`geometry.necks.neck_waypoints`) takes them where that is shorter.
"""

from __future__ import annotations

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra
from scipy.spatial import cKDTree

from ..budget import UNLIMITED, Budget
from ..geometry.freespace import FreeSpace
from ..geometry.predicates import polyline_length

_PULL_TESTS = 2000  # vertex-neck (and neck-neck) segment tests at most per pull, the most promising first


def pull_through(
    path: np.ndarray, free_space: FreeSpace, necks: np.ndarray, link: float, budget: Budget = UNLIMITED,
) -> np.ndarray:
    """The shortest path[0] -> path[-1] over the path's segments, free segments from its
    vertices to neck waypoints and free segments (at most `link` long) between them.

    Only necks that can shorten the path are tried (|path[0] w| + |w path[-1]| below its length);
    a slit with length is crossed mouth to mouth by a link. Returns `path` when nothing is
    shorter; the result is free (every edge used was tested) and never longer.
    """
    path = np.asarray(path, dtype=float)
    necks = np.asarray(necks, dtype=float).reshape(-1, 2)
    length = polyline_length(path)
    if len(path) < 2 or not len(necks):
        return path
    s, g = path[0], path[-1]
    via = np.hypot(*(necks - s).T) + np.hypot(*(necks - g).T)
    order = np.argsort(via, kind="stable")
    order = order[via[order] < length * (1 - 1e-12)][: max(1, _PULL_TESTS // len(path))]  # the most promising
    w = necks[order]
    if not len(w):
        return path
    budget.check()
    n, m = len(path), len(w)
    pi, wk = (a.ravel() for a in np.meshgrid(np.arange(n), np.arange(m), indexing="ij"))
    seen = free_space.segments_free(path[pi], w[wk])
    pairs = cKDTree(w).query_pairs(link, output_type="ndarray").reshape(-1, 2)
    pairs = pairs[np.argsort(np.maximum(pairs[:, 0], pairs[:, 1]), kind="stable")][:_PULL_TESTS]  # promising first
    linked = free_space.segments_free(w[pairs[:, 0]], w[pairs[:, 1]]) if len(pairs) else np.zeros(0, bool)
    rows = [np.arange(n - 1), pi[seen], n + pairs[linked, 0]]
    cols = [np.arange(1, n), n + wk[seen], n + pairs[linked, 1]]
    xy = np.vstack([path, w])
    r, c = np.concatenate(rows), np.concatenate(cols)
    weight = np.maximum(np.hypot(*(xy[r] - xy[c]).T), 1e-300)  # csgraph drops explicit zeros
    graph = coo_matrix((weight, (r, c)), shape=(n + m, n + m)).tocsr()
    dist, pred = dijkstra(graph, directed=False, indices=0, return_predecessors=True)
    if not dist[n - 1] < length * (1 - 1e-12):
        return path
    walk = [n - 1]
    while walk[-1] != 0:
        walk.append(int(pred[walk[-1]]))
    return xy[walk[::-1]]
