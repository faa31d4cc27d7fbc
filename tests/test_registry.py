"""The planner registry's `register`: what it refuses, leaving the registry as it was.

The accepting path runs in its own process, so no planner leaks into other tests:
examples/04_add_a_planner.py registers one and tests/test_examples.py checks its row.
"""

import pytest

from dapf_core.run.planners import BY_NAME, PLANNERS, RUNS, Planner, register, run_vg


def test_register_refuses_a_taken_name_a_taken_run_or_an_unknown_run():
    before = (list(PLANNERS), dict(RUNS), dict(BY_NAME))
    with pytest.raises(ValueError, match="'vg' is already registered"):
        register(Planner("vg", "again", (0, 0, 0), "solid", "mine"), run_vg)
    with pytest.raises(ValueError, match="run: 'vg' is already registered"):
        register(Planner("mine", "mine", (0, 0, 0), "solid", "vg"), run_vg)
    with pytest.raises(ValueError, match="run: 'nowhere' is not registered"):
        register(Planner("mine", "mine", (0, 0, 0), "solid", "nowhere"))
    assert (list(PLANNERS), dict(RUNS), dict(BY_NAME)) == before
