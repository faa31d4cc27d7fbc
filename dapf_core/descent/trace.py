"""DescentTrace: what one DAPF descent did, step by step, for replaying and teaching the method.

A step is one node taken (popped) by the walk of Fig. 2. The trace holds the nodes in the
order taken, the step at which each one's parent was taken (the parent chain, so the raw path
and the frontier at any step can be rebuilt), the nodes seen but never taken, and one
`Escape` per local minimum: where the walk got stuck, the basin's potential there, and the
rim it spilled over. Recorded only when asked (`plan(..., trace=True)`, `dapf plan --trace`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

DescentFrom = Literal["start", "goal"]


@dataclass(frozen=True)
class Escape:
    """One escaped local minimum: stuck at node `at` (its potential `basin_potential`) when step
    `step` had to climb; the walk filled the basin and spilled over the rim node `spill_at`
    (potential `spill_potential`), taken at `spill_step`. The spill is None when the walk reached
    the goal before it went downhill again."""

    at: tuple[int, int]  # (ix, iy) grid indices
    basin_potential: float
    step: int
    spill_at: tuple[int, int] | None
    spill_potential: float | None
    spill_step: int | None


@dataclass(frozen=True, eq=False)
class DescentTrace:
    """One descent on a grid with origin (x0, y0) and spacing (dx, dy): node (ix, iy) is the point
    (x0 + ix dx, y0 + iy dy).

    `visits` (k, 2) are the nodes in the order taken; `parents[s]` is the step that took the
    parent of visit s (-1 for the first, the descent's own start node). `seen` (m, 2) are nodes
    reached but never taken, `seen_at[t]` the step whose node reached seen[t]. `reached` says
    whether the last visit is the descent's target node.
    """

    source: DescentFrom
    origin: tuple[float, float]
    spacing: tuple[float, float]
    shape: tuple[int, int]  # (nx, ny)
    visits: np.ndarray
    parents: np.ndarray
    seen: np.ndarray
    seen_at: np.ndarray
    escapes: tuple[Escape, ...]
    reached: bool

    @property
    def steps(self) -> int:
        return len(self.visits)

    def points(self, nodes: np.ndarray | None = None) -> np.ndarray:
        """World coordinates of (ix, iy) nodes (the visits by default)."""
        ij = self.visits if nodes is None else np.asarray(nodes).reshape(-1, 2)
        return np.asarray(self.origin) + ij * np.asarray(self.spacing)

    def point(self, node: tuple[int, int]) -> tuple[float, float]:
        """World coordinates of one (ix, iy) node."""
        return (self.origin[0] + node[0] * self.spacing[0], self.origin[1] + node[1] * self.spacing[1])

    def chain_to(self, step: int) -> np.ndarray:
        """The steps of the parent chain from the first visit to visit `step`, in walking order."""
        chain = [step]
        while self.parents[chain[-1]] >= 0:
            chain.append(int(self.parents[chain[-1]]))
        return np.array(chain[::-1], dtype=np.int64)

    def frontier_at(self, step: int) -> np.ndarray:
        """(ix, iy) of the nodes reached but not yet taken once `step` visits are done."""
        step = max(0, min(step, self.steps))
        later = np.arange(step, self.steps)
        reached_later = later[self.parents[later] < step]  # the first visit's parent is -1: there from the outset
        pending = self.seen_at < step
        return np.vstack([self.visits[reached_later], self.seen[pending]]).reshape(-1, 2)

    def to_json(self) -> dict[str, Any]:
        """The `dapf plan --json --trace` form (documented in README.md, "Descent traces")."""
        def node(ij):
            return None if ij is None else [int(ij[0]), int(ij[1])]

        return {
            "from": self.source,
            "grid": {"origin": list(self.origin), "spacing": list(self.spacing), "shape": list(self.shape)},
            "steps": self.steps,
            "reached": self.reached,
            "visits": self.visits.tolist(),
            "parents": self.parents.tolist(),
            "seen": self.seen.tolist(),
            "seen_at": self.seen_at.tolist(),
            "escapes": [
                {"at": list(self.point(e.at)), "at_node": node(e.at), "basin_potential": e.basin_potential,
                 "step": e.step,
                 "spill_at": None if e.spill_at is None else list(self.point(e.spill_at)), "spill_node": node(e.spill_at),
                 "spill_potential": e.spill_potential, "spill_step": e.spill_step}
                for e in self.escapes
            ],
        }
