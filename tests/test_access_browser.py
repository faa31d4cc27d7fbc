"""A real Chromium tab opening the tokened address connects (its websocket carries the key by the
page's cookie, since viser's client drops the query string); one without the key gets the 403 page."""

from __future__ import annotations

import time

import pytest

from .conftest import require_browser

pytestmark = pytest.mark.browser


def test_a_browser_with_the_tokened_link_gets_a_session_and_one_without_does_not():
    from dapf.access import Access
    from dapf.browser import Browser, free_port
    from dapf.server import App
    from dapf_core.scenarios.bundled import bundled_scenario

    require_browser()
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


def test_a_browser_follower_mirrors_the_presenter_and_forks_with_the_button():
    from dapf.access import Access
    from dapf.browser import Browser, free_port
    from dapf.server import App
    from dapf_core.scenarios.bundled import bundled_scenario

    require_browser()
    app = App(bundled_scenario("u_trap"), port=free_port(), access=Access(token="lecturer", follow_key="student"))
    base = f"http://127.0.0.1:{app.server.get_port()}/"

    def until(condition, seconds=90.0):
        deadline = time.time() + seconds
        while time.time() < deadline and not condition():
            time.sleep(0.1)
        return condition()

    try:
        with Browser() as browser:
            lecturer = browser.browser.new_context().new_page()
            lecturer.goto(f"{base}?token=lecturer")
            assert until(lambda: any(s.last_plans is not None for s in app.sessions.values()))
            presenter = next(iter(app.sessions.values()))
            student = browser.browser.new_context().new_page()
            student.goto(f"{base}?follow=student")
            assert until(lambda: len(app.classroom.followers) == 1)
            follower_id, follower = next(iter(app.classroom.followers.items()))
            assert until(lambda: follower.tab.plans is presenter.last_plans)
            student.get_by_role("button", name="Make my own copy").click(timeout=120_000)  # slow frames under load
            assert until(lambda: follower_id in app.sessions and app.sessions[follower_id].last_plans is not None)
            assert app.sessions[follower_id] is not presenter and follower_id not in app.classroom.followers
    finally:
        app.stop()
