"""DAPF is complete at any neck width and offset: generated slits, rooms and pinches.

On every scene: DAPF's `found` equals the exact free space's connectivity, every path is
collision-free by the exact test (and by an independent shapely check), and the VG's length
bounds DAPF's (raw, pruned, tight) from below.
"""

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from dapf_core.neck_scenes import FAMILIES, neck_scene
from dapf_core.plan import plan
from dapf_core.scenario import Scenario, scenario_from_dict

from .conftest import assert_path_valid, examples


def check_complete(s: Scenario) -> None:
    plans = plan(s)
    fs = plans.free_space
    connected = fs.connected(s.start, s.goal)
    assert plans.vg.found == connected
    assert plans.dapf.found == connected, plans.dapf.reason
    assert plans.pruned.found == plans.tight.found == connected
    if not connected:
        return
    for key in ("dapf", "pruned", "tight", "vg"):
        path = getattr(plans, key).path
        assert fs.path_is_free(path), key
        assert_path_valid(s, path)
    vg = plans.vg.length
    assert vg <= plans.tight.length * (1 + 1e-9) <= plans.pruned.length * (1 + 1e-9) <= plans.dapf.length * (1 + 2e-9)


@pytest.mark.parametrize("family", FAMILIES)
@settings(max_examples=examples(100), deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**32 - 1))
def test_generated_neck_scenes_are_complete(family, seed):
    """10 scenes per family in the quick profile, 100 in the thorough one (make test)."""
    check_complete(neck_scene(family, seed))


def slit(x0: float, right: float, offset: float = 0.0) -> Scenario:
    """The issue's scene: a wall y in [375, 376] across 750 x 750 with a slit [x0, right]."""
    o = offset
    return scenario_from_dict({
        "bounds": [o, o, o + 750, o + 750], "start": [o + 375, o + 100], "goal": [o + 425, o + 650],
        "obstacles": [[[o, o + 375], [o + x0, o + 375], [o + x0, o + 376], [o, o + 376]],
                      [[right, o + 375], [o + 750, o + 375], [o + 750, o + 376], [right, o + 376]]],
    })


@pytest.mark.parametrize("x0", [399.9, 400.0, 400.3, 400.6, 401.0, 300.0, 450.0])
@pytest.mark.parametrize("width", [0.1, 1e-3, 1e-6])
def test_slit_off_the_grid_columns_is_found(x0, width):
    check_complete(slit(x0, x0 + width))


@pytest.mark.parametrize("offset", [0.0, 1e7])
def test_gap_one_ulp_wide_is_found_near_and_far_from_the_origin(offset):
    left = offset + 400.3
    s = slit(400.3, float(np.nextafter(left, np.inf)), offset)
    check_complete(s)
    assert plan(s).dapf.found


def test_triangle_apex_one_ulp_short_of_an_edge_is_a_gap():
    """A wall [0, 400] x [375, 385] and a triangle from the right bound whose apex stops one
    float step short of the wall's right edge: the only way through is that ulp."""
    apex = float(np.nextafter(400.0, np.inf))
    for tip, connected in ((apex, True), (400.0, True), (399.0, False)):  # one ulp short, touching, overlapping
        s = scenario_from_dict({
            "bounds": [0, 0, 750, 750], "start": [200, 100], "goal": [600, 650],
            "obstacles": [[[0, 375], [400, 375], [400, 385], [0, 385]], [[750, 300], [750, 450], [tip, 380]]],
        })
        check_complete(s)
        assert plan(s).dapf.found == connected
