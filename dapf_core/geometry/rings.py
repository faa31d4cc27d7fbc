"""The free region from a scenario's obstacles: their union, bounds minus it, its rings as arrays."""

from __future__ import annotations

import numpy as np
import shapely
from shapely.geometry import Polygon


def obstacle_polygons(rings) -> np.ndarray:
    """The obstacles as an array of shapely polygons, built in one vectorised call."""
    if not rings:
        return np.zeros(0, dtype=object)
    coords = np.concatenate([np.asarray(r, dtype=float) for r in rings])
    index = np.repeat(np.arange(len(rings)), [len(r) for r in rings])
    return shapely.polygons(shapely.linearrings(coords, indices=index))


def union_and_region(outer, polygons: np.ndarray):
    """(union of the obstacles, bounds minus it). Obstacles that neither meet each other nor the
    bounds' edges are their own union and the region's holes: no overlay needed."""
    if not len(polygons):
        return Polygon(), outer
    left, right = shapely.STRtree(polygons).query(polygons, predicate="intersects")
    if not (left != right).any() and shapely.contains_properly(outer, polygons).all():
        union = polygons[0] if len(polygons) == 1 else shapely.multipolygons(polygons)
        holes = shapely.get_exterior_ring(polygons)
        return union, shapely.polygons(outer.exterior, holes=holes)
    union = shapely.unary_union(polygons)
    return union, shapely.difference(outer, union)


def ring_arrays(region) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Every ring of the region as (vertices, next, prev, polygon id), repeated points dropped.

    Exactly collinear vertices stay: one may be a pinch with another ring.
    """
    parts = np.asarray(shapely.get_parts(region))
    parts = parts[shapely.get_type_id(parts) == 3] if len(parts) else parts  # polygons only
    parts = parts[~shapely.is_empty(parts)] if len(parts) else parts
    empty = (np.zeros((0, 2)), *(np.zeros(0, dtype=np.int64),) * 3)
    if not len(parts):
        return empty  # type: ignore[return-value]
    rings, ring_owner = shapely.get_rings(parts, return_index=True)
    coords, ring_of = shapely.get_coordinates(rings, return_index=True)
    last = np.r_[ring_of[1:] != ring_of[:-1], True]  # each ring repeats its first point last
    coords, ring_of = coords[~last], ring_of[~last]
    first = np.r_[True, ring_of[1:] != ring_of[:-1]]
    start = np.flatnonzero(first)
    size = np.diff(np.r_[start, len(ring_of)])
    prev = np.arange(len(coords)) - 1
    prev[start] = start + size - 1
    keep = np.any(coords != coords[prev], axis=1)  # drop repeated points
    coords, ring_of = coords[keep], ring_of[keep]
    size = np.bincount(ring_of, minlength=len(rings))
    coords, ring_of = coords[size[ring_of] >= 3], ring_of[size[ring_of] >= 3]
    if not len(coords):
        return empty  # type: ignore[return-value]
    first = np.r_[True, ring_of[1:] != ring_of[:-1]]
    start = np.flatnonzero(first)
    size = np.diff(np.r_[start, len(ring_of)])
    begin = np.repeat(start, size)
    end = begin + np.repeat(size, size)
    idx = np.arange(len(coords))
    next_index = np.where(idx + 1 == end, begin, idx + 1)
    prev_index = np.where(idx == begin, end - 1, idx - 1)
    return coords, next_index, prev_index, ring_owner[ring_of].astype(np.int64)
