"""Draw the field as a mesh in viser

DAPF's potential field is a grid of numbers, one per node: low near the goal, high near
obstacles and the start. Read as heights, it is a landscape the descent rolls down. Here we
turn `plans.field.potential` into a trimesh surface (two triangles per grid cell, coloured
from low = purple to high = yellow) and add it, with the start and goal, to a viser scene.
Without `--serve` the scene is built on a server on a free port and the script exits; with
`--serve` it stays up on http://127.0.0.1:8080 (or `--port`) until Ctrl+C.
"""

import argparse
import time

import numpy as np
import trimesh
import viser

import dapf_core

parser = argparse.ArgumentParser(description="Draw DAPF's potential field as a mesh in viser.")
parser.add_argument("--serve", action="store_true", help="serve on http://127.0.0.1:PORT until Ctrl+C")
parser.add_argument("--port", type=int, default=8080, help="the port to serve on with --serve (default 8080)")
args = parser.parse_args()

scenario = dapf_core.bundled_scenario("u_trap")
field = dapf_core.plan(scenario).field
step = max(1, max(field.shape) // 150)  # every step-th node: about 150 per side is plenty to look at
xs, ys, potential = field.xs[::step], field.ys[::step], field.potential[::step, ::step]

# Heights in [0, 1]: the lowest potential to its 90th percentile (so the basins stay visible);
# blocked nodes (under obstacles, potential +inf) stand at the top.
finite = potential[np.isfinite(potential)]
low, high = finite.min(), np.percentile(finite, 90)
level = (np.clip(np.where(np.isfinite(potential), potential, high), low, high) - low) / (high - low)

scale = 10.0 / (scenario.bounds[2] - scenario.bounds[0])  # the scene is 10 units across
gx, gy = np.meshgrid((xs - scenario.bounds[0]) * scale, (ys - scenario.bounds[1]) * scale)
vertices = np.column_stack([gx.ravel(), gy.ravel(), 2.0 * level.ravel()])
node = np.arange(level.size).reshape(level.shape)  # node (i, j) is vertex node[i, j]
a, b, c, d = node[:-1, :-1].ravel(), node[:-1, 1:].ravel(), node[1:, 1:].ravel(), node[1:, :-1].ravel()
faces = np.concatenate([np.column_stack([a, b, c]), np.column_stack([a, c, d])])
purple, yellow = np.array([68, 1, 84]), np.array([253, 231, 37])
colors = ((1 - level.ravel())[:, None] * purple + level.ravel()[:, None] * yellow).astype(np.uint8)
mesh = trimesh.Trimesh(vertices, faces, vertex_colors=colors, process=False)
print(f"field grid {field.shape[1]} x {field.shape[0]} nodes, drawn every {step}: "
      f"mesh of {len(mesh.vertices)} vertices and {len(mesh.faces)} triangles")

server = viser.ViserServer(host="127.0.0.1", port=args.port if args.serve else 0, verbose=False)
server.scene.set_up_direction("+z")  # scenario x, y on the ground, height up
server.initial_camera.position, server.initial_camera.look_at = (5.0, -3.0, 8.0), (5.0, 5.0, 0.0)
server.scene.add_mesh_trimesh("/field", mesh)
for name, point, color in (("start", scenario.start, (0, 158, 115)), ("goal", scenario.goal, (230, 159, 0))):
    i, j = np.abs(ys - point[1]).argmin(), np.abs(xs - point[0]).argmin()  # the nearest drawn node
    position = ((point[0] - scenario.bounds[0]) * scale, (point[1] - scenario.bounds[1]) * scale, 2.0 * level[i, j] + 0.12)
    server.scene.add_icosphere(f"/{name}", radius=0.12, color=color, position=position)
print("scene built: /field, /start, /goal")

if args.serve:
    print(f"serving on http://127.0.0.1:{server.get_port()} (Ctrl+C to stop)", flush=True)  # the next free port if taken
    try:
        while True:
            time.sleep(1.0)
    except KeyboardInterrupt:
        pass
server.stop()
