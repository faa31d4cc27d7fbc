"""The paper's potential field (eqs. 1-9) on a grid, and the grid's exact blocked mask.

V_total = K_g r_g + K_r / r_r + sum over obstacle perimeter points of K_o / r_o  (eqs. 1-4).
The obstacle sum is a convolution of a point-count image with a 1/r kernel, done by FFT with
the kernel's spectrum cached per grid. Two presets:

- ``paper``: eqs. 7-9 as printed. Its flaw, measured: the 1/r sum over every perimeter point
  is a dome over the whole scene several times larger than the whole attractive drop (0.8),
  so the descent hugs the bounds or fills basins; raw paths are many times optimal.
- ``short`` (default): the same sources and the same K_o, with the kernel cut off after
  `cutoff_cells` cells (K_o (1/r - 1/R) for r < R, 0 beyond) and scaled so that one cell of
  repulsion next to an edge is worth about one cell of attraction. The obstacles then shape
  the descent only near them, which is how the paper's results say DAPF behaves.

dh follows eq. 5 read as dh = 0.085 * 3500 / O (DESIGN.md), capped at diag / 150, lowered for
the narrowest gap between obstacles, and raised to respect the grid cell cap.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import shapely
from scipy import fft as sfft
from shapely.geometry import Polygon

from .freespace import FreeSpace
from .scenario import FIELD_PRESETS, PARAM_LIMITS, Scenario

DEFAULT_MAX_CELLS = 1_000_000


@dataclass(frozen=True)
class FieldParams:
    """Planner parameters; None means 'from the paper's rule'. Every value can be overridden."""

    field: str = "short"
    dh: float | None = None
    p: int | None = None  # perimeter points per obstacle (eq. 6 for squares: 4 p_side - 4)
    k_g: float | None = None
    k_o: float | None = None
    k_r: float | None = None
    cutoff_cells: float = 3.0
    max_cells: int = DEFAULT_MAX_CELLS
    descents: int | None = None  # 1: from the start (the paper); 2: also from the goal. Default: 2 short, 1 paper

    def __post_init__(self) -> None:
        if self.field not in FIELD_PRESETS:
            raise ValueError(f"field: unknown preset {self.field!r} (known: {', '.join(FIELD_PRESETS)})")
        for key in ("dh", "p", "k_g", "k_o", "k_r", "cutoff_cells", "max_cells"):
            value = getattr(self, key)
            if value is None:
                continue
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
                raise ValueError(f"{key}: must be a positive finite number, got {value!r}")
            if key in PARAM_LIMITS and value > PARAM_LIMITS[key]:
                raise ValueError(f"{key}: {value!r} exceeds the limit {PARAM_LIMITS[key]:g}")
        if self.descents not in (None, 1, 2):
            raise ValueError(f"descents: must be 1 or 2, got {self.descents!r}")

    @property
    def descents_used(self) -> int:
        return self.descents if self.descents is not None else (2 if self.field == "short" else 1)

    @classmethod
    def from_scenario(cls, scenario: Scenario, **overrides) -> "FieldParams":
        values = {k: v for k, v in dict(scenario.params).items() if k in cls.__dataclass_fields__}
        values.update({k: v for k, v in overrides.items() if v is not None})
        return cls(**values)


@dataclass(frozen=True, eq=False)
class Field:
    """A potential grid: node (i, j) sits at (xs[j], ys[i]); `blocked` nodes are never entered."""

    xs: np.ndarray
    ys: np.ndarray
    potential: np.ndarray  # (ny, nx), +inf where blocked
    blocked: np.ndarray  # (ny, nx) bool
    used: dict  # the parameter values actually used (reported with each result)

    @property
    def shape(self) -> tuple[int, int]:
        return self.potential.shape  # type: ignore[return-value]

    def node_xy(self, ij: np.ndarray) -> np.ndarray:
        ij = np.asarray(ij).reshape(-1, 2)
        return np.column_stack([self.xs[ij[:, 1]], self.ys[ij[:, 0]]])


def rule_dh(scenario: Scenario, free_space: FreeSpace, params: FieldParams) -> tuple[float, str]:
    """Grid spacing from eq. 5 (as DESIGN.md reads it) and its clamps; returns (dh, why)."""
    diag = math.hypot(scenario.width, scenario.height)
    floor = math.sqrt(scenario.width * scenario.height / params.max_cells)
    if params.dh is not None:
        return max(float(params.dh), floor), "given" if params.dh >= floor else "given, raised to the cell cap"
    n = len(scenario.obstacles)
    dh, why = diag / 150.0, "cap diag/150"
    if n and 0.085 * 3500.0 / n < dh:
        dh, why = 0.085 * 3500.0 / n, "eq. 5: 0.085*3500/O"
    gap = narrowest_gap(free_space, search=2.5 * dh)
    if gap is not None and gap / 2.5 < dh:
        dh, why = gap / 2.5, f"narrowest gap {gap:.3g}"
    if dh < floor:
        dh, why = floor, f"cell cap {params.max_cells}"
    return dh, why


def narrowest_gap(free_space: FreeSpace, search: float) -> float | None:
    """Smallest distance (< search) between two separate merged obstacles inside the bounds."""
    union = free_space.obstacles
    parts = [g for g in getattr(union, "geoms", [union]) if not g.is_empty]
    if len(parts) < 2:
        return None
    tree = shapely.STRtree(parts)
    i, j = tree.query(parts, predicate="dwithin", distance=search)
    keep = i < j
    if not keep.any():
        return None
    gaps = shapely.distance(np.asarray(parts, dtype=object)[i[keep]], np.asarray(parts, dtype=object)[j[keep]])
    gaps = gaps[gaps > 0]
    return float(gaps.min()) if len(gaps) else None


def build_grid(scenario: Scenario, dh: float) -> tuple[np.ndarray, np.ndarray]:
    """Node coordinates: spacing at most dh, nodes on all four bounds."""
    x0, y0, x1, y1 = scenario.bounds
    nx = int(math.ceil((x1 - x0) / dh)) + 1
    ny = int(math.ceil((y1 - y0) / dh)) + 1
    return np.linspace(x0, x1, nx), np.linspace(y0, y1, ny)


def blocked_mask(free_space: FreeSpace, xs: np.ndarray, ys: np.ndarray) -> np.ndarray:
    """A node is blocked when its closed cell footprint touches an obstacle.

    Then every 8-neighbour move between free nodes stays inside two free footprints, so grid
    paths are collision-free by construction. Tested as: node inside the obstacles grown by
    the footprint (their exact Minkowski sum with the cell box, a hair larger). A convex part
    grows to the hull of its corners shifted to the box's corners and is tested by half-planes
    on the nodes of its bounding box; other parts go through shapely in one vectorised call.
    """
    union = free_space.obstacles
    blocked = np.zeros((len(ys), len(xs)), dtype=bool)
    if union.is_empty:
        return blocked
    hx = (xs[1] - xs[0]) / 2 * (1 + 1e-9) if len(xs) > 1 else 0.0
    hy = (ys[1] - ys[0]) / 2 * (1 + 1e-9) if len(ys) > 1 else 0.0
    offsets = np.array([[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy]])
    parts = [g for g in getattr(union, "geoms", [union]) if not g.is_empty]
    other = []
    for part in parts:
        ring = np.asarray(part.exterior.coords)[:-1]
        if part.interiors or not _is_convex(ring):
            other.append(part)
            continue
        hull = shapely.convex_hull(shapely.multipoints((ring[:, None, :] + offsets[None]).reshape(-1, 2)))
        _stamp_convex(blocked, xs, ys, np.asarray(hull.exterior.coords)[:-1])
    if other:
        grown = minkowski_box(shapely.MultiPolygon(other) if len(other) > 1 else other[0], hx, hy)
        candidate = np.zeros_like(blocked)
        for x0, y0, x1, y1 in shapely.bounds(list(getattr(grown, "geoms", [grown]))):
            j0, j1 = np.searchsorted(xs, x0, "left"), np.searchsorted(xs, x1, "right")
            i0, i1 = np.searchsorted(ys, y0, "left"), np.searchsorted(ys, y1, "right")
            candidate[i0:i1, j0:j1] = True
        ii, jj = np.nonzero(candidate & ~blocked)
        shapely.prepare(grown)
        blocked[ii, jj] |= shapely.intersects_xy(grown, xs[jj], ys[ii])
    return blocked


def _is_convex(ring: np.ndarray) -> bool:
    """Does the closed ring (no repeated end point) turn one way only?"""
    d = np.diff(np.vstack([ring, ring[:1]]), axis=0)
    e = np.vstack([d[1:], d[:1]])
    cross = d[:, 0] * e[:, 1] - d[:, 1] * e[:, 0]
    return bool((cross >= 0).all() or (cross <= 0).all())


def _stamp_convex(blocked: np.ndarray, xs: np.ndarray, ys: np.ndarray, hull: np.ndarray) -> None:
    """Mark the nodes in the closed convex polygon `hull` (either orientation)."""
    (x0, y0), (x1, y1) = hull.min(axis=0), hull.max(axis=0)
    j0, j1 = np.searchsorted(xs, x0, "left"), np.searchsorted(xs, x1, "right")
    i0, i1 = np.searchsorted(ys, y0, "left"), np.searchsorted(ys, y1, "right")
    if j0 >= j1 or i0 >= i1:
        return
    px, py = xs[None, j0:j1], ys[i0:i1, None]
    nxt = np.vstack([hull[1:], hull[:1]])
    area2 = float(np.sum(hull[:, 0] * nxt[:, 1] - nxt[:, 0] * hull[:, 1]))
    sign = 1.0 if area2 >= 0 else -1.0
    inside = np.ones((i1 - i0, j1 - j0), dtype=bool)
    for (ax, ay), (bx, by) in zip(hull.tolist(), nxt.tolist()):
        inside &= sign * ((bx - ax) * (py - ay) - (by - ay) * (px - ax)) >= 0
    blocked[i0:i1, j0:j1] |= inside


def minkowski_box(geometry, hx: float, hy: float):
    """Exact Minkowski sum of polygons with the box [-hx, hx] x [-hy, hy]."""
    rings = []
    for poly in getattr(geometry, "geoms", [geometry]):
        for ring in [poly.exterior, *poly.interiors]:
            rings.append(np.asarray(ring.coords))
    offsets = np.array([[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy]])
    hulls = []
    for coords in rings:
        seg = np.stack([coords[:-1], coords[1:]], axis=1)  # (m, 2, 2)
        pts = (seg[:, :, None, :] + offsets[None, None]).reshape(len(seg), 8, 2)
        hulls.append(shapely.convex_hull(shapely.multipoints(pts)))
    return shapely.unary_union([geometry, *np.concatenate(hulls)])


def perimeter_points(scenario: Scenario, spacing: float, per_obstacle: int | None) -> tuple[np.ndarray, int]:
    """Points along every obstacle's perimeter: about one per `spacing` (at least 4 each).

    With `per_obstacle` set, each obstacle gets exactly that many (eq. 6 for a square).
    Returns the points and the mean count per obstacle (the p of eq. 8).
    """
    if not scenario.obstacles:
        return np.zeros((0, 2)), 0
    lines = shapely.linearrings([np.asarray(ring, dtype=float) for ring in scenario.obstacles]) \
        if len({len(r) for r in scenario.obstacles}) == 1 else np.array([Polygon(r).exterior for r in scenario.obstacles])
    lengths = shapely.length(lines)
    counts = np.full(len(lines), per_obstacle) if per_obstacle else np.maximum(4, np.ceil(lengths / spacing)).astype(np.int64)
    owner = np.repeat(np.arange(len(lines)), counts)
    first = np.concatenate([[0], np.cumsum(counts)[:-1]])
    step = np.arange(len(owner)) - first[owner]  # 0, 1, ... along each obstacle
    points = shapely.get_coordinates(shapely.line_interpolate_point(lines[owner], step * (lengths / counts)[owner]))
    return points, int(round(float(np.mean(counts))))


@lru_cache(maxsize=8)
def _kernel_spectrum(ny: int, nx: int, dx: float, dy: float, clamp: float, cutoff: float, fast: tuple[int, int]):
    """rfft2 of the 1/r kernel on the padded grid (r >= clamp; 0 beyond cutoff if finite)."""
    iy = np.arange(fast[0])
    ix = np.arange(fast[1])
    oy = np.where(iy < ny, iy, iy - fast[0]) * dy
    ox = np.where(ix < nx, ix, ix - fast[1]) * dx
    r = np.maximum(np.hypot(oy[:, None], ox[None, :]), clamp)
    kernel = 1.0 / r
    if math.isfinite(cutoff):
        kernel = np.where(r < cutoff, kernel - 1.0 / cutoff, 0.0)
    return sfft.rfft2(kernel)


def repulsion(counts: np.ndarray, dx: float, dy: float, clamp: float, cutoff: float) -> np.ndarray:
    """sum_k kernel(r_k) over point sources given as per-node counts.

    kernel = 1/max(r, clamp), minus 1/cutoff and zero beyond it when the cutoff is finite.
    Full range: circular FFT convolution on a grid padded to 2n - 1, spectrum cached. Short
    range: the few kernel offsets are stamped directly, cheaper than any FFT.
    """
    ny, nx = counts.shape
    if math.isfinite(cutoff) and cutoff < 0.25 * max(nx * dx, ny * dy):
        ry, rx = int(math.ceil(cutoff / dy)), int(math.ceil(cutoff / dx))
        oy, ox = np.mgrid[-ry : ry + 1, -rx : rx + 1]
        r = np.maximum(np.hypot(oy * dy, ox * dx), clamp)
        weight = np.where(r < cutoff, 1.0 / r - 1.0 / cutoff, 0.0)
        padded = np.zeros((ny + 2 * ry, nx + 2 * rx))
        for (a, b), w in np.ndenumerate(weight):
            if w:
                padded[a : a + ny, b : b + nx] += w * counts
        return padded[ry : ry + ny, rx : rx + nx]
    fast = (sfft.next_fast_len(2 * ny - 1, real=True), sfft.next_fast_len(2 * nx - 1, real=True))
    spectrum = _kernel_spectrum(ny, nx, dx, dy, clamp, cutoff, fast)
    out = sfft.irfft2(sfft.rfft2(counts, s=fast) * spectrum, s=fast)
    return out[:ny, :nx]


def make_grid(scenario: Scenario, free_space: FreeSpace, dh: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Node coordinates and blocked mask for spacing dh: (xs, ys, blocked)."""
    xs, ys = build_grid(scenario, dh)
    return xs, ys, blocked_mask(free_space, xs, ys)


def compute_field(
    scenario: Scenario,
    free_space: FreeSpace,
    params: FieldParams,
    dh: float | None = None,
    *,
    dh_rule: str = "given",
    grid: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None,
    attractor: tuple[float, float] | None = None,
    repeller: tuple[float, float] | None = None,
    memo: dict | None = None,
) -> Field:
    """V_total on the grid (eqs. 1-4) with gains from eqs. 7-9 unless overridden.

    `attractor` is where r_g is measured from (default: the goal; DAPF passes the goal's grid
    node so that node is the field's minimum and the descent ends exactly there); `repeller`
    likewise for r_r and the start. `memo` (a dict kept with the obstacles, see PlanCache)
    keeps the obstacle term, which does not change when only start or goal move.
    """
    if params.field not in ("short", "paper"):
        raise ValueError(f"field: unknown preset {params.field!r} (known: short, paper)")
    why = dh_rule
    if dh is None:
        dh, why = rule_dh(scenario, free_space, params)
    xs, ys, blocked = grid if grid is not None else make_grid(scenario, free_space, dh)
    dx = xs[1] - xs[0] if len(xs) > 1 else dh
    dy = ys[1] - ys[0] if len(ys) > 1 else dh
    diag = math.hypot(scenario.width, scenario.height)
    n_obs = len(scenario.obstacles)
    points_key = ("points", float(dh), params.p)
    if memo is not None and points_key in memo:
        points, p = memo[points_key]
    else:
        points, p = perimeter_points(scenario, dh, params.p)
        if memo is not None:
            memo[points_key] = (points, p)

    k_g = params.k_g if params.k_g is not None else 0.8 / diag  # eq. 7
    k_o = params.k_o if params.k_o is not None else (diag / (p * n_obs) if n_obs else 0.0)  # eq. 8
    k_r = params.k_r if params.k_r is not None else 10.0 * dh  # eq. 9
    cutoff = math.inf
    obstacle_gain = k_o
    if params.field == "short":
        cutoff = params.cutoff_cells * dh
        if params.k_o is None:
            # One cell of attraction (k_g dh) per source one cell away: (1/dh - 1/R) * gain.
            obstacle_gain = k_g * dh / (1.0 / dh - 1.0 / cutoff)
        if params.k_r is None:
            # Eq. 9 literally (10 dh) outweighs the whole attractive slope within ~300 units
            # of the start and sends the descent the wrong way; one cell's worth instead.
            k_r = k_g * dh * dh

    gx, gy = np.meshgrid(xs, ys)
    goal_x, goal_y = attractor if attractor is not None else scenario.goal
    start_x, start_y = repeller if repeller is not None else scenario.start
    clamp = dh / 2.0
    potential = k_g * np.hypot(gx - goal_x, gy - goal_y)  # eq. 1
    potential += k_r / np.maximum(np.hypot(gx - start_x, gy - start_y), clamp)  # eq. 3
    if len(points) and obstacle_gain:
        key = (float(dx), float(dy), len(xs), len(ys), params.p, float(obstacle_gain), cutoff)
        term = memo.get(key) if memo is not None else None
        if term is None:
            counts = np.zeros((len(ys), len(xs)))
            j = np.rint((points[:, 0] - xs[0]) / dx).astype(np.int64)
            i = np.rint((points[:, 1] - ys[0]) / dy).astype(np.int64)
            keep = (i >= 0) & (i < len(ys)) & (j >= 0) & (j < len(xs))
            np.add.at(counts, (i[keep], j[keep]), 1.0)
            term = obstacle_gain * repulsion(counts, dx, dy, clamp, cutoff)  # eq. 2, summed
            if memo is not None:
                memo[key] = term
        potential += term

    potential[blocked] = np.inf
    used = dict(
        field=params.field, dh=float(dh), dh_rule=why, p=p, k_g=k_g, k_o=k_o, k_r=k_r,
        obstacle_gain=obstacle_gain, cutoff_cells=params.cutoff_cells if params.field == "short" else None,
        grid=[len(xs), len(ys)],
    )
    return Field(xs, ys, potential, blocked, used)
