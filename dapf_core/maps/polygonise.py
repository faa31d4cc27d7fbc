"""Exact polygonisation of an occupancy grid: simple polygons whose union is the occupied cells.

Cell (i, j) (column i, row j) is the unit square [i, i+1] x [j, j+1]. The boundary between
occupied and free cells is traced into rings on grid lines (occupied on the left, so outer
rings run counter-clockwise). Cells touching only at a corner stay separate polygons (a pinch
point of the free space). A 4-connected piece whose boundary is not one simple ring (it
encloses a free pocket, or touches itself at a corner) is cut along vertical grid lines through
every such pocket and corner, and the strips are traced again: the pieces share edges on the
cuts, which the free space merges, so the union stays exact and the pocket stays free.
`check_polygons` proves the result: every ring simple and the winding number of every cell
equal to its occupancy.
"""

from __future__ import annotations

import numpy as np
import shapely
from numba import njit
from scipy import ndimage

# direction d: 0 +x (east), 1 +y (north), 2 -x (west), 3 -y (south)
_DX = np.array([1, 0, -1, 0], np.int64)
_DY = np.array([0, 1, 0, -1], np.int64)


@njit(cache=True, nogil=True)
def _cell(lab, i, j):
    if i < 0 or j < 0 or j >= lab.shape[0] or i >= lab.shape[1]:
        return 0
    return lab[j, i]


@njit(cache=True, nogil=True)
def _sides(x, y, d):
    """(left cell, right cell) as (i, j, i, j) of the unit edge leaving vertex (x, y) in direction d."""
    if d == 0:
        return x, y, x, y - 1
    if d == 1:
        return x - 1, y, x, y
    if d == 2:
        return x - 1, y - 1, x - 1, y
    return x, y - 1, x - 1, y - 1


@njit(cache=True, nogil=True)
def _is_boundary(lab, x, y, d):
    li, lj, ri, rj = _sides(x, y, d)
    left = _cell(lab, li, lj)
    return left != 0 and _cell(lab, ri, rj) != left


@njit(cache=True, nogil=True)
def _trace(occ, dx, dy):
    """Every boundary ring of the pieces of `occ` (int32[H, W], 0 free, else the cell's piece):
    (vertices (N, 2) int64 at the turns, ring start offsets (R + 1,)). At a corner where two
    cells of a piece meet diagonally the ring turns left, keeping each cell's 4-connected part
    on its own ring."""
    h, w = occ.shape
    seen = np.zeros((4, h + 1, w + 1), np.bool_)
    out = np.empty((16, 2), np.int64)
    n = 0
    starts = [0]
    for y0 in range(h + 1):
        for x0 in range(w + 1):
            for d0 in range(4):
                if seen[d0, y0, x0] or not _is_boundary(occ, x0, y0, d0):
                    continue
                x, y, d = x0, y0, d0
                while True:
                    seen[d, y, x] = True
                    x += dx[d]
                    y += dy[d]
                    nd = -1
                    for turn in (1, 0, 3):  # left, straight, right
                        c = (d + turn) % 4
                        if _is_boundary(occ, x, y, c):
                            nd = c
                            break
                    if nd != d:
                        if n == out.shape[0]:
                            grown = np.empty((2 * n, 2), np.int64)
                            grown[:n] = out[:n]
                            out = grown
                        out[n, 0] = x
                        out[n, 1] = y
                        n += 1
                    d = nd
                    if x == x0 and y == y0 and d == d0:
                        break
                starts.append(n)
    return out[:n].copy(), np.array(starts, np.int64)


def trace_rings(pieces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The boundary rings of a grid of pieces (row j, column i; 0 free, else a piece id; a bool
    grid is one piece): (integer vertices (N, 2), ring start offsets (R + 1,)); ring k is
    vertices[starts[k]:starts[k + 1]], with its piece on the left (counter-clockwise outside)."""
    return _trace(np.ascontiguousarray(pieces, dtype=np.int32), _DX, _DY)


def _ring_index(starts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(ring id per vertex, index of the next vertex on its ring)."""
    lengths = np.diff(starts)
    ring = np.repeat(np.arange(len(lengths)), lengths)
    nxt = np.arange(starts[-1]) + 1
    nxt[starts[1:] - 1] = starts[:-1]
    return ring, nxt


def signed_areas2(verts: np.ndarray, starts: np.ndarray) -> np.ndarray:
    """Twice each ring's signed area (positive: counter-clockwise)."""
    if len(verts) == 0:
        return np.zeros(0, np.int64)
    _, nxt = _ring_index(starts)
    x, y = verts[:, 0], verts[:, 1]
    return np.add.reduceat(x * y[nxt] - x[nxt] * y, starts[:-1])


def _stab(intervals: list[tuple[int, int]]) -> list[int]:
    """Fewest columns c meeting every closed interval [a, b] (greedy by right end): a cut at c
    puts columns < c and >= c in different pieces."""
    cuts: list[int] = []
    for a, b in sorted(intervals, key=lambda ab: ab[1]):
        if not cuts or cuts[-1] < a:
            cuts.append(b)
    return cuts


def polygonise(occ: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Simple counter-clockwise integer rings whose union is exactly the occupied cells of `occ`
    (bool[H, W], row j covering y in [j, j+1]), as (vertices (N, 2), starts (R + 1,)); pieces
    may share edges, never overlap."""
    verts, starts, _ = polygonise_components(occ)
    return verts, starts


def polygonise_components(occ: np.ndarray, max_rounds: int = 64) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """`polygonise`, with the 4-connected component (1, 2, ...) each ring is a piece of.

    Each round traces every piece (first: the 4-connected components) and cuts the pieces
    whose boundary is not simple rings around them alone (a pocket: a clockwise ring; a corner
    where the piece touches itself) along the fewest vertical grid lines through all of them;
    a cut never makes a new pocket, and each round narrows what it cuts, so it ends.
    """
    pieces, count = ndimage.label(np.asarray(occ, dtype=bool))
    pieces = pieces.astype(np.int32)
    component = np.arange(count + 1)  # piece id -> its component
    for _ in range(max_rounds):
        verts, starts = trace_rings(pieces)
        problems, owner = _problems(pieces, verts, starts)
        if not problems:
            return verts, starts, component[owner]
        labs = np.array(sorted(problems), np.int64)
        cuts = [np.array(_stab(problems[int(lab)]), np.int64) for lab in labs]
        sizes = np.array([len(c) for c in cuts], np.int64)
        base = count + 1 + np.concatenate([[0], np.cumsum(sizes + 1)[:-1]])  # the first new id per cut piece
        wide = pieces.shape[1] + 2
        keys = np.concatenate([r * wide + c for r, c in enumerate(cuts)])  # sorted: by piece, then column
        first_key = np.concatenate([[0], np.cumsum(sizes)[:-1]])
        rank = np.full(count + 1, -1, np.int64)
        rank[labs] = np.arange(len(labs))
        jj, ii = np.nonzero(rank[pieces] >= 0)
        r = rank[pieces[jj, ii]]
        strip = np.searchsorted(keys, r * wide + ii, side="right") - first_key[r]  # cuts at or left of the cell
        pieces[jj, ii] = (base[r] + strip).astype(np.int32)
        component = np.concatenate([component, np.repeat(component[labs], sizes + 1)])
        count = int(base[-1] + sizes[-1])
    raise RuntimeError(f"polygonise: pieces still not simple after {max_rounds} rounds")


def ring_owner(pieces: np.ndarray, verts: np.ndarray, starts: np.ndarray) -> np.ndarray:
    """The piece each ring bounds: the cell left of the last unit edge into its first vertex."""
    last, first = verts[starts[1:] - 1], verts[starts[:-1]]
    step = np.sign(first - last)
    sx, sy = (first - step).T
    li = np.where((step[:, 1] > 0) | (step[:, 0] < 0), sx - 1, sx)
    lj = np.where((step[:, 0] < 0) | (step[:, 1] < 0), sy - 1, sy)
    return pieces[lj, li]


def _problems(pieces: np.ndarray, verts: np.ndarray, starts: np.ndarray) -> tuple[dict[int, list[tuple[int, int]]], np.ndarray]:
    """(per piece whose rings are not simple outer rings: the column intervals a cut must
    meet; the piece of each ring)."""
    if len(verts) == 0:
        return {}, np.zeros(0, np.int64)
    ring, _ = _ring_index(starts)
    owner = ring_owner(pieces, verts, starts)
    areas = signed_areas2(verts, starts)
    problems: dict[int, list[tuple[int, int]]] = {}
    xmin = np.minimum.reduceat(verts[:, 0], starts[:-1])
    xmax = np.maximum.reduceat(verts[:, 0], starts[:-1])
    for k in np.flatnonzero(areas < 0):  # a pocket enclosed by its piece: cut through it
        problems.setdefault(int(owner[k]), []).append((int(xmin[k]), int(xmax[k]) - 1))
    order = np.lexsort((verts[:, 1], verts[:, 0], ring))
    same = np.all(verts[order[1:]] == verts[order[:-1]], axis=1) & (ring[order[1:]] == ring[order[:-1]])
    for v in order[1:][same]:  # a corner where a piece touches itself
        problems.setdefault(int(owner[ring[v]]), []).append((int(verts[v, 0]), int(verts[v, 0])))
    return problems, owner


def rings_to_polygons(verts: np.ndarray, starts: np.ndarray) -> np.ndarray:
    """The rings as an array of shapely polygons, built in one vectorised call."""
    ring, _ = _ring_index(starts)
    return shapely.polygons(shapely.linearrings(np.asarray(verts, float), indices=ring))


class PolygonError(ValueError):
    """The polygons do not reproduce the grid exactly (`problem` says where)."""


def check_polygons(verts: np.ndarray, starts: np.ndarray, occ: np.ndarray) -> None:
    """Raise PolygonError unless every ring is simple and each cell is covered exactly as often
    as it is occupied (0 or 1 times): the union equals the occupied cells and nothing overlaps."""
    occ = np.asarray(occ, dtype=bool)
    h, w = occ.shape
    verts = np.asarray(verts, np.int64)
    if len(verts):
        if verts.min() < 0 or verts[:, 0].max() > w or verts[:, 1].max() > h:
            raise PolygonError("a polygon leaves the grid")
        polys = rings_to_polygons(verts, starts)
        bad = np.flatnonzero(~shapely.is_valid(polys))
        if len(bad):
            raise PolygonError(f"polygon {bad[0]} is not simple ({shapely.is_valid_reason(polys[bad[0]])})")
    diff = np.zeros((h + 1, w + 2), np.int64)
    if len(verts):
        ring, nxt = _ring_index(starts)
        sign = np.where(signed_areas2(verts, starts) > 0, 1, -1)[ring]
        a, b = verts, verts[nxt]
        vertical = a[:, 0] == b[:, 0]
        if not np.all(vertical | (a[:, 1] == b[:, 1])):
            raise PolygonError("a polygon has an edge off the grid lines")
        x, y0, y1 = a[vertical, 0], a[vertical, 1], b[vertical, 1]
        up = np.where(y1 > y0, 1, -1) * sign[vertical]  # counter-clockwise: the right-hand side goes up
        np.add.at(diff, (np.minimum(y0, y1), x), up)
        np.add.at(diff, (np.maximum(y0, y1), x), -up)
    per_line = np.cumsum(diff, axis=0)[:h]  # (h, w + 2): net upward edges on line x crossing row j
    winding = np.cumsum(per_line[:, ::-1], axis=1)[:, ::-1][:, 1:w + 1]  # edges right of cell i
    wrong = np.argwhere(winding != occ.astype(np.int64))
    if len(wrong):
        j, i = wrong[0]
        raise PolygonError(f"cell ({i}, {j}) is covered {winding[j, i]} times but is "
                           f"{'occupied' if occ[j, i] else 'free'} ({len(wrong)} cells wrong)")
