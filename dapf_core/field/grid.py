"""The DAPF grid: node coordinates on the bounds and the exact blocked mask.

A node is blocked when its closed cell footprint touches an obstacle, so every 8-neighbour
move between free nodes is collision-free by construction.
"""

from __future__ import annotations

import math

import numpy as np
import shapely

from ..geometry import hints
from ..geometry.freespace import FreeSpace
from ..scenarios.scenario import Scenario


def grid_spacing(xs: np.ndarray, ys: np.ndarray, default: float = 1.0) -> tuple[float, float]:
    """(dx, dy) of a grid's node coordinates (`default` along an axis with a single node)."""
    return (float(xs[1] - xs[0]) if len(xs) > 1 else default, float(ys[1] - ys[0]) if len(ys) > 1 else default)


Grid = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]  # xs, ys, blocked, component labels


def build_grid(scenario: Scenario, dh: float) -> tuple[np.ndarray, np.ndarray]:
    """Node coordinates: spacing at most dh, nodes on all four bounds."""
    x0, y0, x1, y1 = scenario.bounds
    nx = int(math.ceil((x1 - x0) / dh)) + 1
    ny = int(math.ceil((y1 - y0) / dh)) + 1
    return np.linspace(x0, x1, nx), np.linspace(y0, y1, ny)


def blocked_mask(free_space: FreeSpace, xs: np.ndarray, ys: np.ndarray) -> np.ndarray:
    """A node is blocked when its closed cell footprint touches an obstacle.

    Then every 8-neighbour move between free nodes stays inside two free footprints, so grid
    paths are collision-free by construction. Tested as: node inside the obstacles grown by
    the footprint (their exact Minkowski sum with the cell box, a hair larger). Convex parts are
    filled row by row from their grown interval on each grid row; other parts go through
    shapely in one vectorised call. The obstacles as given are the parts (the footprint touches
    their union exactly when it touches one of them), so overlapping convex ones, merged into a
    non-convex union, still take the fast path.
    """
    union = free_space.obstacles
    blocked = np.zeros((len(ys), len(xs)), dtype=bool)
    if union.is_empty:
        return blocked
    hx, hy = (d / 2 * (1 + 1e-9) for d in grid_spacing(xs, ys, default=0.0))
    fast = hints.box_test(union)  # a grid map answers from its cells
    if fast is not None:
        return np.asarray(fast(xs, ys, hx, hy), dtype=bool)
    given = list(free_space.pieces) if len(free_space.pieces) else list(getattr(union, "geoms", [union]))
    parts = [g for g in given if not g.is_empty]
    rings = [np.asarray(part.exterior.coords)[:-1] for part in parts]
    convex = _convex(rings) & (shapely.get_num_interior_rings(parts) == 0)
    other = [part for part, ok in zip(parts, convex) if not ok]
    convex_rings = [ring for ring, ok in zip(rings, convex) if ok]
    if convex_rings:
        _stamp_convex(blocked, xs, ys, convex_rings, hx, hy)
    if other:
        grown = minkowski_box(shapely.union_all(other) if len(other) > 1 else other[0], hx, hy)
        candidate = np.zeros_like(blocked)
        for x0, y0, x1, y1 in shapely.bounds(list(getattr(grown, "geoms", [grown]))):
            j0, j1 = np.searchsorted(xs, x0, "left"), np.searchsorted(xs, x1, "right")
            i0, i1 = np.searchsorted(ys, y0, "left"), np.searchsorted(ys, y1, "right")
            candidate[i0:i1, j0:j1] = True
        ii, jj = np.nonzero(candidate & ~blocked)
        shapely.prepare(grown)
        blocked[ii, jj] |= shapely.intersects_xy(grown, xs[jj], ys[ii])
    return blocked


def _convex(rings: list[np.ndarray]) -> np.ndarray:
    """(len(rings),) bool: does each closed ring (no repeated end point) turn one way only?"""
    p0, p1, sizes, first = ring_edges(rings)
    d = p1 - p0
    e = d[np.r_[np.arange(1, len(d)), 0]]  # the edge after each one, within its ring:
    e[first + sizes - 1] = d[first]  # a ring's last edge is followed by its first
    cross = d[:, 0] * e[:, 1] - d[:, 1] * e[:, 0]
    ring = np.repeat(np.arange(len(rings)), sizes)
    left = np.bincount(ring, cross < 0, minlength=len(rings)) == 0
    right = np.bincount(ring, cross > 0, minlength=len(rings)) == 0
    return left | right


def ring_edges(rings: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """All rings' edges in a row: (start points, end points, ring sizes, each ring's first edge)."""
    sizes = np.array([len(r) for r in rings])
    first = np.cumsum(sizes) - sizes
    p0 = np.concatenate(rings)
    nxt = np.arange(1, len(p0) + 1)
    nxt[first + sizes - 1] = first  # each ring's closing edge returns to its first vertex
    return p0, p0[nxt], sizes, first


def _stamp_convex(blocked: np.ndarray, xs: np.ndarray, ys: np.ndarray, rings: list[np.ndarray], hx: float, hy: float) -> None:
    """Mark the nodes whose box [-hx, hx] x [-hy, hy] meets one of the convex polygons `rings`.

    Scanlines, all parts and rows at once: on the row at height y the grown polygon spans
    [min xl - hx, max xr + hx], xl/xr the polygon's left/right ends over heights y - hy .. y + hy;
    for a convex polygon those extremes lie at the two heights or at its leftmost/rightmost
    vertex. Each row's span goes into a difference array; one cumulative sum fills them.
    """
    p0, p1, sizes, first = ring_edges(rings)
    ymin = np.minimum.reduceat(p0[:, 1], first)
    ymax = np.maximum.reduceat(p0[:, 1], first)
    left = first + np.array([np.argmin(r[:, 0]) for r in rings])
    right = first + np.array([np.argmax(r[:, 0]) for r in rings])
    i0, i1 = np.searchsorted(ys, ymin - hy, "left"), np.searchsorted(ys, ymax + hy, "right")
    rows = np.maximum(i1 - i0, 0)
    poly = np.repeat(np.arange(len(rings)), rows)
    if not len(poly):
        return
    row = i0[poly] + np.arange(len(poly)) - np.repeat(np.cumsum(rows) - rows, rows)
    y_lo = np.clip(ys[row] - hy, ymin[poly], ymax[poly])
    y_hi = np.clip(ys[row] + hy, ymin[poly], ymax[poly])
    xl, xr = np.full(len(poly), np.inf), np.full(len(poly), -np.inf)
    for m in range(int(sizes.max())):  # edge m of each ring (shorter rings repeat their last one)
        e = first[poly] + np.minimum(m, sizes[poly] - 1)
        ax, ay, bx, by = p0[e, 0], p0[e, 1], p1[e, 0], p1[e, 1]
        flat = ay == by
        slope = np.where(flat, 0.0, (bx - ax) / np.where(flat, 1.0, by - ay))
        for y in (y_lo, y_hi):
            spans = (np.minimum(ay, by) <= y) & (y <= np.maximum(ay, by))
            x = ax + (y - ay) * slope
            xl = np.where(spans, np.minimum(xl, np.where(flat, np.minimum(ax, bx), x)), xl)
            xr = np.where(spans, np.maximum(xr, np.where(flat, np.maximum(ax, bx), x)), xr)
    for vertex, pick, out in ((left, np.minimum, xl), (right, np.maximum, xr)):
        vx, vy = p0[vertex[poly], 0], p0[vertex[poly], 1]
        within = (y_lo <= vy) & (vy <= y_hi)
        out[within] = pick(out[within], vx[within])
    j0 = np.searchsorted(xs, xl - hx, "left")
    j1 = np.searchsorted(xs, xr + hx, "right")
    keep = j0 < j1
    width = len(xs) + 1
    size = len(ys) * width
    diff = np.bincount(row[keep] * width + j0[keep], minlength=size) - np.bincount(row[keep] * width + j1[keep], minlength=size)
    blocked |= np.cumsum(diff.reshape(len(ys), width), axis=1)[:, :-1] > 0


def minkowski_box(geometry, hx: float, hy: float):
    """Exact Minkowski sum of polygons with the box [-hx, hx] x [-hy, hy]."""
    rings = []
    for poly in getattr(geometry, "geoms", [geometry]):
        for ring in [poly.exterior, *poly.interiors]:
            rings.append(np.asarray(ring.coords))
    offsets = np.array([[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy]])
    hulls = []
    for coords in rings:
        seg = np.stack([coords[:-1], coords[1:]], axis=1)  # (m, 2, 2)
        pts = (seg[:, :, None, :] + offsets[None, None]).reshape(len(seg), 8, 2)
        hulls.append(shapely.convex_hull(shapely.multipoints(pts)))
    return shapely.unary_union([geometry, *np.concatenate(hulls)])


def make_grid(scenario: Scenario, free_space: FreeSpace, dh: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Node coordinates and blocked mask for spacing dh: (xs, ys, blocked)."""
    xs, ys = build_grid(scenario, dh)
    return xs, ys, blocked_mask(free_space, xs, ys)
