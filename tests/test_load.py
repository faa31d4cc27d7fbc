"""20 real websocket clients dragging at once for 10 s (viser's own protocol, 127.0.0.1 only)."""

import pytest

from dapf_core.scenarios.scenario import load_scenario

from .conftest import STATIC
from .loadtest import run_load

pytestmark = pytest.mark.load


def test_twenty_sessions_dragging_hold_and_each_ends_on_its_own_last_state():
    scenario = load_scenario(STATIC / "paper_n50.json")
    first = run_load(scenario, sessions=20, seconds=10)
    assert first["sessions_held"] == 20
    assert first["errors"] == []
    assert first["events_received"] >= 0.9 * first["events_sent"]  # the event loop kept up with ~400 events/s
    assert first["sessions_with_own_last_state"] == 20
    # A new visitor still gets the page while everyone drags (times are the benchmark's to report).
    assert first["http_probes"] >= 2 and first["http_probes_served"] == first["http_probes"]
    assert first["sessions_left_after_disconnect"] == 0
    # Memory is bounded: a second round of 20 tabs costs less than the first one did (sessions
    # freed; a leak would repeat the first round's growth). Both bounds come from this run's own
    # figures, so a busy machine (a larger heap, slower frees) does not turn it red by chance.
    second = run_load(scenario, sessions=20, seconds=4)
    assert second["sessions_with_own_last_state"] == 20 and second["errors"] == []
    growth_first = first["rss_mb_after_disconnect"] - first["rss_mb_before"]
    growth_second = second["rss_mb_after_disconnect"] - first["rss_mb_after_disconnect"]
    assert growth_second < max(0.75 * growth_first, 0.5 * first["rss_mb_before"]), (first, second)
