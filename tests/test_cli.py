import json
import subprocess
import sys

import pytest

from .conftest import STATIC, complete_planners

DAPF = [sys.executable, "-m", "dapf"]


def run(*args, cwd=None):
    return subprocess.run([*DAPF, *args], capture_output=True, text=True, timeout=300, cwd=cwd)


def test_plan_json_schema_and_exit_code(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text('{"bounds": [0, 0, 1, 1]}')
    files = [str(STATIC / "u_trap.json"), str(bad), str(STATIC / "unreachable.json")]
    out = run("plan", *files, "--json")
    assert out.returncode == 2
    assert "Traceback" not in out.stderr
    assert out.stderr.strip().splitlines() == [f"error: {bad}: start: missing required field"]
    lines = [json.loads(line) for line in out.stdout.strip().splitlines()]
    assert [d["scenario"] for d in lines] == [files[0], files[2]]
    for d in lines:
        assert set(d) >= {"scenario", "name", "dapf", "pruned", "tight", "vg", "classic"}
        for key in ("dapf", "pruned", "tight", "vg", "classic"):
            r = d[key]
            assert set(r) >= {"found", "length", "seconds", "path"}
            assert isinstance(r["seconds"], float) and r["seconds"] >= 0
            if r["found"]:
                assert r["path"][0] == [100.0, 375.0] and r["path"][-1] == [650.0, 375.0]
                assert r["length"] > 0
            else:
                assert r["length"] is None and r["path"] == []
        assert "local_minima" in d["dapf"]
    trap, unreachable = lines
    assert all(trap[k]["found"] for k in ("dapf", "pruned", "tight", "vg"))
    assert not any(unreachable[k]["found"] for k in ("dapf", "pruned", "tight", "vg", "classic"))
    stuck = trap["classic"]  # the classic field stalls inside the U
    assert stuck["found"] is False and len(stuck["stuck_at"]) == 2 and stuck["reason"].startswith("stuck in a local minimum")
    assert stuck["walk"][0] == [100.0, 375.0] and stuck["walk"][-1] == stuck["stuck_at"] and stuck["steps"] > 0


def test_plan_human_table_and_field_option():
    from dapf_core.run.plan import plan
    from dapf_core.scenarios.params import FieldParams
    from dapf_core.scenarios.scenario import load_scenario

    out = run("plan", str(STATIC / "wall_gap.json"), "--field", "paper")
    assert out.returncode == 0, out.stderr
    lines = out.stdout.splitlines()
    assert lines[0].startswith(str(STATIC / "wall_gap.json")) and "(wall_gap)" in lines[0]
    rows = {line.split()[0]: line.split() for line in lines[2:]}
    assert list(rows) == ["dapf", "pruned", "tight", "vg", "classic"]
    # Each row's length is the planner's own, and the VG row's ratio is 1.
    plans = plan(load_scenario(STATIC / "wall_gap.json"), FieldParams(field="paper"))
    for key in complete_planners():
        cells = rows[key]
        assert cells[1] == "true" and float(cells[2]) == pytest.approx(plans[key].length, abs=0.006)
    assert rows["classic"][1] == "false" and "stuck in a local minimum at" in " ".join(rows["classic"])
    assert rows["vg"][3] == "1.0000" and float(rows["dapf"][3]) >= 1.0
    assert "grid" in " ".join(rows["dapf"]) and "local minima" in " ".join(rows["dapf"])


def test_plan_missing_file_is_one_line():
    out = run("plan", "/no/such/file.json")
    assert out.returncode == 2 and out.stderr.count("\n") == 1 and "Traceback" not in out.stderr


def test_plan_takes_a_bundled_scenarios_name_outside_the_tree(tmp_path):
    """`dapf plan u_trap` from any directory plans the bundled u_trap (a file of that name wins)."""
    from dapf_core.scenarios.bundled import bundled_scenario

    out = run("plan", "u_trap", "--json", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    line = json.loads(out.stdout.splitlines()[0])
    assert line["scenario"] == "u_trap" and line["name"] == bundled_scenario("u_trap").name
    assert line["vg"]["found"] is True and line["tight"]["found"] is True
    out = run("plan", "no_such_scene", cwd=tmp_path)
    assert out.returncode == 2 and "no_such_scene" in out.stderr and "Traceback" not in out.stderr


def test_shot_without_a_browser_says_how_to_install_one(tmp_path, monkeypatch, capsys):
    from dapf.cli import main

    monkeypatch.setenv("DAPF_CHROMIUM", str(tmp_path / "no-chromium"))
    assert main(["shot", str(STATIC / "u_trap.json"), "-o", str(tmp_path / "x.png")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "apt-get install -y chromium" in err
    assert not (tmp_path / "x.png").exists()


def test_serve_refuses_bad_options_and_files_before_starting(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text("[1, 2")
    for args, fragment in ((["serve", str(bad)], "not valid JSON"), (["serve", "--port", "0"], "--port"),
                           (["serve", "--time-limit", "-3"], "--time-limit"),
                           (["serve", "--lesson", "no-such-lesson"], "no bundled lesson of that name"),
                           (["serve", "--lesson", str(bad)], "bad.json")):
        out = run(*args)
        assert out.returncode == 2 and out.stderr.strip().count("\n") == 0 and fragment in out.stderr, out.stderr


def test_version_help_and_no_heavy_imports_before_parsing():
    out = run("--version")
    assert out.returncode == 0 and out.stdout.strip().startswith("dapf 0.")
    import dapf_core

    assert out.stdout.split()[1] == dapf_core.__version__
    for sub in ("plan", "serve", "shot", "bench"):
        help_text = run(sub, "--help").stdout
        assert "(default:" in help_text, sub  # every option says its default
    # `dapf --help` answers without loading the numerical stack (that is what made it take seconds).
    probe = subprocess.run([sys.executable, "-c", (
        "import sys\nfrom dapf.cli import main\n"
        "try:\n    main(['--help'])\nexcept SystemExit:\n    pass\n"
        "print(sorted(m for m in ('numpy', 'scipy', 'shapely', 'viser', 'trimesh') if m in sys.modules))")],
        capture_output=True, text=True, timeout=60)
    assert probe.stdout.strip().splitlines()[-1] == "[]", probe.stdout


def test_plan_reads_standard_input_and_a_closed_pipe_ends_quietly():
    text = (STATIC / "u_trap.json").read_text()
    out = subprocess.run([*DAPF, "plan", "-", "--json"], input=text, capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    doc = json.loads(out.stdout)
    assert doc["scenario"] == "-" and doc["name"] == "u_trap" and doc["vg"]["found"]
    bad = subprocess.run([*DAPF, "plan", "-"], input="{", capture_output=True, text=True, timeout=60)
    assert bad.returncode == 2 and bad.stderr.startswith("error: <stdin>: file: not valid JSON")
    # `dapf plan a b --json | head -c 10`: the reader leaves early; no traceback, no error status.
    files = [str(STATIC / f"{n}.json") for n in ("u_trap", "maze", "wall_gap")]
    proc = subprocess.Popen([*DAPF, "plan", *files, "--json"], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    assert len(proc.stdout.read(10)) == 10
    proc.stdout.close()
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=120) == 0 and "Traceback" not in err and "BrokenPipe" not in err, err


def test_an_option_error_is_printed_once_before_any_work():
    files = [str(STATIC / f"{n}.json") for n in ("u_trap", "maze", "wall_gap")]
    out = run("plan", *files, "--dh", "-1")
    assert out.returncode == 2 and out.stdout == ""
    assert out.stderr.strip().splitlines() == ["error: --dh: must be a positive finite number, got -1.0"]


def test_commands_name_the_extra_they_need_before_doing_any_work(tmp_path):
    # matplotlib blocked as if not installed: `dapf bench` stops at once, naming the extra.
    code = ("import sys\nsys.modules['matplotlib'] = None\nfrom dapf.cli import main\n"
            f"sys.exit(main(['bench', '--counts', '10', '--scenes', '2', '--out', {str(tmp_path / 'b')!r}]))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert out.returncode == 2 and "pip install 'dapf[bench]'" in out.stderr and out.stderr.count("\n") == 1
    assert not (tmp_path / "b").exists()  # no scene was computed
    code = ("import sys\nsys.modules['playwright'] = None\nfrom dapf.cli import main\n"
            f"sys.exit(main(['shot', {str(STATIC / 'u_trap.json')!r}, '-o', {str(tmp_path / 'x.png')!r}]))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert out.returncode == 2 and "pip install 'dapf[shot]'" in out.stderr


def test_prepare_says_so_only_when_numba_compiles():
    """`dapf plan` prepares the kernels first; the notice comes only with a real compilation."""
    from numba import njit

    from dapf_core.run.compiled import NOTICE, prepare

    heard = []
    prepare(heard.append)  # the session already compiled everything: loads only
    assert heard == []

    @njit
    def fresh(x):  # not cached: compiling it is what a first run after install does
        return x + 1

    from numba.core import event

    from dapf_core.run.compiled import _FirstCompile

    listener = _FirstCompile(heard.append)
    with event.install_listener("numba:compile", listener):
        assert fresh(1) == 2
        assert fresh(2.0) == 3.0
    assert heard == [NOTICE]


def test_shot_lesson_refuses_bad_options_in_one_line_before_any_work(tmp_path):
    for args, fragment in ((["--lesson", "no-such-lesson"], "no bundled lesson of that name"),
                           (["--lesson", "potential-fields", "--step", "9"], "--step: a step of the lesson potential-fields, 1 to 8"),
                           (["--lesson", "potential-fields", "--camera", "plan"], "--camera: not with --lesson"),
                           (["--lesson", "potential-fields", str(tmp_path / "a.json")], "SCENARIO: not with --lesson"),
                           (["--lesson", "potential-fields", "-o", str(tmp_path / "deck.png")], "8 steps need a directory")):
        out = run("shot", *args, *([] if "-o" in args else ["-o", str(tmp_path) + "/"]))
        assert out.returncode == 2 and out.stderr.strip().count("\n") == 0 and fragment in out.stderr, out.stderr
    out = run("shot", "-o", str(tmp_path / "x.png"))
    assert out.returncode == 2 and "SCENARIO" in out.stderr


def test_shot_help_says_each_default_once():
    out = run("shot", "--help")
    assert out.returncode == 0
    import re

    entries: dict[str, str] = {}  # option -> its help text (an entry starts a line with the option)
    name = None
    for line in out.stdout.split("options:", 1)[1].splitlines():
        start = re.match(r"^  (?:-\w, )?(--[\w-]+)", line)
        name = start.group(1) if start else name
        if name:
            entries[name] = entries.get(name, "") + " " + line.strip()
    for option in ("--width", "--height", "--frames", "--fps", "--camera"):
        assert entries[option].count("default") == 1, f"{option}: {entries[option]}"
    assert "(default: None)" not in out.stdout and "(default: False)" not in out.stdout
