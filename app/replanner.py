"""Latest-wins background replanning: a burst of requests never queues stale work."""

from __future__ import annotations

import logging
import threading
from typing import Any, Callable

log = logging.getLogger(__name__)


class Replanner:
    """One worker thread; `submit` replaces any request not yet started with the newest one.

    `work(request)` runs off the caller's thread; `done(request, result)` gets its result,
    `failed(request, exc)` any exception (logged, never raised into the event thread).
    """

    def __init__(self, work: Callable[[Any], Any], done: Callable[[Any, Any], None], failed: Callable[[Any, BaseException], None]):
        self._work, self._done, self._failed = work, done, failed
        self._pending: Any = None
        self._has_pending = False
        self._cond = threading.Condition()
        self._stopped = False
        self._busy = False
        self.runs = 0
        self._thread = threading.Thread(target=self._loop, daemon=True, name="dapf-replanner")
        self._thread.start()

    def submit(self, request: Any) -> None:
        with self._cond:
            self._pending, self._has_pending = request, True
            self._cond.notify()

    @property
    def pending(self) -> bool:
        """Is a request waiting to start?"""
        return self._has_pending

    def stop(self) -> None:
        with self._cond:
            self._stopped = True
            self._cond.notify()

    def idle(self, timeout: float = 30.0) -> bool:
        """Wait until no request is pending or running (for tests and benchmarks)."""
        with self._cond:
            return self._cond.wait_for(lambda: not self._has_pending and not self._busy, timeout)

    def _loop(self) -> None:
        while True:
            with self._cond:
                self._cond.wait_for(lambda: self._has_pending or self._stopped)
                if self._stopped:
                    return
                request, self._has_pending = self._pending, False
                self._busy = True
            try:
                result = self._work(request)
                self.runs += 1
                self._done(request, result)
            except Exception as exc:  # a planner failure must not kill the session
                log.exception("planning failed (the session logs the scenario)")
                try:
                    self._failed(request, exc)
                except Exception:
                    log.exception("reporting a planning failure failed")
            finally:
                with self._cond:
                    self._busy = False
                    self._cond.notify_all()
