"""shortest_union: the shortest walk along two crossing start-to-goal polylines."""

import numpy as np
import pytest
import shapely

from dapf_core.geometry.predicates import polyline_length
from dapf_core.paths.join import shortest_union


def test_switches_paths_at_a_shared_vertex_and_at_a_crossing():
    # Each path detours in one half only; the best walk takes each one's straight half.
    a = np.array([[0, 0], [10, 0], [15, 8], [20, 0]], dtype=float)
    b = np.array([[0, 0], [5, 8], [10, 0], [20, 0]], dtype=float)
    assert np.array_equal(shortest_union([a, b]), [[0, 0], [10, 0], [20, 0]])
    # The same with the halves crossing at a point P instead of sharing a vertex.
    a = np.array([[0, 0], [10, 1], [15, 8], [20, 0]], dtype=float)
    b = np.array([[0, 0], [5, 8], [10, -1], [20, 0]], dtype=float)
    p = shapely.intersection(shapely.LineString(a[:2]), shapely.LineString(b[1:3]))
    px, py = p.x, p.y
    want = np.hypot(px, py) + np.hypot(10 - px, -1 - py) + np.hypot(10, 1)
    walk = shortest_union([a, b])
    assert len(walk) == 4 and np.allclose(walk[1], [px, py]) and np.array_equal(walk[2], [10, -1])
    assert polyline_length(walk) == pytest.approx(want, rel=1e-12)


def test_random_pairs_never_longer_and_always_on_the_union():
    rng = np.random.default_rng(3)
    for _ in range(200):
        s, g = rng.uniform(0, 100, 2), rng.uniform(0, 100, 2)
        paths = [np.vstack([s, rng.uniform(0, 100, (rng.integers(0, 8), 2)), g]) for _ in range(2)]
        walk = shortest_union(paths)
        assert np.array_equal(walk[0], s) and np.array_equal(walk[-1], g)
        assert polyline_length(walk) <= min(polyline_length(p) for p in paths) + 1e-9
        union = shapely.union_all([shapely.LineString(p) for p in paths]).buffer(1e-7)
        assert shapely.LineString(walk).within(union)


def test_identical_and_overlapping_paths():
    a = np.array([[0, 0], [5, 0], [5, 5]], dtype=float)
    walk = shortest_union([a, a.copy()])
    assert np.array_equal(walk, a)
    b = np.array([[0, 0], [5, 0], [10, 0], [5, 5]], dtype=float)  # shares the first leg, then worse
    assert np.array_equal(shortest_union([b, a]), a)
