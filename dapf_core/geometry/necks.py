"""Necks: the places where the free space narrows below a width (pinch points and gaps).

The narrowest place of a gap between two polygons is always at a vertex of one of them, so a
neck is found as a ring vertex and the nearest point of a ring edge near it. The field's
spacing (`narrowest_gap`), the grid's portals and pull-through all start from here.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np
import shapely
from scipy.spatial import cKDTree

if TYPE_CHECKING:
    from .freespace import FreeSpace

NOTCH_RATIO = 2.5  # a gap whose two sides are closer than this many widths apart along their ring is a notch
_BATCH_VERTICES = 20_000  # ring vertices looked at between two calls of `check`


def necks(fs: FreeSpace, width: float, check: Callable[[], None] = lambda: None) -> tuple[np.ndarray, np.ndarray]:
    """((K, 2) points, (K, 2) directions across) of every gap narrower than `width`: the
    pinch points, and the midpoint between a ring vertex and the nearest point of a ring
    edge near it (the narrowest place of a gap between polygons is always at a vertex of
    one of them). The direction is the neck's crossing line (from one obstacle to the other;
    at a pinch, a line between its free sectors): the two mouths lie on either side of it.
    `check` is called between batches of vertices (a time budget may stop the work there)."""
    verts = fs.vertices
    if len(verts) == 0:
        return np.zeros((0, 2)), np.zeros((0, 2))
    ring_positions = _ring_positions(fs)
    found = []
    for first in range(0, len(verts), _BATCH_VERTICES):
        check()
        found.append(_gap_necks(fs, np.arange(first, min(first + _BATCH_VERTICES, len(verts))), width, ring_positions))
    points = np.concatenate([fs.pinch_points, *(f[0] for f in found)])
    across = np.concatenate([pinch_across(fs), *(f[1] for f in found)])
    if not len(points):
        return points, across
    # Near-duplicates (the same gap seen from both sides) are one neck.
    _, first_seen = np.unique(np.round(points / max(width / 4, 1e-12)), axis=0, return_index=True)
    first_seen = np.sort(first_seen)
    return points[first_seen], across[first_seen]


def _gap_necks(fs: FreeSpace, which: np.ndarray, width: float,
               ring_positions: tuple[np.ndarray, np.ndarray, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """The necks narrower than `width` at the ring vertices `which` (`necks` without the pinch
    points and the duplicates): (points, directions across)."""
    verts, nxt = fs.vertices, fs.next_index
    vi, ei = fs.edge_tree.query(shapely.points(verts[which]), predicate="dwithin", distance=width)
    vi = which[vi]
    keep = (ei != vi) & (nxt[ei] != vi)  # not the vertex's own edges
    vi, ei = vi[keep], ei[keep]
    v, a, b = verts[vi], verts[ei], verts[nxt[ei]]
    d = b - a
    t = np.clip(np.einsum("ij,ij->i", v - a, d) / np.maximum(np.einsum("ij,ij->i", d, d), 1e-300), 0.0, 1.0)
    q = a + t[:, None] * d
    # A vertex close to its own ring only a little way along it is a notch or a bend (grown
    # obstacles meeting, a shallow dent), not a way between two parts of the free space.
    ring, along, perimeter = ring_positions
    same = ring[vi] == ring[ei]
    apart = np.abs(along[ei] + t * np.hypot(*d.T) - along[vi])
    apart = np.minimum(apart, perimeter[ring[vi]] - apart)
    keep = ~same | (apart >= NOTCH_RATIO * np.hypot(*(q - v).T))
    vi, v, q = vi[keep], v[keep], q[keep]
    mid = (v + q) / 2.0
    # A neck's midpoint lies inside the free region; one on its boundary is a short edge's,
    # unless the gap is too narrow for any float between its sides (one ulp): then it
    # rounds onto a side, and the whole crossing segment must be free.
    rounded = (np.all(mid == v, axis=1) | np.all(mid == q, axis=1)) & np.any(v != q, axis=1)
    keep = shapely.contains_xy(fs.region, mid[:, 0], mid[:, 1]) | rounded
    mid, v, q = mid[keep], v[keep], q[keep]
    keep = fs.segments_free(v, np.where(rounded[keep][:, None], q, mid))
    return mid[keep], (q - v)[keep]


def _ring_positions(fs: FreeSpace) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(ring id per vertex, arc length from its ring's first vertex, each ring's perimeter).
    Rings are contiguous runs of vertices (rings.py): a ring begins where prev_index points forward."""
    n = len(fs.vertices)
    idx = np.arange(n)
    first = fs.prev_index >= idx  # a ring's first vertex: its previous one is the ring's last
    ring = np.cumsum(first) - 1
    edge = np.hypot(*(fs.vertices[fs.next_index] - fs.vertices).T)
    total = np.cumsum(edge) - edge  # arc length before each vertex, over all rings in a row
    start = total[first]
    along = total - start[ring]
    perimeter = np.bincount(ring, edge, minlength=int(first.sum()))
    return ring, along, perimeter


def pinch_across(fs: FreeSpace) -> np.ndarray:
    """(P, 2) per pinch point: a crossing line, normal to the bisector of one ring vertex's
    free sector there minus another's (which points from one free sector to the other)."""
    location, pinch = fs.vertex_location
    if not pinch.any():
        return np.zeros((0, 2))
    idx = np.flatnonzero(pinch)
    order = np.lexsort((idx, location[idx]))  # by location (the order of pinch_points), then vertex
    idx = idx[order]
    loc = location[idx]
    first = np.r_[True, loc[1:] != loc[:-1]]
    one, other = idx[first], idx[np.flatnonzero(first) + 1]
    towards = bisector(fs, one) - bisector(fs, other)
    return np.column_stack([-towards[:, 1], towards[:, 0]])


def bisector(fs: FreeSpace, vi: np.ndarray) -> np.ndarray:
    """(n, 2) unit-ish direction into the free sector at ring vertices vi."""
    v = fs.vertices[vi]
    dn = fs.vertices[fs.next_index[vi]] - v
    dp = fs.vertices[fs.prev_index[vi]] - v
    dn /= np.hypot(*dn.T)[:, None]
    dp /= np.hypot(*dp.T)[:, None]
    b = dn + dp
    flat = np.hypot(*b.T) < 1e-12
    b[flat] = np.column_stack([-dn[flat, 1], dn[flat, 0]])  # straight: the left normal
    b[fs.reflex[vi] & ~flat] *= -1.0
    return b


def neck_waypoints(free_space: FreeSpace, width: float, near: float,
                   check: Callable[[], None] = lambda: None) -> np.ndarray:
    """(K, 2) candidate waypoints for `pull_through`: the neck points of gaps narrower than
    `width` and the obstacle corners within `near` of one (the way into a neck and out)."""
    necks = free_space.neck_points(width, check)
    corners = free_space.vertices[free_space.reflex]
    if not len(necks) or not len(corners):
        return necks
    close = np.isfinite(cKDTree(necks).query(corners, distance_upper_bound=near)[0])
    return np.vstack([necks, np.unique(corners[close], axis=0)])


def narrowest_gap(free_space: FreeSpace, search: float) -> float | None:
    """Smallest distance (< search) between two separate merged obstacles inside the bounds."""
    union = free_space.obstacles
    parts = [g for g in getattr(union, "geoms", [union]) if not g.is_empty]
    if len(parts) < 2:
        return None
    tree = shapely.STRtree(parts)
    i, j = tree.query(parts, predicate="dwithin", distance=search)
    keep = i < j
    if not keep.any():
        return None
    gaps = shapely.distance(np.asarray(parts, dtype=object)[i[keep]], np.asarray(parts, dtype=object)[j[keep]])
    gaps = gaps[gaps > 0]
    return float(gaps.min()) if len(gaps) else None
