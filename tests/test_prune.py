"""Tightening's compiled taut-way kernel against its exact (rational fallback) version."""

import numpy as np
import pytest

from dapf_core.geometry.freespace import build_free_space
from dapf_core.paths.tighten import _KEEP_B, _UNSURE_WAY, _taut_candidate, _taut_candidate_exact, _taut_way
from dapf_core.scenarios.random import random_scenario
from dapf_core.scenarios.scenario import load_scenario

from .conftest import STATIC


def same(x, y):
    return (x is None and y is None) or (x is not None and y is not None and np.array_equal(x, y))


@pytest.mark.parametrize("scenario", [random_scenario(120, 3), random_scenario(60, 4, rotated=True),
                                      load_scenario(STATIC / "maze.json"), load_scenario(STATIC / "pinch_wall.json")],
                         ids=lambda s: s.name)
def test_compiled_taut_way_equals_the_exact_one(scenario):
    fs = build_free_space(scenario)
    corners = np.ascontiguousarray(fs.vertices[fs.reflex])
    rng = np.random.default_rng(0)
    x0, y0, x1, y1 = scenario.bounds
    for _ in range(1500):
        pts = [corners[rng.integers(len(corners))] if rng.random() < 0.5 else rng.uniform([x0, y0], [x1, y1])
               for _ in range(3)]
        if rng.random() < 0.2:
            pts[1] = (pts[0] + pts[2]) / 2  # (nearly) collinear triples
        a, b, c = (np.asarray(p, dtype=float) for p in pts)
        assert same(_taut_candidate(a, b, c, corners), _taut_candidate_exact(a, b, c, corners)), (a, b, c)


def test_doubtful_signs_go_to_the_exact_version():
    corners = np.array([[0.1, 0.1], [0.3, 0.3 + 1e-17], [2.0, 0.5]])
    a, c = np.array([0.0, 0.0]), np.array([0.7, 0.7])
    b = np.array([1.0, 0.2])
    out = np.empty((4, 2))
    assert _taut_way(*a, *b, *c, corners, out) == _UNSURE_WAY  # (0.3, 0.3) is on ac up to rounding
    assert same(_taut_candidate(a, b, c, corners), _taut_candidate_exact(a, b, c, corners))
    assert _taut_way(0.0, 0.0, 1.0, 1.0, 2.0, 0.0, np.array([[1.0, 1.0]]), out) == _KEEP_B  # b is the corner
