"""The slip-separability analysis (benchmarks/slip_separability.py) on trials whose answer is known."""

from __future__ import annotations

import json

import numpy as np
import pytest

from bayesgrasp.benchmarks.slip_separability import (
    evaluate,
    fit_combination,
    load_trials,
    main,
    roc_auc,
    roc_points,
)
from bayesgrasp.core.metric import GraspClass


def test_roc_auc_of_separating_reversed_and_tied_scores():
    pos = np.array([False, False, True, True])
    assert roc_auc(pos, np.array([0.0, 1.0, 2.0, 3.0])) == 1.0
    assert roc_auc(pos, np.array([3.0, 2.0, 1.0, 0.0])) == 0.0
    assert roc_auc(pos, np.zeros(4)) == 0.5
    assert np.isnan(roc_auc(np.zeros(4, bool), np.arange(4.0)))
    fpr, tpr = roc_points(pos, np.array([0.0, 1.0, 2.0, 3.0]))
    assert tpr[np.searchsorted(fpr, 0.0, side="right") - 1] == 1.0  # every slip found before any false alarm
    assert (fpr[0], tpr[0], fpr[-1], tpr[-1]) == (0.0, 0.0, 1.0, 1.0)
    assert np.isclose(np.trapezoid(tpr, fpr), 1.0)


def _trials(path, n: int, twist_tells: bool, seed: int) -> None:
    """n held grasps (a steady 300-count strip), a quarter of them slippery; when
    ``twist_tells`` the slippery ones' twist moment changes by 20-40 N mm between reads and the
    stable ones' by under 1 N mm, else every twist change is drawn from the same range."""
    rng = np.random.default_rng(seed)
    counts = np.zeros((n, 5, 5), np.int32)
    counts[:, :, 1:4] = 100  # 300 counts on three taxels, the same at every read: eq. 1 stable
    slippery = np.arange(n) < n // 4
    pads = np.zeros((n, 5, 4), np.float32)
    steps = rng.uniform(0.0, 1.0, (n, 4))
    if twist_tells:
        steps[slippery] = rng.uniform(20.0, 40.0, (int(slippery.sum()), 4))
    else:
        steps = rng.uniform(0.0, 40.0, (n, 4))
    pads[:, 1:, 2] = np.cumsum(steps, axis=1)
    truth = np.where(slippery, GraspClass.SLIPPERY, GraspClass.STABLE)
    np.savez(path, tactile_counts=counts, pad_channels=pads, valid=np.ones(n, bool), truth_class=truth)


def test_a_channel_that_tells_slips_gives_auc_1_and_a_perfect_frontier(tmp_path):
    _trials(tmp_path / "fit.npz", 80, True, 0)
    _trials(tmp_path / "test.npz", 60, True, 1)
    model = fit_combination(load_trials(tmp_path / "fit.npz"))
    r = evaluate(load_trials(tmp_path / "test.npz"), model, recall=0.8)
    assert r["feature_auc"]["twist_total_change"] == 1.0
    assert r["feature_auc"]["eq1_slip_x"] == 0.5  # the strip's pressures never change
    assert r["combined_auc"] == 1.0
    assert r["oracle_frontier"]["accuracy"] == 1.0
    assert r["held_slippery"] == 15 and r["held_slippery_or_stable"] == 60


def test_recall_counts_the_slips_eq1_reads_as_falls(tmp_path):
    """A slip whose strip total drops below 30 % is a fall for eq. 1: no slippery/stable rule
    can recall it, so it caps the recall and is left out of the held grasps."""
    _trials(tmp_path / "fit.npz", 80, True, 0)
    _trials(tmp_path / "test.npz", 40, True, 1)
    a = dict(np.load(tmp_path / "test.npz"))
    a["tactile_counts"][0, 2:] = 10  # grasp 0 (slippery): 300 counts after the lift, 30 after action 2
    np.savez(tmp_path / "test.npz", **a)
    model = fit_combination(load_trials(tmp_path / "fit.npz"))
    r = evaluate(load_trials(tmp_path / "test.npz"), model, recall=0.9)
    assert r["truth_slippery"] == 10 and r["held_slippery"] == 9
    assert r["recall_ceiling"] == 0.9
    assert r["oracle_frontier"]["slippery_recall"] == 0.9  # 9 of 10, the fall counted as missed
    assert r["oracle_frontier"]["accuracy"] == 39 / 40
    assert evaluate(load_trials(tmp_path / "test.npz"), model, recall=0.95)["oracle_frontier"] is None


def test_a_channel_independent_of_the_truth_stays_near_chance(tmp_path):
    _trials(tmp_path / "fit.npz", 400, False, 2)
    _trials(tmp_path / "test.npz", 400, False, 3)
    model = fit_combination(load_trials(tmp_path / "fit.npz"))
    r = evaluate(load_trials(tmp_path / "test.npz"), model, recall=0.8)
    assert abs(r["combined_auc"] - 0.5) < 0.1
    # keeping 80 % of the slips then costs most stable grasps: far from the 0.90 target
    assert r["oracle_frontier"]["accuracy"] < 0.6


def test_command_writes_its_figures(tmp_path, capsys):
    _trials(tmp_path / "fit.npz", 80, True, 0)
    _trials(tmp_path / "test.npz", 40, True, 1)
    out = tmp_path / "out"
    rc = main(["--fit", str(tmp_path / "fit.npz"), "--test", str(tmp_path / "test.npz"), "--out", str(out)])
    assert rc == 0
    doc = json.loads((out / "slip_separability.json").read_text())
    assert doc["files"][str(tmp_path / "test.npz")]["combined_auc"] == 1.0
    assert len(doc["model"]["weights"]) == len(doc["model"]["features"])
    assert "oracle frontier" in capsys.readouterr().out
    assert (out / "roc.png").stat().st_size > 10_000  # a drawn figure, not an empty canvas


@pytest.mark.parametrize("bad", ["missing.npz", "notnpz.npz", "nokeys.npz", "array.npy", "nopads.npz", "shape.npz"])
def test_files_that_are_not_trials_are_refused_in_one_line(tmp_path, capsys, bad):
    (tmp_path / "notnpz.npz").write_bytes(b"\x00 not a zip")
    np.savez(tmp_path / "nokeys.npz", a=np.zeros(3))
    np.save(tmp_path / "array.npy", np.zeros((5, 5)))
    _trials(tmp_path / "ok.npz", 40, True, 0)
    a = dict(np.load(tmp_path / "ok.npz"))
    np.savez(tmp_path / "nopads.npz", **{**a, "pad_channels": np.full_like(a["pad_channels"], np.nan)})
    np.savez(tmp_path / "shape.npz", **{**a, "tactile_counts": a["tactile_counts"][:, :4]})
    rc = main(["--fit", str(tmp_path / bad), "--test", str(tmp_path / "ok.npz"), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert rc == 2 and err.count("\n") == 1 and bad in err
    assert not (tmp_path / "out").exists()


def test_a_test_file_that_is_the_fit_file_is_refused(tmp_path, capsys):
    _trials(tmp_path / "fit.npz", 40, True, 0)
    rc = main(["--fit", str(tmp_path / "fit.npz"), "--test", str(tmp_path / "fit.npz"), "--out", str(tmp_path / "o")])
    assert rc == 2 and "is the --fit file" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()
