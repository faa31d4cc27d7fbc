"""The trap's bowl reads on the surface itself (headless Chromium at projector size, marked
browser): contour lines inside the U and its basin's rim across the mouth, found by pixels at the
projected scene points."""

import numpy as np
import pytest
from shapely.geometry import Point, Polygon

from dapf.style import CONTOUR_LIFT, RIM_COLOR
from dapf.surface import rim_lines

from .conftest import served_in_browser
from .pixels import colour_mask, distance_to_polyline, hue_sat_val, project_to_pixels, shot

pytestmark = pytest.mark.browser
W, H = 1920, 1080
INSIDE = [(262.0, 262.0), (392.0, 262.0), (392.0, 488.0), (262.0, 488.0)]  # the U's inside (walls 30 thick)


@pytest.fixture(scope="module")
def u_trap():
    with served_in_browser("u_trap", W, H) as (app, page, session):
        yield page, session, app.tab_of(session)


def dark_lines(img):
    """The contour lines' pixels: dark and grey (viridis's darkest, purple, is saturated)."""
    _, sat, val = hue_sat_val(img)
    return (val < 0.3) & (sat < 0.4)


@pytest.mark.parametrize("camera", ["plan", "oblique"])
def test_the_u_shows_its_bowl_in_contour_lines_and_its_rim(u_trap, camera):
    page, session, view = u_trap
    img = shot(page, session, view, ["surface"], camera)
    cam = view.client.camera
    # The U's inside on screen: its corners projected at the surface's height there.
    corners = project_to_pixels(cam, view.scene.surface_xyz(np.array(INSIDE), CONTOUR_LIFT), W, H)
    inside = Polygon(corners)
    x0, y0, x1, y1 = (int(v) for v in inside.bounds)
    ys, xs = np.mgrid[y0:y1, x0:x1]
    within = np.array([inside.contains(Point(x, y)) for x, y in zip(xs.ravel(), ys.ravel())]).reshape(xs.shape)
    lines = dark_lines(img)[y0:y1, x0:x1] & within
    area = int(within.sum())
    # Several nested lines cross the floor of the bowl (each a few pixels wide, a wall's length
    # long); from the oblique camera the walls hide part of the floor, and their dark faces are
    # no line: counted from above only.
    if camera == "plan":
        assert lines.sum() > 0.02 * area, f"{camera}: {lines.sum()} contour pixels in the U's {area}"
    # The rim, in its crimson, lies where the basin's rim is, across the U's mouth.
    rim = rim_lines(view.scene.grid)
    assert len(rim)
    ends = project_to_pixels(cam, view.scene.surface_xyz(rim.reshape(-1, 2), CONTOUR_LIFT), W, H).reshape(-1, 2, 2)
    spill = np.argwhere(colour_mask(img, RIM_COLOR))[:, ::-1].astype(float)  # (x, y)
    assert len(spill) > 200, f"{camera}: {len(spill)} rim pixels"
    near = np.zeros(len(spill), bool)
    for a, b in ends:
        near |= distance_to_polyline(spill, np.array([a, b])) < 8
    assert near.mean() > 0.95, f"{camera}: {near.mean():.2f} of the rim colour on the rim"
