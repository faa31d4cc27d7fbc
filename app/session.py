"""One browser tab's state and its re-plan cycle, with no viser in sight.

Events (a drag, a click, a widget) arrive from the tab's views on viser's threads; the session
decides what they mean under one lock: a valid edit becomes the new scenario and pokes the
re-planner, an invalid one keeps the last valid scenario and says why (greying the paths while
the screen shows an invalid place: a handle dragged into an obstacle). The worker takes an
immutable `PlanRequest` of the newest state, plans it and the session hands the result to the
views. The views are anything with `TabView`'s methods (the viser views in
view.py, fakes in the tests).
"""

from __future__ import annotations

import logging
import os
import threading
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from dapf_core import (
    FieldParams,
    ParameterError,
    PlanCache,
    Plans,
    Pruning,
    Scenario,
    ScenarioError,
    check_pruning,
    dump_scenario,
    plan,
    with_robot_radius,
)

from . import scenarios
from .edits import Edits
from .history import History
from .on_request import NO_SAMPLING, OnRequest, planner_options
from .playback import Playback
from .replanner import Replanner
from .reshape import Reshape
from .slots import FairSlots
from .tabview import PlanRequest, TabView
from .tools import Tools
from .undo import Undo

log = logging.getLogger("dapf.app")
DEFAULT_TIME_LIMIT = 10.0  # seconds per planner per re-plan (`dapf serve --time-limit`)

# Planning is CPU-bound and holds the GIL much of the time: with many tabs, more planner
# threads than cores would starve the event loop that receives everyone's drags (slots.py).
PLANNING_SLOTS = FairSlots(os.cpu_count() or 1)


class Session(Undo, Edits, Tools, Reshape, OnRequest):
    """One tab: its scenario, selection, parameters, last plans and the worker that plans them.

    Create it, then `attach` its views (they need the session's methods as callbacks).
    """

    def __init__(self, scenario: Scenario, time_limit: float | None = DEFAULT_TIME_LIMIT, label: str = "session",
                 planner: Callable[..., Plans] = plan):
        self.scenario = scenario
        self.original = scenario  # what Reload restores: the scenario as loaded, before any edit
        self.origin = scenario.name  # how the scenario choice names it ("u_trap", "random: 50 obstacles, seed 3")
        self.edited = False
        self.time_limit = time_limit
        self.label = label  # names the tab in logs
        self.values: dict[str, Any] = dict(scenario.params)  # the parameters as the user set them
        self.params = FieldParams.from_values(self.values)
        self.pruning: Pruning = "tight"
        self.on_request: tuple[str, ...] = ()  # the on-request planners run too: those whose layers are shown
        self.sampling = NO_SAMPLING  # their budget and seed (on_request.py): the defaults
        self.selected: int | None = None
        self.serial = 0  # bumped by every change that needs a re-plan
        self.shown_serial = -1
        self.shown_scenario: Scenario | None = None
        self.last_plans: Plans | None = None
        self.error: str | None = None  # the message of the last refused change, until a valid state
        self.error_from_plan = False  # the error is a planning failure (the next good plan clears it)
        self.generation = 0  # bumped by every scenario loaded
        self.errors: list[str] = []  # planner failures, as "Type: message"
        self.replans = 0
        self.drag_events = 0
        self.closed = False
        self.replaying = False  # the view replays a traced plan of the state on screen
        self.view: TabView | None = None
        self.cache = PlanCache()  # the worker's own
        self._planner = planner
        self._drag_ring: tuple[int, Any] | None = None  # obstacle index and its ring when its drag began
        self._lock = threading.RLock()
        self.playback = Playback(self._show_robot)
        self.replanner: Replanner[PlanRequest, Plans] = Replanner(self._snapshot, self._plan, self._show, self._failed)
        self.history: History[tuple] = History(self._state())  # undo / redo of every edit of this tab
        self.init_tools()
        self.init_reshape()

    # ---- life ------------------------------------------------------------------------------
    def attach(self, view: TabView) -> None:
        """Give the session its views, draw the scenario and plan it."""
        with self._lock:
            self.view = view
            view.show_settings(self.values, self.pruning)
            self._set_scenario(self.scenario, frame_camera=True)
            self.history.reset(self._state())
            view.show_history(False, False)

    def close(self) -> None:
        self.closed = True
        self.playback.stop()
        self.replanner.stop()

    # ---- whole scenarios -------------------------------------------------------------------
    def set_scenario(self, scenario: Scenario, frame_camera: bool = True, origin: str | None = None,
                     planners: Sequence[str] | None = None) -> None:
        """Show and plan another scenario; its file's parameters apply, the user's preset stays
        unless the file names one. `origin` names it in the scenario choice (default: its name);
        `planners` (a lesson step's layers' on-request planners) run in its plan from now on
        (None: those running stay)."""
        with self._lock:
            if planners is not None:
                self._take_planners(planners)
            self.original, self.origin, self.edited = scenario, origin or scenario.name, False
            self.values = scenarios.settings_for(scenario, self.values)
            self.params = FieldParams.from_values(self.values)
            if self.view is not None:
                self.view.show_settings(self.values, self.pruning)
            self._set_scenario(scenario, frame_camera)
            self._record()

    def _set_scenario(self, scenario: Scenario, frame_camera: bool) -> None:
        self.scenario = scenario
        self.generation += 1
        self.last_plans = None  # the old scenario's paths are not this one's (Play, figures)
        self.selected = None
        self._drag_ring = None
        self.playback.stop()
        if self.view is not None:
            self.view.show_scenario(scenario, None, frame_camera)
            self.view.show_origin(self.origin_label)
        self.selection_changed()
        self._changed()

    @property
    def origin_label(self) -> str:
        """The scenario choice's entry: where the scenario came from, and whether it was edited since."""
        return f"{self.origin} (edited)" if self.edited else self.origin

    def reload(self) -> None:
        """Back to the scenario as it was loaded (a bundled file, a random scene, an upload), with
        the robot radius in use when the disc fits there, else the file's."""
        with self._lock:
            self.edited = False
            scenario = self.original
            try:
                scenario = with_robot_radius(scenario, self.params.robot_radius)
            except ScenarioError:
                self.values = {**self.values, "robot_radius": scenario.params.get("robot_radius", 0.0)}
                self.params = FieldParams.from_values(self.values)
                if self.view is not None:
                    self.view.show_settings(self.values, self.pruning)
            self._set_scenario(scenario, frame_camera=False)
            self._record()

    def load_with(self, loader: scenarios.Loader, origin: str | None = None) -> bool:
        """Show the scenario `loader` returns (a file, a generated scene); its error keeps the current one."""
        scenario = scenarios.load(loader)
        if isinstance(scenario, str):
            with self._lock:
                return self._refuse(scenario)
        self.set_scenario(scenario, origin=origin)
        return True

    def choose_scenario(self, name: str) -> bool:
        """One of the bundled scenarios, by name (the current one again: reloaded)."""
        return self.load_with(*scenarios.bundled(name))

    def generate(self, obstacles: int, seed: int) -> bool:
        """A random scene in the paper's setting."""
        return self.load_with(*scenarios.generated(obstacles, seed))

    def upload(self, name: str, content: bytes, resolution: float = 1.0) -> bool:
        """A scenario or map file sent by the browser (`resolution`: a plain image's cell side);
        a bad one keeps the current one and a notice names the file and the problem."""
        return self.load_with(*scenarios.uploaded(name, content, resolution))

    def download(self) -> None:
        """The scenario on screen as a file; an edited one says so in its name and description."""
        if self.view is not None:
            scenario = self.shown_as()
            self.view.send_file(f"{scenario.name}.json", dump_scenario(scenario).encode())

    def shown_as(self) -> Scenario:
        """The scenario as it is named: an edited one "<name>-edited", its description saying
        what it was edited from (the loaded file's description no longer describes it)."""
        if not self.edited:
            return self.scenario
        base = self.original.name
        return self.scenario.with_changes(name=f"{base}-edited"[:100],
                                          description=f"edited in the app from {self.origin}")

    # ---- parameters ------------------------------------------------------------------------
    def change_settings(self, values: Mapping[str, Any], pruning: str) -> bool:
        """New planner parameters (None: by the paper's rule) and pruning option; refused ones keep the old.
        A robot radius is the scenario's (its params): refused when it does not fit the bounds or
        start or goal is closer than it to an obstacle or the bounds."""
        with self._lock:
            try:
                params = FieldParams.from_values(values)
                option = check_pruning(pruning)
                radius = params.robot_radius
                if radius != float(self.scenario.params.get("robot_radius", 0.0)):
                    self.scenario = with_robot_radius(self.scenario, radius)
            except (ParameterError, ScenarioError) as exc:
                self._refuse(f"parameters: {exc.field}: {exc.problem}")
                if self.view is not None:
                    self.view.show_settings(self.values, self.pruning)
                return False
            self.values = {k: v for k, v in values.items() if v is not None}
            self.params, self.pruning = params, option
            self._changed()
            self._record()
            return True

    # ---- the re-plan cycle -----------------------------------------------------------------
    def _clear_error(self) -> None:
        self.error_from_plan = False
        if self.error is not None:
            self.error = None
            if self.view is not None:
                self.view.show_error(None)

    def _edited(self, group: Any = None) -> None:
        """The scenario was edited: its choice says so (once), the edit is an undo step (of `group`)."""
        if not self.edited:
            self.edited = True
            if self.view is not None:
                self.view.show_origin(self.origin_label)
        self._changed()
        self._record(group)

    def _changed(self) -> None:
        """The state changed validly: the error goes, a replay ends, a re-plan of the newest state is due."""
        self._clear_error()
        self.serial += 1
        if self.replaying:
            self.replaying = False
            if self.view is not None:
                self.view.end_replay()
        if self.view is not None:
            self.view.show_planning()
        self.replanner.poke()

    def replan(self) -> None:
        """Plan the current state again (benchmarks keep a tab busy with it)."""
        with self._lock:
            self._changed()

    def _snapshot(self) -> PlanRequest | None:
        with self._lock:
            if self.closed or self.serial == self.shown_serial:
                return None
            return PlanRequest(self.scenario, self.params, self.pruning, self.serial, self.generation,
                               self.on_request, self.sampling)

    def _plan(self, request: PlanRequest) -> Plans:
        with PLANNING_SLOTS.slot(self):
            return self._planner(request.scenario, request.params, cache=self.cache, pruning=request.pruning,
                                 time_limit=self.time_limit, **planner_options(request.on_request, request.sampling))

    def _show(self, request: PlanRequest, plans: Plans) -> None:
        with self._lock:
            if self.closed or request.generation != self.generation:  # the tab has moved on to another scenario
                return
            self.replans += 1
            self.last_plans, self.shown_scenario, self.shown_serial = plans, request.scenario, request.serial
            current = request.serial == self.serial
            if current and self.error_from_plan:
                self._clear_error()  # the failure was of an earlier state
            greyed = self.error is not None
            view = self.view
        # Drawn outside the session's lock (under the view's own): building a surface and paths
        # takes milliseconds, and the drag events of this tab must not wait for it.
        if view is not None:
            try:
                view.show_plans(request.scenario, plans, current=current)
                if greyed:
                    view.grey_paths()  # a refused change is still on screen
            except Exception:  # a drawing problem is not a planning failure: log it, keep the tab
                log.exception("drawing the plan failed in %s", self.label)
        if not self.replanner.pending and self.cache.graph is not None:
            with PLANNING_SLOTS.slot(self):  # the bitangent table is planning work too
                if not self.replanner.pending:
                    self.cache.graph.warm()  # idle: make the next drag's VG queries cheap

    def _failed(self, request: PlanRequest | None, exc: BaseException) -> None:
        """A planner raised: log it with the scenario that did it, tell this tab, keep the last paths."""
        self.errors.append(f"{type(exc).__name__}: {exc}")
        if self.closed:
            return
        log.error("planning failed in %s (%s: %s) on scenario %s", self.label, type(exc).__name__, exc,
                  scenarios.log_text(request.scenario if request is not None else self.scenario))
        with self._lock:
            if request is not None:
                self.shown_serial = max(self.shown_serial, request.serial)  # answered (by a failure), not pending
            if request is not None and (request.serial != self.serial or request.generation != self.generation):
                return  # an earlier state failed; the newer one is planned next
            self._refuse(f"planning failed ({type(exc).__name__}: {exc}); the last paths are kept", persistent=True)
            self.error_from_plan = True

    # ---- playback --------------------------------------------------------------------------
    def play(self, key: str) -> bool:
        """A robot follows planner `key`'s last path (a stalled planner's walk, to where it
        stopped); a new scenario stops it."""
        with self._lock:
            plans = self.last_plans
            result = plans.results.get(key) if plans is not None else None
            walk = result.path if result is not None and result.found else \
                (result.stats.get("walk") if result is not None else None)
            if walk is None or len(walk) < 2 or self.view is None:
                return self._refuse(f"no {key} path to follow")
            points = self.view.path_points(key, np.asarray(walk, dtype=float))
        self.playback.play(points)
        return True

    # ---- replaying the method --------------------------------------------------------------
    def replay(self) -> bool:
        """Plan the state on screen again with its descents traced, and replay it step by step.

        The traced plan runs here, not on the worker (whose cache is its own). The replay is
        handed to the view under the session's lock, so a change either comes first (and the
        replay is dropped, saying so) or after (and ends it, `_changed`).
        """
        with self._lock:
            scenario, params, pruning, serial = self.shown_scenario, self.params, self.pruning, self.serial
            shown = self.last_plans
            if scenario is None or shown is None or self.view is None or self.shown_serial != serial or self.error:
                return self._refuse("nothing planned to replay yet: wait for the paths, then replay")
            if not shown.dapf.found:
                return self._refuse(f"no DAPF descent to replay: {shown.dapf.reason}")
        with PLANNING_SLOTS.slot(self):
            plans = self._planner(scenario, params, pruning=pruning, time_limit=self.time_limit, trace=True)
        with self._lock:
            if self.closed or self.view is None:
                return False
            if self.serial != serial:
                return self._refuse("the scene changed while the replay was being prepared: replay again")
            if not plans.dapf.found or not plans.dapf.traces:
                return self._refuse(f"no descent to replay ({plans.dapf.reason or 'the path needed no grid'})")
            self.replaying = True
            self.playback.stop()
            self.view.show_replay(scenario, plans)
        return True

    def _show_robot(self, position: tuple[float, float, float] | None) -> None:
        if self.view is not None and not self.closed:
            self.view.show_robot(position)
