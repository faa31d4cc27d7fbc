"""Seeded grid maps in Moving AI's benchmark families, and `.scen` queries with their optimum.

Families: `maze-<w>` (a perfect maze whose corridors and walls are w cells wide), `room-<r>`
(rooms r cells across, one-cell walls, doors between neighbours), `random-<p>` (each cell
blocked with probability p percent) and `street` (city blocks between streets of varied
width). The published optimum of a query is its shortest 8-connected path (diagonal sqrt 2, no
corner cutting: a diagonal step needs both cells beside it free), as in Moving AI's files.
"""

from __future__ import annotations

import math

import numpy as np
from scipy import sparse
from scipy.sparse.csgraph import connected_components, dijkstra

from .grid import OccupancyGrid
from .movingai import Query

FAMILIES = ("maze-1", "maze-8", "maze-32", "room-8", "room-16", "room-32", "room-64",
            "random-10", "random-20", "random-30", "random-40", "street")


def family_grid(family: str, size: int = 512, seed: int = 0) -> OccupancyGrid:
    """A size x size grid of `family` (see the module docstring), the same for the same seed."""
    rng = np.random.default_rng(seed)
    kind, _, arg = family.partition("-")
    if kind == "maze":
        occ = _maze(size, int(arg), rng)
    elif kind == "room":
        occ = _rooms(size, int(arg), rng)
    elif kind == "random":
        occ = rng.random((size, size)) < int(arg) / 100.0
    elif kind == "street":
        occ = _streets(size, rng)
    else:
        raise ValueError(f"family: unknown {family!r} (known: {', '.join(FAMILIES)})")
    return OccupancyGrid(occ, 1.0, (0.0, 0.0), 0.0, f"{family}-{size}-{seed}")


def _maze(size: int, w: int, rng) -> np.ndarray:
    n = max(1, (size // w - 1) // 2)  # maze cells per side; cell k spans blocks 2k+1
    blocks = np.ones((2 * n + 1, 2 * n + 1), bool)
    seen = np.zeros((n, n), bool)
    stack = [(0, 0)]
    seen[0, 0] = True
    blocks[1, 1] = False
    while stack:
        x, y = stack[-1]
        options = [(x + dx, y + dy) for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1))
                   if 0 <= x + dx < n and 0 <= y + dy < n and not seen[y + dy, x + dx]]
        if not options:
            stack.pop()
            continue
        nx, ny = options[rng.integers(len(options))]
        seen[ny, nx] = True
        blocks[2 * ny + 1, 2 * nx + 1] = False
        blocks[y + ny + 1, x + nx + 1] = False
        stack.append((nx, ny))
    occ = np.ones((size, size), bool)
    grown = np.kron(blocks, np.ones((w, w), bool))[:size, :size]
    occ[:grown.shape[0], :grown.shape[1]] = grown
    return occ


def _rooms(size: int, r: int, rng) -> np.ndarray:
    occ = np.zeros((size, size), bool)
    occ[::r, :] = True
    occ[:, ::r] = True
    n = (size + r - 1) // r
    for k in range(1, n):  # a door in most wall pieces between neighbouring rooms
        for m in range(n):
            lo, hi = m * r + 1, min((m + 1) * r, size)
            if hi - lo < 1:
                continue
            for vertical in (True, False):
                if rng.random() < 0.75:
                    door = int(rng.integers(lo, hi))
                    width = max(1, min(hi - door, r // 4))
                    if vertical:
                        occ[door:door + width, k * r] = False
                    else:
                        occ[k * r, door:door + width] = False
    return occ


def _streets(size: int, rng) -> np.ndarray:
    occ = np.zeros((size, size), bool)
    cuts = []
    for _axis in range(2):
        lines, pos = [], 0
        while pos < size:
            street = int(rng.integers(2, 9))
            block = int(rng.integers(12, 48))
            lines.append((pos + street, min(pos + street + block, size)))
            pos += street + block
        cuts.append(lines)
    for y0, y1 in cuts[0]:
        for x0, x1 in cuts[1]:
            if rng.random() < 0.9:  # a city block, sometimes split by an alley
                occ[y0:y1, x0:x1] = True
                if rng.random() < 0.4 and x1 - x0 > 8:
                    mid = int(rng.integers(x0 + 3, x1 - 3))
                    occ[y0:y1, mid:mid + 1] = False
    return occ


def octile_graph(occ: np.ndarray) -> sparse.csr_matrix:
    """The 8-connected graph of the free cells (node j * W + i), diagonals only between free
    cells whose two shared neighbours are free (no corner cutting)."""
    h, w = occ.shape
    free = ~np.asarray(occ, bool)
    idx = np.arange(h * w).reshape(h, w)
    rows, cols, weights = [], [], []
    for dx, dy, cost in ((1, 0, 1.0), (0, 1, 1.0), (1, 1, math.sqrt(2)), (-1, 1, math.sqrt(2))):
        ys, ye = 0, h - dy
        xs, xe = max(0, -dx), w - max(0, dx)
        a = free[ys:ye, xs:xe] & free[ys + dy:ye + dy, xs + dx:xe + dx]
        if dx and dy:
            a &= free[ys:ye, xs + dx:xe + dx] & free[ys + dy:ye + dy, xs:xe]
        rows.append(idx[ys:ye, xs:xe][a])
        cols.append(idx[ys + dy:ye + dy, xs + dx:xe + dx][a])
        weights.append(np.full(int(a.sum()), cost))
    r, c, wt = np.concatenate(rows), np.concatenate(cols), np.concatenate(weights)
    return sparse.csr_matrix((wt, (r, c)), shape=(h * w, h * w))


def make_queries(grid: OccupancyGrid, count: int, map_name: str, seed: int = 0) -> list[Query]:
    """`count` queries between random free cells joined by an 8-connected path, with their
    optimum; bucket = floor(optimum / 4) as in Moving AI's files."""
    rng = np.random.default_rng(seed)
    occ = np.asarray(grid.occupied, bool)
    h, w = occ.shape
    graph = octile_graph(occ)
    _, comp = connected_components(graph, directed=False)
    free = np.flatnonzero(~occ.ravel())
    out: list[Query] = []
    tries = 0
    while len(out) < count and tries < 50 * count:
        tries += 1
        s, g = rng.choice(free, 2)
        if s == g or comp[s] != comp[g]:
            continue
        dist = float(dijkstra(graph, directed=False, indices=int(s))[g])
        out.append(Query(int(dist // 4), map_name, w, h, (int(s % w), int(s // w)), (int(g % w), int(g // w)), dist))
    return out
