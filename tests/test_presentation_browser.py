"""Presentation mode on the real client: the page's own controls and the scene's labels grow."""

import pytest

from .conftest import served_in_browser, until

pytestmark = pytest.mark.browser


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
        until(lambda: _button(page, "Replay the method")[0] > 1.25 * plain_size, 60, "the larger buttons")
        size, height = _button(page, "Replay the method")
        assert height > 1.2 * plain_height  # the button grows with its text, nothing is clipped
        assert _button(page, "Oblique")[0] > 1.25 * plain_group  # a button group's too
        assert tab.scene.markers.parts["goal"][1].font_screen_scale == pytest.approx(plain_label * tab.panel.scale)
        tab.present(False)
        until(lambda: _button(page, "Replay the method")[0] == pytest.approx(plain_size), 60, "the plain buttons")
        assert tab.scene.markers.parts["goal"][1].font_screen_scale == pytest.approx(plain_label)
