"""The replay's timeline: a traced plan cut into events, and what the picture shows after any of them.

Events, in order: each step of the classic field's walk (the textbook method, to where it
stops; unless left out), each node taken by the descent from the start, then by the descent
from the goal (when it ran), each sight line of the pruning (Fig. 4: from a kept waypoint to
the farthest point of the raw path it sees), each pass of the tightening, and the end.
`Timeline.at(k)` says what is on screen once k events are done. Pure: no viser, so it is
tested on its own.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dapf_core import DescentTrace, Plans

#: Seconds per pruning or tightening event at speed 1 (a descent plays its nodes at `descent_rate`).
SLOW_EVENT_SECONDS = 0.6
DESCENT_SECONDS = 10.0  # a descent from the start takes about this long at speed 1
HOLD_SECONDS = 1.5  # the picture at the end of a descent stays this long before the next phase
MIN_RATE, MAX_RATE = 20.0, 5000.0  # nodes per second at speed 1
CLASSIC_SECONDS = 4.0  # the classic walk takes about this long at speed 1


def classic_walk(plans: Plans) -> np.ndarray:
    """(k, 2) the classic field's walk from the start: its path when it arrived, else the points
    to where it stopped (`stats.walk`); empty when it did not run."""
    classic = plans.results.get("classic")
    if classic is None:
        return np.zeros((0, 2))
    walk = classic.path if classic.found else np.asarray(classic.stats.get("walk", []), dtype=float)
    return np.asarray(walk, dtype=float).reshape(-1, 2)


@dataclass(frozen=True)
class Frame:
    """What the replay shows once `done` events are done.

    `classic_steps` is how many points of the classic walk are drawn (0 before it, all of them
    after its phase); `steps` is how many nodes each descent has taken (by source); `current` the
    descent being played (None after them). `pruned_segments` is how many sight lines of the pruned path are
    drawn: -1 before the pruning. `tightened` is how many tightening passes are shown (the
    path after the last of them is drawn; `tight`: any), `final` whether it is the end (the
    ordinary drawing of every path); `text` is the narration.
    """

    done: int
    phase: str  # "classic", "start", "goal", "prune", "tighten", "done"
    classic_steps: int
    steps: dict[str, int]
    current: str | None
    pruned_segments: int
    tightened: int  # tightening passes shown (0: none yet)
    final: bool
    text: str

    @property
    def tight(self) -> bool:
        return self.tightened > 0


class Timeline:
    """The events of one traced plan (`plans.dapf.traces`; a plan without traces has none), led
    by the classic field's walk (unless not `classic`: the replay without the classic layer)."""

    def __init__(self, plans: Plans, classic: bool = True):
        self.plans = plans
        self.traces: dict[str, DescentTrace] = {t.source: t for t in plans.dapf.traces}
        self.pruned = plans.pruned.path if plans.pruned.found else np.zeros((0, 2))
        self.tight_path = plans.tight.path if plans.tight.found else np.zeros((0, 2))
        self.source = str(plans.pruned.stats.get("descent_from", "start")) if plans.pruned.found else "start"
        self.classic_walk = classic_walk(plans) if classic else np.zeros((0, 2))
        self.phases: list[tuple[str, int]] = [("classic", len(self.classic_walk) - 1)] if len(self.classic_walk) >= 2 else []
        self.phases += [(s, self.traces[s].steps) for s in ("start", "goal") if s in self.traces]
        if len(self.pruned) >= 2:
            self.phases.append(("prune", len(self.pruned) - 1))
        passes = plans.tight.stats.get("tightening") if plans.tight.found else None
        self.passes = [np.asarray(p, dtype=float) for p in passes] if passes else [self.tight_path]
        if len(self.tight_path) >= 2:
            self.phases.append(("tighten", len(self.passes)))
        self.phases.append(("done", 1))
        self.total = sum(n for _, n in self.phases)
        start = self.traces.get("start")
        steps = start.steps if start is not None else 1
        self.descent_rate = float(np.clip(steps / DESCENT_SECONDS, MIN_RATE, MAX_RATE))

    def _event_phase(self, event: int) -> tuple[str, int]:
        """The phase of event number `event` (0-based), and its index within that phase."""
        for phase, n in self.phases:
            if event < n:
                return phase, event
            event -= n
        return self.phases[-1][0], self.phases[-1][1] - 1

    def phase_of(self, done: int) -> tuple[str, int]:
        """What a frame shows once `done` events are done: the phase of the last one, and how
        many of that phase's events are done (at 0 events: the first phase, none done)."""
        if done <= 0:
            return self.phases[0][0], 0
        phase, index = self._event_phase(min(done, self.total) - 1)
        return phase, index + 1

    def seconds_per_event(self, done: int) -> float:
        """How long the next event lasts at speed 1: descents fast, pruning and tightening slow;
        the step after a descent's last one waits HOLD_SECONDS, so its arrival can be read."""
        phase, index = self._event_phase(done)
        if done > 0 and index == 0 and self._event_phase(done - 1)[0] in (*self.traces, "classic"):
            return HOLD_SECONDS
        if phase == "classic":
            return CLASSIC_SECONDS / max(1, len(self.classic_walk) - 1)
        return 1.0 / self.descent_rate if phase in self.traces else SLOW_EVENT_SECONDS

    def frames(self, count: int) -> list[int]:
        """`count` event counts from 0 to the end, strictly increasing (an animation's frames):
        every phase gets frames of its own, ending on its last event (the walk stuck, a descent
        arrived, the last sight line), the rest shared by the phases' time at speed 1."""
        count = max(2, min(int(count), self.total + 1))
        durations = np.array([self.seconds_per_event(k) for k in range(self.total)])
        clock = np.r_[0.0, np.cumsum(durations)]
        ends = np.cumsum([n for _, n in self.phases])
        starts = np.r_[0, ends[:-1]]
        if count - 1 < len(self.phases):  # too few frames for one per phase: evenly in time
            return _increasing(np.searchsorted(clock, np.linspace(0.0, clock[-1], count), side="left"), self.total)
        sizes = ends - starts
        share = np.array([clock[e] - clock[s] for s, e in zip(starts, ends)])
        extra = (count - 1 - len(self.phases)) * share / max(share.sum(), 1e-12)
        per = np.minimum(1 + np.floor(extra).astype(int), sizes)
        for i in np.argsort(-(extra - np.floor(extra))):  # the frames left, to the largest remainders
            if per.sum() >= count - 1:
                break
            if per[i] < sizes[i]:
                per[i] += 1
        for i in np.argsort(-share):  # any still left (phases full): wherever there is room
            while per.sum() < count - 1 and per[i] < sizes[i]:
                per[i] += 1
        picks = [0]
        for s, e, k in zip(starts, ends, per):
            targets = np.linspace(clock[s], clock[e], int(k) + 1)[1:]
            inside = np.clip(np.searchsorted(clock, targets, side="left"), s + 1, e)
            inside[-1] = e
            for i in range(len(inside) - 2, -1, -1):  # strictly increasing, within the phase
                inside[i] = min(inside[i], inside[i + 1] - 1)
            inside[0] = max(inside[0], s + 1)
            for i in range(1, len(inside)):
                inside[i] = max(inside[i], inside[i - 1] + 1)
            picks += [int(x) for x in inside]
        return picks

    def at(self, done: int) -> Frame:
        done = int(max(0, min(done, self.total)))
        phase, within = self.phase_of(done)
        steps: dict[str, int] = {}
        classic_steps = 0
        left = done
        for name, n in self.phases:
            if name in self.traces:
                steps[name] = min(left, n)
            elif name == "classic":
                classic_steps = min(left, n) + 1  # the start's point, then one per step
            left = max(0, left - n)
        pruned_segments, tightened, final = -1, 0, False
        if phase == "prune":
            pruned_segments = within  # the sight line just chosen is the last one drawn
        elif phase in ("tighten", "done"):
            pruned_segments = len(self.pruned) - 1
            tightened = within if phase == "tighten" else len(self.passes)
            final = phase == "done"
        current = phase if phase in self.traces else None
        text = self._classic_text(within) if phase == "classic" else self._text(phase, within, steps)
        return Frame(done, phase, classic_steps, steps, current, pruned_segments, tightened, final, text)

    # ---- narration ---------------------------------------------------------------------------
    def _text(self, phase: str, within: int, steps: dict[str, int]) -> str:
        plans = self.plans
        if phase in self.traces:
            return self._descent_text(self.traces[phase], steps[phase])
        if phase == "prune":
            kept = within
            what = ("the shortest walk over both descents' raw paths (they cross)" if self.source == "both"
                    else f"the {self._source_name()} raw path")
            return (f"pruning (Fig. 4) {what}: from waypoint {kept}, the farthest point of it in sight "
                    f"({kept} of {len(self.pruned) - 1} sight lines)")
        if phase == "tighten":
            now = self.passes[max(within, 1) - 1]
            length = float(np.sum(np.hypot(*np.diff(now, axis=0).T)))
            if plans.tight.stats.get("descent_from") == "grid" and max(within, 1) == len(self.passes):
                return (f"tightening, step {within} of {len(self.passes)}: the descents' tight path "
                        f"({plans.tight.stats['descent_length']:.1f}) was not within 5% of the straight distance; the "
                        f"shortest path over the same grid and its passages, pruned and pulled taut, is shorter ({length:.1f})")
            if len(self.passes) == 1 and abs(length - (plans.pruned.length or 0.0)) <= 1e-9 * max(1.0, length):
                return f"tightening: the pruned path ({length:.1f}) is already taut"
            return (f"tightening, step {within} of {len(self.passes)}: the pruned path ({plans.pruned.length:.1f}) "
                    f"pulled taut around the corners it wraps ({length:.1f})")
        parts = [f"DAPF raw {plans.dapf.length:.1f}" if plans.dapf.found else "no DAPF path"]
        if plans.pruned.found:
            parts.append(f"pruned {plans.pruned.length:.1f}")
        if plans.tight.found:
            grid = plans.tight.stats.get("descent_from") == "grid"
            where = "the grid's shortest path" if grid else f"the {self._source_name()}"
            parts.append(f"tight {plans.tight.length:.1f} (from {where})")
        if plans.vg.found:
            parts.append(f"optimal {plans.vg.length:.1f}")
        return "done: " + ", ".join(parts)

    def _classic_text(self, within: int) -> str:
        """'classic field: stepping downhill, step k of n', then where it stopped and why."""
        steps = len(self.classic_walk) - 1
        if within < steps:
            return f"classic potential field: stepping to the lowest neighbour, step {within} of {steps}"
        if self.plans.classic.found:
            return f"classic potential field: reached the goal after {steps} steps"
        x, y = self.classic_walk[-1]
        return f"classic potential field: stuck at ({x:.1f}, {y:.1f}) after {steps} steps: no lower neighbour"

    def _source_name(self) -> str:
        return {"start": "start's", "goal": "goal's", "both": "joined"}.get(self.source, self.source) + " descent"

    @staticmethod
    def _descent_text(trace: DescentTrace, step: int) -> str:
        """'local minimum 2 of 3: filling the basin, spilling over at (x, y)' while in a basin."""
        who = f"descent from the {trace.source}"
        total = len(trace.escapes)
        for m, e in enumerate(trace.escapes, 1):
            climbing = e.step < step and (e.spill_step is None or step <= e.spill_step + 1)
            if climbing:
                x, y = trace.point(e.at)
                what = "filling the basin"  # the rim is said when the walk gets there, not before
                if e.spill_at is not None and e.spill_step is not None and step > e.spill_step:
                    what = "spilling over its rim at ({:.1f}, {:.1f})".format(*trace.point(e.spill_at))
                return f"{who}: local minimum {m} of {total} at ({x:.1f}, {y:.1f}): {what} (step {step} of {trace.steps})"
        escaped = sum(e.step < step for e in trace.escapes)
        if step >= trace.steps:
            end = "reached the goal" if trace.source == "start" else "reached the start"
            minima = "no local minimum on the way" if not total else \
                f"{total} local minim{'um' if total == 1 else 'a'} escaped"
            return f"{who}: {end} after {trace.steps} steps, {minima}"
        so_far = "no local minimum on the way" if not total else f"local minima escaped {escaped} of {total}"
        return f"{who}: rolling downhill, step {step} of {trace.steps}, {so_far}"


def _increasing(picks: np.ndarray, total: int) -> list[int]:
    """Event counts made strictly increasing, within 0 .. total and ending at total."""
    count = len(picks)
    for i in range(1, count):
        picks[i] = max(picks[i], picks[i - 1] + 1)
    for i in range(count - 1, -1, -1):
        picks[i] = min(picks[i], total - (count - 1 - i))
    return [int(k) for k in picks]
