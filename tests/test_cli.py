import json
import subprocess
import sys

from .conftest import STATIC

DAPF = [sys.executable, "-m", "dapf"]


def run(*args):
    return subprocess.run([*DAPF, *args], capture_output=True, text=True, timeout=300)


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
        assert set(d) >= {"scenario", "name", "dapf", "pruned", "tight", "vg"}
        for key in ("dapf", "pruned", "tight", "vg"):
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
    assert not any(unreachable[k]["found"] for k in ("dapf", "pruned", "tight", "vg"))


def test_plan_human_table_and_field_option():
    out = run("plan", str(STATIC / "wall_gap.json"), "--field", "paper")
    assert out.returncode == 0, out.stderr
    assert "vg" in out.stdout and "dapf" in out.stdout


def test_plan_missing_file_is_one_line():
    out = run("plan", "/no/such/file.json")
    assert out.returncode == 2 and out.stderr.count("\n") == 1 and "Traceback" not in out.stderr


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
                           (["serve", "--time-limit", "-3"], "--time-limit")):
        out = run(*args)
        assert out.returncode == 2 and out.stderr.strip().count("\n") == 0 and fragment in out.stderr, out.stderr
