"""The readable references (dapf_core/reference) against the compiled kernels, step by step.

The descent: the same visits, parents, seen points and escapes as the trace the compiled walk
records, passages and routed scenes included; the classic walk: the same nodes and stuck node;
pruning: the same kept waypoints; the grid's A*: the same path (ties are deterministic in both:
the lower vertex number first), its length checked against scipy's Dijkstra. On the bundled
scenes, neck scenes that route, and random grids with ties and random passages."""

import doctest
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from dapf_core import reference
from dapf_core.descent.classic import classic_plan, compiled_walk
from dapf_core.descent.dapf import DescentSetup, attach_node, dapf_descent
from dapf_core.descent.gridpath import NeckGraph, grid_shortest_path, neck_graph
from dapf_core.descent.walk import descend
from dapf_core.field.portals import NECK_CELLS
from dapf_core.field.potential import Field, compute_field, perimeter_points
from dapf_core.geometry.freespace import build_free_space
from dapf_core.geometry.necks import neck_waypoints
from dapf_core.paths.prune import prune
from dapf_core.scenarios.families import family_scene as neck_scene
from dapf_core.scenarios.params import FieldParams
from dapf_core.scenarios.random import random_scenario
from dapf_core.scenarios.scenario import load_scenario

from .conftest import STATIC, assert_path_valid, examples

BUNDLED = sorted(p.stem for p in STATIC.glob("*.json"))
ROUTED = [("slit", 2), ("slit", 4), ("rooms", 1), ("rooms", 10)]  # start and goal joined by route passages
NECKS = [("slit", 0), ("slit", 9), ("rooms", 0), ("pinch", 8), ("pinch", 11), ("maze", 5), ("maze", 10)]  # neck portals only


def descent_of(scenario, backwards: bool = False):
    """(free space, traced DAPF result, setup) of one descent, from the goal when `backwards`."""
    if backwards:
        scenario = replace(scenario, start=scenario.goal, goal=scenario.start)
    free_space = build_free_space(scenario)
    result, _, setup = dapf_descent(scenario, free_space, FieldParams.from_scenario(scenario), trace="start")
    return free_space, result, setup


def pairs(passages):
    return [(a, b) for a, b, _ in passages]


def ij_to_xy(nodes):
    """(i, j) nodes as the trace's (ix, iy) rows."""
    return np.array([(j, i) for i, j in nodes], dtype=np.int64).reshape(-1, 2)


def assert_same_descent(trace, ref: reference.Descent):
    np.testing.assert_array_equal(trace.visits, ij_to_xy(ref.visits))
    np.testing.assert_array_equal(trace.parents, ref.parents)
    assert trace.reached == ref.reached
    assert dict(zip(map(tuple, trace.seen.tolist()), trace.seen_at.tolist())) == dict(
        zip(map(tuple, ij_to_xy(ref.seen).tolist()), ref.seen_at))
    assert len(trace.escapes) == len(ref.minima)
    for e, m in zip(trace.escapes, ref.minima):
        assert e.at == (m.x_l[1], m.x_l[0]) and e.basin_potential == m.potential and e.step == m.step
        assert e.spill_at == (None if m.rim is None else (m.rim[1], m.rim[0]))
        assert (e.spill_potential, e.spill_step) == (m.rim_potential, m.rim_step)


def check_descent(scenario, backwards: bool = False):
    """The compiled descent's trace and path equal the reference's on the setup DAPF built."""
    _, result, setup = descent_of(scenario, backwards)
    if setup is None:
        pytest.skip(f"no grid descent: {result.reason or 'the route is the path'}")
    ref = reference.dapf_descent(setup.field.potential, setup.start, setup.goal, pairs(setup.passages))
    assert ref.reached and result.found
    assert_same_descent(result.traces[0], ref)
    nodes, minima, visited, _ = descend(setup.field, setup.start, setup.goal, portals=setup.passages)  # untraced
    np.testing.assert_array_equal(nodes, np.array(ref.path()))
    assert visited == len(ref.visits) and len(minima) == len(ref.minima) == result.stats["local_minima"]
    np.testing.assert_array_equal(minima.reshape(-1, 2), np.array([m.x_l for m in ref.minima]).reshape(-1, 2))
    return result, setup, ref


@pytest.mark.parametrize("name", BUNDLED)
def test_descent_is_fig2_on_the_bundled_scenes(name):
    check_descent(load_scenario(STATIC / f"{name}.json"))


@pytest.mark.parametrize("name", ["u_trap", "maze", "narrow_passage", "pinch_wall"])
def test_descent_from_the_goal_is_fig2_too(name):
    check_descent(load_scenario(STATIC / f"{name}.json"), backwards=True)


def crossings(setup: DescentSetup, ref: reference.Descent) -> int:
    """How many passages the reference's path steps across (0: the case would not test them)."""
    path = ref.path()
    steps = set(zip(path[:-1], path[1:]))
    return sum((a, b) in steps or (b, a) in steps for a, b in pairs(setup.passages))


@pytest.mark.parametrize(("family", "seed"), ROUTED)
def test_routed_descents_are_fig2_with_route_passages(family, seed):
    result, setup, ref = check_descent(neck_scene(family, seed))
    assert result.stats["routed"] and crossings(setup, ref) >= 1


@pytest.mark.parametrize(("family", "seed"), NECKS)
def test_descents_through_neck_portals_are_fig2(family, seed):
    result, setup, ref = check_descent(neck_scene(family, seed))
    assert not result.stats["routed"] and crossings(setup, ref) >= 1


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_descents_of_seeded_random_scenes_are_fig2(seed):
    scenario = random_scenario(60, seed=seed, rotated=seed == 2)
    check_descent(scenario)
    check_descent(scenario, backwards=True)


def random_field(seed: int, ny: int, nx: int, tied: bool) -> Field:
    """A grid with random walls and a random obstacle term; `tied`: whole-number potentials only
    (no goal or start term), so many neighbours tie."""
    rng = np.random.default_rng(seed)
    xs, ys = np.arange(nx) * 1.5, np.arange(ny) * 1.0
    blocked = rng.random((ny, nx)) < 0.25
    term = rng.integers(0, 4, (ny, nx)).astype(float) if tied else rng.random((ny, nx))
    gains = (0.0, 0.0, 0.0) if tied else (1.0, float(xs[-1]), float(ys[-1]))
    return Field(xs, ys, blocked, {}, gains, (0.0 if tied else 0.3, 0.0, 0.0, 0.5), term)


def free_nodes(field: Field, rng, count: int):
    ii, jj = np.nonzero(~field.blocked)
    pick = rng.choice(len(ii), size=min(count, len(ii)), replace=False)
    return [(int(ii[k]), int(jj[k])) for k in pick]


@settings(max_examples=examples(100), deadline=None)
@given(seed=st.integers(0, 2**31 - 1), tied=st.booleans(), ny=st.integers(2, 30), nx=st.integers(2, 30),
       n_portals=st.integers(0, 6))
def test_descent_on_random_grids_with_ties_and_passages(seed, tied, ny, nx, n_portals):
    field = random_field(seed, ny, nx, tied)
    rng = np.random.default_rng(seed + 1)
    nodes = free_nodes(field, rng, 2 + 2 * n_portals)
    if len(nodes) < 2:
        return
    s, g, ends = nodes[0], nodes[1], nodes[2:]
    portals = [(a, b, ((0.0, 0.0),)) for a, b in zip(ends[0::2], ends[1::2])]
    path, minima, visited, trace = descend(field, s, g, portals=portals, trace="start")
    ref = reference.dapf_descent(field.potential, s, g, pairs(portals))
    assert_same_descent(trace, ref)
    assert (path is None) == (not ref.reached) and visited == len(ref.visits)
    if path is not None:
        np.testing.assert_array_equal(path, np.array(ref.path()))


# The classic walk


def test_the_students_first_experiment_runs_as_written():
    """The example in dapf_core/reference/__init__.py: the classic walk sticks in the U, DAPF escapes."""
    failed, tried = doctest.testmod(reference, verbose=False)
    assert tried >= 8 and failed == 0


@pytest.mark.parametrize("name", ["u_trap", "l_shape", "maze", "paper_n50", "narrow_passage", "wall_gap", "empty"])
def test_classic_walk_is_the_textbook_steepest_descent(name):
    scenario = load_scenario(STATIC / f"{name}.json")
    free_space, _, setup = descent_of(scenario)
    field = setup.field
    s, g = attach_node(field, free_space, scenario.start), attach_node(field, free_space, scenario.goal)
    walk, reached = reference.classic_walk(field.potential, s, g)
    nodes, compiled_reached = compiled_walk(field, s, g)
    np.testing.assert_array_equal(nodes, np.array(walk))
    assert reached == compiled_reached
    result = classic_plan(scenario, free_space, field)
    assert result.found == reached
    if not reached:  # where the planner says it stuck: the reference's last node, a local minimum
        assert result.stats["stuck_at"] == field.node_xy(np.array(walk[-1])).ravel().tolist()
        i, j = walk[-1]
        v = field.potential
        assert np.all(v[max(i - 1, 0) : i + 2, max(j - 1, 0) : j + 2] >= v[i, j])


def test_some_classic_walks_stall_and_some_arrive():
    outcomes = set()
    for name in ("u_trap", "empty"):
        scenario = load_scenario(STATIC / f"{name}.json")
        free_space, _, setup = descent_of(scenario)
        s, g = (attach_node(setup.field, free_space, p) for p in (scenario.start, scenario.goal))
        outcomes.add(reference.classic_walk(setup.field.potential, s, g)[1])
    assert outcomes == {True, False}


@settings(max_examples=examples(100), deadline=None)
@given(seed=st.integers(0, 2**31 - 1), tied=st.booleans(), ny=st.integers(1, 30), nx=st.integers(1, 30))
def test_classic_walk_on_random_grids_with_ties(seed, tied, ny, nx):
    field = random_field(seed, ny, nx, tied)
    nodes = free_nodes(field, np.random.default_rng(seed + 1), 2)
    if len(nodes) < 2:
        return
    walk, reached = reference.classic_walk(field.potential, nodes[0], nodes[1])
    compiled, compiled_reached = compiled_walk(field, nodes[0], nodes[1])
    np.testing.assert_array_equal(compiled, np.array(walk))
    assert reached == compiled_reached


def test_the_field_is_eqs_1_to_4_summed_directly():
    """The paper's field (full-range 1/r, summed by FFT over perimeter points binned to nodes)
    equals the direct sum of eqs. 1-4 over the same points."""
    scenario = load_scenario(STATIC / "u_trap.json")
    params = FieldParams(field="paper", dh=scenario.width / 40)
    field = compute_field(scenario, build_free_space(scenario), params, params.dh)
    dx, dy = field.spacing
    points, _ = perimeter_points(scenario, params.dh, params.p)
    j = np.rint((points[:, 0] - field.xs[0]) / dx).astype(int)
    i = np.rint((points[:, 1] - field.ys[0]) / dy).astype(int)
    inside = (i >= 0) & (i < len(field.ys)) & (j >= 0) & (j < len(field.xs))
    sources = np.column_stack([field.xs[j[inside]], field.ys[i[inside]]])
    k_g, gx, gy = field.attractor
    k_r, sx, sy, r_min = field.repeller
    v = reference.potential(field.xs, field.ys, (gx, gy), (sx, sy), sources, k_g, k_r, field.used["obstacle_gain"], r_min)
    free = ~field.blocked
    assert free.sum() > 100 and len(sources) > 50
    np.testing.assert_allclose(v[free], field.potential[free], rtol=1e-9)


# Pruning


def segment_free(free_space):
    return lambda a, b: bool(free_space.segments_free(a[None], b[None], ends_free=True)[0])


@pytest.mark.parametrize("name", ["u_trap", "l_shape", "maze", "paper_n100", "narrow_passage", "pinch_wall", "dense_n150"])
def test_pruning_keeps_the_waypoints_fig4_keeps(name):
    scenario = load_scenario(STATIC / f"{name}.json")
    free_space, result, _ = descent_of(scenario)
    kept = reference.prune(result.path, segment_free(free_space))
    np.testing.assert_array_equal(prune(result.path, free_space), kept)
    assert 2 <= len(kept) < len(result.path)
    assert_path_valid(scenario, kept)


@settings(max_examples=examples(50), deadline=None)
@given(seed=st.integers(0, 2**31 - 1), n=st.integers(0, 40))
def test_pruning_random_polylines_of_free_points(seed, n):
    """Any polyline (not only descents): the same kept waypoints, each step over a free segment."""
    scenario = random_scenario(30, seed=seed)
    free_space = build_free_space(scenario)
    rng = np.random.default_rng(seed)
    x0, y0, x1, y1 = scenario.bounds
    points = rng.uniform([x0, y0], [x1, y1], (4 * n + 4, 2))
    path = points[free_space.points_free(points)][:n]
    kept = reference.prune(path, segment_free(free_space))
    np.testing.assert_array_equal(prune(path, free_space), kept)
    if len(path):
        assert np.array_equal(kept[0], path[0]) and np.array_equal(kept[-1], path[-1])


# The grid's A*


def reference_links(passages, necks: NeckGraph):
    """gridpath's extra edges as the reference's links: passages, neck point-node, neck point-point."""
    return ([(a, b, via) for a, b, via in passages] + [((int(i), int(j)), int(k), ()) for k, i, j in necks.nodes]
            + [(int(a), int(b), ()) for a, b in necks.links])


def check_grid_search(setup: DescentSetup, start, goal, necks: NeckGraph):
    field = setup.field
    found = reference.grid_a_star(field.blocked, field.xs, field.ys, setup.start, setup.goal, necks.points,
                                  reference_links(setup.passages, necks))
    compiled = grid_shortest_path(setup, start, goal, necks)
    assert (compiled is None) == (found is None)
    if found is None:
        return None
    inner = compiled[1 + len(setup.lead_in) : len(compiled) - 1 - len(setup.lead_out)]
    np.testing.assert_array_equal(inner, found.points)  # the same path: ties broken the same way
    steps = np.hypot(*np.diff(found.points, axis=0).T).sum()
    assert found.length == pytest.approx(steps, rel=1e-12)
    return found


@pytest.mark.parametrize("case", [("static", "maze"), ("static", "u_trap"), ("static", "narrow_passage"),
                                  ("static", "pinch_wall"), ("rooms", 56), ("maze", 73), *ROUTED],
                         ids=lambda c: f"{c[0]}-{c[1]}")
def test_grid_search_is_a_star_over_the_grid_passages_and_necks(case):
    scenario = load_scenario(STATIC / f"{case[1]}.json") if case[0] == "static" else neck_scene(*case)
    free_space, result, setup = descent_of(scenario)
    width = NECK_CELLS * max(setup.field.spacing)
    link = 10.0 * width  # as the pipeline joins neck points
    necks = neck_graph(setup.field, neck_waypoints(free_space, width, link), free_space, link)
    found = check_grid_search(setup, scenario.start, scenario.goal, necks)
    assert found is not None
    world = np.vstack([scenario.start, setup.lead_in, found.points, setup.lead_out, scenario.goal])
    assert_path_valid(scenario, world)
    # The descent's walk is a way over the same graph: the shortest one is no longer.
    raw = setup.path(scenario.start, scenario.goal, descend(setup.field, setup.start, setup.goal, portals=setup.passages)[0])
    walk = raw[1 + len(setup.lead_in) : len(raw) - 1 - len(setup.lead_out)]
    assert found.length <= np.hypot(*np.diff(walk, axis=0).T).sum() * (1 + 1e-12)


@settings(max_examples=examples(100), deadline=None)
@given(seed=st.integers(0, 2**31 - 1), ny=st.integers(2, 25), nx=st.integers(2, 25), n_links=st.integers(0, 8),
       n_points=st.integers(0, 4))
def test_grid_search_on_random_grids_with_links(seed, ny, nx, n_links, n_points):
    """Uniform grids tie everywhere (many equally short ways): the compiled search and the
    reference still give the same one, and its length is scipy's Dijkstra distance."""
    rng = np.random.default_rng(seed)
    xs, ys = np.arange(nx) * 2.0, np.arange(ny) * 1.0
    field = Field(xs, ys, rng.random((ny, nx)) < 0.3, {})
    nodes = free_nodes(field, rng, 2 + 2 * n_links)
    if len(nodes) < 2:
        return
    ends = nodes[2:]
    passages = [(a, b, tuple(map(tuple, rng.uniform(0, 10, (int(rng.integers(0, 3)), 2)))))
                for a, b in zip(ends[0::2], ends[1::2])]
    points = rng.uniform(0, 2 * nx, (n_points, 2))
    at = free_nodes(field, rng, 2 * n_points)
    neck_nodes = np.array([(k % n_points, i, j) for k, (i, j) in enumerate(at)], dtype=np.int64).reshape(-1, 3)
    neck_links = np.array([(a, b) for a in range(n_points) for b in range(a + 1, n_points) if rng.random() < 0.5],
                          dtype=np.int64).reshape(-1, 2)
    necks = NeckGraph(points, neck_nodes, neck_links)
    empty = np.zeros((0, 2))
    setup = DescentSetup(field, nodes[0], nodes[1], passages, empty, empty)
    found = check_grid_search(setup, field.node_xy(np.array(nodes[0]))[0], field.node_xy(np.array(nodes[1]))[0], necks)
    assert (found is None) == np.isinf(dijkstra_distance(field, nodes[0], nodes[1], passages, necks))
    if found is not None:
        assert found.length == pytest.approx(dijkstra_distance(field, nodes[0], nodes[1], passages, necks), rel=1e-12)


def dijkstra_distance(field: Field, start, goal, passages, necks: NeckGraph) -> float:
    """The shortest start-goal distance over the same graph, by scipy (independent of both)."""
    ny, nx = field.shape
    size = ny * nx
    weight: dict[tuple[int, int], float] = {}  # the shortest edge between each pair (coo would add repeats)
    dx, dy = field.spacing

    def add(u, v, w):
        key = (min(u, v), max(u, v))
        weight[key] = min(weight.get(key, np.inf), max(w, 1e-300))  # csgraph drops explicit zeros

    for i, j in zip(*np.nonzero(~field.blocked)):
        for di, dj in ((0, 1), (1, 0), (1, 1), (1, -1)):
            a, b = i + di, j + dj
            if 0 <= a < ny and 0 <= b < nx and not field.blocked[a, b]:
                add(i * nx + j, a * nx + b, float(np.hypot(di * dy, dj * dx)))

    def xy(v):
        return np.array([field.xs[v % nx], field.ys[v // nx]]) if v < size else necks.points[v - size]

    def edge(u, v, via=()):
        poly = np.vstack([xy(u), np.asarray(via, float).reshape(-1, 2), xy(v)])
        add(u, v, float(np.hypot(*np.diff(poly, axis=0).T).sum()))

    for (ai, aj), (bi, bj), via in passages:
        edge(ai * nx + aj, bi * nx + bj, via)
    for k, i, j in necks.nodes:
        edge(i * nx + j, size + k)
    for a, b in necks.links:
        edge(size + a, size + b)
    total = size + len(necks.points)
    (rows, cols), weights = (zip(*weight) if weight else ((), ())), list(weight.values())
    graph = coo_matrix((weights, (rows, cols)), shape=(total, total)).tocsr()
    return float(dijkstra(graph, directed=False, indices=start[0] * nx + start[1])[goal[0] * nx + goal[1]])
