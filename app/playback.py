"""Playback: a robot marker moving along a path at constant speed, on its own clock."""

from __future__ import annotations

import threading
from collections.abc import Callable

import numpy as np

from .clock import Clock

FPS = 30
HOLD_SECONDS = 0.5  # the robot stays at the goal this long before it goes


class Playback:
    """Plays one path at a time; `play` replaces a running animation, `stop` ends it.

    `show(position | None)` draws the robot at a 3D position (None removes it); it is called
    from the playback thread only.
    """

    def __init__(self, show: Callable[[tuple[float, float, float] | None], None], seconds: float = 4.0):
        self._show = show
        self.seconds = seconds
        self._play_lock = threading.Lock()
        self.clock = Clock(FPS, "dapf-play")
        self.plays = 0  # animations started

    @property
    def running(self) -> bool:
        return self.clock.running

    def play(self, points: np.ndarray) -> None:
        """Animate along (k, 3) points; any running animation stops first (one robot at a time)."""
        points = np.asarray(points, dtype=float)
        along = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(points[:, :2], axis=0), axis=1))]
        frames = max(1, int(self.seconds * FPS))
        frame = [0]

        def tick(_: float) -> bool:
            f = frame[0]
            frame[0] += 1
            if f <= frames:
                d = along[-1] * f / frames
                self._show(tuple(float(np.interp(d, along, points[:, i])) for i in range(3)))  # type: ignore[arg-type]
            return f <= frames + int(HOLD_SECONDS * FPS)

        with self._play_lock:  # two Play clicks at once: one after the other
            self.plays += 1
            self.clock.start(tick, after=lambda: self._show(None))  # the previous one removes its robot first

    def stop(self) -> None:
        self.clock.stop()

    def wait(self, timeout: float | None = None) -> bool:
        """Wait for the current animation to end (for tests); True if it has."""
        return self.clock.wait(timeout)
