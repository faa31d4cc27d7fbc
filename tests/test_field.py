"""The potential field against a direct evaluation of eqs. 1-4, node by node."""

import math

import numpy as np
import pytest
import shapely
from numba import njit

from dapf_core.descent.walk import node_value
from dapf_core.field.potential import compute_field, perimeter_points
from dapf_core.geometry.freespace import build_free_space
from dapf_core.scenarios.params import FieldParams
from dapf_core.scenarios.scenario import scenario_from_dict

SCENE = scenario_from_dict({
    "bounds": [0, 0, 90, 60], "start": [4, 5], "goal": [85, 55],
    "obstacles": [[[20, 10], [32, 10], [32, 24], [20, 24]],
                  [[50, 30], [64, 36], [58, 48]],
                  [[40, 5], [46, 5], [46, 12], [43, 16], [40, 12]]],
})


def direct_field(field, points):
    """Eqs. 1-4 summed in a plain loop over the (snapped) perimeter points."""
    used = field.used
    xs, ys = field.xs, field.ys
    dh = used["dh"]
    gx, gy = np.meshgrid(xs, ys)
    clamp = dh / 2
    gj = np.argmin(np.abs(xs - SCENE.goal[0]))
    gi = np.argmin(np.abs(ys - SCENE.goal[1]))
    sj = np.argmin(np.abs(xs - SCENE.start[0]))
    si = np.argmin(np.abs(ys - SCENE.start[1]))
    v = used["k_g"] * np.hypot(gx - xs[gj], gy - ys[gi])
    v += used["k_r"] / np.maximum(np.hypot(gx - xs[sj], gy - ys[si]), clamp)
    cutoff = used["cutoff_cells"] * dh if used["cutoff_cells"] else math.inf
    dx, dy = xs[1] - xs[0], ys[1] - ys[0]
    for px, py in points:
        nx_, ny_ = xs[int(round((px - xs[0]) / dx))], ys[int(round((py - ys[0]) / dy))]
        r = np.maximum(np.hypot(gx - nx_, gy - ny_), clamp)
        kernel = 1 / r if math.isinf(cutoff) else np.where(r < cutoff, 1 / r - 1 / cutoff, 0.0)
        v += used["obstacle_gain"] * kernel
    return v


@pytest.mark.parametrize("params", [
    FieldParams(field="paper", dh=1.0),                     # full-range 1/r, FFT
    FieldParams(field="short", dh=1.0),                     # 3-cell cutoff, direct correlation
    FieldParams(field="short", dh=1.0, cutoff_cells=9.0),   # long cutoff, FFT with a cut kernel
    FieldParams(field="short", dh=0.7, k_o=0.3, k_r=0.02),  # overridden gains, non-square cells
])
def test_field_equals_eqs_1_to_4_summed_directly(params):
    fs = build_free_space(SCENE)
    field = compute_field(SCENE, fs, params, attractor=None, repeller=None)
    # compute_field measures r_g and r_r from the exact goal and start unless told; the
    # direct sum measures them from the nearest nodes, so pass those explicitly.
    xs, ys = field.xs, field.ys
    goal_node = (float(xs[np.argmin(np.abs(xs - SCENE.goal[0]))]), float(ys[np.argmin(np.abs(ys - SCENE.goal[1]))]))
    start_node = (float(xs[np.argmin(np.abs(xs - SCENE.start[0]))]), float(ys[np.argmin(np.abs(ys - SCENE.start[1]))]))
    field = compute_field(SCENE, fs, params, attractor=goal_node, repeller=start_node)
    points, _ = perimeter_points(SCENE, field.used["dh"], params.p)
    want = direct_field(field, points)
    free = ~field.blocked
    assert free.sum() > 0.7 * free.size and np.isinf(field.potential[field.blocked]).all()
    np.testing.assert_allclose(field.potential[free], want[free], rtol=1e-9, atol=1e-12)


def test_perimeter_points_lie_on_the_rings_evenly():
    spacing = 1.5
    points, p = perimeter_points(SCENE, spacing, None)
    rings = [shapely.LinearRing(r) for r in SCENE.obstacles]
    dist = np.min([shapely.distance(ring, shapely.points(points)) for ring in rings], axis=0)
    assert dist.max() < 1e-9
    for ring in rings:  # about one point per spacing on each ring
        on = int((shapely.distance(ring, shapely.points(points)) < 1e-9).sum())
        assert math.ceil(ring.length / spacing) <= on <= math.ceil(ring.length / spacing) + 2
    fixed, p_fixed = perimeter_points(SCENE, spacing, 12)
    assert len(fixed) == 36 and p_fixed == 12


@njit
def _compiled_values(blocked, term, has_term, xs, ys, k_g, gx, gy, k_r, sx, sy, clamp):
    """Every node's potential as the compiled descent computes it (padded numbering)."""
    ny, nx = blocked.shape
    out = np.empty((ny, nx))
    for i in range(ny):
        for j in range(nx):
            out[i, j] = node_value(blocked, term, has_term, xs, ys, k_g, gx, gy, k_r, sx, sy, clamp, nx + 2,
                               (i + 1) * (nx + 2) + j + 1)
    return out


@pytest.mark.parametrize("params", [FieldParams(field="paper", dh=1.3), FieldParams(field="short", dh=0.9)])
def test_descent_values_equal_the_grid_bit_for_bit(params):
    """The compiled descent evaluates nodes one by one, the surface by rows: both must agree exactly."""
    fs = build_free_space(SCENE)
    field = compute_field(SCENE, fs, params, attractor=(85.1, 54.7), repeller=(4.2, 5.3))
    by_node = _compiled_values(field.blocked, field.obstacle_term, True, field.xs, field.ys, *field.attractor,
                               *field.repeller)
    ny, nx = field.shape
    assert np.isinf(by_node[field.blocked]).all() and np.isfinite(by_node[~field.blocked]).all()
    assert np.array_equal(by_node, field.rows(0, ny))
    rows, cols = np.arange(0, ny, 7), np.r_[np.arange(0, nx, 5), nx - 1]
    assert np.array_equal(field.sample(rows, cols), by_node[np.ix_(rows, cols)])  # before the full grid ...
    assert np.array_equal(field.potential, field.rows(0, ny)) and field.potential.shape == (ny, nx)
    assert np.array_equal(field.sample(rows, cols), by_node[np.ix_(rows, cols)])  # ... and after it
