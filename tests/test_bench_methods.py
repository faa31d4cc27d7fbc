"""dapf bench with the introduction's methods: their rows, clearances and the methods table."""

import csv
import statistics

import pytest
import shapely
from shapely.geometry import LineString

from dapf.cli import main
from dapf_core.experiment.methods import GUARANTEES, verdict
from dapf_core.experiment.runs import CSV_NAME, REPORT_NAME
from dapf_core.run.planners import all_names
from dapf_core.scenarios.random import random_scenario

from .conftest import obstacle_union

PLANNERS = ("tight", "vg", "rrt_star", "voronoi")


@pytest.fixture(scope="module")
def bench(tmp_path_factory):
    pytest.importorskip("ompl")
    out = tmp_path_factory.mktemp("methods")
    assert main(["bench", "--counts", "10", "--scenes", "2", "--seed", "3", "--out", str(out),
                 "--planners", ",".join(PLANNERS), "--sampling-time", "0.1"]) == 0
    with open(out / CSV_NAME, newline="") as f:
        return list(csv.DictReader(f)), (out / REPORT_NAME).read_text()


def test_rows_carry_each_planner_and_the_clearance_shapely_measures(bench):
    rows, _ = bench
    assert sorted((r["scene"], r["planner"]) for r in rows) == sorted((s, p) for s in ("n10-s0", "n10-s1") for p in PLANNERS)
    for row in rows:
        if row["found"] != "1":
            assert row["clearance"] == ""
            continue
        assert float(row["clearance"]) >= 0
    vg = {r["scene"]: float(r["length"]) for r in rows if r["planner"] == "vg"}
    for row in rows:
        if row["found"] == "1":
            assert float(row["length"]) >= vg[row["scene"]] * (1 - 1e-9)
    # The clearance column is the path's least distance to the obstacles and the bounds.
    from dapf_core.run.plan import plan

    scene = random_scenario(10, int(next(r["seed"] for r in rows if r["scene"] == "n10-s0")))
    path = plan(scene, planners=["voronoi"]).voronoi.path
    recorded = next(float(r["clearance"]) for r in rows if r["scene"] == "n10-s0" and r["planner"] == "voronoi")
    assert recorded == pytest.approx(shapely.distance(LineString(path), obstacle_union(scene)), abs=1e-6)


def test_methods_table_is_the_csv_numbers(bench):
    rows, report = bench
    section = report.split("## The methods of the paper's introduction, measured", 1)[1].split("\n## ", 1)[0]
    table = [[c.strip() for c in line.strip("|").split("|")] for line in section.splitlines()
             if line.startswith("| ") and not line.startswith("| method")]
    assert [t[0] for t in table] == list(PLANNERS)
    optimum = {r["scene"]: float(r["length"]) for r in rows if r["planner"] == "vg" and r["found"] == "1"}
    for name, found, ratio, seconds, clearance, complete, optimal, said in table:
        group = [r for r in rows if r["planner"] == name]
        hits = [r for r in group if r["found"] == "1"]
        assert found == f"{len(hits)}/{len(group)}"
        assert float(seconds) == pytest.approx(statistics.fmean(float(r["seconds"]) for r in group), abs=1e-4)
        if not hits:  # a sampling planner may miss within 0.1 s on a loaded machine
            assert ratio == clearance == "-" and name == "rrt_star"
            continue
        assert float(ratio) == pytest.approx(statistics.fmean(float(r["length"]) / optimum[r["scene"]] for r in hits), abs=1e-4)
        assert float(clearance) == pytest.approx(statistics.fmean(float(r["clearance"]) for r in hits), abs=0.005)
        assert (complete, optimal) == GUARANTEES[name] and said == verdict(name)
    assert verdict("vg") == "complete and optimal" and verdict("classic") == "neither"
    assert set(GUARANTEES) == set(all_names())


def test_bench_names_the_sampling_extra_before_any_work(tmp_path, monkeypatch, capsys):
    import sys

    monkeypatch.setitem(sys.modules, "ompl", None)
    code = main(["bench", "--counts", "10", "--scenes", "1", "--out", str(tmp_path / "b"), "--planners", "vg,prm_star"])
    assert code == 2 and "pip install 'dapf[sampling]'" in capsys.readouterr().err
    assert not (tmp_path / "b").exists()
