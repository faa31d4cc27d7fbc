"""Fig. 4, path pruning, in plain Python: the specification `dapf_core.paths.prune.prune` is tested against.

    Line 2  READ W = {p_i, p_i+1, ..., p_n}
    Line 3  INITIALISE j = 2
    Line 4  WHILE p_i != p_n
    Line 5      SCAN obstacle between p_i and p_i+j
    Line 6      IF no obstacle between p_i and p_i+j
    Line 7          REMOVE p_i+j-1 from W
    Line 8      ELSE
    Line 9          SET p_i = p_i+j-1 and j = 2
    Line 11     SET j = j + 1

Read as the prose of section 3.3 says it: a waypoint is dropped while the anchor p_i still
sees the one after it; the first waypoint it cannot see makes the one before it the new
anchor, and the scan starts again two waypoints on (lines 9 and 11 together, as printed,
would start three on and drop p_i+2 unchecked). Consecutive waypoints are taken to see each
other: the descent joined them by free steps.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np


def prune(W: np.ndarray, segment_free: Callable[[np.ndarray, np.ndarray], bool]) -> np.ndarray:
    """The waypoints of W (n, 2) that Fig. 4 keeps, in order (the first and the last always).
    `segment_free(a, b)` says whether the straight segment a-b misses every obstacle."""
    W = np.asarray(W, dtype=float)
    n = len(W)
    if n <= 2:
        return W.copy()
    kept = [0]  # the indices of the waypoints kept: p_i is W[i]
    i, j = 0, 2  # Line 3
    while i != n - 1:  # Line 4: until p_i is p_n
        if i + j < n and segment_free(W[i], W[i + j]):  # Lines 5-6
            j += 1  # Lines 7 and 11: p_i+j-1 is dropped, look one further
        else:  # an obstacle (or no waypoint left): p_i+j-1 is the farthest p_i sees
            i = i + j - 1  # Line 9
            kept.append(i)
            j = 2
    return W[kept]
