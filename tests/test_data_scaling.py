"""The data-scaling benchmark (issue 22): nested datasets are the smaller datasets made alone
(real MuJoCo trials, real HDF5 files), its refusals, and (slow) the whole benchmark end to end
with its resume."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

from bayesgrasp.benchmarks import data_scaling
from bayesgrasp.core.errors import InputError
from bayesgrasp.datagen.config import DatagenConfig, RunOptions
from bayesgrasp.datagen.factory import generate
from bayesgrasp.learning.vpt import load_vpt

ARRAYS = ("rgb", "object_mask", "scene_row", "rotated", "scene_index", "u_px", "v_px", "angle_deg", "score")
ARRAYS += ("grasp_class", "object_name", "grasp_row")


def assert_same_data(a, b) -> None:
    for name in ARRAYS:
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
    assert a.object_names == b.object_names


def test_the_first_scenes_of_a_dataset_are_the_smaller_dataset_made_alone(tmp_path):
    big = DatagenConfig(objects=("tennis_container", "yogurt"), grasps_per_object=4, grasps_per_scene=2, seed=5)
    small = dataclasses.replace(big, grasps_per_object=2)
    quiet = RunOptions(progress=False)
    generate(big, tmp_path / "big.h5", quiet)
    generate(small, tmp_path / "small.h5", quiet)
    full, alone = load_vpt(tmp_path / "big.h5"), load_vpt(tmp_path / "small.h5")
    cut = full.first_scenes(2)
    assert (full.n_scenes, cut.n_scenes) == (4, 2) and full.n_grasps > cut.n_grasps
    assert_same_data(cut, alone)
    # the 180 deg copies go with their sources: cutting the augmented data cuts both
    assert_same_data(full.with_180_augmentation().first_scenes(2), alone.with_180_augmentation())
    assert full.first_scenes(4).n_grasps == full.n_grasps
    with pytest.raises(InputError, match="n_scenes"):
        full.first_scenes(0)


def test_held_top_counts_only_windows_that_offer_a_held_candidate():
    def row(pick: str, held: int) -> dict:
        counts = {o: 0 for o in ("invalid", "other", "failure", "falling", "slippery", "stable")}
        counts["slippery"], counts["failure"] = held, 54 - held
        return {"outcomes": {"scg_top": pick}, "candidate_outcomes": counts}

    rows = [row("stable", 3), row("failure", 2), row("slippery", 1), row("failure", 0)]
    got = data_scaling.held_top(rows, "scg_top")
    assert got == {"held": 2, "windows_any_held": 3, "rate": 2 / 3}


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--sizes", "1500,1510"], "--sizes: 1510 is not a multiple of 50"),
        (["--sizes", "3000,1500"], "--sizes must increase"),
        (["--sizes", "15x"], "--sizes takes comma-separated whole numbers"),
        (["--sizes", "0"], "--sizes"),
        (["--world", "moon"], "moon"),
        (["--bank-known", "k.npz"], "give both --bank-known and --bank-novel"),
        (["--table1-attempts", "-1"], "--table1-attempts"),
    ],
)
def test_bad_input_is_one_line_exit_2_and_nothing_is_written(tmp_path, capsys, args, message):
    out = tmp_path / "out"
    assert data_scaling.main(["--out", str(out), *args]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and message in err, err
    assert not out.exists()


def test_a_bank_of_another_set_is_refused_before_any_work(tmp_path, capsys):
    from bayesgrasp.benchmarks.candidate_ceiling import CeilingConfig

    bank = tmp_path / "bank.npz"
    cfg = json.dumps(dataclasses.asdict(CeilingConfig(set_name="novel", world="paper")))
    keys = {k: np.zeros(1) for k in ("rgb", "object_mask", "target", "window", "candidates", "outcome")}
    np.savez(bank, **keys, random_pick=np.zeros(1), object_names=np.asarray(["a"]), config=np.asarray(cfg),
             bank_models=np.asarray("m"))  # fmt: skip
    out = tmp_path / "out"
    code = data_scaling.main(["--out", str(out), "--bank-known", str(bank), "--bank-novel", str(bank)])
    err = capsys.readouterr().err
    assert code == 2 and "a bank of set 'novel'" in err and "needs set 'known'" in err
    assert not out.exists()


@pytest.mark.slow
def test_the_benchmark_end_to_end_and_its_resume(tmp_path, capsys):
    """Two sizes in the text world (2 ms steps), one bank scene per set, one Table I attempt per
    object: every output written, sizes nested, a second run reads every row back."""
    out = tmp_path / "scaling"
    argv = ["--out", str(out), "--sizes", "50,100", "--world", "text", "--bank-scenes", "1"]
    argv += ["--table1-attempts", "1", "--no-progress"]
    assert data_scaling.main(argv) == 0
    doc = json.loads((out / "data_scaling.json").read_text())
    assert [r["grasps"] for r in doc["rows"]] == [50, 100]
    assert doc["rows"][0]["scenes"] == 5 and doc["rows"][1]["scenes"] == 10
    for r in doc["rows"]:
        assert set(r["bank"]) == {"known", "novel"} and set(r["table1"]) == {"known", "novel"}
        assert r["test"]["scg"]["n_train"] > 0 and r["bank"]["known"]["n_scenes"] == 1
        assert r["table1"]["known"]["rates"]["bayesian"]["n"] > 0
    for name in ("data_scaling.md", "data_scaling.png", "banks/known.npz", "n100/models/scg/model.pt"):
        assert (out / name).is_file(), name
    capsys.readouterr()
    assert data_scaling.main(argv) == 0
    again = capsys.readouterr().out
    assert json.loads((out / "data_scaling.json").read_text())["rows"] == doc["rows"]
    assert "SCG top-1" in again
