"""Planner parameters: their one home, types, defaults, limits and the one validator.

The scenario loader (a file's "params"), the CLI options and the app's panel all check values
with `check_parameter`, so a value is accepted or refused with the same words everywhere.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, fields
from typing import Any, Literal, cast, get_args

FieldPreset = Literal["short", "paper"]
Pruning = Literal["tight", "pruned", "none"]  # prune then tighten, the paper's pruning only, neither

FIELD_PRESETS: tuple[FieldPreset, ...] = get_args(FieldPreset)
PRUNING_OPTIONS: tuple[Pruning, ...] = get_args(Pruning)
DEFAULT_MAX_CELLS = 1_000_000

#: Each parameter a file, the CLI or the panel may set: its JSON types.
PARAM_TYPES: dict[str, tuple[type, ...]] = {
    "field": (str,),
    "dh": (int, float),
    "p": (int,),
    "k_g": (int, float),
    "k_o": (int, float),
    "k_r": (int, float),
    "cutoff_cells": (int, float),
    "max_cells": (int,),
    "descents": (int,),
    "robot_radius": (int, float),
}
#: Upper limits: beyond them a grid, a perimeter sampling or a kernel would need gigabytes or hours.
PARAM_LIMITS: dict[str, float] = {"p": 2000, "max_cells": 4_000_000, "cutoff_cells": 50}
#: Lower limits above zero: a repulsion cut off before one cell reaches no neighbour.
PARAM_MINIMUMS: dict[str, float] = {"cutoff_cells": 1.0}


class ParameterError(ValueError):
    """A planner parameter is refused: `field` names it, `problem` says why (one line)."""

    def __init__(self, field: str, problem: str) -> None:
        super().__init__(field, problem)
        self.field = field
        self.problem = problem

    def __str__(self) -> str:
        return f"{self.field}: {self.problem}"


def _type_names(types: tuple[type, ...]) -> str:
    return " or ".join("number" if t is float else "integer" if t is int else "string" for t in types)


def check_parameter(key: str, value: Any) -> Any:
    """`value` if parameter `key` accepts it (None means "by the paper's rule"); else ParameterError."""
    if key not in PARAM_TYPES:
        raise ParameterError(key, f"unknown parameter (known: {', '.join(PARAM_TYPES)})")
    if value is None:
        return None
    types = PARAM_TYPES[key]
    if isinstance(value, bool) or not isinstance(value, types):
        got = "a boolean" if isinstance(value, bool) else "a string" if isinstance(value, str) else type(value).__name__
        raise ParameterError(key, f"expected {_type_names(types)}, got {got}")
    if key == "field":
        if value not in FIELD_PRESETS:
            raise ParameterError(key, f"unknown field preset {value!r} (known: {', '.join(FIELD_PRESETS)})")
        return value
    if key == "robot_radius":  # 0 is the point robot; the scene's own limit is checked with the scene
        return _radius(value)
    if key == "descents":
        if value not in (1, 2):
            raise ParameterError(key, f"must be 1 (from the start) or 2 (from both ends), got {value!r}")
        return value
    try:
        number = float(cast(float, value))
    except OverflowError:
        raise ParameterError(key, "number is too large") from None
    if not math.isfinite(number) or number <= 0:
        raise ParameterError(key, f"must be a positive finite number, got {value!r}")
    if key in PARAM_MINIMUMS and number < PARAM_MINIMUMS[key]:
        raise ParameterError(key, f"{value!r} is below the minimum {PARAM_MINIMUMS[key]:g}")
    if key in PARAM_LIMITS and number > PARAM_LIMITS[key]:
        raise ParameterError(key, f"{value!r} exceeds the limit {PARAM_LIMITS[key]:g}")
    return value


def _radius(value: Any) -> Any:
    try:
        number = float(value)
    except OverflowError:
        raise ParameterError("robot_radius", "number is too large") from None
    if not math.isfinite(number) or number < 0:
        raise ParameterError("robot_radius", f"must be a finite number of 0 or more, got {value!r}")
    return value


def check_pruning(value: Any) -> Pruning:
    """`value` if it names a pruning option, else ParameterError."""
    if value not in PRUNING_OPTIONS:
        raise ParameterError("pruning", f"unknown option {value!r} (known: {', '.join(PRUNING_OPTIONS)})")
    return value  # type: ignore[no-any-return]


@dataclass(frozen=True)
class FieldParams:
    """Planner parameters; None means "from the paper's rule". Every value is checked on creation.

    `field` chooses the preset; `dh` the grid spacing; `p` the perimeter points per obstacle
    (eq. 6 for squares: 4 p_side - 4); `k_g`, `k_o`, `k_r` the gains (eqs. 7-9); `cutoff_cells`
    the short field's repulsion range; `max_cells` the grid's node cap; `descents` 1 (from the
    start, the paper) or 2 (also from the goal; the default of the short preset);
    `robot_radius` the disc robot's radius (0: a point), every planner keeping that clearance.
    """

    field: FieldPreset = "short"
    dh: float | None = None
    p: int | None = None
    k_g: float | None = None
    k_o: float | None = None
    k_r: float | None = None
    cutoff_cells: float = 3.0
    max_cells: int = DEFAULT_MAX_CELLS
    descents: int | None = None
    robot_radius: float = 0.0

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if value is None and f.name in ("field", "cutoff_cells", "max_cells", "robot_radius"):
                raise ParameterError(f.name, "must be given")
            check_parameter(f.name, value)

    @property
    def descents_used(self) -> int:
        return self.descents if self.descents is not None else (2 if self.field == "short" else 1)

    @classmethod
    def from_values(cls, values: Mapping[str, Any], **overrides: Any) -> FieldParams:
        """Parameters from a scenario's "params" (or any mapping) with non-None `overrides` on top."""
        merged = {k: v for k, v in dict(values).items() if v is not None}
        merged.update({k: v for k, v in overrides.items() if v is not None})
        unknown = set(merged) - set(PARAM_TYPES)
        if unknown:
            raise ParameterError(sorted(unknown)[0], f"unknown parameter (known: {', '.join(PARAM_TYPES)})")
        return cls(**merged)

    @classmethod
    def from_scenario(cls, scenario: Any, **overrides: Any) -> FieldParams:
        """The scenario file's parameters with non-None `overrides` on top."""
        return cls.from_values(scenario.params, **overrides)
