"""Fig. 2, the DAPF descent, in plain Python: the specification `dapf_core.descent.walk` is tested against.

    Line 3  INITIALISE x_i = x_s
    Line 5  WHILE x_i != x_T
    Line 6      FIND the lowest point x_l            (of the eight points around x_i)
    Line 7      WHILE x_l is a local minimum
    Line 8          FIND the next lowest point x_l   (the lowest point not yet visited)
    Line 10     UPDATE x_i = x_l

Read with memory, as the compiled walk does: every point seen so far (a neighbour of a point
already taken) waits in one list, lowest potential first. Going downhill, the lowest waiting
point is the lowest of the eight around x_i (line 6). At a local minimum nothing around is
lower, and the lowest waiting point is "the next lowest point" (line 8): the walk fills the
basin in order of potential and spills over its lowest rim. A point is taken at most once, so
the walk ends, at x_T whenever the grid joins x_s and x_T (complete on the grid).

Passages (portals.py: a neck narrower than the grid) add neighbours: the two ends of a passage
see each other as if they were side by side. Ties in potential are taken row first, then
column (the compiled heap breaks them the same way).
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Iterable
from typing import NamedTuple

import numpy as np

Node = tuple[int, int]  # (i, j): row i (along y), column j (along x)

# The eight points around x_i (Fig. 2, line 6), in the order they are looked at.
EIGHT = ((0, 1), (0, -1), (1, 0), (-1, 0), (1, 1), (1, -1), (-1, 1), (-1, -1))


class Minimum(NamedTuple):
    """A local minimum the walk climbed out of (Fig. 2, lines 7-9)."""

    x_l: Node  # where it got stuck: nothing lower was waiting
    potential: float  # V_total there, the bottom of the basin
    step: int  # the step that had to go uphill
    rim: Node | None  # the last point taken before it went downhill again (None: x_T came first)
    rim_potential: float | None
    rim_step: int | None


class Descent(NamedTuple):
    """What the walk did: the points in the order taken, and who saw each one first."""

    visits: list[Node]  # visits[k]: the point taken at step k (visits[0] = x_s)
    parents: list[int]  # parents[k]: the step whose point first saw visits[k] (-1 for x_s)
    seen: list[Node]  # points seen but never taken, in the order seen
    seen_at: list[int]  # seen_at[t]: the step whose point saw seen[t]
    minima: list[Minimum]
    reached: bool  # the last visit is x_T

    def path(self) -> list[Node]:
        """x_s .. x_T: each point back to the one that first saw it (empty if x_T was not reached)."""
        if not self.reached:
            return []
        chain = [len(self.visits) - 1]
        while self.parents[chain[-1]] >= 0:
            chain.append(self.parents[chain[-1]])
        return [self.visits[k] for k in reversed(chain)]


def dapf_descent(V: np.ndarray, x_s: Node, x_T: Node, passages: Iterable[tuple[Node, Node]] = ()) -> Descent:
    """Fig. 2 on the potential grid V (ny, nx) = V_total (eq. 4), +inf where blocked, from node
    x_s to node x_T; `passages` are pairs of nodes that are neighbours too (both ways)."""
    ny, nx = V.shape

    def free(p: Node) -> bool:
        return 0 <= p[0] < ny and 0 <= p[1] < nx and math.isfinite(V[p])

    across: dict[Node, list[Node]] = {}  # a passage's end -> the nodes at its other ends
    for a, b in passages:
        across.setdefault(a, []).append(b)
        across.setdefault(b, []).append(a)

    visits: list[Node] = []
    parents: list[int] = []
    minima: list[Minimum] = []
    if not free(x_s) or not free(x_T):
        return Descent(visits, parents, [], [], minima, False)
    seen_by = {x_s: -1}  # every point seen: the step that saw it first (the memory)
    waiting = [(float(V[x_s]), x_s)]  # seen, not yet taken: (V, point), lowest first
    x_i, V_i = x_s, float(V[x_s])  # Line 3: the last point taken
    climbing = False  # out of a local minimum, not yet downhill again
    while waiting:
        V_l, x_l = heapq.heappop(waiting)  # Lines 6 and 8: the lowest point waiting
        step = len(visits)
        visits.append(x_l)
        parents.append(seen_by[x_l])
        if V_l > V_i and not climbing:  # Line 7: x_i was a local minimum, climb out
            minima.append(Minimum(x_i, V_i, step, None, None, None))
            climbing = True
        elif V_l < V_i and climbing:  # over the rim: x_i was the basin's spill point
            minima[-1] = minima[-1]._replace(rim=x_i, rim_potential=V_i, rim_step=step - 1)
            climbing = False
        x_i, V_i = x_l, V_l  # Line 10: UPDATE x_i = x_l
        if x_i == x_T:  # Line 5
            return _done(visits, parents, seen_by, minima, True)
        i, j = x_i
        for w in [(i + di, j + dj) for di, dj in EIGHT] + across.get(x_i, []):
            if w not in seen_by and free(w):
                seen_by[w] = step
                heapq.heappush(waiting, (float(V[w]), w))
    return _done(visits, parents, seen_by, minima, False)  # every point x_s reaches is taken


def _done(visits, parents, seen_by, minima, reached: bool) -> Descent:
    taken = set(visits)
    seen = [p for p in seen_by if p not in taken]  # dicts keep the order seen
    return Descent(visits, parents, seen, [seen_by[p] for p in seen], minima, reached)
