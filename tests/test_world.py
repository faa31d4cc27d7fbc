"""The pure geometry of the picture: rays on the surface, camera framing, draped paths, dashes."""

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from dapf.layers.base import dashes
from dapf.style import CAMERA_PRESETS, check_camera
from dapf.surface import drape, surface_grid
from dapf.world import fit_camera, project, ray_heightfield, to_scenario, to_scene
from dapf_core.field.potential import compute_field
from dapf_core.geometry.freespace import build_free_space
from dapf_core.scenarios.params import FieldParams
from dapf_core.scenarios.scenario import load_scenario

from .conftest import STATIC, examples


def bilinear(xs, ys, z, x, y):
    from scipy.interpolate import RegularGridInterpolator

    return float(RegularGridInterpolator((ys, xs), z)([[y, x]])[0])


@settings(max_examples=examples(200), deadline=None)
@given(st.floats(0.5, 9.5), st.floats(0.5, 7.5), st.floats(0.2, 1.0), st.floats(-1.0, 1.0), st.floats(0.3, 1.0))
def test_a_ray_through_a_surface_point_hits_it_first(x, y, tilt, turn, height):
    xs, ys = np.linspace(0, 10, 41), np.linspace(0, 8, 33)
    gx, gy = np.meshgrid(xs, ys)
    z = height * (1 + np.sin(gx) * np.cos(gy))
    target = np.array([x, y, bilinear(xs, ys, z, x, y)])
    direction = np.array([np.sin(turn) * tilt, np.cos(turn) * tilt, -1.0])
    origin = target - 20 * direction
    hit = ray_heightfield(origin, direction, xs, ys, z)
    assert hit is not None
    assert hit[2] == pytest.approx(bilinear(xs, ys, z, hit[0], hit[1]), abs=1e-6)  # on the surface
    # It is the first crossing: between the origin and the hit the ray stays above the sheet.
    for t in np.linspace(0, 1, 200, endpoint=False):
        p = origin + t * (hit - origin)
        if 0 <= p[0] <= 10 and 0 <= p[1] <= 8:
            assert p[2] >= bilinear(xs, ys, z, p[0], p[1]) - 1e-6
    if np.linalg.norm(hit - target) > 1e-4:  # another, nearer crossing: the target is hidden behind it
        assert np.linalg.norm(hit - origin) < np.linalg.norm(target - origin)


def test_a_ray_that_misses_the_surface_says_so():
    xs, ys = np.linspace(0, 10, 11), np.linspace(0, 10, 11)
    z = np.ones((11, 11))
    assert ray_heightfield([5, 5, 5], [0, 0, 1], xs, ys, z) is None  # upwards
    assert ray_heightfield([20, 20, 5], [1, 0, -1], xs, ys, z) is None  # beside the grid
    assert ray_heightfield([5, 5, 5], [0, 0, -1], xs, ys, z) == pytest.approx([5, 5, 1])


@pytest.mark.parametrize("preset", list(CAMERA_PRESETS))
@pytest.mark.parametrize("covered", [0, 340])
def test_the_framed_scene_fills_the_canvas_beside_the_panel(preset, covered):
    corners = np.array([[x, y, z] for x in (0, 10) for y in (0, 7) for z in (0, 2.45)])
    spec = CAMERA_PRESETS[preset]
    look, eye = fit_camera(corners, spec.view_from, spec.fov, 1280, 720, area=(0, 0, 1280 - covered, 720))
    px = project(corners, eye, look, (0, 0, 1), spec.fov, 1280, 720)
    visible = 1280 - covered
    assert px[:, 0].min() >= 0 and px[:, 0].max() <= visible  # nothing under the panel
    assert px[:, 1].min() >= 0 and px[:, 1].max() <= 720
    assert (px[:, 0].min() + px[:, 0].max()) / 2 == pytest.approx(visible / 2, abs=3)  # centred in what is seen
    span = np.ptp(px, axis=0)
    assert span[0] > 0.8 * visible or span[1] > 0.8 * 720  # and filling it


def test_the_plan_view_is_nearly_orthographic():
    spec = CAMERA_PRESETS[check_camera("top")]  # "top" is the plan view's old name
    corners = np.array([[x, y, z] for x in (0, 10) for y in (0, 10) for z in (0, 2.45)])
    look, eye = fit_camera(corners, spec.view_from, spec.fov, 1000, 1000)
    low, high = project(corners[corners[:, 2] == 0], eye, look, (0, 0, 1), spec.fov, 1000, 1000), \
        project(corners[corners[:, 2] > 0], eye, look, (0, 0, 1), spec.fov, 1000, 1000)
    assert np.abs(low - high).max() < 0.04 * np.ptp(low)  # a tall box's top lies over its bottom
    with pytest.raises(ValueError, match="fisheye"):
        check_camera("fisheye")


def test_surface_heights_meet_the_draped_paths_and_fill_under_obstacles():
    s = load_scenario(STATIC / "u_trap.json")
    fs = build_free_space(s)
    field = compute_field(s, fs, FieldParams(dh=5.0))
    grid = surface_grid(field, 2.0, max_side=60)
    assert np.isfinite(grid.z).all() and grid.z.min() >= 0 and grid.z.max() <= 2.0
    # Under the U the sheet continues at its neighbours' height instead of jumping to the top.
    inside = (grid.xs > 405) & (grid.xs < 425)
    rows = (grid.ys > 300) & (grid.ys < 450)
    assert grid.z[np.ix_(rows, inside)].max() < 2.0
    path = np.array([s.start, (300.0, 600.0), s.goal])
    pts = drape(path, grid, 0.05)
    assert tuple(pts[0, :2]) == tuple(s.start) and tuple(pts[-1, :2]) == tuple(s.goal)
    assert np.allclose(pts[:, 2], grid.height_at(pts[:, :2]) + 0.05)
    assert np.diff(pts[:, :2], axis=0).__abs__().max() <= grid.spacing  # cut finely enough to follow the sheet
    flat = drape(path, None, 0.05)
    assert np.allclose(flat[:, 2], 0.05) and len(flat) == 3


def test_dashes_keep_about_the_on_fraction_of_a_line():
    pts = np.column_stack([np.linspace(0, 10, 2001), np.zeros(2001), np.zeros(2001)])
    segs = dashes(pts, 0.2, 0.1)
    assert len(segs) / 2000 == pytest.approx(2 / 3, abs=0.02)
    assert segs[:, :, 0].min() == 0 and segs[:, :, 0].max() <= 10


def test_scene_and_scenario_coordinates_round_trip():
    b = (-50.0, 20.0, 450.0, 270.0)
    pts = np.array([[-50.0, 20.0], [450.0, 270.0], [100.0, 100.0]])
    scene = to_scene(b, pts)
    assert scene[1].tolist() == [10.0, 5.0]
    assert np.allclose([to_scenario(b, p) for p in scene], pts)
