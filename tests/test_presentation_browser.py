"""Presentation mode on the real client: the page's own controls and the scene's labels grow."""

import time

import pytest

from .conftest import served_in_browser

pytestmark = pytest.mark.browser


def _wait(condition, timeout=60.0):
    deadline = time.time() + timeout
    while time.time() < deadline:
        if condition():
            return True
        time.sleep(0.05)
    return condition()


def _button(page, name):
    """(font size in CSS px, box height) of a panel button, as the browser lays it out."""
    button = page.get_by_role("button", name=name).first
    size = float(button.evaluate("b => parseFloat(getComputedStyle(b).fontSize)"))
    return size, button.bounding_box()["height"]


def test_presentation_mode_enlarges_buttons_and_labels():
    with served_in_browser("u_trap", 1280, 800) as (app, page, session):
        tab = app.tab_of(session)
        plain_size, plain_height = _button(page, "Replay the method")
        plain_group = _button(page, "Oblique")[0]
        plain_label = tab.scene.markers.parts["goal"][1].font_screen_scale
        tab.present(True)
        assert _wait(lambda: _button(page, "Replay the method")[0] > 1.25 * plain_size)
        size, height = _button(page, "Replay the method")
        assert height > 1.2 * plain_height  # the button grows with its text, nothing is clipped
        assert _button(page, "Oblique")[0] > 1.25 * plain_group  # a button group's too
        assert tab.scene.markers.parts["goal"][1].font_screen_scale == pytest.approx(plain_label * tab.panel.scale)
        tab.present(False)
        assert _wait(lambda: _button(page, "Replay the method")[0] == pytest.approx(plain_size))
        assert tab.scene.markers.parts["goal"][1].font_screen_scale == pytest.approx(plain_label)
