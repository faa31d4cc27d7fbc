"""Potential grid -> display mesh: decimated, heights clipped to the interesting range, coloured."""

from __future__ import annotations

import numpy as np
import trimesh

from dapf_core.field import Field

from .world import world_scale

MAX_SIDE = 140  # display nodes per side: smooth to drag, light to send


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


_STOPS = np.array([[68, 1, 84], [59, 82, 139], [33, 145, 140], [94, 201, 98], [253, 231, 37]], dtype=float)


def legend_stops() -> np.ndarray:
    """The ramp's stop positions in [0, 1] (for drawing the legend's gradient)."""
    return np.linspace(0.0, 1.0, len(_STOPS))


def colormap(t: np.ndarray) -> np.ndarray:
    """A blue-green-yellow ramp (viridis-like) for t in [0, 1], as uint8 RGB."""
    stops = _STOPS
    x = np.clip(t, 0, 1) * (len(stops) - 1)
    i = np.minimum(x.astype(int), len(stops) - 2)
    f = (x - i)[..., None]
    return (stops[i] * (1 - f) + stops[i + 1] * f).astype(np.uint8)


def surface_mesh(field: Field, bounds, height: float = 2.0):
    """The decimated surface as a vertex-coloured trimesh, plus (xs, ys, heights) it used and
    the potential range its colours span. Only the displayed nodes' potentials are computed."""
    step_y = max(1, int(np.ceil(len(field.ys) / MAX_SIDE)))
    step_x = max(1, int(np.ceil(len(field.xs) / MAX_SIDE)))
    rows = np.unique(np.r_[np.arange(0, len(field.ys), step_y), len(field.ys) - 1])
    cols = np.unique(np.r_[np.arange(0, len(field.xs), step_x), len(field.xs) - 1])
    pot = field.sample(rows, cols)
    vrange = potential_range(pot)
    z = surface_heights(pot, vrange, height)
    xs, ys = field.xs[cols], field.ys[rows]
    s = world_scale(bounds)
    gx, gy = np.meshgrid((xs - bounds[0]) * s, (ys - bounds[1]) * s)
    vertices = np.column_stack([gx.ravel(), gy.ravel(), z.ravel()])
    ny, nx = z.shape
    idx = np.arange(ny * nx).reshape(ny, nx)
    a, b, c, d = idx[:-1, :-1].ravel(), idx[:-1, 1:].ravel(), idx[1:, 1:].ravel(), idx[1:, :-1].ravel()
    faces = np.concatenate([np.column_stack([a, b, c]), np.column_stack([a, c, d])])
    colors = colormap(z.ravel() / height)
    mesh = trimesh.Trimesh(vertices, faces, vertex_colors=np.column_stack([colors, np.full(len(colors), 255)]), process=False)
    return mesh, xs, ys, z, vrange


def height_at(xs: np.ndarray, ys: np.ndarray, z: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Bilinear surface height under scenario points (for drawing the raw path on the surface)."""
    points = np.asarray(points, dtype=float)
    j = np.clip(np.searchsorted(xs, points[:, 0]) - 1, 0, len(xs) - 2) if len(xs) > 1 else np.zeros(len(points), int)
    i = np.clip(np.searchsorted(ys, points[:, 1]) - 1, 0, len(ys) - 2) if len(ys) > 1 else np.zeros(len(points), int)
    if len(xs) < 2 or len(ys) < 2:
        return np.zeros(len(points))
    fx = np.clip((points[:, 0] - xs[j]) / (xs[j + 1] - xs[j]), 0, 1)
    fy = np.clip((points[:, 1] - ys[i]) / (ys[i + 1] - ys[i]), 0, 1)
    top = z[i, j] * (1 - fx) + z[i, j + 1] * fx
    bottom = z[i + 1, j] * (1 - fx) + z[i + 1, j + 1] * fx
    return top * (1 - fy) + bottom * fy
