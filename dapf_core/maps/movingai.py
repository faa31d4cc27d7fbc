"""Moving AI grid benchmarks (Sturtevant 2012): `.map` files and `.scen` query files.

Cell (x, y) of a map (x the column, y the row as in the file) covers [x, x+1] x [y, y+1] in
scene units; a query's start and goal are the centres of their cells, so a path's length
compares directly with the published optimum (8-connected, no corner cutting).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .grid import MapError, OccupancyGrid, check_size, read_bytes

PASSABLE = frozenset(".GS")
BLOCKED = frozenset("@OTW")
MAX_QUERIES = 100_000


def parse_map(data: bytes, source: str, name: str = "map") -> OccupancyGrid:
    """The grid of a `.map` file's bytes (row y of the file is grid row y)."""
    try:
        lines = data.decode("ascii").splitlines()
    except UnicodeDecodeError:
        raise MapError(source, "not a Moving AI map (not ASCII text)") from None
    header: dict[str, str] = {}
    k = 0
    while k < len(lines) and lines[k].strip() != "map":
        key, _, value = lines[k].strip().partition(" ")
        if key not in ("type", "height", "width"):
            raise MapError(source, f"line {k + 1}: expected 'type', 'height', 'width' or 'map', got {lines[k][:40]!r}")
        header[key] = value.strip()
        k += 1
    if k == len(lines):
        raise MapError(source, "not a Moving AI map (no 'map' line)")
    try:
        width, height = int(header["width"]), int(header["height"])
    except KeyError as missing:
        raise MapError(source, f"header has no {missing.args[0]!r} line") from None
    except ValueError:
        raise MapError(source, "header width and height must be integers") from None
    check_size(source, width, height)
    rows = lines[k + 1:k + 1 + height]
    if len(rows) < height:
        raise MapError(source, f"truncated map: header says {height} rows, the file has {len(rows)}")
    if any(line.strip() for line in lines[k + 1 + height:]):
        raise MapError(source, f"the file has more than the header's {height} rows")
    for y, row in enumerate(rows):
        if len(row) != width:
            raise MapError(source, f"row {y} (line {k + 2 + y}) has {len(row)} cells, the header says {width}")
    text = np.frombuffer("".join(rows).encode("ascii"), np.uint8).reshape(height, width)
    known = np.zeros(256, bool)
    known[[ord(c) for c in PASSABLE | BLOCKED]] = True
    bad = np.argwhere(~known[text])
    if len(bad):
        y, x = bad[0]
        raise MapError(source, f"cell ({x}, {y}) is {chr(text[y, x])!r}, not one of {''.join(sorted(PASSABLE | BLOCKED))}")
    blocked = np.zeros(256, bool)
    blocked[[ord(c) for c in BLOCKED]] = True
    return OccupancyGrid(blocked[text], 1.0, (0.0, 0.0), 0.0, name)


def read_map(path, source: str | None = None) -> OccupancyGrid:
    source = source or str(path)
    return parse_map(read_bytes(source, path), source, Path(path).stem)


def write_map(path, grid: OccupancyGrid) -> None:
    """Write a grid as a `.map` (blocked '@', passable '.') that `read_map` reads back."""
    rows = ["".join("@" if c else "." for c in row) for row in np.asarray(grid.occupied).tolist()]
    Path(path).write_text(f"type octile\nheight {grid.height}\nwidth {grid.width}\nmap\n" + "\n".join(rows) + "\n",
                          encoding="ascii")


@dataclass(frozen=True)
class Query:
    """One `.scen` row: its bucket, map file (as written), map size, start and goal cells and
    the published optimal 8-connected length."""

    bucket: int
    map: str
    width: int
    height: int
    start: tuple[int, int]
    goal: tuple[int, int]
    optimum: float

    def endpoints(self) -> tuple[tuple[float, float], tuple[float, float]]:
        """Start and goal in scene units: the centres of their cells."""
        return (self.start[0] + 0.5, self.start[1] + 0.5), (self.goal[0] + 0.5, self.goal[1] + 0.5)


def read_scen(path, source: str | None = None) -> list[Query]:
    """The queries of a `.scen` file (version 1 or the older header-less form)."""
    source = source or str(path)
    try:
        lines = read_bytes(source, path).decode("utf-8").splitlines()
    except UnicodeDecodeError:
        raise MapError(source, "not a Moving AI scenario (not UTF-8 text)") from None
    out: list[Query] = []
    for number, line in enumerate(lines, 1):
        if not line.strip() or (number == 1 and line.split()[0] == "version"):
            continue
        parts = line.split("\t") if "\t" in line else line.split()
        if len(parts) != 9:
            raise MapError(source, f"line {number}: expected 9 fields (bucket, map, width, height, start x, start y, "
                                   f"goal x, goal y, optimal length), got {len(parts)}")
        try:
            ints = [int(parts[0]), *(int(p) for p in parts[2:8])]
            optimum = float(parts[8])
        except ValueError:
            raise MapError(source, f"line {number}: a field is not a number") from None
        if not math.isfinite(optimum) or optimum < 0:
            raise MapError(source, f"line {number}: optimal length must be a non-negative number, got {parts[8]}")
        bucket, width, height, sx, sy, gx, gy = ints
        out.append(Query(bucket, parts[1].strip(), width, height, (sx, sy), (gx, gy), optimum))
        if len(out) > MAX_QUERIES:
            raise MapError(source, f"more than {MAX_QUERIES} queries")
    if not out:
        raise MapError(source, "no queries in the file")
    return out


def check_query(query: Query, grid: OccupancyGrid, source: str, number: int) -> None:
    """Refuse a query whose size disagrees with its map, or whose endpoints lie outside it or
    on a blocked cell (one line naming the query)."""
    if (query.width, query.height) != (grid.width, grid.height):
        raise MapError(source, f"query {number}: says its map is {query.width} x {query.height}, "
                               f"{query.map} is {grid.width} x {grid.height}")
    for label, (x, y) in (("start", query.start), ("goal", query.goal)):
        if not (0 <= x < grid.width and 0 <= y < grid.height):
            raise MapError(source, f"query {number}: {label} ({x}, {y}) lies outside its {grid.width} x {grid.height} map")
        if grid.occupied[y, x]:
            raise MapError(source, f"query {number}: {label} ({x}, {y}) is a blocked cell")


def write_scen(path, queries: list[Query]) -> None:
    """Write queries as a version 1 `.scen` that `read_scen` reads back."""
    rows = [f"{q.bucket}\t{q.map}\t{q.width}\t{q.height}\t{q.start[0]}\t{q.start[1]}\t{q.goal[0]}\t{q.goal[1]}\t"
            f"{q.optimum!r}" for q in queries]
    Path(path).write_text("version 1\n" + "\n".join(rows) + "\n", encoding="utf-8")


def find_map(scen_path, map_field: str, maps_dir=None) -> Path:
    """The map file a query names: under `maps_dir` (as written, then by file name), else beside
    the `.scen` file (as written, then by name)."""
    scen_dir = Path(scen_path).parent
    name = os.path.basename(map_field.replace("\\", "/"))
    bases = [Path(maps_dir)] if maps_dir is not None else []
    bases.append(scen_dir)
    for base in bases:
        for candidate in (base / map_field, base / name):
            if candidate.is_file():
                return candidate
    where = f"{maps_dir} or {scen_dir}" if maps_dir is not None else str(scen_dir)
    raise MapError(str(scen_path), f"its map {map_field!r} is not in {where} (give --maps DIR)")
