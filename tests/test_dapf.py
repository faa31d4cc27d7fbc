import numpy as np
import pytest

from dapf_core.field.potential import compute_field
from dapf_core.field.spacing import rule_dh
from dapf_core.geometry.freespace import build_free_space
from dapf_core.geometry.predicates import polyline_length
from dapf_core.run.plan import plan
from dapf_core.scenarios.params import FieldParams
from dapf_core.scenarios.random import random_scenario
from dapf_core.scenarios.scenario import load_scenario

from .conftest import STATIC, assert_path_valid, obstacle_union

TRAPS = ["u_trap", "wall_gap", "narrow_passage", "l_shape", "maze", "goal_touching_obstacle",
         "touching_obstacles", "pinch_wall", "bounds_crossing", "empty", "dense_n150", "rotated_n60"]


def check_all(scenario, plans):
    union = obstacle_union(scenario)
    for key in ("dapf", "pruned", "tight", "vg"):
        r = getattr(plans, key)
        assert r.found, f"{scenario.name}: {key}: {r.reason}"
        assert_path_valid(scenario, r.path, union)
        assert r.length == pytest.approx(polyline_length(r.path))
    classic = plans.classic  # by its own rule: a valid path to the goal, or stuck with a reason
    if classic.found:
        assert_path_valid(scenario, classic.path, union)
    else:
        assert classic.reason.startswith("stuck in a local minimum at"), f"{scenario.name}: classic: {classic.reason}"
    vg = plans.vg.length
    assert plans.pruned.length <= plans.dapf.length + 1e-9
    assert plans.tight.length <= plans.pruned.length + 1e-9
    assert plans.tight.length >= vg * (1 - 1e-9)


@pytest.mark.parametrize("name", TRAPS)
@pytest.mark.parametrize("field", ["short", "paper"])
def test_traps_found_and_collision_free(name, field):
    s = load_scenario(STATIC / f"{name}.json")
    check_all(s, plan(s, FieldParams(field=field)))


@pytest.mark.parametrize("n", [10, 50, 100, 150, 200])
def test_paper_setting_random_scenes(n):
    for seed in range(6 if n <= 100 else 3):
        s = random_scenario(n, 1000 + seed)
        check_all(s, plan(s))


def test_rotated_and_dense_scenes():
    for seed in range(4):
        for s in (random_scenario(60, seed, rotated=True), random_scenario(100, seed, side=(20, 40))):
            check_all(s, plan(s))


def test_unreachable_is_answered_before_any_grid_is_built(monkeypatch):
    import dapf_core.descent.dapf as dapf_module

    def no_grid(*args, **kwargs):
        raise AssertionError("a grid was built for an unreachable goal")

    monkeypatch.setattr(dapf_module, "labelled_grid", no_grid)
    s = load_scenario(STATIC / "unreachable.json")
    plans = plan(s)
    for key in ("dapf", "pruned", "tight", "vg"):
        r = getattr(plans, key)
        assert not r.found and r.length is None and len(r.path) == 0
    assert plans.field is None  # answered by the exact free-space check, before any grid


def test_trap_escapes_a_local_minimum_and_reports_it():
    s = load_scenario(STATIC / "u_trap.json")
    plans = plan(s)
    assert plans.dapf.stats["local_minima"] >= 1
    minima = np.array(plans.dapf.stats["minima"])
    # The recorded minimum lies in the cup of the U (x in 250..400, y in 255..495).
    assert ((minima[:, 0] > 250) & (minima[:, 0] < 400) & (minima[:, 1] > 255) & (minima[:, 1] < 495)).any()


def test_parameters_follow_the_rule_and_are_reported():
    s = random_scenario(100, 1)
    fs = build_free_space(s)
    dh, why = rule_dh(s, fs, FieldParams())
    assert dh <= 0.085 * 3500 / 100 + 1e-12
    f = compute_field(s, fs, FieldParams(field="paper"))
    diag = np.hypot(750, 750)
    assert f.used["k_g"] == pytest.approx(0.8 / diag)  # eq. 7
    assert f.used["k_o"] == pytest.approx(diag / (f.used["p"] * 100))  # eq. 8
    assert f.used["k_r"] == pytest.approx(10 * f.used["dh"])  # eq. 9
    override = compute_field(s, fs, FieldParams(dh=5.0, k_g=0.01))
    assert override.used["dh"] == 5.0 and override.used["k_g"] == 0.01


def test_blocked_nodes_footprints_never_touch_obstacles():
    s = random_scenario(40, 2, rotated=True)
    fs = build_free_space(s)
    f = compute_field(s, fs, FieldParams())
    import shapely
    hx, hy = (f.xs[1] - f.xs[0]) / 2, (f.ys[1] - f.ys[0]) / 2
    gx, gy = np.meshgrid(f.xs, f.ys)
    free = ~f.blocked
    boxes = shapely.box(gx[free] - hx, gy[free] - hy, gx[free] + hx, gy[free] + hy)
    assert not shapely.intersects(boxes, fs.obstacles).any()
    # And nodes far inside an obstacle are blocked.
    centres = shapely.points(np.column_stack([gx.ravel(), gy.ravel()]))
    deep = shapely.contains(fs.obstacles.buffer(-hx * 3), centres).reshape(gx.shape)
    assert f.blocked[deep].all()


@pytest.mark.parametrize("make", [
    lambda: random_scenario(60, 4),  # convex parts: the half-plane fast path
    lambda: random_scenario(60, 5, rotated=True),
    lambda: random_scenario(150, 6, side=(20, 40), min_gap=0),  # overlaps merge into non-convex parts
    lambda: load_scenario(STATIC / "maze.json"),
    lambda: load_scenario(STATIC / "touching_obstacles.json"),
    lambda: load_scenario(STATIC / "bounds_crossing.json"),
])
def test_blocked_mask_is_exactly_the_nodes_whose_cell_touches_an_obstacle(make):
    import shapely

    from dapf_core.field.grid import blocked_mask, build_grid

    s = make()
    fs = build_free_space(s)
    xs, ys = build_grid(s, 7.3)
    blocked = blocked_mask(fs, xs, ys)
    hx, hy = (xs[1] - xs[0]) / 2, (ys[1] - ys[0]) / 2
    gx, gy = np.meshgrid(xs, ys)

    def touching(pad):
        boxes = shapely.box(gx - hx - pad, gy - hy - pad, gx + hx + pad, gy + hy + pad)
        return shapely.intersects(boxes, fs.obstacles)

    assert (blocked >= touching(0.0)).all()  # every touching cell is blocked ...
    assert (blocked <= touching(1e-6)).all()  # ... and only those (up to the hair of margin)


def test_two_descents_keep_the_shorter_and_paper_preset_uses_one():
    s = load_scenario(STATIC / "l_shape.json")
    one = plan(s, FieldParams(descents=1))
    two = plan(s, FieldParams())
    check_all(s, two)
    assert two.tight.length <= one.tight.length + 1e-9 and two.pruned.stats["descent_from"] in ("start", "goal", "both")
    np.testing.assert_array_equal(two.dapf.path, one.dapf.path)  # the raw path is the start's descent
    assert two.dapf.stats["descents"] == 2 and "descents" not in one.dapf.stats
    assert "descents" not in plan(s, FieldParams(field="paper")).dapf.stats


def test_walk_joining_both_descents_is_pruned_tightened_and_collision_free():
    """Seed 211 is a scene where the walk over both descents' pruned paths wins."""
    s = random_scenario(60, 211, side=(20, 40))
    plans = plan(s)
    check_all(s, plans)
    assert plans.pruned.stats["descent_from"] == plans.tight.stats["descent_from"] == "both"
    assert plans.tight.length < plan(s, FieldParams(descents=1)).tight.length - 1e-6


@pytest.mark.parametrize("bad", [0, 3, 1.5, "2"])
def test_descents_parameter_is_validated(bad):
    from dapf_core.scenarios.scenario import ScenarioError, scenario_from_dict

    doc = {"bounds": [0, 0, 10, 10], "start": [1, 1], "goal": [9, 9], "obstacles": [], "params": {"descents": bad}}
    with pytest.raises(ScenarioError, match="params.descents"):
        scenario_from_dict(doc)


def test_grid_crosses_pinch_points_by_portals():
    """The wall's only gaps are corner pinches no grid cell fits through: the descent steps
    across one (the raw path holds a pinch point) and the tight path is optimal."""
    s = load_scenario(STATIC / "pinch_wall.json")
    plans = plan(s)
    check_all(s, plans)
    pinches = {(75.0 * k, 375.0) for k in range(1, 10)}
    assert pinches & {tuple(p) for p in plans.dapf.path.tolist()}
    assert plans.tight.length <= plans.vg.length * 1.02
    for field in ("paper",):  # one descent, the paper's field: the portals serve it too
        check_all(s, plan(s, FieldParams(field=field)))


def test_gap_narrower_than_the_finest_grid_is_crossed_at_its_neck():
    """An obstacle flush with the bounds but 0.05 from them at one corner: the only way round
    is that gap, far below the grid spacing the cell cap allows."""
    from dapf_core.scenarios.scenario import scenario_from_dict

    doc = {"bounds": [0, 0, 100, 100], "start": [20, 20], "goal": [20, 80], "obstacles": [
        [[0, 45], [99.95, 45], [99.95, 55], [0, 55]],  # leaves 0.05 at the right bound
    ]}
    s = scenario_from_dict(doc)
    plans = plan(s, FieldParams(max_cells=2_000))
    check_all(s, plans)
    assert (plans.dapf.path[:, 0] > 99.9).any()  # through the neck, by the right bound


def test_start_equal_to_goal_is_found_with_no_walk():
    from dapf_core.scenarios.scenario import scenario_from_dict

    s = scenario_from_dict({"bounds": [0, 0, 10, 10], "start": [3, 3], "goal": [3, 3], "obstacles": [[[5, 5], [6, 5], [6, 6]]]})
    plans = plan(s)
    for key in ("dapf", "pruned", "tight", "vg"):
        r = getattr(plans, key)
        assert r.found and r.length == 0.0 and tuple(r.path[0]) == tuple(r.path[-1]) == (3.0, 3.0)


def test_grid_labels_equal_scipy_ndimage_label():
    """The compiled 8-connected labelling numbers the parts like ndimage.label (raster order)."""
    from scipy import ndimage

    from dapf_core.descent.labels import _label_free

    rng = np.random.default_rng(0)
    for k in range(40):
        blocked = rng.random((rng.integers(1, 40), rng.integers(1, 50))) < rng.uniform(0.1, 0.9)
        want, _ = ndimage.label(~blocked, structure=np.ones((3, 3)))
        got = np.zeros(blocked.shape, dtype=np.int32)
        _label_free(blocked, got)
        assert np.array_equal(got, want), k
