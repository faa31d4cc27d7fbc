"""The compiled walk of Fig. 2: best-first descent with memory over a padded grid.

From the start's node the walk moves to the lowest unvisited node next to the visited region
(the lowest neighbour while it descends; "the next lowest point" at a local minimum). Visited
marks make it terminate and complete on the grid. `descend` runs it in slices with the budget
checked between them; `dapf_core.reference.descent` is the same walk in plain Python.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from ..budget import UNLIMITED, Budget
from ..field.potential import Field, goal_start_terms
from .chain import parent_chain
from .heap import heap_pop, heap_push
from .trace import DescentFrom, DescentTrace, Escape


def descend(
    field: Field, start: tuple[int, int], goal: tuple[int, int], budget: Budget = UNLIMITED, portals=(),
    trace: DescentFrom | None = None,
):
    """Best-first descent with memory; returns (node path or None, minima positions, visited, trace).

    `portals` ((node a, node b, via points), see portals.py) are extra neighbour pairs. The
    walk is compiled (`_walk`) and runs in slices of _SLICE pops with the budget checked
    between them; potentials are computed node by node as the walk first sees them. With
    `trace` (which end this descent starts from) it also returns its DescentTrace, else None.
    """
    padded = padded_grid(field, start, goal, portals)
    width, size, s, g = padded.width, padded.size, padded.start, padded.goal
    term = field.obstacle_term if field.obstacle_term is not None else np.zeros((0, 0))
    grid = (np.ascontiguousarray(field.blocked), np.ascontiguousarray(term, dtype=np.float64), field.obstacle_term is not None,
            np.ascontiguousarray(field.xs, dtype=np.float64), np.ascontiguousarray(field.ys, dtype=np.float64),
            *field.attractor, *field.repeller)
    heap_v = np.empty(size, dtype=np.float64)  # every node is pushed at most once
    heap_n = np.empty(size, dtype=np.int64)
    parent = np.full(size, -2, dtype=np.int32 if size < 2**31 else np.int64)  # -2: not seen yet, -1: the start
    minima = np.empty(size, dtype=np.int64)
    state = np.zeros(_STATE_SIZE, dtype=np.int64)
    last = np.zeros(1, dtype=np.float64)
    order = np.empty(size if trace else 0, dtype=np.int64)
    pushed = np.empty(size if trace else 0, dtype=np.int64)
    escapes = np.empty((size if trace else 0, 3), dtype=np.int64)
    escape_values = np.empty((size if trace else 0, 2), dtype=np.float64)
    while True:
        budget.check()
        _walk(*grid, width, s, g, padded.port_from, padded.port_to,
              heap_v, heap_n, parent, minima, state, last, _SLICE, order, escapes, escape_values, pushed)
        if state[_DONE]:
            break
    visited = int(state[_VISITED])
    recorded = None
    if trace:
        recorded = _recorded(field, trace, width, parent, order[:visited], pushed[: state[_PUSHED]], escapes[: state[_MINIMA]],
                             escape_values[: state[_MINIMA]], minima[: state[_MINIMA]], state[_DONE] == _REACHED)
    if state[_DONE] != _REACHED:
        return None, [], visited, recorded
    nodes = padded.chain(parent)
    found = minima[: state[_MINIMA]]
    minima_nodes = np.column_stack([found // width - 1, found % width - 1]).reshape(-1, 2)
    return nodes, minima_nodes, visited, recorded


class PaddedGrid(NamedTuple):
    """A grid as the compiled walks see it: node (i, j) is number (i + 1) * width + j + 1 of a
    grid with a blocked border of one node (no bounds checks), and the passages as directed
    pairs sorted by their first node (`port_from`, `port_to`)."""

    width: int
    size: int
    start: int
    goal: int
    port_from: np.ndarray
    port_to: np.ndarray

    def chain(self, parent: np.ndarray) -> np.ndarray:
        """The (i, j) nodes from the start to the goal, following `parent` (the start's is < 0)."""
        chain = parent_chain(parent, self.goal)
        return np.column_stack([chain // self.width - 1, chain % self.width - 1])


def padded_grid(field: Field, start: tuple[int, int], goal: tuple[int, int], portals=()) -> PaddedGrid:
    """The padded numbering of `field`'s nodes, start and goal, and the passages in both
    directions, as `descend` and the grid's shortest path (gridpath.py) use them."""
    ny, nx = field.shape
    width = nx + 2  # a blocked border of one node removes all bounds checks
    pairs = [((ai + 1) * width + aj + 1, (bi + 1) * width + bj + 1) for (ai, aj), (bi, bj), _ in portals]
    ends = np.array(pairs + [(b, a) for a, b in pairs], dtype=np.int64).reshape(-1, 2)
    ends = ends[np.argsort(ends[:, 0], kind="stable")]
    return PaddedGrid(width, (ny + 2) * width, (start[0] + 1) * width + start[1] + 1, (goal[0] + 1) * width + goal[1] + 1,
                      np.ascontiguousarray(ends[:, 0]), np.ascontiguousarray(ends[:, 1]))


def _recorded(field: Field, source: DescentFrom, width: int, parent, order, pushed, escapes, escape_values, minima,
              reached: bool) -> DescentTrace:
    """The walk's arrays (padded node numbers) as a DescentTrace in (ix, iy) grid indices. Works
    on the nodes the walk touched only (never the whole grid): its cost follows the walk's."""
    def ij(padded):
        padded = np.asarray(padded, dtype=np.int64)
        return np.column_stack([padded % width - 1, padded // width - 1]).reshape(-1, 2)

    sorter = np.argsort(order, kind="stable")
    taken = order[sorter]

    def step_of(nodes):  # the step that took each node, -1 if none did
        if not len(taken):
            return np.full(len(nodes), -1, dtype=np.int64)
        at = np.minimum(np.searchsorted(taken, nodes), len(taken) - 1)
        return np.where(taken[at] == nodes, sorter[at], -1)

    dx, dy = field.spacing
    parent_nodes = parent[order].astype(np.int64)
    parents = np.where(parent_nodes >= 0, step_of(np.maximum(parent_nodes, 0)), -1)
    waiting = pushed[step_of(pushed) < 0]  # seen, never taken
    out = []
    for m in range(len(minima)):
        spilled = escapes[m, 1] >= 0
        out.append(Escape(
            at=tuple(ij(minima[m])[0].tolist()), basin_potential=float(escape_values[m, 0]), step=int(escapes[m, 0]),
            spill_at=tuple(ij(escapes[m, 1])[0].tolist()) if spilled else None,
            spill_potential=float(escape_values[m, 1]) if spilled else None,
            spill_step=int(escapes[m, 2]) if spilled else None))
    return DescentTrace(
        source=source, origin=(float(field.xs[0]), float(field.ys[0])), spacing=(float(dx), float(dy)),
        shape=(len(field.xs), len(field.ys)), visits=ij(order), parents=parents.astype(np.int64),
        seen=ij(waiting), seen_at=step_of(parent[waiting].astype(np.int64)).astype(np.int64), escapes=tuple(out),
        reached=bool(reached))


_SLICE = 1 << 18  # pops between budget checks (a few ms compiled)
_STATE_SIZE = 9
_HEAP, _VISITED, _MINIMA, _LAST_NODE, _DESCENDING, _DONE, _STARTED, _SPILLING, _PUSHED = range(_STATE_SIZE)  # heap size first
_REACHED, _EXHAUSTED = 1, 2
_goal_start_terms = njit(cache=True, nogil=True)(goal_start_terms)


@njit(cache=True, nogil=True)
def node_value(blocked, term, has_term, xs, ys, k_g, gx, gy, k_r, sx, sy, clamp, width, node):
    """V_total at padded node `node`, +inf off the grid or where blocked (the Field's formula)."""
    i = node // width - 1
    j = node - (i + 1) * width - 1
    if i < 0 or i >= blocked.shape[0] or j < 0 or j >= blocked.shape[1] or blocked[i, j]:
        return np.inf
    v = _goal_start_terms(xs[j], ys[i], k_g, gx, gy, k_r, sx, sy, clamp)
    return v + term[i, j] if has_term else v


@njit(cache=True, nogil=True)
def _walk(blocked, term, has_term, xs, ys, k_g, gx, gy, k_r, sx, sy, clamp, width, s, g, port_from, port_to,
          heap_v, heap_n, parent, minima, state, last, pops, order, escapes, escape_values, pushed):
    """Up to `pops` steps of Fig. 2 with memory; all of its state lives in the arrays passed.

    Pops the lowest (value, node) seen; a pop above the previous one after descending marks
    that previous node a local minimum. state[_DONE] becomes _REACHED or _EXHAUSTED. When
    `order` is not empty (a trace is asked for), it records the nodes in the order taken, and
    `escapes`/`escape_values` each minimum's (stuck step, rim node, rim step) and (basin, rim)
    potentials (the rim: the last node taken before the walk first goes downhill again), and
    `pushed` every free node put on the heap, in order.
    """
    tracing = len(order) > 0
    if not state[_STARTED]:
        state[_STARTED] = 1
        vs = node_value(blocked, term, has_term, xs, ys, k_g, gx, gy, k_r, sx, sy, clamp, width, s)
        vg = node_value(blocked, term, has_term, xs, ys, k_g, gx, gy, k_r, sx, sy, clamp, width, g)
        if vs == np.inf or vg == np.inf:
            state[_DONE] = _EXHAUSTED
            return
        parent[s] = -1
        heap_push(heap_v, heap_n, state, vs, s)
        last[0] = vs
        state[_LAST_NODE] = s
        state[_DESCENDING] = 1
    offsets = (1, -1, width, -width, width + 1, width - 1, -width + 1, -width - 1)
    for _ in range(pops):
        if state[_HEAP] == 0:
            state[_DONE] = _EXHAUSTED
            return
        here, u = heap_pop(heap_v, heap_n, state)
        if tracing:
            order[state[_VISITED]] = u
        state[_VISITED] += 1
        if here > last[0] and state[_DESCENDING]:
            minima[state[_MINIMA]] = state[_LAST_NODE]  # stuck: no lower neighbour left, climb out
            if tracing:
                m = state[_MINIMA]
                escapes[m, 0], escapes[m, 1], escapes[m, 2] = state[_VISITED] - 1, -1, -1
                escape_values[m, 0], escape_values[m, 1] = last[0], np.nan
                state[_SPILLING] = 1
            state[_MINIMA] += 1
            state[_DESCENDING] = 0
        elif here < last[0]:
            if tracing and state[_SPILLING]:  # over the rim: the previous node taken
                m = state[_MINIMA] - 1
                escapes[m, 1], escapes[m, 2] = state[_LAST_NODE], state[_VISITED] - 2
                escape_values[m, 1] = last[0]
                state[_SPILLING] = 0
            state[_DESCENDING] = 1
        last[0] = here
        state[_LAST_NODE] = u
        if u == g:
            state[_DONE] = _REACHED
            return
        for off in offsets:
            w = u + off
            if parent[w] == -2:
                parent[w] = u
                v = node_value(blocked, term, has_term, xs, ys, k_g, gx, gy, k_r, sx, sy, clamp, width, w)
                if v != np.inf:
                    heap_push(heap_v, heap_n, state, v, w)
                    if tracing:
                        pushed[state[_PUSHED]] = w
                        state[_PUSHED] += 1
        k = np.searchsorted(port_from, u)  # the first portal from u (port_from is sorted)
        while k < len(port_from) and port_from[k] == u:
            w = port_to[k]
            if parent[w] == -2:
                parent[w] = u
                v = node_value(blocked, term, has_term, xs, ys, k_g, gx, gy, k_r, sx, sy, clamp, width, w)
                heap_push(heap_v, heap_n, state, v, w)
                if tracing and v != np.inf:
                    pushed[state[_PUSHED]] = w
                    state[_PUSHED] += 1
            k += 1
