"""The panel's controls of the on-request planners: their budget and seed, and their layer boxes
greyed (with how to install what they need) where their extra is missing.

The boxes themselves are the panel's Layers folder (one per registered layer); this module only
greys those it cannot show and reports the budget and seed through `SamplingEvents`.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Protocol

import viser

from dapf_core import SamplingOptions

MIN_SECONDS, MAX_SECONDS = 0.1, 5.0  # the budget slider's range (seconds per planner)


class SamplingEvents(Protocol):
    """What these controls report: the session's methods of the same names."""

    def choose_planners(self, names: Any) -> bool: ...
    def change_sampling(self, seconds: float, seed: int) -> bool: ...


class SamplingControls:
    """A *Sampling planners* folder on `gui`: the budget slider (0.5 s by default) and the seed;
    `boxes` (the panel's layer boxes, by layer name) of the layers in `unavailable` are greyed."""

    def __init__(self, gui: viser.GuiApi, events: SamplingEvents, boxes: Mapping[str, Any],
                 unavailable: Mapping[str, str]):
        defaults = SamplingOptions()
        with gui.add_folder("Sampling planners", expand_by_default=False):
            gui.add_markdown("PRM*, RRT*, Informed RRT* and the Voronoi roadmap run only while one of their "
                             "layers is ticked (Layers); each then gets this budget per re-plan.")
            self.seconds = gui.add_slider("Budget (s)", MIN_SECONDS, MAX_SECONDS, 0.1, defaults.seconds,
                                          hint="search time of each sampling planner per re-plan")
            self.seed = gui.add_number("Seed", defaults.seed, min=0, max=2**31 - 1, step=1, hint="OMPL's random seed")
            for widget in (self.seconds, self.seed):
                widget.on_update(lambda event: self._changed(events, event))
            self.note = gui.add_markdown(self._note(unavailable))
        for name, why in unavailable.items():
            box = boxes.get(name)
            if box is not None:
                box.disabled = True  # off by default, and now it stays off
                box.hint = why
                box.label = f"{box.label} (not installed)"

    @staticmethod
    def _note(unavailable: Mapping[str, str]) -> str:
        if not unavailable:
            return ""
        return "Greyed layers need the *sampling* extra: `pip install 'dapf[sampling]'`"

    def _changed(self, events: SamplingEvents, event: Any) -> None:
        if getattr(event, "client", None) is not None:  # the user's change, not the program's
            events.change_sampling(float(self.seconds.value), int(self.seed.value))

    def show(self, options: SamplingOptions) -> None:
        """Put the widgets back to `options` (a refused value)."""
        setattr(self.seconds, "value", options.seconds)  # noqa: B010 (viser declares `value` read-only to type checkers)
        setattr(self.seed, "value", options.seed)  # noqa: B010
