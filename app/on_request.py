"""Which of the on-request planners (PRM*, RRT*, Informed RRT*, Voronoi) a tab runs, and their
budget and seed. A part of `Session` (which holds the state, the lock and the re-plan cycle):
a planner runs only while one of its layers is shown, so the live drags cost what they did
without them."""

from __future__ import annotations

import threading
from collections.abc import Sequence
from typing import Any

from dapf_core import ON_REQUEST, PLANNER_NAMES, SamplingOptions, planners_problem

from .replanner import Replanner
from .tabview import TabView

ON_REQUEST_NAMES = tuple(p.name for p in ON_REQUEST)
NO_SAMPLING = SamplingOptions()  # the defaults: 0.5 s per planner, seed 0


def planner_options(on_request: Sequence[str], sampling: SamplingOptions) -> dict[str, Any]:
    """The extra arguments of `plan` for a re-plan that runs `on_request` too; none without any,
    so that re-plan is the default plan, exactly as fast as before."""
    if not on_request:
        return {}
    return {"planners": (*PLANNER_NAMES, *on_request), "sampling": sampling}


class OnRequest:
    """The on-request planners of a session (mixed into Session, whose __init__ sets these attributes)."""

    view: TabView | None
    serial: int
    on_request: tuple[str, ...]  # the on-request planners each re-plan runs (in the registry's order)
    sampling: SamplingOptions  # their budget and seed
    replanner: Replanner
    _lock: threading.RLock

    def _refuse(self, text: str, persistent: bool = False) -> bool:
        raise NotImplementedError  # Edits: say why, keep the last valid state

    def choose_planners(self, names: Sequence[str]) -> bool:
        """Run these on-request planners from now on (those of the layers shown; others are ignored).
        One whose extra is missing is refused, saying how to install it; the rest still apply."""
        with self._lock:
            changed, ok = self._take_planners(names)
            if changed:
                self._replan()
            return ok

    def _take_planners(self, names: Sequence[str]) -> tuple[bool, bool]:
        """Set the on-request planners of `names` without planning: (changed, none refused).
        A lesson's step sets them with its scenario, so its one plan already runs them."""
        wanted = [n for n in ON_REQUEST_NAMES if n in names]
        problems = [p for p in (planners_problem((n,)) for n in wanted) if p]
        runnable = tuple(n for n in wanted if not planners_problem((n,)))
        if problems:
            self._refuse(problems[0])
        changed = runnable != self.on_request
        self.on_request = runnable
        return changed, not problems

    def change_sampling(self, seconds: float, seed: int) -> bool:
        """A new budget (seconds per planner) and seed; a refused one keeps the old and is put back."""
        with self._lock:
            try:
                options = SamplingOptions(seconds=float(seconds), seed=int(seed))
            except (TypeError, ValueError) as exc:
                self._refuse(str(exc))
                if self.view is not None:
                    self.view.show_sampling(self.sampling)
                return False
            if options != self.sampling:
                self.sampling = options
                if self.on_request:  # only a run that uses them plans again
                    self._replan()
            return True

    def _replan(self) -> None:
        """The planners or their options changed, not the scene: plan the newest state again."""
        self.serial += 1
        if self.view is not None:
            self.view.show_planning()
        self.replanner.poke()
