"""Compiled segment and point tests over a uniform grid of the free region's boundary edges.

Each boundary edge is listed in every grid cell it may meet (a conservative walk with a small
pad), so a segment only meets the edges listed in the cells along it. The tests repeat
`FreeSpace`'s exact rules (proper crossings, vertices strictly inside the segment, segment
ends on vertices or inside edges, sector tests at vertices) with orientation signs behind
Shewchuk's float filter. Whatever the filter cannot decide, and every sector test at a pinch
point, answers UNSURE: the caller then runs the exact rational path on those segments only.
So an answer of FREE or BLOCKED is exact, never a rounding guess.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from .predicates import UNSURE_SIGN, orient_or_unsure

FREE, BLOCKED, UNSURE = 0, 1, 2
_MAX_SIDE = 2048  # cells per grid side at most


@dataclass(frozen=True, eq=False)
class EdgeGrid:
    """Boundary edges (edge e runs from vertex e to vertex next[e]) bucketed by grid cell."""

    vertices: np.ndarray  # (V, 2) float64
    next_index: np.ndarray  # (V,) int64
    prev_index: np.ndarray  # (V,) int64
    turn: np.ndarray  # (V,) int64: exact orient(prev, v, next) (+1 convex, -1 reflex for the free side)
    pinch: np.ndarray  # (V,) bool: several ring vertices at this point
    origin: np.ndarray  # (2,) lower-left corner of the grid
    cell: float  # cell side
    shape: tuple[int, int]  # (rows, columns)
    cell_start: np.ndarray  # (rows * columns + 1,) int64: CSR offsets into cell_edges
    cell_edges: np.ndarray  # int64 edge ids, cell by cell

    def segments(self, a: np.ndarray, b: np.ndarray, ends_free: bool = False) -> np.ndarray:
        """(M,) int8 FREE / BLOCKED / UNSURE for closed segments a[i] -> b[i].

        `ends_free`: the caller knows every end lies in the free region (skips those tests).
        """
        out = np.empty(len(a), dtype=np.int8)
        _segments_status(*self.arrays(), np.ascontiguousarray(a, dtype=np.float64),
                         np.ascontiguousarray(b, dtype=np.float64), bool(ends_free), out)
        return out

    def points(self, p: np.ndarray) -> np.ndarray:
        """(M,) int8 FREE / BLOCKED / UNSURE: is each point in the closed free region?"""
        out = np.empty(len(p), dtype=np.int8)
        _points_status(*self.arrays(), np.ascontiguousarray(p, dtype=np.float64), out)
        return out

    def arrays(self) -> tuple:
        """What the compiled tests take first: the edges, their rings and the grid (see segment_status)."""
        return (self.vertices, self.next_index, self.prev_index, self.turn, self.pinch, self.origin[0],
                self.origin[1], self.cell, self.shape[0], self.shape[1], self.cell_start, self.cell_edges)

    def scratch(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(stamp, mark, cells): the scratch one kernel passes to every `segment_status` call."""
        return (np.full(len(self.vertices), -1, dtype=np.int64), np.zeros(1, dtype=np.int64),
                scratch_cells(*self.shape))


def build_edge_grid(vertices: np.ndarray, next_index: np.ndarray, prev_index: np.ndarray, turn: np.ndarray,
                    pinch: np.ndarray) -> EdgeGrid:
    """Bucket the ring edges into about one cell per edge (at most _MAX_SIDE cells a side)."""
    vertices = np.ascontiguousarray(vertices, dtype=np.float64).reshape(-1, 2)
    n = len(vertices)
    lo = vertices.min(axis=0) if n else np.zeros(2)
    hi = vertices.max(axis=0) if n else np.ones(2)
    span = np.maximum(hi - lo, 1e-300)
    cell = max(math.sqrt(float(span[0] * span[1]) / max(n, 1)), float(span.max()) / _MAX_SIDE, 1e-300)
    shape = (min(_MAX_SIDE, int(span[1] // cell) + 1), min(_MAX_SIDE, int(span[0] // cell) + 1))
    nxt = np.ascontiguousarray(next_index, dtype=np.int64)
    counts = np.zeros(shape[0] * shape[1] + 1, dtype=np.int64)
    _bucket(vertices, nxt, lo[0], lo[1], cell, shape[0], shape[1], counts, np.zeros(0, np.int64), False)
    cell_start = np.concatenate([[0], np.cumsum(counts[:-1])]).astype(np.int64)
    cell_edges = np.zeros(int(cell_start[-1]), dtype=np.int64)
    fill = cell_start[:-1].copy()
    _bucket(vertices, nxt, lo[0], lo[1], cell, shape[0], shape[1], fill, cell_edges, True)
    return EdgeGrid(vertices, nxt, np.ascontiguousarray(prev_index, dtype=np.int64),
                    np.ascontiguousarray(turn, dtype=np.int64), np.ascontiguousarray(pinch, dtype=np.bool_),
                    np.asarray(lo, dtype=np.float64), float(cell), shape, cell_start, cell_edges)


@njit(cache=True, nogil=True)
def _pad(x0, y0, cell, ax, ay, bx, by):
    """Slack for rounding in cell arithmetic: a hair of a cell plus a relative epsilon."""
    return 1e-7 * cell + 1e-12 * (abs(x0) + abs(y0) + max(abs(ax), abs(ay), abs(bx), abs(by)))


@njit(cache=True, nogil=True)
def _column_rows(x0, y0, cell, rows, cols, ax, ay, bx, by, c, pad):
    """Rows (r0, r1) of column c that segment a-b may meet (padded); r0 > r1 when none."""
    cx0 = x0 + c * cell - pad
    cx1 = x0 + (c + 1) * cell + pad
    lx, hx = min(ax, bx), max(ax, bx)
    if c == 0:
        cx0 = -np.inf
    if c == cols - 1:
        cx1 = np.inf
    u0, u1 = max(cx0, lx), min(cx1, hx)
    if u0 > u1:
        return 1, 0
    if ax == bx:
        ylo, yhi = min(ay, by), max(ay, by)
    else:
        t0 = (u0 - ax) / (bx - ax)
        t1 = (u1 - ax) / (bx - ax)
        y_a = ay + t0 * (by - ay)
        y_b = ay + t1 * (by - ay)
        ylo, yhi = min(y_a, y_b), max(y_a, y_b)
        ylo = max(ylo, min(ay, by))
        yhi = min(yhi, max(ay, by))
    r0 = int(math.floor((ylo - pad - y0) / cell))
    r1 = int(math.floor((yhi + pad - y0) / cell))
    return max(r0, 0), min(r1, rows - 1)


@njit(cache=True, nogil=True)
def _column_range(x0, cell, cols, ax, bx, pad):
    c0 = int(math.floor((min(ax, bx) - pad - x0) / cell))
    c1 = int(math.floor((max(ax, bx) + pad - x0) / cell))
    return max(c0, 0), min(c1, cols - 1)


@njit(cache=True, nogil=True)
def cells_along(x0, y0, cell, rows, cols, ax, ay, bx, by, out):
    """The numbers r * cols + c of the cells segment a-b may meet (padded for rounding): written
    into `out`, or a larger array when `out` is too short; returns (the array, their count).
    The one walk over the edge grid's cells: bucketing edges and testing segments both use it."""
    pad = _pad(x0, y0, cell, ax, ay, bx, by)
    c0, c1 = _column_range(x0, cell, cols, ax, bx, pad)
    n = 0
    for c in range(c0, c1 + 1):
        r0, r1 = _column_rows(x0, y0, cell, rows, cols, ax, ay, bx, by, c, pad)
        n += max(0, r1 - r0 + 1)
    if n > len(out):  # a steep segment near column edges: every cell is listed once, at most rows * cols
        out = np.empty(n, dtype=np.int64)
    n = 0
    for c in range(c0, c1 + 1):
        r0, r1 = _column_rows(x0, y0, cell, rows, cols, ax, ay, bx, by, c, pad)
        for r in range(r0, r1 + 1):
            out[n] = r * cols + c
            n += 1
    return out, n


def scratch_cells(rows: int, cols: int) -> np.ndarray:
    """Scratch for `cells_along`, long enough for almost every segment (a longer one gets its own)."""
    return np.empty(4 * (rows + cols) + 16, dtype=np.int64)


@njit(cache=True, nogil=True)
def _bucket(verts, nxt, x0, y0, cell, rows, cols, cursor, out, write):
    """Count (write=False: cursor[cell] += 1) or list (write=True) each edge in the cells it may meet."""
    scratch = np.empty(4 * (rows + cols) + 16, dtype=np.int64)
    for e in range(len(verts)):
        cells, n = cells_along(x0, y0, cell, rows, cols, verts[e, 0], verts[e, 1], verts[nxt[e], 0], verts[nxt[e], 1],
                               scratch)
        for t in range(n):
            k = cells[t]
            if write:
                out[cursor[k]] = e
            cursor[k] += 1


@njit(cache=True, nogil=True)
def _strictly_between(px, py, ax, ay, bx, by):
    """For p collinear with segment ab: strictly inside it (not at an end)?"""
    if not (min(ax, bx) <= px <= max(ax, bx) and min(ay, by) <= py <= max(ay, by)):
        return False
    return not ((px == ax and py == ay) or (px == bx and py == by))


@njit(cache=True, nogil=True)
def _into_blocked(verts, nxt, prv, turn, vi, wx, wy):
    """Does the ray from vertex vi towards w start into the blocked side? 1 yes, 0 no, 2 unsure."""
    vx, vy = verts[vi, 0], verts[vi, 1]
    if wx == vx and wy == vy:
        return 0
    nx_, ny_ = verts[nxt[vi], 0], verts[nxt[vi], 1]
    px, py = verts[prv[vi], 0], verts[prv[vi], 1]
    o_vnw = orient_or_unsure(vx, vy, nx_, ny_, wx, wy)
    if o_vnw == UNSURE_SIGN:
        return UNSURE
    t = turn[vi]
    if t == 0:
        return 1 if o_vnw < 0 else 0
    o_vwp = orient_or_unsure(vx, vy, wx, wy, px, py)
    if o_vwp == UNSURE_SIGN:
        return UNSURE
    if t > 0:  # free angle < 180: blocked outside it
        return 0 if (o_vnw >= 0 and o_vwp >= 0) else 1
    # free angle > 180: blocked inside the wedge (o_vpw = -o_vwp, o_vwn = -o_vnw, exact signs)
    return 1 if (o_vwp < 0 and o_vnw < 0) else 0


@njit(cache=True, nogil=True)
def _sector(verts, nxt, prv, turn, pinch, vi, wx, wy):
    """A sector test's verdict for one pair: 1 blocked, 0 not, 2 unsure (pinch points always)."""
    hit = _into_blocked(verts, nxt, prv, turn, vi, wx, wy)
    if pinch[vi]:
        return UNSURE  # several rings there: decided over all of them by the exact path
    return hit


@njit(cache=True, nogil=True)
def _pair(verts, nxt, prv, turn, pinch, e, ax, ay, bx, by):
    """Does boundary edge e show segment a-b blocked? 1 yes, 0 no, 2 unsure (FreeSpace._blocked_pairs)."""
    px, py = verts[e, 0], verts[e, 1]
    qx, qy = verts[nxt[e], 0], verts[nxt[e], 1]
    o_abp = orient_or_unsure(ax, ay, bx, by, px, py)
    o_abq = orient_or_unsure(ax, ay, bx, by, qx, qy)
    if o_abp != UNSURE_SIGN and o_abp != 0 and o_abp == o_abq:
        return 0  # the edge lies strictly on one side of the segment's line
    o_pqa = orient_or_unsure(px, py, qx, qy, ax, ay)
    o_pqb = orient_or_unsure(px, py, qx, qy, bx, by)
    if o_pqa != UNSURE_SIGN and o_pqa != 0 and o_pqa == o_pqb:
        return 0  # the segment lies strictly on one side of the edge's line
    if o_abp == UNSURE_SIGN or o_abq == UNSURE_SIGN or o_pqa == UNSURE_SIGN or o_pqb == UNSURE_SIGN:
        return UNSURE
    if o_abp * o_abq < 0 and o_pqa * o_pqb < 0:
        return 1  # proper crossing
    unsure = False
    if o_abp == 0 and _strictly_between(px, py, ax, ay, bx, by):
        for k in range(2):  # p strictly inside the segment: both directions
            hit = _sector(verts, nxt, prv, turn, pinch, e, bx if k == 0 else ax, by if k == 0 else ay)
            if hit == 1:
                return 1
            unsure |= hit == UNSURE
    for k in range(2):
        ex, ey = (ax, ay) if k == 0 else (bx, by)
        ox, oy = (bx, by) if k == 0 else (ax, ay)
        o_end, o_other = (o_pqa, o_pqb) if k == 0 else (o_pqb, o_pqa)
        if ex == px and ey == py:  # the segment leaves p: through the free sector?
            hit = _sector(verts, nxt, prv, turn, pinch, e, ox, oy)
            if hit == 1:
                return 1
            unsure |= hit == UNSURE
        if o_end == 0 and o_other < 0 and _strictly_between(ex, ey, px, py, qx, qy):
            return 1  # an end strictly inside the edge, the other end on its blocked side
    return UNSURE if unsure else 0


@njit(cache=True, nogil=True)
def _point_status(verts, nxt, prv, turn, pinch, x0, y0, cell, rows, cols, cell_start, cell_edges, px, py, stamp, mark):
    """Closed free region membership of p by the parity of ring crossings of the ray to +x."""
    if len(verts) == 0:
        return BLOCKED
    c = min(max(int(math.floor((px - x0) / cell)), 0), cols - 1)
    r_lo = min(max(int(math.floor((py - _pad(x0, y0, cell, px, py, px, py) - y0) / cell)), 0), rows - 1)
    r_hi = min(max(int(math.floor((py + _pad(x0, y0, cell, px, py, px, py) - y0) / cell)), 0), rows - 1)
    crossings = 0
    for r in range(r_lo, r_hi + 1):
        for cc in range(c if c > 0 else 0, cols):
            k = r * cols + cc
            for m in range(cell_start[k], cell_start[k + 1]):
                e = cell_edges[m]
                if stamp[e] == mark:
                    continue
                stamp[e] = mark
                ax, ay = verts[e, 0], verts[e, 1]
                bx, by = verts[nxt[e], 0], verts[nxt[e], 1]
                if py < min(ay, by) or py > max(ay, by) or px > max(ax, bx):
                    continue
                o = orient_or_unsure(ax, ay, bx, by, px, py)
                if o == UNSURE_SIGN:
                    return UNSURE
                if o == 0 and min(ax, bx) <= px:
                    return FREE  # on the boundary (closed region)
                if (ay <= py < by and o > 0) or (by <= py < ay and o < 0):
                    crossings += 1
    # Edges wholly left of p's column were never listed: they cannot cross the ray to +x.
    return FREE if crossings % 2 == 1 else BLOCKED


@njit(cache=True, nogil=True)
def _points_status(verts, nxt, prv, turn, pinch, x0, y0, cell, rows, cols, cell_start, cell_edges, p, out):
    stamp = np.full(len(verts), -1, dtype=np.int64)
    for i in range(len(p)):
        out[i] = _point_status(verts, nxt, prv, turn, pinch, x0, y0, cell, rows, cols, cell_start, cell_edges,
                               p[i, 0], p[i, 1], stamp, i)


@njit(cache=True, nogil=True)
def _segments_status(verts, nxt, prv, turn, pinch, x0, y0, cell, rows, cols, cell_start, cell_edges, a, b, ends_free, out):
    stamp = np.full(len(verts), -1, dtype=np.int64)
    mark = np.zeros(1, dtype=np.int64)
    cells = np.empty(4 * (rows + cols) + 16, dtype=np.int64)  # scratch_cells (compiled callers size it here)
    for i in range(len(a)):
        out[i] = segment_status(verts, nxt, prv, turn, pinch, x0, y0, cell, rows, cols, cell_start, cell_edges,
                                a[i, 0], a[i, 1], b[i, 0], b[i, 1], ends_free, stamp, mark, cells)


@njit(cache=True, nogil=True)
def segment_status(verts, nxt, prv, turn, pinch, x0, y0, cell, rows, cols, cell_start, cell_edges, ax, ay, bx, by,
                   ends_free, stamp, mark, cells):
    """FREE / BLOCKED / UNSURE for one closed segment a-b (EdgeGrid.arrays() first, then the ends).

    `stamp` (one int64 per edge) and `mark` (an int64 counter array of one) dedupe edges seen
    in several cells; `cells` (int64, `scratch_cells`) is scratch for `cells_along`. Pass the same
    three to every call of one kernel (`scratch`).
    """
    status = FREE
    for k in range(0 if ends_free else 2):
        mark[0] += 1
        s = _point_status(verts, nxt, prv, turn, pinch, x0, y0, cell, rows, cols, cell_start, cell_edges,
                          ax if k == 0 else bx, ay if k == 0 else by, stamp, mark[0])
        if s == BLOCKED:
            return BLOCKED
        if s == UNSURE:
            status = UNSURE
    if (ax == bx and ay == by) or len(verts) == 0:
        return status
    mark[0] += 1
    here = mark[0]
    listed, count = cells_along(x0, y0, cell, rows, cols, ax, ay, bx, by, cells)
    for t in range(count):
        k = listed[t]
        for m in range(cell_start[k], cell_start[k + 1]):
            e = cell_edges[m]
            if stamp[e] == here:
                continue
            stamp[e] = here
            hit = _pair(verts, nxt, prv, turn, pinch, e, ax, ay, bx, by)
            if hit == 1:
                return BLOCKED
            if hit == UNSURE:
                status = UNSURE
    return status
