"""The browser tests' readiness checks hold on a busy machine: one busy process per core beside them."""

import os
import subprocess
import sys

import pytest

from .conftest import served_in_browser, surface_shown

pytestmark = pytest.mark.browser


@pytest.fixture
def busy_cpu():
    """One process spinning per core for the duration of the test (ended by its own pid)."""
    procs = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(os.cpu_count() or 2)]
    try:
        yield procs
    finally:
        for proc in procs:
            proc.kill()
            proc.wait()


def test_readiness_waits_hold_with_the_cpu_loaded(busy_cpu):
    assert all(proc.poll() is None for proc in busy_cpu)  # the load is really there
    with served_in_browser("u_trap") as (app, page, session):
        assert session.last_plans is not None and session.last_plans.dapf.found
        assert surface_shown(session, page) > 0.01
        # A re-plan under load: the frame that shows it is waited for too.
        assert session.move_endpoint("start", (120.0, 300.0))
        assert session.replanner.idle(90)
        assert surface_shown(session, page) > 0.01
        assert all(proc.poll() is None for proc in busy_cpu)
