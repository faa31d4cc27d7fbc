"""The minima layer: a dot where each local minimum DAPF escaped stopped its descent."""

from __future__ import annotations

import numpy as np

from dapf_core import Plans, Scenario

from ..style import MINIMUM_COLOR
from .base import Nodes

MAX_MINIMA_SHOWN = 50


class MinimaLayer(Nodes):
    """The escaped minima of DAPF's descent, on the surface (the first MAX_MINIMA_SHOWN)."""

    steps_aside = True  # the replay marks the minima as it reaches them

    def draw(self, scenario: Scenario, plans: Plans | None) -> None:
        minima = plans.dapf.stats.get("minima", []) if plans is not None and plans.dapf.found else []
        canvas = self.canvas
        for k, m in enumerate(minima[:MAX_MINIMA_SHOWN]):
            p = canvas.scene_xyz(np.array([[*m, canvas.height_at(m)[0]]]))[0]
            self.nodes.append(canvas.client.scene.add_icosphere(canvas.unique(f"/minima/{k}"), radius=0.09,
                                                                color=MINIMUM_COLOR, position=tuple(p)))

    def legend(self, plans: Plans, figure: bool) -> str | None:
        """How many minima the descent escaped (a figure says it under its legend instead)."""
        return None if figure else f"local minima escaped: <b>{plans.dapf.stats.get('local_minima', 0)}</b>"
