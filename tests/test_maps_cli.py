"""`dapf plan` on maps and Moving AI .scen files, through the real command (in-process main)."""

import json
import math

import numpy as np

from app.cli import main
from dapf_core.maps.generate import family_grid, make_queries
from dapf_core.maps.grid import OccupancyGrid
from dapf_core.maps.image import write_image
from dapf_core.maps.movingai import write_map, write_scen
from dapf_core.maps.ros import write_ros_map


def test_plan_scen_prints_one_json_line_per_query_with_the_published_optimum(tmp_path, capsys):
    grid = family_grid("room-16", 48, seed=1)
    (tmp_path / "maps").mkdir()
    write_map(tmp_path / "maps" / "r.map", grid)
    queries = make_queries(grid, 3, "maps/r.map", seed=2)
    write_scen(tmp_path / "r.scen", queries)
    assert main(["plan", str(tmp_path / "r.scen"), "--json"]) == 0
    lines = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    assert [line["published_optimum"] for line in lines] == [q.optimum for q in queries]
    assert [line["bucket"] for line in lines] == [q.bucket for q in queries]
    for line, q in zip(lines, queries):
        assert line["vg"]["found"] and line["vg"]["length"] <= q.optimum + 1e-9
        assert line["vg"]["path"][0] == [q.start[0] + 0.5, q.start[1] + 0.5]


def test_plan_scen_finds_its_map_under_maps_dir(tmp_path, capsys):
    grid = family_grid("random-20", 32, seed=3)
    (tmp_path / "elsewhere").mkdir()
    write_map(tmp_path / "elsewhere" / "m.map", grid)
    write_scen(tmp_path / "m.scen", make_queries(grid, 1, "m.map", seed=1))
    assert main(["plan", str(tmp_path / "m.scen"), "--json"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "m.scen" in err and "--maps" in err
    assert main(["plan", str(tmp_path / "m.scen"), "--json", "--maps", str(tmp_path / "elsewhere")]) == 0


def test_plan_a_map_in_world_units(tmp_path, capsys):
    occ = np.zeros((10, 20), bool)
    occ[2:8, 9:11] = True  # a wall in the middle
    write_ros_map(tmp_path / "m.yaml", OccupancyGrid(occ, 0.5, (-2.0, 1.0)))
    assert main(["plan", str(tmp_path / "m.yaml"), "--start=-1.5,3.5", "--goal", "7.5,3.5", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    corner_a, corner_b = (2.5, 5.0), (3.5, 5.0)  # the wall spans x 2.5..3.5, y 2..5 in metres
    expected = math.dist((-1.5, 3.5), corner_a) + 1.0 + math.dist(corner_b, (7.5, 3.5))
    assert math.isclose(doc["vg"]["length"], expected, rel_tol=1e-9)
    write_image(tmp_path / "m.png", OccupancyGrid(occ))
    assert main(["plan", str(tmp_path / "m.png"), "--resolution", "2", "--start", "1,1", "--goal", "39,1", "--json"]) == 0
    assert math.isclose(json.loads(capsys.readouterr().out)["vg"]["length"], 38.0, rel_tol=1e-12)


def test_plan_map_errors_are_one_line(tmp_path, capsys):
    write_map(tmp_path / "m.map", OccupancyGrid(np.eye(4, dtype=bool)))
    for args, words in ((["--start", "0.5,0.5", "--goal", "3.5,0.5"], "occupied cell (0, 0)"),
                        ([], "needs --start"),
                        (["--start", "9,9", "--goal", "3.5,0.5"], "outside the map")):
        assert main(["plan", str(tmp_path / "m.map"), *args]) == 2
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1 and str(tmp_path / "m.map") in err and words in err
    (tmp_path / "bad.pgm").write_bytes(b"P5\n3 3\n255\n" + bytes(4))
    assert main(["plan", str(tmp_path / "bad.pgm"), "--start", "0.5,0.5", "--goal", "1.5,1.5"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "bad.pgm" in err and "truncated" in err


def test_bench_scen_writes_the_csv_and_the_per_bucket_report(tmp_path, capsys):
    import csv

    from dapf_core.run.planners import PLANNER_NAMES

    grid = family_grid("random-20", 40, seed=5)
    write_map(tmp_path / "m.map", grid)
    queries = make_queries(grid, 4, "m.map", seed=6)
    write_scen(tmp_path / "m.scen", queries)
    assert main(["bench", "--scen", str(tmp_path / "m.scen"), "--out", str(tmp_path / "out"), "--jobs", "2"]) == 0
    rows = list(csv.DictReader(open(tmp_path / "out" / "scen_runs.csv")))
    assert len(rows) == len(queries) * len(PLANNER_NAMES)
    for row in rows:
        q = queries[int(row["query"]) - 1]
        assert float(row["published_optimum"]) == q.optimum and int(row["bucket"]) == q.bucket
        if row["planner"] == "vg":
            assert row["found"] == "True" and float(row["over_optimum"]) <= 1 + 1e-9
    report = (tmp_path / "out" / "scen_report.md").read_text()
    for q in queries:
        assert f"| {q.bucket} | vg |" in report
    bad = tmp_path / "bad.scen"
    write_scen(bad, [queries[0].__class__(0, "m.map", 40, 40, (0, 0), (40, 0), 1.0)])
    assert main(["bench", "--scen", str(bad), "--out", str(tmp_path / "out2")]) == 2
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert "bad.scen" in err and "outside" in err
