"""Seeded random scenarios in the paper's setting (Section 4): 750 x 750, start and goal near
opposite corners, N non-overlapping squares (or rotated rectangles) of random size."""

from __future__ import annotations

import math

import numpy as np
import shapely
from shapely.geometry import Point, Polygon

from .scenario import Scenario

PAPER_SIZE = 750.0
MAX_COVER = 1.0  # the share of the grown square the obstacles' margins may need, on average
GIVE_UP = 50_000  # consecutive failed placements after which the square is taken to be full


def random_scenario(
    n_obstacles: int,
    seed: int,
    *,
    size: float = PAPER_SIZE,
    side: tuple[float, float] = (10.0, 30.0),
    min_gap: float = 4.0,
    rotated: bool = False,
    endpoint_clearance: float = 10.0,
    name: str | None = None,
) -> Scenario:
    """N obstacles placed by seeded rejection sampling, at least `min_gap` apart.

    Start and goal sit near the lower-left and upper-right corners with a small seeded jitter,
    at least `endpoint_clearance` from every obstacle. Squares are axis-aligned unless
    `rotated`, which gives rectangles (aspect 1-3) at random angles. Raises ValueError when the
    obstacles cannot be placed (too many for the space).
    """
    problem = placement_problem(n_obstacles, size=size, side=side, min_gap=min_gap, rotated=rotated)
    if problem:
        raise ValueError(f"n_obstacles: {problem}")
    rng = np.random.default_rng(seed)
    margin = 0.02 * size
    start = (margin + rng.uniform(0, margin), margin + rng.uniform(0, margin))
    goal = (size - margin - rng.uniform(0, margin), size - margin - rng.uniform(0, margin))
    keep_out = [Point(start).buffer(endpoint_clearance), Point(goal).buffer(endpoint_clearance)]

    placed: list[Polygon] = []
    rings: list[tuple[tuple[float, float], ...]] = []
    attempts = failed = 0
    while len(placed) < n_obstacles:
        attempts += 1
        failed += 1
        if attempts > 2000 * max(n_obstacles, 1) or failed > GIVE_UP:  # jammed: sampling would go on for minutes
            raise ValueError(f"n_obstacles: could not place {n_obstacles} obstacles of side {side} in {size:g} "
                             f"(placed {len(placed)})")
        s = rng.uniform(*side)
        if rotated:
            w, h = s, s * rng.uniform(1.0, 3.0)
            angle = rng.uniform(0, math.pi)
        else:
            w = h = s
            angle = 0.0
        cx, cy = rng.uniform(0, size), rng.uniform(0, size)
        corners = np.array([[-w, -h], [w, -h], [w, h], [-w, h]]) / 2.0
        c, si = math.cos(angle), math.sin(angle)
        pts = corners @ np.array([[c, si], [-si, c]]) + [cx, cy]
        pts = np.round(pts, 3)
        if pts.min() < 0 or pts.max() > size:
            continue
        poly = Polygon(pts)
        grown = poly.buffer(min_gap, join_style="mitre") if min_gap > 0 else poly
        if any(grown.intersects(k) for k in keep_out) or any(grown.intersects(o) for o in _near(placed, poly, min_gap)):
            continue
        placed.append(poly)
        failed = 0
        rings.append(tuple((float(x), float(y)) for x, y in pts))
    label = name or f"paper_n{n_obstacles}_s{seed}" + ("_rot" if rotated else "")
    return Scenario(label, (0.0, 0.0, float(size), float(size)), start, goal, tuple(rings))


def placement_problem(n_obstacles: int, size: float = PAPER_SIZE, side: tuple[float, float] = (10.0, 30.0),
                      min_gap: float = 4.0, rotated: bool = False) -> str | None:
    """Why `n_obstacles` cannot be placed (None if they may be), before any sampling.

    Obstacles at least `min_gap` apart have disjoint half-gap margins, each of area at least
    w h + gap (w + h), all inside the square grown by half a gap: so their expected total may not
    exceed (size + gap)^2. Beyond, say so at once; below it the sampler gives up once the square
    is jammed (GIVE_UP failures in a row), which random placement reaches well before.
    """
    if n_obstacles < 0:
        return f"must be >= 0, got {n_obstacles}"
    lo, hi = side
    aspect = 2.0 if rotated else 1.0  # the mean aspect of a rectangle (1 for squares)
    mean_square = (hi**3 - lo**3) / (3 * (hi - lo)) if hi > lo else lo * lo
    margin = mean_square * aspect + min_gap * (lo + hi) / 2 * (1 + aspect)
    room = MAX_COVER * (size + min_gap) ** 2
    if n_obstacles * margin > room:
        return (f"{n_obstacles} obstacles of side {lo:g}-{hi:g}, {min_gap:g} apart, cannot fit in {size:g} x {size:g} "
                f"(they would need {n_obstacles * margin / (size + min_gap) ** 2:.0%} of it; fewer than "
                f"{int(room / margin)} may)")
    return None


def _near(placed: list[Polygon], poly: Polygon, gap: float) -> list[Polygon]:
    if not placed:
        return []
    x0, y0, x1, y1 = poly.bounds
    bounds = shapely.bounds(placed)
    hit = (bounds[:, 0] <= x1 + gap) & (bounds[:, 2] >= x0 - gap) & (bounds[:, 1] <= y1 + gap) & (bounds[:, 3] >= y0 - gap)
    return [placed[k] for k in np.flatnonzero(hit)]
