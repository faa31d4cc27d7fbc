"""dapf_core: DAPF path planning, its pruning and tightening, and the exact visibility graph.

The public API, imported on first use so that `import dapf_core` stays cheap::

    import dapf_core
    plans = dapf_core.plan(dapf_core.load_scenario("u_trap.json"))
    print(plans.tight.length, plans.vg.length)

`plan(scenario, params=None, *, pruning="tight", time_limit=None, cache=None) -> Plans` runs
every registered planner (`PLANNERS`); `Plans` maps each name to a `PlanResult` (found, path,
length, seconds, stats, reason) and carries the `Field` DAPF descended and, with `trace=True`,
each descent's `DescentTrace`. Scenarios are loaded, parsed and saved as JSON, edited by pure
functions (`translate_obstacle`, `add_square`, ...), or drawn from seeded families
(`family_scene`, `random_scenario`); invalid input raises `ScenarioError` (source, field,
problem) and invalid parameters `ParameterError` (field, problem). The building blocks are
public too: `build_free_space` -> `FreeSpace` (the exact free space and its segment test),
`VisibilityGraph`, `compute_field`. The sub-packages follow the data flow: scenarios ->
geometry -> field -> descent -> paths, with visibility beside them, run/ on top and
experiment/ (the paper's benchmark) over that; `reference/` holds the textbook versions.
"""

from __future__ import annotations

from importlib import import_module
from typing import TYPE_CHECKING, Any

__version__ = "0.2.0"

_MODULES = {
    "run.plan": ("plan", "Plans", "PlanCache"),
    "run.planners": ("PLANNERS", "PLANNER_NAMES", "ON_REQUEST", "Planner", "PlanContext", "RunOutput", "register", "all_names",
                     "planners_problem", "available_planners"),
    "sampling.options": ("SamplingOptions",),
    "run.compiled": ("prepare_compiled",),
    "result": ("PlanResult", "found_path", "not_found"),
    "budget": ("Budget", "TimeLimitReached"),
    "scenarios.params": ("FieldParams", "FieldPreset", "Pruning", "ParameterError", "FIELD_PRESETS", "PRUNING_OPTIONS",
                         "check_pruning", "check_parameter"),
    "scenarios.errors": ("ScenarioError",),
    "scenarios.jsonfile": ("strict_json",),
    "scenarios.scenario": ("Scenario", "load_scenario", "parse_scenario", "save_scenario", "dump_scenario",
                           "scenario_from_dict", "scenario_to_dict", "with_robot_radius"),
    "scenarios.edit": ("translate_obstacle", "remove_obstacle", "clear_obstacles", "add_square", "default_square_side",
                       "free_spot"),
    "scenarios.shapes": ("MITRE_LIMIT", "add_ring", "default_wall_thickness", "delete_vertex", "duplicate_obstacle",
                         "insert_vertex", "move_vertex", "polygon_ring", "rectangle_ring", "replace_ring",
                         "ring_centroid", "rotated_ring", "scaled_ring", "snap_point", "transform_obstacle", "wall_ring"),
    "scenarios.random": ("random_scenario", "placement_problem"),
    "scenarios.families": ("FAMILIES", "Family", "family_scene"),
    "scenarios.bundled": ("bundled_scenarios", "bundled_scenario", "DEFAULT_SCENARIO"),
    "geometry.freespace": ("FreeSpace", "build_free_space"),
    "field.potential": ("Field", "compute_field"),
    "descent.trace": ("DescentTrace", "Escape"),
    "visibility.graph": ("VisibilityGraph", "GraphLayer"),
    "experiment.bench": ("run_bench",),
    "experiment.runs": ("CSV_NAME", "REPORT_NAME"),
    "experiment.scenbench": ("run_scen_bench", "SCEN_CSV_NAME", "SCEN_REPORT_NAME"),
    "maps.load": ("MapOptions", "SCEN_SUFFIX", "is_map_file", "load_map", "map_scenario", "scen_scenarios"),
    "maps.grid": ("MapError", "OccupancyGrid", "grid_scenario"),
    "maps.upload": ("UPLOAD_SUFFIXES", "default_endpoints", "is_map_upload", "upload_grid", "upload_scenario"),
}
_EXPORTS = {name: module for module, names in _MODULES.items() for name in names}
_RENAMED = {"prepare_compiled": "prepare", "available_planners": "available", "SCEN_CSV_NAME": "CSV_NAME",
            "SCEN_REPORT_NAME": "REPORT_NAME"}  # public name -> the module's own name
__all__ = [  # the public names: every key of _EXPORTS and the version (tests/test_plan.py checks)
    "Budget", "CSV_NAME", "DEFAULT_SCENARIO", "DescentTrace", "Escape", "FAMILIES", "FIELD_PRESETS", "Family",
    "Field", "FieldParams", "FieldPreset", "FreeSpace", "GraphLayer", "MITRE_LIMIT", "MapError", "MapOptions",
    "ON_REQUEST", "OccupancyGrid", "PLANNERS", "PLANNER_NAMES", "PRUNING_OPTIONS", "ParameterError", "PlanCache",
    "PlanContext", "PlanResult", "Planner", "Plans", "Pruning", "REPORT_NAME", "RunOutput", "SCEN_CSV_NAME",
    "SCEN_REPORT_NAME", "SCEN_SUFFIX", "SamplingOptions", "Scenario", "ScenarioError", "TimeLimitReached",
    "UPLOAD_SUFFIXES", "VisibilityGraph", "__version__", "add_ring", "add_square", "all_names", "available_planners",
    "build_free_space", "bundled_scenario", "bundled_scenarios", "check_parameter", "check_pruning",
    "clear_obstacles", "compute_field", "default_endpoints", "default_square_side", "default_wall_thickness", "delete_vertex",
    "dump_scenario", "duplicate_obstacle", "family_scene", "found_path", "free_spot", "grid_scenario",
    "insert_vertex", "is_map_file", "is_map_upload", "load_map", "load_scenario", "map_scenario", "move_vertex", "not_found",
    "parse_scenario", "placement_problem", "plan", "planners_problem", "polygon_ring", "prepare_compiled",
    "random_scenario", "rectangle_ring", "register", "remove_obstacle", "replace_ring", "ring_centroid",
    "rotated_ring", "run_bench", "run_scen_bench", "save_scenario", "scaled_ring", "scen_scenarios",
    "scenario_from_dict", "scenario_to_dict", "snap_point", "strict_json", "transform_obstacle",
    "translate_obstacle", "upload_grid", "upload_scenario", "wall_ring", "with_robot_radius",
]

if TYPE_CHECKING:
    from .budget import Budget, TimeLimitReached
    from .descent.trace import DescentTrace, Escape
    from .experiment.bench import run_bench
    from .experiment.runs import CSV_NAME, REPORT_NAME
    from .experiment.scenbench import CSV_NAME as SCEN_CSV_NAME, REPORT_NAME as SCEN_REPORT_NAME, run_scen_bench
    from .field.potential import Field, compute_field
    from .geometry.freespace import FreeSpace, build_free_space
    from .maps.grid import MapError, OccupancyGrid, grid_scenario
    from .maps.load import SCEN_SUFFIX, MapOptions, is_map_file, load_map, map_scenario, scen_scenarios
    from .maps.upload import UPLOAD_SUFFIXES, default_endpoints, is_map_upload, upload_grid, upload_scenario
    from .result import PlanResult, found_path, not_found
    from .run.compiled import prepare as prepare_compiled
    from .run.plan import PlanCache, Plans, plan
    from .run.planners import (
        ON_REQUEST,
        PLANNER_NAMES,
        PLANNERS,
        PlanContext,
        Planner,
        RunOutput,
        all_names,
        available as available_planners,
        planners_problem,
        register,
    )
    from .sampling.options import SamplingOptions
    from .scenarios.bundled import DEFAULT_SCENARIO, bundled_scenario, bundled_scenarios
    from .scenarios.edit import add_square, clear_obstacles, default_square_side, free_spot, remove_obstacle, translate_obstacle
    from .scenarios.errors import ScenarioError
    from .scenarios.families import FAMILIES, Family, family_scene
    from .scenarios.jsonfile import strict_json
    from .scenarios.params import (
        FIELD_PRESETS,
        PRUNING_OPTIONS,
        FieldParams,
        FieldPreset,
        ParameterError,
        Pruning,
        check_parameter,
        check_pruning,
    )
    from .scenarios.random import placement_problem, random_scenario
    from .scenarios.scenario import (
        Scenario,
        dump_scenario,
        load_scenario,
        parse_scenario,
        save_scenario,
        scenario_from_dict,
        scenario_to_dict,
        with_robot_radius,
    )
    from .scenarios.shapes import (
        MITRE_LIMIT,
        add_ring,
        default_wall_thickness,
        delete_vertex,
        duplicate_obstacle,
        insert_vertex,
        move_vertex,
        polygon_ring,
        rectangle_ring,
        replace_ring,
        ring_centroid,
        rotated_ring,
        scaled_ring,
        snap_point,
        transform_obstacle,
        wall_ring,
    )
    from .visibility.graph import GraphLayer, VisibilityGraph


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'dapf_core' has no attribute {name!r}")
    value = getattr(import_module(f".{module}", __name__), _RENAMED.get(name, name))
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return __all__
