"""Shortening a DAPF path: the paper's line-of-sight pruning (Fig. 4) and our tightening.

`prune` keeps an anchor waypoint and drops the following ones while the anchor still sees the
next waypoint; at the first waypoint it cannot see, the one before becomes the anchor.
`tighten` then pulls the pruned path taut around obstacle corners: each waypoint b between
a and c is replaced by the shortest way from a to c inside the triangle a-b-c (the convex
chain of the obstacle corners in it). It passes every obstacle on the same side as the
pruned path, so it is not a hidden visibility graph, and it never lengthens the path.
"""

from __future__ import annotations

import numpy as np

from .budget import UNLIMITED, Budget
from .freespace import FreeSpace
from .geometry import orient, orient_points


def prune(path: np.ndarray, free_space: FreeSpace, budget: Budget = UNLIMITED) -> np.ndarray:
    """Fig. 4: from each anchor, skip waypoints while the straight segment stays free."""
    path = np.asarray(path, dtype=float)
    n = len(path)
    if n <= 2:
        return path.copy()
    keep = [0]
    anchor = 0
    while anchor < n - 1:
        budget.check()
        nxt = anchor + 1  # always visible: consecutive waypoints are joined by free segments
        batch = 16
        while nxt < n - 1:
            hi = min(n, nxt + 1 + batch)
            cand = np.arange(nxt + 1, hi)
            ok = free_space.segments_free(np.repeat(path[anchor][None], len(cand), axis=0), path[cand], ends_free=True)
            if ok.all():
                nxt = hi - 1
                batch *= 2
                continue
            first_blocked = int(np.argmin(ok))
            nxt = int(cand[first_blocked]) - 1
            break
        keep.append(nxt)
        anchor = nxt
    return path[keep]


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
    memo: TautMemo | None = None,
) -> np.ndarray:
    """Pull the path taut around the obstacle corners it already wraps (repeat until stable).

    Red-black passes: first every odd waypoint is replaced between its two (fixed) neighbours,
    then every even one. The replacements of a half-pass are independent, so all their
    candidate chains are checked against the free space in one batched call. `memo` may be
    shared by tightenings in the same free space.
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
    from a to c, not yet checked free; None when it is b itself (nothing to gain)."""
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
