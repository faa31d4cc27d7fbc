"""A planning time budget: planners check it in their loops and stop with a clear answer."""

from __future__ import annotations

import time
from dataclasses import dataclass


class TimeLimitReached(Exception):
    """Raised inside a planner whose budget is spent; plan turns it into found: false."""

    def __init__(self, seconds: float):
        super().__init__(f"stopped at the time limit of {seconds:g} s")
        self.seconds = seconds


@dataclass(frozen=True)
class Budget:
    """Wall-clock budget; `check()` raises TimeLimitReached once it is spent. None: unlimited."""

    seconds: float | None = None
    deadline: float | None = None

    @classmethod
    def start(cls, seconds: float | None) -> Budget:
        if seconds is None:
            return UNLIMITED
        if not seconds > 0:
            raise ValueError(f"time_limit: must be a positive number of seconds, got {seconds!r}")
        return cls(float(seconds), time.perf_counter() + float(seconds))

    def check(self) -> None:
        if self.deadline is not None and time.perf_counter() > self.deadline:
            raise TimeLimitReached(self.seconds or 0.0)


UNLIMITED = Budget()
