"""PlanResult: the one result type every planner returns, so app, CLI and bench treat them alike."""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any

import numpy as np

from .geometry.predicates import polyline_length

if TYPE_CHECKING:
    from .descent.trace import DescentTrace


@dataclass(frozen=True, eq=False)
class PlanResult:
    """A planner's answer: `path` is (k, 2) from the exact start to the exact goal when found.

    `seconds` is this planner's own wall time; `stats` holds planner-specific figures
    (local minima, grid size, parameters used); `reason` says why nothing was found; `traces`
    DAPF's descents step by step, when a trace was asked for.
    """

    found: bool
    path: np.ndarray
    seconds: float
    stats: dict[str, Any] = field(default_factory=dict)
    reason: str = ""
    traces: tuple[DescentTrace, ...] = ()  # DAPF's descents, recorded when asked (trace.py)

    @property
    def length(self) -> float | None:
        return polyline_length(self.path) if self.found else None

    def with_seconds(self, seconds: float) -> PlanResult:
        return replace(self, seconds=seconds)

    def plus_seconds(self, extra: float) -> PlanResult:
        return replace(self, seconds=self.seconds + extra)

    def to_json(self) -> dict[str, Any]:
        """The public JSON form (`dapf plan --json`): found, length, seconds, path, then stats."""
        doc: dict[str, Any] = {
            "found": self.found,
            "length": self.length,
            "seconds": round(self.seconds, 6),
            "path": self.path.tolist() if self.found else [],
        }
        doc.update(self.stats)
        for trace in self.traces:
            doc["trace" if trace.source == "start" else "trace_from_goal"] = trace.to_json()
        if not self.found and self.reason:
            doc["reason"] = self.reason
        return doc


def not_found(reason: str, seconds: float = 0.0, **stats: Any) -> PlanResult:
    return PlanResult(False, np.zeros((0, 2)), seconds, dict(stats), reason)


def found_path(path: np.ndarray, seconds: float, **stats: Any) -> PlanResult:
    return PlanResult(True, np.asarray(path, dtype=float).reshape(-1, 2), seconds, dict(stats))
