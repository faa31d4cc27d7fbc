"""Planning slots shared fairly: one per core, first come first served, one at a time per owner.

Planning is CPU-bound and holds the GIL much of the time: more planner threads than cores would
starve the event loop that receives everyone's drags. A plain semaphore lets the thread that just
released a slot take it straight back (its next drag's plan) ahead of a tab that was waiting, and
lets one tab hold every slot (its re-plan and its replay at once). Here a released slot goes to
the longest waiter, and an owner (a session) never holds more than all slots but one.
"""

from __future__ import annotations

import threading
from collections import deque
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any


class FairSlots:
    """`with slots.slot(owner): ...` runs the body on one of `count` slots, in arrival order; an
    owner takes at most `count - 1` of them at once (1 when there is a single slot)."""

    def __init__(self, count: int):
        self.count = max(1, count)
        self._cond = threading.Condition()
        self._queue: deque[tuple[object, Any]] = deque()  # (ticket, owner) in arrival order
        self._holders: dict[Any, int] = {}  # owner -> slots held
        self.waits = 0  # acquisitions that had to wait (tests and benchmarks read it)

    def _may_run(self, ticket: object, owner: Any) -> bool:
        if sum(self._holders.values()) >= self.count:
            return False
        # An owner never holds every slot (one stays for the others), and of the waiters that may
        # run the longest waiter goes first, an owner already planning after those planning nothing.
        cap = max(1, self.count - 1)
        eligible = [(t, who) for t, who in self._queue if self._holders.get(who, 0) < cap]
        if not eligible:
            return False
        first = next((t for t, who in eligible if not self._holders.get(who)), eligible[0][0])
        return first is ticket

    @contextmanager
    def slot(self, owner: Any) -> Iterator[None]:
        ticket = object()
        with self._cond:
            self._queue.append((ticket, owner))
            if not self._may_run(ticket, owner):
                self.waits += 1
                self._cond.wait_for(lambda: self._may_run(ticket, owner))
            self._queue.remove((ticket, owner))
            self._holders[owner] = self._holders.get(owner, 0) + 1
            self._cond.notify_all()  # a second free slot may now belong to the next waiter
        try:
            yield
        finally:
            with self._cond:
                held = self._holders[owner] - 1
                if held:
                    self._holders[owner] = held
                else:
                    del self._holders[owner]
                self._cond.notify_all()
