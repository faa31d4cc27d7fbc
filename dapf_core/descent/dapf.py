"""DAPF (Fig. 2) on one grid: the field, the start's and goal's nodes, passages, the walk, the path.

The walk itself (descend to the goal, escaping local minima over their lowest rim) is
`walk.py`; this module sets it up on the scenario's grid and turns its nodes into a world path
through the passages the grid does not resolve (portals.py), routed when start and goal lie in
different grid parts.
"""

from __future__ import annotations

import time
from dataclasses import replace
from functools import partial
from typing import NamedTuple

import numpy as np

from ..budget import UNLIMITED, Budget
from ..field.memo import GridMemo
from ..field.portals import grid_portals, route_passages
from ..field.potential import Field, compute_field
from ..field.spacing import rule_dh
from ..geometry.freespace import FreeSpace
from ..result import PlanResult, found_path, not_found
from ..scenarios.params import FieldParams
from ..scenarios.scenario import Scenario
from ..visibility.graph import VisibilityGraph
from .labels import labelled_grid
from .trace import DescentFrom
from .walk import descend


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


class DescentMemo(GridMemo):
    """A GridMemo plus the exact route a routed descent follows and the graph it came from (the
    descent from the goal reuses the start's route, reversed)."""

    def __init__(self) -> None:
        super().__init__()
        self.route: tuple[tuple, np.ndarray] | None = None  # (start, goal) and the exact route between them
        self.route_graph: VisibilityGraph | None = None


def dapf_plan(
    scenario: Scenario, free_space: FreeSpace, params: FieldParams, memo: DescentMemo | None = None,
    budget: Budget = UNLIMITED, trace: DescentFrom | None = None,
) -> tuple[PlanResult, Field | None]:
    """Field + descent on one grid (`dapf_descent` without its setup)."""
    result, field, _ = dapf_descent(scenario, free_space, params, memo, budget, trace)
    return result, field


def dapf_descent(
    scenario: Scenario, free_space: FreeSpace, params: FieldParams, memo: DescentMemo | None = None,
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
    memo = memo if memo is not None else DescentMemo()
    dh, why = memo.spacing_of(params, lambda: rule_dh(scenario, free_space, params))
    budget.check()
    xs, ys, blocked, labels = memo.grid_of(dh, partial(labelled_grid, scenario, free_space, dh))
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


def _route(free_space: FreeSpace, memo: DescentMemo, start, goal, budget: Budget) -> np.ndarray:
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
