"""The paper's line-of-sight pruning (Fig. 4) of a DAPF path.

`prune` keeps an anchor waypoint and drops the following ones while the anchor still sees the
next waypoint; at the first waypoint it cannot see, the one before becomes the anchor. The
tightening that follows is tighten.py, the pull through necks pull.py.
"""

from __future__ import annotations

import numpy as np

from ..budget import UNLIMITED, Budget
from ..geometry.freespace import FreeSpace


def prune(path: np.ndarray, free_space: FreeSpace, budget: Budget = UNLIMITED) -> np.ndarray:
    """Fig. 4: from each anchor, skip waypoints while the straight segment stays free."""
    path = np.asarray(path, dtype=float)
    n = len(path)
    if n <= 2:
        return path.copy()
    keep = [0]
    anchor = 0
    while anchor < n - 1:
        budget.check()
        nxt = anchor + 1  # always visible: consecutive waypoints are joined by free segments
        batch = 16
        while nxt < n - 1:
            hi = min(n, nxt + 1 + batch)
            cand = np.arange(nxt + 1, hi)
            ok = free_space.segments_free(np.repeat(path[anchor][None], len(cand), axis=0), path[cand], ends_free=True)
            if ok.all():
                nxt = hi - 1
                batch *= 2
                continue
            first_blocked = int(np.argmin(ok))
            nxt = int(cand[first_blocked]) - 1
            break
        keep.append(nxt)
        anchor = nxt
    return path[keep]





