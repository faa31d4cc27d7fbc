"""A grid's obstacle union and free region as shapely geometry, built from the cells directly.

Each 4-connected component (of the occupied cells, or of the free cells) becomes one polygon:
its traced rings, each split where it touches itself into simple loops (counter-clockwise
loops are the shell, clockwise ones holes, which may touch the shell or each other at a corner
as GEOS allows). Components meet at corners only, so the multipolygons of them are valid as
they stand, and no overlay is needed. Free components that meet at a corner (a pinch point)
are one component of the free space: the 8-connected ones.
"""

from __future__ import annotations

import numpy as np
import shapely
from scipy import ndimage

from .polygonise import ring_owner, signed_areas2, trace_rings


def _split(ring: np.ndarray) -> list[np.ndarray]:
    """A closed ring of turn vertices split at every vertex it visits twice into simple loops
    (one pass: a vertex met again closes the loop since its first visit)."""
    out: list[np.ndarray] = []
    stack: list[tuple[int, int]] = []
    where: dict[tuple[int, int], int] = {}
    for v in map(tuple, ring.tolist()):
        i = where.get(v)
        if i is None:
            where[v] = len(stack)
            stack.append(v)
            continue
        loop = stack[i:]
        for u in loop[1:]:
            del where[u]
        del stack[i + 1:]
        out.append(np.array(loop, np.int64))
    out.append(np.array(stack, np.int64))
    return out


def _components(mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(one polygon per 4-connected component of `mask`, its label), in label order."""
    labels, count = ndimage.label(mask)
    verts, starts = trace_rings(labels)
    if count == 0:
        return np.zeros(0, object), np.zeros(0, np.int64)
    owner = ring_owner(labels, verts, starts)
    rings = [verts[a:b] for a, b in zip(starts[:-1], starts[1:])]
    touching = np.ones(len(rings), bool)
    order = np.lexsort((verts[:, 1], verts[:, 0], np.repeat(np.arange(len(rings)), np.diff(starts))))
    ring_of = np.repeat(np.arange(len(rings)), np.diff(starts))[order]
    same = np.all(verts[order[1:]] == verts[order[:-1]], axis=1) & (ring_of[1:] == ring_of[:-1])
    touching[:] = False
    touching[ring_of[1:][same]] = True
    loops, loop_owner = [], []
    for k, ring in enumerate(rings):
        for loop in (_split(ring) if touching[k] else [ring]):
            loops.append(loop)
            loop_owner.append(owner[k])
    lengths = np.array([len(loop) for loop in loops])
    flat = np.concatenate(loops)
    area = signed_areas2(flat, np.concatenate([[0], np.cumsum(lengths)]))
    loop_owner_arr = np.array(loop_owner)
    shells = np.bincount(loop_owner_arr[area > 0], minlength=count + 1)[1:]
    if not np.all(shells == 1):
        raise ValueError("a 4-connected component has other than one outer ring")
    order = np.lexsort((area <= 0, loop_owner_arr))  # per component: its shell, then its holes
    rings_geom = shapely.linearrings(np.concatenate([loops[k] for k in order]).astype(float),
                                     indices=np.repeat(np.arange(len(order)), lengths[order]))
    polygons = shapely.polygons(rings_geom, indices=loop_owner_arr[order] - 1)
    return polygons, np.arange(1, count + 1)


def grid_geometry(occ: np.ndarray) -> tuple:
    """(union of the occupied cells, free region, free-space component of each region polygon)
    in grid units."""
    occ = np.asarray(occ, bool)
    occupied, _ = _components(occ)
    union = shapely.multipolygons(occupied) if len(occupied) else shapely.Polygon()
    free_parts, free_labels = _components(~occ)
    region = shapely.multipolygons(free_parts) if len(free_parts) else shapely.Polygon()
    four, _ = ndimage.label(~occ)
    eight, _ = ndimage.label(~occ, structure=np.ones((3, 3), bool))
    values, first = np.unique(four.ravel(), return_index=True)
    first_cell = dict(zip(values.tolist(), first.tolist()))
    labels = [int(eight.ravel()[first_cell[int(k)]]) for k in free_labels]
    return union, region, labels
