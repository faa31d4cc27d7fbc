"""Drawn shapes and reshaping edits (dapf_core.scenarios.shapes), checked with shapely."""

import math

import numpy as np
import pytest
from shapely.geometry import LineString, Point, Polygon

from dapf_core import (
    Scenario,
    ScenarioError,
    add_ring,
    delete_vertex,
    duplicate_obstacle,
    insert_vertex,
    move_vertex,
    polygon_ring,
    rectangle_ring,
    rotated_ring,
    scaled_ring,
    snap_point,
    transform_obstacle,
    wall_ring,
)

U = [(30, 70), (30, 30), (70, 30), (70, 70)]  # the corners of a U open upwards


def scene(*obstacles):
    return Scenario("t", (0.0, 0.0, 100.0, 100.0), (5.0, 5.0), (95.0, 95.0), tuple(obstacles))


def test_a_u_wall_is_one_simple_polygon_of_its_thickness_times_its_length():
    ring = wall_ring(U, 4.0)
    poly = Polygon(ring)
    assert poly.is_valid and poly.exterior.is_simple
    centre = LineString(U)
    assert poly.area == pytest.approx(4.0 * centre.length, rel=1e-12)  # mitred right angles lose and gain alike
    # every point of the wall lies within half the thickness of its centre line, and the line is inside it
    assert max(centre.distance(Point(p)) for p in ring) == pytest.approx(2.0 * math.sqrt(2))  # the mitre corners
    assert poly.buffer(1e-9).contains(centre)
    assert poly.hausdorff_distance(centre.buffer(2.0, join_style="mitre", cap_style="flat")) < 1e-9


def test_a_sharp_corner_is_bevelled_beyond_the_mitre_limit():
    sharp = [(10, 50), (60, 50), (10, 55)]  # a turn of about 174 degrees
    cut = Polygon(wall_ring(sharp, 2.0, mitre_limit=4.0))
    assert cut.bounds[2] - 60 <= 4.0 * 1.0 + 1e-9  # beyond the corner no farther than the limit's half-thicknesses
    full = Polygon(wall_ring(sharp, 2.0, mitre_limit=1e6))  # unlimited: the long spike past the corner
    assert full.bounds[2] - 60 > 10
    assert cut.is_valid and full.is_valid and full.area > cut.area


def test_bad_walls_are_refused_with_one_line():
    with pytest.raises(ScenarioError, match="wall: needs at least 2 distinct corners, got 1"):
        wall_ring([(10, 10)], 2.0)
    with pytest.raises(ScenarioError, match="wall: needs at least 2 distinct corners, got 1"):
        wall_ring([(10, 10), (10, 10)], 2.0)
    with pytest.raises(ScenarioError, match="wall thickness: must be a positive number"):
        wall_ring(U, 0.0)
    with pytest.raises(ScenarioError, match="crosses itself"):
        wall_ring([(0, 0), (10, 10), (10, 0), (0, 10)], 1.0)
    with pytest.raises(ScenarioError, match="crosses itself"):  # folded straight back on itself
        wall_ring([(0, 0), (10, 0), (5, 0)], 1.0)
    with pytest.raises(ScenarioError, match="too thick"):
        wall_ring([(0, 0), (10, 0), (10, 1), (0, 1)], 3.0)


def test_polygons_are_refused_when_degenerate_or_crossing():
    assert polygon_ring([(0, 0), (4, 0), (0, 3)]) == ((0, 0), (4, 0), (0, 3))
    assert polygon_ring([(0, 0), (4, 0), (0, 3), (0, 0)]) == ((0, 0), (4, 0), (0, 3))  # closed on the first
    with pytest.raises(ScenarioError, match="polygon: needs at least 3 distinct vertices, got 2"):
        polygon_ring([(0, 0), (4, 0), (0, 0)])
    with pytest.raises(ScenarioError, match="collinear"):
        polygon_ring([(0, 0), (1, 1), (2, 2)])
    with pytest.raises(ScenarioError, match="polygon: its edges cross"):
        polygon_ring([(0, 0), (4, 4), (4, 0), (0, 4)])


def test_rectangles_from_any_two_opposite_corners():
    assert rectangle_ring((5, 8), (1, 2)) == ((1, 2), (5, 2), (5, 8), (1, 8))
    with pytest.raises(ScenarioError, match="rectangle: has zero area"):
        rectangle_ring((1, 2), (1, 9))


def test_rotate_by_360_returns_the_ring_and_by_90_keeps_area_and_centroid():
    ring = wall_ring(U, 4.0)
    np.testing.assert_allclose(rotated_ring(ring, 360.0), ring, atol=1e-9)
    quarter = Polygon(rotated_ring(ring, 90.0))
    poly = Polygon(ring)
    assert quarter.area == pytest.approx(poly.area)
    assert quarter.centroid.distance(poly.centroid) < 1e-9
    assert not quarter.equals(poly)  # a U turned a quarter opens sideways
    # a quarter turn counter-clockwise sends the opening (up, +y) to the left (-x)
    assert quarter.centroid.x - quarter.bounds[0] > quarter.bounds[2] - quarter.centroid.x  # the base went right


def test_scale_about_the_centroid_and_its_validation():
    square = ((10, 10), (20, 10), (20, 20), (10, 20))
    np.testing.assert_allclose(scaled_ring(square, 2.0), [(5, 5), (25, 5), (25, 25), (5, 25)])
    for bad in (0.0, -1.0, math.nan, math.inf):
        with pytest.raises(ScenarioError, match="scale: must be a positive number"):
            scaled_ring(square, bad)
    s = scene(square)
    with pytest.raises(ScenarioError, match="start: .* lies inside obstacle 0"):
        transform_obstacle(s, 0, factor=10.0)  # it would cover the start
    turned = transform_obstacle(s, 0, degrees=45.0, factor=1.0)
    assert Polygon(turned.obstacles[0]).area == pytest.approx(100.0)


def test_vertex_edits_keep_a_valid_polygon_and_at_least_three_vertices():
    s = scene(((10, 10), (20, 10), (20, 20), (10, 20)))
    moved = move_vertex(s, 0, 2, (30, 30))
    assert moved.obstacles[0][2] == (30.0, 30.0) and s.obstacles[0][2] == (20, 20)  # a new scenario
    inserted = insert_vertex(s, 0, 0)
    assert inserted.obstacles[0][1] == (15.0, 10.0) and len(inserted.obstacles[0]) == 5
    tri = delete_vertex(s, 0, 3)
    assert len(tri.obstacles[0]) == 3 and Polygon(tri.obstacles[0]).area == pytest.approx(50.0)
    with pytest.raises(ScenarioError, match="at least 3 vertices"):
        delete_vertex(tri, 0, 0)
    with pytest.raises(ScenarioError, match="not simple"):
        move_vertex(s, 0, 0, (30, 15))  # across the opposite edge: a bow tie
    with pytest.raises(ScenarioError, match="no vertex 9"):
        move_vertex(s, 0, 9, (1, 1))


def test_duplicate_sets_a_copy_beside_it_and_added_rings_are_validated():
    s = scene(((40, 40), (50, 40), (50, 50), (40, 50)))
    twice = duplicate_obstacle(s, 0)
    assert len(twice.obstacles) == 2
    a, b = Polygon(twice.obstacles[0]), Polygon(twice.obstacles[1])
    assert b.area == pytest.approx(a.area) and not a.intersects(b)
    with pytest.raises(ScenarioError, match="start"):
        add_ring(s, rectangle_ring((0, 0), (10, 10)))


def test_snap_to_a_grid_from_the_bounds_corner():
    s = Scenario("t", (1.0, 2.0, 50.0, 50.0), (5.0, 5.0), (45.0, 45.0))
    assert snap_point(s, (7.4, 8.6), 5.0) == (6.0, 7.0)
    assert snap_point(s, (49.9, 49.9), 5.0) == (50.0, 50.0)  # the nodes 51 and 52 lie outside: clipped
    assert snap_point(s, (47.0, 45.0), 5.0) == (46.0, 47.0)
    assert snap_point(s, (7.4, 8.6), 0.0) == (7.4, 8.6)
