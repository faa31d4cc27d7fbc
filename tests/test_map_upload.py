"""Maps uploaded into a tab: each kind (written by the project's own writers into bytes, a ROS map
as a zip) plans at once between two far-apart free cells in world units; hostile files get one
line naming the file and the problem and the current scenario stays. The obstacles of a big map
are one mesh node whose top triangles cover exactly the occupied cells."""

import io
import zipfile

import numpy as np
import pytest
import shapely
from scipy import ndimage
from shapely.geometry import box

from dapf.layers.obstacles import ObstaclesLayer
from dapf.prisms import prism_mesh
from dapf.scene import Scene
from dapf.style import OBSTACLE_TOP, stats_html
from dapf.world import world_scale
from dapf_core import upload_scenario
from dapf_core.maps.generate import family_grid
from dapf_core.maps.grid import MapError, OccupancyGrid
from dapf_core.maps.image import write_image, write_pgm
from dapf_core.maps.movingai import write_map
from dapf_core.maps.ros import write_ros_map
from dapf_core.maps.upload import MAX_UNPACKED_BYTES, MAX_ZIP_MEMBERS
from dapf_core.scenarios.jsonfile import MAX_FILE_BYTES
from dapf_core.scenarios.scenario import load_scenario

from .conftest import STATIC, assert_path_valid
from .test_layers import Events, FakeClient
from .test_session import session  # noqa: F401  (the fixture: a planned u_trap tab with a fake view)

# 40 x 30 cells (row j, column i): a wall with a door, a block with a free pocket inside
OCC = np.zeros((30, 40), bool)
OCC[:, 20] = True
OCC[12:15, 20] = False
OCC[3:12, 4:12] = True
OCC[6:9, 7:9] = False


def cells_union(occ, resolution=1.0, origin=(0.0, 0.0)):
    """The occupied cells as one shapely geometry in world units (independent of dapf's polygons)."""
    x0, y0 = origin
    r = resolution
    return shapely.unary_union([box(x0 + i * r, y0 + j * r, x0 + (i + 1) * r, y0 + (j + 1) * r)
                                for j, i in np.argwhere(occ)])


def cell_of(point, resolution=1.0, origin=(0.0, 0.0)):
    return int((point[1] - origin[1]) // resolution), int((point[0] - origin[0]) // resolution)


def files(tmp_path):
    """(upload name, bytes, resolution the panel sends, expected world resolution and origin) per kind."""
    grid = OccupancyGrid(OCC, 1.0, (0.0, 0.0), 0.0, "walls")
    write_map(tmp_path / "walls.map", grid)
    write_image(tmp_path / "walls.pgm", grid)
    write_image(tmp_path / "walls.png", grid)
    ros = OccupancyGrid(OCC, 0.05, (-1.0, 2.0), 0.0, "office")
    write_ros_map(tmp_path / "office.yaml", ros)
    archive = io.BytesIO()
    with zipfile.ZipFile(archive, "w", zipfile.ZIP_DEFLATED) as z:
        z.write(tmp_path / "office.yaml", "maps/office.yaml")
        z.write(tmp_path / "office.pgm", "maps/office.pgm")
    return [("walls.map", (tmp_path / "walls.map").read_bytes(), 1.0, 1.0, (0.0, 0.0)),
            ("walls.pgm", (tmp_path / "walls.pgm").read_bytes(), 0.5, 0.5, (0.0, 0.0)),
            ("walls.png", (tmp_path / "walls.png").read_bytes(), 2.0, 2.0, (0.0, 0.0)),
            ("office.zip", archive.getvalue(), 1.0, 0.05, (-1.0, 2.0))]


@pytest.mark.parametrize("kind", range(4), ids=["map", "pgm", "png", "ros-zip"])
def test_each_map_kind_uploads_and_plans_at_once_in_world_units(session, tmp_path, kind):
    s, view = session
    name, content, panel_resolution, r, origin = files(tmp_path)[kind]
    assert s.upload(name, content, panel_resolution), view.notice
    assert s.origin_label == f"{name} (uploaded)"
    h, w = OCC.shape
    assert s.scenario.bounds == pytest.approx((origin[0], origin[1], origin[0] + w * r, origin[1] + h * r))
    union = shapely.unary_union([shapely.Polygon(o) for o in s.scenario.obstacles])
    cells = cells_union(OCC, r, origin)
    assert union.symmetric_difference(cells).area == pytest.approx(0.0, abs=1e-9 * r * r)
    # start and goal: free cells of the largest 4-connected free part, at least half its diameter apart
    labels, _ = ndimage.label(~OCC)
    biggest = np.argmax(np.bincount(labels.ravel())[1:]) + 1
    ends = [cell_of(p, r, origin) for p in (s.scenario.start, s.scenario.goal)]
    assert all(labels[j, i] == biggest for j, i in ends)
    part = np.argwhere(labels == biggest)
    diameter = max(np.hypot(*(part - p).T).max() for p in part[:: max(1, len(part) // 200)])
    assert np.hypot(ends[0][0] - ends[1][0], ends[0][1] - ends[1][1]) >= diameter / 2 - 1
    assert s.replanner.idle(120)
    plans = view.plans[-1][1]
    assert view.plans[-1][0] is s.scenario and plans.vg.found and plans.tight.found
    outside = box(*s.scenario.bounds).buffer(w * r).difference(box(*s.scenario.bounds))
    assert_path_valid(s.scenario, plans.tight.path, union=cells.union(outside))
    straight = np.hypot(*np.subtract(s.scenario.goal, s.scenario.start))
    assert straight <= plans.vg.length <= plans.tight.length <= 1.05 * plans.vg.length
    # the stats give the length in the map's world units, to a thousandth of its diagonal
    places = 3 - int(np.floor(np.log10(np.hypot(w * r, h * r))))
    assert f"{plans.vg.length:.{max(1, places)}f}" in stats_html(plans)


def zipped(members, compression=zipfile.ZIP_DEFLATED):
    archive = io.BytesIO()
    with zipfile.ZipFile(archive, "w", compression) as z:
        for name, data in members:
            z.writestr(name, data)
    return archive.getvalue()


YAML = "image: {image}\nresolution: 0.05\norigin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n"


def hostile(tmp_path):
    """(upload name, bytes, words the notice must hold) for each refused file."""
    grid = OccupancyGrid(OCC, 1.0, (0.0, 0.0), 0.0, "walls")
    write_pgm(tmp_path / "good.pgm", np.where(np.flipud(OCC), 0, 255).astype(np.uint8))
    pgm = (tmp_path / "good.pgm").read_bytes()
    write_map(tmp_path / "good.map", grid)
    return [
        ("cut.pgm", pgm[:-100], "truncated PGM"),
        ("nohead.pgm", b"P5\n40", "truncated or malformed PGM header"),
        ("fake.png", b"GIF89a" + bytes(100), "not a PGM (P5/P2) or PNG image"),
        ("fake.pgm", b"\x89PNG\r\n\x1a\n" + bytes(20), "corrupt PNG"),
        ("fake.zip", b"PK\x03\x04 not really a zip", "not a zip archive"),
        ("noimage.zip", zipped([("m.yaml", YAML.format(image="m.pgm"))]), "the image 'm.pgm' is not in the zip"),
        ("outside.zip", zipped([("maps/m.yaml", YAML.format(image="../../etc/passwd")), ("maps/m.pgm", pgm)]),
         "lies outside the zip"),
        ("absolute.zip", zipped([("m.yaml", YAML.format(image="/etc/passwd")), ("m.pgm", pgm)]), "lies outside the zip"),
        ("bomb.zip", zipped([("m.yaml", YAML.format(image="m.pgm")), ("m.pgm", b"P5\n8000 8000\n255\n" + bytes(64_000_000))]),
         f"over the limit {MAX_UNPACKED_BYTES}"),
        ("many.zip", zipped([(f"x{k}.txt", b"x") for k in range(MAX_ZIP_MEMBERS + 1)]),
         f"members exceed the limit {MAX_ZIP_MEMBERS}"),
        ("noyaml.zip", zipped([("m.pgm", pgm)]), "holds no ROS map YAML"),
        ("two.zip", zipped([("a.yaml", YAML.format(image="m.pgm")), ("b.yaml", YAML.format(image="m.pgm")), ("m.pgm", pgm)]),
         "holds 2 YAML files"),
        ("huge.map", b"type octile\nheight 100000\nwidth 100000\nmap\n", "exceed the limit"),
        ("short.map", (tmp_path / "good.map").read_bytes()[:-200], "truncated map"),
        ("alone.yaml", YAML.format(image="m.pgm").encode(), "upload both together in one .zip"),
        ("big.map", b"." * (MAX_FILE_BYTES + 1), f"exceed the upload limit {MAX_FILE_BYTES}"),
        ("blocked.pgm", b"P5\n4 4\n255\n" + bytes(16), "has no free cell"),
    ]


def test_a_hostile_map_gets_one_line_naming_it_and_the_scene_stays(session, tmp_path):
    s, view = session
    before = s.scenario
    for name, content, words in hostile(tmp_path):
        view.notice = None
        assert not s.upload(name, content), name
        assert view.notice is not None and "\n" not in view.notice, name
        assert view.notice.startswith(name) and words in view.notice, (name, view.notice)
        assert s.scenario is before and s.origin_label == "u_trap"


def test_a_zip_member_longer_than_its_header_declares_is_refused(tmp_path):
    """A lying header (a small declared size, more data) is not believed: the member is read no
    further than it declares, and the short read fails its CRC."""
    pgm = b"P5\n40 30\n255\n" + bytes(1200)
    data = bytearray(zipped([("m.yaml", YAML.format(image="m.pgm")), ("m.pgm", pgm)], zipfile.ZIP_STORED))
    size = len(pgm).to_bytes(4, "little")
    where = [k for k in range(len(data) - 3) if data[k:k + 4] == size]
    assert len(where) == 4  # compressed and uncompressed size, in the local header and the directory
    for k in where[1::2]:  # the uncompressed sizes: say 100 bytes
        data[k:k + 4] = (100).to_bytes(4, "little")
    with pytest.raises(MapError) as info:
        upload_scenario("liar.zip", bytes(data))
    assert str(info.value).startswith("liar.zip:m.pgm: file: cannot unpack it")


def test_a_big_map_is_one_mesh_node_covering_exactly_its_occupied_cells(tmp_path):
    grid = family_grid("random-20", 512, 0)
    occ = np.asarray(grid.occupied, bool)
    write_image(tmp_path / "random.pgm", grid)
    scenario = upload_scenario("random.pgm", (tmp_path / "random.pgm").read_bytes())
    assert len(scenario.obstacles) > 10_000
    client = FakeClient()
    scene = Scene(client, Events())
    scene.show_scenario(scenario, None)
    meshes = [n for n in client.scene.nodes if n.kind == "add_mesh_simple" and not n.removed
              and n.args[0].startswith("/obstacles")]
    assert len(meshes) == 1 and meshes[0] is scene.stack.get("obstacles", ObstaclesLayer).mesh
    vertices, faces = (np.asarray(a, float) for a in meshes[0].args[1:3])
    tri = vertices[faces.astype(int)]  # (F, 3, 3)
    top = tri[np.all(np.abs(tri[:, :, 2] - OBSTACLE_TOP) < 1e-6, axis=1)][:, :, :2] / world_scale(scenario.bounds)
    d1, d2 = top[:, 1] - top[:, 0], top[:, 2] - top[:, 0]
    area = 0.5 * np.abs(d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0])
    assert area.sum() == pytest.approx(occ.sum(), rel=1e-5)  # float32 vertices: to their rounding
    # and where: random points lie in exactly one top triangle in an occupied cell, in none in a free one
    rng = np.random.default_rng(1)
    points = rng.uniform(0, 512, (400, 2))
    lo, hi = top.min(axis=1), top.max(axis=1)
    for p in points:
        near = np.flatnonzero(np.all((lo <= p) & (p <= hi), axis=1))
        a, b, c = top[near, 0], top[near, 1], top[near, 2]

        s1, s2, s3 = side(a, b, p), side(b, c, p), side(c, a, p)
        inside = ((s1 > 0) & (s2 > 0) & (s3 > 0)) | ((s1 < 0) & (s2 < 0) & (s3 < 0))
        assert inside.sum() == int(occ[int(p[1]), int(p[0])]), p


def side(u, v, p):
    """> 0 where point p lies left of each segment u -> v (rows of u and v)."""
    return (v[:, 0] - u[:, 0]) * (p[1] - u[:, 1]) - (v[:, 1] - u[:, 1]) * (p[0] - u[:, 0])


def test_an_ordinary_scene_keeps_one_draggable_prism_per_obstacle():
    scenario = load_scenario(STATIC / "paper_n50.json")
    client = FakeClient()
    scene = Scene(client, Events())
    scene.show_scenario(scenario, None)
    layer = scene.stack.get("obstacles", ObstaclesLayer)
    assert layer.mesh is None and sorted(layer.solids) == list(range(len(scenario.obstacles)))


def test_prism_mesh_top_and_walls_of_a_square_and_an_l():
    square = np.array([[0, 0], [2, 0], [2, 2], [0, 2]], float)
    ell = np.array([[3, 0], [6, 0], [6, 1], [4, 1], [4, 3], [3, 3]], float)[::-1]  # clockwise
    vertices, faces = prism_mesh([square, ell], 1.5)
    tri = vertices[faces.astype(int)].astype(float)
    flat = tri[np.all(tri[:, :, 2] == 1.5, axis=1)][:, :, :2]
    d1, d2 = flat[:, 1] - flat[:, 0], flat[:, 2] - flat[:, 0]
    assert 0.5 * np.abs(d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]).sum() == pytest.approx(4 + 5)
    walls = tri[~np.all(tri[:, :, 2] == 1.5, axis=1)]
    assert len(walls) == 2 * (4 + 6)
    # each wall triangle is vertical, and the walls' area is perimeter x height
    cross = np.cross(walls[:, 1] - walls[:, 0], walls[:, 2] - walls[:, 0])
    assert np.allclose(cross[:, 2], 0) and 0.5 * np.linalg.norm(cross, axis=1).sum() == pytest.approx((8 + 12) * 1.5)


def test_moving_an_endpoint_on_a_map_merges_no_obstacles(monkeypatch, tmp_path):
    """The endpoint check takes a map's union from its cells (its hint), never GEOS's merge of
    its polygons; a point in an occupied cell is still refused, naming the polygon it is in."""
    import dapf_core.scenarios.scenario as scenario_module

    grid = family_grid("room-16", 128, 0)
    write_map(tmp_path / "rooms.map", grid)
    scenario = upload_scenario("rooms.map", (tmp_path / "rooms.map").read_bytes())

    def no_merge(*args, **kwargs):
        raise AssertionError("the obstacles were merged through GEOS")
    monkeypatch.setattr(scenario_module.shapely, "unary_union", no_merge)
    free = np.argwhere(~grid.occupied)
    for j, i in free[:: len(free) // 20]:
        moved = scenario.with_endpoint("start", (i + 0.5, j + 0.5))
        assert moved.start == (i + 0.5, j + 0.5) and moved.obstacles is scenario.obstacles
    blocked = np.argwhere(grid.occupied)
    j, i = blocked[len(blocked) // 3]
    with pytest.raises(scenario_module.ScenarioError) as info:
        scenario.with_endpoint("goal", (i + 0.5, j + 0.5))
    k = int(str(info.value).split("inside obstacle ")[1])
    assert shapely.Polygon(scenario.obstacles[k]).contains(shapely.Point(i + 0.5, j + 0.5))
