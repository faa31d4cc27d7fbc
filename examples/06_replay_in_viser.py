"""Replay a trace in viser

The same record as 03, drawn: a slider picks a step of the U-trap's descent from the start,
and the scene shows the nodes the walk has taken (grey), the frontier waiting to be taken
(orange), the path behind the walk rebuilt from the parent chain (red) and, as spheres,
the local minima it escaped (green). Without `--serve` the scene is drawn at three steps on a server
on a free port and the script exits; with `--serve` drag the slider on http://127.0.0.1:8080
(or `--port`) until Ctrl+C.
"""

import argparse
import time

import numpy as np
import viser

import dapf_core

parser = argparse.ArgumentParser(description="Replay a DAPF descent in viser with a step slider.")
parser.add_argument("--serve", action="store_true", help="serve on http://127.0.0.1:PORT until Ctrl+C")
parser.add_argument("--port", type=int, default=8080, help="the port to serve on with --serve (default 8080)")
args = parser.parse_args()

scenario = dapf_core.bundled_scenario("u_trap")
trace = dapf_core.plan(scenario, trace=True).dapf.traces[0]  # the descent from the start
corner, scale = np.array(scenario.bounds[:2]), 10.0 / (scenario.bounds[2] - scenario.bounds[0])


def scene_points(points: np.ndarray, height: float = 0.0) -> np.ndarray:
    """Scenario (x, y) points -> scene (x, y, z): 10 units across, lying at `height`."""
    return np.column_stack([(points - corner) * scale, np.full(len(points), height)])


server = viser.ViserServer(host="127.0.0.1", port=args.port if args.serve else 0, verbose=False)
server.scene.set_up_direction("+z")  # scenario x, y on the ground, height up
server.initial_camera.position, server.initial_camera.look_at = (5.0, -3.0, 8.0), (5.0, 5.0, 0.0)
for k, ring in enumerate(scenario.obstacles):  # each obstacle's outline: its edges as segments
    ring = np.asarray(ring)
    edges = scene_points(np.stack([ring, np.roll(ring, -1, axis=0)], axis=1).reshape(-1, 2)).reshape(-1, 2, 3)
    server.scene.add_line_segments(f"/obstacles/{k}", edges, (40, 40, 40), thickness=0.04)
for k, escape in enumerate(trace.escapes):
    server.scene.add_icosphere(f"/minima/{k}", radius=0.1, color=(0, 158, 115),
                               position=tuple(scene_points(np.array([trace.point(escape.at)]), 0.1)[0]))


def show(step: int) -> tuple[int, int, int]:
    """Draw the walk after visit `step`; returns (nodes taken, frontier nodes, path nodes)."""
    taken = scene_points(trace.points(trace.visits[: step + 1]))
    frontier = scene_points(trace.points(trace.frontier_at(step + 1)))
    behind = scene_points(trace.points(trace.visits[trace.chain_to(step)]), 0.02)
    server.scene.add_point_cloud("/taken", taken, (150, 150, 150), point_size=0.05)
    server.scene.add_point_cloud("/frontier", frontier, (230, 159, 0), point_size=0.07)
    joined = np.vstack([behind[:1], behind])  # the first point twice: a path of one node is one (empty) segment
    server.scene.add_line_segments("/path", np.stack([joined[:-1], joined[1:]], axis=1), (213, 94, 0), thickness=0.05)
    return len(taken), len(frontier), len(behind)


slider = server.gui.add_slider("step", min=0, max=trace.steps - 1, step=1, initial_value=0)
slider.on_update(lambda _: show(int(slider.value)))
print(f"descent from the {trace.source}: {trace.steps} steps, {len(trace.escapes)} local minima escaped")
for step in (0, trace.steps // 2, trace.steps - 1):
    taken, frontier, behind = show(step)
    print(f"step {step}: {taken} nodes taken, {frontier} on the frontier, path behind {behind} nodes")

if args.serve:
    show(0)
    print(f"serving on http://127.0.0.1:{server.get_port()} (Ctrl+C to stop)", flush=True)  # the next free port if taken
    try:
        while True:
            time.sleep(1.0)
    except KeyboardInterrupt:
        pass
server.stop()
