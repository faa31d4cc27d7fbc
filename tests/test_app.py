"""The visualiser through a real headless browser: sessions plan, moves re-plan, bad moves keep state."""

import os
import shutil
import socket
import time

import numpy as np
import pytest

from dapf_core.scenario import load_scenario

from .conftest import STATIC, assert_path_valid

CHROMIUM = "/usr/bin/chromium"
FLAGS = ["--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync"]

pytestmark = pytest.mark.browser


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def served():
    if not (os.path.exists(CHROMIUM) and shutil.which(CHROMIUM)):
        pytest.skip(f"BROWSER TESTS SKIPPED: {CHROMIUM} missing (install it: apt-get install -y chromium)")
    playwright = pytest.importorskip("playwright.sync_api", reason="BROWSER TESTS SKIPPED: playwright not installed")
    from app.server import App

    app = App(load_scenario(STATIC / "u_trap.json"), port=free_port())
    pw = playwright.sync_playwright().start()
    browser = pw.chromium.launch(executable_path=CHROMIUM, args=FLAGS)
    context = browser.new_context(viewport={"width": 1000, "height": 700})
    page = context.new_page()
    page.goto(f"http://127.0.0.1:{app.server.get_port()}/?fixedDpr=1")
    deadline = time.time() + 60
    while not app.sessions and time.time() < deadline:
        time.sleep(0.1)
    assert app.sessions, "the browser never connected"
    session = next(iter(app.sessions.values()))
    assert session.replanner.idle(60)
    yield app, session, page
    browser.close()
    pw.stop()
    app.stop()


def test_page_connects_plans_and_replans_on_moves(served):
    app, session, page = served
    plans = session.last_plans
    assert plans is not None and plans.vg.found and plans.dapf.found
    assert "| vg | yes |" in session.stats.content
    first = plans.vg.length

    assert session.move_endpoint("start", (120.0, 300.0))
    assert session.replanner.idle(60)
    moved = session.last_plans
    assert moved.vg.path[0].tolist() == [120.0, 300.0]
    assert_path_valid(session.scenario, moved.vg.path)
    assert moved.vg.length != pytest.approx(first)

    # Into the obstacle: refused with a message, the last valid scenario and paths are kept.
    serial = session.shown_serial
    assert not session.move_endpoint("start", (300.0, 240.0))
    assert "inside obstacle" in session.status.content
    assert session.scenario.start == (120.0, 300.0)
    assert session.shown_serial == serial


def test_a_burst_of_moves_is_latest_wins(served):
    app, session, page = served
    before = session.replanner.runs
    targets = [(100.0 + k, 300.0 + (k % 7)) for k in range(60)]
    for xy in targets:
        session.move_endpoint("start", xy)
    assert session.replanner.idle(60)
    runs = session.replanner.runs - before
    assert 1 <= runs < len(targets)
    assert session.last_plans.vg.path[0].tolist() == list(targets[-1])


def test_each_tab_is_its_own_session(served):
    app, session, page = served
    other = page.context.new_page()
    other.goto(page.url)
    deadline = time.time() + 60
    while len(app.sessions) < 2 and time.time() < deadline:
        time.sleep(0.1)
    assert len(app.sessions) == 2
    second = [s for s in app.sessions.values() if s is not session][0]
    assert second.replanner.idle(60)
    session.move_endpoint("goal", (640.0, 380.0))
    assert session.replanner.idle(60)
    assert second.scenario.goal == (650.0, 375.0)
    assert session.scenario.goal == (640.0, 380.0)


def test_surface_colours_reach_the_screen(served):
    app, session, page = served
    png = page.screenshot()
    import io

    from PIL import Image

    pixels = np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(int)
    # Some of the colour ramp (viridis-like: green-teal, purple) is drawn somewhere in the canvas.
    greenish = (pixels[..., 1] > pixels[..., 0] + 40) & (pixels[..., 1] > 100)
    assert greenish.mean() > 0.01
