"""Replaying the method: a clock over a Timeline (the layer that draws its frames is layers/replay.py).

`ReplayClock` plays, pauses, steps and seeks over a timeline's events on its own `Clock` (like
Playback), calling `show(done)` after each change.
"""

from __future__ import annotations

import threading
from collections.abc import Callable

from .clock import Clock
from .timeline import Timeline

FPS = 15


class ReplayClock:
    """Plays a timeline's events at `speed` (1: the timeline's own pace); `show(done)` draws one state.

    All calls are safe from any thread; `show` is called by whichever thread changed the state
    (the clock's own while playing), never by two at once.
    """

    def __init__(self, show: Callable[[int], None]):
        self._show = show
        self.timeline: Timeline | None = None
        self.done = 0
        self.speed = 1.0
        self._lock = threading.RLock()
        self.clock = Clock(FPS, "dapf-replay", guard=self._lock)

    @property
    def playing(self) -> bool:
        return self.clock.running

    def load(self, timeline: Timeline | None) -> None:
        """A new timeline (None: none), at its beginning, paused."""
        self.pause()
        with self._lock:
            self.timeline, self.done = timeline, 0

    def play(self) -> None:
        with self._lock:
            if self.timeline is None or self.playing:
                return
            if self.done >= self.timeline.total:
                self.done = 0  # from the beginning again
            owed = [0.0]  # seconds of replay not yet turned into events
            self.clock.start(lambda seconds: self._advance(owed, seconds))

    def pause(self) -> None:
        with self._lock:
            self.clock.stop()
        self.clock.wait(5.0)

    def seek(self, done: int) -> None:
        """Show the state after `done` events (pausing a running replay)."""
        self.pause()
        with self._lock:
            if self.timeline is None:
                return
            self.done = int(max(0, min(done, self.timeline.total)))
            self._show(self.done)

    def step(self, events: int = 1) -> None:
        self.seek(self.done + events)

    def wait(self, timeout: float | None = None) -> bool:
        """Wait for a running replay to end (for tests and shots); True if it has."""
        return self.clock.wait(timeout)

    def _advance(self, owed: list[float], seconds: float) -> bool:
        """One tick (under the lock): the events `seconds` of replay pay for; False once at the end."""
        timeline = self.timeline
        if timeline is None:
            return False
        owed[0] += seconds * self.speed
        before = self.done
        while self.done < timeline.total and owed[0] >= timeline.seconds_per_event(self.done):
            owed[0] -= timeline.seconds_per_event(self.done)
            self.done += 1
        if self.done != before:
            self._show(self.done)
        return self.done < timeline.total
