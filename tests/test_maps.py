"""Map readers and the exact polygonisation: union equals the occupied cells, pockets stay free,
diagonal contacts are pinch points (sealed with corner cutting off), readers round-trip, bad
files give one line naming the file. Checked with shapely and plain search, not dapf's own code."""

import heapq
import math
from dataclasses import replace

import numpy as np
import pytest
import shapely
from hypothesis import given, settings, strategies as st
from hypothesis.extra.numpy import arrays
from shapely.geometry import LineString, Point, box

from dapf_core.geometry.freespace import build_free_space
from dapf_core.maps.generate import FAMILIES, family_grid, make_queries
from dapf_core.maps.grid import MapError, OccupancyGrid, grid_scenario, map_geometry
from dapf_core.maps.image import read_image, write_image, write_pgm
from dapf_core.maps.load import MapOptions, load_map, map_scenario, scen_scenarios
from dapf_core.maps.movingai import Query, read_map, read_scen, write_map, write_scen
from dapf_core.maps.polygonise import PolygonError, check_polygons, polygonise
from dapf_core.maps.ros import read_ros_map, write_ros_map
from dapf_core.run.plan import plan

from .conftest import assert_path_valid, examples

grids = arrays(bool, st.tuples(st.integers(1, 12), st.integers(1, 12)), elements=st.booleans())


def cells_union(occ):
    return shapely.unary_union([box(i, j, i + 1, j + 1) for j, i in np.argwhere(occ)])


def rings_of(occ):
    verts, starts = polygonise(occ)
    return [verts[a:b] for a, b in zip(starts[:-1], starts[1:])], verts, starts


@settings(max_examples=examples(400), deadline=None)
@given(grids)
def test_polygons_are_simple_and_their_union_is_exactly_the_occupied_cells(occ):
    rings, verts, starts = rings_of(occ)
    polygons = [shapely.Polygon(r) for r in rings]
    assert all(p.is_valid and not p.interiors for p in polygons)
    cells = cells_union(occ)
    union = shapely.unary_union(polygons) if polygons else shapely.Polygon()
    assert union.symmetric_difference(cells).area == 0.0  # integer coordinates: exact
    assert sum(p.area for p in polygons) == occ.sum()  # and nothing overlaps
    check_polygons(verts, starts, occ)


@settings(max_examples=examples(200), deadline=None)
@given(grids)
def test_free_space_of_a_map_is_the_free_cells(occ):
    h, w = occ.shape
    if occ.all():
        return
    geometry = map_geometry(OccupancyGrid(occ), "grid")
    j, i = np.argwhere(~occ)[0]
    scenario = grid_scenario(geometry, (i + 0.5, j + 0.5), (i + 0.5, j + 0.5), "grid")
    free = build_free_space(scenario)
    expected = box(0, 0, w, h).difference(cells_union(occ))
    assert free.region.symmetric_difference(expected).area == 0.0
    centres = np.argwhere(np.ones_like(occ))[:, ::-1] + 0.5
    assert np.array_equal(free.points_free(centres), ~occ[centres[:, 1].astype(int), centres[:, 0].astype(int)])
    merged = build_free_space(replace(scenario, obstacles=tuple(list(scenario.obstacles))))  # no hint: GEOS merges
    assert merged.region.symmetric_difference(free.region).area == 0.0
    assert len(merged.vertices) == len(free.vertices) or merged.region.equals(free.region)
    free_centres = [tuple(c) for c in centres if not occ[int(c[1]), int(c[0])]]
    for a in free_centres[:4]:
        for b in free_centres[-4:]:
            assert free.connected(a, b) == merged.connected(a, b)


def test_a_pocket_inside_occupied_cells_stays_free():
    occ = np.ones((5, 5), bool)
    occ[2, 2] = False
    occ[1, 3] = False  # a pocket of two cells touching at a corner
    rings, verts, starts = rings_of(occ)
    check_polygons(verts, starts, occ)
    scenario = grid_scenario(map_geometry(OccupancyGrid(occ), "g"), (2.5, 2.5), (3.5, 1.5), "g")
    free = build_free_space(scenario)
    assert free.region.area == 2.0
    plans = plan(scenario)
    assert plans.vg.found and math.isclose(plans.vg.length, math.sqrt(2), rel_tol=1e-12)  # through the pinch
    assert_path_valid(scenario, plans.tight.path)


def test_diagonal_contacts_are_pinch_points_and_corner_cutting_off_seals_them():
    occ = np.zeros((3, 3), bool)
    occ[0, 0] = occ[1, 1] = True  # (0, 0) and (1, 1) meet at the corner (1, 1)
    rings, verts, starts = rings_of(occ)
    assert len(rings) == 2  # two separate squares
    grid = OccupancyGrid(occ)
    open_map = grid_scenario(map_geometry(grid, "g"), (0.5, 1.5), (1.5, 0.5), "g")
    assert [1.0, 1.0] in build_free_space(open_map).pinch_points.tolist()
    assert math.isclose(plan(open_map).vg.length, math.sqrt(2), rel_tol=1e-12)
    sealed = grid_scenario(map_geometry(grid, "g", corner_cutting=False), (0.5, 1.5), (1.5, 0.5), "g")
    plans = plan(sealed)
    assert plans.vg.found and plans.vg.length > 2.0  # around the pair, through the free cells
    assert not LineString(plans.vg.path).intersects(Point(1.0, 1.0))
    for key in ("tight", "vg"):
        assert_path_valid(sealed, plans[key].path)


def test_border_cells_and_endpoints_on_the_bounds():
    occ = np.zeros((4, 6), bool)
    occ[0, :] = True  # a full row on the border
    occ[:, 5] = True
    scenario = grid_scenario(map_geometry(OccupancyGrid(occ), "g"), (0.0, 2.0), (4.0, 4.0), "g")
    plans = plan(scenario)
    assert plans.vg.found and math.isclose(plans.vg.length, math.hypot(4, 2), rel_tol=1e-12)
    with pytest.raises(MapError, match="occupied cell"):
        grid_scenario(map_geometry(OccupancyGrid(occ), "g"), (3.0, 0.0), (1.0, 2.0), "g")


@pytest.mark.parametrize("family", ["room-8", "maze-8", "random-30", "street"])
def test_planners_are_exact_on_generated_maps(family):
    grid = family_grid(family, 64, seed=1)
    geometry = map_geometry(grid, family)
    for query in make_queries(grid, 3, "m.map", seed=2):
        scenario = grid_scenario(geometry, *query.endpoints(), family)
        plans = plan(scenario)
        assert plans.vg.found and plans.tight.found
        assert plans.vg.length <= query.optimum + 1e-9  # any-angle never longer than the 8-connected optimum
        assert plans.tight.length >= plans.vg.length * (1 - 1e-9)
        for key in ("tight", "vg", "pruned", "dapf"):
            assert_path_valid(scenario, plans[key].path)


def octile_astar(occ, start, goal):
    """Independent 8-connected A* without corner cutting (dict-based, heapq)."""
    h, w = occ.shape

    def heuristic(p):
        dx, dy = abs(p[0] - goal[0]), abs(p[1] - goal[1])
        return max(dx, dy) + (math.sqrt(2) - 1) * min(dx, dy)

    best = {start: 0.0}
    heap = [(heuristic(start), 0.0, start)]
    while heap:
        _, g, (x, y) = heapq.heappop(heap)
        if (x, y) == goal:
            return g
        if g > best[(x, y)]:
            continue
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                nx, ny = x + dx, y + dy
                if (dx, dy) == (0, 0) or not (0 <= nx < w and 0 <= ny < h) or occ[ny, nx]:
                    continue
                if dx and dy and (occ[y, nx] or occ[ny, x]):
                    continue
                ng = g + (math.sqrt(2) if dx and dy else 1.0)
                if ng < best.get((nx, ny), math.inf) - 1e-12:
                    best[(nx, ny)] = ng
                    heapq.heappush(heap, (ng + heuristic((nx, ny)), ng, (nx, ny)))
    return math.inf


@pytest.mark.parametrize("family", ["room-8", "random-30", "maze-1"])
def test_published_optima_of_generated_scen_match_an_independent_astar(family, tmp_path):
    grid = family_grid(family, 48, seed=3)
    queries = make_queries(grid, 8, "m.map", seed=4)
    write_map(tmp_path / "m.map", grid)
    write_scen(tmp_path / "m.scen", queries)
    back = read_scen(tmp_path / "m.scen")
    assert back == queries
    for q in back:
        assert math.isclose(q.optimum, octile_astar(grid.occupied, q.start, q.goal), rel_tol=1e-12)
    pairs = list(scen_scenarios(tmp_path / "m.scen"))
    assert [p[1].start for p in pairs] == [q.endpoints()[0] for q in queries]


@settings(max_examples=examples(60), deadline=None)
@given(grids, st.sampled_from(["a.png", "a.pgm", "ros_pgm", "ros_png", "a.map"]))
def test_each_reader_round_trips_a_file_it_writes(tmp_path_factory, occ, kind):
    path = tmp_path_factory.mktemp("rt")
    grid = OccupancyGrid(occ, 0.05 if kind.startswith("ros") else 1.0, (-1.5, 2.25) if kind.startswith("ros") else (0.0, 0.0))
    if kind.startswith("ros"):
        write_ros_map(path / "m.yaml", grid, ".png" if kind.endswith("png") else ".pgm")
        back = read_ros_map(path / "m.yaml")
        assert (back.resolution, back.origin) == (0.05, (-1.5, 2.25))
    elif kind == "a.map":
        write_map(path / kind, grid)
        back = read_map(path / kind)
    else:
        write_image(path / kind, grid)
        back = read_image(path / kind)
    assert np.array_equal(back.occupied, occ)


def test_p2_pgm_and_ros_options(tmp_path):
    levels = np.array([[0, 128, 255], [250, 10, 100]], np.uint8)
    write_pgm(tmp_path / "a.pgm", levels, ascii=True)
    assert np.array_equal(read_image(tmp_path / "a.pgm").occupied, np.flipud(levels < 128))
    (tmp_path / "m.yaml").write_text("image: a.pgm\nresolution: 0.5\norigin: [1.0, 2.0, 0.0]\nnegate: 0\n"
                                     "occupied_thresh: 0.65\nfree_thresh: 0.196\n")
    # p = (255 - v) / 255: 0 -> 1 occupied, 128 -> 0.498 unknown, 255 -> 0 free, 250 free, 10 occupied, 100 unknown
    unknown_blocked = read_ros_map(tmp_path / "m.yaml").occupied
    assert np.array_equal(unknown_blocked, np.flipud([[True, True, False], [False, True, True]]))
    unknown_free = read_ros_map(tmp_path / "m.yaml", unknown="free").occupied
    assert np.array_equal(unknown_free, np.flipud([[True, False, False], [False, True, False]]))
    (tmp_path / "n.yaml").write_text("image: a.pgm\nresolution: 0.5\norigin: [1.0, 2.0, 0.0]\nnegate: 1\n"
                                     "occupied_thresh: 0.65\nfree_thresh: 0.196\n")
    assert np.array_equal(read_ros_map(tmp_path / "n.yaml", unknown="free").occupied,
                          np.flipud([[False, False, True], [True, False, False]]))
    scenario = map_scenario(tmp_path / "m.yaml", (1.25, 2.25), (2.25, 2.75), MapOptions(unknown="free"))
    assert scenario.bounds == (1.0, 2.0, 2.5, 3.0)


def one_line_error(path, call):
    with pytest.raises(MapError) as info:
        call()
    message = str(info.value)
    assert "\n" not in message and str(path) in message
    return message


def test_bad_files_give_one_line_naming_the_file(tmp_path):
    pgm = tmp_path / "a.pgm"
    pgm.write_bytes(b"P5\n4 4\n255\n" + bytes(10))
    assert "truncated" in one_line_error(pgm, lambda: read_image(pgm))
    pgm.write_bytes(b"P5\n4 4\n255\n" + bytes(20))
    assert "4 x 4" in one_line_error(pgm, lambda: read_image(pgm))
    pgm.write_bytes(b"P6\n4 4\n255\n" + bytes(16))
    assert "magic" in one_line_error(pgm, lambda: read_image(pgm))
    pgm.write_bytes(b"P5\n100000 100000\n255\n" + bytes(16))
    assert "exceed the limit" in one_line_error(pgm, lambda: read_image(pgm))
    pgm.write_bytes(b"P5\n4")
    assert "truncated" in one_line_error(pgm, lambda: read_image(pgm))
    big = tmp_path / "big.map"
    big.write_text("type octile\nheight 100000\nwidth 100000\nmap\n....\n")
    assert "exceed the limit" in one_line_error(big, lambda: read_map(big))
    short = tmp_path / "short.map"
    short.write_text("type octile\nheight 3\nwidth 2\nmap\n..\n..\n")
    assert "truncated" in one_line_error(short, lambda: read_map(short))
    png = tmp_path / "a.png"
    write_image(png, OccupancyGrid(np.zeros((5, 5), bool)))
    png.write_bytes(png.read_bytes()[:40])
    assert "truncated" in one_line_error(png, lambda: read_image(png))
    yaml = tmp_path / "m.yaml"
    yaml.write_text("image: nowhere.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n")
    assert "does not exist" in one_line_error(yaml, lambda: read_ros_map(yaml))
    write_pgm(tmp_path / "ok.pgm", np.zeros((2, 2), np.uint8))
    for bad in ("0", "-0.5"):
        yaml.write_text(f"image: ok.pgm\nresolution: {bad}\norigin: [0, 0, 0]\n")
        assert "resolution" in one_line_error(yaml, lambda: read_ros_map(yaml))


def test_a_scen_row_outside_its_map_is_refused(tmp_path):
    write_map(tmp_path / "m.map", OccupancyGrid(np.zeros((4, 5), bool)))
    write_scen(tmp_path / "m.scen", [Query(0, "m.map", 5, 4, (0, 0), (4, 3), 5.0),
                                     Query(0, "m.map", 5, 4, (0, 0), (5, 3), 5.0)])
    message = one_line_error(tmp_path / "m.scen", lambda: list(scen_scenarios(tmp_path / "m.scen")))
    assert "query 2" in message and "outside" in message
    write_scen(tmp_path / "n.scen", [Query(0, "other.map", 5, 4, (0, 0), (4, 3), 5.0)])
    assert "--maps" in one_line_error(tmp_path / "n.scen", lambda: list(scen_scenarios(tmp_path / "n.scen")))


def test_check_polygons_catches_a_wrong_polygonisation():
    occ = np.zeros((2, 2), bool)
    occ[0, 0] = True
    verts = np.array([[0, 0], [2, 0], [2, 1], [0, 1]])  # covers a free cell too
    with pytest.raises(PolygonError, match="cell \\(1, 0\\)"):
        check_polygons(verts, np.array([0, 4]), occ)


def test_every_family_generates_and_loads(tmp_path):
    for family in FAMILIES:
        grid = family_grid(family, 64, seed=0)
        write_map(tmp_path / "f.map", grid)
        geometry = load_map(tmp_path / "f.map")
        assert np.array_equal(geometry.grid.occupied, grid.occupied)
        assert sum(shapely.Polygon(o).area for o in geometry.obstacles) == grid.occupied.sum()


@settings(max_examples=examples(100), deadline=None)
@given(grids, st.floats(0.05, 2.0), st.sampled_from([0.1, 0.25, 0.4, 1 / 3, 0.5, 0.7, 1.0]))
def test_the_field_grid_blocks_the_same_nodes_from_the_cells_as_from_the_polygons(occ, resolution, step):
    from dapf_core.field.grid import blocked_mask

    if occ.all():
        return
    grid = OccupancyGrid(occ, resolution, (-3.0, 1.5))
    j, i = np.argwhere(~occ)[0]
    scenario = grid_scenario(map_geometry(grid, "g"), grid.cell_centre(i, j), grid.cell_centre(i, j), "g")
    fast = build_free_space(scenario)
    slow = build_free_space(replace(scenario, obstacles=tuple(list(scenario.obstacles))))
    x0, y0, x1, y1 = scenario.bounds
    xs = np.linspace(x0, x1, int(math.ceil((x1 - x0) / (step * resolution))) + 1)
    ys = np.linspace(y0, y1, int(math.ceil((y1 - y0) / (step * resolution))) + 1)
    assert np.array_equal(blocked_mask(fast, xs, ys), blocked_mask(slow, xs, ys))


@settings(max_examples=examples(2000), deadline=None)
@given(st.lists(st.one_of(st.floats(-1e9, 1e9), st.integers(-50, 50).map(lambda k: k * 0.05),
                          st.floats(-1e-300, 1e-300)), min_size=6, max_size=6))
def test_exact_orientation_in_integers_agrees_with_fractions(values):
    from dapf_core.geometry.predicates import orient_exact, orient_fraction

    values = [float(v) for v in values]
    assert orient_exact(*values) == orient_fraction(*values)
    a, b = values[:2], values[2:4]
    collinear = [a[0], a[1], b[0], b[1], (a[0] + b[0]) / 2, (a[1] + b[1]) / 2]
    assert orient_exact(*collinear) == orient_fraction(*collinear)
