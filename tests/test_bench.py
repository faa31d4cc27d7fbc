"""dapf bench: a tiny run writes every file, the report is the CSV's numbers, resume and Dask work."""

import csv
import re
import statistics

import pytest

from dapf.cli import main
from dapf_core.experiment.bench import run_bench
from dapf_core.experiment.report import PLOTS
from dapf_core.experiment.runs import CSV_NAME, REPORT_NAME
from dapf_core.run.planners import PLANNER_NAMES

from .conftest import STALLS


def csv_rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def table_rows(report: str, title: str):
    """Rows of one Markdown table of the report, as lists of cell strings."""
    section = report.split(f"## {title}", 1)[1].split("\n## ", 1)[0]
    return [[c.strip() for c in line.strip("|").split("|")] for line in section.splitlines()
            if line.startswith("| ") and not line.startswith("| N |")]


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    out = tmp_path_factory.mktemp("bench")
    assert main(["bench", "--counts", "10,30", "--scenes", "3", "--seed", "5", "--out", str(out)]) == 0
    return out


def test_tiny_run_writes_csv_report_and_plots(tiny):
    rows = csv_rows(tiny / CSV_NAME)
    assert len(rows) == 2 * 3 * len(PLANNER_NAMES)
    assert {(r["n"], r["planner"]) for r in rows} == {(n, p) for n in ("10", "30") for p in PLANNER_NAMES}
    assert all(r["found"] == "1" for r in rows if r["planner"] not in STALLS)  # every scene of the paper's setting is solvable
    for name in PLOTS:
        from PIL import Image

        with Image.open(tiny / name) as img:
            assert img.size[0] > 300 and img.size[1] > 200
    vg = {r["scene"]: float(r["length"]) for r in rows if r["planner"] == "vg"}
    for r in rows:  # no planner beats the exact optimum; a planner that stalled has no length
        assert float(r["length"]) >= vg[r["scene"]] * (1 - 1e-9) if r["found"] == "1" else r["length"] == ""


def test_report_tables_are_the_csv_numbers(tiny):
    rows = csv_rows(tiny / CSV_NAME)
    report = (tiny / REPORT_NAME).read_text()
    for n, planner, lo, avg, hi, *_ in table_rows(report, "Table 1"):
        secs = [float(r["seconds"]) for r in rows if r["n"] == n and r["planner"] == planner]
        assert float(lo) == pytest.approx(min(secs), abs=1e-4)
        assert float(avg) == pytest.approx(statistics.fmean(secs), abs=1e-4)
        assert float(hi) == pytest.approx(max(secs), abs=1e-4)
    checked = 0
    for title in ("Table 2", "Table 3"):
        for n, planner, lo, avg, hi, ratio, worst, *_ in table_rows(report, title):
            lengths = [float(r["length"]) for r in rows if r["n"] == n and r["planner"] == planner]
            assert float(avg) == pytest.approx(statistics.fmean(lengths), abs=0.05)
            assert float(lo) == pytest.approx(min(lengths), abs=0.05)
            assert float(hi) == pytest.approx(max(lengths), abs=0.05)
            vg = {r["scene"]: float(r["length"]) for r in rows if r["planner"] == "vg"}
            ratios = [float(r["length"]) / vg[r["scene"]] for r in rows if r["n"] == n and r["planner"] == planner]
            assert float(ratio) == pytest.approx(statistics.fmean(ratios), abs=1e-4)
            assert float(worst) == pytest.approx(max(ratios), abs=1e-4)
            checked += 1
    assert checked == 2 * 2 + 2 * 3
    success = dict((row[0], row[1:]) for row in table_rows(report, "Success rate"))
    for n, cells in success.items():
        for planner, cell in zip(PLANNER_NAMES, cells):
            found = sum(r["found"] == "1" for r in rows if r["n"] == n and r["planner"] == planner)
            assert cell == f"{found}/3", (n, planner)
    assert all(cell == "3/3" for planner, cell in zip(PLANNER_NAMES, success["10"]) if planner not in STALLS)


def test_resume_finishes_an_interrupted_run(tmp_path, tiny):
    done = []

    def progress(total, already):
        def update(k):
            done.append(k)
            if len(done) == 4:
                raise KeyboardInterrupt
        return update

    with pytest.raises(KeyboardInterrupt):
        run_bench([10, 30], 3, tmp_path, seed=5, progress=progress)
    kept = csv_rows(tmp_path / CSV_NAME)
    assert len({r["scene"] for r in kept}) == 4 and len(kept) == 4 * len(PLANNER_NAMES)
    assert (tmp_path / REPORT_NAME).exists()  # the report of what finished is written on the way out
    summary = run_bench([10, 30], 3, tmp_path, seed=5, resume=True)
    assert summary["skipped"] == 4
    rows = csv_rows(tmp_path / CSV_NAME)
    assert len(rows) == 6 * len(PLANNER_NAMES) and len({(r["scene"], r["planner"]) for r in rows}) == len(rows)
    # Seeded: the resumed run has the same scenes and lengths as the uninterrupted one.
    full = {(r["scene"], r["planner"]): r["length"] for r in csv_rows(tiny / CSV_NAME)}
    assert {(r["scene"], r["planner"]): r["length"] for r in rows} == full


def test_jobs_and_a_dask_cluster_run_the_same_work(tmp_path, tiny):
    expected = {(r["scene"], r["planner"]): r["length"] for r in csv_rows(tiny / CSV_NAME)}
    run_bench([10, 30], 3, tmp_path / "jobs", seed=5, jobs=2)
    assert {(r["scene"], r["planner"]): r["length"] for r in csv_rows(tmp_path / "jobs" / CSV_NAME)} == expected
    distributed = pytest.importorskip("distributed", reason="DASK TEST SKIPPED: pip install 'dapf[cluster]'")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False, dashboard_address=None) as cluster:
        run_bench([10, 30], 3, tmp_path / "dask", seed=5, executor=cluster.scheduler_address)
    assert {(r["scene"], r["planner"]): r["length"] for r in csv_rows(tmp_path / "dask" / CSV_NAME)} == expected


@pytest.mark.parametrize("args, field", [(["--counts", "10,x"], "--counts"), (["--scenes", "0"], "--scenes"),
                                         (["--jobs", "0"], "--jobs"), (["--counts", "-5"], "--counts"),
                                         (["--counts", "10,1500"], "--counts")])
def test_bad_bench_arguments_are_one_line_errors(tmp_path, capsys, args, field):
    assert main(["bench", "--out", str(tmp_path), *args]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and err.startswith(f"error: {field}")
    assert not re.search(r"Traceback", err)


def test_report_sets_dapf_beside_the_classic_field(tiny):
    rows = csv_rows(tiny / CSV_NAME)
    report = (tiny / REPORT_NAME).read_text()
    table = table_rows(report, "DAPF beside the classic potential field")
    assert [row[0] for row in table] == ["10", "30"]
    for n, scenes, dapf, classic, only_dapf, only_classic in table:
        found = {(r["scene"], r["planner"]): r["found"] == "1" for r in rows if r["n"] == n}
        names = {scene for scene, _ in found}
        assert int(scenes) == len(names) == 3
        assert int(dapf) == sum(found[(k, "dapf")] for k in names)
        assert int(classic) == sum(found[(k, "classic")] for k in names)
        assert int(only_dapf) == sum(found[(k, "dapf")] and not found[(k, "classic")] for k in names)
        assert int(only_classic) == sum(found[(k, "classic")] and not found[(k, "dapf")] for k in names) == 0
    assert "DAPF found a path on every scene where the classic field did" in report


def test_contrast_counts_scene_by_scene():
    from dapf_core.experiment.report import classic_contrast, contrast

    rows = [{"n": 5, "scene": f"s{k}", "planner": p, "found": f} for k, (d, c) in enumerate([(True, False), (True, True), (False, True)])
            for p, f in (("dapf", d), ("classic", c))]
    assert contrast(rows) == {5: {"scenes": 3, "dapf": 2, "classic": 2, "only_dapf": 1, "only_classic": 1}}
    assert "DAPF failed on some scene" in "\n".join(classic_contrast(rows))
    assert classic_contrast([r for r in rows if r["planner"] == "dapf"]) == []  # an old CSV without classic rows


def test_a_scene_too_dense_to_place_is_refused_at_once():
    """More obstacles than the square can hold are refused before any sampling, naming the
    bound; the bench's own counts, and scenes the suite places, are not."""
    from dapf_core.scenarios.random import placement_problem, random_scenario

    # The check before any sampling says "cannot fit"; the sampler's own give-up does not.
    with pytest.raises(ValueError, match=r"n_obstacles: 1000 obstacles .* cannot fit .* fewer than \d+ may"):
        random_scenario(1000, seed=3)
    for n in (10, 50, 100, 150, 200):
        assert placement_problem(n) is None
        assert len(random_scenario(n, seed=n).obstacles) == n
    assert placement_problem(200, side=(20, 40)) is None  # the dense family of benchmarks/planners.py
    assert placement_problem(59, size=100, side=(3, 12), min_gap=2, rotated=True) is None  # test_many_scenes' densest
