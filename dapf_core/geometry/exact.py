"""The exact segment test in numpy: orientation signs with a float filter and rational fallbacks.

The reference for the compiled edge-grid test (edgegrid.py) and the last word wherever that
test is unsure: proper crossings, a segment through a ring vertex (sector tests both ways),
an end on a vertex or inside an edge, and the pinch points where several rings meet.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import shapely

from .predicates import orient, orient_filter, strictly_between

if TYPE_CHECKING:
    from .freespace import FreeSpace


def _candidate_pairs(fs: FreeSpace, a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(segment, edge) index pairs whose boxes meet (may repeat; callers OR the results)."""
    length = np.hypot(*(b - a).T)
    pieces = np.maximum(1, np.ceil(length / fs.piece_length).astype(np.int64))
    owner = np.repeat(np.arange(len(a)), pieces)
    first = np.cumsum(pieces) - pieces
    k = np.arange(len(owner)) - first[owner]
    t0 = (k / pieces[owner])[:, None]
    t1 = ((k + 1) / pieces[owner])[:, None]
    d = (b - a)[owner]
    starts = a[owner] + t0 * d
    ends = np.where(t1 == 1.0, b[owner], a[owner] + t1 * d)
    # Boxes a hair larger than the pieces: rounding at piece joints must not lose a vertex.
    pad = 1e-9 * (1.0 + np.maximum(np.abs(starts).max(axis=1), np.abs(ends).max(axis=1)))
    lo, hi = np.minimum(starts, ends) - pad[:, None], np.maximum(starts, ends) + pad[:, None]
    piece_idx, edge_idx = fs.edge_tree.query(shapely.box(lo[:, 0], lo[:, 1], hi[:, 0], hi[:, 1]))
    return owner[piece_idx], edge_idx


def segments_free_exact(fs: FreeSpace, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """segments_free in numpy with exact rational fallbacks: the reference, and the last word
    wherever the compiled test is unsure."""
    a = np.asarray(a, dtype=float).reshape(-1, 2)
    b = np.asarray(b, dtype=float).reshape(-1, 2)
    free = fs.points_free_exact(a) & fs.points_free_exact(b)
    todo = np.flatnonzero(free & np.any(a != b, axis=1))
    if len(fs.vertices) == 0 or len(todo) == 0:
        return free
    seg, edge = _candidate_pairs(fs, a[todo], b[todo])
    seg = todo[seg]
    # Phase 1, floats with Shewchuk's error bound: certain proper crossings block at once.
    p = fs.vertices[edge]
    q = fs.vertices[fs.next_index[edge]]
    sa, sb = a[seg], b[seg]
    signs, certain = [], np.ones(len(seg), dtype=bool)
    for u, v, w in ((sa, sb, p), (sa, sb, q), (p, q, sa), (p, q, sb)):
        det, sure = orient_filter(u[:, 0], u[:, 1], v[:, 0], v[:, 1], w[:, 0], w[:, 1])
        certain &= sure
        signs.append(det > 0)
    crossing = certain & (signs[0] != signs[1]) & (signs[2] != signs[3])
    blocked = np.zeros(len(a), dtype=bool)
    blocked[seg[crossing]] = True
    # Phase 2, exact: touching or collinear pairs of segments not yet known to be blocked.
    rest = np.flatnonzero(~certain & ~blocked[seg])
    if len(rest):
        hit = _blocked_pairs(fs, a, b, seg[rest], edge[rest])
        blocked[seg[rest][hit]] = True
    return free & ~blocked


def _blocked_pairs(fs: FreeSpace, a, b, seg_idx, edge_idx) -> np.ndarray:
    """For candidate (segment, boundary edge) pairs: does this edge show the segment blocked?"""
    ax, ay = a[seg_idx, 0], a[seg_idx, 1]
    bx, by = b[seg_idx, 0], b[seg_idx, 1]
    p = fs.vertices[edge_idx]
    q = fs.vertices[fs.next_index[edge_idx]]
    px, py, qx, qy = p[:, 0], p[:, 1], q[:, 0], q[:, 1]

    o_abp = orient(ax, ay, bx, by, px, py)
    o_abq = orient(ax, ay, bx, by, qx, qy)
    o_pqa = orient(px, py, qx, qy, ax, ay)
    o_pqb = orient(px, py, qx, qy, bx, by)
    blocked = (o_abp * o_abq < 0) & (o_pqa * o_pqb < 0)  # proper crossing

    # The edge's start vertex p lies strictly inside the segment: test both directions.
    on_seg = (o_abp == 0) & strictly_between(px, py, ax, ay, bx, by)
    pinch_hits: list = []  # (pair, direction end, blocked by this copy) at pinch points, resolved below
    if on_seg.any():
        k = np.flatnonzero(on_seg)
        vi = edge_idx[k]
        for wx, wy, end in ((bx, by, 1), (ax, ay, 0)):
            hit = _into_blocked(fs, vi, wx[k], wy[k])
            _apply_sectors(fs, blocked, k, vi, hit, end, pinch_hits)

    # A segment end on the vertex p: the segment must leave p through the free sector.
    for ex, ey, ox, oy in ((ax, ay, bx, by), (bx, by, ax, ay)):
        at_vertex = (ex == px) & (ey == py)
        if at_vertex.any():
            k = np.flatnonzero(at_vertex)
            hit = _into_blocked(fs, edge_idx[k], ox[k], oy[k])
            _apply_sectors(fs, blocked, k, edge_idx[k], hit, 1 if ex is ax else 0, pinch_hits)
        # A segment end strictly inside the edge: the other end must not be on its blocked side.
        o_end = o_pqa if ex is ax else o_pqb
        o_other = o_pqb if ex is ax else o_pqa
        inside_edge = (o_end == 0) & strictly_between(ex, ey, px, py, qx, qy)
        blocked |= inside_edge & (o_other < 0)
    if pinch_hits:
        _resolve_pinches(fs, blocked, seg_idx, pinch_hits)
    return blocked


def _apply_sectors(fs: FreeSpace, blocked, k, vi, hit, end, pinch_hits) -> None:
    """OR sector results into `blocked`, except at pinch points (kept for _resolve_pinches)."""
    location, pinch = fs.vertex_location
    plain = ~pinch[vi]
    blocked[k[plain]] |= hit[plain]
    if not plain.all():
        for pair, v, h in zip(k[~plain].tolist(), vi[~plain].tolist(), hit[~plain].tolist()):
            pinch_hits.append((pair, end, v, h))


def _resolve_pinches(fs: FreeSpace, blocked, seg_idx, pinch_hits) -> None:
    """At a point shared by several rings, a direction is free when some free-region polygon
    there has it free in all its rings (rings of one polygon intersect, polygons unite)."""
    location, _ = fs.vertex_location
    groups: dict[tuple[int, int, int], dict[int, bool]] = {}
    pair_of: dict[tuple[int, int, int], list[int]] = {}
    for pair, end, v, h in pinch_hits:
        key = (int(seg_idx[pair]), end, int(location[v]))
        polys = groups.setdefault(key, {})
        poly = int(fs.polygon_index[v])
        polys[poly] = polys.get(poly, False) or h
        pair_of.setdefault(key, []).append(pair)
    for key, polys in groups.items():
        if all(polys.values()):
            blocked[pair_of[key]] = True


def _into_blocked(fs: FreeSpace, vi: np.ndarray, wx: np.ndarray, wy: np.ndarray) -> np.ndarray:
    """Does the ray from ring vertex vi towards w start into the blocked side (strictly)?"""
    v = fs.vertices[vi]
    p = fs.vertices[fs.prev_index[vi]]
    n = fs.vertices[fs.next_index[vi]]
    vx, vy, px, py, nx, ny = v[:, 0], v[:, 1], p[:, 0], p[:, 1], n[:, 0], n[:, 1]
    turn = orient(px, py, vx, vy, nx, ny)
    o_vnw = orient(vx, vy, nx, ny, wx, wy)
    o_vwp = orient(vx, vy, wx, wy, px, py)
    o_vpw = orient(vx, vy, px, py, wx, wy)
    o_vwn = orient(vx, vy, wx, wy, nx, ny)
    convex_free = ~((o_vnw >= 0) & (o_vwp >= 0))  # free angle < 180: blocked outside it
    reflex_free = (o_vpw > 0) & (o_vwn > 0)  # free angle > 180: blocked inside the wedge
    straight = o_vnw < 0
    same = (wx == vx) & (wy == vy)
    return np.where(turn > 0, convex_free, np.where(turn < 0, reflex_free, straight)) & ~same
