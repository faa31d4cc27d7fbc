"""The paper's potential field (eqs. 1-9) on the DAPF grid.

V_total = K_g r_g + K_r / r_r + sum over obstacle perimeter points of K_o / r_o  (eqs. 1-4).
The obstacle sum is a convolution of a point-count image with a 1/r kernel, done by FFT with
the kernel's spectrum cached per grid (a short cut-off kernel by direct correlation). The
goal and start terms (`goal_start_terms`, one formula) are evaluated where they are needed:
by rows or sub-grids for the surface (`Field.rows`, `Field.sample`), node by node in the
compiled descent. Two presets:

- ``paper``: eqs. 7-9 as printed (the README's Measured section says what it does to the paths).
- ``short`` (default): the same sources and the same K_o, with the kernel cut off after
  `cutoff_cells` cells (K_o (1/r - 1/R) for r < R, 0 beyond) and scaled so that one cell of
  repulsion next to an edge is worth about one cell of attraction, so obstacles shape the
  descent only near them.

The grid is `grid.py`, its spacing dh `spacing.py`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property, lru_cache

import numpy as np
from numba import njit

from ..geometry.freespace import FreeSpace
from ..scenarios.params import FieldParams
from ..scenarios.scenario import Scenario
from .grid import grid_spacing, make_grid, ring_edges
from .memo import GridMemo
from .spacing import rule_dh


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










def perimeter_points(scenario: Scenario, spacing: float, per_obstacle: int | None) -> tuple[np.ndarray, int]:
    """Points along every obstacle's perimeter: about one per `spacing` (at least 4 each).

    With `per_obstacle` set, each obstacle gets exactly that many (eq. 6 for a square).
    Returns the points and the mean count per obstacle (the p of eq. 8).
    """
    if not scenario.obstacles:
        return np.zeros((0, 2)), 0
    rings = [np.asarray(ring, dtype=float) for ring in scenario.obstacles]
    p0, p1, sizes, edge_first = ring_edges(rings)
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
