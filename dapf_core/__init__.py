"""dapf_core: DAPF path planning, its pruning and tightening, and the exact visibility graph.

The public API, imported on first use so that `import dapf_core` stays cheap::

    import dapf_core
    plans = dapf_core.plan(dapf_core.load_scenario("u_trap.json"))
    print(plans.tight.length, plans.vg.length)

`plan(scenario, params=None, *, pruning="tight", time_limit=None, cache=None) -> Plans` runs
every registered planner (`PLANNERS`); `Plans` maps each name to a `PlanResult` (found, path,
length, seconds, stats, reason). Scenarios are loaded, parsed and saved as JSON, or generated
in the paper's setting with `random_scenario`; invalid input raises `ScenarioError` (source,
field, problem) and invalid parameters `ParameterError` (field, problem).
"""

from __future__ import annotations

from importlib import import_module
from typing import TYPE_CHECKING, Any

__version__ = "0.2.0"

_EXPORTS = {
    "plan": "run.plan", "Plans": "run.plan", "PlanCache": "run.plan",
    "PlanResult": "result",
    "FieldParams": "scenarios.params", "FieldPreset": "scenarios.params", "Pruning": "scenarios.params",
    "ParameterError": "scenarios.params",
    "FIELD_PRESETS": "scenarios.params", "PRUNING_OPTIONS": "scenarios.params",
    "Scenario": "scenarios.scenario", "ScenarioError": "scenarios.scenario", "load_scenario": "scenarios.scenario",
    "parse_scenario": "scenarios.scenario", "save_scenario": "scenarios.scenario", "dump_scenario": "scenarios.scenario",
    "random_scenario": "scenarios.random",
    "PLANNERS": "run.planners", "Planner": "run.planners",
    "bundled_scenarios": "scenarios.bundled", "bundled_scenario": "scenarios.bundled",
}
__all__ = [
    "FIELD_PRESETS", "PLANNERS", "PRUNING_OPTIONS", "FieldParams", "FieldPreset", "ParameterError", "PlanCache",
    "PlanResult", "Planner", "Plans", "Pruning", "Scenario", "ScenarioError", "__version__", "bundled_scenario",
    "bundled_scenarios", "dump_scenario", "load_scenario", "parse_scenario", "plan", "random_scenario", "save_scenario",
]

if TYPE_CHECKING:
    from .result import PlanResult
    from .run.plan import PlanCache, Plans, plan
    from .run.planners import PLANNERS, Planner
    from .scenarios.bundled import bundled_scenario, bundled_scenarios
    from .scenarios.params import FIELD_PRESETS, PRUNING_OPTIONS, FieldParams, FieldPreset, ParameterError, Pruning
    from .scenarios.random import random_scenario
    from .scenarios.scenario import Scenario, ScenarioError, dump_scenario, load_scenario, parse_scenario, save_scenario


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'dapf_core' has no attribute {name!r}")
    value = getattr(import_module(f".{module}", __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(__all__)
