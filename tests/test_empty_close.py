"""Simulate only what the label needs (issue 22): a trial whose fingers closed on nothing stops at
its close read (``ProtocolConfig.stop_empty_close``), and its record is the full trial's."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from bayesgrasp.sim import Cell, Grasp
from bayesgrasp.sim.objects.registry import get_object
from bayesgrasp.sim.worlds import get_world

# (u, v, angle): beside the lying flashlight (air), across it (held), along its end (one pad on it)
GRASPS = ((329.5, 149.5, 0.0), (139.5, 149.5, 90.0), (199.5, 149.5, 0.0), (199.5, 236.0, 0.0))


def _records(world: str, stop: bool):
    cfg = get_world(world).cell
    cfg = dataclasses.replace(cfg, protocol=dataclasses.replace(cfg.protocol, stop_empty_close=stop))
    cell = Cell([get_object("flashlight")], cfg)
    scene = cell.new_scene(0, np.array([[*cfg.scene.workspace_center_xy_m, 0.0]]))
    return cell.run_trials([scene] * len(GRASPS), [Grasp(*g) for g in GRASPS], [5, 6, 7, 8], nthread=1)


@pytest.mark.parametrize("world", ["text", "paper"])
def test_a_trial_that_closed_on_nothing_stops_with_the_full_trials_record(world):
    full, short = _records(world, False), _records(world, True)
    for g, a, b in zip(GRASPS, full, short):
        np.testing.assert_array_equal(a.tactile_counts, b.tactile_counts, err_msg=str(g))
        np.testing.assert_array_equal(a.pad_channels, b.pad_channels, err_msg=str(g))
        assert a.truth.to_dict() == b.truth.to_dict(), g
        assert (a.valid, a.invalid_reason) == (b.valid, b.invalid_reason), g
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
    assert doc["candidates"] == 54 and doc["identical"] == 54 and doc["stopped"] > 0


def test_the_window_benchmark_refuses_bad_input(tmp_path, capsys):
    from bayesgrasp.benchmarks import window_labels

    for args, said in ((["--world", "moon"], "unknown world 'moon'"), (["--scenes", "0"], "--scenes")):
        assert window_labels.main([*args, "--out", str(tmp_path / "w")]) == 2
        assert said in capsys.readouterr().err
    assert not (tmp_path / "w").exists()
