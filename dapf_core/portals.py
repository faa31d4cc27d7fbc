"""Necks of the free space as portals of the DAPF grid.

Where obstacles touch only at a corner the free space is one point wide (a pinch point); where
they, or an obstacle and the bounds, come closer than a few cells, it is narrower than any
chain of grid cells. The grid alone would then call the far side unreachable while the exact
free space (and the VG) pass. A portal joins the nearest free node on each side of such a neck
point m that sees m by a free segment; the descent may step across it (node -> m -> node, both
segments exactly free) like any neighbour move, and it merges the grid's component labels.
Portals are looked for only when the grid leaves start and goal apart.
"""

from __future__ import annotations

import numpy as np

from .freespace import FreeSpace

_REACHES = (2, 4, 8, 16)  # cells around the neck searched, widened until two sides are found
_PER_LABEL = 3  # nearest free nodes of each grid label tested for a free segment to the neck
_BATCH_CELLS = 400_000  # window cells gathered at a time over many necks (bounded memory)
NECK_CELLS = 3.0  # gaps narrower than this many cells are necks (wider ones hold a chain of free nodes)


def grid_portals(
    xs: np.ndarray, ys: np.ndarray, blocked: np.ndarray, labels: np.ndarray, free_space: FreeSpace,
    check=lambda: None,
) -> tuple[list[tuple[tuple[int, int], tuple[int, int], tuple[float, float]]], np.ndarray]:
    """Portals (node a, node b, neck point) across every neck joining different grid parts,
    and `labels` with the parts each portal joins merged into one label. `check` is called
    between batches (a time budget may stop the work there)."""
    portals: list = []
    if len(xs) < 2 or len(ys) < 2:
        return portals, labels
    points = free_space.neck_points(NECK_CELLS * max(xs[1] - xs[0], ys[1] - ys[0]))
    for k, nodes in _sides(points, xs, ys, blocked, labels, free_space, check).items():
        px, py = points[k].tolist()
        for a, b in zip(nodes[:-1], nodes[1:]):  # a chain joins every side seen
            portals.append((a, b, (px, py)))
    if not portals:
        return portals, labels
    return portals, _merged(labels, portals)


def _sides(points, xs, ys, blocked, labels, free_space, check) -> dict[int, list[tuple[int, int]]]:
    """Per neck with two sides or more: the nearest node of each grid label around it that sees
    it by a free segment, from the first reach that shows two such labels."""
    ny, nx = blocked.shape
    dx, dy = xs[1] - xs[0], ys[1] - ys[0]
    ci = np.clip(np.floor((points[:, 1] - ys[0]) / dy), 0, ny - 1).astype(np.int64)
    cj = np.clip(np.floor((points[:, 0] - xs[0]) / dx), 0, nx - 1).astype(np.int64)
    sides: dict[int, list[tuple[int, int]]] = {}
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
            neck, ni, nj = batch[row], ii[row, col], jj[row, col]
            lab = labels[ni, nj]
            dist = np.hypot(xs[nj] - points[neck, 0], ys[ni] - points[neck, 1])
            order = np.lexsort((dist, lab, neck))  # by neck, then label, nearest first
            neck, ni, nj, lab = neck[order], ni[order], nj[order], lab[order]
            # The nearest few of each label: a far side is not crowded out by many near nodes.
            first = _run_starts(neck, lab)
            group = np.cumsum(first) - 1
            rank = np.arange(len(neck)) - np.flatnonzero(first)[group]
            labels_seen = np.bincount(neck[first], minlength=len(points))
            keep = (rank < _PER_LABEL) & (labels_seen[neck] >= 2)
            neck, ni, nj, lab, group = neck[keep], ni[keep], nj[keep], lab[keep], group[keep]
            ok = free_space.segments_free(points[neck], np.column_stack([xs[nj], ys[ni]]))
            neck, ni, nj, group = neck[ok], ni[ok], nj[ok], group[ok]
            first = _run_starts(group)  # the nearest seeing node per (neck, label)
            found: dict[int, list[tuple[int, int]]] = {}
            for k, i, j in zip(neck[first].tolist(), ni[first].tolist(), nj[first].tolist()):
                found.setdefault(k, []).append((i, j))
            for k in batch.tolist():
                if len(found.get(k, ())) >= 2:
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


def _merged(labels: np.ndarray, portals) -> np.ndarray:
    """Labels with the two ends of every portal in one part (union-find over label values)."""
    parent: dict[int, int] = {}

    def find(v: int) -> int:
        parent.setdefault(v, v)
        while parent[v] != v:
            parent[v] = parent[parent[v]]
            v = parent[v]
        return v

    for a, b, _ in portals:
        parent[find(int(labels[a]))] = find(int(labels[b]))
    if not parent:
        return labels
    values = np.arange(int(labels.max()) + 1)
    values = np.array([find(int(v)) if int(v) in parent else int(v) for v in values])
    return values[labels]
