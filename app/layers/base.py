"""What a scene layer is: the protocol every layer in `dapf.layers` follows, what it draws with
(`Canvas`, the tab's scene) and the line drawing the path layers and the replay share.

A layer draws new nodes from a plan (or a scenario) and keeps them; the scene shows, hides,
greys and clears them, all layers alike, through the registry (`dapf.layers.REGISTRY`).
"""

from __future__ import annotations

from typing import Any, Literal, Protocol

import numpy as np
import viser

from dapf_core import Plans, Scenario

from ..style import LINES, OUTLINE, PATH_THICKNESS
from ..surface import SurfaceGrid
from ..world import CameraView

DASH = {"dashed": (0.22, 0.13), "dotted": (0.05, 0.09)}  # scene units on, off
Source = Literal["plan", "scenario", "replay"]


class Canvas(Protocol):
    """What a layer draws with and on (the Scene has all of these)."""

    client: viser.ClientHandle
    grid: SurfaceGrid | None  # the surface of the last plan (None: none yet)
    greyed: bool  # the paths are greyed: the screen shows an invalid state
    selected: int | None  # the selected obstacle
    endpoints: dict[str, tuple[float, float]]  # start's and goal's marker places (scenario units)
    drawing: tuple[tuple[float, float], ...]  # the points of the shape being drawn (scenario units)
    vertex: int | None  # the selected obstacle's chosen vertex
    handles_visible: bool  # drag handles shown (figures hide them)
    label_scale: float  # the scene's labels' size (larger in presentation mode)

    @property
    def flat(self) -> bool: ...
    @property
    def scale(self) -> float: ...
    @property
    def camera_view(self) -> CameraView | None: ...
    def unique(self, name: str) -> str: ...
    def height_at(self, points: Any) -> np.ndarray: ...
    def surface_xyz(self, points: Any, lift: float) -> np.ndarray: ...
    def scene_xyz(self, xy_z: np.ndarray) -> np.ndarray: ...
    def path_points(self, key: str, path: np.ndarray, scenario: Scenario | None = None) -> np.ndarray: ...
    def obstacle_clicked(self, k: int, event: Any) -> None: ...
    def obstacle_dragged(self, k: int, event: Any) -> None: ...
    def vertex_clicked(self, k: int, v: int, event: Any) -> None: ...
    def vertex_dragged(self, k: int, v: int, event: Any) -> None: ...
    def edge_clicked(self, k: int, e: int, event: Any) -> None: ...


class Layer(Protocol):
    """One kind of drawing on a tab's scene.

    `source` says what it is drawn from: "plan" layers are drawn again after each plan (and
    when the heights change), "scenario" layers when the scenario does, "replay" layers by the
    replay's frames. `steps_aside`: hidden while a replay of the method is on screen;
    `only_when_shown`: costly, drawn only while its box is ticked (ticking it draws it).
    """

    source: Source
    steps_aside: bool
    only_when_shown: bool

    def draw(self, scenario: Scenario, plans: Plans | None) -> None:
        """Draw afresh as new nodes (the old ones were handed over by `take` and go after)."""

    def take(self) -> list[Any]:
        """Hand over the nodes drawn (the caller removes them), keeping none."""

    def set_visible(self, visible: bool) -> None: ...
    def grey(self) -> None:
        """Show the drawing as stale (a refused change is on screen); the next draw restores it."""

    def clear(self) -> None:
        """Remove every node drawn."""

    def reheight(self) -> bool:
        """The heights changed (flat or not): follow in place and say True, or False to be drawn again."""

    def legend(self, plans: Plans, figure: bool) -> str | None:
        """One HTML row for the overview (`figure`: for `dapf shot`'s legend), or None."""


class Nodes:
    """The common part of a layer: the viser nodes it drew, shown, hidden and removed together."""

    source: Source = "plan"
    steps_aside = False
    only_when_shown = False

    def __init__(self, canvas: Canvas):
        self.canvas = canvas
        self.nodes: list[Any] = []

    def draw(self, scenario: Scenario, plans: Plans | None) -> None:
        pass

    def take(self) -> list[Any]:
        nodes, self.nodes = self.nodes, []
        return nodes

    def set_visible(self, visible: bool) -> None:
        for node in self.nodes:
            node.visible = visible

    def grey(self) -> None:
        pass

    def clear(self) -> None:
        for node in self.take():
            node.remove()

    def reheight(self) -> bool:
        return False

    def legend(self, plans: Plans, figure: bool) -> str | None:
        return None


def dashes(points: np.ndarray, on: float, off: float) -> np.ndarray:
    """(m, 3) polyline -> (n, 2, 3) segments of its dashes (`on` long, `off` apart, along the line)."""
    segs = np.stack([points[:-1], points[1:]], axis=1)
    if len(segs) == 0:
        return segs
    mid = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(points, axis=0), axis=1))][:-1] + \
        np.linalg.norm(segs[:, 1] - segs[:, 0], axis=1) / 2
    keep = (mid % (on + off)) < on
    return segs[keep] if keep.any() else segs[:1]


def draw_line(canvas: Canvas, key: str, pts: np.ndarray, color: tuple[int, int, int]) -> list[Any]:
    """Planner `key`'s line through scene points `pts` in its style (dashes, outline, thickness)."""
    scene = canvas.client.scene
    style = LINES.get(key, "solid")
    thickness = PATH_THICKNESS.get(key, 0.05)
    segs = dashes(pts, *DASH[style]) if style in DASH else np.stack([pts[:-1], pts[1:]], axis=1)
    drawn = []
    if style == "outlined":
        drawn.append(scene.add_line_segments(canvas.unique(f"/paths/{key}-outline"), segs - [0.0, 0.0, 0.03], OUTLINE,
                                             thickness=thickness * 1.9))
    drawn.append(scene.add_line_segments(canvas.unique(f"/paths/{key}"), segs, color, thickness=thickness))
    return drawn
