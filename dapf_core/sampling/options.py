"""SamplingOptions: the budget and seed shared by the sampling-based planners (no OMPL import)."""

from __future__ import annotations

import importlib.util
from dataclasses import dataclass

EXTRA = "sampling"  # the optional dependency group that brings OMPL
MODULE = "ompl"


@dataclass(frozen=True)
class SamplingOptions:
    """How long and with which seed the OMPL planners run.

    `seconds`: wall-clock budget per planner; `seed`: OMPL's random seed (any int >= 0);
    `checks`: optionally stop after this many motion checks as well, whichever comes first.
    A run stopped by `checks` repeats exactly for the same seed on any machine; one stopped by
    the clock draws as many samples as the machine manages in the time. `simplify`: run
    OMPL's path simplifier on the raw path (both are reported).
    """

    seconds: float = 0.5
    seed: int = 0
    checks: int | None = None
    simplify: bool = True

    def __post_init__(self) -> None:
        if not self.seconds > 0:
            raise ValueError(f"sampling-time: must be a positive number of seconds, got {self.seconds!r}")
        if int(self.seed) != self.seed or self.seed < 0:
            raise ValueError(f"seed: must be a whole number >= 0, got {self.seed!r}")
        if self.checks is not None and not self.checks >= 1:
            raise ValueError(f"sampling-checks: must be at least 1, got {self.checks!r}")


def ompl_missing() -> str | None:
    """The one-line 'install the extra' message when OMPL is not importable, else None
    (looked up without importing it; a module set to None in sys.modules counts as missing)."""
    try:
        found = importlib.util.find_spec(MODULE) is not None
    except (ImportError, ValueError):
        found = False
    if found:
        return None
    return f"this needs the {EXTRA} extra ({MODULE} missing): pip install 'dapf[{EXTRA}]'"
