"""Simulate only what the label needs (issue 22): a trial whose fingers closed on nothing stops at
its close read (``ProtocolConfig.stop_empty_close``), one whose hand is empty with the scene at
rest at a later read stops there (``stop_empty_hand``), and either record is the full trial's."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from bayesgrasp.sim import Cell, Grasp
from bayesgrasp.sim.objects.registry import get_object
from bayesgrasp.sim.worlds import get_world

# (u, v, angle): beside the lying flashlight (air), across it (held), along its end (one pad on it)
GRASPS = ((329.5, 149.5, 0.0), (139.5, 149.5, 90.0), (199.5, 149.5, 0.0), (199.5, 236.0, 0.0))


# the flashlight lost in the lift (the first two, both pads on it at the close) or touched by one
# pad and never held (the last): no empty close, but an empty hand once the arm has lifted
LATER = ((203.2, 182.3, 97.9), (202.8, 126.3, 70.5), (216.3, 176.0, 117.1))


def _records(world: str, stop: bool, hand: bool = True, grasps=GRASPS, seeds=(5, 6, 7, 8)):
    cfg = get_world(world).cell
    cfg = dataclasses.replace(
        cfg, protocol=dataclasses.replace(cfg.protocol, stop_empty_close=stop, stop_empty_hand=hand)
    )
    cell = Cell([get_object("flashlight")], cfg)
    scene = cell.new_scene(0, np.array([[*cfg.scene.workspace_center_xy_m, 0.0]]))
    return cell.run_trials([scene] * len(grasps), [Grasp(*g) for g in grasps], list(seeds), nthread=1)


def _assert_same(full, short, grasps):
    for g, a, b in zip(grasps, full, short):
        np.testing.assert_array_equal(a.tactile_counts, b.tactile_counts, err_msg=str(g))
        np.testing.assert_array_equal(a.pad_channels, b.pad_channels, err_msg=str(g))
        assert a.truth.to_dict() == b.truth.to_dict(), g
        assert (a.valid, a.invalid_reason) == (b.valid, b.invalid_reason), g


def test_a_trial_whose_hand_is_empty_after_the_close_stops_there_with_the_full_trials_record():
    seeds = (7, 7, 7)
    full = _records("paper", False, False, LATER, seeds)
    close_only = _records("paper", True, False, LATER, seeds)
    short = _records("paper", True, True, LATER, seeds)
    _assert_same(full, short, LATER)
    # none of them closed on nothing; each stops once the arm has lifted, at under a third of the steps
    assert [a.n_steps for a in close_only] == [a.n_steps for a in full]
    assert all(b.n_steps < a.n_steps / 3 for a, b in zip(full, short)), [
        (a.n_steps, b.n_steps) for a, b in zip(full, short)
    ]
    assert [a.truth.grasped_object for a in full] == ["flashlight", "flashlight", ""]
    assert not any(a.truth.lifted for a in full)


@pytest.mark.parametrize("world", ["text", "paper"])
def test_a_trial_that_closed_on_nothing_stops_with_the_full_trials_record(world):
    full, short = _records(world, False, False), _records(world, True, False)
    _assert_same(full, short, GRASPS)
    stopped = [a.n_steps > b.n_steps for a, b in zip(full, short)]
    # the two grasps beside the object close on air and stop (at under a third of the steps);
    # the grasp across the object holds it and runs to the end
    assert stopped[0] and stopped[1] and not stopped[2], stopped
    assert short[0].n_steps < full[0].n_steps / 3
    assert not full[0].tactile_counts.any() and full[2].tactile_counts.sum() > 100


@pytest.mark.slow
def test_the_window_benchmark_labels_54_candidates_as_the_full_trials_do(tmp_path):
    """One five-object window (text world, about a minute): identical records, empty closes stopped."""
    import json

    from bayesgrasp.benchmarks import window_labels

    assert window_labels.main(["--world", "text", "--scenes", "1", "--out", str(tmp_path)]) == 0
    doc = json.loads((tmp_path / "window_labels.json").read_text())
    assert doc["candidates"] == 54 and doc["identical_close"] == 54 and doc["identical_hand"] == 54
    assert 0 < doc["stopped_close"] <= doc["stopped_hand"]


def test_the_window_benchmark_refuses_bad_input(tmp_path, capsys):
    from bayesgrasp.benchmarks import window_labels

    for args, said in ((["--world", "moon"], "unknown world 'moon'"), (["--scenes", "0"], "--scenes")):
        assert window_labels.main([*args, "--out", str(tmp_path / "w")]) == 2
        assert said in capsys.readouterr().err
    assert not (tmp_path / "w").exists()
