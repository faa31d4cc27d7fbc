"""A tab's camera: a preset (style.CAMERA_PRESETS) framing the whole scene in the part of the
canvas that the page's floating windows (the panel, the overview, the caption) leave free,
measured by the page in CSS pixels (viewport.py); estimated when the page does not answer."""

from __future__ import annotations

import threading
import time

import numpy as np
import viser

from .style import CAMERA_PRESETS, FLAT_OBSTACLE_TOP, OBSTACLE_TOP, check_camera
from .viewport import Layout, free_area, measure
from .world import fit_camera, project, scene_size

PANEL_PIXELS = 340  # the control panel's width on the right of the canvas, with its margin
BESIDE_OVERVIEW = 860  # canvas pixels the scene keeps when framed beside the estimated overview
ANSWER_SECONDS = 10.0  # how long a page that answers may take to measure its layout (two of its frames)
PROBE_SECONDS = 120.0  # how long a new page may take to answer at all (it loads the scene first)


class Camera:
    """The camera of `client`: its preset, and where the page's windows lie when it frames the scene.

    A page is asked for its layout only once it has answered a first request, sent in the background:
    a client that runs no JavaScript (the load test's) never holds up a frame, and a page that
    answers late has the scene framed again in its layout, unless its camera was moved meanwhile."""

    def __init__(self, client: viser.ClientHandle):
        self.client = client
        self.preset = "oblique"
        # The estimate when the page does not measure: canvas pixels covered by the panel on the right
        # and the overview on the left (0: none).
        self.panel_pixels = PANEL_PIXELS
        self.overview_pixels = 0
        self.measured = True  # ask the page where its windows lie (False: a figure, which lays out its own page)
        self.layout: Layout | None = None  # the layout the camera was last framed in (None: not yet)
        self._answering = False  # the page answered the last measurement
        self._probing = False  # a background request for the page's first answer is out
        self._last: tuple | None = None  # (bounds, flat) of the last frame, framed again on the first answer
        self._lock = threading.Lock()  # one frame at a time (the first answer's comes from its own thread)
        self._sent: np.ndarray | None = None  # the camera position last sent

    @property
    def flat(self) -> bool:
        """The preset lays the surface flat (the plan view)."""
        return CAMERA_PRESETS[self.preset].flat

    @property
    def page_measures(self) -> bool:
        """The page has answered a request for its layout (and the scene was framed in it since)."""
        return self._answering and not self._probing

    def choose(self, preset: str | None) -> None:
        """Take preset `preset` (None: keep the current one); ValueError naming the known ones."""
        self.preset = check_camera(preset or self.preset)

    def keep_clear(self, right: int, left: int = 0) -> None:
        """A figure's own page: frame beside `right` canvas pixels on the right and `left` on the left,
        without asking the page (it hides the panel and the overview, and draws its legend)."""
        self.panel_pixels, self.overview_pixels, self.measured = right, left, False

    def frame(self, bounds, flat: bool) -> None:
        """Frame a scene of scenario `bounds` (obstacles low slabs when `flat`) from the current preset."""
        with self._lock:
            self._last = (bounds, flat)
            self._frame(bounds, flat)

    def _frame(self, bounds, flat: bool) -> None:
        spec = CAMERA_PRESETS[self.preset]
        w, h = scene_size(bounds)
        top = FLAT_OBSTACLE_TOP if flat else OBSTACLE_TOP
        corners = np.array([[x, y, z] for x in (0.0, w) for y in (0.0, h) for z in (0.0, top)])
        layout = self.layout = self._layout()
        # The scene's picture drawn as large as it can be in the part of the canvas the windows leave free.
        look, eye = fit_camera(corners, spec.view_from, spec.fov, layout.width, layout.height)
        span = np.ptp(project(corners, eye, look, (0.0, 0.0, 1.0), spec.fov, layout.width, layout.height), axis=0)
        area = free_area(layout.width, layout.height, layout.covers, float(span[0] / max(span[1], 1e-9)))
        look, eye = fit_camera(corners, spec.view_from, spec.fov, layout.width, layout.height, area=area)
        self._await()
        self._sent = np.asarray(eye, dtype=float)
        cam = self.client.camera
        with self.client.atomic():
            cam.fov = spec.fov
            cam.up_direction = (0.0, 0.0, 1.0)
            cam.position = tuple(eye)  # moves look_at along with it ...
            cam.look_at = tuple(look)  # ... so the target is set after (viser's documented order)

    def _layout(self) -> Layout:
        """The page's layout in CSS pixels as it measures it; else an estimate in the canvas pixels viser
        reports (the panel on the right; the overview on the left where the canvas is wide enough to
        leave the scene BESIDE_OVERVIEW pixels beside it, a projector; on a smaller one it overlaps)."""
        if self.measured and self._answering:
            found = measure(self.client, ANSWER_SECONDS)
            if found is not None:
                return found
            self._answering = False
        if self.measured and not self._probing:
            self._probing = True
            threading.Thread(target=self._probe, name="dapf-layout-probe", daemon=True).start()
        cam = self.client.camera
        width, height = float(cam.image_width or 1280), float(cam.image_height or 800)
        covers = [(width - self.panel_pixels, 0.0, width, height)] if self.panel_pixels else []
        if self.overview_pixels and width - self.panel_pixels - self.overview_pixels >= BESIDE_OVERVIEW:
            covers.append((0.0, 0.0, float(self.overview_pixels), height))
        return Layout(width, height, tuple(covers))

    def _probe(self) -> None:
        """Wait in the background for the page's first layout; then frame the scene again in it,
        unless the user has moved the camera since it was last framed."""
        try:
            found = measure(self.client, PROBE_SECONDS)
        except Exception:  # the client is gone
            found = None
        with self._lock:
            self._probing = False
            if found is None:
                return
            self._answering = True
            if self._last is not None and self.measured and self._unmoved():
                self._frame(*self._last)

    def _unmoved(self) -> bool:
        """The client's camera is where it was last sent (or none was sent yet)."""
        if self._sent is None:
            return True
        try:
            return bool(np.allclose(np.asarray(self.client.camera.position, dtype=float), self._sent, rtol=1e-3, atol=1e-3))
        except AssertionError:  # no camera reported yet
            return True

    def _await(self, timeout: float = 1.0) -> None:
        """Wait (a little) until the client reports the camera last sent: a new camera sent while the
        client still moves to the previous one can leave it between the two (Oblique, then Plan)."""
        sent, deadline = self._sent, time.monotonic() + timeout
        while sent is not None and time.monotonic() < deadline:
            try:
                here = np.asarray(self.client.camera.position, dtype=float)
            except AssertionError:  # the client has not reported a camera yet
                return
            if np.allclose(here, sent, rtol=1e-3, atol=1e-3):
                return
            time.sleep(0.02)
