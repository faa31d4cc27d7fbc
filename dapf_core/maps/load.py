"""Open any supported map file by its suffix, and the queries of a Moving AI `.scen` file.

`.map` (Moving AI), `.yaml`/`.yml` (ROS map_server), `.pgm`/`.png` (a plain image: dark cells
occupied). Each gives an OccupancyGrid; `map_scenario` adds start and goal and polygonises it.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, replace
from pathlib import Path

from ..scenarios.scenario import Scenario
from .grid import MapError, MapGeometry, OccupancyGrid, grid_scenario, map_geometry
from .image import read_image
from .movingai import Query, check_query, find_map, read_map, read_scen
from .ros import read_ros_map

MAP_SUFFIXES = (".map", ".yaml", ".yml", ".pgm", ".png")
SCEN_SUFFIX = ".scen"


@dataclass(frozen=True)
class MapOptions:
    """How a map is read: image `threshold` and `resolution`, ROS `unknown` cells ("occupied" or
    "free"), and `corner_cutting` (False seals corners where occupied cells meet diagonally)."""

    threshold: float = 0.5
    resolution: float = 1.0
    unknown: str = "occupied"
    corner_cutting: bool = True


def is_map_file(path) -> bool:
    return Path(path).suffix.lower() in MAP_SUFFIXES + (SCEN_SUFFIX,)


def read_grid(path, options: MapOptions = MapOptions()) -> OccupancyGrid:
    """The OccupancyGrid of a map file, by its suffix (a one-line MapError otherwise)."""
    suffix = Path(path).suffix.lower()
    if suffix == ".map":
        return read_map(path)
    if suffix in (".yaml", ".yml"):
        return read_ros_map(path, options.unknown)
    if suffix in (".pgm", ".png"):
        return read_image(path, options.threshold, options.resolution)
    raise MapError(str(path), f"not a map file (known: {', '.join(MAP_SUFFIXES)})")


def load_map(path, options: MapOptions = MapOptions()) -> MapGeometry:
    """Read and polygonise a map file."""
    return map_geometry(read_grid(path, options), str(path), options.corner_cutting)


def map_scenario(path, start, goal, options: MapOptions = MapOptions()) -> Scenario:
    """The Scenario of a map file with start and goal in its world units."""
    return grid_scenario(load_map(path, options), start, goal, str(path))


def scen_scenarios(path, maps_dir=None, options: MapOptions = MapOptions()) -> Iterator[tuple[Query, Scenario]]:
    """Every query of a `.scen` file with its Scenario; each map is read and polygonised once.
    All queries are checked against their maps before the first is yielded."""
    source = str(path)
    queries = read_scen(path)
    geometries: dict[str, MapGeometry] = {}
    for number, query in enumerate(queries, 1):
        if query.map not in geometries:
            map_path = find_map(path, query.map, maps_dir)
            geometries[query.map] = load_map(map_path, options)
        check_query(query, geometries[query.map].grid, source, number)
    base: dict[str, Scenario] = {}
    for number, query in enumerate(queries, 1):
        geometry = geometries[query.map]
        start, goal = query.endpoints()
        if query.map not in base:
            base[query.map] = grid_scenario(geometry, start, goal, source)
        scenario = replace(base[query.map], start=start, goal=goal, name=f"{geometry.grid.name} #{number}")
        yield query, scenario
