"""ROS map_server maps: a YAML file (image, resolution, origin, negate, thresholds, mode) and its
PGM or PNG image, read as map_server reads them, into an OccupancyGrid in metres.

The YAML is the flat `key: value` form map_server writes (origin a `[x, y, yaw]` list), parsed
here so that no YAML library is needed. A pixel's occupancy probability is (255 - v) / 255
(v / 255 with `negate: 1`; colour averaged): above `occupied_thresh` occupied, below
`free_thresh` free, else unknown (mode trinary; in mode scale such a cell's partial occupancy
counts as unknown too, as a binary planner has no use for it).
Mode raw takes the value itself as the occupancy in percent (0 free, 100 occupied, above 100
unknown). Unknown cells are obstacles unless `unknown="free"`. The image's bottom-left pixel's
corner sits at `origin` (x, y), the map turned by its yaw about it.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path

import numpy as np

from .grid import MapError, OccupancyGrid, read_bytes
from .image import levels_of, write_pgm, write_png

_KEYS = ("image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh", "mode")
_MODES = ("trinary", "scale", "raw")
UNKNOWN_OPTIONS = ("occupied", "free")
MAX_YAML_BYTES = 100_000


def _scalar(text: str):
    text = text.strip()
    if len(text) >= 2 and text[0] == text[-1] and text[0] in "'\"":
        return text[1:-1]
    if text.startswith("[") and text.endswith("]"):
        return [_scalar(part) for part in text[1:-1].split(",")] if text[1:-1].strip() else []
    try:
        return int(text)
    except ValueError:
        pass
    try:
        return float(text)
    except ValueError:
        return text


def parse_yaml(text: str, source: str) -> dict:
    """The flat `key: value` mapping of a map_server YAML (comments and blank lines skipped)."""
    out: dict = {}
    for number, line in enumerate(text.splitlines(), 1):
        line = line.split("#", 1)[0].rstrip()
        if not line.strip():
            continue
        key, sep, value = line.partition(":")
        if not sep or not key.strip() or line[0].isspace():
            raise MapError(source, f"line {number}: expected 'key: value', got {line.strip()[:60]!r}")
        key = key.strip()
        if key in out:
            raise MapError(source, f"line {number}: duplicate key {key!r}")
        out[key] = _scalar(value)
    return out


def _number(doc: dict, key: str, source: str, default=None) -> float:
    value = doc.get(key, default)
    if value is None:
        raise MapError(source, "missing required key", key)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise MapError(source, f"expected a number, got {value!r}", key)
    return float(value)


def read_ros_map(path, unknown: str = "occupied", source: str | None = None) -> OccupancyGrid:
    """The map of a map_server YAML file and the image it names (relative to the YAML)."""
    source = source or str(path)
    if unknown not in UNKNOWN_OPTIONS:
        raise MapError(source, f"must be one of {', '.join(UNKNOWN_OPTIONS)}, got {unknown!r}", "unknown")
    try:
        raw = Path(path).read_bytes()
    except OSError as exc:
        raise MapError(source, exc.strerror or str(exc)) from None

    def image_file(image: str) -> tuple[bytes, str]:
        image_path = Path(path).parent / image
        if not image_path.is_file():
            raise MapError(source, f"the image {image!r} does not exist (looked for {image_path})", "image")
        return read_bytes(str(image_path), image_path), str(image_path)

    return ros_grid(raw, source, Path(path).stem, image_file, unknown)


def ros_grid(raw: bytes, source: str, name: str, image_bytes: Callable[[str], tuple[bytes, str]],
             unknown: str = "occupied") -> OccupancyGrid:
    """The map of a map_server YAML's bytes; `image_bytes(image field)` gives the image's bytes
    and the name to report its problems under (a file beside the YAML, a member of a zip), or
    raises MapError."""
    if unknown not in UNKNOWN_OPTIONS:
        raise MapError(source, f"must be one of {', '.join(UNKNOWN_OPTIONS)}, got {unknown!r}", "unknown")
    if len(raw) > MAX_YAML_BYTES:
        raise MapError(source, f"{len(raw)} bytes exceed the limit {MAX_YAML_BYTES} for a map YAML")
    try:
        doc = parse_yaml(raw.decode("utf-8"), source)
    except UnicodeDecodeError:
        raise MapError(source, "not UTF-8 text") from None
    for key in doc:
        if key not in _KEYS:
            raise MapError(source, f"unknown key (known: {', '.join(_KEYS)})", key)
    image = doc.get("image")
    if not isinstance(image, str) or not image:
        raise MapError(source, "missing or not a file name", "image")
    resolution = _number(doc, "resolution", source)
    if resolution <= 0:
        raise MapError(source, f"must be positive, got {resolution:g}", "resolution")
    origin = doc.get("origin", [0.0, 0.0, 0.0])
    if not isinstance(origin, list) or len(origin) != 3 or not all(
            isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in origin):
        raise MapError(source, f"expected [x, y, yaw], got {origin!r}", "origin")
    negate = doc.get("negate", 0)
    if negate not in (0, 1):
        raise MapError(source, f"expected 0 or 1, got {negate!r}", "negate")
    occ_t = _number(doc, "occupied_thresh", source, 0.65)
    free_t = _number(doc, "free_thresh", source, 0.196)
    if not 0.0 <= free_t <= occ_t <= 1.0:
        raise MapError(source, f"need 0 <= free_thresh ({free_t:g}) <= occupied_thresh ({occ_t:g}) <= 1", "free_thresh")
    mode = doc.get("mode", "trinary")
    if mode not in _MODES:
        raise MapError(source, f"expected one of {', '.join(_MODES)}, got {mode!r}", "mode")
    data, image_source = image_bytes(image)
    levels, _, maxval = levels_of(data, image_source)
    if mode == "raw":
        value = levels * (255.0 / maxval)
        occupied, free = value > occ_t * 100.0, value < free_t * 100.0
        unknown_cells = value > 100
        occupied &= ~unknown_cells
    else:
        p = levels / maxval if negate else (maxval - levels) / maxval
        occupied, free = p > occ_t, p < free_t
        unknown_cells = ~(occupied | free)
    unknown_cells |= ~(occupied | free)
    blocked = occupied | (unknown_cells if unknown == "occupied" else False)
    return OccupancyGrid(np.flipud(blocked).copy(), resolution, (float(origin[0]), float(origin[1])),
                         float(origin[2]), name)


def write_ros_map(path, grid: OccupancyGrid, image_suffix: str = ".pgm") -> Path:
    """Write `grid` as a map_server YAML and its image (occupied black, free white) beside it;
    `read_ros_map` reads the same grid back. Returns the image's path."""
    path = Path(path)
    image = path.with_suffix(image_suffix)
    pixels = np.where(np.flipud(grid.occupied), 0, 254).astype(np.uint8)
    (write_png if image_suffix == ".png" else write_pgm)(image, pixels)
    x, y = grid.origin
    path.write_text(f"image: {image.name}\nresolution: {grid.resolution!r}\norigin: [{x!r}, {y!r}, {grid.yaw!r}]\n"
                    "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\nmode: trinary\n", encoding="utf-8")
    return image
