"""Seeded scenes with necks narrower than any grid: the families DAPF must stay complete on.

Each family is built in a 750 x 750 unit frame and mapped by x -> shift + scale x (scale
1e-3 .. 1e6, shift up to 1e7), so one seed gives one scene at one scale and offset. Gap widths
are set in the mapped frame, some as a count of float steps (ulps) past an edge, so a gap one
ulp wide survives the mapping. Families:

- ``slit``: a wall spanning the bounds with one slit (straight, or bent into a Z) of random
  width, from one ulp to a few units, at a random offset; sometimes closed (width 0).
- ``rooms``: thin-walled rooms in a grid; each inner wall has a door 1-5 wide (sometimes much
  narrower) or none; optional clutter squares.
- ``pinch``: a wall of pieces meeting at one point (corner to corner, a nested piece sharing
  edges, or a triangle's apex on an edge, touching or some ulps short), spanning the bounds or
  leaving a far opening so the pinch is a shortcut.
- ``maze``: a perfect maze of thin walls on 4 x 4 to 10 x 10 cells, some walls ending a neck
  (ulps to 1 unit) short of the next one.
Registered in families.py (with the paper's families); the generated tests and
`benchmarks/necks.py` draw from there.
"""

from __future__ import annotations

import math

import numpy as np

from .scenario import Scenario, scenario_from_dict, scenario_to_dict

SIZE = 750.0


class _Frame:
    """The map from the unit frame to the scene's frame, and gaps measured past an edge."""

    def __init__(self, rng: np.random.Generator):
        self.scale = float(10.0 ** rng.uniform(-3, 6)) if rng.random() < 0.7 else 1.0
        self.shift = 0.0 if rng.random() < 0.4 else float(rng.choice([-1.0, 1.0]) * 10.0 ** rng.uniform(0, 7))

    def __call__(self, u: float) -> float:
        return self.shift + self.scale * u

    def past(self, u: float, gap: float | int) -> float:
        """The coordinate `gap` past f(u): an int counts ulps, a float is unit-frame width."""
        x = self(u)
        if isinstance(gap, int):
            for _ in range(gap):
                x = float(np.nextafter(x, math.inf))
            return x
        return self(u + gap)


def _gap(rng: np.random.Generator, wide: tuple[float, float] = (0.05, 3.0)) -> float | int:
    """A neck width: some ulps, a tiny width, or a few units (unit frame); sometimes 0 (closed)."""
    r = rng.random()
    if r < 0.1:
        return 0
    if r < 0.35:
        return int(rng.integers(1, 4))
    if r < 0.6:
        return float(10.0 ** rng.uniform(-7, -1))
    return float(rng.uniform(*wide))


def _rect(x0: float, y0: float, x1: float, y1: float) -> tuple[tuple[float, float], ...]:
    return ((x0, y0), (x1, y0), (x1, y1), (x0, y1))


def slit_scene(seed: int) -> Scenario:
    """A wall across the bounds with one straight or Z-bent slit (family ``slit``)."""
    rng = np.random.default_rng(seed)
    f = _Frame(rng)
    y0 = float(rng.uniform(250, 450))
    t = float(rng.uniform(0.5, 12.0))
    x0 = float(rng.uniform(40, 700))
    gap = _gap(rng)
    X0, Xw = f(x0), f.past(x0, gap)
    Y0, Y1, W = f(y0), f(y0 + t), f(SIZE)
    obstacles = []
    if rng.random() < 0.6:  # straight
        obstacles += [_rect(f(0), Y0, X0, Y1), _rect(Xw, Y0, W, Y1)]
    else:  # Z: up from x0, along to x1, up to the top
        x1 = float(rng.uniform(x0 + 1.0, min(x0 + 60.0, 740.0)))
        ym = y0 + t / 2.0
        Ym, Ymw = f(ym), f.past(ym, gap)
        X1, X1w = f(x1), f.past(x1, gap)
        obstacles += [
            _rect(f(0), Y0, X0, Y1),
            _rect(Xw, Y0, W, Ym),
            _rect(X0, Ymw, X1, Y1),
            _rect(X1w, Ym, W, Y1),
        ]
    start = (f(float(rng.uniform(10, 740))), f(float(rng.uniform(10, y0 - 5))))
    goal = (f(float(rng.uniform(10, 740))), f(float(rng.uniform(y0 + t + 5, 740))))
    return _scene(f"slit_s{seed}", f, obstacles, start, goal, rng, clutter=int(rng.integers(0, 30)))


def rooms_scene(seed: int) -> Scenario:
    """Thin-walled rooms, doors 1-5 wide or narrower, some walls closed (family ``rooms``)."""
    rng = np.random.default_rng(seed)
    f = _Frame(rng)
    rows, cols = int(rng.integers(2, 7)), int(rng.integers(2, 7))
    t = float(rng.uniform(0.3, 3.0))
    obstacles = []
    for horizontal in (True, False):
        lines, cells = (rows, cols) if horizontal else (cols, rows)
        for k in range(1, lines):
            c = SIZE * k / lines
            holes = []  # doors: (where along the line, width)
            for m in range(cells):
                lo, hi = SIZE * m / cells + t + 2.0, SIZE * (m + 1) / cells - t - 8.0
                if rng.random() < 0.2 or hi <= lo:
                    continue  # a closed wall
                a = float(rng.uniform(lo, hi))
                gap = _gap(rng, wide=(1.0, 5.0)) if rng.random() < 0.5 else float(rng.uniform(1.0, 5.0))
                holes.append((a, gap))
            ends: list[tuple[float, float]] = []
            cur = f(0.0)
            for a, gap in holes:
                ends.append((cur, f(a)))
                cur = f.past(a, gap)
            ends.append((cur, f(SIZE)))
            C0, C1 = f(c - t / 2), f(c + t / 2)
            for p, q in ends:
                if q <= p:
                    continue
                obstacles.append(_rect(p, C0, q, C1) if horizontal else _rect(C0, p, C1, q))
    def in_a_room() -> tuple[float, float]:
        r, c = int(rng.integers(rows)), int(rng.integers(cols))
        w, h = SIZE / cols, SIZE / rows
        return (f((c + float(rng.uniform(0.1, 0.9))) * w), f((r + float(rng.uniform(0.1, 0.9))) * h))

    start, goal = in_a_room(), in_a_room()
    return _scene(f"rooms_s{seed}", f, obstacles, start, goal, rng, clutter=int(rng.integers(0, 60)))


def pinch_scene(seed: int) -> Scenario:
    """A wall of pieces meeting at one point, the only way through or a shortcut (family ``pinch``)."""
    rng = np.random.default_rng(seed)
    f = _Frame(rng)
    y0 = float(rng.uniform(250, 450))
    t = float(rng.uniform(2.0, 40.0))
    xp = float(rng.uniform(60, 690))
    left = f(0.0) if rng.random() < 0.6 else f(float(rng.uniform(5, 40)))  # a far opening: optional pinch
    W = f(SIZE)
    kind = rng.integers(0, 3)
    Y0, Yt, Y2 = f(y0), f(y0 + t), f(y0 + 2 * t)
    XP = f(xp)
    if kind == 0:  # corner to corner
        obstacles = [_rect(left, Y0, XP, Yt), _rect(XP, Yt, W, Y2)]
    elif kind == 1:  # nested: a block sharing edges with the left piece makes the corner
        a = f(xp - float(rng.uniform(1, 50)))
        obstacles = [
            _rect(left, Y0, XP, Yt),
            _rect(a, f(y0 + t / 3), XP, Yt),  # inside the left piece, sharing its top and right edges
            _rect(XP, Yt, W, Y2),
            _rect(XP, f(y0 + 1.5 * t), f(xp + float(rng.uniform(1, 50))), Y2),  # inside the right one
        ]
    else:  # a triangle's apex on (or some ulps short of) the left piece's right edge
        gap = int(rng.integers(0, 3)) if rng.random() < 0.8 else float(10.0 ** rng.uniform(-7, -1))
        apex = (f.past(xp, gap) if gap else XP, f(y0 + t / 2))
        obstacles = [
            _rect(left, Y0, XP, Yt),
            ((W, f(y0 - t)), (W, f(y0 + 2 * t)), apex),
        ]
    start = (f(float(rng.uniform(10, 740))), f(float(rng.uniform(10, y0 - t - 5))))
    goal = (f(float(rng.uniform(10, 740))), f(float(rng.uniform(y0 + 2 * t + 5, 740))))
    return _scene(f"pinch_s{seed}", f, obstacles, start, goal, rng, clutter=int(rng.integers(0, 30)))


def maze_scene(seed: int) -> Scenario:
    """A perfect maze (random depth-first tree) of thin walls, some ending a neck short of the
    next wall (family ``maze``)."""
    rng = np.random.default_rng(seed)
    f = _Frame(rng)
    k = int(rng.integers(4, 11))
    cell = SIZE / k
    t = float(rng.uniform(0.3, 2.0))
    open_walls: set[tuple[int, int, int, int]] = set()
    seen, stack = {(0, 0)}, [(0, 0)]
    while stack:
        r, c = stack[-1]
        nxt = [(r + dr, c + dc) for dr, dc in ((1, 0), (-1, 0), (0, 1), (0, -1))
               if 0 <= r + dr < k and 0 <= c + dc < k and (r + dr, c + dc) not in seen]
        if not nxt:
            stack.pop()
            continue
        n = nxt[int(rng.integers(len(nxt)))]
        open_walls.add((min(r, n[0]), min(c, n[1]), max(r, n[0]), max(c, n[1])))
        seen.add(n)
        stack.append(n)
    obstacles = []
    for r in range(k):
        for c in range(k):
            for r2, c2 in ((r + 1, c), (r, c + 1)):
                if r2 >= k or c2 >= k or (r, c, r2, c2) in open_walls:
                    continue
                lo, hi = -t / 2, cell + t / 2  # overlapping its neighbours at the junctions
                if rng.random() < 0.15:  # this wall stops a neck short of the junction
                    gap = _gap(rng, wide=(0.01, 1.0))
                    hi = cell - t / 2 - (gap if isinstance(gap, float) else 0.0)
                if r2 > r:  # the wall between rows r and r + 1
                    y = (r + 1) * cell
                    obstacles.append(_rect(f(c * cell + lo), f(y - t / 2), f(c * cell + hi), f(y + t / 2)))
                else:
                    x = (c + 1) * cell
                    obstacles.append(_rect(f(x - t / 2), f(r * cell + lo), f(x + t / 2), f(r * cell + hi)))
    start = (f(cell * float(rng.uniform(0.2, 0.8))), f(cell * float(rng.uniform(0.2, 0.8))))
    goal = (f(SIZE - cell * float(rng.uniform(0.2, 0.8))), f(SIZE - cell * float(rng.uniform(0.2, 0.8))))
    return _scene(f"maze_s{seed}", f, obstacles, start, goal, rng)


def _scene(name, f: _Frame, obstacles, start, goal, rng: np.random.Generator, clutter: int = 0) -> Scenario:
    """Validated scenario (bounds = the frame's 750 square) with `clutter` small squares that
    keep clear of start and goal."""
    obstacles = list(obstacles)
    for _ in range(clutter):
        cx, cy, s = (float(v) for v in (*rng.uniform(20, 730, 2), rng.uniform(4, 20)))
        box = _rect(f(cx - s / 2), f(cy - s / 2), f(cx + s / 2), f(cy + s / 2))
        margin = f.scale * 2.0
        if any(box[0][0] - margin <= p[0] <= box[2][0] + margin and box[0][1] - margin <= p[1] <= box[2][1] + margin
               for p in (start, goal)):
            continue
        obstacles.append(box)
    doc = {
        "name": name,
        "bounds": [f(0.0), f(0.0), f(SIZE), f(SIZE)],
        "start": list(start),
        "goal": list(goal),
        "obstacles": [[list(v) for v in ring] for ring in obstacles],
    }
    return scenario_from_dict(scenario_to_dict(scenario_from_dict(doc, source=name)), source=name)
