"""Scenario: bounds, start, goal and polygon obstacles; strict JSON load, validate and save.

Every way a scenario enters the system (CLI file, browser upload, GUI edit) goes through
`scenario_from_dict`, which either returns a valid `Scenario` or raises one `ScenarioError`
whose one-line message names the source, the field and the problem.
"""

from __future__ import annotations

import json
import math
import os
import threading
from collections import OrderedDict
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import shapely
from shapely.geometry import Point, Polygon, box

from ..geometry import hints
from ..geometry.configuration import radius_problem
from .errors import ScenarioError, fail
from .jsonfile import MAX_FILE_BYTES, strict_json
from .params import ParameterError, check_parameter

Vec = tuple[float, float]
Ring = tuple[Vec, ...]

#: Documented input limits (README "Limits"): beyond them a scenario is refused, not planned.
MAX_OBSTACLES = 2_000
MAX_VERTICES = 20_000
MAX_ABS_COORD = 1e9
MAX_NAME_LENGTH = 200

_REQUIRED = ("bounds", "start", "goal", "obstacles")
_OPTIONAL = ("name", "description", "params")




@dataclass(frozen=True)
class Scenario:
    """A planning problem: the robot goes from `start` to `goal` inside `bounds` (a point, or
    a disc of `params["robot_radius"]`, which must fit at start and goal).

    `bounds` is (xmin, ymin, xmax, ymax); each obstacle is a simple polygon's vertex ring,
    not closed, either orientation, kept exactly as given so saving round-trips.
    """

    name: str
    bounds: tuple[float, float, float, float]
    start: Vec
    goal: Vec
    obstacles: tuple[Ring, ...] = ()
    description: str = ""
    params: Mapping[str, Any] = field(default_factory=dict)

    @property
    def width(self) -> float:
        return self.bounds[2] - self.bounds[0]

    @property
    def height(self) -> float:
        return self.bounds[3] - self.bounds[1]

    def with_endpoint(self, which: str, xy, source: str = "edit") -> Scenario:
        """A copy with start or goal moved, checked as the loader checks it (raises ScenarioError).

        The obstacles are not re-validated (they have not changed), so a drag stays cheap.
        """
        if which not in ("start", "goal"):
            raise ValueError(f"which: expected 'start' or 'goal', got {which!r}")
        if not isinstance(xy, (list, tuple)) or len(xy) != 2:
            raise fail(source, which, f"expected [x, y], got {_describe(xy)}")
        point = (_number(xy[0], source, f"{which}[0]"), _number(xy[1], source, f"{which}[1]"))
        b = self.bounds
        if not (b[0] <= point[0] <= b[2] and b[1] <= point[1] <= b[3]):
            raise fail(source, which, f"({point[0]:g}, {point[1]:g}) lies outside the bounds {list(b)}")
        _check_endpoints_not_inside(self.obstacles, point, point, source, labels=(which,), bounds=self.bounds)
        _check_radius(self.params, self.bounds, self.obstacles, {which: point}, source)
        return replace(self, start=point) if which == "start" else replace(self, goal=point)

    def with_changes(self, **changes: Any) -> Scenario:
        """A copy with some fields replaced, re-validated (raises ScenarioError)."""
        return scenario_from_dict(scenario_to_dict(replace(self, **changes)), source="edit")


def with_robot_radius(scenario: Scenario, radius: float | None, source: str = "edit") -> Scenario:
    """`scenario` with params.robot_radius set (None or the same radius: `scenario` itself),
    re-validated: a radius that does not fit, or a start or goal closer than it to an obstacle
    or the bounds, raises ScenarioError."""
    if radius is None or radius == scenario.params.get("robot_radius", 0.0):
        return scenario  # 0 and no radius are the same point robot: the params stay as they were
    params = {**scenario.params, "robot_radius": radius}
    return scenario_from_dict(scenario_to_dict(replace(scenario, params=params)), source=source)




def _number(value: Any, source: str, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise fail(source, where, f"expected a number, got {_describe(value)}")
    try:
        number = float(value)
    except OverflowError:
        raise fail(source, where, "number is too large") from None
    if not math.isfinite(number):
        raise fail(source, where, f"must be finite, got {value!r}")
    if abs(number) > MAX_ABS_COORD:
        raise fail(source, where, f"magnitude {number:g} exceeds the limit {MAX_ABS_COORD:g}")
    return number


def _describe(value: Any) -> str:
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, str):
        return "a string"
    if isinstance(value, (list, tuple)):
        return f"a list of {len(value)}"
    if isinstance(value, dict):
        return "an object"
    return type(value).__name__


def _point(value: Any, source: str, where: str) -> Vec:
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise fail(source, where, f"expected [x, y], got {_describe(value)}")
    return (_number(value[0], source, f"{where}[0]"), _number(value[1], source, f"{where}[1]"))


def _ring(value: Any, source: str, where: str) -> Ring:
    if not isinstance(value, (list, tuple)):
        raise fail(source, where, f"expected a list of [x, y] vertices, got {_describe(value)}")
    ring = tuple(_point(v, source, f"{where}[{k}]") for k, v in enumerate(value))
    distinct = set(ring)
    if len(distinct) < 3:
        raise fail(source, where, f"a polygon needs at least 3 distinct vertices, got {len(distinct)}")
    polygon = Polygon(ring)
    if not polygon.is_valid:
        reason = shapely.is_valid_reason(polygon)
        if polygon.convex_hull.area == 0.0:
            raise fail(source, where, "polygon has zero area (its vertices are collinear)")
        raise fail(source, where, f"polygon is not simple ({reason})")
    return ring


def _params(value: Any, source: str) -> dict[str, Any]:
    if not isinstance(value, dict):
        raise fail(source, "params", f"expected an object, got {_describe(value)}")
    out: dict[str, Any] = {}
    for key, item in value.items():
        try:
            checked = check_parameter(key, item)
        except ParameterError as exc:
            raise fail(source, f"params.{key}", exc.problem) from None
        if checked is not None:
            out[key] = checked
    return out


def scenario_from_dict(doc: Any, source: str = "scenario") -> Scenario:
    """Validate a decoded JSON document and build a Scenario, or raise ScenarioError."""
    if not isinstance(doc, dict):
        raise fail(source, "document", f"expected a JSON object, got {_describe(doc)}")
    for key in _REQUIRED:
        if key not in doc:
            raise fail(source, key, "missing required field")
    for key in doc:
        if key not in _REQUIRED and key not in _OPTIONAL:
            raise fail(source, str(key), f"unknown field (known: {', '.join(_REQUIRED + _OPTIONAL)})")

    name = doc.get("name", Path(source).stem if source.endswith(".json") else "scenario")
    if not isinstance(name, str):
        raise fail(source, "name", f"expected a string, got {_describe(name)}")
    if len(name) > MAX_NAME_LENGTH:
        raise fail(source, "name", f"longer than {MAX_NAME_LENGTH} characters")
    description = doc.get("description", "")
    if not isinstance(description, str):
        raise fail(source, "description", f"expected a string, got {_describe(description)}")

    raw_bounds = doc["bounds"]
    if not isinstance(raw_bounds, (list, tuple)) or len(raw_bounds) != 4:
        raise fail(source, "bounds", f"expected [xmin, ymin, xmax, ymax], got {_describe(raw_bounds)}")
    bounds = tuple(_number(v, source, f"bounds[{k}]") for k, v in enumerate(raw_bounds))
    width, height = bounds[2] - bounds[0], bounds[3] - bounds[1]
    if not (width > 0 and height > 0):
        raise fail(source, "bounds", f"size must be positive, got {width:g} x {height:g}")

    raw_obstacles = doc["obstacles"]
    if not isinstance(raw_obstacles, (list, tuple)):
        raise fail(source, "obstacles", f"expected a list of polygons, got {_describe(raw_obstacles)}")
    if len(raw_obstacles) > MAX_OBSTACLES:
        raise fail(source, "obstacles", f"{len(raw_obstacles)} obstacles exceed the limit {MAX_OBSTACLES}")
    total = sum(len(o) for o in raw_obstacles if isinstance(o, (list, tuple)))
    if total > MAX_VERTICES:
        raise fail(source, "obstacles", f"{total} vertices exceed the limit {MAX_VERTICES}")
    obstacles = tuple(_ring(o, source, f"obstacles[{k}]") for k, o in enumerate(raw_obstacles))

    start = _point(doc["start"], source, "start")
    goal = _point(doc["goal"], source, "goal")
    for label, pt in (("start", start), ("goal", goal)):
        if not (bounds[0] <= pt[0] <= bounds[2] and bounds[1] <= pt[1] <= bounds[3]):
            raise fail(source, label, f"({pt[0]:g}, {pt[1]:g}) lies outside the bounds {list(bounds)}")
    _check_endpoints_not_inside(obstacles, start, goal, source, bounds=bounds)

    params = _params(doc.get("params", {}), source)
    _check_radius(params, bounds, obstacles, {"start": start, "goal": goal}, source)  # type: ignore[arg-type]
    return Scenario(name, bounds, start, goal, obstacles, description, params)  # type: ignore[arg-type]


def _check_radius(params: Mapping[str, Any], bounds, obstacles, endpoints: dict[str, Vec], source: str) -> None:
    """A disc robot (`params` robot_radius) must fit the bounds and stand at start and goal."""
    radius = params.get("robot_radius")
    problem = radius_problem(bounds, obstacles, endpoints, float(radius)) if radius else None
    if problem is not None:
        raise fail(source, "params.robot_radius" if problem[0] == "robot_radius" else problem[0], problem[1])


class _Obstacles:
    """An obstacle set's prepared union and free region (for the endpoint checks), and on demand
    its polygons in an STR tree (to name the obstacle a refused point lies in)."""

    def __init__(self, obstacles: tuple[Ring, ...], bounds: tuple[float, ...] | None):
        self.obstacles = obstacles
        self.bounds = bounds
        # A grid map brings its exact union and region, built from its cells (geometry/hints.py):
        # GEOS merging its thousands of cell polygons would take seconds to minutes.
        hinted = hints.lookup(obstacles, bounds) if bounds is not None else None
        self.union = hinted[0] if hinted is not None else shapely.unary_union([Polygon(o) for o in obstacles])
        shapely.prepare(self.union)
        self._region = hinted[1] if hinted is not None else None
        self._tree: shapely.STRtree | None = None

    def inside(self, point: Point) -> list[int]:
        """The obstacles whose interior holds `point`."""
        if self._tree is None:
            self._tree = shapely.STRtree([Polygon(o) for o in self.obstacles])
        return sorted(int(k) for k in self._tree.query(point, predicate="within"))

    def region(self, bounds: tuple[float, ...]):
        """The bounds minus the obstacles (what the planners call free), prepared."""
        if self._region is None or tuple(bounds) != self.bounds:
            self._region, self.bounds = box(*bounds).difference(self.union), tuple(bounds)
        shapely.prepare(self._region)
        return self._region


_GEOMETRY_LIMIT = 16
_geometry: OrderedDict[int, _Obstacles] = OrderedDict()
_geometry_lock = threading.Lock()


def _obstacle_geometry(obstacles: tuple[Ring, ...], bounds: tuple[float, ...] | None = None) -> _Obstacles:
    """The geometry of the last few obstacle sets, found by the tuple's identity (a drag keeps the
    tuple; a map's tens of thousands of vertices are never hashed), else by equality."""
    with _geometry_lock:
        entry = _geometry.get(id(obstacles))
        if entry is not None and entry.obstacles is obstacles:
            _geometry.move_to_end(id(obstacles))
            return entry
        entry = next((e for e in _geometry.values() if len(e.obstacles) == len(obstacles) and e.obstacles == obstacles),
                     None)
    if entry is None:
        entry = _Obstacles(obstacles, tuple(bounds) if bounds is not None else None)
    with _geometry_lock:
        _geometry[id(obstacles)] = entry
        _geometry.move_to_end(id(obstacles))
        while len(_geometry) > _GEOMETRY_LIMIT:
            _geometry.popitem(last=False)
    return entry


def _check_endpoints_not_inside(obstacles: tuple[Ring, ...], start: Vec, goal: Vec, source: str,
                                labels=("start", "goal"), bounds: tuple[float, ...] | None = None) -> None:
    """Start and goal may touch obstacle boundaries, never lie strictly inside one (or a seam),
    nor on the bounds where an obstacle lies flush along them (no free space around the point)."""
    if not obstacles:
        return
    geometry = _obstacle_geometry(obstacles, bounds)
    for label, pt in (("start", start), ("goal", goal)):
        if label not in labels:
            continue
        point = Point(pt)
        if geometry.union.contains(point):
            inside = geometry.inside(point)
            which = f"obstacle {inside[0]}" if inside else "the seam between touching obstacles"
            raise fail(source, label, f"({pt[0]:g}, {pt[1]:g}) lies inside {which}")
        if bounds is None or not (pt[0] in (bounds[0], bounds[2]) or pt[1] in (bounds[1], bounds[3])):
            continue
        if geometry.union.intersects(point) and not geometry.region(tuple(bounds)).covers(point):
            raise fail(source, label, f"({pt[0]:g}, {pt[1]:g}) lies on the bounds under an obstacle flush with them"
                                       " (no free space around it)")


def scenario_to_dict(scenario: Scenario) -> dict[str, Any]:
    """The JSON document of a scenario; optional keys are written only when set."""
    doc: dict[str, Any] = {"name": scenario.name}
    if scenario.description:
        doc["description"] = scenario.description
    doc["bounds"] = list(scenario.bounds)
    doc["start"] = list(scenario.start)
    doc["goal"] = list(scenario.goal)
    doc["obstacles"] = [[list(v) for v in ring] for ring in scenario.obstacles]
    if scenario.params:
        doc["params"] = dict(scenario.params)
    return doc


def parse_scenario(text: str | bytes, source: str = "scenario") -> Scenario:
    """Parse JSON text strictly (no NaN/Infinity, no duplicate keys) into a Scenario."""
    doc = strict_json(text, source)
    try:
        return scenario_from_dict(doc, source)
    except RecursionError:
        raise fail(source, "file", "JSON nested too deeply") from None




def load_scenario(path: str | os.PathLike[str]) -> Scenario:
    """Read and validate a scenario file; every failure is a one-line ScenarioError."""
    source = str(path)
    try:
        size = os.path.getsize(path)
        if size > MAX_FILE_BYTES:
            raise fail(source, "file", f"{size} bytes exceed the limit {MAX_FILE_BYTES}")
        with open(path, "rb") as handle:
            data = handle.read()
    except ScenarioError:
        raise
    except OSError as exc:
        raise fail(source, "file", exc.strerror or str(exc)) from None
    return parse_scenario(data, source)


def dump_scenario(scenario: Scenario) -> str:
    """The scenario as JSON text (the same format `load_scenario` reads)."""
    return json.dumps(scenario_to_dict(scenario), indent=1)


def save_scenario(scenario: Scenario, path: str | os.PathLike[str]) -> None:
    """Write the scenario as JSON; loading the file gives an equal Scenario."""
    Path(path).write_text(dump_scenario(scenario) + "\n", encoding="utf-8")
