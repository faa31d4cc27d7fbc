import itertools

import numpy as np
import pytest
import shapely
from hypothesis import HealthCheck, given, settings, strategies as st
from scipy.sparse.csgraph import dijkstra
from shapely.geometry import LineString, Point, Polygon

from dapf_core.geometry.freespace import build_free_space
from dapf_core.scenarios.random import random_scenario
from dapf_core.scenarios.scenario import ScenarioError, load_scenario, scenario_from_dict
from dapf_core.visibility.graph import VisibilityGraph

from .conftest import STATIC, assert_path_valid, obstacle_union


def brute_force_length(scenario):
    """Independent reference: every vertex, every pair checked with shapely, dense Dijkstra."""
    union = obstacle_union(scenario)
    x0, y0, x1, y1 = scenario.bounds
    if scenario.start == scenario.goal:
        return 0.0 if not Point(scenario.start).relate_pattern(union, "T********") else None
    pts = [scenario.start, scenario.goal]
    for ring in scenario.obstacles:
        pts += [v for v in ring if x0 <= v[0] <= x1 and y0 <= v[1] <= y1]
    pts = list(dict.fromkeys(pts))
    n = len(pts)
    weights = np.zeros((n, n))
    for i, j in itertools.combinations(range(n), 2):
        seg = LineString([pts[i], pts[j]])
        if not seg.relate_pattern(union, "T********"):
            d = float(np.hypot(pts[i][0] - pts[j][0], pts[i][1] - pts[j][1]))
            weights[i, j] = weights[j, i] = max(d, 1e-300)
    dist = dijkstra(weights, directed=False, indices=0)
    return float(dist[1]) if np.isfinite(dist[1]) else None


def square(x, y, s):
    return [[x, y], [x + s, y], [x + s, y + s], [x, y + s]]


@pytest.mark.parametrize("obstacles, start, goal, expected", [
    ([], (0, 0), (3, 4), 5.0),
    ([square(4, 4, 2)], (0, 5), (10, 5), 2 * np.hypot(4, 1) + 2),
    ([square(4, 4, 2)], (4, 0), (6, 10), np.hypot(2, 4) + 6),
    ([square(4, 4, 2)], (4, 4), (6, 6), 4.0),  # corner to opposite corner: around, not through
    ([square(2, 2, 2), square(4, 2, 2)], (3, 1), (5, 5), np.hypot(3, 1) + 2 + np.hypot(1, 1)),  # merged, no seam
    ([square(2, 2, 2), square(4, 4, 2)], (3, 5), (5, 3), np.hypot(2, 2)),  # through the pinch point
])
def test_known_lengths(obstacles, start, goal, expected):
    s = scenario_from_dict({"bounds": [0, 0, 10, 10], "start": list(start), "goal": list(goal), "obstacles": obstacles})
    r = VisibilityGraph(build_free_space(s)).shortest_path(s.start, s.goal)
    assert r.found
    assert_path_valid(s, r.path)
    assert r.length == pytest.approx(expected, rel=1e-12)
    assert r.length == pytest.approx(brute_force_length(s), rel=1e-12)


def test_flush_square_length():
    s = scenario_from_dict({"bounds": [0, 0, 10, 10], "start": [0, 0], "goal": [10, 0], "obstacles": [square(4, 0, 2)]})
    r = VisibilityGraph(build_free_space(s)).shortest_path(s.start, s.goal)
    assert r.length == pytest.approx(np.hypot(4, 2) * 2 + 2, rel=1e-12)


@pytest.mark.parametrize("name", ["u_trap", "maze", "wall_gap", "narrow_passage", "l_shape", "touching_obstacles",
                                  "bounds_crossing", "goal_touching_obstacle", "paper_n10", "empty"])
def test_static_scenarios_match_brute_force(name):
    s = load_scenario(STATIC / f"{name}.json")
    r = VisibilityGraph(build_free_space(s)).shortest_path(s.start, s.goal)
    assert r.found
    assert_path_valid(s, r.path)
    assert r.length == pytest.approx(brute_force_length(s), rel=1e-9)


def test_unreachable():
    s = load_scenario(STATIC / "unreachable.json")
    r = VisibilityGraph(build_free_space(s)).shortest_path(s.start, s.goal)
    assert not r.found and r.length is None and "reachable" in r.reason


@pytest.mark.parametrize("radius", [0.0, 4.0])
def test_reused_graph_gives_the_same_answers_as_fresh_ones(radius):
    """A reused graph expands the nodes it has listed (by `warm` or by an earlier query) over
    their candidate lists, a fresh one scans: both find the same optimum, near and far queries."""
    from dapf_core.geometry.configuration import configuration_space

    s = random_scenario(60, 3)
    fs = build_free_space(configuration_space(s, radius))
    graph = VisibilityGraph(fs)
    rng = np.random.default_rng(1)
    start, goal, asked = rng.uniform(0, 750, 2), rng.uniform(0, 750, 2), 0
    for k in range(24):
        if k % 3:  # a small move of the last query (as a drag), else a new one
            start = start + rng.uniform(-4, 4, 2)
        else:
            start, goal = rng.uniform(0, 750, 2), rng.uniform(0, 750, 2)
        if not (fs.point_is_free(start) and fs.point_is_free(goal)):
            continue
        asked += 1
        reused = graph.shortest_path(start, goal)
        fresh = VisibilityGraph(fs).shortest_path(start, goal)
        assert reused.found == fresh.found
        assert reused.length == pytest.approx(fresh.length, rel=1e-12)
        if k % 2:
            graph.warm()
    assert asked >= 10 and graph._listed.max() >= 0  # the lists were used


def r4(lo, hi):
    return st.floats(lo, hi).map(lambda v: round(v, 4))


@st.composite
def small_scenes(draw):
    obstacles = []
    for _ in range(draw(st.integers(1, 6))):
        kind = draw(st.sampled_from(["rect", "tri", "int"]))
        if kind == "int":  # integer squares: touching, sharing edges, collinear vertices
            x, y, w = draw(st.integers(-1, 9)), draw(st.integers(-1, 9)), draw(st.integers(1, 3))
            obstacles.append(square(x, y, w))
        elif kind == "rect":
            x, y = draw(r4(-1, 9)), draw(r4(-1, 9))
            w, h = draw(r4(0.3, 4)), draw(r4(0.3, 4))
            obstacles.append([[x, y], [x + w, y], [x + w, y + h], [x, y + h]])
        else:
            pts = [[draw(r4(0, 10)), draw(r4(0, 10))] for _ in range(3)]
            if abs(Polygon(pts).area) < 0.05:
                continue
            obstacles.append(pts)
    union = shapely.unary_union([Polygon(o) for o in obstacles]) if obstacles else Polygon()
    ends = []
    for _ in range(2):
        if draw(st.booleans()) and obstacles:  # on an obstacle vertex (inside the bounds)
            o = draw(st.sampled_from(obstacles))
            v = draw(st.sampled_from(o))
            if 0 <= v[0] <= 10 and 0 <= v[1] <= 10 and not union.contains(Point(v)):
                ends.append(v)
                continue
        p = [draw(st.integers(0, 20)) / 2, draw(st.integers(0, 20)) / 2]
        ends.append(p)
    return {"bounds": [0, 0, 10, 10], "start": ends[0], "goal": ends[1], "obstacles": obstacles}


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.filter_too_much])
@given(small_scenes())
def test_matches_brute_force_on_random_small_scenes(doc):
    try:
        s = scenario_from_dict(doc)
    except ScenarioError:
        return
    r = VisibilityGraph(build_free_space(s)).shortest_path(s.start, s.goal)
    expected = brute_force_length(s)
    if expected is None:
        assert not r.found
        return
    assert r.found, r.reason
    assert_path_valid(s, r.path)
    assert r.length == pytest.approx(expected, rel=1e-9, abs=1e-12)


@pytest.mark.parametrize("name", ["u_trap", "maze", "paper_n50", "narrow_passage"])
def test_the_graph_layer_holds_the_optimal_path_and_only_free_bitangent_edges(name):
    """What the app draws as the VG's graph: every edge of the optimal path is one of its edges,
    every edge is free by the exact test, every node lies in the ellipse the search ended with."""
    from dapf_core.geometry.freespace import build_free_space
    from dapf_core.visibility.graph import VisibilityGraph

    scenario = load_scenario(STATIC / f"{name}.json")
    fs = build_free_space(scenario)
    graph = VisibilityGraph(fs)
    vg = graph.shortest_path(scenario.start, scenario.goal)
    layer = graph.layer(scenario.start, scenario.goal, vg.stats.get("bound", vg.length), max_edges=100_000)
    s, g = np.asarray(scenario.start, float), np.asarray(scenario.goal, float)
    assert np.all(np.hypot(*(layer.nodes - s).T) + np.hypot(*(layer.nodes - g).T) <= layer.bound * (1 + 1e-9))
    inner = vg.path[1:-1]
    assert np.all(np.hypot(*(inner - s).T) + np.hypot(*(inner - g).T) <= layer.bound * (1 + 1e-9))
    assert len(layer.nodes) == vg.stats["nodes"] and not layer.truncated
    assert fs.segments_free_exact(layer.edges[:, 0], layer.edges[:, 1]).all()
    edges = {tuple(map(tuple, e)) for e in layer.edges} | {tuple(map(tuple, e[::-1])) for e in layer.edges}
    for a, b in zip(vg.path[:-1], vg.path[1:]):
        assert (tuple(a), tuple(b)) in edges, f"the optimal path's edge {a} -> {b} is not in the layer"
    outline = layer.ellipse()
    assert np.allclose(np.hypot(*(outline - s).T) + np.hypot(*(outline - g).T), layer.bound, rtol=1e-9)
    few = graph.layer(scenario.start, scenario.goal, layer.bound, max_edges=3)
    assert len(few.edges) == min(3, len(layer.edges)) and few.truncated == (len(layer.edges) > 3)


def test_a_dragged_endpoint_gets_the_same_optimum_as_a_fresh_graph():
    """A graph that answered the last query starts its ellipse near that answer: the lengths stay
    those of a graph that never answered anything, also when the endpoint jumps across a wall
    (the last answer plus the move then bounds nothing and the ellipse has to grow)."""
    from dapf_core.maps.generate import family_grid
    from dapf_core.maps.grid import grid_scenario, map_geometry

    grid = family_grid("room-16", 96, 2)
    scenario = grid_scenario(map_geometry(grid, "rooms"), (1.5, 1.5), (94.5, 94.5), "rooms")
    free_space = build_free_space(scenario)
    warm = VisibilityGraph(free_space)
    assert warm.shortest_path(scenario.start, scenario.goal).found
    rng = np.random.default_rng(3)
    free = np.argwhere(~grid.occupied)
    near = free[np.hypot(free[:, 1] - 1.5, free[:, 0] - 1.5) < 20]
    jumps = 0
    for j, i in near[rng.permutation(len(near))[:25]]:
        start = (i + 0.5, j + 0.5)
        before = warm._last[0]
        jumps += not free_space.segment_is_free(before, np.asarray(start))
        got = warm.shortest_path(start, scenario.goal)
        fresh = VisibilityGraph(free_space).shortest_path(start, scenario.goal)
        assert got.found and fresh.found and got.length == pytest.approx(fresh.length, rel=1e-12)
        assert_path_valid(scenario.with_endpoint("start", start), got.path)
    assert jumps >= 3  # some moves crossed a wall
