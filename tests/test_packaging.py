"""The wheel as a new user gets it: built from the tree, installed in a fresh venv, run elsewhere."""

import json
import os
import shutil
import subprocess
import sys
import time
import zipfile

import pytest

from .conftest import ROOT, STATIC

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """(bin directory of a fresh venv with the wheel and its runtime dependencies, a directory outside the tree)."""
    base = tmp_path_factory.mktemp("wheel")
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(base / "dist"), str(ROOT)],
                   check=True, capture_output=True, timeout=600)
    wheel = next((base / "dist").glob("dapf-*.whl"))
    names = zipfile.ZipFile(wheel).namelist()
    bundled = sorted(p.name for p in STATIC.glob("*.json"))
    assert sorted(n.split("/")[-1] for n in names if n.startswith("dapf_core/static_scenarios/")) == bundled
    assert not any(n.startswith(("app/", "tests/")) for n in names)  # only the project's own import names
    venv = base / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True, timeout=300)
    pip = subprocess.run([str(venv / "bin" / "pip"), "install", "-q", str(wheel)], capture_output=True, text=True,
                         timeout=900)
    assert pip.returncode == 0, pip.stderr[-2000:]
    elsewhere = base / "elsewhere"
    elsewhere.mkdir()
    return venv / "bin", elsewhere


def run(bin_dir, cwd, *args, **kw):
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    return subprocess.run([str(bin_dir / "dapf"), *args], cwd=cwd, capture_output=True, text=True, env=env,
                          timeout=kw.pop("timeout", 300), **kw)


def test_the_installed_command_plans_from_anywhere(installed):
    bin_dir, elsewhere = installed
    out = run(bin_dir, elsewhere, "--version")
    assert out.returncode == 0 and out.stdout.startswith("dapf 0.")
    shutil.copy(STATIC / "u_trap.json", elsewhere / "s.json")
    out = run(bin_dir, elsewhere, "plan", "-", "--json", input=(elsewhere / "s.json").read_text())
    assert out.returncode == 0, out.stderr
    doc = json.loads(out.stdout)
    assert doc["name"] == "u_trap" and doc["tight"]["found"] and doc["vg"]["found"]
    # The installed library is the wheel's, not this checkout.
    where = subprocess.run([str(bin_dir / "python"), "-c", "import dapf_core, dapf; print(dapf_core.__file__, dapf.__file__)"],
                           cwd=elsewhere, capture_output=True, text=True, timeout=60)
    assert str(ROOT) not in where.stdout and "site-packages" in where.stdout
    # Without the bench extra: stops at once, naming it.
    out = run(bin_dir, elsewhere, "bench", "--counts", "10", "--scenes", "2")
    assert out.returncode == 2 and "pip install 'dapf[bench]'" in out.stderr and not (elsewhere / "bench_out").exists()


def test_the_installed_server_serves_the_bundled_default_and_lists_every_bundled_scenario(installed):
    from .loadtest import gui_messages

    bin_dir, elsewhere = installed
    from dapf.browser import free_port

    port = free_port()
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    server = subprocess.Popen([str(bin_dir / "dapf"), "serve", "--port", str(port)], cwd=elsewhere, env=env,
                              stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        lines = [server.stdout.readline() for _ in range(1)]
        while "serving" not in lines[-1] and len(lines) < 20 and lines[-1]:
            lines.append(server.stdout.readline())
        assert f"serving u_trap at http://127.0.0.1:{port}" in lines[-1], lines
        names = [p.stem for p in sorted(STATIC.glob("*.json"))]
        deadline = time.time() + 120
        seen = b""
        while time.time() < deadline and not all(n.encode() in seen for n in names):
            seen += gui_messages(f"ws://127.0.0.1:{port}", seconds=5.0)
        missing = [n for n in names if n.encode() not in seen]
        assert not missing, f"the page's scenario list lacks {missing}"
    finally:
        server.terminate()
        server.wait(timeout=30)
