"""Many simple polygons extruded into one triangle mesh (a grid map's thousands of obstacles
drawn as one scene node): each ring's top triangulated by earcut, its walls two triangles per
edge. No bottom: the prisms stand on the ground and the mesh is drawn double-sided."""

from __future__ import annotations

from collections.abc import Sequence

import mapbox_earcut
import numpy as np


def prism_mesh(rings: Sequence[np.ndarray], top: float) -> tuple[np.ndarray, np.ndarray]:
    """(vertices float32 (V, 3), faces uint32 (F, 3)) of the rings (each (n, 2), not closed,
    either orientation, simple) standing from z = 0 to z = `top`. The top's triangles cover
    each ring's interior exactly once, so their area is the rings' total area."""
    rings = [r for r in (np.asarray(r, dtype=np.float64).reshape(-1, 2) for r in rings) if len(r) >= 3]
    sizes = np.array([len(r) for r in rings], dtype=np.int64)
    if len(rings) == 0 or sizes.sum() == 0:
        return np.zeros((0, 3), np.float32), np.zeros((0, 3), np.uint32)
    flat = np.concatenate(rings)
    n = len(flat)
    starts = np.concatenate([[0], np.cumsum(sizes)[:-1]])
    # vertex k at the bottom is k, at the top n + k
    vertices = np.concatenate([np.column_stack([flat, np.zeros(n)]), np.column_stack([flat, np.full(n, top)])])
    tops = [mapbox_earcut.triangulate_float64(ring, np.array([len(ring)], np.uint32)).astype(np.int64).reshape(-1, 3) + s
            for ring, s in zip(rings, starts)]
    cap = n + np.concatenate(tops) if tops else np.zeros((0, 3), np.int64)
    here = np.arange(n)
    following = here + 1
    ends = starts + sizes  # the edge from a ring's last vertex goes back to its first
    following[ends - 1] = starts
    walls = np.concatenate([np.column_stack([here, following, n + following]),
                            np.column_stack([here, n + following, n + here])])
    faces = np.concatenate([cap, walls])
    return vertices.astype(np.float32), faces.astype(np.uint32)
