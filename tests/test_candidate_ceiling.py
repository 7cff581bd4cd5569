"""The candidate-ceiling benchmark (benchmarks/candidate_ceiling.py) with real trials and real,
briefly trained networks (synthetic bar images: the networks' quality does not matter here, the
benchmark's bookkeeping does)."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

from bayesgrasp.benchmarks.candidate_ceiling import (
    OUTCOMES,
    PICKS,
    CeilingConfig,
    format_lines,
    in_window_auc,
    load_bank,
    main,
    outcome,
    run,
    score_bank,
)
from bayesgrasp.core.errors import InputError
from bayesgrasp.learning import training, vpt


def test_outcome_names_what_a_candidate_did():
    assert outcome(False, float("nan"), "", "screw") == "invalid"
    assert outcome(True, 0.97, "yogurt", "screw") == "other"
    assert outcome(True, 0.0, "", "screw") == "failure"
    assert outcome(True, 0.9, "", "screw") == "failure"  # nothing between both pads: not a grasp
    assert outcome(True, 0.0, "screw", "screw") == "failure"
    assert outcome(True, 0.4, "screw", "screw") == "falling"
    assert outcome(True, 0.7, "screw", "screw") == "slippery"
    assert outcome(True, 0.9, "screw", "screw") == "stable"


@pytest.fixture(scope="module")
def ran(tmp_path_factory):
    models = tmp_path_factory.mktemp("models")
    data = vpt.synthetic_bar_data(np.random.default_rng(0), n_scenes=6)
    cfg = training.TrainConfig(arch="cnn", input_px=32, epochs=1, batch_size=16, augment_180=False)
    for kind in ("gre", "scg", "vision"):
        training.train(data, kind, cfg, models / kind, progress=False)
    other = tmp_path_factory.mktemp("other")  # a second SCG / vision pair, another seed
    for kind in ("scg", "vision"):
        training.train(data, kind, dataclasses.replace(cfg, seed=5), other / kind, progress=False)
    bank = tmp_path_factory.mktemp("bank") / "bank.npz"
    return run(CeilingConfig(scenes=2, seed=3), models, progress=False, bank_path=bank), models, other, bank


def test_every_pick_and_candidate_is_accounted_for(ran):
    doc = ran[0]
    rows, s = doc["rows"], doc["summary"]
    assert len(rows) == 2
    for r in rows:
        assert sum(r["candidate_outcomes"].values()) == 54
        assert set(r["outcomes"]) == set(PICKS)
        for m in PICKS:
            assert r["outcomes"][m] in OUTCOMES
            assert r[m] == (r["outcomes"][m] == "stable")  # success = stable on the target
        assert r["best"] == (r["candidate_outcomes"]["stable"] > 0)
        assert r["n_success"] == r["candidate_outcomes"]["stable"]
        assert r["n_valid"] == 54 - r["candidate_outcomes"]["invalid"]
    for m in PICKS:
        assert sum(s["outcomes"][m].values()) == 2
        assert s["outcomes"][m]["stable"] == s[m]["successes"]
    vt = s["outcomes"]["vision_top"]
    assert s["headroom"] == pytest.approx((vt["slippery"] + vt["falling"]) / 2)
    text = "\n".join(format_lines(doc))
    assert "tactile headroom" in text and "all candidates" in text
    for n in ("scg", "vision"):  # the authors' rule: the mean success of a window's positive candidates
        vals = [r["random_positive"][n] for r in rows if r["random_positive"][n] is not None]
        rp = s["random_positive"][n]
        assert rp["windows_with_positive"] == len(vals) and rp["n"] == 2
        assert all(0.0 <= v <= 1.0 for v in vals)
        if vals:
            assert rp["rate"] == pytest.approx(np.mean(vals))
        assert f"{n} random positive (the authors' rule)" in text


def test_in_window_auc_pools_the_candidates_beside_the_test_split(ran, tmp_path):
    doc, models = ran[0], ran[1]
    a = doc["summary"]["in_window_auc"]
    for key, net in (("vision_held", "vision"), ("scg_stable", "scg")):
        want = json.loads((models / net / "results.json").read_text())["test"]["auc"]
        assert a[key]["test_split"] == pytest.approx(want, nan_ok=True)
        assert a[key]["windows_with_both"] <= 2
    # the SCG ranks the one stable candidate first (AUC 1), the vision network last (AUC 0)
    pooled = {
        "p_scg": [np.array([0.9, 0.1, 0.2]), np.array([0.3, 0.4])],
        "p_vis": [np.array([0.1, 0.9, 0.8]), np.array([0.5, 0.5])],
        "stable": [np.array([True, False, False]), np.array([False, False])],
        "held": [np.array([True, False, False]), np.array([False, False])],
    }
    r = in_window_auc(pooled, tmp_path)
    assert r["scg_stable"]["pooled"] == 1.0 and r["vision_held"]["pooled"] == 0.0
    assert r["scg_stable"]["window_mean"] == 1.0 and r["scg_stable"]["windows_with_both"] == 1
    assert r["scg_stable"]["test_split"] is None  # no checkpoints in tmp_path
    # a training from before issue 26 kept its figures in config.json: read there when no results.json
    (tmp_path / "scg").mkdir()
    (tmp_path / "scg" / "config.json").write_text(json.dumps({"config": {}, "test": {"auc": 0.75}}))
    (tmp_path / "vision").mkdir()
    (tmp_path / "vision" / "config.json").write_text(json.dumps({"config": {}}))  # today's: no figures
    (tmp_path / "vision" / "results.json").write_text(json.dumps({"test": {"auc": 0.5}}))
    r = in_window_auc(pooled, tmp_path)
    assert r["scg_stable"]["test_split"] == 0.75 and r["vision_held"]["test_split"] == 0.5
    assert "ROC AUC of SCG P(stable)" in "\n".join(format_lines(doc))


def test_a_saved_bank_ranks_again_without_simulating(ran, tmp_path, capsys):
    doc, models, other, bank_path = ran
    bank = load_bank(bank_path)
    assert bank["rgb"].shape == (2, 300, 400, 3) and bank["outcome"].shape == (2, 54)
    from bayesgrasp.learning.training import load_checkpoint

    same = score_bank(
        bank, load_checkpoint(models / "scg/model.pt"), load_checkpoint(models / "vision/model.pt"), models
    )
    assert same["rows"] == doc["rows"] and same["summary"] == doc["summary"]
    out = tmp_path / "rescored"
    assert main(["--models", str(other), "--bank", str(bank_path), "--out", str(out), "--no-progress"]) == 0
    again = json.loads((out / "candidate_ceiling.json").read_text())
    # the same scenes, windows and outcomes; only the networks' picks may differ
    assert [r["candidate_outcomes"] for r in again["rows"]] == [r["candidate_outcomes"] for r in doc["rows"]]
    assert [r["best"] for r in again["rows"]] == [r["best"] for r in doc["rows"]]
    assert again["models"] == str(other) and again["bank_models"] == str(models)
    assert "tactile headroom" in capsys.readouterr().out


def test_a_file_that_is_not_a_bank_is_refused(tmp_path):
    bad = tmp_path / "x.npz"
    np.savez(bad, rgb=np.zeros(3))
    with pytest.raises(InputError, match="not a candidate bank"):
        load_bank(bad)
    (tmp_path / "y.npz").write_text("not a zip")
    with pytest.raises(InputError, match="not a readable candidate bank"):
        load_bank(tmp_path / "y.npz")


def test_bad_config_is_refused():
    with pytest.raises(InputError, match="scenes"):
        CeilingConfig(scenes=0)
