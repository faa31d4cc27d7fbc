"""Hundreds of seeded random scenes, many with touching obstacles: every path is checked
segment by segment against the exact polygons, and "found" against the test's own
reachability computed with shapely."""

import numpy as np
import pytest
import shapely
from shapely.geometry import Point, Polygon, box

from dapf_core.run.plan import plan
from dapf_core.scenarios.params import FieldParams
from dapf_core.scenarios.random import random_scenario
from dapf_core.scenarios.scenario import scenario_from_dict

from .conftest import assert_path_valid, obstacle_union

SIZE = 100.0


def reachable(scenario) -> bool:
    """Start and goal in one part of the closed free space: the free region's polygons, joined
    wherever their closures meet (a pinch point between obstacles touching at a corner)."""
    union = shapely.unary_union([Polygon(r) for r in scenario.obstacles])
    region = box(*scenario.bounds).difference(union)
    parts = list(getattr(region, "geoms", [region]))
    label = list(range(len(parts)))

    def find(i):
        while label[i] != i:
            i = label[i]
        return i

    for i in range(len(parts)):
        for j in range(i):
            if parts[i].intersects(parts[j]):
                label[find(i)] = find(j)
    at_start = {find(k) for k, p in enumerate(parts) if p.covers(Point(scenario.start))}
    at_goal = {find(k) for k, p in enumerate(parts) if p.covers(Point(scenario.goal))}
    return bool(at_start & at_goal)


def integer_rectangles(rng):
    """Axis-aligned rectangles on a coarse integer lattice: shared edges, corner touches
    (pinch points) and overlaps are common, and so are walled-off pockets."""
    rings = []
    for _ in range(rng.integers(4, 26)):
        x0, y0 = rng.integers(0, 19, size=2)
        w, h = rng.integers(1, 6, size=2)
        x1, y1 = min(x0 + w, 20), min(y0 + h, 20)
        rings.append([[x0 * 5.0, y0 * 5.0], [x1 * 5.0, y0 * 5.0], [x1 * 5.0, y1 * 5.0], [x0 * 5.0, y1 * 5.0]])
    return rings


def corner_chains(rng):
    """Diagonal chains of squares touching corner to corner: walls whose only gaps are pinches."""
    rings = []
    for _ in range(rng.integers(1, 4)):
        side = float(rng.integers(5, 15))
        x, y = float(rng.integers(0, 30)), float(rng.integers(0, 30))
        step = (side, side) if rng.random() < 0.5 else (side, -side)
        for _ in range(rng.integers(3, 9)):
            if 0 <= x and x + side <= SIZE and 0 <= y and y + side <= SIZE:
                rings.append([[x, y], [x + side, y], [x + side, y + side], [x, y + side]])
            x, y = x + step[0], y + step[1]
    return rings + integer_rectangles(rng)[: rng.integers(0, 6)]


def pens(rng):
    """A pen of four walls around a random spot: sealed (overlapping walls), sealed but for
    corner pinches (walls touching only at their ends), or with a gap; plus clutter."""
    x0, y0 = rng.uniform(5, 60, size=2)
    x1, y1 = x0 + rng.uniform(15, 35), y0 + rng.uniform(15, 35)
    t = float(rng.uniform(1, 4))
    mode = rng.integers(0, 3)
    over = t if mode == 0 else 0.0  # sealed walls overlap at the corners; pinched ones meet at a point
    walls = [
        [[x0 - over, y0 - t], [x1 + over, y0 - t], [x1 + over, y0], [x0 - over, y0]],  # bottom
        [[x0 - over, y1], [x1 + over, y1], [x1 + over, y1 + t], [x0 - over, y1 + t]],  # top
        [[x0 - t, y0], [x0, y0], [x0, y1], [x0 - t, y1]],  # left
        [[x1, y0], [x1 + t, y0], [x1 + t, y1], [x1, y1]],  # right
    ]
    if mode == 1:  # pinched: move the side walls out so they touch the others only at corners
        walls[2] = [[x0 - 2 * t, y0], [x0 - t, y0], [x0 - t, y1], [x0 - 2 * t, y1]]
        walls[3] = [[x1 + t, y0], [x1 + 2 * t, y0], [x1 + 2 * t, y1], [x1 + t, y1]]
        walls[0] = [[x0 - t, y0 - t], [x1 + t, y0 - t], [x1 + t, y0], [x0 - t, y0]]
        walls[1] = [[x0 - t, y1], [x1 + t, y1], [x1 + t, y1 + t], [x0 - t, y1 + t]]
    if mode == 2:  # a gap in the right wall
        walls[3] = [[x1, y0], [x1 + t, y0], [x1 + t, (y0 + y1) / 2 - 1], [x1, (y0 + y1) / 2 - 1]]
    return walls + float_polygons(rng)[: rng.integers(0, 8)]


def float_polygons(rng):
    """Random triangles and quadrilaterals anywhere, overlapping freely."""
    rings = []
    for _ in range(rng.integers(3, 30)):
        cx, cy = rng.uniform(0, SIZE, size=2)
        k = int(rng.integers(3, 5))
        angles = np.sort(rng.uniform(0, 2 * np.pi, size=k))
        radii = rng.uniform(3, 15, size=k)
        pts = np.column_stack([cx + radii * np.cos(angles), cy + radii * np.sin(angles)])
        pts = np.clip(pts, 0, SIZE)
        if Polygon(pts).is_valid and Polygon(pts).area > 1:
            rings.append(pts.tolist())
    return rings


def free_point(rng, union):
    for _ in range(1000):
        p = rng.uniform(0, SIZE, size=2)
        if rng.random() < 0.15:
            p = np.round(p / 5) * 5  # on lattice lines and corners: on obstacle boundaries
        # Not inside, and not on the bounds under an obstacle flush with them (the loader refuses it).
        if not union.contains(Point(p)) and box(0, 0, SIZE, SIZE).difference(union).covers(Point(p)):
            return p.tolist()
    pytest.skip("no free point")  # pragma: no cover - the generators never fill the square


def scene(seed):
    rng = np.random.default_rng(seed)
    kind = seed % 5
    if kind == 4:
        s = random_scenario(int(rng.integers(5, 60)), seed, size=SIZE, side=(3, 12), min_gap=float(rng.choice([0.5, 2])),
                            rotated=bool(seed % 8 == 3), endpoint_clearance=2)
        rings = [list(map(list, r)) for r in s.obstacles]
    else:
        rings = (integer_rectangles, corner_chains, float_polygons, pens)[kind](rng)
    union = shapely.unary_union([Polygon(r) for r in rings]) if rings else Polygon()
    goal = free_point(rng, union)
    if kind == 3 and rng.random() < 0.7:  # the pen's centre, between its bottom and top walls
        (bx, by), (_, ty) = (np.mean(r, axis=0) for r in rings[:2])
        if not union.contains(Point(bx, (by + ty) / 2)):
            goal = [float(bx), float((by + ty) / 2)]
    doc = {"name": f"random {seed}", "bounds": [0, 0, SIZE, SIZE], "obstacles": rings,
           "start": free_point(rng, union), "goal": goal}
    return scenario_from_dict(doc, source=f"seed {seed}")


@pytest.mark.parametrize("block", range(6))
def test_hundreds_of_random_scenes(block):
    """300 scenes in six blocks: each planner's path is valid, and found exactly when reachable."""
    counts = {"reachable": 0, "unreachable": 0}
    for seed in range(block * 50, block * 50 + 50):
        s = scene(seed)
        plans = plan(s, FieldParams(max_cells=60_000))
        want = reachable(s)
        counts["reachable" if want else "unreachable"] += 1
        union = obstacle_union(s)
        for key in ("dapf", "pruned", "tight", "vg"):
            r = getattr(plans, key)
            assert r.found == want, f"seed {seed}: {key}: found {r.found}, reachable {want}: {r.reason}"
            if r.found:
                assert_path_valid(s, r.path, union)
        classic = plans.classic  # may stall where the goal is reachable, never claims an unreachable one
        assert not classic.found or want, f"seed {seed}: classic found an unreachable goal"
        if classic.found:
            assert_path_valid(s, classic.path, union)
        else:
            assert classic.reason, f"seed {seed}: classic gives no reason"
        if want:
            assert plans.tight.length <= plans.pruned.length + 1e-9 <= plans.dapf.length + 2e-9
            assert plans.tight.length >= plans.vg.length * (1 - 1e-9)
    assert counts["reachable"] >= 25  # the blocks exercise both answers, mostly reachable
