"""Following parent links back from the end node: how every grid search here turns its marks into a path."""

from __future__ import annotations

import numpy as np


def parent_chain(parent: np.ndarray, end: int) -> np.ndarray:
    """(k,) int64 node numbers from the first node (whose parent is < 0) to `end`, by `parent`."""
    chain = [int(end)]
    while parent[chain[-1]] >= 0:
        chain.append(int(parent[chain[-1]]))
    chain.reverse()
    return np.array(chain, dtype=np.int64)
