"""A map uploaded through the panel on the real client (headless Chromium): an image with the
panel's cell size becomes a scene in world units, drawn as one mesh, grey exactly over its
occupied cells in the plan view."""

from types import SimpleNamespace

import numpy as np
import pytest

from dapf.layers.obstacles import ObstaclesLayer
from dapf.screenshot import settled_screenshot, wait_planned
from dapf.style import FLAT_OBSTACLE_TOP, OBSTACLE_COLOR
from dapf_core.maps.grid import OccupancyGrid
from dapf_core.maps.image import write_image

from .conftest import served_in_browser
from .pixels import pixels, project_to_pixels
from .test_drawing_browser import looking_down, on_canvas, wait_for

pytestmark = pytest.mark.browser
W, H = 1100, 700
SIDE = 88  # cells a side: 2 x 2 blocks every 4 cells, 22 x 22 = 484 obstacles (drawn as one mesh)


def test_an_uploaded_image_map_is_one_mesh_grey_over_its_occupied_cells(tmp_path):
    from viser._gui_handles import UploadedFile

    occ = np.zeros((SIDE, SIDE), bool)
    for j in range(0, SIDE, 4):
        for i in range(0, SIDE, 4):
            occ[j:j + 2, i:i + 2] = True
    write_image(tmp_path / "blocks.png", OccupancyGrid(occ))
    with served_in_browser("u_trap", W, H) as (app, page, session):
        view = app.tab_of(session)
        panel = view.panel
        panel.map_resolution.value = 0.5
        real = panel.upload
        panel.upload = SimpleNamespace(value=UploadedFile("blocks.png", (tmp_path / "blocks.png").read_bytes()))
        panel._uploaded()
        panel.upload = real
        assert session.scenario.bounds == (0.0, 0.0, SIDE * 0.5, SIDE * 0.5), panel.status.content
        assert len(session.scenario.obstacles) == 484 and session.origin_label == "blocks.png (uploaded)"
        layer = view.scene.stack.get("obstacles", ObstaclesLayer)
        assert layer.mesh is not None and not layer.solids
        reports = []
        view.client.camera.on_update(lambda cam: reports.append(looking_down(view)))
        view.frame("plan")
        assert wait_for(lambda: reports and reports[-1], 120), "the client never reported the plan view"
        wait_planned(session)
        img = pixels(settled_screenshot(page))
        grey = np.abs(img - np.array(OBSTACLE_COLOR)).max(axis=2) < 40
        grey &= img.max(axis=2) - img.min(axis=2) < 25  # and unsaturated (the sheet's greens come close)
        checked = {True: 0, False: 0}
        for j in range(0, SIDE, 2):
            for i in range(0, SIDE, 2):  # the centre of each 2 x 2 square of cells: a block or a gap
                xy = ((i + 1) * 0.5, (j + 1) * 0.5)
                if min(np.hypot(*np.subtract(xy, getattr(session.scenario, e))) for e in ("start", "goal")) < 3:
                    continue  # under the start's or goal's marker and label
                p = view.scene.scene_xyz(np.array([[xy[0], xy[1], FLAT_OBSTACLE_TOP]]))
                u, v = project_to_pixels(view.client.camera, p, W, H)[0]
                if not (0 <= u < W and 0 <= v < H) or not on_canvas(page, u, v):
                    continue
                blocked = bool(occ[j, i])
                assert grey[int(v), int(u)] == blocked, (i, j, blocked, img[int(v), int(u)])
                checked[blocked] += 1
        assert checked[True] > 100 and checked[False] > 100
