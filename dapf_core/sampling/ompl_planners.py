"""PRM*, RRT* and Informed RRT* from OMPL, planning in dapf's exact free space.

OMPL samples and searches; every state it keeps passes `FreeSpace.point_is_free` and every
motion `FreeSpace.segment_is_free` (the compiled exact segment test), so each returned path is
collision-free by dapf's own predicates. Each planner stops at its time budget (or after a cap
of motion checks, see SamplingOptions); OMPL's RNG is seeded per run, so a run capped by checks
repeats exactly. PRM* grows its roadmap in this thread (OMPL's threaded `solve` could not call
back into Python), joins start and goal through OMPL, and answers the roadmap's shortest path.
OMPL's log is silenced unless DAPF_OMPL_LOG is set. Needs the optional extra `sampling`.
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..geometry.freespace import FreeSpace
from ..result import PlanResult, found_path, not_found
from .clearance import path_clearance
from .options import SamplingOptions

OMPL_CLASSES = {"prm_star": "PRMstar", "rrt_star": "RRTstar", "informed_rrt_star": "InformedRRTstar"}

_validator: Any = None  # the MotionValidator subclass, made on first use (it needs OMPL imported)


def _ompl():
    """OMPL's base, geometric and util modules, with its log silenced unless DAPF_OMPL_LOG is set."""
    from ompl import base as ob, geometric as og, util as ou

    ou.setLogLevel(ou.LOG_INFO if os.environ.get("DAPF_OMPL_LOG") else ou.LOG_NONE)
    return ob, og, ou


def _validator_class(ob):
    """A MotionValidator asking dapf's exact segment test, counting its checks."""
    global _validator
    if _validator is None:
        class ExactMotionValidator(ob.MotionValidator):
            def __init__(self, si, free_space: FreeSpace):
                super().__init__(si)
                self.free_space = free_space
                self.checks = 0

            def checkMotion(self, s1, s2, *last_valid) -> bool:  # noqa: N802 (OMPL's name)
                self.checks += 1
                return self.free_space.segment_is_free((s1[0], s1[1]), (s2[0], s2[1]))

        _validator = ExactMotionValidator
    return _validator


@dataclass(frozen=True, eq=False)
class SearchGraph:
    """What a sampling planner built, for display: nodes (N, 2) and edges (E, 2) node indices
    (RRT*'s tree, PRM*'s roadmap), each edge once."""

    nodes: np.ndarray
    edges: np.ndarray


def _states(states) -> np.ndarray:
    return np.array([(s[0], s[1]) for s in states], dtype=float).reshape(-1, 2)


def _search_graph(data) -> SearchGraph:
    """OMPL's PlannerData as arrays (edges of both directions kept once)."""
    n = data.numVertices()
    nodes = _states(data.getVertex(v).getState() for v in range(n))
    pairs = [(v, int(w)) for v in range(n) for w in data.getEdges(v)]
    edges = np.array(pairs, dtype=np.int64).reshape(-1, 2)
    edges = np.unique(np.sort(edges, axis=1), axis=0) if len(edges) else edges
    return SearchGraph(nodes, edges)


def sampling_plan(kind: str, free_space: FreeSpace, start, goal, options: SamplingOptions,
                  seconds: float | None = None) -> PlanResult:
    """Plan start -> goal with OMPL's planner `kind` (a key of OMPL_CLASSES).

    `seconds` (default options.seconds) is the budget of the search; the simplifier runs after
    it. Returns the raw path as `path` and in stats: seed, simplified_length, simplified_path,
    clearance (of the raw path), checks (motion checks), vertices (of the tree or roadmap).
    """
    return sampling_search(kind, free_space, start, goal, options, seconds)[0]


def sampling_search(kind: str, free_space: FreeSpace, start, goal, options: SamplingOptions,
                    seconds: float | None = None) -> tuple[PlanResult, SearchGraph | None]:
    """`sampling_plan`'s result and the tree or roadmap the planner built (None when it did not run)."""
    t0 = time.perf_counter()
    budget = options.seconds if seconds is None else seconds
    stats: dict[str, Any] = {"seed": options.seed, "budget": budget, "simplified_length": None, "clearance": None}
    s, g = np.asarray(start, dtype=float), np.asarray(goal, dtype=float)
    for name, p in (("start", s), ("goal", g)):
        if not free_space.point_is_free(p):
            return not_found(f"{name} is not in free space", time.perf_counter() - t0, **stats), None
    ob, og, ou = _ompl()
    ou.RNG.setSeed(int(options.seed) + 1)  # OMPL takes seed 0 as 'choose one'
    x0, y0, x1, y1 = free_space.bounds
    space = ob.RealVectorStateSpace(2)
    bounds = ob.RealVectorBounds(2)
    bounds.setLow(0, x0)
    bounds.setLow(1, y0)
    bounds.setHigh(0, x1)
    bounds.setHigh(1, y1)
    space.setBounds(bounds)
    si = ob.SpaceInformation(space)
    si.setStateValidityChecker(lambda state: free_space.point_is_free((state[0], state[1])))
    validator = _validator_class(ob)(si, free_space)
    si.setMotionValidator(validator)
    si.setup()
    a, b = si.allocState(), si.allocState()
    a[0], a[1], b[0], b[1] = float(s[0]), float(s[1]), float(g[0]), float(g[1])
    pdef = ob.ProblemDefinition(si)
    pdef.setStartAndGoalStates(a, b)
    pdef.setOptimizationObjective(ob.PathLengthOptimizationObjective(si))
    planner = getattr(og, OMPL_CLASSES[kind])(si)
    planner.setProblemDefinition(pdef)
    planner.setup()
    deadline = time.perf_counter() + budget
    cap = options.checks
    ptc = ob.PlannerTerminationCondition(
        lambda: time.perf_counter() >= deadline or (cap is not None and validator.checks >= cap))
    if kind == "prm_star":
        planner.growRoadmapPtc(ptc)
        planner.solve(ob.plannerAlwaysTerminatingCondition())  # adds and joins start and goal only
    else:
        planner.solve(ptc)
    data = ob.PlannerData(si)
    planner.getPlannerData(data)
    graph = _search_graph(data)
    if kind == "prm_star":
        path = _roadmap_path(graph, data)
    else:
        path = _states(pdef.getSolutionPath().getStates()) if pdef.hasExactSolution() else None
    search_seconds = time.perf_counter() - t0
    stats.update(checks=validator.checks, vertices=len(graph.nodes))
    if path is None or len(path) < 2 or tuple(path[0]) != tuple(s) or tuple(path[-1]) != tuple(g):
        stop = f"{cap} motion checks" if cap is not None and validator.checks >= cap else f"{budget:g} s"
        return not_found(f"no path found within the budget of {stop}", search_seconds, **stats), graph
    simplified = path
    t1 = time.perf_counter()
    if options.simplify:
        geometric = og.PathGeometric(si)
        for row in path:
            state = si.allocState()
            state[0], state[1] = float(row[0]), float(row[1])
            geometric.append(state)
        og.PathSimplifier(si).simplifyMax(geometric)
        simplified = _states(geometric.getStates())
        if len(simplified) < 2 or tuple(simplified[0]) != tuple(s) or tuple(simplified[-1]) != tuple(g):
            simplified = path  # never report a simplification that lost an end
    stats.update(simplified_length=float(np.hypot(*np.diff(simplified, axis=0).T).sum()),
                 simplified_path=simplified.tolist(), simplify_seconds=round(time.perf_counter() - t1, 6),
                 clearance=path_clearance(free_space, path))
    return found_path(path, search_seconds, **stats), graph


def _roadmap_path(graph: SearchGraph, data) -> np.ndarray | None:
    """The shortest start -> goal path over PRM*'s roadmap (Euclidean edge lengths)."""
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import dijkstra

    n, xy, e = len(graph.nodes), graph.nodes, graph.edges
    if not (data.numStartVertices() and data.numGoalVertices()) or not len(e):
        return None
    weight = np.maximum(np.hypot(*(xy[e[:, 0]] - xy[e[:, 1]]).T), 1e-300)  # an explicit zero would read as no edge
    matrix = csr_matrix((weight, (e[:, 0], e[:, 1])), shape=(n, n))
    src, dst = data.getStartIndex(0), data.getGoalIndex(0)
    dist, pred = dijkstra(matrix, directed=False, indices=src, return_predecessors=True)
    if not np.isfinite(dist[dst]):
        return None
    order = [dst]
    while order[-1] != src:
        order.append(int(pred[order[-1]]))
    return xy[order[::-1]]
