"""One tab's views on a viser client: the panel and the scene together, as a session's TabView."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any, Protocol

import numpy as np
import viser

from dapf_core.params import Pruning
from dapf_core.plan import Plans
from dapf_core.scenario import Scenario

from .panel import Panel, PanelEvents
from .scene import Scene, SceneEvents


class TabEvents(PanelEvents, SceneEvents, Protocol):
    """Everything a tab's views report (a session has all these methods)."""


class VisualTab:
    """The panel and the scene of one client; `events` (the session) hears both."""

    def __init__(self, client: viser.ClientHandle, events: TabEvents, scenario_names: Sequence[str]):
        self.client = client
        self.scene = Scene(client, events)
        self.panel = Panel(client.gui, events, scenario_names, on_layers=self.scene.show_layers)
        self._frame_when_planned = False  # a new tab's camera state arrives late: frame again once planned

    def show_scenario(self, scenario: Scenario, selected: int | None, frame_camera: bool) -> None:
        with self.client.atomic():
            self.scene.show_scenario(scenario, selected)
        self.panel.show_scenario_name(scenario.name)
        self.panel.show_selection(selected)
        for which in ("start", "goal"):
            self.panel.show_endpoint(which, getattr(scenario, which))
        if frame_camera:
            self.scene.frame_camera()
            self._frame_when_planned = True

    def show_obstacles(self, scenario: Scenario, selected: int | None) -> None:
        self.scene.show_obstacles(scenario, selected)
        self.panel.show_selection(selected)

    def show_selection(self, scenario: Scenario, old: int | None, new: int | None) -> None:
        self.scene.show_selection(scenario, old, new)
        self.panel.show_selection(new)

    def show_endpoint(self, which: str, xy: tuple[float, float], move_handle: bool) -> None:
        self.scene.show_endpoint(which, xy, move_handle)
        self.panel.show_endpoint(which, xy)

    def show_obstacle_offset(self, index: int, dx: float, dy: float) -> None:
        self.scene.show_obstacle_offset(index, dx, dy)

    def show_settings(self, values: Mapping[str, Any], pruning: Pruning) -> None:
        self.panel.show_settings(values, pruning)

    def show_planning(self) -> None:
        if not self.panel.status.content.startswith("**error"):
            self.panel.show_status("planning...")

    def show_plans(self, scenario: Scenario, plans: Plans, current: bool) -> None:
        with self.client.atomic():
            self.scene.show_plans(scenario, plans)
        if self._frame_when_planned:
            self._frame_when_planned = False
            self.scene.frame_camera()
        self.panel.show_stats(plans, self.scene.potential_range if plans.field is not None else None)
        if current and not self.panel.status.content.startswith("**error"):
            self.panel.show_status(f"**{scenario.name}**: planned")

    def show_error(self, text: str | None) -> None:
        if text is None:
            self.panel.show_status("")
        else:
            self.panel.show_error(text)

    def grey_paths(self) -> None:
        self.scene.grey_paths()

    def path_points(self, key: str, path: np.ndarray) -> np.ndarray:
        return self.scene.path_points(key, path)

    def show_robot(self, position: tuple[float, float, float] | None) -> None:
        self.scene.show_robot(position)

    def send_file(self, name: str, content: bytes) -> None:
        self.client.send_file_download(name, content)

    def show_layers(self, names: Sequence[str]) -> None:
        """Show only the named layers, and tick the panel's boxes to match."""
        self.scene.show_layers(names)
        self.panel.show_layers(names)
