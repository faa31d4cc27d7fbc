"""Tightening a pruned path: pull it taut around the obstacle corners it already passes.

Each waypoint b between a and c is replaced by the shortest way from a to c inside the
triangle a-b-c (the convex chain of the obstacle corners in it). It passes every obstacle on
the same side as the pruned path, so it is not a hidden visibility graph, and it never
lengthens the path.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..budget import UNLIMITED, Budget
from ..geometry.freespace import FreeSpace
from ..geometry.predicates import UNSURE_SIGN, orient, orient_or_unsure, orient_points


class TautMemo:
    """Waypoint triples (a, b, c) already worked out in one free space, and what replaces b:
    the corners of the taut way from a to c (possibly none), or None when b stays. Shared by
    the tightenings of one plan, so later passes and paths redo only triples not seen."""

    def __init__(self) -> None:
        self._done: dict[bytes, list[np.ndarray] | None] = {}

    def knows(self, triple: np.ndarray) -> bool:
        return triple.tobytes() in self._done

    def replacement(self, triple: np.ndarray) -> list[np.ndarray] | None:
        return self._done[triple.tobytes()]

    def record(self, triple: np.ndarray, corners: list[np.ndarray] | None) -> None:
        self._done[triple.tobytes()] = corners


def tighten(
    path: np.ndarray, free_space: FreeSpace, max_passes: int = 20, budget: Budget = UNLIMITED,
    memo: TautMemo | None = None, passes: list[np.ndarray] | None = None,
) -> np.ndarray:
    """Pull the path taut around the obstacle corners it already wraps (repeat until stable).

    Red-black passes: first every odd waypoint is replaced between its two (fixed) neighbours,
    then every even one. The replacements of a half-pass are independent, so all their
    candidate chains are checked against the free space in one batched call. `memo` may be
    shared by tightenings in the same free space. `passes`, if given, receives the path after
    each half-pass that changed it (what a replay shows being pulled taut).
    """
    path = np.asarray(path, dtype=float)
    corners = free_space.vertices[free_space.reflex]
    memo = TautMemo() if memo is None else memo
    still = 0  # consecutive half-passes that changed nothing
    for half in range(2 * max_passes):
        if len(path) <= 2 or still == 2:
            break
        budget.check()
        todo: dict[bytes, tuple[np.ndarray, np.ndarray | None]] = {}
        for k in range(1 + half % 2, len(path) - 1, 2):
            triple = path[k - 1 : k + 2]
            if not memo.knows(triple) and triple.tobytes() not in todo:
                todo[triple.tobytes()] = (triple, _taut_candidate(path[k - 1], path[k], path[k + 1], corners))
        _settle(list(todo.values()), memo, free_space)
        out, changed = [path[0]], False
        for k in range(1, len(path) - 1):
            chain = memo.replacement(path[k - 1 : k + 2]) if k % 2 == (1 + half % 2) % 2 else None
            if chain is None:
                out.append(path[k])
            else:
                out.extend(chain)
                changed = True
        out.append(path[-1])
        new = np.array(out)
        # Drop exact repeats (a corner reached twice in a row).
        keep = np.concatenate([[True], np.any(new[1:] != new[:-1], axis=1)])
        keep[-1] = True
        path = new[keep]
        still = 0 if changed else still + 1
        if changed and passes is not None:
            passes.append(path)
    return path


def _settle(todo: list[tuple[np.ndarray, np.ndarray | None]], memo: TautMemo, free_space: FreeSpace) -> None:
    """Check each (triple, candidate way a -> corners -> c) in one free-space call and record it:
    its corners where the way is free, None (keep b) where it is not or there is no candidate."""
    checks = [(triple, way) for triple, way in todo if way is not None]
    for triple, way in todo:
        if way is None:
            memo.record(triple, None)
    if not checks:
        return
    starts = np.vstack([way[:-1] for _, way in checks])
    ends = np.vstack([way[1:] for _, way in checks])
    free = free_space.segments_free(starts, ends, ends_free=True)  # path points and corners are free
    first = np.cumsum([0] + [len(way) - 1 for _, way in checks[:-1]])
    ok = np.logical_and.reduceat(free, first)
    for (triple, way), good in zip(checks, ok.tolist()):
        memo.record(triple, list(way[1:-1]) if good else None)


def _taut_candidate(a: np.ndarray, b: np.ndarray, c: np.ndarray, corners: np.ndarray) -> np.ndarray | None:
    """The shortest a -> c way inside triangle abc around the corners in it, as (k, 2) points
    from a to c, not yet checked free; None when it is b itself (nothing to gain).

    Compiled (`_taut_way`) with float-filtered orientations; where the filter cannot decide
    a sign, the exact version below (`_taut_candidate_exact`) answers.
    """
    out = np.empty((len(corners) + 1, 2))
    k = _taut_way(float(a[0]), float(a[1]), float(b[0]), float(b[1]), float(c[0]), float(c[1]), corners, out)
    if k == _UNSURE_WAY:
        return _taut_candidate_exact(a, b, c, corners)
    if k == _KEEP_B:
        return None
    return np.vstack([a, out[:k], c])


_KEEP_B, _UNSURE_WAY = -1, -2


@njit(cache=True, nogil=True)
def _taut_way(ax, ay, bx, by, cx, cy, corners, out):
    """_taut_candidate_exact in compiled form: writes the way's inner points to `out` and returns
    their count, or _KEEP_B, or _UNSURE_WAY when an orientation sign is in doubt."""
    side = orient_or_unsure(ax, ay, cx, cy, bx, by)
    if side == UNSURE_SIGN:
        return _UNSURE_WAY
    if side == 0:
        return 0  # a, b, c collinear: b is dropped when a sees c
    lox, hix = min(ax, bx, cx), max(ax, bx, cx)
    loy, hiy = min(ay, by, cy), max(ay, by, cy)
    inner = np.empty(len(corners), dtype=np.int64)
    m = 0
    for k in range(len(corners)):
        px, py = corners[k, 0], corners[k, 1]
        if px < lox or px > hix or py < loy or py > hiy:
            continue
        s_ac = orient_or_unsure(ax, ay, cx, cy, px, py)
        s_cb = orient_or_unsure(cx, cy, bx, by, px, py)
        s_ba = orient_or_unsure(bx, by, ax, ay, px, py)
        if s_ac == UNSURE_SIGN or s_cb == UNSURE_SIGN or s_ba == UNSURE_SIGN:
            return _UNSURE_WAY
        if s_ac * side > 0 and s_cb * side >= 0 and s_ba * side >= 0:
            inner[m] = k
            m += 1
    if m == 0:
        return 0
    # Andrew's monotone chain over a, c and the inner corners (sorted by x, then y).
    pts = np.empty((m + 2, 2))
    pts[0, 0], pts[0, 1], pts[1, 0], pts[1, 1] = ax, ay, cx, cy
    for k in range(m):
        pts[k + 2, 0], pts[k + 2, 1] = corners[inner[k], 0], corners[inner[k], 1]
    order = np.arange(m + 2)
    for i in range(1, m + 2):  # insertion sort: a handful of points, stable like np.lexsort
        j = i
        while j > 0 and (pts[order[j - 1], 0] > pts[order[j], 0] or
                         (pts[order[j - 1], 0] == pts[order[j], 0] and pts[order[j - 1], 1] > pts[order[j], 1])):
            order[j - 1], order[j] = order[j], order[j - 1]
            j -= 1
    hull = np.empty(2 * (m + 2), dtype=np.int64)
    size = 0
    for sweep in range(2):
        base = size
        for t in range(m + 2):
            k = order[t] if sweep == 0 else order[m + 1 - t]
            while size - base >= 2:
                p, q = hull[size - 2], hull[size - 1]
                o = orient_or_unsure(pts[p, 0], pts[p, 1], pts[q, 0], pts[q, 1], pts[k, 0], pts[k, 1])
                if o == UNSURE_SIGN:
                    return _UNSURE_WAY
                if o <= 0:
                    size -= 1
                else:
                    break
            hull[size] = k
            size += 1
        size -= 1  # each half's last point starts the other half
    ia, ic = -1, -1
    for i in range(size):
        if hull[i] == 0:
            ia = i
        elif hull[i] == 1:
            ic = i
    if ia < 0 or ic < 0:
        return _UNSURE_WAY
    count = 0
    steps = (ic - ia) % size if side < 0 else (ia - ic) % size  # right of a->c: counter-clockwise
    for t in range(1, steps):
        k = hull[(ia + t) % size] if side < 0 else hull[(ia - t) % size]
        out[count, 0], out[count, 1] = pts[k, 0], pts[k, 1]
        count += 1
    if count == 1 and out[0, 0] == bx and out[0, 1] == by:
        return _KEEP_B  # b is the only corner that matters: already taut here
    return count


def _taut_candidate_exact(a: np.ndarray, b: np.ndarray, c: np.ndarray, corners: np.ndarray) -> np.ndarray | None:
    """_taut_candidate with exact orientation signs (rational fallback)."""
    side = orient_points(a, c, b)
    if side == 0:
        # a, b, c collinear: b is dropped when a sees c (it does if b lies between them).
        return np.vstack([a, c])
    lo = np.minimum(np.minimum(a, b), c)
    hi = np.maximum(np.maximum(a, b), c)
    box = np.all((corners >= lo) & (corners <= hi), axis=1)
    pts = corners[box]
    if len(pts):
        # Strictly on b's side of ac, and inside the closed triangle.
        s_ac = orient(a[0], a[1], c[0], c[1], pts[:, 0], pts[:, 1]) * side
        s_cb = orient(c[0], c[1], b[0], b[1], pts[:, 0], pts[:, 1]) * side
        s_ba = orient(b[0], b[1], a[0], a[1], pts[:, 0], pts[:, 1]) * side
        pts = pts[(s_ac > 0) & (s_cb >= 0) & (s_ba >= 0)]
    if len(pts) == 0:
        return np.vstack([a, c])
    chain = _hull_chain(a, c, pts, side)
    if len(chain) == 1 and np.array_equal(chain[0], b):
        return None  # b is the only corner that matters: already taut here
    return np.vstack([a, chain, c])


def _hull_chain(a: np.ndarray, c: np.ndarray, pts: np.ndarray, side: int) -> np.ndarray:
    """Interior vertices of the convex-hull chain from a to c around pts (all on `side` of ac)."""
    hull = _convex_hull(np.vstack([a, c, pts]))  # counter-clockwise, indices into the stack
    ia, ic = hull.index(0), hull.index(1)
    m = len(hull)
    if side < 0:  # points right of a->c: the counter-clockwise walk a -> c passes them
        walk = [hull[(ia + k) % m] for k in range((ic - ia) % m + 1)]
    else:  # points left of a->c: walk clockwise from a to c
        walk = [hull[(ia - k) % m] for k in range((ia - ic) % m + 1)]
    stack = np.vstack([a, c, pts])
    return stack[walk[1:-1]].reshape(-1, 2)


def _convex_hull(points: np.ndarray) -> list[int]:
    """Andrew's monotone chain with exact orientation; strictly convex, counter-clockwise."""
    order = np.lexsort((points[:, 1], points[:, 0])).tolist()

    def half(indices: list[int]) -> list[int]:
        out: list[int] = []
        for k in indices:
            while len(out) >= 2:
                p, q, r = points[out[-2]], points[out[-1]], points[k]
                if orient_points(p, q, r) <= 0:
                    out.pop()
                else:
                    break
            out.append(k)
        return out

    lower = half(order)
    upper = half(order[::-1])
    return lower[:-1] + upper[:-1]
