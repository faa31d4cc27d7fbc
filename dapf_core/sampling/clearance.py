"""Clearance of a free path: its least distance to the free region's boundary (obstacles and bounds).

An STRtree of the boundary's edges picks the (path segment, edge) pairs that can be nearest;
their distances are computed in numpy from the four point-to-segment distances, which is exact
for segments that do not cross (a free path touches the boundary at most).
"""

from __future__ import annotations

import weakref

import numpy as np
import shapely

from ..geometry.freespace import FreeSpace

_TREES: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()  # free space -> (STRtree, edge starts, edge ends)


def boundary_tree(free_space: FreeSpace) -> tuple[shapely.STRtree, np.ndarray, np.ndarray]:
    """The boundary's edges as an STRtree of lines, with their end points (kept per free space)."""
    cached = _TREES.get(free_space)
    if cached is None:
        a, b = free_space.vertices, free_space.vertices[free_space.next_index]
        cached = _TREES[free_space] = (shapely.STRtree(shapely.linestrings(np.stack([a, b], axis=1))), a, b)
    return cached


def _point_segment(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(n,) distances from points p[i] to segments a[i]-b[i]."""
    d = b - a
    dd = np.einsum("ij,ij->i", d, d)
    t = np.clip(np.einsum("ij,ij->i", p - a, d) / np.where(dd > 0, dd, 1.0), 0.0, 1.0)
    q = a + t[:, None] * d
    return np.sqrt(np.einsum("ij,ij->i", p - q, p - q))


def segments_clearance(free_space: FreeSpace, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(M,) least distance from each free segment a[i]-b[i] to the boundary's edges."""
    a = np.asarray(a, dtype=float).reshape(-1, 2)
    b = np.asarray(b, dtype=float).reshape(-1, 2)
    if len(a) == 0 or len(free_space.vertices) == 0:
        return np.zeros(len(a))
    tree, e0, e1 = boundary_tree(free_space)
    lines = shapely.linestrings(np.stack([a, b], axis=1))
    # An upper bound per segment (its nearest edge by GEOS), then every edge within it, in numpy.
    (seg, edge), near = tree.query_nearest(lines, return_distance=True, all_matches=False)
    bound = np.full(len(a), np.inf)
    np.minimum.at(bound, seg, near)
    seg, edge = tree.query(lines, predicate="dwithin", distance=bound * (1 + 1e-9) + 1e-9)
    p, q, c, d = a[seg], b[seg], e0[edge], e1[edge]
    dist = np.minimum(np.minimum(_point_segment(p, c, d), _point_segment(q, c, d)),
                      np.minimum(_point_segment(c, p, q), _point_segment(d, p, q)))
    out = np.full(len(a), np.inf)
    np.minimum.at(out, seg, dist)
    return out


def path_clearance(free_space: FreeSpace, path: np.ndarray) -> float:
    """The least distance of a free (k, 2) path to the boundary; a single point's own distance."""
    path = np.asarray(path, dtype=float).reshape(-1, 2)
    if len(path) == 0 or len(free_space.vertices) == 0:
        return 0.0
    if len(path) == 1:
        path = np.vstack([path, path])
    return float(segments_clearance(free_space, path[:-1], path[1:]).min())
