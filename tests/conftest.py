"""Shared helpers: independent checks written with shapely only (not dapf's own predicates)."""

import os
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import shapely
from shapely.geometry import LineString, Point, Polygon, box

ROOT = Path(__file__).resolve().parent.parent
STATIC = ROOT / "static_scenarios"

# The planners that must find a path whenever the goal is reachable. The classic potential
# field may legitimately stall in a local minimum: tests treat it by its own rule (test_classic).
STALLS = ("classic",)


def complete_planners():
    """The registry's planners except those that may stall (STALLS), in the registry's order."""
    from dapf_core.run.planners import PLANNER_NAMES

    return tuple(name for name in PLANNER_NAMES if name not in STALLS)

# Hypothesis profiles: `thorough` (make test) runs every property test at its full count,
# `quick` (make test-fast, and the default) a tenth of it, at least 10 examples.
PROFILE = os.environ.get("HYPOTHESIS_PROFILE", "quick")


def examples(full: int) -> int:
    """The example count of a property test under the active profile."""
    return full if PROFILE == "thorough" else max(10, full // 10)


def obstacle_union(scenario):
    """Everything a path may not enter the interior of: the obstacles and the outside of the bounds.

    Outside is included so an obstacle flush with the bounds leaves no zero-width gap along them.
    """
    x0, y0, x1, y1 = scenario.bounds
    pad = max(x1 - x0, y1 - y0)
    outside = box(x0 - pad, y0 - pad, x1 + pad, y1 + pad).difference(box(x0, y0, x1, y1))
    return shapely.unary_union([Polygon(r) for r in scenario.obstacles] + [outside])


def assert_path_valid(scenario, path, union=None):
    """Exact start and goal, inside the bounds, and no segment enters any obstacle's interior."""
    path = np.asarray(path, dtype=float)
    assert len(path) >= 2
    assert tuple(path[0]) == tuple(scenario.start)
    assert tuple(path[-1]) == tuple(scenario.goal)
    x0, y0, x1, y1 = scenario.bounds
    assert (path[:, 0] >= x0).all() and (path[:, 0] <= x1).all()
    assert (path[:, 1] >= y0).all() and (path[:, 1] <= y1).all()
    union = obstacle_union(scenario) if union is None else union
    for a, b in zip(path[:-1], path[1:]):
        geom = LineString([a, b]) if tuple(a) != tuple(b) else Point(a)
        assert not geom.relate_pattern(union, "T********"), f"segment {a} -> {b} enters an obstacle"


def until(condition, timeout: float = 150.0, what: str = "the state") -> None:
    """Wait for `condition()` to hold, polling the state (never a blind sleep); AssertionError naming
    `what` when it has not after `timeout` seconds."""
    import time

    deadline = time.time() + timeout
    while not condition():
        if time.time() > deadline:
            raise AssertionError(f"{what} never came")
        time.sleep(0.05)


def require_browser() -> None:
    """Skip loudly when no browser can be had (see dapf.browser); under CI=true fail instead."""
    import pytest

    from dapf.browser import browser_problem

    problem = browser_problem()
    if problem:
        if os.environ.get("CI") == "true":
            pytest.fail(f"BROWSER MISSING ON CI: {problem}")
        pytest.skip(f"BROWSER TESTS SKIPPED: {problem}")


@contextmanager
def served_in_browser(name: str, width: int = 1000, height: int = 700):
    """The app on a free port with one headless Chromium tab that has planned: (app, page, session).

    Skips loudly when no browser can be had (see dapf.browser); under CI=true that fails instead.
    """
    from dapf.browser import Browser, free_port
    from dapf.server import App
    from dapf_core.scenarios.scenario import load_scenario

    require_browser()
    app = App(load_scenario(STATIC / f"{name}.json"), port=free_port())
    browser = Browser()
    try:
        page, session = browser.open(app, width, height)
        yield app, page, session
    finally:
        browser.close()
        app.stop()


def greenish_share(png: bytes) -> float:
    """Share of a screenshot's pixels in the surface ramp's green-teal part."""
    import io

    from PIL import Image

    pixels = np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(int)
    return float(((pixels[..., 1] > pixels[..., 0] + 40) & (pixels[..., 1] > 100)).mean())


def surface_shown(session, page, timeout: float = 90.0, share: float = 0.01) -> float:
    """Wait for the frame that shows the session's planned state: the plan sent to the tab
    (shown serial = serial), then screenshots until the surface's colours cover `share` of
    the page (or the timeout). Returns the last share seen; never a fixed sleep."""
    import time

    from dapf.screenshot import wait_planned

    deadline = time.time() + timeout
    wait_planned(session, timeout)
    seen = 0.0
    while time.time() < deadline:
        seen = greenish_share(page.screenshot())
        if seen > share:
            break
        time.sleep(0.25)
    return seen


def pytest_sessionstart(session):
    """Compile (or load) the numba kernels once, before any test: the CLI tests start `dapf`
    in fresh processes, which then load the cache instead of compiling and saying so on stderr."""
    from dapf_core.run.compiled import prepare

    prepare()
