"""A map sent as bytes (a browser upload): a `.map`, a plain image, or a ROS YAML and its image
together in a `.zip`, read in memory and given a start and goal so that it plans at once.

The zip is read defensively: at most MAX_ZIP_MEMBERS members, their declared sizes checked
against MAX_UNPACKED_BYTES before anything is unpacked and each member read no further than
it declared (a lying header is refused, not believed), no encrypted members, one YAML, and an
image path that stays inside the archive. Every refusal is one MapError line naming the file.
"""

from __future__ import annotations

import io
import posixpath
import zipfile
import zlib
from pathlib import PurePosixPath

import numpy as np
from scipy import ndimage

from ..scenarios.jsonfile import MAX_FILE_BYTES
from ..scenarios.scenario import Scenario
from .grid import MapError, OccupancyGrid, grid_scenario, map_geometry
from .image import image_grid
from .load import MapOptions
from .movingai import parse_map
from .ros import ros_grid

#: What an upload may be (the app's upload button accepts these and scenario JSON).
UPLOAD_SUFFIXES = (".map", ".pgm", ".png", ".zip", ".yaml", ".yml")
MAX_ZIP_MEMBERS = 16
MAX_UNPACKED_BYTES = 16_000_000  # all members together, as declared and as read (a 4000 x 4000 8-bit image)


def is_map_upload(name: str) -> bool:
    return PurePosixPath(name.lower()).suffix in UPLOAD_SUFFIXES


def upload_grid(name: str, content: bytes, options: MapOptions = MapOptions(),
                max_bytes: int = MAX_FILE_BYTES) -> OccupancyGrid:
    """The OccupancyGrid of an uploaded file `name` (its base name) with bytes `content`."""
    suffix, stem = PurePosixPath(name.lower()).suffix, PurePosixPath(name).stem
    if len(content) > max_bytes:
        raise MapError(name, f"{len(content)} bytes exceed the upload limit {max_bytes}")
    if suffix == ".map":
        return parse_map(content, name, stem)
    if suffix in (".pgm", ".png"):
        return image_grid(content, name, options.threshold, options.resolution, stem)
    if suffix in (".yaml", ".yml"):
        raise MapError(name, "a ROS map YAML needs its image: upload both together in one .zip")
    if suffix == ".zip":
        return _zip_grid(name, content, options)
    raise MapError(name, f"not a map file (known: {', '.join(UPLOAD_SUFFIXES)})")


def _zip_grid(name: str, content: bytes, options: MapOptions) -> OccupancyGrid:
    try:
        archive = zipfile.ZipFile(io.BytesIO(content))
    except (zipfile.BadZipFile, ValueError, OSError) as exc:
        raise MapError(name, f"not a zip archive ({exc})") from None
    with archive:
        members = [m for m in archive.infolist() if not m.is_dir()]
        if len(archive.infolist()) > MAX_ZIP_MEMBERS:
            raise MapError(name, f"{len(archive.infolist())} members exceed the limit {MAX_ZIP_MEMBERS}")
        declared = sum(m.file_size for m in members)
        if declared > MAX_UNPACKED_BYTES:
            raise MapError(name, f"its members unpack to {declared} bytes, over the limit {MAX_UNPACKED_BYTES}")
        yamls = [m for m in members if m.filename.lower().endswith((".yaml", ".yml"))
                 and not m.filename.startswith("__MACOSX/")]
        if not yamls:
            raise MapError(name, "holds no ROS map YAML (.yaml or .yml)")
        if len(yamls) > 1:
            raise MapError(name, f"holds {len(yamls)} YAML files ({', '.join(m.filename for m in yamls[:3])}): "
                                 "one map per zip")
        by_name = {m.filename: m for m in members}
        yaml = yamls[0]
        yaml_source = f"{name}:{yaml.filename}"

        def image_bytes(image: str) -> tuple[bytes, str]:
            inside = posixpath.normpath(posixpath.join(posixpath.dirname(yaml.filename), image.replace("\\", "/")))
            if image.startswith(("/", "\\")) or (len(image) > 1 and image[1] == ":") or inside.split("/")[0] == "..":
                raise MapError(yaml_source, f"the image {image!r} lies outside the zip", "image")
            member = by_name.get(inside)
            if member is None:
                raise MapError(yaml_source, f"the image {image!r} is not in the zip", "image")
            return _read_member(archive, member, name), f"{name}:{member.filename}"

        stem = PurePosixPath(yaml.filename).stem
        return ros_grid(_read_member(archive, yaml, name), yaml_source, stem, image_bytes, options.unknown)


def _read_member(archive: zipfile.ZipFile, member: zipfile.ZipInfo, name: str) -> bytes:
    """A member's bytes, read no further than its declared size (and the limit)."""
    where = f"{name}:{member.filename}"
    if member.flag_bits & 0x1:
        raise MapError(where, "encrypted zip members are not supported")
    limit = min(member.file_size, MAX_UNPACKED_BYTES)
    try:
        with archive.open(member) as handle:
            data = handle.read(limit + 1)
    except (zipfile.BadZipFile, zlib.error, NotImplementedError, EOFError, OSError, RuntimeError) as exc:
        raise MapError(where, f"cannot unpack it ({exc})") from None
    if len(data) > limit:
        raise MapError(where, f"unpacks to more than the {member.file_size} bytes its header declares")
    return data


def default_endpoints(grid: OccupancyGrid, source: str = "map") -> tuple[tuple[float, float], tuple[float, float]]:
    """A start and goal for a map that names none: the centres of two far-apart cells of its
    largest 4-connected free component (so a path joins them): the cell farthest from the
    component's centroid, and the cell farthest from that one (straight-line distances)."""
    free = ~np.asarray(grid.occupied, bool)
    labels, count = ndimage.label(free)
    if count == 0:
        raise MapError(source, "has no free cell to start from")
    sizes = np.bincount(labels.ravel())[1:]
    rows, cols = np.nonzero(labels == 1 + int(np.argmax(sizes)))
    centre = np.array([cols.mean(), rows.mean()])
    cells = np.column_stack([cols, rows]).astype(float)
    a = int(np.argmax(((cells - centre) ** 2).sum(axis=1)))
    b = int(np.argmax(((cells - cells[a]) ** 2).sum(axis=1)))
    return grid.cell_centre(int(cols[a]), int(rows[a])), grid.cell_centre(int(cols[b]), int(rows[b]))


def upload_scenario(name: str, content: bytes, options: MapOptions = MapOptions(),
                    max_bytes: int = MAX_FILE_BYTES) -> Scenario:
    """The Scenario of an uploaded map: its exact polygons, start and goal by `default_endpoints`."""
    grid = upload_grid(name, content, options, max_bytes)
    geometry = map_geometry(grid, name, options.corner_cutting)
    start, goal = default_endpoints(grid, name)
    where = f", origin ({grid.origin[0]:g}, {grid.origin[1]:g})" if any(grid.origin) else ""
    description = f"map {name}: {grid.width} x {grid.height} cells of side {grid.resolution:g}{where}"
    return grid_scenario(geometry, start, goal, name, description)
