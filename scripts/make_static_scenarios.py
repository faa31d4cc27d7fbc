"""Write the curated scenarios of static_scenarios/ (run from the repository root)."""

from pathlib import Path

from dapf_core.scenarios.random import random_scenario
from dapf_core.scenarios.scenario import Scenario, save_scenario, scenario_from_dict

OUT = Path(__file__).resolve().parent.parent / "static_scenarios"
B = [0, 0, 750, 750]


def rect(x0, y0, x1, y1):
    return [[x0, y0], [x1, y0], [x1, y1], [x0, y1]]


def make(name, description, start, goal, obstacles, bounds=B):
    doc = {"name": name, "description": description, "bounds": bounds, "start": start, "goal": goal,
           "obstacles": obstacles}
    return scenario_from_dict(doc, source=name)  # validates


def curated() -> list[Scenario]:
    out = []
    for n, seed in ((10, 1), (50, 2), (100, 3), (200, 4)):
        s = random_scenario(n, seed)
        out.append(make(f"paper_n{n}", f"The paper's setting: {n} random squares, seed {seed}.",
                        list(s.start), list(s.goal), [list(map(list, r)) for r in s.obstacles]))
    dense = random_scenario(150, 7, side=(20, 40))
    out.append(make("dense_n150", "150 squares of side 20-40 (denser than the paper), seed 7.",
                    list(dense.start), list(dense.goal), [list(map(list, r)) for r in dense.obstacles]))
    rot = random_scenario(60, 5, rotated=True)
    out.append(make("rotated_n60", "60 rotated rectangles, seed 5.",
                    list(rot.start), list(rot.goal), [list(map(list, r)) for r in rot.obstacles]))
    u = [[250, 225], [430, 225], [430, 525], [250, 525], [250, 495], [400, 495], [400, 255], [250, 255]]
    out.append(make("u_trap", "A U-shaped cup facing the start: the classic local-minimum trap.",
                    [100, 375], [650, 375], [u]))
    out.append(make("wall_gap", "A full-height wall with one 12-unit gap far from the straight line.",
                    [100, 200], [650, 200], [rect(360, 0, 390, 600), rect(360, 612, 390, 750)]))
    out.append(make("narrow_passage", "Two blocks touching the bounds leave an 8-unit corridor.",
                    [100, 375], [650, 375], [rect(200, 0, 550, 371), rect(200, 379, 550, 750)]))
    l_shape = [[120, 420], [450, 420], [450, 100], [480, 100], [480, 450], [120, 450]]
    out.append(make("l_shape", "An L-shaped obstacle cupping the start towards the goal.",
                    [300, 250], [650, 650], [l_shape]))
    maze = [rect(140, 0, 160, 650), rect(290, 100, 310, 750), rect(440, 0, 460, 650), rect(590, 100, 610, 750)]
    out.append(make("maze", "A serpentine of four walls with alternating openings.", [50, 50], [700, 700], maze))
    near = random_scenario(40, 11)
    obstacles = [list(map(list, r)) for r in near.obstacles if not (560 < r[0][0] < 720 and 560 < r[0][1] < 720)]
    obstacles.append(rect(600, 600, 700, 700))
    out.append(make("goal_touching_obstacle", "The goal lies exactly on an obstacle's edge.",
                    list(near.start), [600, 650], obstacles))
    box = [rect(500, 500, 700, 520), rect(500, 680, 700, 700), rect(500, 520, 520, 680), rect(680, 520, 700, 680)]
    out.append(make("unreachable", "The goal is sealed inside a box of four touching walls.", [100, 100], [600, 600], box))
    seams = [rect(300, 200, 350, 400), rect(350, 200, 400, 400), rect(400, 400, 450, 450), rect(200, 500, 300, 550),
             rect(300, 550, 400, 600)]
    out.append(make("touching_obstacles", "Squares sharing edges (merged, no seam) and corners.",
                    [100, 300], [650, 450], seams))
    pinched = [rect(75 * k, 300 + 75 * (k % 2), 75 * k + 75, 375 + 75 * (k % 2)) for k in range(10)]
    out.append(make("pinch_wall", "A wall of squares touching only at their corners: the only ways through are "
                    "nine pinch points, one point wide, which no grid cell fits through (the grid crosses them by portals).",
                    [100, 100], [650, 650], pinched))
    flush = [rect(-50, 300, 300, 340), rect(450, 400, 800, 440), rect(300, 700, 340, 800), rect(600, -20, 640, 200)]
    out.append(make("bounds_crossing", "Obstacles flush with and crossing the bounds.", [50, 50], [700, 700], flush))
    out.append(make("empty", "No obstacles: every planner gives the straight segment.", [50, 50], [700, 600], []))
    return out


if __name__ == "__main__":
    OUT.mkdir(exist_ok=True)
    for scenario in curated():
        save_scenario(scenario, OUT / f"{scenario.name}.json")
        print(OUT / f"{scenario.name}.json")
