"""The trap's bowl reads on the surface itself (headless Chromium at projector size, marked
browser): contour lines inside the U and its basin's bold rim across the mouth, found by pixels
at the projected scene points."""

import numpy as np
import pytest
from shapely.geometry import Point, Polygon

from dapf.style import CONTOUR_LIFT
from dapf.surface import contour_lines, rim_lines

from .conftest import served_in_browser
from .pixels import hue_sat_val, project_to_pixels, shot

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
    # The rim, three times as thick as a contour, runs across the U's mouth: dark pixels all along
    # its projection, in a band as wide as it (no ordinary contour runs along it).
    rim = rim_lines(view.scene.grid)
    assert len(rim)
    ends = project_to_pixels(cam, view.scene.surface_xyz(rim.reshape(-1, 2), CONTOUR_LIFT), W, H).reshape(-1, 2, 2)
    dark = dark_lines(img)
    samples = np.concatenate([np.linspace(a, b, 4, endpoint=False) for a, b in ends])
    found = [dark[int(y) - 2: int(y) + 3, int(x) - 2: int(x) + 3].mean() for x, y in samples]
    assert np.mean(np.array(found) > 0.3) > 0.85, f"{camera}: the rim is missing along part of its projection"
    # Thicker than an ordinary contour: more of a patch centred on it is dark than on the contour
    # lines inside the U.
    lines = contour_lines(view.scene.grid)
    mids = lines.mean(axis=1)
    inner = lines[[Polygon(INSIDE).contains(Point(*m)) for m in mids]]
    px = project_to_pixels(cam, view.scene.surface_xyz(inner.mean(axis=1), CONTOUR_LIFT), W, H)
    thin = [dark[int(y) - 2: int(y) + 3, int(x) - 2: int(x) + 3].mean() for x, y in px]
    assert np.median(found) > 1.4 * np.median(thin), f"{camera}: rim {np.median(found):.2f}, contour {np.median(thin):.2f}"
