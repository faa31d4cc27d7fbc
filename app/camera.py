"""A tab's camera: a preset (style.CAMERA_PRESETS) framing the whole scene in the part of the
canvas that the page's floating windows (the panel, the overview, the caption) leave free,
measured by the page in CSS pixels (viewport.py); estimated when the page does not answer."""

from __future__ import annotations

import threading
import time
from collections.abc import Callable

import numpy as np
import viser

from .style import CAMERA_PRESETS, FLAT_OBSTACLE_TOP, OBSTACLE_TOP, check_camera
from .viewport import Layout, free_area, measure
from .world import CameraView, fit_camera, project, scene_size

PANEL_PIXELS = 340  # the control panel's width on the right of the canvas, with its margin
BESIDE_OVERVIEW = 860  # canvas pixels the scene keeps when framed beside the estimated overview
ANSWER_SECONDS = 10.0  # how long a page that answers may take to measure its layout (two of its frames)
PROBE_SECONDS = 120.0  # how long a new page may take to answer at all (it loads the scene first)


class Camera:
    """The camera of `client`: its preset, and where the page's windows lie when it frames the scene.

    A frame never waits for the page: it uses the layout the page last reported (an estimate until
    the first answer) and asks for a new measurement in the background (two of the page's frames,
    seconds in software rendering); when the answer differs from the layout framed in (presentation
    mode, a caption, a resized window), the scene is framed again in it, unless the camera was moved
    meanwhile. A client that runs no JavaScript (the load test's) never answers and keeps the estimate."""

    def __init__(self, client: viser.ClientHandle):
        self.client = client
        self.preset = "oblique"
        # The estimate when the page does not measure: canvas pixels covered by the panel on the right
        # and the overview on the left (0: none).
        self.panel_pixels = PANEL_PIXELS
        self.overview_pixels = 0
        self.measured = True  # ask the page where its windows lie (False: a figure, which lays out its own page)
        self.layout: Layout | None = None  # the layout the camera was last framed in (None: not yet)
        self._known: Layout | None = None  # the page's layout as it last reported it (None: not yet)
        self._probing = False  # a background measurement is out
        self._again = False  # a frame came while it was out: measure once more after it
        # Told when the page reports a new layout; True when it moved a window (the owner's: the caption).
        self.on_layout: Callable[[], bool] = lambda: False
        self._last: tuple | None = None  # (bounds, flat) of the last frame, framed again when the layout changes
        self._lock = threading.Lock()  # one frame at a time (the first answer's comes from its own thread)
        self._sent: np.ndarray | None = None  # the camera position last sent
        self._sent_at = 0.0  # when (time.monotonic)
        self.view: CameraView | None = None  # the camera last framed (None: none yet); labels are placed in it

    @property
    def flat(self) -> bool:
        """The preset lays the surface flat (the plan view)."""
        return CAMERA_PRESETS[self.preset].flat

    @property
    def page_measures(self) -> bool:
        """The page has reported its layout and the scene is framed in it (no measurement is out)."""
        with self._lock:
            return self._known is not None and not self._probing

    @property
    def settled(self) -> bool:
        """No measurement of the page is out: the camera last sent is the one that stays."""
        with self._lock:
            return not self._probing

    def room_left_of_panel(self) -> float | None:
        """CSS pixels from the canvas's left edge to the control panel's (the window along its right
        edge), as the page last measured them; None before it has."""
        layout = self._known
        if layout is None:
            return None
        panel = [c[0] for c in layout.covers if c[2] >= layout.width - 40 and c[0] > layout.width / 2]  # it floats inset
        return min(panel) if panel else layout.width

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
        if self._sent is None or not np.allclose(eye, self._sent, rtol=1e-6, atol=1e-6):
            self._await()  # the same camera again (a lesson's next step, often) cannot leave it between two
        self._sent, self._sent_at = np.asarray(eye, dtype=float), time.monotonic()
        # The camera as the page draws it, in the page's CSS pixels (the replay's labels are placed in it).
        self.view = CameraView(tuple(map(float, eye)), tuple(map(float, look)), (0.0, 0.0, 1.0), spec.fov,  # type: ignore[arg-type]
                               round(layout.width), round(layout.height))
        cam = self.client.camera
        with self.client.atomic():
            cam.fov = spec.fov
            cam.up_direction = (0.0, 0.0, 1.0)
            cam.position = tuple(eye)  # moves look_at along with it ...
            cam.look_at = tuple(look)  # ... so the target is set after (viser's documented order)

    def _layout(self) -> Layout:
        """The page's layout in CSS pixels as it last reported it, a new measurement asked for in the
        background; before its first answer an estimate in the canvas pixels viser reports (the panel
        on the right; the overview on the left where the canvas is wide enough to leave the scene
        BESIDE_OVERVIEW pixels beside it, a projector; on a smaller one it overlaps)."""
        if self.measured and self._probing:
            self._again = True  # the one out may have measured the page before this frame's changes
        elif self.measured:
            self._probing = True
            threading.Thread(target=self._probe, name="dapf-layout-probe", daemon=True).start()
        if self.measured and self._known is not None:
            return self._known
        cam = self.client.camera
        width, height = float(cam.image_width or 1280), float(cam.image_height or 800)
        covers = [(width - self.panel_pixels, 0.0, width, height)] if self.panel_pixels else []
        if self.overview_pixels and width - self.panel_pixels - self.overview_pixels >= BESIDE_OVERVIEW:
            covers.append((0.0, 0.0, float(self.overview_pixels), height))
        return Layout(width, height, tuple(covers))

    def _probe(self) -> None:
        """Measure the page's layout (a new page may take long: it loads the scene first), again while
        frames come meanwhile; when it differs from the layout last framed in, frame the scene again
        in it, unless the user moved the camera. A page that does not answer ends it."""
        while True:
            try:
                found = measure(self.client, ANSWER_SECONDS if self._known is not None else PROBE_SECONDS)
            except Exception:  # the client is gone
                found = None
            with self._lock:
                if found is None:
                    self._probing = self._again = False
                    return
                changed, self._known = found != self._known, found
                if changed and self.on_layout():
                    self._again = True  # the windows it moved are measured once more
                if found != self.layout and self._last is not None and self.measured and self._unmoved():
                    self._frame(*self._last)  # asks once more: the same layout then, and it rests
                if not self._again:
                    self._probing = False
                    return
                self._again = False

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
