"""The free part of the canvas: the rectangle clear of the floating windows where the scene is drawn largest."""

import numpy as np
import pytest
from shapely.geometry import box

from dapf.style import CAMERA_PRESETS
from dapf.viewport import free_area, parse_layout
from dapf.world import fit_camera, project

# The live page at 1280 x 800 in presentation mode, as the page measured it (CSS pixels).
PANEL, OVERVIEW, CAPTION = (881, 15, 1265, 768), (12, 12, 540, 276), (12, 606, 1092, 788)


def scale_in(rect, aspect):
    return min((rect[2] - rect[0]) / aspect, rect[3] - rect[1])


@pytest.mark.parametrize("aspect", [0.5, 1.0, 1.6, 3.0])
def test_the_free_area_is_clear_of_every_window_and_no_clear_rectangle_beats_it(aspect):
    covers = [PANEL, OVERVIEW, CAPTION]
    area = free_area(1280, 800, covers, aspect)
    assert 0 <= area[0] < area[2] <= 1280 and 0 <= area[1] < area[3] <= 800
    assert all(box(*area).intersection(box(*c)).area == 0 for c in covers)
    # Against rectangles drawn at random (an independent search): none clear of the windows is larger.
    rng = np.random.default_rng(7)
    x0, x1 = np.sort(rng.uniform(0, 1280, (2, 200_000)), axis=0)
    y0, y1 = np.sort(rng.uniform(0, 800, (2, 200_000)), axis=0)
    clear = np.ones(len(x0), dtype=bool)
    for a, b, c, d in covers:
        clear &= (np.minimum(x1, c) <= np.maximum(x0, a)) | (np.minimum(y1, d) <= np.maximum(y0, b))
    assert clear.sum() > 1000
    assert np.minimum((x1 - x0)[clear] / aspect, (y1 - y0)[clear]).max() <= scale_in(area, aspect) + 1e-6

def test_a_wide_scene_goes_below_the_overview_and_a_tall_one_beside_it():
    covers = [PANEL, OVERVIEW, CAPTION]
    assert free_area(1280, 800, covers, 2.0) == (0, 276, 881, 606)
    assert free_area(1280, 800, covers, 0.4) == (540, 0, 881, 606)


def test_windows_outside_the_canvas_or_none_leave_all_of_it():
    assert free_area(1000, 600, [], 1.5) == (0, 0, 1000, 600)
    assert free_area(1000, 600, [(1200, 0, 1400, 600), (-300, -50, -10, 600)], 1.5) == (0, 0, 1000, 600)


def test_the_pages_answer_is_read_or_refused():
    layout = parse_layout('{"width": 1280, "height": 800, "covers": [[881, 15, 1265, 768.5]]}')
    assert layout is not None and (layout.width, layout.height) == (1280, 800)
    assert layout.covers == ((881, 15, 1265, 768.5),)
    for bad in ("", "[]", '{"width": 0, "height": 800, "covers": []}', '{"width": 1, "covers": []}', "null"):
        assert parse_layout(bad) is None, bad


@pytest.mark.parametrize("preset", list(CAMERA_PRESETS))
def test_the_scene_is_fitted_centred_into_an_area_anywhere_on_the_canvas(preset):
    corners = np.array([[x, y, z] for x in (0, 10) for y in (0, 7) for z in (0, 2.45)])
    spec = CAMERA_PRESETS[preset]
    area = (0, 276, 881, 606)
    look, eye = fit_camera(corners, spec.view_from, spec.fov, 1280, 800, area=area)
    px = project(corners, eye, look, (0, 0, 1), spec.fov, 1280, 800)
    assert (px[:, 0] >= area[0]).all() and (px[:, 0] <= area[2]).all()
    assert (px[:, 1] >= area[1]).all() and (px[:, 1] <= area[3]).all()
    centre = (px.min(axis=0) + px.max(axis=0)) / 2
    assert centre == pytest.approx([(area[0] + area[2]) / 2, (area[1] + area[3]) / 2], abs=3)
    span = np.ptp(px, axis=0)
    assert span[0] > 0.8 * (area[2] - area[0]) or span[1] > 0.8 * (area[3] - area[1])  # and filling it
