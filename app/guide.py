"""A lesson in one tab: the step a lecturer is on, and what applying it does to the tab.

Applying step k sets the step's scenario (its parameters with it), the layers shown, the camera
preset and, once planned, the replay's position; its caption goes large on the canvas. The work
runs on the guide's own thread (a step of a dense scene plans for a while) and the newest click
wins. Leaving the lesson only takes the caption away: the scene on screen stays as it is, editable.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable, Sequence
from typing import Any, Protocol

from . import layers as layer_kinds
from .lesson import REPLAY_PHASES, Lesson, LessonError, LessonStep, ReplayMark, bundled_lessons, load_lesson
from .timeline import Timeline

PLAN_TIMEOUT = 120.0  # seconds a step waits for its plan before giving up on its replay position


def replay_position(timeline: Timeline, mark: ReplayMark) -> int:
    """The event count of `mark` on `timeline`: `at` of the way through its phase; a phase this
    timeline has not got (no classic walk, one descent) stands at the start of the next one."""
    wanted = REPLAY_PHASES.index(mark.phase)
    done = 0
    for phase, n in timeline.phases:
        if phase == mark.phase:
            return done + round(mark.at * n)
        if REPLAY_PHASES.index(phase) > wanted:
            return done
        done += n
    return timeline.total


class GuidedSession(Protocol):
    """What the guide asks of the tab's session (Session has these)."""

    serial: int
    shown_serial: int
    replanner: Any

    def set_scenario(self, scenario: Any, frame_camera: bool = True, origin: str | None = None,
                     planners: Sequence[str] | None = None) -> None: ...
    def replay(self) -> bool: ...


class GuidedView(Protocol):
    """What the guide asks of the tab's views (VisualTab has these)."""

    timeline: Timeline | None

    def show_lesson(self, lesson: Lesson | None, index: int) -> None: ...
    def show_layers(self, names: Sequence[str]) -> None: ...
    def frame(self, preset: str) -> None: ...
    def replay_seek(self, done: int) -> None: ...
    def show_notice(self, text: str) -> None: ...


class LessonGuide:
    """The lesson of one tab and the step it is on (index -1: none applied yet)."""

    def __init__(self, session: GuidedSession, lesson: Lesson | None = None,
                 on_applied: Callable[[int, float], None] = lambda k, seconds: None):
        self.session = session
        self.view: GuidedView | None = None
        self.lesson = lesson
        self.index = -1
        self.applied = -1  # the last step whose scenario, layers, view and replay are all on screen
        self.seconds = 0.0  # how long that step took from the click to its last message sent (plan drawn)
        self.sent_seconds = 0.0  # ... to its caption, scene, layers and camera sent (before its plan)
        self.presses = 0  # Back/Next presses heard (a press at either end changes nothing)
        self._on_applied = on_applied
        self._serial = 0
        self._lock = threading.Lock()
        self._thread: threading.Thread | None = None

    def attach(self, view: GuidedView) -> None:
        """Give the guide its views; a lesson given at the start opens on its first step."""
        self.view = view
        if self.lesson is not None:
            self.go(0)

    @staticmethod
    def names() -> list[str]:
        return list(bundled_lessons())

    # ---- the panel's controls ----------------------------------------------------------------
    def choose(self, name: str) -> bool:
        """Start a bundled lesson (or a lesson file) by name, on its first step."""
        try:
            lesson = load_lesson(name)
        except LessonError as exc:
            if self.view is not None:
                self.view.show_notice(str(exc))
            return False
        self.lesson = lesson
        self.go(0)
        return True

    def step(self, delta: int) -> None:
        """Next (+1) or Back (-1); at either end it stays (the step is not applied again)."""
        self.presses += 1
        if self.lesson is not None:
            index = max(0, min(self.index + delta, len(self.lesson.steps) - 1))
            if index != self.index:
                self.go(index)

    def leave(self) -> None:
        """Out of the lesson: the caption goes, the scene stays as it is (editable, planned)."""
        with self._lock:
            self._serial += 1
            self.lesson, self.index, self.applied = None, -1, -1
        if self.view is not None:
            self.view.show_lesson(None, -1)

    def go(self, index: int) -> None:
        """Apply step `index` (0-based) on the guide's thread; a later call supersedes it."""
        lesson = self.lesson
        if lesson is None or not 0 <= index < len(lesson.steps):
            return
        with self._lock:
            self._serial += 1
            serial, self.index = self._serial, index
        clicked = time.perf_counter()
        thread = threading.Thread(target=self._apply, args=(lesson, index, serial, clicked), daemon=True,
                                  name="dapf-lesson")
        self._thread = thread
        thread.start()

    def wait(self, timeout: float | None = None) -> bool:
        """Wait for the step being applied (tests and shots); True once none is under way."""
        thread = self._thread
        if thread is not None:
            thread.join(timeout)
        return thread is None or not thread.is_alive()

    # ---- applying a step -----------------------------------------------------------------
    def _current(self, serial: int) -> bool:
        return serial == self._serial

    def _apply(self, lesson: Lesson, index: int, serial: int, clicked: float) -> None:
        view, session = self.view, self.session
        step: LessonStep = lesson.steps[index]
        if view is None:
            return
        view.show_lesson(lesson, index)  # the caption and the step number at once
        layers = list(step.layers) if step.layers is not None else list(layer_kinds.default_toggles())
        # The layers' on-request planners run in the step's own plan, as the user's boxes run them.
        session.set_scenario(step.scenario, frame_camera=False, origin=f"{lesson.name} {index + 1}: {step.scenario.name}",
                             planners=layer_kinds.planners_of(layers))
        view.show_layers(layers)
        view.frame(step.view)
        self.sent_seconds = time.perf_counter() - clicked
        if step.replay is not None:
            if not self._planned(serial) or not self._current(serial):
                return
            if not session.replay() or view.timeline is None or not self._current(serial):
                return
            view.replay_seek(replay_position(view.timeline, step.replay))
        elif not self._planned(serial):
            return
        if self._current(serial):
            self.applied, self.seconds = index, time.perf_counter() - clicked
            self._on_applied(index, self.seconds)

    def _planned(self, serial: int) -> bool:
        """Wait until the session's newest state is planned and drawn (False: superseded or timed out)."""
        deadline = time.monotonic() + PLAN_TIMEOUT
        session = self.session
        while time.monotonic() < deadline and self._current(serial):
            if session.replanner.idle(0.2) and session.shown_serial == session.serial:
                return True
        return False
