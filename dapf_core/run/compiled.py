"""Getting the compiled inner loops ready: numba compiles them once after install, then loads them.

Every kernel of the package (the functions decorated `@njit(cache=True)`) is compiled by numba
on first use, so later processes load machine code from `__pycache__` (or numba's user cache
when the package directory is read-only). `prepare` plans two tiny
scenes that reach every kernel with the argument types real plans use, and calls `notice`
once if numba really compiles (a first run after install or after a source change: seconds),
never when it only loads its cache.
"""

from __future__ import annotations

import sys
from collections.abc import Callable

from numba.core import event

NOTICE = ("dapf: compiling the planners' inner loops (numba, once after install; later runs load them "
          "from its cache)...")


def prepare(notice: Callable[[str], None] | None = None) -> None:
    """Compile or load every kernel now; `notice(NOTICE)` (default: to stderr) if compiling."""
    listener = _FirstCompile(notice or _to_stderr)
    with event.install_listener("numba:compile", listener):
        _plan_tiny_scenes()


class _FirstCompile(event.Listener):
    """Calls `notice` at the start of the first compilation it hears of."""

    def __init__(self, notice: Callable[[str], None]) -> None:
        self.notice = notice
        self.heard = False

    def on_start(self, event) -> None:
        if not self.heard:
            self.heard = True
            self.notice(NOTICE)

    def on_end(self, event) -> None:
        pass


def _to_stderr(message: str) -> None:
    print(message, file=sys.stderr, flush=True)


def _plan_tiny_scenes() -> None:
    from ..scenarios.scenario import scenario_from_dict
    from .plan import plan

    wall = {"bounds": [0, 0, 20, 20], "start": [1, 1], "goal": [19, 19],
            "obstacles": [[[4, 0], [6, 0], [6, 15], [4, 15]], [[12, 5], [14, 5], [14, 20], [12, 20]]]}
    pinch = {"bounds": [0, 0, 20, 20], "start": [1, 10], "goal": [19, 10],  # corner-touching: portals
             "obstacles": [[[8, 0], [10, 0], [10, 10], [8, 10]], [[10, 10], [12, 10], [12, 20], [10, 20]]]}
    for doc in (wall, pinch):
        plan(scenario_from_dict(doc))
