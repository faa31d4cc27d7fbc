"""Playback: a robot marker moving along a path at constant speed, on its own clock thread."""

from __future__ import annotations

import threading
import time
from collections.abc import Callable

import numpy as np

FPS = 30


class Playback:
    """Plays one path at a time; `play` replaces a running animation, `stop` ends it.

    `show(position | None)` draws the robot at a 3D position (None removes it); it is called
    from the playback thread only.
    """

    def __init__(self, show: Callable[[tuple[float, float, float] | None], None], seconds: float = 4.0):
        self._show = show
        self.seconds = seconds
        self._token = 0
        self._lock = threading.Lock()
        self._play_lock = threading.Lock()
        self._thread: threading.Thread | None = None
        self.plays = 0  # animations started

    @property
    def running(self) -> bool:
        thread = self._thread
        return thread is not None and thread.is_alive()

    def play(self, points: np.ndarray) -> None:
        """Animate along (k, 3) points; any running animation stops first (one robot at a time)."""
        with self._play_lock:  # two Play clicks at once: one after the other
            with self._lock:
                self._token += 1
                thread = threading.Thread(target=self._run, args=(self._token, np.asarray(points, dtype=float)),
                                          daemon=True, name="dapf-play")
                previous, self._thread = self._thread, thread
                self.plays += 1
            if previous is not None and previous.ident is not None:
                previous.join(timeout=5.0)  # it sees the new token within a frame and removes its robot
            thread.start()

    def stop(self) -> None:
        with self._lock:
            self._token += 1

    def wait(self, timeout: float | None = None) -> bool:
        """Wait for the current animation to end (for tests); True if it has."""
        thread = self._thread
        if thread is not None:
            thread.join(timeout)
        return not self.running

    def _run(self, token: int, points: np.ndarray) -> None:
        seg = np.linalg.norm(np.diff(points[:, :2], axis=0), axis=1)
        along = np.r_[0.0, np.cumsum(seg)]
        frames = max(1, int(self.seconds * FPS))
        try:
            for f in range(frames + 1):
                if token != self._token:
                    return
                d = along[-1] * f / frames
                self._show(tuple(float(np.interp(d, along, points[:, i])) for i in range(3)))  # type: ignore[arg-type]
                time.sleep(1 / FPS)
            time.sleep(0.5)
        finally:
            self._show(None)
