"""Latest-wins background re-planning: a burst of changes never queues stale work.

The owner says *that* its state changed (`poke`); the worker, when it is free, takes an
immutable snapshot of the newest state (`snapshot()`), plans it and hands the result back.
Changes arriving while it plans are folded into the next snapshot, so at most one plan is
ever waiting, and it is always of the newest state.
"""

from __future__ import annotations

import logging
import threading
from collections.abc import Callable
from typing import Generic, TypeVar

log = logging.getLogger(__name__)
Request = TypeVar("Request")
Result = TypeVar("Result")


class Replanner(Generic[Request, Result]):
    """One worker thread running snapshot() -> work(request) -> done(request, result).

    `snapshot()` returns None when there is nothing new to plan; exceptions from `work` go to
    `failed(request, exc)` and are logged, never raised into the caller's thread.
    """

    def __init__(
        self,
        snapshot: Callable[[], Request | None],
        work: Callable[[Request], Result],
        done: Callable[[Request, Result], None],
        failed: Callable[[Request, BaseException], None],
    ):
        self._snapshot, self._work, self._done, self._failed = snapshot, work, done, failed
        self._dirty = False
        self._busy = False
        self._stopped = False
        self._cond = threading.Condition()
        self.runs = 0  # plans finished (benchmarks and tests read it)
        self._thread = threading.Thread(target=self._loop, daemon=True, name="dapf-replanner")
        self._thread.start()

    def poke(self) -> None:
        """The state changed: plan its newest snapshot when the worker is free."""
        with self._cond:
            self._dirty = True
            self._cond.notify_all()

    @property
    def pending(self) -> bool:
        """Is a change waiting to be planned?"""
        return self._dirty

    def stop(self) -> None:
        with self._cond:
            self._stopped = True
            self._cond.notify_all()

    def idle(self, timeout: float = 30.0) -> bool:
        """Wait until nothing is waiting or running (for tests and benchmarks); False on timeout."""
        with self._cond:
            return self._cond.wait_for(lambda: (not self._dirty and not self._busy) or self._stopped, timeout)

    def _loop(self) -> None:
        while True:
            with self._cond:
                self._cond.wait_for(lambda: self._dirty or self._stopped)
                if self._stopped:
                    return
                self._dirty = False
                self._busy = True
            request = None
            try:
                request = self._snapshot()
                if request is not None:
                    result = self._work(request)
                    self.runs += 1
                    self._done(request, result)
            except Exception as exc:  # a planner failure must not kill the session
                log.exception("planning failed (the session logs the scenario)")
                try:
                    self._failed(request, exc)  # type: ignore[arg-type]
                except Exception:
                    log.exception("reporting a planning failure failed")
            finally:
                with self._cond:
                    self._busy = False
                    self._cond.notify_all()
