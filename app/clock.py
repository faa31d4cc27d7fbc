"""One clock for everything that moves on its own: a thread ticking at a fixed rate until told to stop.

Playback (the robot along a path) and the replay of the method both run on a `Clock`. A start
or a stop bumps a token; the running thread sees it within a tick and ends, so there is only
ever one loop per clock drawing.
"""

from __future__ import annotations

import contextlib
import threading
import time
from collections.abc import Callable
from typing import Any


class Clock:
    """Calls `tick(seconds since the last tick)` every 1/`fps` seconds on its own thread until
    `tick` returns False or the clock is stopped or started again; then `after()`, if given.
    `guard` (the owner's lock) is held around each tick with the check that the loop is still the
    current one: a stop made under that lock is never followed by a tick."""

    def __init__(self, fps: float, name: str, guard: Any = None):
        self.fps = fps
        self.name = name  # the thread's name (in logs and stack dumps)
        self._guard = guard if guard is not None else contextlib.nullcontext()
        self._token = 0
        self._lock = threading.Lock()
        self._thread: threading.Thread | None = None

    @property
    def running(self) -> bool:
        thread = self._thread
        return thread is not None and thread.is_alive()

    def start(self, tick: Callable[[float], bool], after: Callable[[], None] | None = None) -> None:
        """Stop a running loop (waiting for it to end, its `after` included), then tick on a new thread."""
        with self._lock:
            self._token += 1
            thread = threading.Thread(target=self._run, args=(self._token, tick, after), daemon=True, name=self.name)
            previous, self._thread = self._thread, thread
        self._join(previous)
        thread.start()

    def stop(self, wait: bool = False) -> None:
        """End the running loop within a tick; `wait`: until it has ended (not from the clock's own thread)."""
        with self._lock:
            self._token += 1
            thread = self._thread
        if wait:
            self._join(thread)

    def current(self, token: int) -> bool:
        return token == self._token

    def wait(self, timeout: float | None = None) -> bool:
        """Wait for the running loop to end (for tests and shots); True if it has."""
        thread = self._thread
        if thread is not None and thread is not threading.current_thread() and thread.ident is not None:
            thread.join(timeout)
        return not self.running

    @staticmethod
    def _join(thread: threading.Thread | None) -> None:
        if thread is not None and thread is not threading.current_thread() and thread.ident is not None:
            thread.join(timeout=5.0)

    def _run(self, token: int, tick: Callable[[float], bool], after: Callable[[], None] | None) -> None:
        last = time.perf_counter()
        try:
            while True:
                with self._guard:
                    now = time.perf_counter()
                    if not self.current(token) or not tick(now - last):
                        return
                last = now
                time.sleep(1.0 / self.fps)
        finally:
            if after is not None:
                after()
