"""A tab's camera: a preset (style.CAMERA_PRESETS) framing the whole scene in the part of the
canvas the panel (right) and the floating overview (left) leave free."""

from __future__ import annotations

import time

import numpy as np
import viser

from .style import CAMERA_PRESETS, FLAT_OBSTACLE_TOP, OBSTACLE_TOP, check_camera
from .world import CameraView, fit_camera, scene_size

PANEL_PIXELS = 340  # the control panel's width on the right of the canvas, with its margin
BESIDE_OVERVIEW = 860  # canvas pixels the scene keeps when framed beside the overview


class Camera:
    """The camera of `client`: its preset and how much of the canvas is covered on each side."""

    def __init__(self, client: viser.ClientHandle):
        self.client = client
        self.preset = "oblique"
        self.panel_pixels = PANEL_PIXELS  # how much of the canvas the panel covers (0: hidden)
        self.overview_pixels = 0  # how much the floating overview covers on the left (0: none)
        self._sent: np.ndarray | None = None  # the camera position last sent
        self._sent_at = 0.0  # when (time.monotonic)
        self.view: CameraView | None = None  # the camera last framed (None: none yet); labels are placed in it

    @property
    def flat(self) -> bool:
        """The preset lays the surface flat (the plan view)."""
        return CAMERA_PRESETS[self.preset].flat

    def choose(self, preset: str | None) -> None:
        """Take preset `preset` (None: keep the current one); ValueError naming the known ones."""
        self.preset = check_camera(preset or self.preset)

    def frame(self, bounds, flat: bool) -> None:
        """Frame a scene of scenario `bounds` (obstacles low slabs when `flat`) from the current preset."""
        spec = CAMERA_PRESETS[self.preset]
        w, h = scene_size(bounds)
        top = FLAT_OBSTACLE_TOP if flat else OBSTACLE_TOP
        corners = np.array([[x, y, z] for x in (0.0, w) for y in (0.0, h) for z in (0.0, top)])
        cam = self.client.camera
        width, height = int(cam.image_width or 1280), int(cam.image_height or 800)
        # The overview floats over the top left: keep the scene beside it too where the canvas is
        # wide enough to leave the scene BESIDE_OVERVIEW pixels (a projector); on a smaller one it overlaps.
        left = self.overview_pixels if width - self.panel_pixels - self.overview_pixels >= BESIDE_OVERVIEW else 0
        look, eye = fit_camera(corners, spec.view_from, spec.fov, width, height, covered_right=self.panel_pixels,
                               covered_left=left)
        if self._sent is None or not np.allclose(eye, self._sent, rtol=1e-6, atol=1e-6):
            self._await()  # the same camera again (a lesson's next step, often) cannot leave it between two
        self._sent, self._sent_at = np.asarray(eye, dtype=float), time.monotonic()
        self.view = CameraView(tuple(map(float, eye)), tuple(map(float, look)), (0.0, 0.0, 1.0), spec.fov,  # type: ignore[arg-type]
                               width, height)
        with self.client.atomic():
            cam.fov = spec.fov
            cam.up_direction = (0.0, 0.0, 1.0)
            cam.position = tuple(eye)  # moves look_at along with it ...
            cam.look_at = tuple(look)  # ... so the target is set after (viser's documented order)

    def _await(self, timeout: float = 1.0) -> None:
        """Wait (a little) until the client reports the camera last sent: a new camera sent while the
        client still moves to the previous one can leave it between the two (Oblique, then Plan).
        Only until `timeout` after that camera was sent: a client that has not reported it by then
        is slow to render, not moving, and a click long after the last one is not kept waiting."""
        sent, deadline = self._sent, self._sent_at + timeout
        while sent is not None and time.monotonic() < deadline:
            try:
                here = np.asarray(self.client.camera.position, dtype=float)
            except AssertionError:  # the client has not reported a camera yet
                return
            if np.allclose(here, sent, rtol=1e-3, atol=1e-3):
                return
            time.sleep(0.02)
