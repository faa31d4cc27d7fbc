"""Contour lines and trap basins of the surface (dapf.contours), against fields whose answer is
known: circles of x^2 + y^2, the saddle of x * y, and the U-trap's one local minimum and its rim."""

import numpy as np
from shapely.geometry import Point, Polygon

from dapf.contours import basins, contour_levels, contour_segments, rim_segments
from dapf.surface import contour_lines, rim_lines, surface_grid
from dapf_core import load_scenario, plan

from .conftest import STATIC

XS, YS = np.linspace(-2, 2, 81), np.linspace(-2, 2, 61)
X, Y = np.meshgrid(XS, YS)


def test_a_circle_contour_lies_on_its_circle_and_is_as_long():
    segs = contour_segments(XS, YS, X ** 2 + Y ** 2, [1.1])  # (1.0 would run through nodes)
    r = np.linalg.norm(segs.reshape(-1, 2), axis=1)
    assert np.allclose(r, 1.1 ** 0.5, atol=2e-3)
    assert abs(np.linalg.norm(segs[:, 1] - segs[:, 0], axis=1).sum() - 2 * np.pi * 1.1 ** 0.5) < 0.01
    # Closed: every end point is the end point of exactly one other segment.
    ends = np.round(segs.reshape(-1, 2), 9)
    _, counts = np.unique(ends, axis=0, return_counts=True)
    assert (counts == 2).all()


def test_a_saddle_gives_two_crossing_lines_and_levels_stay_inside_the_range():
    segs = contour_segments(XS, YS, X * Y, [0.5])
    assert len(segs) and np.allclose(segs[..., 0] * segs[..., 1], 0.5, atol=0.01)  # on the hyperbola
    assert (np.sign(segs[..., 0]) == np.sign(segs[..., 1])).all()  # its two branches, never across the saddle
    levels = contour_levels((2.0, 3.0), 4)
    assert np.allclose(levels, [2.2, 2.4, 2.6, 2.8]) and len(contour_levels(None)) == 0


def test_cells_under_an_obstacle_draw_no_contour():
    valid = ~((np.abs(X) < 0.5) & (np.abs(Y) < 1.5))
    segs = contour_segments(XS, YS, X ** 2 + Y ** 2, [0.25], valid)
    assert len(segs) == 0  # the circle of radius 0.5 runs under the blocked slab
    assert len(contour_segments(XS, YS, X ** 2 + Y ** 2, [2.0], valid)) > 0


def test_the_u_traps_basin_is_its_escaped_minimum_walled_in_and_rimmed_at_the_mouth():
    scenario = load_scenario(STATIC / "u_trap.json")
    plans = plan(scenario)
    grid = surface_grid(plans.field, 2.0)
    free = ~grid.blocked
    found = basins(grid.level, free)
    assert len(found) == 1  # the goal's own bowl is the lowest: no trap
    i, j, spill, mask = found[0]
    (mx, my), = plans.dapf.stats["minima"]
    assert (grid.xs[j], grid.ys[i]) == (mx, my)  # DAPF's escaped minimum
    # Below the spill level the basin is the U's inside and its mouth, never round the back wall.
    cup = Polygon([(200, 215), (405, 215), (405, 535), (200, 535)])
    gx, gy = np.meshgrid(grid.xs, grid.ys)
    assert all(cup.contains(Point(x, y)) for x, y in zip(gx[mask], gy[mask]))
    # Independently: flooding from the minimum joins the goal's region just above the spill, not below.
    from scipy import ndimage

    field = np.where(free, grid.level, np.inf)
    goal = np.unravel_index(np.argmin(field), field.shape)
    for level, joined in ((spill - 0.005, False), (spill + 0.005, True)):
        labels, _ = ndimage.label(field <= level)
        assert bool(labels[i, j] == labels[goal]) is joined
    rim = rim_segments(grid.xs, grid.ys, grid.level, mask, spill, free)
    assert len(rim) and np.all(rim[..., 0] < 270)  # across the mouth, left of the cup's opening
    assert np.array_equal(rim_lines(grid), rim)
    lines = contour_lines(grid)
    inside = Polygon([(255, 260), (395, 260), (395, 490), (255, 490)])
    assert sum(inside.contains(Point(*p)) for p in lines.reshape(-1, 2)) > 50  # nested lines in the bowl
