"""A planner's path layer: its line on the surface (a stalled planner's walk up to where it got stuck)."""

from __future__ import annotations

import html

import numpy as np
import viser

from dapf_core import Plans, Scenario

from ..style import COLORS, GREY, LABELS, length_decimals, swatch_svg
from .base import Canvas, Nodes, draw_line


class PathLayer(Nodes):
    """Planner `key`'s path of each plan (one layer per planner, named by it)."""

    steps_aside = True  # a replay draws the method's own paths

    def __init__(self, canvas: Canvas, key: str):
        super().__init__(canvas)
        self.key = key

    def draw(self, scenario: Scenario, plans: Plans | None) -> None:
        r = plans.results.get(self.key) if plans is not None else None
        if r is None:
            return
        # A planner that stalled (the classic field) shows the walk it took up to where it got stuck.
        path = r.path if r.found else np.asarray(r.stats.get("walk") or np.zeros((0, 2)), dtype=float)
        if len(path) < 2:
            return
        canvas, color = self.canvas, COLORS[self.key]
        pts = canvas.path_points(self.key, path)
        self.nodes = draw_line(canvas, self.key, pts, GREY if canvas.greyed else color)
        stuck = r.stats.get("stuck_at") if not r.found else None
        if stuck is not None:
            p = pts[-1]
            scene = canvas.client.scene
            self.nodes.append(scene.add_icosphere(canvas.unique(f"/paths/{self.key}-stuck"), radius=0.11, color=color,
                                                  position=tuple(p)))
            self.nodes.append(scene.add_label(canvas.unique(f"/paths/{self.key}-stuck-label"), "stuck",
                                              position=tuple(p + [0.0, 0.0, 0.25]), anchor="bottom-center",
                                              font_screen_scale=canvas.label_scale))

    def grey(self) -> None:
        lines = [h for h in self.nodes if isinstance(h, viser.LineSegmentsHandle)]
        for handle in lines[-1:]:  # the line itself; its outline stays dark
            handle.colors = np.broadcast_to(np.array(GREY, dtype=np.uint8), handle.colors.shape).copy()

    def legend(self, plans: Plans, figure: bool) -> str | None:
        """Its length and ratio to the optimum; "not found" in the overview, "stuck" where a stalled
        walk is drawn (a figure leaves out a planner that found nothing and drew nothing)."""
        r = plans.results.get(self.key)
        if r is None:
            return None
        stuck = r.stats.get("stuck_at") if not r.found else None
        if stuck is not None:
            steps = len(r.stats.get("walk") or ()) - 1
            text = f"stuck after {steps} steps"  # where: the marker on screen and the stats box
            return f"<span style='white-space:nowrap'>{swatch_svg(self.key)} {html.escape(LABELS[self.key])}: {text}</span>"
        if figure and not r.found:
            return None
        vg = plans.vg.length if plans.vg.found else None
        places = length_decimals(plans.space.bounds) if plans.space is not None else 1
        text = "not found" if r.length is None else f"{r.length:.{places}f}" + (f" ({r.length / vg:.3f}x)" if vg else "")
        return f"<span style='white-space:nowrap'>{swatch_svg(self.key)} {html.escape(LABELS[self.key])}: {text}</span>"
