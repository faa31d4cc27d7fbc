import numpy as np
import pytest
from hypothesis import assume, given, settings, strategies as st
from shapely.geometry import LineString, Point

from dapf_core.geometry.edgegrid import FREE, UNSURE
from dapf_core.geometry.freespace import build_free_space
from dapf_core.scenarios.scenario import ScenarioError, scenario_from_dict

from .conftest import examples, obstacle_union


def sq(x, y, s):
    return [[x, y], [x + s, y], [x + s, y + s], [x, y + s]]


def space(obstacles, bounds=(0, 0, 10, 10)):
    s = scenario_from_dict({"bounds": list(bounds), "start": [bounds[0], bounds[1]], "goal": [bounds[2], bounds[3]],
                            "obstacles": obstacles})
    return s, build_free_space(s)


@pytest.mark.parametrize("a, b, free", [
    ((1, 2), (7, 2), True),       # along the bottom edges of two squares
    ((1, 1), (2, 2), True),       # ends on a vertex from outside
    ((0, 4), (4, 0), True),       # grazes the vertex (2, 2) from outside
    ((2, 2), (3, 3), False),      # from a vertex into the polygon
    ((2, 2), (4, 4), False),      # the diagonal through two corners
    ((4, 2), (4, 4), False),      # along the seam of two squares sharing an edge
    ((4, 1), (4, 5), False),      # across the seam, through both
    ((1, 3), (9, 3), False),      # straight through
    ((0, 0), (0, 10), True),      # along the bounds
    ((6, 1), (7, 2), True),       # ends on a corner of the merged block
    ((6, 8), (7, 7), True),       # touches the corner of the small square
    ((7, 7), (8, 8), False),      # the small square's diagonal
    ((5, 5), (5, 5), True),       # a free point
    ((3, 3), (3, 3), False),      # a point inside
])
def test_hand_made_segments(a, b, free):
    _, fs = space([sq(2, 2, 2), sq(4, 2, 2), sq(7, 7, 1)])
    assert fs.segment_is_free(a, b) is free


def test_corner_touching_squares_leave_a_pinch_point():
    _, fs = space([sq(2, 2, 2), sq(4, 4, 2)])
    assert fs.segment_is_free((3, 5), (5, 3))  # through the shared corner (4, 4): touches only
    assert not fs.segment_is_free((3, 3.5), (5, 4.5))
    assert fs.connected((3, 5), (5, 3))


def test_obstacles_crossing_the_bounds_block_the_bound_line():
    _, fs = space([[[-1, 4], [3, 4], [3, 6], [-1, 6]]])
    assert not fs.segment_is_free((0, 1), (0, 9))
    assert fs.segment_is_free((0, 1), (0, 4))
    assert not fs.point_is_free((0, 5))


def test_unreachable_region():
    walls = [[[4, 4], [6, 4], [6, 4.5], [4, 4.5]], [[4, 5.5], [6, 5.5], [6, 6], [4, 6]],
             [[4, 4.5], [4.5, 4.5], [4.5, 5.5], [4, 5.5]], [[5.5, 4.5], [6, 4.5], [6, 5.5], [5.5, 5.5]]]
    _, fs = space(walls)
    assert fs.point_is_free((5, 5))
    assert not fs.connected((1, 1), (5, 5))
    assert fs.connected((1, 1), (9, 9))


@st.composite
def integer_scenes(draw):
    obstacles = []
    for _ in range(draw(st.integers(1, 5))):
        x, y = draw(st.integers(0, 8)), draw(st.integers(0, 8))
        w, h = draw(st.integers(1, 3)), draw(st.integers(1, 3))
        if draw(st.booleans()):
            obstacles.append([[x, y], [x + w, y], [x + w, y + h], [x, y + h]])
        else:
            obstacles.append([[x, y], [x + w, y], [x, y + h]])
    return obstacles


@settings(max_examples=examples(60), deadline=None)
@given(integer_scenes(), st.integers(0, 2**31 - 1))
def test_segments_match_shapely_on_degenerate_integer_scenes(obstacles, seed):
    try:
        s, fs = space(obstacles)
    except ScenarioError:  # an obstacle covers the fixed start or goal corner: not a scene
        assume(False)
    union = obstacle_union(s)
    rng = np.random.default_rng(seed)
    pts = rng.integers(0, 11, size=(400, 4)).astype(float) / rng.choice([1.0, 2.0])
    a, b = pts[:, :2], pts[:, 2:]
    mine = fs.segments_free(a, b)
    for k in range(len(a)):
        geom = LineString([a[k], b[k]]) if tuple(a[k]) != tuple(b[k]) else Point(a[k])
        expected = not geom.relate_pattern(union, "T********") and not Point(a[k]).relate_pattern(union, "T********")
        assert mine[k] == expected, (a[k], b[k])


def test_neck_points_are_pinches_and_midpoints_of_narrow_gaps():
    doc = {"bounds": [0, 0, 100, 100], "start": [5, 5], "goal": [95, 95], "obstacles": [
        [[20, 20], [40, 20], [40, 40], [20, 40]],
        [[40.5, 20], [60, 20], [60, 40], [40.5, 40]],  # 0.5 from the first along x = 40..40.5
        [[60, 40], [80, 40], [80, 60], [60, 60]],  # touches the second at the corner (60, 40)
    ]}
    fs = build_free_space(scenario_from_dict(doc))
    np.testing.assert_array_equal(fs.pinch_points, [[60.0, 40.0]])
    necks = fs.neck_points(1.0)
    assert [60.0, 40.0] in necks.tolist()
    gap = necks[(np.abs(necks[:, 0] - 40.25) < 1e-12)]
    assert len(gap) >= 1 and ((gap[:, 1] >= 20) & (gap[:, 1] <= 40)).all()
    assert fs.points_free(necks).all()
    assert fs.neck_points(0.4).tolist() == [[60.0, 40.0]]  # the 0.5 gap is wider than 0.4


@settings(max_examples=examples(60), deadline=None)
@given(integer_scenes(), st.integers(0, 2**31 - 1))
def test_compiled_edge_grid_agrees_with_the_exact_path(obstacles, seed):
    """Every FREE / BLOCKED of the compiled test equals the exact numpy path; UNSURE defers to it."""
    try:
        _, fs = space(obstacles)
    except ScenarioError:
        assume(False)
    rng = np.random.default_rng(seed)
    verts = fs.vertices
    pts = rng.integers(0, 11, size=(300, 4)).astype(float) / rng.choice([1.0, 2.0, 3.0])
    a = np.vstack([pts[:, :2], verts[rng.integers(len(verts), size=200)]])
    b = np.vstack([pts[:, 2:], verts[rng.integers(len(verts), size=200)]])
    exact = fs.segments_free_exact(a, b)
    status = fs.edge_grid.segments(a, b)
    decided = status != UNSURE
    assert np.array_equal(status[decided] == FREE, exact[decided])
    assert np.array_equal(fs.segments_free(a, b), exact)
    on_vertices = slice(300, None)  # ring vertices are free: the caller may say so
    assert np.array_equal(fs.segments_free(a[on_vertices], b[on_vertices], ends_free=True), exact[on_vertices])
    points = np.vstack([a, b, rng.uniform(-1, 11, size=(200, 2))])
    assert np.array_equal(fs.points_free(points), fs.points_free_exact(points))


def test_compiled_test_defers_pinch_points_and_float_doubt_to_the_exact_path():
    _, fs = space([sq(2, 2, 2), sq(4, 4, 2)])  # a pinch point at (4, 4)
    status = fs.edge_grid.segments(np.array([[3.0, 5.0], [1.0, 1.0]]), np.array([[5.0, 3.0], [1.5, 9.0]]))
    assert status.tolist() == [UNSURE, FREE]
    # Ends rounded onto (or a hair beside) an edge that is not axis-parallel: the float filter
    # cannot always tell which side, and must say so rather than guess.
    _, thin = space([[[1.0, 1.0], [9.0, 1.0 + 1.0 / 3.0], [9.0, 2.0]]])
    t = np.random.default_rng(0).uniform(0, 1, 500)[:, None]
    ends = np.array([1.0, 1.0]) + np.array([8.0, 1.0 / 3.0]) * t
    status = thin.edge_grid.segments(ends - [0, 0.5], ends)
    exact = thin.segments_free_exact(ends - [0, 0.5], ends)
    assert (status == UNSURE).sum() > 50 and exact.any() and not exact.all()
    assert np.array_equal(status[status != UNSURE] == FREE, exact[status != UNSURE])
    assert np.array_equal(thin.segments_free(ends - [0, 0.5], ends), exact)
