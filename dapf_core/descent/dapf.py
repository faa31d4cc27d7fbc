"""The DAPF descent (Fig. 2): roll down the potential grid, escaping local minima, to the goal.

From the start's node the robot moves to the lowest of its 8 neighbours. At a local minimum
(no lower unvisited neighbour) it takes "the next lowest point": the lowest unvisited node
next to any visited one. Visited marks are the memory that makes this terminate and complete
on the grid: every reachable node is visited at most once, so the goal is reached whenever
the grid connects it, and the walk fills a trap's basin in order of potential, then spills
over its lowest rim. Each uphill episode counts as one escaped local minimum, recorded with
its position. The path is the chain of nodes by which each one was first reached.
"""

from __future__ import annotations

import time
from dataclasses import replace
from functools import partial
from typing import NamedTuple

import numpy as np
from numba import njit

from ..budget import UNLIMITED, Budget
from ..field.grid import Grid, make_grid
from ..field.memo import GridMemo
from ..field.portals import grid_portals, route_passages
from ..field.potential import Field, compute_field, goal_start_terms
from ..field.spacing import rule_dh
from ..geometry.freespace import FreeSpace
from ..result import PlanResult, found_path, not_found
from ..scenarios.params import FieldParams
from ..scenarios.scenario import Scenario
from ..visibility.graph import VisibilityGraph
from .heap import heap_pop, heap_push
from .trace import DescentFrom, DescentTrace, Escape


def attach_node(field: Field, free_space: FreeSpace, point) -> tuple[int, int] | None:
    """The nearest free node joined to `point` by a free segment (None if none is near)."""
    xs, ys = field.xs, field.ys
    dx, dy = field.spacing
    px, py = float(point[0]), float(point[1])
    for reach in (2, 4, 8):
        j0, j1 = max(0, int((px - xs[0]) / dx) - reach), min(len(xs), int((px - xs[0]) / dx) + reach + 2)
        i0, i1 = max(0, int((py - ys[0]) / dy) - reach), min(len(ys), int((py - ys[0]) / dy) + reach + 2)
        ii, jj = np.nonzero(~field.blocked[i0:i1, j0:j1])
        if not len(ii):
            continue
        ii, jj = ii + i0, jj + j0
        dist = np.hypot(xs[jj] - px, ys[ii] - py)
        order = np.argsort(dist, kind="stable")[:64]
        cand = np.column_stack([xs[jj[order]], ys[ii[order]]])
        ok = free_space.segments_free(np.repeat([[px, py]], len(cand), axis=0), cand)
        if ok.any():
            k = order[int(np.argmax(ok))]
            return int(ii[k]), int(jj[k])
    return None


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
        chain = [self.goal]
        while parent[chain[-1]] >= 0:
            chain.append(int(parent[chain[-1]]))
        chain.reverse()
        chain_arr = np.array(chain, dtype=np.int64)
        return np.column_stack([chain_arr // self.width - 1, chain_arr % self.width - 1])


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
def _value(blocked, term, has_term, xs, ys, k_g, gx, gy, k_r, sx, sy, clamp, width, node):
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
        vs = _value(blocked, term, has_term, xs, ys, k_g, gx, gy, k_r, sx, sy, clamp, width, s)
        vg = _value(blocked, term, has_term, xs, ys, k_g, gx, gy, k_r, sx, sy, clamp, width, g)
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
                v = _value(blocked, term, has_term, xs, ys, k_g, gx, gy, k_r, sx, sy, clamp, width, w)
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
                v = _value(blocked, term, has_term, xs, ys, k_g, gx, gy, k_r, sx, sy, clamp, width, w)
                heap_push(heap_v, heap_n, state, v, w)
                if tracing and v != np.inf:
                    pushed[state[_PUSHED]] = w
                    state[_PUSHED] += 1
            k += 1


def _through_passages(points: np.ndarray, nodes: np.ndarray, passages) -> np.ndarray:
    """Grid path points with a passage's via points inserted wherever the walk crossed one."""
    if not passages or len(nodes) < 2:
        return points
    via: dict = {}
    for a, b, p in passages:
        via.setdefault((a, b), p)
        via.setdefault((b, a), p[::-1])
    out = [points[0]]
    for k in range(1, len(nodes)):
        step = (tuple(nodes[k - 1].tolist()), tuple(nodes[k].tolist()))
        out.extend(via.get(step, ()))
        out.append(points[k])
    return np.array(out, dtype=float)


def _labelled_grid(scenario: Scenario, free_space: FreeSpace, dh: float) -> Grid:
    """The grid for spacing dh with its free nodes' 8-connected component labels."""
    xs, ys, blocked = make_grid(scenario, free_space, dh)
    labels = np.zeros(blocked.shape, dtype=np.int32)
    _label_free(np.ascontiguousarray(blocked), labels)
    return xs, ys, blocked, labels


@njit(cache=True, nogil=True)
def _label_free(blocked, labels):
    """Label the 8-connected parts of the free nodes 1, 2, ... in raster order (0: blocked).

    One raster pass joins each node to its already-seen neighbours (union-find over nodes),
    a second numbers the parts by their first node, as scipy.ndimage.label does.
    """
    ny, nx = blocked.shape
    root = np.empty(ny * nx, dtype=np.int32)
    for i in range(ny):
        for j in range(nx):
            if blocked[i, j]:
                continue
            here = i * nx + j
            up = i > 0 and not blocked[i - 1, j]
            up_left = i > 0 and j > 0 and not blocked[i - 1, j - 1]
            up_right = i > 0 and j + 1 < nx and not blocked[i - 1, j + 1]
            left = j > 0 and not blocked[i, j - 1]
            # Seen neighbours that touch each other are already one part: join only the others.
            if up:
                root[here] = here - nx
            elif up_right:
                root[here] = here - nx + 1
                other = here - nx - 1 if up_left else here - 1 if left else -1
                if other >= 0:
                    r1, r2 = _find(root, here - nx + 1), _find(root, other)
                    if r1 != r2:
                        root[max(r1, r2)] = min(r1, r2)
            elif up_left:
                root[here] = here - nx - 1
            elif left:
                root[here] = here - 1
            else:
                root[here] = here
    number = np.zeros(ny * nx, dtype=np.int32)
    count = 0
    for i in range(ny):
        for j in range(nx):
            if blocked[i, j]:
                continue
            r = _find(root, i * nx + j)
            if number[r] == 0:
                count += 1
                number[r] = count
            labels[i, j] = number[r]


@njit(cache=True, nogil=True)
def _find(root, k):
    while root[k] != k:
        root[k] = root[root[k]]
        k = root[k]
    return k


class DescentSetup(NamedTuple):
    """What a descent ran on: the field's grid, the start's and goal's nodes, the passages, and
    the route points before the start's node and after the goal's (empty unless routed)."""

    field: Field
    start: tuple[int, int]
    goal: tuple[int, int]
    passages: list
    lead_in: np.ndarray
    lead_out: np.ndarray

    def path(self, start, goal, nodes: np.ndarray) -> np.ndarray:
        """The world path start -> goal through a chain of this grid's nodes (and passages)."""
        walk = _through_passages(self.field.node_xy(nodes), nodes, self.passages)
        return np.vstack([start, self.lead_in, walk, self.lead_out, goal])


def dapf_plan(
    scenario: Scenario, free_space: FreeSpace, params: FieldParams, memo: GridMemo | None = None,
    budget: Budget = UNLIMITED, trace: DescentFrom | None = None,
) -> tuple[PlanResult, Field | None]:
    """Field + descent on one grid (`dapf_descent` without its setup)."""
    result, field, _ = dapf_descent(scenario, free_space, params, memo, budget, trace)
    return result, field


def dapf_descent(
    scenario: Scenario, free_space: FreeSpace, params: FieldParams, memo: GridMemo | None = None,
    budget: Budget = UNLIMITED, trace: DescentFrom | None = None,
) -> tuple[PlanResult, Field | None, DescentSetup | None]:
    """Field + descent on one grid, with passages (portals.py) where it does not resolve a neck.

    Neck portals join the two sides of every neck; if start and goal are still apart (or one
    has no node in sight), passages along the free space's own shortest
    route join the grid parts it visits, so DAPF finds a path whenever the free space connects
    start and goal. `memo` (kept while the obstacles stay the same) reuses grids, portals,
    obstacle terms and the route's visibility graph. With `trace` (which end `scenario.start`
    is: "start", or "goal" for the descent from the goal) the result carries its DescentTrace.
    The setup (None where no grid was descended) lets the grid's shortest path
    (gridpath.py) run on the same grid and passages.
    """
    t0 = time.perf_counter()
    start, goal = scenario.start, scenario.goal
    if not free_space.connected(start, goal):
        return not_found("goal is not reachable from start", time.perf_counter() - t0, local_minima=0), None, None
    if tuple(start) == tuple(goal):  # already there: no grid, no walk
        return found_path(np.array([start, goal], dtype=float), time.perf_counter() - t0, local_minima=0, minima=[]), None, None
    memo = memo if memo is not None else GridMemo()
    dh, why = memo.spacing_of(params, lambda: rule_dh(scenario, free_space, params))
    budget.check()
    xs, ys, blocked, labels = memo.grid_of(dh, partial(_labelled_grid, scenario, free_space, dh))
    probe = Field(xs, ys, blocked, {})
    s_node = attach_node(probe, free_space, start)
    g_node = attach_node(probe, free_space, goal)
    # Every neck: the descent may take one where it likes.
    passages, labels = memo.portals_of(dh, partial(grid_portals, xs, ys, blocked, labels, free_space, budget.check))
    lead_in = lead_out = np.zeros((0, 2))
    routed = bool(s_node is None or g_node is None or labels[s_node] != labels[g_node])
    if routed:  # still apart: follow the free space's own route through whatever necks it takes
        route = _route(free_space, memo, start, goal, budget)
        more, labels, (s_node, g_node), (lead_in, lead_out) = route_passages(
            xs, ys, blocked, labels, free_space, route, (s_node, g_node), budget.check,
        )
        passages = [*passages, *more]
        if s_node is None or g_node is None:  # no grid node sees any of it: the route is the path
            return found_path(route, time.perf_counter() - t0, local_minima=0, minima=[], visited=0,
                              params={"dh": dh, "dh_rule": why, "grid": [len(xs), len(ys)]}, routed=True), None, None
    assert s_node is not None and g_node is not None  # attached, or joined through the route
    attractor = (float(xs[g_node[1]]), float(ys[g_node[0]]))
    repeller = (float(xs[s_node[1]]), float(ys[s_node[0]]))
    field = compute_field(
        scenario, free_space, params, dh, dh_rule=why, grid=(xs, ys, blocked), attractor=attractor, repeller=repeller,
        memo=memo,
    )
    budget.check()
    setup = DescentSetup(field, s_node, g_node, passages, lead_in, lead_out)
    nodes, minima, visited, recorded = descend(field, s_node, g_node, budget, passages, trace)
    if nodes is None:  # cannot happen: the labels say the passages join them
        return not_found("the grid and its passages do not join start and goal", time.perf_counter() - t0,
                         local_minima=0, params=field.used), field, setup
    path = setup.path(start, goal, nodes)
    stats = {
        "local_minima": int(len(minima)),
        "minima": field.node_xy(minima).tolist() if len(minima) else [],
        "visited": int(visited),
        "params": field.used,
        "routed": routed,
    }
    result = found_path(path, time.perf_counter() - t0, **stats)
    return (replace(result, traces=(recorded,)) if recorded is not None else result), field, setup


def _route(free_space: FreeSpace, memo: GridMemo, start, goal, budget: Budget) -> np.ndarray:
    """The exact shortest free path start -> goal (the visibility graph and the last route
    kept in `memo`: the descent from the goal reuses the start's, reversed)."""
    key = (tuple(map(float, start)), tuple(map(float, goal)))
    if memo.route is not None and memo.route[0] == key:
        return memo.route[1]
    if memo.route is not None and memo.route[0] == key[::-1]:
        return memo.route[1][::-1].copy()
    if memo.route_graph is None:
        memo.route_graph = VisibilityGraph(free_space)
    result = memo.route_graph.shortest_path(start, goal, budget)
    if not result.found:  # the free space connects them (checked): the VG is exact
        raise RuntimeError(f"no visibility route between connected points: {result.reason}")
    memo.route = (key, result.path)
    return result.path
