"""Dense windows (issue 22): the ``dense`` sampler simulates every candidate of a GRE window, the
file records the window, the reader and the splits keep a window together, and the training's
loss over a window's candidates (``TrainConfig.window_loss_weight``)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import torch

from bayesgrasp.core.errors import InputError
from bayesgrasp.core.window_geometry import target_windows, window_candidates, window_origins
from bayesgrasp.datagen.config import DatagenConfig, RunOptions
from bayesgrasp.datagen.factory import generate
from bayesgrasp.datagen.sampling import sample_dense_grasps
from bayesgrasp.learning import training, vpt
from bayesgrasp.learning.fitting import informative_windows, sample_groups, window_loss
from bayesgrasp.learning.splits import make_splits


def _bar_mask() -> np.ndarray:
    mask = np.zeros((300, 400), dtype=np.uint8)
    mask[140:160, 120:280] = 1  # a 160 x 20 px bar lying along u
    return mask


def test_each_block_of_54_is_every_candidate_of_one_of_the_objects_windows():
    mask = _bar_mask()
    mine = set(np.flatnonzero(target_windows(mask, 0)).tolist())
    uva, window, candidate = sample_dense_grasps(mask, 1, 3 * 54, np.random.default_rng(5))
    assert uva.dtype == np.float32 and uva.shape == (162, 3) and window.dtype == np.int16
    blocks = window.reshape(3, 54)
    assert (blocks == blocks[:, :1]).all() and len(set(blocks[:, 0].tolist())) == 3  # no window twice
    assert set(blocks[:, 0].tolist()) <= mine
    origins = window_origins()
    for b in range(3):
        want = window_candidates(tuple(origins[blocks[b, 0]])).astype(np.float32)
        np.testing.assert_array_equal(uva[54 * b : 54 * (b + 1)], want)
    np.testing.assert_array_equal(candidate, np.tile(np.arange(54), 3))
    again = sample_dense_grasps(mask, 1, 162, np.random.default_rng(5))
    np.testing.assert_array_equal(again[0], uva)
    # more blocks than the object has windows: the permutation repeats
    many = sample_dense_grasps(mask, 1, 54 * (len(mine) + 1), np.random.default_rng(1))[1].reshape(-1, 54)[:, 0]
    assert set(many.tolist()) == mine
    with pytest.raises(InputError, match="50 grasps is not a multiple of 54"):
        sample_dense_grasps(mask, 1, 50, np.random.default_rng(0))


def test_the_dense_config_needs_whole_windows():
    base = DatagenConfig.in_world("paper", objects=("screw",), grasps_per_object=54, grasps_per_scene=54)
    sampling = dataclasses.replace(base.sampling, scheme="dense")
    with pytest.raises(
        InputError, match=r"grasps_per_scene must be a multiple of 54 with the dense sampler .*, got 10"
    ):
        dataclasses.replace(base, sampling=sampling, grasps_per_scene=10)
    with pytest.raises(
        InputError, match=r"grasps_per_object must be a multiple of 54 with the dense sampler .*, got 60"
    ):
        dataclasses.replace(base, sampling=sampling, grasps_per_object=60)


@pytest.fixture(scope="module")
def dense_file(tmp_path_factory):
    """A real dense dataset: one scene of the screw, one window of 54 candidates simulated."""
    base = DatagenConfig.in_world("paper", objects=("screw",), grasps_per_object=54, grasps_per_scene=54, seed=4)
    cfg = dataclasses.replace(base, sampling=dataclasses.replace(base.sampling, scheme="dense"))
    out = tmp_path_factory.mktemp("dense") / "dense.h5"
    generate(cfg, out, RunOptions(workers=1, progress=False))
    return out


def test_a_dense_file_records_each_grasps_window_and_candidate(dense_file):
    import h5py

    from bayesgrasp.datagen.reader import open_vpt

    with h5py.File(dense_file) as f:
        window, candidate = f["grasps/window"][()], f["grasps/candidate"][()]
        u, v, a = f["grasps/u_px"][()], f["grasps/v_px"][()], f["grasps/angle_deg"][()]
    assert window.dtype == np.int16 and (window == window[0]).all()
    np.testing.assert_array_equal(candidate, np.arange(54))
    want = window_candidates(tuple(window_origins()[window[0]])).astype(np.float32)
    np.testing.assert_array_equal(np.stack([u, v, a], 1), want)  # the grasps are the window's candidates
    with open_vpt(dense_file) as f:
        assert {"grasps/window", "grasps/candidate"} <= set(f.extra_fields)
    data = vpt.load_vpt(dense_file)
    assert data.window is not None and (data.window == window[0]).all()
    assert len(np.unique(data.window_groups())) == 1
    aug = data.with_180_augmentation()  # the rotated copy is another image: another group
    assert len(np.unique(aug.window_groups())) == 2 and len(np.unique(aug.window_split_ids())) == 1


def test_files_of_the_other_samplers_have_no_window(tmp_path):
    cfg = DatagenConfig.in_world("paper", objects=("screw",), grasps_per_object=2, grasps_per_scene=2, seed=1)
    out = tmp_path / "a.h5"
    generate(cfg, out, RunOptions(workers=1, progress=False))
    import h5py

    with h5py.File(out) as f:
        assert "window" not in f["grasps"] and "candidate" not in f["grasps"]
    data = vpt.load_vpt(out)
    assert data.window is None and (data.window_groups() == -1).all()
    np.testing.assert_array_equal(data.window_split_ids(), data.grasp_row)


def _dense_bars(n_scenes: int = 8) -> vpt.VPTData:
    """Synthetic bars whose scenes' 54 grasps each stand for one dense window (window 3)."""
    data = vpt.synthetic_bar_data(np.random.default_rng(2), n_scenes=n_scenes, grasps_per_scene=54)
    return dataclasses.replace(data, window=np.full(data.n_grasps, 3, dtype=np.int16))


def test_a_windows_candidates_stay_on_one_side_of_every_split():
    data = _dense_bars()
    cfg = training.TrainConfig.quick(val_fraction=0.25)
    train_ds, val_ds, test_ds = make_splits(data, "scg", cfg)
    aug = data.with_180_augmentation()
    split_id = aug.window_split_ids()
    sides = []
    for ds in (train_ds, val_ds, test_ds):
        sides.append(set(split_id[ds.indices].tolist()))
        groups = sample_groups(ds)
        assert (groups >= 0).all() and all(np.sum(groups == g) == 54 for g in np.unique(groups))
    assert all(s for s in sides) and not (sides[0] & sides[1] or sides[0] & sides[2] or sides[1] & sides[2])


def test_the_window_loss_is_small_when_a_right_candidate_ranks_first():
    labels = torch.tensor([0, 1, 0, 0])
    flat = torch.zeros(4, 2)
    assert float(window_loss(flat, labels, [4])) == pytest.approx(np.log(4.0))  # uniform: -log(1/4)
    top = torch.tensor([[0.0, 0.0], [0.0, 8.0], [0.0, 0.0], [0.0, 0.0]])
    wrong = torch.tensor([[0.0, 8.0], [0.0, 0.0], [0.0, 0.0], [0.0, 0.0]])
    assert float(window_loss(top, labels, [4])) < 0.01 < np.log(4.0) < float(window_loss(wrong, labels, [4]))
    # two windows: the mean of each one's loss
    two = window_loss(torch.cat([flat, top]), torch.cat([labels, labels]), [4, 4])
    assert float(two) == pytest.approx((np.log(4.0) + float(window_loss(top, labels, [4]))) / 2)
    groups = np.array([0, 0, 1, 1, -1, 2, 2])
    y = np.array([1, 0, 1, 1, 0, 0, 1])
    assert [m.tolist() for m in informative_windows(groups, y)] == [[0, 1], [5, 6]]  # window 1 is all label 1


def test_training_with_the_window_loss_changes_the_network_and_needs_dense_windows(tmp_path):
    data = _dense_bars()
    cfg = training.TrainConfig(arch="cnn", input_px=32, epochs=2, batch_size=32, augment_180=False)
    plain = training.train(data, "scg", cfg, tmp_path / "plain", progress=False)
    ranked = training.train(
        data, "scg", dataclasses.replace(cfg, window_loss_weight=1.0), tmp_path / "ranked", progress=False
    )
    a, b = plain.model.state_dict(), ranked.model.state_dict()
    assert any(not torch.equal(a[k], b[k]) for k in a)  # the extra term moved the weights
    again = training.train(
        data, "scg", dataclasses.replace(cfg, window_loss_weight=1.0), tmp_path / "again", progress=False
    )
    assert all(torch.equal(again.model.state_dict()[k], b[k]) for k in b)  # seeded: the same weights
    no_windows = vpt.synthetic_bar_data(np.random.default_rng(2), n_scenes=4)
    with pytest.raises(InputError, match="needs dense windows"):
        training.train(no_windows, "scg", dataclasses.replace(cfg, window_loss_weight=1.0), tmp_path / "x")
    with pytest.raises(InputError, match="applies to the patch networks"):
        training.train(data, "gre", dataclasses.replace(cfg, window_loss_weight=1.0), tmp_path / "y")


def test_train_takes_a_dense_file_beside_another_and_refuses_two_worlds(dense_file, tmp_path, capsys):
    from bayesgrasp.cli import main

    cfg = DatagenConfig.in_world("paper", objects=("screw",), grasps_per_object=4, grasps_per_scene=2, seed=1)
    plain = tmp_path / "plain.h5"
    generate(cfg, plain, RunOptions(workers=1, progress=False))
    a, b = vpt.load_vpt(plain), vpt.load_vpt(dense_file)
    both = a.concatenate(b)
    assert (both.n_scenes, both.n_grasps) == (a.n_scenes + b.n_scenes, a.n_grasps + b.n_grasps)
    np.testing.assert_array_equal(both.window, np.concatenate([np.full(a.n_grasps, -1), b.window]))
    np.testing.assert_array_equal(both.rgb[both.scene_index[a.n_grasps :]], b.rgb[b.scene_index])
    assert len(np.unique(both.grasp_row)) == both.n_grasps and len(np.unique(both.scene_row)) == both.n_scenes
    assert (both.window_groups()[: a.n_grasps] == -1).all() and len(set(both.window_groups()[a.n_grasps :])) == 1
    args = ["train", "--data", str(plain), "--add-data", str(dense_file), "--model", "scg", "--quick"]
    args += ["--epochs", "1", "--min-epochs", "1", "--window-loss-weight", "1", "--no-progress"]
    assert main([*args, "--out", str(tmp_path / "run")]) == 0
    out = capsys.readouterr().out
    assert f"data: {plain} + {dense_file}: {both.n_scenes} scenes, {both.n_grasps} valid grasps" in out
    text = DatagenConfig.in_world("text", objects=("screw",), grasps_per_object=2, grasps_per_scene=2, seed=1)
    other = tmp_path / "text.h5"
    generate(text, other, RunOptions(workers=1, progress=False))
    assert main(["train", "--data", str(other), "--add-data", str(dense_file), "--model", "scg", "--out", "x"]) == 2
    assert "two worlds: 'text' and 'paper'" in capsys.readouterr().err
