"""Every script in examples/ runs to the end with no arguments and prints what it promises.

Each runs in its own process with this interpreter (so a planner registered by 04 stays there);
its output is parsed and checked against what must hold: lengths at least the visibility
graph's optimum, a mesh of two triangles per drawn grid cell, a replayed parent chain that is
DAPF's raw path, the new planner's row in `dapf plan`'s table.
"""

import math
import re
import signal
import socket
import subprocess
import sys
import urllib.request
from pathlib import Path

import pytest

from dapf_core.run.planners import PLANNER_NAMES, PLANNERS

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
SCRIPTS = sorted(EXAMPLES.glob("[0-9][0-9]_*.py"))
LABELS = {p.name: p.label for p in PLANNERS}
EPS = 5e-5  # the tables print ratios to 4 decimals


def run(script: Path, *args: str) -> str:
    out = subprocess.run([sys.executable, str(script), *args], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, f"{script.name} exited {out.returncode}:\n{out.stderr[-2000:]}"
    return out.stdout


def check_plan_table(out: str) -> None:
    rows = {}
    for name, label in LABELS.items():
        line = next(line for line in out.splitlines() if line.startswith(label + " "))
        rows[name] = line[len(label):].split()
    vg = float(rows["vg"][1])
    assert rows["vg"][:3] == ["true", rows["vg"][1], "1.0000"]
    for name in ("dapf", "pruned", "tight"):
        found, length, ratio = rows[name][:3]
        assert found == "true" and abs(float(ratio) - float(length) / vg) <= EPS and float(ratio) >= 1 - EPS
    assert float(rows["dapf"][1]) >= float(rows["pruned"][1]) >= float(rows["tight"][1]) >= vg - 0.01
    assert rows["classic"][0] == "false" and "stuck in a local minimum" in " ".join(rows["classic"])  # the U traps it
    assert int(re.search(r"local minima DAPF escaped: (\d+)", out).group(1)) >= 1


def check_mesh(out: str) -> None:
    nx, ny, step, vertices, faces = map(int, re.search(
        r"field grid (\d+) x (\d+) nodes, drawn every (\d+): mesh of (\d+) vertices and (\d+) triangles", out).groups())
    cols, rows = math.ceil(nx / step), math.ceil(ny / step)
    assert vertices == rows * cols and faces == 2 * (rows - 1) * (cols - 1)  # two triangles per drawn cell
    assert "scene built: /field, /start, /goal" in out and "serving on" not in out


def check_replay(out: str) -> None:
    assert re.search(r"descent from the start: (\d+) steps .* reached the goal: True", out)
    steps = [(int(s), float(length)) for s, length in re.findall(r"step +(\d+): at .*, path behind +([\d.]+) long", out)]
    assert len(steps) == 10 and steps[0] == (0, 0.0) and [s for s, _ in steps] == sorted({s for s, _ in steps})
    assert "local minimum 1 at" in out
    assert "the same as plans.dapf.path: True" in out


def check_new_planner(out: str) -> None:
    assert re.search(r"registered: .*\bstraight$", out, re.MULTILINE)
    straight = math.hypot(700 - 50, 600 - 50)  # empty.json: start (50, 50), goal (700, 600), nothing between
    empty, u_trap = out.split("u_trap.json")[0], out.split("u_trap.json")[1]
    assert f"on 'empty' the straight line is {straight:.2f} long, the visibility graph's {straight:.2f}" in out
    assert re.search(rf"^  straight true +{straight:.2f} +1\.0000 ", empty, re.MULTILINE)
    assert re.search(r"^  straight false .* the straight line crosses an obstacle$", u_trap, re.MULTILINE)
    for name in PLANNER_NAMES:  # the others are still there, before it
        assert re.search(rf"^  {name} ", u_trap, re.MULTILINE)


def check_family(out: str) -> None:
    scenes = int(re.search(r"family: (\d+) random scenes", out).group(1))
    for name in PLANNER_NAMES:
        found, *cells = re.search(rf"^{name} +(\d+/\d+) +(.*)$", out, re.MULTILINE).groups()[0:2]
        assert found.endswith(f"/{scenes}")
        if name == "classic":
            continue  # it may stall: its ratios cover the scenes it solved
        assert found == f"{scenes}/{scenes}"
        median, worst, ms = map(float, cells[0].split())
        assert 1 - EPS <= median <= worst and ms >= 0
    vg_line = re.search(r"^vg .*$", out, re.MULTILINE).group(0).split()
    assert vg_line[2:4] == ["1.0000", "1.0000"]


def check_replay_in_viser(out: str) -> None:
    steps = int(re.search(r"descent from the start: (\d+) steps, [1-9]\d* local minima escaped", out).group(1))
    shown = [tuple(map(int, m)) for m in re.findall(
        r"step (\d+): (\d+) nodes taken, (\d+) on the frontier, path behind (\d+) nodes", out)]
    assert [s for s, *_ in shown] == [0, steps // 2, steps - 1]
    for step, taken, frontier, behind in shown:
        assert taken == step + 1 and 1 <= behind <= taken and frontier >= 1
    assert shown[0][3] == 1 and "serving on" not in out


CHECKS = {
    "01_plan_a_scenario.py": check_plan_table,
    "02_field_as_a_mesh.py": check_mesh,
    "03_replay_a_trace.py": check_replay,
    "04_add_a_planner.py": check_new_planner,
    "05_benchmark_a_family.py": check_family,
    "06_replay_in_viser.py": check_replay_in_viser,
}
SERVING = ["02_field_as_a_mesh.py", "06_replay_in_viser.py"]


def test_every_example_is_checked_and_short():
    assert [s.name for s in SCRIPTS] == sorted(CHECKS)
    for script in SCRIPTS:
        text = script.read_text()
        assert text.startswith('"""') and len(text.splitlines()) < 80, script.name


@pytest.mark.parametrize("script", SCRIPTS, ids=[s.stem for s in SCRIPTS])
def test_example_runs_with_no_arguments(script):
    CHECKS[script.name](run(script))


@pytest.mark.parametrize("name", SERVING)
def test_viser_examples_serve_with_serve_until_ctrl_c(name):
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    script = EXAMPLES / name
    proc = subprocess.Popen([sys.executable, str(script), "--serve", "--port", str(port)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        for line in proc.stdout:  # waits for the line, not for a time
            if line.startswith("serving on "):
                url = line.split()[2]
                break
        else:
            pytest.fail(f"no 'serving on' line; stderr: {proc.stderr.read()[-2000:]}")
        assert url.startswith("http://127.0.0.1:")
        with urllib.request.urlopen(url, timeout=30) as page:
            assert page.status == 200 and b"<html" in page.read().lower()
        proc.send_signal(signal.SIGINT)  # Ctrl+C
        assert proc.wait(timeout=60) == 0
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
