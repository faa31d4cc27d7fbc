"""The 8-connected parts of a grid's free nodes, labelled (which nodes a descent can reach)."""

from __future__ import annotations

import numpy as np
from numba import njit

from ..field.grid import Grid, make_grid
from ..geometry.freespace import FreeSpace
from ..scenarios.scenario import Scenario


def labelled_grid(scenario: Scenario, free_space: FreeSpace, dh: float) -> Grid:
    """The grid for spacing dh with its free nodes' 8-connected component labels."""
    xs, ys, blocked = make_grid(scenario, free_space, dh)
    labels = np.zeros(blocked.shape, dtype=np.int32)
    _label_free(np.ascontiguousarray(blocked), labels)
    return xs, ys, blocked, labels


@njit(cache=True, nogil=True)
def _label_free(blocked, labels):
    """Label the 8-connected parts of the free nodes 1, 2, ... in raster order (0: blocked).

    One raster pass joins each node to its already-seen neighbours (union-find over nodes),
    a second numbers the parts by their first node, as scipy.ndimage.label does.
    """
    ny, nx = blocked.shape
    root = np.empty(ny * nx, dtype=np.int32)
    for i in range(ny):
        for j in range(nx):
            if blocked[i, j]:
                continue
            here = i * nx + j
            up = i > 0 and not blocked[i - 1, j]
            up_left = i > 0 and j > 0 and not blocked[i - 1, j - 1]
            up_right = i > 0 and j + 1 < nx and not blocked[i - 1, j + 1]
            left = j > 0 and not blocked[i, j - 1]
            # Seen neighbours that touch each other are already one part: join only the others.
            if up:
                root[here] = here - nx
            elif up_right:
                root[here] = here - nx + 1
                other = here - nx - 1 if up_left else here - 1 if left else -1
                if other >= 0:
                    r1, r2 = _find(root, here - nx + 1), _find(root, other)
                    if r1 != r2:
                        root[max(r1, r2)] = min(r1, r2)
            elif up_left:
                root[here] = here - nx - 1
            elif left:
                root[here] = here - 1
            else:
                root[here] = here
    number = np.zeros(ny * nx, dtype=np.int32)
    count = 0
    for i in range(ny):
        for j in range(nx):
            if blocked[i, j]:
                continue
            r = _find(root, i * nx + j)
            if number[r] == 0:
                count += 1
                number[r] = count
            labels[i, j] = number[r]


@njit(cache=True, nogil=True)
def _find(root, k):
    while root[k] != k:
        root[k] = root[root[k]]
        k = root[k]
    return k
