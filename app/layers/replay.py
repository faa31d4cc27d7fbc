"""The replay layer: the method replayed on the surface, one `Frame` of a Timeline at a time.

It draws the classic field's walk point by point to where it stops (marked "stuck" when it
does), the cells each descent has taken tinted on the surface, the frontier, the current
node, each escaped minimum and the rim it spilled over, then the raw paths, the pruning's sight
lines and the tight path (each only while its planner's layer is shown). Cells go out in blocks
of point clouds: a step changes one small block, never one node per cell, and never the whole set.
The markers' labels are placed on screen (dapf.labels) in the camera last framed, clear of each
other and of every marker.
"""

from __future__ import annotations

import math
from collections.abc import Collection
from typing import Any

import numpy as np

from dapf_core import Plans, Scenario

from ..labels import label_size, place_labels
from ..style import COLORS, DESCENT_TINTS, FRONTIER_COLOR, GOAL_RAW_COLOR, MINIMUM_COLOR, ROBOT_COLOR, SPILL_COLOR
from ..timeline import Frame, Timeline
from .base import Canvas, Source, draw_line
from .markers import MARKER_RADIUS, label_point

#: Where each kind of label is tried first (labels.DIRECTIONS): the start's minimum's up and
#: left, its rim's down and right, the goal's descent's mirrored, the classic walk's down and left.
FIRST_DIRECTION = {("start", "at"): 1, ("start", "spill"): 2, ("goal", "at"): 0, ("goal", "spill"): 3,
                   ("classic", "stuck"): 3}
ENDPOINT_LABEL_SCALE = 1.3  # the markers layer's start and goal labels (kept clear too)
CELL_LIFT = 0.008  # scene units above the sheet: the tint lies on it, under every path (PATH_LIFT)
DIM = 0.6  # once the descents are done their cells fade this far towards white: the paths read on them
STUCK = ("classic", 0, "stuck")  # the classic walk's end label's key among the marks' labels
BLOCKS = 48  # a trace's cells go out in about this many point clouds (at least MIN_BLOCK cells each)
MIN_BLOCK = 64


def _faded(rgb: tuple[int, int, int]) -> tuple[int, int, int]:
    r, g, b = (int(round(c + (255 - c) * DIM)) for c in rgb)
    return r, g, b


def _xyz(p) -> tuple[float, float, float]:
    return float(p[0]), float(p[1]), float(p[2])


class ReplayLayer:
    """The replay's drawing on one scene (`canvas` places it on the surface); drawn by frames, not plans."""

    source: Source = "replay"
    steps_aside = False
    only_when_shown = False

    def __init__(self, canvas: Canvas):
        self.client = canvas.client
        self.geometry = canvas
        self.timeline: Timeline | None = None
        self.scenario: Scenario | None = None
        self.cells: dict[str, np.ndarray] = {}  # each descent's cells in the order taken (scene xyz)
        self.raw: dict[str, np.ndarray] = {}  # each descent's raw path (scenario units), worked out at load
        self.block: dict[str, int] = {}  # cells per point cloud, per descent
        self.blocks: dict[str, list[tuple[Any, int, tuple[int, int, int]]]] = {}  # (point cloud, its cells, colour) per descent
        self.label_scale = 1.2  # the markers' labels (larger in presentation mode)
        self.frontier: Any = None
        self.current: Any = None
        self.anchor: Any = None  # the pruning's current waypoint
        self.walker: Any = None  # the classic walk's current point, while it walks
        self.stuck: list[Any] = []  # the classic walk's end marker and its label, once it is stuck
        self.marks: dict[tuple[str, int, str], list[Any]] = {}  # (descent, minimum, "at"/"spill") -> nodes
        self.lines: dict[str, tuple[Any, list[Any]]] = {}  # what a line shows -> (its key, its nodes)
        #: (descent, minimum, kind) -> (label text, its marker's scene point, first direction)
        self.label_of: dict[tuple[str, int, str], tuple[str, np.ndarray, int]] = {}
        self._placed_for: Any = None  # (camera view, labels, scale) the labels were last placed for
        self.sent_points = 0  # cell and frontier points sent (the benchmark reads it)

    def load(self, scenario: Scenario, timeline: Timeline) -> None:
        """Prepare a timeline's drawing (nothing shown until `show`)."""
        self.clear()
        self.scenario, self.timeline = scenario, timeline
        for source, trace in timeline.traces.items():
            self.cells[source] = self.geometry.surface_xyz(trace.points(), CELL_LIFT).astype(np.float32)
            self.block[source] = max(MIN_BLOCK, math.ceil(trace.steps / BLOCKS))
            self.blocks[source] = []
            self.raw[source] = self._raw_path(source)

    def clear(self) -> None:
        with self.client.atomic():
            for blocks in self.blocks.values():
                for handle, _, _ in blocks:
                    handle.remove()
            for handle in [self.frontier, self.current, self.anchor, self.walker]:
                if handle is not None:
                    handle.remove()
            for nodes in [*self.marks.values(), *(n for _, n in self.lines.values()), self.stuck]:
                for handle in nodes:
                    handle.remove()
        self.blocks, self.cells, self.block, self.marks, self.lines, self.raw = {}, {}, {}, {}, {}, {}
        self.frontier = self.current = self.anchor = self.walker = None
        self.stuck = []
        self.label_of, self._placed_for = {}, None
        self.timeline = None

    # ---- the layer protocol (a replay shows while loaded; `clear` ends it) ---------------------
    def draw(self, scenario: Scenario, plans: Plans | None) -> None:
        pass  # drawn by `load` and `show`, from the replay's frames

    def take(self) -> list[Any]:
        return []

    def set_visible(self, visible: bool) -> None:
        pass

    def grey(self) -> None:
        pass

    def legend(self, plans: Plans, figure: bool) -> str | None:
        return None  # the overview shows the replay's own legend with its narration

    def reheight(self) -> bool:
        return False

    def marks_changed(self) -> None:
        """Drop the minima's markers (the next `show` draws them again, e.g. at a new label size)."""
        for nodes in [*self.marks.values(), self.stuck]:
            for handle in nodes:
                handle.remove()
        self.marks, self.stuck = {}, []
        self.label_of, self._placed_for = {}, None

    # ---- one frame ---------------------------------------------------------------------------
    def show(self, frame: Frame, layers: Collection[str] = ("classic", "dapf", "pruned", "tight")) -> None:
        """Draw `frame`; the paths among them only where their planner's layer is shown. After
        the descents their cells fade; at the end only the faded cells stay under the picture."""
        timeline = self.timeline
        if timeline is None:
            return
        with self.client.atomic():
            self._classic(frame, "classic" in layers)
            for source, steps in frame.steps.items():
                self._tint(source, steps, dim=frame.current is None)
                self._escapes(source, steps if not frame.final else 0)
                finished = steps >= timeline.traces[source].steps and "dapf" in layers
                self._line(f"raw-{source}", "dapf" if source == "start" else "dapf-goal",
                           self.raw[source] if finished and not frame.final else None)
            self._frontier_and_current(frame)
            pruned = timeline.pruned
            shown = pruned[: frame.pruned_segments + 1] if frame.pruned_segments >= 1 and not frame.final else None
            self._line("pruned", "pruned", shown if "pruned" in layers else None)
            self._anchor(pruned[frame.pruned_segments - 1] if shown is not None and frame.phase == "prune" else None)
            taut = timeline.passes[frame.tightened - 1] if frame.tightened and not frame.final else None
            self._line("tight", "tight", taut if "tight" in layers else None)
            self._place_labels()

    def _tint(self, source: str, steps: int, dim: bool) -> None:
        """The first `steps` cells of a descent, in blocks: only the block that changed is sent
        (and every block once when they fade or come back)."""
        cells, size, blocks = self.cells[source], self.block[source], self.blocks[source]
        want = math.ceil(steps / size)
        while len(blocks) > want:
            blocks.pop()[0].remove()
        spacing = self.timeline.traces[source].spacing if self.timeline else (1.0, 1.0)
        point_size = float(min(spacing)) * self.geometry.scale * 0.95
        color = _faded(DESCENT_TINTS[source]) if dim else DESCENT_TINTS[source]
        for b in range(want):
            n = min(size, steps - b * size)
            if b < len(blocks) and blocks[b][1:] == (n, color):
                continue
            pts = cells[b * size : b * size + n]
            self.sent_points += n
            if b < len(blocks) and blocks[b][1] == n:  # the same cells in another colour
                blocks[b][0].colors = np.broadcast_to(np.array(color, dtype=np.uint8), (n, 3)).copy()
            elif b < len(blocks):
                blocks[b][0].points = pts
                blocks[b][0].colors = np.broadcast_to(np.array(color, dtype=np.uint8), (n, 3)).copy()
            else:
                blocks.append((self.client.scene.add_point_cloud(
                    self.geometry.unique(f"/replay/{source}-cells"), pts, color, point_size=point_size,
                    point_shape="square", point_shading="flat"), n, color))
                continue
            blocks[b] = (blocks[b][0], n, color)

    def _frontier_and_current(self, frame: Frame) -> None:
        timeline = self.timeline
        assert timeline is not None
        source = frame.current
        if source is None:
            for attr in ("frontier", "current"):
                handle = getattr(self, attr)
                if handle is not None:
                    handle.remove()
                    setattr(self, attr, None)
            return
        trace, steps = timeline.traces[source], frame.steps[source]
        frontier = self.geometry.surface_xyz(trace.points(trace.frontier_at(steps)), CELL_LIFT * 2).astype(np.float32)
        point_size = float(min(trace.spacing)) * self.geometry.scale * 0.45
        self.sent_points += len(frontier)
        if self.frontier is not None:
            self.frontier.remove()
        self.frontier = self.client.scene.add_point_cloud(self.geometry.unique("/replay/frontier"), frontier.reshape(-1, 3),
                                                          FRONTIER_COLOR, point_size=point_size, point_shape="diamond",
                                                          point_shading="flat")
        here = self.cells[source][max(steps - 1, 0)] + np.array([0.0, 0.0, 0.08], dtype=np.float32)
        if self.current is None:
            self.current = self.client.scene.add_icosphere(self.geometry.unique("/replay/current"), radius=0.12,
                                                           color=ROBOT_COLOR, position=_xyz(here))
        else:
            self.current.position = _xyz(here)

    def _classic(self, frame: Frame, shown: bool) -> None:
        """The classic walk's first `frame.classic_steps` points as its line, its current point
        while it walks, and where it stopped ("stuck: no lower neighbour") once it has."""
        timeline = self.timeline
        assert timeline is not None
        walk = timeline.classic_walk
        steps = frame.classic_steps if shown and not frame.final else 0
        self._line("classic", "classic", walk[:steps] if steps >= 2 else None)
        walking = steps >= 1 and frame.phase == "classic" and steps < len(walk)
        here = _xyz(self.geometry.surface_xyz(walk[steps - 1: steps], 0.13)[0]) if walking else None
        if here is None and self.walker is not None:
            self.walker.remove()
            self.walker = None
        elif here is not None and self.walker is None:
            self.walker = self.client.scene.add_icosphere(self.geometry.unique("/replay/classic-walker"), radius=0.12,
                                                          color=ROBOT_COLOR, position=here)
        elif here is not None:
            self.walker.position = here
        stuck = steps >= 2 and steps == len(walk) and not timeline.plans.classic.found
        if stuck and not self.stuck:
            p = self.geometry.surface_xyz(walk[-1:], 0.06)[0]
            scene = self.client.scene
            text = "stuck: no lower neighbour"
            self.stuck = [
                scene.add_icosphere(self.geometry.unique("/replay/classic-stuck"), radius=0.13, color=COLORS["classic"],
                                    position=_xyz(p)),
                scene.add_label(self.geometry.unique("/replay/classic-stuck-label"), text,
                                position=_xyz(p + [0.0, 0.0, -0.05]), anchor="center-center",
                                font_screen_scale=self.label_scale),
            ]
            self.label_of[STUCK] = (text, p, FIRST_DIRECTION[("classic", "stuck")])
        elif not stuck and self.stuck:
            for handle in self.stuck:
                handle.remove()
            self.stuck = []
            self.label_of.pop(STUCK, None)

    def _anchor(self, point: np.ndarray | None) -> None:
        """The pruning's current waypoint: where the sight line being examined starts."""
        if point is None:
            if self.anchor is not None:
                self.anchor.remove()
                self.anchor = None
            return
        p = _xyz(self.geometry.surface_xyz(np.array([point]), 0.1)[0])
        if self.anchor is None:
            self.anchor = self.client.scene.add_icosphere(self.geometry.unique("/replay/anchor"), radius=0.12,
                                                          color=COLORS["pruned"], position=p)
        else:
            self.anchor.position = p

    def _escapes(self, source: str, steps: int) -> None:
        """Each minimum marked once the walk is stuck in it, its rim once it spills over; their
        labels are placed on screen by `_place_labels`."""
        trace = self.timeline.traces[source] if self.timeline else None
        if trace is None:
            return
        scene = self.client.scene
        whose, rise = ("", 0.0) if source == "start" else ("goal's ", 0.35)
        for m, e in enumerate(trace.escapes, 1):
            marks: tuple[tuple[str, Any, Any, tuple[int, int, int], str, float], ...] = (
                ("at", e.at, e.step, MINIMUM_COLOR, f"{whose}minimum {m}", 0.35),
                ("spill", e.spill_at, e.spill_step, SPILL_COLOR, f"{whose}spill {m}", -0.05),
            )
            for kind, node, step, color, text, up in marks:
                key = (source, m, kind)
                if node is not None and step is not None and step < steps:
                    if key not in self.marks:
                        p = self.geometry.surface_xyz(np.array([trace.point(node)]), 0.06)[0]
                        self.marks[key] = [
                            scene.add_icosphere(self.geometry.unique(f"/replay/{kind}"), radius=0.1, color=color,
                                                position=_xyz(p)),
                            # Until placed (no camera framed yet): above or below its marker.
                            scene.add_label(self.geometry.unique(f"/replay/{kind}-label"), text,
                                            position=_xyz(p + [0.0, 0.0, up + rise]), anchor="center-center",
                                            font_screen_scale=self.label_scale),
                        ]
                        self.label_of[key] = (text, p, FIRST_DIRECTION[(source, kind)])
                elif key in self.marks:
                    for handle in self.marks.pop(key):
                        handle.remove()
                    self.label_of.pop(key, None)

    def _place_labels(self) -> None:
        """Place every label of the replay on screen, in the camera last framed: none overlaps
        another (nor start's and goal's), none covers a marker. Done again when the labels, the
        camera or the text size change; an unchanged label stays where it is."""
        view = self.geometry.camera_view
        state = (view, tuple(self.label_of), self.label_scale)
        if view is None or state == self._placed_for or not self.label_of:
            return
        self._placed_for = state
        keys = list(self.label_of)
        anchors = np.array([self.label_of[k][1] for k in keys])
        points = view.project(anchors)
        markers = [*(self.label_of[k][1] for k in keys)]
        fixed = []
        for which, xy in self.geometry.endpoints.items():  # start's and goal's spheres and labels
            base = self.geometry.surface_xyz(np.array([xy]), 0.0)[0]
            markers.append(base)
            top = view.project(label_point(base, self.geometry.flat))[0]
            w, h = label_size(which, ENDPOINT_LABEL_SCALE)
            if np.isfinite(top).all():
                fixed.append((top[0] - w / 2, top[1] - h, top[0] + w / 2, top[1]))
        key_px = view.project(np.array(markers))
        seen = np.isfinite(points).all(axis=1)
        shown = [k for k, ok in zip(keys, seen) if ok]
        boxes = place_labels(points[seen], [label_size(self.label_of[k][0], self.label_scale) for k in shown],
                             key_px[np.isfinite(key_px).all(axis=1)], fixed,
                             [self.label_of[k][2] for k in shown],
                             key_radius=max(8.0, self._marker_pixels(view, anchors[seen])))
        handles = {**{k: nodes[1] for k, nodes in self.marks.items()}, **({STUCK: self.stuck[1]} if self.stuck else {})}
        for k, box, p, anchor in zip(shown, boxes, points[seen], anchors[seen]):
            centre = np.array([(box[0] + box[2]) / 2, (box[1] + box[3]) / 2])
            handles[k].position = _xyz(view.shifted(anchor, centre - p))

    @staticmethod
    def _marker_pixels(view, anchors: np.ndarray) -> float:
        """The largest marker's radius on screen (pixels) plus a margin: what a label keeps clear of."""
        per_pixel = [float(np.linalg.norm(view.shifted(a, (1.0, 0.0)) - a)) for a in anchors]
        return max(MARKER_RADIUS, 0.13) / max(min(per_pixel, default=1.0), 1e-9) + 2.0

    def _raw_path(self, source: str) -> np.ndarray:
        """A descent's raw path from its own end: the start's is DAPF's result; the goal's its
        chain of nodes between the exact endpoints (drawn from start to goal)."""
        assert self.timeline is not None and self.scenario is not None
        if source == "start" and self.timeline.plans.dapf.found:
            return self.timeline.plans.dapf.path
        trace = self.timeline.traces[source]
        chain = trace.points(trace.visits[trace.chain_to(trace.steps - 1)])
        return np.vstack([self.scenario.goal, chain, self.scenario.start])[::-1]

    def _line(self, name: str, key: str, path: np.ndarray | None) -> None:
        """Show `path` as line `name` in planner `key`'s style (None removes it); redrawn only on change."""
        old = self.lines.get(name)
        if path is None or len(path) < 2:
            if old is not None:
                for handle in self.lines.pop(name)[1]:
                    handle.remove()
            return
        if old is not None and (old[0] is path or np.array_equal(old[0], path)):
            return
        style_key = "dapf" if key == "dapf-goal" else key
        color = GOAL_RAW_COLOR if key == "dapf-goal" else COLORS[style_key]
        nodes = draw_line(self.geometry, style_key, self.geometry.path_points(style_key, path), color)
        if old is not None:
            for handle in old[1]:
                handle.remove()
        self.lines[name] = (path, nodes)
