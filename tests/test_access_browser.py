"""A real Chromium tab opening the tokened address connects (its websocket carries the key by the
page's cookie, since viser's client drops the query string); one without the key gets the 403 page."""

from __future__ import annotations

import os
import time

import pytest

pytestmark = pytest.mark.browser


def test_a_browser_with_the_tokened_link_gets_a_session_and_one_without_does_not():
    from dapf.access import Access
    from dapf.browser import Browser, browser_problem, free_port
    from dapf.server import App
    from dapf_core.scenarios.bundled import bundled_scenario

    problem = browser_problem()
    if problem:
        if os.environ.get("CI") == "true":
            pytest.fail(f"BROWSER MISSING ON CI: {problem}")
        pytest.skip(f"BROWSER TESTS SKIPPED: {problem}")
    app = App(bundled_scenario("u_trap"), port=free_port(), access=Access(token="classroom-key"))
    base = f"http://127.0.0.1:{app.server.get_port()}/"
    try:
        with Browser() as browser:
            stranger = browser.browser.new_context().new_page()
            response = stranger.goto(base)
            assert response is not None and response.status == 403
            assert "asks for its key" in stranger.content()
            student = browser.browser.new_context().new_page()
            response = student.goto(f"{base}?token=classroom-key")
            assert response is not None and response.status == 200
            deadline = time.time() + 90
            while time.time() < deadline and not any(s.last_plans is not None for s in app.sessions.values()):
                time.sleep(0.1)
            assert len(app.sessions) == 1 and next(iter(app.sessions.values())).last_plans is not None
            assert app.guard.gate.refused >= 1
    finally:
        app.stop()
