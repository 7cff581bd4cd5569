"""Hogan's benchmark in the simulated cell (sim/hogan.py) and the validation benchmark's pieces.

Real MuJoCo: the 200 g box (60 x 50 x 70 mm) at the workspace centre, grasped across its
60 mm side at the centre (held), with the pads just reaching past its edge (lost in a later
cycle, or during action 2) and beside it (never lifted). About 10 s of wall time in all.
"""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest

from bayesgrasp.benchmarks.metric_consistency import (
    ConsistencyConfig,
    GraspSampling,
    agreement,
    confusion,
    precision_recall,
    sample_grasps,
)
from bayesgrasp.benchmarks.metric_consistency import run as run_consistency
from bayesgrasp.benchmarks.tactile_calibration import choose, counts_at, p_better
from bayesgrasp.core.errors import InputError
from bayesgrasp.datagen.sampling import object_frame
from bayesgrasp.sim import Cell, CellConfig, Grasp
from bayesgrasp.sim.camera import world_to_pixel
from bayesgrasp.sim.hogan import HoganConfig, _DropWatch, run_hogan
from bayesgrasp.sim.objects.registry import get_object
from bayesgrasp.sim.protocol import ACTIONS

CENTRE = np.array([[0.5, 0.0, 0.0]])
MAX_TIME_S = 12.0  # about 4 action cycles of 2.9 s


def _pixel(cell: Cell, x_m: float, y_m: float) -> tuple[float, float]:
    u, v = world_to_pixel(cell.config.camera, np.array([x_m, y_m, 0.0]), 0.0)[:2]
    return float(u), float(v)


# without reading noise, so that the counts are exactly the rescaled taxel loads (the
# calibration benchmark's premise, tested below)
QUIET = dataclasses.replace(CellConfig(), tactile=dataclasses.replace(CellConfig().tactile, noise_n=0.0))


@pytest.fixture(scope="module")
def box():
    cell = Cell([get_object("box")], QUIET)
    scene = cell.new_scene(0, CENTRE)
    # fingers along image u (world y), across the box's 60 mm side (world x); image v = world -x
    grasps = {
        "centred": Grasp(*_pixel(cell, 0.5, 0.0), 0.0),
        "edge_late": Grasp(*_pixel(cell, 0.5 - 0.0345, 0.0), 0.0),  # pads 6.5 mm over the edge
        "edge_early": Grasp(*_pixel(cell, 0.5 - 0.0365, 0.0), 0.0),  # pads 4.5 mm over the edge
        "beside": Grasp(*_pixel(cell, 0.5 - 0.060, 0.0), 0.0),  # only air between the pads
    }
    names = list(grasps)
    seeds = list(range(len(names)))
    cfg = HoganConfig(max_time_s=MAX_TIME_S)
    results = run_hogan(cell, [scene] * len(names), [grasps[n] for n in names], seeds, cfg)
    return {
        "cell": cell,
        "scene": scene,
        "grasps": grasps,
        "seeds": dict(zip(names, seeds)),
        "config": cfg,
        "res": dict(zip(names, results)),
    }


def _cycle_s(box, name: str) -> float:
    """The protocol's 4 actions with their settles, as this trial ran them alone."""
    cell = box["cell"]
    plan, _ = cell.plan(box["scene"], box["grasps"][name])
    res = cell._simulate([box["scene"]], [plan], [box["seeds"][name]], 1, None)[0]
    seg = res.segments
    start = seg[ACTIONS[0]][0]
    return (seg[ACTIONS[-1]][0] + seg[ACTIONS[-1]][1] - start) * cell.model.opt.timestep


def test_protocol_record_is_bit_identical_to_run_trials(box):
    cell, scene, names = box["cell"], box["scene"], list(box["grasps"])
    recs = cell.run_trials([scene] * len(names), [box["grasps"][n] for n in names], [box["seeds"][n] for n in names])
    for name, rec in zip(names, recs):
        h = box["res"][name].record
        np.testing.assert_array_equal(h.tactile_counts, rec.tactile_counts, err_msg=name)
        assert h.truth.to_dict() == rec.truth.to_dict(), name
        assert h.valid == rec.valid, name
        # run_trials stops a trial that closed on nothing at its close read, or whose hand is
        # empty at a later read (ProtocolConfig.stop_empty_close, stop_empty_hand: the same
        # record); Hogan's benchmark runs every protocol to its end
        assert h.n_steps == rec.n_steps or (not rec.truth.held[-1] and rec.n_steps < h.n_steps), name


def test_taxel_forces_rescale_to_the_counts_of_any_calibration(box):
    cell, names = box["cell"], list(box["grasps"])
    cpn0 = cell.config.tactile.counts_per_n
    for name in names:
        r = box["res"][name]
        np.testing.assert_array_equal(counts_at(r.taxel_forces_n, cpn0), r.record.tactile_counts, err_msg=name)
    cfg = QUIET
    other = Cell(
        [get_object("box")], dataclasses.replace(cfg, tactile=dataclasses.replace(cfg.tactile, counts_per_n=35.0))
    )
    recs = other.run_trials(
        [other.new_scene(0, CENTRE)] * 2, [box["grasps"]["centred"], box["grasps"]["edge_early"]], [0, 2]
    )
    for name, rec in zip(("centred", "edge_early"), recs):
        np.testing.assert_array_equal(
            counts_at(box["res"][name].taxel_forces_n, 35.0), rec.tactile_counts, err_msg=name
        )


def test_centred_grasp_survives_the_whole_shaking(box):
    r = box["res"]["centred"]
    assert r.valid, r.invalid_reason
    assert r.record.truth.lifted and r.record.truth.drop_phase == -1
    assert not r.dropped
    assert r.shake_time_s == MAX_TIME_S and r.metric == 1.0
    assert r.cycle_s == pytest.approx(_cycle_s(box, "centred"), abs=1e-12)
    assert r.action_ends_s[-1] == pytest.approx(r.cycle_s, abs=1e-12)
    assert r.cycles == int(MAX_TIME_S // r.cycle_s)
    pre_shake_s = r.record.sim_time_s - r.cycle_s  # up to the end of the hold
    assert r.sim_time_s == pytest.approx(pre_shake_s + MAX_TIME_S, abs=1e-9)


def test_grasp_never_lifted_scores_zero_and_is_not_shaken_on(box):
    r = box["res"]["beside"]
    assert r.valid and not r.record.truth.lifted
    assert r.shake_time_s == 0.0 and r.metric == 0.0 and not r.dropped and r.cycles == 0
    assert r.sim_time_s == pytest.approx(r.record.sim_time_s)


def test_drop_in_a_later_cycle_is_found_and_that_trial_stops(box):
    r = box["res"]["edge_late"]
    cycle = _cycle_s(box, "edge_late")
    assert r.cycle_s == pytest.approx(cycle, abs=1e-12)
    assert r.valid, r.invalid_reason
    assert r.record.truth.drop_phase == -1, "held through the protocol's own 4 actions"
    assert r.dropped, f"expected a drop within {MAX_TIME_S} s, survived {r.shake_time_s} s"
    assert cycle < r.shake_time_s < MAX_TIME_S
    assert r.metric == pytest.approx(r.shake_time_s / MAX_TIME_S)
    # stopped once confirmed: at most the confirmation window and one check after the drop
    pre = r.record.sim_time_s - cycle
    assert r.sim_time_s <= pre + r.shake_time_s + box["config"].drop_confirm_s + box["config"].check_interval_s + 1e-9
    assert r.cycles == int(r.shake_time_s // cycle)


def test_drop_during_the_protocol_falls_in_the_action_the_truth_names(box):
    r = box["res"]["edge_early"]
    k = r.record.truth.drop_phase
    assert r.valid and r.dropped and 1 <= k <= 4, (k, r.shake_time_s)
    ends = list(r.action_ends_s)
    start = 0.0 if k == 1 else ends[k - 2]
    assert start < r.shake_time_s <= ends[k - 1] + 1e-9, (start, r.shake_time_s, ends[k - 1])


def test_results_do_not_depend_on_the_batch(box):
    cell, scene = box["cell"], box["scene"]
    alone = run_hogan(cell, [scene], [box["grasps"]["edge_late"]], [box["seeds"]["edge_late"]], box["config"])[0]
    batched = box["res"]["edge_late"]
    assert alone.shake_time_s == batched.shake_time_s and alone.dropped == batched.dropped
    np.testing.assert_array_equal(alone.record.tactile_counts, batched.record.tactile_counts)
    np.testing.assert_array_equal(alone.taxel_forces_n, batched.taxel_forces_n)


def test_result_serializes_with_the_metric(box):
    d = box["res"]["edge_late"].to_dict()
    json.dumps(d)
    assert d["hogan_metric"] == pytest.approx(d["shake_time_s"] / MAX_TIME_S, abs=1e-4)
    assert d["record"]["tactile_counts"] == box["res"]["edge_late"].record.tactile_counts.tolist()


def test_drop_watch_needs_the_loss_to_last():
    w = _DropWatch(2, confirm_steps=250)
    assert not w.update(0, 100, contact=False)  # lost at step 100 ...
    assert not w.update(0, 225, contact=True)  # ... caught again: cleared
    assert not w.update(0, 350, contact=False)
    assert not w.update(0, 475, contact=False)
    assert w.update(0, 600, contact=False) and w.drop[0] == 350  # lost for 250 steps: at 350
    immediate = _DropWatch(1, confirm_steps=0)
    assert immediate.update(0, 125, contact=False) and immediate.drop[0] == 125


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"max_time_s": 0.0}, "max_time_s must be a finite number > 0 s"),
        ({"max_time_s": float("nan")}, "max_time_s"),
        ({"check_interval_s": -1.0}, "check_interval_s"),
        ({"max_time_s": 1.0, "check_interval_s": 2.0}, "must not exceed max_time_s"),
        ({"drop_confirm_s": -0.1}, "drop_confirm_s must be in [0, 10] s"),
    ],
)
def test_config_rejects_bad_values_with_one_line(kwargs, message):
    with pytest.raises(InputError) as err:
        HoganConfig(**kwargs)
    assert message in str(err.value) and "\n" not in str(err.value)


def test_mismatched_inputs_raise(box):
    with pytest.raises(InputError, match="same length"):
        run_hogan(box["cell"], [box["scene"]], [], [0])


# --------------------------------------------------------------- the benchmark's pieces
def test_grasps_are_drawn_on_the_object_pixels_with_the_documented_angles():
    mask = np.zeros((300, 400), bool)
    mask[140:160, 100:300] = True  # a bar along u: principal axis at 0 deg, cross at 90 deg
    assert object_frame(mask.astype(np.uint8), 1).axis_deg % 180 == pytest.approx(0.0, abs=1e-6)
    s = GraspSampling(uniform_angle_fraction=0.5, cross_jitter_deg=20.0)
    grasps = sample_grasps(mask, 400, np.random.default_rng(3), s)
    assert all(mask[int(g.v_px), int(g.u_px)] for g in grasps)
    ang = np.array([g.angle_deg for g in grasps])
    assert np.all((ang >= 0) & (ang < 180))
    near_cross = np.abs(ang - 90.0) <= 20.0 + 1e-9
    # half cross grasps, plus the uniform ones that land within +-20 deg (40/180 of them)
    assert near_cross.mean() == pytest.approx(0.5 + 0.5 * 40 / 180, abs=0.06)
    again = sample_grasps(mask, 400, np.random.default_rng(3), s)
    assert grasps == again


def test_confusion_precision_recall_and_agreement():
    truth = np.array([0, 0, 1, 2, 2, 3, 3, 3])
    pred = np.array([0, 3, 1, 3, 2, 3, 3, 2])
    cm = confusion(truth, pred)
    assert cm.tolist() == [[1, 0, 0, 1], [0, 1, 0, 0], [0, 0, 1, 1], [0, 0, 1, 2]]
    pr = {p["class"]: p for p in precision_recall(cm)}
    assert pr["stable"]["precision"] == pytest.approx(2 / 4) and pr["stable"]["recall"] == pytest.approx(2 / 3)
    assert pr["failure"]["precision"] == 1.0 and pr["failure"]["recall"] == 0.5
    ag = agreement(cm)
    assert ag["accuracy"] == pytest.approx(5 / 8)
    assert ag["balanced_accuracy"] == pytest.approx((0.5 + 1 + 0.5 + 2 / 3) / 4)
    empty = precision_recall(confusion(np.array([3]), np.array([3])))
    assert math.isnan(empty[1]["precision"]) and math.isnan(empty[1]["recall"])


def test_benchmark_end_to_end_writes_outputs_with_config_and_seed(tmp_path):
    cfg = ConsistencyConfig(
        preset="test", objects=("box",), grasps_per_object=3, max_time_s=4.0, sampling=GraspSampling(grasps_per_scene=3)
    )
    s = run_consistency(cfg, seed=5, out=tmp_path, progress=False)
    for f in (
        "grasps.csv",
        "trials.npz",
        "scatter.png",
        "confusion.csv",
        "confusion.png",
        "precision_recall.csv",
        "config.json",
        "summary.json",
    ):
        assert (tmp_path / f).stat().st_size > 0, f
    conf = json.loads((tmp_path / "config.json").read_text())
    assert conf["seed"] == 5 and conf["config"]["grasps_per_object"] == 3
    assert conf["cell_config"]["tactile"]["counts_per_n"] == CellConfig().tactile.counts_per_n
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert (
        summary["n_valid"] == s["n_valid"]
        and sum(map(sum, summary["confusion_rows_truth_cols_metric"])) == s["n_valid"]
    )
    assert s["n_valid"] + s["n_invalid"] == s["attempts_per_object"]["box"]


def test_calibration_choice_needs_bootstrap_evidence():
    rng = np.random.default_rng(0)
    truth = rng.integers(0, 4, 400)
    perfect = truth.copy()
    noisy = np.where(rng.random(400) < 0.3, (truth + 1) % 4, truth)
    assert p_better(truth, noisy, perfect, 500, 0) == 1.0
    assert p_better(truth, perfect, noisy, 500, 0) == 0.0
    assert p_better(truth, noisy, noisy, 500, 0) == 0.0  # equal is not better
    rows = [
        {"counts_per_n": c, "balanced_accuracy": b, "saturated_fraction": sat}
        for c, b, sat in ((10.0, 0.80, 0.0), (18.0, 0.85, 0.0), (20.0, 0.85, 0.0), (22.0, 0.85, 0.0), (40.0, 0.90, 0.5))
    ]
    best = choose(rows, max_saturated_fraction=0.01)  # 40 saturates; 18, 20 and 22 tie
    assert best["counts_per_n"] == 20.0 and best["tied_range"] == [18.0, 22.0]
