"""Passages of the DAPF grid through necks the grid does not resolve.

Where obstacles touch only at a corner the free space is one point wide (a pinch point); where
they, or an obstacle and the bounds, come closer than a few cells, or a corridor is narrower
than a cell along its whole length, no chain of free grid nodes fits through, so the grid alone
would call the far side unreachable while the exact free space (and the VG) pass. A passage
(node a, node b, via) joins two free nodes by the polyline a -> via... -> b, every segment of
it proved free by the exact segment test; the descent may step across it like any neighbour
move (the raw path then holds the via points), and it merges the grid's component labels.

Two kinds, both chosen from the free space's geometry:

- neck portals (`grid_portals`, per grid): at every neck point (a pinch, or the midpoint of a
  vertex's crossing segment to the nearest edge across a gap narrower than NECK_CELLS cells),
  the nearest node of each grid part around it that sees it by a free segment; via = the neck
  point. They cost nothing per query and let the descent take short necks.
- route passages (`route_passages`, per query, when start and goal are still apart): the exact
  shortest free path (a visibility-graph route) from start to goal, with each of its vertices
  joined to the nearest node of each grid part that sees it; consecutive joined vertices in
  different parts are linked by the route's piece between them. This follows any neck the
  free space has (long straight slits, ulp-wide gaps, bent corridors narrower than a cell),
  so the grid with its passages joins start and goal exactly when the free space does.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from ..geometry.freespace import FreeSpace
from .grid import grid_spacing

Node = tuple[int, int]
Passage = tuple[Node, Node, tuple[tuple[float, float], ...]]  # node a, node b, via points a -> b

_REACHES = (2, 4, 8, 16)  # cells around a point searched, widened until enough sides are found
_PER_LABEL = 3  # nearest free nodes of each grid label tested for a free segment to the point
_BATCH_CELLS = 400_000  # window cells gathered at a time over many points (bounded memory)
NECK_CELLS = 3.0  # gaps narrower than this many cells are necks (wider ones hold a chain of free nodes)


def grid_portals(
    xs: np.ndarray, ys: np.ndarray, blocked: np.ndarray, labels: np.ndarray, free_space: FreeSpace,
    check: Callable[[], None] = lambda: None,
) -> tuple[list[Passage], np.ndarray]:
    """Passages across every neck point, joining the nearest node on each side of it that sees
    it (sides of its crossing line), and `labels` with the parts they join merged. Necks
    between nodes of one grid part are passages too: the descent may take a short way through.
    `check` is called between batches (a time budget may stop the work there)."""
    portals: list[Passage] = []
    if len(xs) < 2 or len(ys) < 2:
        return portals, labels
    points, line = free_space.necks(NECK_CELLS * max(grid_spacing(xs, ys)), check)

    def side(k: np.ndarray, ni: np.ndarray, nj: np.ndarray) -> np.ndarray:
        rx, ry = xs[nj] - points[k, 0], ys[ni] - points[k, 1]
        return (line[k, 0] * ry - line[k, 1] * rx > 0).astype(np.int64)

    for k, nodes in nearest_seeing_nodes(points, xs, ys, blocked, side, free_space, check, min_keys=2).items():
        portals.append((nodes[0], nodes[1], (tuple(points[k].tolist()),)))  # type: ignore[arg-type]
    return portals, merged_labels(labels, portals)


def route_passages(
    xs: np.ndarray, ys: np.ndarray, blocked: np.ndarray, labels: np.ndarray, free_space: FreeSpace,
    route: np.ndarray, ends: tuple[Node | None, Node | None], check: Callable[[], None] = lambda: None,
) -> tuple[list[Passage], np.ndarray, tuple[Node | None, Node | None], tuple[np.ndarray, np.ndarray]]:
    """Passages along a free polyline `route` (start .. goal) between the grid parts it visits.

    `ends` are the start's and goal's attached nodes (None where none sees them). Returns the
    passages, the merged labels, the end nodes (an end with none gets the node seen from the
    first route vertex that has one) and the lead-in/lead-out points (route vertices between
    the start and its node, between the goal's node and the goal; empty when attached).
    Without any node seen from the route, the end nodes stay None.
    """
    route = np.asarray(route, dtype=float).reshape(-1, 2)
    def label(k: np.ndarray, ni: np.ndarray, nj: np.ndarray) -> np.ndarray:
        return labels[ni, nj]

    seen = nearest_seeing_nodes(route, xs, ys, blocked, label, free_space, check, min_keys=1) if len(xs) > 1 and len(ys) > 1 else {}
    start, goal = ends
    joined: dict[int, list[Node]] = {k: list(v) for k, v in seen.items()}
    if start is not None:
        joined.setdefault(0, []).insert(0, start)
    if goal is not None:
        joined.setdefault(len(route) - 1, []).insert(0, goal)
    order = sorted(joined)
    empty = np.zeros((0, 2))
    if not order:
        return [], labels, (start, goal), (empty, empty)
    passages: list[Passage] = []
    for k in order:  # a vertex seen from several parts joins them
        nodes = joined[k]
        for a, b in zip(nodes[:-1], nodes[1:]):
            if labels[a] != labels[b]:
                passages.append((a, b, (tuple(route[k].tolist()),)))  # type: ignore[arg-type]
    for k0, k1 in zip(order[:-1], order[1:]):  # consecutive joined vertices: the route between
        a, b = joined[k0][0], joined[k1][0]
        if labels[a] != labels[b]:
            passages.append((a, b, tuple(tuple(p) for p in route[k0 : k1 + 1].tolist())))  # type: ignore[misc]
    lead_in = route[1 : order[0] + 1] if start is None else empty
    lead_out = route[order[-1] : len(route) - 1] if goal is None else empty
    start = joined[order[0]][0] if start is None else start
    goal = joined[order[-1]][0] if goal is None else goal
    return passages, merged_labels(labels, passages), (start, goal), (lead_in, lead_out)


def nearest_seeing_nodes(points, xs, ys, blocked, key, free_space, check, min_keys: int) -> dict[int, list[Node]]:
    """Per point seen from at least `min_keys` kinds of node (`key(point, i, j)`: a grid label,
    or a side of a neck): the nearest node of each kind around it that sees it by a free
    segment, from the first reach that shows that many."""
    ny, nx = blocked.shape
    dx, dy = grid_spacing(xs, ys)
    ci = np.clip(np.floor((points[:, 1] - ys[0]) / dy), 0, ny - 1).astype(np.int64)
    cj = np.clip(np.floor((points[:, 0] - xs[0]) / dx), 0, nx - 1).astype(np.int64)
    sides: dict[int, list[Node]] = {}
    todo = np.arange(len(points))
    for reach in _REACHES:
        offsets = np.arange(-reach, reach + 2)
        di, dj = (o.ravel() for o in np.meshgrid(offsets, offsets, indexing="ij"))
        unresolved = []
        per_batch = max(1, _BATCH_CELLS // len(di))
        for b0 in range(0, len(todo), per_batch):
            check()
            batch = todo[b0:b0 + per_batch]
            ii, jj = ci[batch, None] + di, cj[batch, None] + dj
            inside = (ii >= 0) & (ii < ny) & (jj >= 0) & (jj < nx)
            ii, jj = np.clip(ii, 0, ny - 1), np.clip(jj, 0, nx - 1)
            row, col = np.nonzero(inside & ~blocked[ii, jj])
            point, ni, nj = batch[row], ii[row, col], jj[row, col]
            lab = key(point, ni, nj)
            dist = np.hypot(xs[nj] - points[point, 0], ys[ni] - points[point, 1])
            order = np.lexsort((dist, lab, point))  # by point, then label, nearest first
            point, ni, nj, lab = point[order], ni[order], nj[order], lab[order]
            # The nearest few of each kind: a far side is not crowded out by many near nodes.
            first = _run_starts(point, lab)
            group = np.cumsum(first) - 1
            rank = np.arange(len(point)) - np.flatnonzero(first)[group]
            labels_seen = np.bincount(point[first], minlength=len(points))
            keep = (rank < _PER_LABEL) & (labels_seen[point] >= min_keys)
            point, ni, nj, lab, group = point[keep], ni[keep], nj[keep], lab[keep], group[keep]
            ok = free_space.segments_free(points[point], np.column_stack([xs[nj], ys[ni]]))
            point, ni, nj, group = point[ok], ni[ok], nj[ok], group[ok]
            first = _run_starts(group)  # the nearest seeing node per (point, kind)
            found: dict[int, list[Node]] = {}
            for k, i, j in zip(point[first].tolist(), ni[first].tolist(), nj[first].tolist()):
                found.setdefault(k, []).append((i, j))
            for k in batch.tolist():
                if len(found.get(k, ())) >= min_keys:
                    sides[k] = found[k]
                else:
                    unresolved.append(k)
        todo = np.array(unresolved, dtype=np.int64)
        if not len(todo):
            break
    return sides


def _run_starts(*keys: np.ndarray) -> np.ndarray:
    """(n,) bool: where a run of equal keys begins in sorted arrays (empty for empty input)."""
    if not len(keys[0]):
        return np.zeros(0, bool)
    change = np.zeros(len(keys[0]) - 1, bool)
    for key in keys:
        change |= key[1:] != key[:-1]
    return np.r_[True, change]


def merged_labels(labels: np.ndarray, passages: list[Passage]) -> np.ndarray:
    """Labels with the two ends of every passage in one part (connected components of the
    graph whose vertices are label values and whose edges are the passages)."""
    if not passages:
        return labels
    a = np.array([labels[p[0]] for p in passages], dtype=np.int64)
    b = np.array([labels[p[1]] for p in passages], dtype=np.int64)
    size = int(labels.max()) + 1
    graph = coo_matrix((np.ones(len(a)), (a, b)), shape=(size, size))
    _, component = connected_components(graph, directed=False)
    return component[labels]
