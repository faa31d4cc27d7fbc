"""Potential grid -> the displayed surface: a decimated height field, its colours and its mesh.

Everything the scene draws at a scenario point stands at `SurfaceGrid.height_at` there, so a
path, a marker and the sheet under them always meet. Blocked nodes (under obstacles) take the
height of the nearest free node: the sheet runs on under an obstacle instead of ramping up to
its top at the display grid's resolution (the sawtooth edges), and the obstacle covers it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh
from scipy import ndimage

from dapf_core import Field

from .contours import CONTOUR_LEVELS, basins, contour_levels, contour_segments, rim_segments
from .viridis import VIRIDIS
from .world import bilinear, world_scale

MAX_SIDE = 160  # display nodes per side: smooth to drag, light to send
BASIN_DEPTH = 0.02  # a trap's rim is drawn when its basin is at least this deep (a share of the colour range)


def potential_range(pot: np.ndarray) -> tuple[float, float] | None:
    """The range the surface shows: the lowest potential to its 90th percentile (None: all blocked)."""
    finite = pot[np.isfinite(pot)]
    if finite.size == 0:
        return None
    return float(finite.min()), float(np.percentile(finite, 90))


def surface_heights(pot: np.ndarray, vrange: tuple[float, float] | None, height: float) -> np.ndarray:
    """Potential mapped to [0, height]: clipped at the top of `vrange` so basins stay visible."""
    if vrange is None:
        return np.full(pot.shape, height)
    lo, hi = vrange
    scaled = (np.clip(np.where(np.isfinite(pot), pot, hi), lo, hi) - lo) / max(hi - lo, 1e-12)
    return scaled * height


def colormap(t: np.ndarray) -> np.ndarray:
    """Viridis for t in [0, 1] (values outside are clipped), as uint8 RGB."""
    index = np.rint(np.clip(np.asarray(t, dtype=float), 0.0, 1.0) * 255).astype(int)
    return VIRIDIS[index]


def legend_stops(count: int = 11) -> np.ndarray:
    """Stop positions in [0, 1] for drawing the ramp as a CSS gradient."""
    return np.linspace(0.0, 1.0, count)


@dataclass(frozen=True, eq=False)
class SurfaceGrid:
    """The displayed surface: node (i, j) at scenario (xs[j], ys[i]) with height z[i, j] in scene
    units (0 .. top); `level` in [0, 1] is its potential on the colour ramp; `vrange` the potential
    range the ramp spans (None when every node is blocked); `blocked` the nodes under obstacles
    (their height borrowed from the nearest free node; None: none blocked)."""

    xs: np.ndarray
    ys: np.ndarray
    z: np.ndarray
    level: np.ndarray
    vrange: tuple[float, float] | None
    blocked: np.ndarray | None = None

    def height_at(self, points) -> np.ndarray:
        """Bilinear surface height under scenario points (clamped to the grid)."""
        return bilinear(self.xs, self.ys, self.z, points)

    @property
    def spacing(self) -> float:
        """The display grid's finer spacing, in scenario units."""
        steps = [float(np.diff(a).min()) for a in (self.xs, self.ys) if len(a) > 1]
        return min(steps) if steps else 1.0


def surface_grid(field: Field, height: float, max_side: int = MAX_SIDE) -> SurfaceGrid:
    """The decimated surface of `field`: only the displayed nodes' potentials are computed."""
    step_y = max(1, int(np.ceil(len(field.ys) / max_side)))
    step_x = max(1, int(np.ceil(len(field.xs) / max_side)))
    rows = np.unique(np.r_[np.arange(0, len(field.ys), step_y), len(field.ys) - 1])
    cols = np.unique(np.r_[np.arange(0, len(field.xs), step_x), len(field.xs) - 1])
    pot = field.sample(rows, cols)
    vrange = potential_range(pot)
    z = surface_heights(pot, vrange, height)
    blocked = ~np.isfinite(pot)
    if blocked.any() and not blocked.all():  # under obstacles: the nearest free node's height
        _, (ii, jj) = ndimage.distance_transform_edt(blocked, return_indices=True)
        z = z[ii, jj]
    return SurfaceGrid(field.xs[cols], field.ys[rows], z, z / height, vrange, blocked if blocked.any() else None)


def surface_mesh(grid: SurfaceGrid, bounds, flat: bool = False) -> trimesh.Trimesh:
    """The surface as a vertex-coloured mesh in scene units; `flat` lays it on the ground (a heat map)."""
    s = world_scale(bounds)
    gx, gy = np.meshgrid((grid.xs - bounds[0]) * s, (grid.ys - bounds[1]) * s)
    z = np.zeros_like(grid.z) if flat else grid.z
    vertices = np.column_stack([gx.ravel(), gy.ravel(), z.ravel()])
    ny, nx = grid.z.shape
    idx = np.arange(ny * nx).reshape(ny, nx)
    a, b, c, d = idx[:-1, :-1].ravel(), idx[:-1, 1:].ravel(), idx[1:, 1:].ravel(), idx[1:, :-1].ravel()
    faces = np.concatenate([np.column_stack([a, b, c]), np.column_stack([a, c, d])])
    colors = colormap(grid.level.ravel())
    return trimesh.Trimesh(vertices, faces, vertex_colors=np.column_stack([colors, np.full(len(colors), 255)]),
                           process=False)


def contour_lines(grid: SurfaceGrid, count: int = CONTOUR_LEVELS) -> np.ndarray:
    """(n, 2, 2) scenario segments of the surface's contour lines: `count` evenly spaced potentials
    of its colour range, none under an obstacle nor in the clipped top (where the sheet is level)."""
    free = None if grid.blocked is None else ~grid.blocked
    return contour_segments(grid.xs, grid.ys, grid.level, contour_levels((0.0, 1.0), count), free)


def rim_lines(grid: SurfaceGrid) -> np.ndarray:
    """(n, 2, 2) scenario segments round each trap's basin (a local minimum below its spill level)."""
    free = None if grid.blocked is None else ~grid.blocked
    pieces = [rim_segments(grid.xs, grid.ys, grid.level, mask, level, free)
              for _, _, level, mask in basins(grid.level, free, BASIN_DEPTH)]
    return np.concatenate(pieces) if pieces else np.empty((0, 2, 2))


def drape(path, grid: SurfaceGrid | None, lift: float, spacing: float | None = None) -> np.ndarray:
    """(k, 2) scenario points -> (m, 3) points (scenario x, y; scene height) lying `lift` above the
    surface, each segment cut at about half the display spacing so it follows the sheet (no grid:
    `lift` above the ground)."""
    path = np.asarray(path, dtype=float).reshape(-1, 2)
    if grid is None or len(path) < 2:
        heights = np.full(len(path), lift) if grid is None else grid.height_at(path) + lift
        return np.column_stack([path, heights])
    step = (spacing or grid.spacing) / 2
    delta = path[1:] - path[:-1]
    counts = np.maximum(1, np.ceil(np.hypot(delta[:, 0], delta[:, 1]) / step).astype(np.int64))
    segment = np.repeat(np.arange(len(delta)), counts)  # all segments at once (a map's raw path has thousands)
    within = np.arange(len(segment)) - np.repeat(np.cumsum(counts) - counts, counts)
    t = within * (1.0 / counts[segment])  # as np.linspace(0, 1, n, endpoint=False) spaces them
    dense = np.vstack([path[:-1][segment] + t[:, None] * delta[segment], path[-1:]])
    return np.column_stack([dense, grid.height_at(dense) + lift])
