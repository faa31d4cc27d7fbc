"""The paper's potential field (eqs. 1-9) on a grid, and the grid's exact blocked mask.

V_total = K_g r_g + K_r / r_r + sum over obstacle perimeter points of K_o / r_o  (eqs. 1-4).
The obstacle sum is a convolution of a point-count image with a 1/r kernel, done by FFT with
the kernel's spectrum cached per grid (a short cut-off kernel by direct correlation). The
goal and start terms (`goal_start_terms`, one formula) are evaluated where they are needed:
by rows or sub-grids for the surface (`Field.rows`, `Field.sample`), node by node in the
compiled descent. Two presets:

- ``paper``: eqs. 7-9 as printed. Its flaw, measured: the 1/r sum over every perimeter point
  is a dome over the whole scene several times larger than the whole attractive drop (0.8),
  so the descent hugs the bounds or fills basins; raw paths are many times optimal.
- ``short`` (default): the same sources and the same K_o, with the kernel cut off after
  `cutoff_cells` cells (K_o (1/r - 1/R) for r < R, 0 beyond) and scaled so that one cell of
  repulsion next to an edge is worth about one cell of attraction. The obstacles then shape
  the descent only near them, which is how the paper's results say DAPF behaves.

dh follows eq. 5 read as dh = 0.085 * 3500 / O (as printed, 0.085 O / 3500, it would be about a
thousandth of a unit: no grid), capped at diag / 150, lowered for
the narrowest gap between obstacles, and raised to respect the grid cell cap.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property, lru_cache
from typing import Any

import numpy as np
import shapely
from numba import njit

from ..geometry import hints
from ..geometry.freespace import FreeSpace
from ..scenarios.params import FieldParams
from ..scenarios.scenario import Scenario

GAP_CELLS = 160_000  # the narrowest-gap rule refines the grid up to this many nodes, no further


def goal_start_terms(x, y, k_g, gx, gy, k_r, sx, sy, clamp):
    """K_g r_g + K_r / max(r_r, clamp) (eqs. 1 and 3) at (x, y), from the goal (gx, gy) and start (sx, sy).

    Arrays broadcast; the compiled descent calls the same function on plain floats, so the
    grid, the surface and the descent see bit-identical values (sqrt(dx dx + dy dy), not hypot).
    """
    r_g = np.sqrt((x - gx) * (x - gx) + (y - gy) * (y - gy))
    r_r = np.sqrt((x - sx) * (x - sx) + (y - sy) * (y - sy))
    return k_g * r_g + k_r / np.maximum(r_r, clamp)


@dataclass(frozen=True, eq=False)
class Field:
    """A potential grid: node (i, j) sits at (xs[j], ys[i]); `blocked` nodes are never entered.

    The potential is kept as its terms (eqs. 1-4) and evaluated by rows on demand: a descent
    touches a few rows, the app's surface reads the whole grid (`potential`, computed once).
    """

    xs: np.ndarray
    ys: np.ndarray
    blocked: np.ndarray  # (ny, nx) bool
    used: dict  # the parameter values actually used (reported with each result)
    attractor: tuple[float, float, float] = (0.0, 0.0, 0.0)  # k_g and the point r_g is measured from
    repeller: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)  # k_r, its point, the r clamp
    obstacle_term: np.ndarray | None = None  # (ny, nx) V_o, summed over the perimeter points

    @property
    def spacing(self) -> tuple[float, float]:
        """(dx, dy) between neighbouring nodes."""
        return grid_spacing(self.xs, self.ys)

    @property
    def shape(self) -> tuple[int, int]:
        return self.blocked.shape  # type: ignore[return-value]

    @cached_property
    def potential(self) -> np.ndarray:
        """(ny, nx) V_total, +inf where blocked."""
        return self.rows(0, len(self.ys))

    def rows(self, i0: int, i1: int) -> np.ndarray:
        """V_total on rows i0 .. i1 - 1, +inf where blocked."""
        if "potential" in self.__dict__:
            return self.__dict__["potential"][i0:i1]
        return self._v_total(self.xs[None, :], self.ys[i0:i1, None], np.s_[i0:i1])

    def sample(self, rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
        """V_total on the sub-grid rows x cols (what a decimated display needs), +inf where blocked."""
        rows, cols = np.asarray(rows), np.asarray(cols)
        if "potential" in self.__dict__:
            return self.__dict__["potential"][np.ix_(rows, cols)]
        return self._v_total(self.xs[cols][None, :], self.ys[rows][:, None], np.ix_(rows, cols))

    def _v_total(self, x: np.ndarray, y: np.ndarray, index) -> np.ndarray:
        """V_total at nodes (x, y) whose grid index is `index` (broadcast), +inf where blocked."""
        out = goal_start_terms(x, y, *self.attractor, *self.repeller)
        if self.obstacle_term is not None:
            out += self.obstacle_term[index]  # eq. 2, summed (eq. 4)
        out[self.blocked[index]] = np.inf
        return out

    def node_xy(self, ij: np.ndarray) -> np.ndarray:
        ij = np.asarray(ij).reshape(-1, 2)
        return np.column_stack([self.xs[ij[:, 1]], self.ys[ij[:, 0]]])


def grid_spacing(xs: np.ndarray, ys: np.ndarray, default: float = 1.0) -> tuple[float, float]:
    """(dx, dy) of a grid's node coordinates (`default` along an axis with a single node)."""
    return (float(xs[1] - xs[0]) if len(xs) > 1 else default, float(ys[1] - ys[0]) if len(ys) > 1 else default)


Grid = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]  # xs, ys, blocked, component labels


class GridMemo:
    """The DAPF work that depends only on bounds, obstacles and parameters, kept across plans
    (one per PlanCache, emptied with it): grid spacings, grids, portals, perimeter points and
    obstacle terms. Each `*_of` method returns the kept value or computes and keeps it.
    """

    def __init__(self) -> None:
        self._spacings: dict[tuple[float | None, int], tuple[float, str]] = {}
        self._grids: dict[float, Grid] = {}
        self._portals: dict[float, tuple[list, np.ndarray]] = {}
        self._points: dict[tuple[float, int | None], tuple[np.ndarray, int]] = {}
        self._terms: dict[tuple, np.ndarray] = {}
        self.route: tuple[tuple, np.ndarray] | None = None  # (start, goal) and the exact route between them
        self.route_graph: Any = None  # the VisibilityGraph the route came from (kept for the goal's descent)
        self.necks: dict[float, np.ndarray] = {}  # neck waypoints for pull-through, by neck width
        self.neck_graphs: dict[tuple, Any] = {}  # neck points as grid vertices (gridpath.py), by grid

    def spacing_of(self, params: FieldParams, compute: Callable[[], tuple[float, str]]) -> tuple[float, str]:
        """(dh, why) for these parameters' dh and cell cap."""
        return _kept(self._spacings, (params.dh, params.max_cells), compute)

    def grid_of(self, dh: float, compute: Callable[[], Grid]) -> Grid:
        return _kept(self._grids, float(dh), compute)

    def portals_of(self, dh: float, compute: Callable[[], tuple[list, np.ndarray]]) -> tuple[list, np.ndarray]:
        """(portals, merged labels) of the grid with spacing dh."""
        return _kept(self._portals, float(dh), compute)

    def points_of(self, dh: float, p: int | None, compute: Callable[[], tuple[np.ndarray, int]]) -> tuple[np.ndarray, int]:
        """(perimeter points, points per obstacle) for spacing dh and the parameter p."""
        return _kept(self._points, (float(dh), p), compute)

    def term_of(self, key: tuple, compute: Callable[[], np.ndarray]) -> np.ndarray:
        """The summed obstacle term for a grid and kernel described by `key`."""
        return _kept(self._terms, key, compute)


def _kept(store: dict, key, compute):
    if key not in store:
        store[key] = compute()
    return store[key]


def rule_dh(scenario: Scenario, free_space: FreeSpace, params: FieldParams) -> tuple[float, str]:
    """Grid spacing from eq. 5 (read as 0.085 * 3500 / O) and its clamps; returns (dh, why)."""
    diag = math.hypot(scenario.width, scenario.height)
    floor = math.sqrt(scenario.width * scenario.height / params.max_cells)
    if params.dh is not None:
        return max(float(params.dh), floor), "given" if params.dh >= floor else "given, raised to the cell cap"
    n = len(scenario.obstacles)
    dh, why = diag / 150.0, "cap diag/150"
    # Eq. 5 is in the paper's units (a 750 x 750 space): scaled with the scene.
    unit = math.sqrt(scenario.width * scenario.height) / 750.0
    if n and 0.085 * 3500.0 / n * unit < dh:
        dh, why = 0.085 * 3500.0 / n * unit, "eq. 5: 0.085*3500/O" + (f", x{unit:.3g} for the scene's size" if unit != 1 else "")
    gap = narrowest_gap(free_space, search=2.5 * dh)
    if gap is not None and gap / 2.5 < dh:
        # Refined for a gap, but not beyond GAP_CELLS nodes: narrower necks are portals.
        gap_floor = math.sqrt(scenario.width * scenario.height / min(GAP_CELLS, params.max_cells))
        if gap / 2.5 >= gap_floor:
            dh, why = gap / 2.5, f"narrowest gap {gap:.3g}"
        elif gap_floor < dh:
            dh, why = gap_floor, f"narrowest gap {gap:.3g}, held at {GAP_CELLS} cells (narrower necks are portals)"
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
    the footprint (their exact Minkowski sum with the cell box, a hair larger). Convex parts are
    filled row by row from their grown interval on each grid row; other parts go through
    shapely in one vectorised call.
    """
    union = free_space.obstacles
    blocked = np.zeros((len(ys), len(xs)), dtype=bool)
    if union.is_empty:
        return blocked
    hx, hy = (d / 2 * (1 + 1e-9) for d in grid_spacing(xs, ys, default=0.0))
    fast = hints.box_test(union)  # a grid map answers from its cells
    if fast is not None:
        return np.asarray(fast(xs, ys, hx, hy), dtype=bool)
    parts = [g for g in getattr(union, "geoms", [union]) if not g.is_empty]
    rings = [np.asarray(part.exterior.coords)[:-1] for part in parts]
    convex = _convex(rings) & (shapely.get_num_interior_rings(parts) == 0)
    other = [part for part, ok in zip(parts, convex) if not ok]
    convex_rings = [ring for ring, ok in zip(rings, convex) if ok]
    if convex_rings:
        _stamp_convex(blocked, xs, ys, convex_rings, hx, hy)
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


def _convex(rings: list[np.ndarray]) -> np.ndarray:
    """(len(rings),) bool: does each closed ring (no repeated end point) turn one way only?"""
    p0, p1, sizes, first = _ring_edges(rings)
    d = p1 - p0
    e = d[np.r_[np.arange(1, len(d)), 0]]  # the edge after each one, within its ring:
    e[first + sizes - 1] = d[first]  # a ring's last edge is followed by its first
    cross = d[:, 0] * e[:, 1] - d[:, 1] * e[:, 0]
    ring = np.repeat(np.arange(len(rings)), sizes)
    left = np.bincount(ring, cross < 0, minlength=len(rings)) == 0
    right = np.bincount(ring, cross > 0, minlength=len(rings)) == 0
    return left | right


def _ring_edges(rings: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """All rings' edges in a row: (start points, end points, ring sizes, each ring's first edge)."""
    sizes = np.array([len(r) for r in rings])
    first = np.cumsum(sizes) - sizes
    p0 = np.concatenate(rings)
    nxt = np.arange(1, len(p0) + 1)
    nxt[first + sizes - 1] = first  # each ring's closing edge returns to its first vertex
    return p0, p0[nxt], sizes, first


def _stamp_convex(blocked: np.ndarray, xs: np.ndarray, ys: np.ndarray, rings: list[np.ndarray], hx: float, hy: float) -> None:
    """Mark the nodes whose box [-hx, hx] x [-hy, hy] meets one of the convex polygons `rings`.

    Scanlines, all parts and rows at once: on the row at height y the grown polygon spans
    [min xl - hx, max xr + hx], xl/xr the polygon's left/right ends over heights y - hy .. y + hy;
    for a convex polygon those extremes lie at the two heights or at its leftmost/rightmost
    vertex. Each row's span goes into a difference array; one cumulative sum fills them.
    """
    p0, p1, sizes, first = _ring_edges(rings)
    ymin = np.minimum.reduceat(p0[:, 1], first)
    ymax = np.maximum.reduceat(p0[:, 1], first)
    left = first + np.array([np.argmin(r[:, 0]) for r in rings])
    right = first + np.array([np.argmax(r[:, 0]) for r in rings])
    i0, i1 = np.searchsorted(ys, ymin - hy, "left"), np.searchsorted(ys, ymax + hy, "right")
    rows = np.maximum(i1 - i0, 0)
    poly = np.repeat(np.arange(len(rings)), rows)
    if not len(poly):
        return
    row = i0[poly] + np.arange(len(poly)) - np.repeat(np.cumsum(rows) - rows, rows)
    y_lo = np.clip(ys[row] - hy, ymin[poly], ymax[poly])
    y_hi = np.clip(ys[row] + hy, ymin[poly], ymax[poly])
    xl, xr = np.full(len(poly), np.inf), np.full(len(poly), -np.inf)
    for m in range(int(sizes.max())):  # edge m of each ring (shorter rings repeat their last one)
        e = first[poly] + np.minimum(m, sizes[poly] - 1)
        ax, ay, bx, by = p0[e, 0], p0[e, 1], p1[e, 0], p1[e, 1]
        flat = ay == by
        slope = np.where(flat, 0.0, (bx - ax) / np.where(flat, 1.0, by - ay))
        for y in (y_lo, y_hi):
            spans = (np.minimum(ay, by) <= y) & (y <= np.maximum(ay, by))
            x = ax + (y - ay) * slope
            xl = np.where(spans, np.minimum(xl, np.where(flat, np.minimum(ax, bx), x)), xl)
            xr = np.where(spans, np.maximum(xr, np.where(flat, np.maximum(ax, bx), x)), xr)
    for vertex, pick, out in ((left, np.minimum, xl), (right, np.maximum, xr)):
        vx, vy = p0[vertex[poly], 0], p0[vertex[poly], 1]
        within = (y_lo <= vy) & (vy <= y_hi)
        out[within] = pick(out[within], vx[within])
    j0 = np.searchsorted(xs, xl - hx, "left")
    j1 = np.searchsorted(xs, xr + hx, "right")
    keep = j0 < j1
    width = len(xs) + 1
    size = len(ys) * width
    diff = np.bincount(row[keep] * width + j0[keep], minlength=size) - np.bincount(row[keep] * width + j1[keep], minlength=size)
    blocked |= np.cumsum(diff.reshape(len(ys), width), axis=1)[:, :-1] > 0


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
    rings = [np.asarray(ring, dtype=float) for ring in scenario.obstacles]
    p0, p1, sizes, edge_first = _ring_edges(rings)
    edge = np.hypot(*(p1 - p0).T)
    ring_of_edge = np.repeat(np.arange(len(rings)), sizes)
    lengths = np.bincount(ring_of_edge, edge, minlength=len(rings))
    counts = np.full(len(rings), per_obstacle) if per_obstacle else np.maximum(4, np.ceil(lengths / spacing)).astype(np.int64)
    owner = np.repeat(np.arange(len(rings)), counts)
    first = np.concatenate([[0], np.cumsum(counts)[:-1]])
    along = (np.arange(len(owner)) - first[owner]) * (lengths / counts)[owner]  # 0, L/n, 2L/n ... along each ring
    # The edge each sample falls on, by its distance from the first ring's start (rings in a row).
    edge_end = np.cumsum(edge)
    position = (np.cumsum(lengths) - lengths)[owner] + along
    k = np.clip(np.searchsorted(edge_end, position, "right"), edge_first[owner], edge_first[owner] + sizes[owner] - 1)
    t = (position - (edge_end[k] - edge[k])) / np.where(edge[k] > 0, edge[k], 1.0)
    points = p0[k] + np.clip(t, 0.0, 1.0)[:, None] * (p1[k] - p0[k])
    return points, int(round(float(np.mean(counts))))


@lru_cache(maxsize=8)
def _kernel_spectrum(ny: int, nx: int, dx: float, dy: float, clamp: float, cutoff: float, fast: tuple[int, int]):
    """rfft2 of the 1/r kernel on the padded grid (r >= clamp; 0 beyond cutoff if finite)."""
    from scipy import fft as sfft  # only the full-range field needs it (and it costs start-up time)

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
    range (up to 15 x 15 taps): the kernel added around each source cell (compiled), cheaper
    than any FFT or dense correlation since sources are sparse.
    """
    ny, nx = counts.shape
    ry, rx = (int(math.ceil(cutoff / dy)), int(math.ceil(cutoff / dx))) if math.isfinite(cutoff) else (ny, nx)
    if (2 * ry + 1) * (2 * rx + 1) <= 225 and cutoff < 0.25 * max(nx * dx, ny * dy):
        oy, ox = np.mgrid[-ry : ry + 1, -rx : rx + 1]
        r = np.maximum(np.hypot(oy * dy, ox * dx), clamp)
        weight = np.where(r < cutoff, 1.0 / r - 1.0 / cutoff, 0.0)
        ii, jj = np.nonzero(counts)
        out = np.zeros(counts.shape)
        _scatter(ii, jj, counts[ii, jj].astype(np.float64), weight, out)
        return out
    from scipy import fft as sfft

    fast = (sfft.next_fast_len(2 * ny - 1, real=True), sfft.next_fast_len(2 * nx - 1, real=True))
    spectrum = _kernel_spectrum(ny, nx, dx, dy, clamp, cutoff, fast)
    out = sfft.irfft2(sfft.rfft2(counts, s=fast) * spectrum, s=fast)
    return out[:ny, :nx]


@njit(cache=True, nogil=True)
def _scatter(ii, jj, counts, weight, out):
    """out[i + di, j + dj] += count * weight[di, dj] around each source (i, j), clipped to the grid."""
    ry, rx = weight.shape[0] // 2, weight.shape[1] // 2
    ny, nx = out.shape
    for k in range(len(ii)):
        i, j, c = ii[k], jj[k], counts[k]
        for a in range(max(0, i - ry), min(ny, i + ry + 1)):
            for b in range(max(0, j - rx), min(nx, j + rx + 1)):
                out[a, b] += c * weight[a - i + ry, b - j + rx]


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
    memo: GridMemo | None = None,
) -> Field:
    """V_total on the grid (eqs. 1-4) with gains from eqs. 7-9 unless overridden.

    `attractor` is where r_g is measured from (default: the goal; DAPF passes the goal's grid
    node so that node is the field's minimum and the descent ends exactly there); `repeller`
    likewise for r_r and the start. `memo` (kept with the obstacles, see PlanCache)
    keeps the obstacle term, which does not change when only start or goal move.
    """
    if params.field not in ("short", "paper"):
        raise ValueError(f"field: unknown preset {params.field!r} (known: short, paper)")
    why = dh_rule
    if dh is None:
        dh, why = rule_dh(scenario, free_space, params)
    xs, ys, blocked = grid if grid is not None else make_grid(scenario, free_space, dh)
    dx, dy = grid_spacing(xs, ys, default=dh)
    diag = math.hypot(scenario.width, scenario.height)
    n_obs = len(scenario.obstacles)
    memo = memo if memo is not None else GridMemo()
    points, p = memo.points_of(dh, params.p, lambda: perimeter_points(scenario, dh, params.p))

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

    goal_x, goal_y = attractor if attractor is not None else scenario.goal
    start_x, start_y = repeller if repeller is not None else scenario.start
    clamp = dh / 2.0
    term = None
    if len(points) and obstacle_gain:
        def term_now() -> np.ndarray:
            j = np.rint((points[:, 0] - xs[0]) / dx).astype(np.int64)
            i = np.rint((points[:, 1] - ys[0]) / dy).astype(np.int64)
            keep = (i >= 0) & (i < len(ys)) & (j >= 0) & (j < len(xs))
            counts = np.bincount(i[keep] * len(xs) + j[keep], minlength=len(ys) * len(xs)).reshape(len(ys), len(xs))
            return obstacle_gain * repulsion(counts.astype(float), dx, dy, clamp, cutoff)  # eq. 2, summed

        key = (float(dx), float(dy), len(xs), len(ys), params.p, float(obstacle_gain), cutoff)
        term = memo.term_of(key, term_now)
    used = dict(
        field=params.field, dh=float(dh), dh_rule=why, p=p, k_g=k_g, k_o=k_o, k_r=k_r,
        obstacle_gain=obstacle_gain, cutoff_cells=params.cutoff_cells if params.field == "short" else None,
        grid=[len(xs), len(ys)],
    )
    return Field(xs, ys, blocked, used, (float(k_g), float(goal_x), float(goal_y)),
                 (float(k_r), float(start_x), float(start_y), float(clamp)), term)
