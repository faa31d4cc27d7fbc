"""Run extremitypathfinder on free-space polygons read from stdin (JSON lines); print timings.

Runs inside its own venv (extremitypathfinder 2.7.2 pins numpy < 2), so it imports nothing
from dapf; with numba in that venv, extremitypathfinder uses its JIT. Each input line: {"id",
"boundary": [[x,y],...] CCW, "holes": [[[x,y],...] CW], "start": [x,y], "goal": [x,y]}; each output
line: {"id", "seconds", "length", "path"}.
"""

import json
import sys
import time

from extremitypathfinder import PolygonEnvironment

# One small untimed query first: with numba installed beside it, its JIT compiles (or loads its
# cache) here and not inside the first timed scene.
_warm = PolygonEnvironment()
_warm.store([(0, 0), (10, 0), (10, 10), (0, 10)], [[(4, 4), (4, 6), (6, 6), (6, 4)]], validate=False)
_warm.find_shortest_path((1, 1), (9, 9))

for line in sys.stdin:
    job = json.loads(line)
    t0 = time.perf_counter()
    env = PolygonEnvironment()
    env.store(job["boundary"], job["holes"], validate=False)
    try:
        path, length = env.find_shortest_path(job["start"], job["goal"])
    except Exception as exc:  # its own failures are data here, not a crash of the benchmark
        path, length = [], None
        print(json.dumps({"id": job["id"], "error": f"{type(exc).__name__}: {exc}"}), flush=True)
        continue
    seconds = time.perf_counter() - t0
    if length is None or length == float("inf"):
        length = None
    print(json.dumps({"id": job["id"], "seconds": seconds, "length": length,
                      "path": [list(map(float, p)) for p in path]}), flush=True)
