"""The markers layer: start and goal, each a sphere on the surface with a stem up to its label."""

from __future__ import annotations

from typing import Any

import numpy as np

from dapf_core import Plans, Scenario

from ..style import GOAL_COLOR, LABEL_HEIGHT, START_COLOR
from .base import Canvas, Nodes, Source

MARKER_RADIUS = 0.13
LABEL_LIFT = 0.12  # the label stands this far above the stem's top


def label_point(base: np.ndarray, flat: bool) -> np.ndarray:
    """Where start's or goal's label stands (its bottom centre) over its marker at `base`: atop the
    stem; in the plan view, where the stem cannot be seen, also beyond the sphere's top edge (+y
    is up on screen there) so the label does not cover it."""
    return base + [0.0, MARKER_RADIUS * 1.5 if flat else 0.0, LABEL_HEIGHT + LABEL_LIFT]


class MarkersLayer(Nodes):
    """Start's and goal's markers at the canvas's endpoints; `place` moves them onto the surface under them."""

    source: Source = "scenario"

    def __init__(self, canvas: Canvas):
        super().__init__(canvas)
        self.spheres: dict[str, Any] = {}  # "start", "goal" -> its sphere
        self.parts: dict[str, tuple[Any, Any]] = {}  # their stems and labels

    def base(self, which: str) -> np.ndarray:
        """The scene point under `which`'s marker (on the surface)."""
        xy = self.canvas.endpoints[which]
        return self.canvas.scene_xyz(np.array([[*xy, self.canvas.height_at(xy)[0]]]))[0]

    def draw(self, scenario: Scenario, plans: Plans | None) -> None:
        scene, canvas = self.canvas.client.scene, self.canvas
        for which, color in (("start", START_COLOR), ("goal", GOAL_COLOR)):
            base = self.base(which)
            self.spheres[which] = scene.add_icosphere(canvas.unique(f"/markers/{which}"), radius=MARKER_RADIUS,
                                                      color=color, position=tuple(base))
            stem = scene.add_line_segments(canvas.unique(f"/markers/{which}-stem"),
                                           np.array([[[0.0, 0.0, 0.0], [0.0, 0.0, LABEL_HEIGHT]]]), color, thickness=0.025,
                                           position=tuple(base))
            label = scene.add_label(canvas.unique(f"/markers/{which}-label"), which,
                                    position=tuple(label_point(base, canvas.flat)), anchor="bottom-center",
                                    font_screen_scale=1.3 * canvas.label_scale)
            self.parts[which] = (stem, label)
            self.nodes += [self.spheres[which], stem, label]

    def take(self) -> list[Any]:
        self.spheres, self.parts = {}, {}
        return super().take()

    def place(self, only: str | None = None) -> None:
        """Move start's and goal's marker, stem and label onto the surface under them (`only`: one of them)."""
        for which in ("start", "goal"):
            if which not in self.spheres or only not in (None, which):
                continue
            base = self.base(which)
            stem, label = self.parts[which]
            self.spheres[which].position = tuple(base)
            stem.position = tuple(base)
            label.position = tuple(label_point(base, self.canvas.flat))
