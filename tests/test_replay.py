"""Replaying the method without a browser: the timeline's events and narration, the clock, and
the session's replay (a traced plan of the state on screen, ended by the next change)."""

import threading

import numpy as np
import pytest

from dapf.replay import ReplayClock
from dapf.session import Session
from dapf.timeline import HOLD_SECONDS, Timeline
from dapf_core.run.plan import plan
from dapf_core.scenarios.scenario import load_scenario

from .conftest import STATIC
from .test_session import FakeView


@pytest.fixture(scope="module")
def u_trap():
    scenario = load_scenario(STATIC / "u_trap.json")
    return scenario, plan(scenario, trace=True)


def test_the_timeline_is_the_descents_then_the_pruning_then_the_tightening(u_trap):
    _, plans = u_trap
    t = Timeline(plans, classic=False)  # DAPF's own events (the classic walk's phase: below)
    start, goal = (next(x for x in plans.dapf.traces if x.source == s) for s in ("start", "goal"))
    segments = len(plans.pruned.path) - 1
    assert [p for p, _ in t.phases] == ["start", "goal", "prune", "tighten", "done"]
    passes = plans.tight.stats["tightening"]
    assert len(passes) >= 1 and np.array_equal(passes[-1], plans.tight.path)
    assert t.total == start.steps + goal.steps + segments + len(passes) + 1
    first = t.at(0)
    assert first.phase == "start" and first.steps == {"start": 0, "goal": 0} and first.pruned_segments == -1
    assert t.at(start.steps).current == "start" and "reached the goal" in t.at(start.steps).text
    mid = t.at(start.steps // 2)
    assert mid.current == "start" and mid.steps["start"] == start.steps // 2 and not mid.tight
    at_goal = t.at(start.steps + 5)
    assert at_goal.current == "goal" and at_goal.steps == {"start": start.steps, "goal": 5}
    assert "reached the start" in t.at(start.steps + goal.steps).text
    pruning = t.at(start.steps + goal.steps + 1)
    assert pruning.phase == "prune" and pruning.current is None and pruning.pruned_segments == 1
    last_sight = t.at(start.steps + goal.steps + segments)
    assert last_sight.pruned_segments == segments and not last_sight.tight
    tightening = t.at(start.steps + goal.steps + segments + 1)
    assert tightening.phase == "tighten" and tightening.tightened == 1 and not tightening.final
    last_pass = t.at(start.steps + goal.steps + segments + len(passes))
    assert last_pass.tightened == len(passes) and "tightening" in last_pass.text
    end = t.at(t.total)
    assert end.final and end.tight and end.pruned_segments == segments and end == t.at(t.total + 100)
    # Descents play fast, the pruning slowly enough to follow one sight line at a time.
    assert t.seconds_per_event(0) < 0.1 < t.seconds_per_event(start.steps + goal.steps)
    assert t.seconds_per_event(start.steps + goal.steps - 1) < 0.1


def test_the_narration_announces_each_minimum_while_the_basin_fills(u_trap):
    _, plans = u_trap
    t = Timeline(plans, classic=False)
    start = next(x for x in plans.dapf.traces if x.source == "start")
    e = start.escapes[0]
    before = t.at(e.step)  # the walk has not yet had to climb
    assert "rolling downhill" in before.text and "escaped 0 of 1" in before.text
    filling = t.at((e.step + e.spill_step) // 2)
    x, y = start.point(e.spill_at)
    # While the basin fills the rim is not given away; it is named once the walk is over it.
    assert "local minimum 1 of 1" in filling.text and "filling the basin" in filling.text
    assert f"{x:.1f}, {y:.1f}" not in filling.text
    spilling = t.at(e.spill_step + 1)
    assert f"spilling over its rim at ({x:.1f}, {y:.1f})" in spilling.text
    after = t.at(e.spill_step + 5)
    assert "escaped 1 of 1" in after.text
    assert "reached the goal" in t.at(start.steps).text
    assert t.at(t.total).text.startswith("done: DAPF raw")


def test_the_replay_frames_follow_its_pace_and_end_on_the_result(u_trap):
    _, plans = u_trap
    t = Timeline(plans, classic=False)
    frames = t.frames(24)
    assert len(frames) == 24 and frames[0] == 0 and frames[-1] == t.total
    assert all(a < b for a, b in zip(frames[:-1], frames[1:]))
    after_descents = t.phases[0][1] + t.phases[1][1]
    assert sum(f > after_descents for f in frames) >= 3  # the slow pruning gets frames of its own
    # Frames per phase: each phase's last event is a frame (the walk stuck, a descent arrived, ...),
    # for the classic walk's phase too, and for any count from one frame per phase up.
    for classic in (True, False):
        timeline = Timeline(plans, classic=classic)
        ends = np.cumsum([n for _, n in timeline.phases])
        for count in (len(timeline.phases) + 1, 12, 24, 60):
            picks = timeline.frames(count)
            assert len(picks) == count and picks[0] == 0 and picks[-1] == timeline.total
            assert all(a < b for a, b in zip(picks[:-1], picks[1:]))
            assert set(ends) <= set(picks), (count, ends, picks)


def test_the_clock_plays_to_the_end_steps_and_seeks():
    shown = []
    seen = threading.Event()
    scenario = load_scenario(STATIC / "l_shape.json")
    timeline = Timeline(plan(scenario, trace=True))

    def show(done):
        shown.append(done)
        if done == timeline.total:
            seen.set()

    clock = ReplayClock(show)
    clock.load(timeline)
    clock.speed = 50.0
    clock.play()
    assert seen.wait(60) and clock.wait(10)
    assert shown == sorted(shown) and shown[-1] == timeline.total
    clock.seek(3)
    clock.step(2)
    assert shown[-2:] == [3, 5] and clock.done == 5 and not clock.playing
    clock.seek(-10)
    assert clock.done == 0
    clock.play()
    clock.pause()
    assert not clock.playing


def test_a_session_replays_the_state_on_screen_and_a_change_ends_it():
    s = Session(load_scenario(STATIC / "u_trap.json"))
    view = FakeView()
    s.attach(view)
    try:
        assert s.replanner.idle(60)
        assert s.replay()
        (name, (scenario, plans)), = [c for c in view.calls if c[0] == "show_replay"]
        assert scenario is s.shown_scenario and {t.source for t in plans.dapf.traces} == {"start", "goal"}
        np.testing.assert_array_equal(plans.dapf.path, s.last_plans.dapf.path)  # the same plan, traced
        assert s.replaying
        s.move_endpoint("start", (90.0, 380.0))
        assert ("end_replay", ()) in view.calls and not s.replaying
    finally:
        s.close()


def test_a_replay_before_anything_is_planned_is_refused():
    s = Session(load_scenario(STATIC / "u_trap.json"))
    view = FakeView()
    try:
        s.view = view  # attached without planning: nothing on screen yet
        assert not s.replay()
        assert view.notice and "nothing planned" in view.notice
    finally:
        s.close()


@pytest.mark.parametrize("name", ["u_trap", "l_shape", "maze", "paper_n100"])
def test_the_tightening_passes_shorten_the_pruned_path_to_the_tight_one(name):
    """What the replay shows being pulled taut: each pass is free and no longer than the one
    before, from the pruned path's length down to the tight path itself."""
    scenario = load_scenario(STATIC / f"{name}.json")
    plans = plan(scenario, trace=True)
    passes = [np.asarray(p) for p in plans.tight.stats["tightening"]]
    lengths = [float(np.sum(np.hypot(*np.diff(p, axis=0).T))) for p in passes]
    assert np.array_equal(passes[-1], plans.tight.path)
    assert all(plans.free_space.path_is_free(p) for p in passes)
    assert lengths[0] <= plans.pruned.length + 1e-9
    assert all(b <= a + 1e-9 for a, b in zip(lengths[:-1], lengths[1:]))
    assert "tightening" not in plan(scenario).tight.stats  # recorded only when traced


def test_a_tight_path_from_the_grid_is_told_apart_from_the_descents():
    """Maze seed 73: the descents take a far door; the stats box and the narration say that
    pruned is the goal's descent's and tight the grid's shortest path, with both lengths."""
    from dapf.style import stats_html
    from dapf_core.scenarios.families import family_scene

    plans = plan(family_scene("maze", 73), trace=True)
    assert plans.tight.stats["descent_from"] == "grid" and plans.pruned.stats["descent_from"] == "goal"
    html = stats_html(plans)
    assert "pruned comes from <b>the goal's descent</b>, tight from <b>the grid's shortest path</b>" in html
    assert f"{plans.tight.stats['descent_length']:.1f}" in html
    t = Timeline(plans)
    tightening = t.at(t.total - 1)
    assert tightening.phase == "tighten" and "the shortest path over the same grid" in tightening.text
    assert f"({plans.tight.length:.1f})" in tightening.text
    assert "(from the grid's shortest path)" in t.at(t.total).text


def test_each_descent_holds_its_arrival_and_an_open_scene_says_what_did_not_happen(u_trap):
    from dapf.timeline import HOLD_SECONDS

    _, plans = u_trap
    t = Timeline(plans, classic=False)
    start = t.phases[0][1]
    assert t.seconds_per_event(start) == HOLD_SECONDS  # "reached the goal" stays readable
    assert t.seconds_per_event(start - 1) < 0.1 and t.seconds_per_event(start + 1) < 0.1
    empty = Timeline(plan(load_scenario(STATIC / "empty.json"), trace=True))
    texts = [empty.at(k).text for k in range(empty.total + 1)]
    assert any("no local minimum on the way" in x for x in texts) and not any("0 of 0" in x for x in texts)
    if empty.plans.tight.length == pytest.approx(empty.plans.pruned.length):
        assert any("already taut" in x for x in texts) and not any("pulled taut" in x for x in texts)


def test_the_classic_phase_walks_the_classic_path_to_where_it_stops(u_trap):
    _, plans = u_trap
    t = Timeline(plans)  # the replay's default: the classic walk first
    walk = np.asarray(plans.classic.stats["walk"])
    steps = len(walk) - 1
    assert t.phases[0] == ("classic", steps) and [p for p, _ in t.phases[1:3]] == ["start", "goal"]
    assert t.at(0).classic_steps == 1 and "step 0 of" in t.at(0).text
    for k in (1, steps // 2, steps - 1):  # one more point of the walk per event, in the walk's order
        frame = t.at(k)
        assert frame.phase == "classic" and frame.classic_steps == k + 1 and frame.current is None
    stuck = t.at(steps)
    x, y = plans.classic.stats["stuck_at"]
    assert stuck.classic_steps == steps + 1 and f"stuck at ({x:.1f}, {y:.1f})" in stuck.text and "no lower neighbour" in stuck.text
    after = t.at(steps + 1)  # then DAPF descends the same field, the classic walk staying drawn
    assert after.phase == "start" and after.classic_steps == steps + 1 and after.steps["start"] == 1
    assert t.seconds_per_event(steps) == HOLD_SECONDS  # the stuck walk holds before DAPF starts
    assert Timeline(plans, classic=False).phases[0][0] == "start"  # without it, the replay starts with DAPF


def test_the_descents_choice_reaches_the_planner_and_the_replay_follows_it():
    """The Planner folder's Descents entry becomes the `descents` parameter (and back), and a
    replay of one descent plays the start's alone, its legend naming only that one."""
    import viser

    from dapf.browser import free_port
    from dapf.panel import DESCENTS, Panel
    from dapf.style import replay_legend_html

    class Events:
        def __getattr__(self, name):
            return lambda *args, **kwargs: True

    server = viser.ViserServer(port=free_port(), verbose=False)
    try:
        panel = Panel(server.gui, Events(), ["u_trap"], on_layers=lambda names: None, on_camera=lambda preset: None,
                      on_presentation=lambda on: None, replay=Events())
        assert list(DESCENTS.values()) == [None, 1, 2]
        for label, n in DESCENTS.items():
            panel.descents.value = label
            assert panel.settings()[0]["descents"] == n
        panel.show_settings({"field": "short", "descents": 1}, "tight")
        assert panel.descents.value == "from the start only"
    finally:
        server.stop()
    s = Session(load_scenario(STATIC / "u_trap.json"))
    view = FakeView()
    s.attach(view)
    try:
        assert s.replanner.idle(60)
        assert s.change_settings({"field": "short", "descents": 1}, "tight") and s.replanner.idle(60)
        assert s.replay()
        (_, (_, plans)), = [c for c in view.calls if c[0] == "show_replay"]
        assert [t.source for t in plans.dapf.traces] == ["start"]
        t = Timeline(plans)
        assert [p for p, _ in t.phases] == ["classic", "start", "prune", "tighten", "done"]
        legend = replay_legend_html(tuple(t.traces))
        assert "cells taken from the start" in legend and "goal" not in legend
    finally:
        s.close()
