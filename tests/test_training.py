"""Training, checkpoints and evaluation (bayesgrasp.learning.training), with real training on synthetic images."""

import csv
import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest
import torch

from bayesgrasp.core.errors import InputError, UnknownNameError
from bayesgrasp.learning import networks, training, vpt

torch.set_num_threads(1)

TABLE1 = Path(__file__).resolve().parents[1] / "bayesgrasp" / "core" / "paper_table1.json"


def _bars(n_scenes=4, per_scene=10, seed=0):
    return vpt.synthetic_bar_data(np.random.default_rng(seed), n_scenes=n_scenes, grasps_per_scene=per_scene)


def _two_objects(data):
    """Rename the bar of the odd scenes to 'rod' (two objects for leave-one-out)."""
    names = tuple(("rod",) if s % 2 else ("bar",) for s in range(data.n_scenes))
    obj = np.where(data.scene_index % 2 == 1, "rod", "bar")
    return dataclasses.replace(data, object_names=names, object_name=obj)


@pytest.fixture(scope="module")
def fitted(tmp_path_factory):
    """32 training grasps (bar across vs along the finger line), 8 test grasps, 12 epochs."""
    out = tmp_path_factory.mktemp("scg")
    cfg = training.TrainConfig(epochs=12, batch_size=8, test_fraction=0.2, augment_180=False, seed=3)
    return training.train(_bars(), "scg", cfg, out, progress=False), cfg


def test_short_training_fits_32_samples(fitted):
    result, _ = fitted
    assert result.n_train == 32 and result.n_test == 8
    assert result.train_accuracy >= 0.95
    assert len(result.history) == 12
    # The running (train-mode) loss is noisy epoch to epoch; its best late value must beat the first.
    assert min(h.train_loss for h in result.history[6:]) < result.history[0].train_loss


def test_outputs_written(fitted):
    result, cfg = fitted
    out = result.out_dir
    for name in ("model.pt", "config.json", "results.json", "history.csv", "history.png"):
        assert (out / name).is_file(), name
    meta = json.loads((out / "config.json").read_text())
    res = json.loads((out / "results.json").read_text())
    assert meta["model_kind"] == "scg" and meta["arch"] == "compact" and meta["seed"] == 3
    assert meta["label_rule"] == "grasp patch: 1 if score > 0.85 else 0" and meta["threshold"] == 0.85
    assert meta["config"]["batch_size"] == 8 and meta["config"]["epochs"] == 12
    assert meta["weights_source"].startswith(("scratch:", "imagenet:"))
    assert res["n_train"] == 32 and res["train_accuracy"] == result.train_accuracy
    with open(out / "history.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 12 and set(rows[0]) == {
        "epoch",
        "train_loss",
        "train_accuracy",
        "test_loss",
        "test_accuracy",
        "seconds",
        "validation_loss",
    }
    assert (out / "history.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    ckpt = torch.load(out / "model.pt", weights_only=False)
    assert ckpt["config"] == dataclasses.asdict(cfg.resolved("scg")) and ckpt["seed"] == 3


def test_reloaded_checkpoint_predicts_identically(fitted):
    result, _ = fitted
    loaded = training.load_checkpoint(result.checkpoint)
    assert not loaded.training and loaded.kind == "scg" and loaded.input_px == 64
    ds = vpt.scg_patches(_bars(seed=5), 64)
    images = np.stack([ds.image(i) for i in range(len(ds))])
    np.testing.assert_array_equal(loaded.predict_proba(images), result.model.predict_proba(images))


def test_training_is_reproducible_and_leaves_the_global_rng_alone(tmp_path):
    cfg = training.TrainConfig(epochs=1, batch_size=8, seed=11)
    torch.manual_seed(123)
    state = torch.get_rng_state()
    a = training.train(_bars(2, 8), "vision", cfg, tmp_path / "a", progress=False)
    assert torch.equal(torch.get_rng_state(), state)
    b = training.train(_bars(2, 8), "vision", cfg, tmp_path / "b", progress=False)
    assert a.history[0].train_loss == b.history[0].train_loss
    for (k, v), w in zip(a.model.state_dict().items(), b.model.state_dict().values()):
        assert torch.equal(v, w), k


def test_split_by_grasp_keeps_augmented_copies_together():
    data = _bars(4, 10)
    train_ds, test_ds = training.make_datasets(data, "scg", training.TrainConfig(test_fraction=0.25))
    aug = train_ds.data
    assert aug.n_grasps == 80 and len(train_ds) + len(test_ds) == 80
    tr, te = set(aug.grasp_row[train_ds.indices]), set(aug.grasp_row[test_ds.indices])
    assert not tr & te and len(te) == 10


def test_leave_one_object_out_never_shows_the_held_out_object():
    data = _two_objects(_bars(4, 10))
    cfg = training.TrainConfig(augment_180=False)
    train_ds, test_ds = training.make_datasets(data, "scg", cfg, holdout_object="rod")
    assert set(data.object_name[test_ds.indices]) == {"rod"} and len(test_ds) == 20
    assert "rod" not in set(data.object_name[train_ds.indices]) and len(train_ds) > 0
    wtrain, wtest = training.make_datasets(data, "gre", cfg, holdout_object="rod")
    for ds, shows in ((wtrain, False), (wtest, True)):
        for s, k, _ in ds.items:
            x, y = ds.origins[k]
            assert bool(data.object_pixels(int(s), "rod")[y : y + 100, x : x + 100].any()) is shows
    with pytest.raises(UnknownNameError, match="holdout_object 'cup' is not in the dataset; valid: bar, rod"):
        training.make_datasets(data, "scg", cfg, holdout_object="cup")


def test_gre_trains_on_windows(tmp_path):
    cfg = training.TrainConfig(epochs=1, test_fraction=0.5)
    r = training.train(_bars(2, 10), "gre", cfg, tmp_path, progress=False)
    assert r.n_train > 0 and r.n_test > 0
    assert json.loads((tmp_path / "config.json").read_text())["config"]["batch_size"] == 20


def test_evaluate_reports_the_paper_numbers_beside(tmp_path):
    data = _two_objects(_bars(4, 6))
    cfg = training.TrainConfig(epochs=1, augment_180=False)
    report = training.evaluate(data, "scg", cfg, tmp_path, progress=False)
    assert [h.object_name for h in report.holdout] == ["bar", "rod"]
    assert report.paper_train == 0.92 and report.paper_test == 0.86
    assert all(h.paper is None for h in report.holdout)  # not paper objects
    assert 0.0 <= report.train_accuracy <= 1.0
    table = report.format_table()
    assert "known objects, test" in table and "86%" in table and "leave-one-out rod" in table
    vision = training.EvaluationReport("vision", 0.5, 0.5, None, None, ())
    assert vision.paper_test is None


def test_paper_numbers_match_table1():
    ref = json.loads(TABLE1.read_text())["classification_accuracy"]
    assert training.PAPER_KNOWN_ACCURACY == ref["known_objects"]
    loo = {k: v for k, v in ref["leave_one_object_out_test"].items() if k != "mean"}
    assert training.PAPER_HOLDOUT_ACCURACY == loo


def test_config_defaults_are_the_paper_and_are_validated():
    cfg = training.TrainConfig()
    assert (cfg.epochs, cfg.lr, cfg.arch) == (165, 0.01, "compact")
    assert cfg.resolved("gre").batch_size == 20 and cfg.resolved("scg").batch_size == 25
    assert cfg.resolved("vision").batch_size == 25 and cfg.resolved("scg").input_px == 64
    assert training.TrainConfig(arch="paper").resolved("gre").input_px == 224
    q = training.TrainConfig.quick()
    assert (q.arch, q.epochs, q.min_epochs, q.patience, q.val_fraction) == ("cnn", 60, 20, 8, 0.15)
    assert q.patch_px == 160 and q.input_px == 32 and q.class_weighting and q.max_train_samples is None
    with pytest.raises(InputError, match="TrainConfig.patience needs a validation split"):
        training.TrainConfig(patience=3)
    with pytest.raises(InputError, match=r"TrainConfig.val_fraction must be in \[0, 1\), got 1.5"):
        training.TrainConfig(val_fraction=1.5)
    with pytest.raises(dataclasses.FrozenInstanceError):
        cfg.epochs = 3
    with pytest.raises(InputError, match="TrainConfig.epochs must be an integer >= 1, got 0"):
        training.TrainConfig(epochs=0)
    with pytest.raises(InputError, match=r"TrainConfig.test_fraction must be in \[0, 1\), got 1.0"):
        training.TrainConfig(test_fraction=1.0)
    with pytest.raises(UnknownNameError, match="unknown arch 'big'; valid: paper, cnn, compact"):
        training.TrainConfig(arch="big")
    with pytest.raises(InputError, match="checkpoint not found"):
        training.load_checkpoint("/nonexistent/model.pt")


def test_checkpoint_reader_refuses_other_files(tmp_path, fitted):
    junk = tmp_path / "junk.pt"
    junk.write_bytes(b"not a checkpoint")
    with pytest.raises(InputError, match="cannot read .*junk.pt as a torch checkpoint"):
        training.load_checkpoint(junk)
    torch.save({"format": 99}, tmp_path / "other.pt")
    with pytest.raises(InputError, match="is not a bayesgrasp checkpoint of format 1"):
        training.load_checkpoint(tmp_path / "other.pt")
    with pytest.raises(InputError, match="holds a 'scg' network; expected one of: gre"):
        training.load_checkpoint(fitted[0].checkpoint, kinds=("gre",))


def test_report_table_and_json(tmp_path):
    h = (
        training.HoldoutAccuracy("screw", 0.5, 10, 4, 0.66, balanced_accuracy=0.625, auc=0.75, majority_accuracy=0.75),
        training.HoldoutAccuracy("metal_bar", float("nan"), 10, 0, 0.83),
    )
    test = {"balanced_accuracy": 0.7, "auc": 0.81, "majority_accuracy": 0.6}
    r = training.EvaluationReport("scg", 1.0, 0.75, 0.92, 0.86, h, n_train=40, n_test=8, test=test)
    lines = r.format_table().splitlines()
    assert lines[0].startswith("scg classification (1 if score > 0.85 else 0); majority = ")
    assert lines[2].split() == ["known", "objects,", "train", "100%", "92%", "40"]
    assert lines[3].split() == ["known", "objects,", "test", "75%", "0.70", "0.81", "60%", "86%", "8"]
    assert lines[4].split() == ["leave-one-out", "screw", "50%", "0.62", "0.75", "75%", "66%", "4"]
    assert lines[5].split() == ["leave-one-out", "metal_bar", "-", "-", "-", "-", "83%", "0"]
    assert lines[6].split()[:6] == ["leave-one-out", "mean", "50%", "0.62", "0.75", "75%"]
    assert r.holdout_mean == 0.5 and r.paper_holdout_mean == pytest.approx(0.745)
    assert r.holdout_balanced_mean == 0.625
    assert training.no_nan(r.to_dict())["holdout"][1]["test_accuracy"] is None


def test_classification_figures_balanced_accuracy_auc_and_majority():
    labels = np.array([1, 1, 1, 1, 1, 1, 0, 0])
    # P(1) rises with the index: the ranking puts every positive above... all but one negative
    p1 = np.array([0.9, 0.8, 0.7, 0.6, 0.55, 0.2, 0.65, 0.1])
    logits = torch.from_numpy(np.log(np.stack([1 - p1, p1], axis=1)))
    f = training.classification_figures(labels, logits, majority_class=1)
    assert f["accuracy"] == pytest.approx(6 / 8)  # 0.2 -> 0 (wrong), 0.65 -> 1 (wrong)
    assert f["balanced_accuracy"] == pytest.approx((5 / 6 + 1 / 2) / 2)
    assert f["auc"] == pytest.approx(9 / 12)  # 0.65 beats 0.6, 0.55, 0.2; 0.1 beats none
    assert f["majority_accuracy"] == 0.75 and f["n_positive"] == 6
    constant = torch.zeros((8, 2))
    assert training.classification_figures(labels, constant)["balanced_accuracy"] == 0.5


def test_leave_one_out_tests_every_grasp_aimed_at_the_object_misses_included():
    data = _two_objects(_bars(4, 10))
    # the rod's scenes: make two grasps misses (nothing between the fingers)
    obj = data.object_name.copy()
    rod_rows = np.flatnonzero(obj == "rod")[:2]
    obj[rod_rows] = ""
    data = dataclasses.replace(data, object_name=obj)
    cfg = training.TrainConfig(augment_180=False)
    _, test_ds = training.make_datasets(data, "scg", cfg, holdout_object="rod")
    assert len(test_ds) == 20 and set(rod_rows) <= set(test_ds.indices.tolist())


def test_validation_split_early_stopping_keeps_the_best_epoch(tmp_path):
    cfg = training.TrainConfig(
        epochs=30, batch_size=8, lr=0.05, val_fraction=0.25, patience=3, min_epochs=4, augment_180=False, seed=1
    )
    tr, va, te = training.make_splits(_bars(6, 10), "scg", cfg)
    rows = [set(ds.data.grasp_row[ds.indices].tolist()) for ds in (tr, va, te)]
    assert not (rows[0] & rows[1]) and not (rows[0] & rows[2]) and not (rows[1] & rows[2])
    assert len(va) == 12 and len(te) == 12 and len(tr) == 36
    r = training.train(_bars(6, 10), "scg", cfg, tmp_path, progress=False)
    vals = [h.validation_loss for h in r.history]
    assert r.best_epoch == 1 + int(np.argmin(vals))
    assert len(r.history) < 30 and len(r.history) - r.best_epoch == 3  # stopped 3 epochs after the best
    res = json.loads((tmp_path / "results.json").read_text())
    assert res["best_epoch"] == r.best_epoch and res["n_validation"] == 12
    assert set(res["test"]) >= {"accuracy", "balanced_accuracy", "auc", "majority_accuracy"}


def test_plain_cnn_trains_and_its_checkpoint_keeps_the_patch_size(tmp_path):
    cfg = training.TrainConfig(arch="cnn", epochs=2, batch_size=8, patch_px=160, augment_180=False)
    r = training.train(_bars(2, 8), "scg", cfg, tmp_path, progress=False)
    assert r.model.backbone_name == "cnn4" and r.weights_source == "scratch: no ImageNet weights exist for cnn4"
    loaded = training.load_checkpoint(r.checkpoint)
    assert loaded.patch_px == 160 and loaded.input_px == 64


def test_evaluate_checks_holdout_names_before_training(tmp_path):
    with pytest.raises(UnknownNameError, match="holdout object 'cup' is not in the dataset; valid: bar"):
        training.evaluate(_bars(2, 4), "scg", training.TrainConfig(epochs=1), tmp_path, holdout_objects=("cup",))
    assert not (tmp_path / "known").exists()


def test_init_from_copies_the_gre_backbone_and_not_the_head(tmp_path):
    quick = dict(arch="cnn", input_px=32, epochs=1, batch_size=8, augment_180=False)
    gre = training.train(_bars(2, 8), "gre", training.TrainConfig(**quick), tmp_path / "gre", progress=False)
    assert gre.model.backbone_name == "cnn4s"  # strided; the SCG's cnn4 has the same conv and BN tensors
    gre_state = training.read_checkpoint(gre.checkpoint)["state_dict"]
    model, _ = networks.build_network("scg", "cnn", 32, pretrained=False)
    fresh_head = model.net.classifier[2].weight.detach().clone()
    n = training.init_from_state(model, gre_state, gre.checkpoint)
    own = model.state_dict()
    assert n == len(own) - 4  # all but the head's weight and bias and the normalisation buffers
    first = "net.features.0.weight"
    assert torch.equal(own[first], gre_state[first])
    assert torch.equal(model.net.classifier[2].weight, fresh_head)
    # through train(): the config records it and the weights source says so
    cfg = training.TrainConfig(**quick, init_from=str(gre.checkpoint))
    r = training.train(_bars(2, 8), "scg", cfg, tmp_path / "scg", progress=False)
    assert f"tensors from {gre.checkpoint}" in r.weights_source
    assert json.loads((tmp_path / "scg" / "config.json").read_text())["config"]["init_from"] == str(gre.checkpoint)
    compact, _ = networks.build_network("scg", "compact", 64, pretrained=False)
    with pytest.raises(InputError, match="do not fit a mobilenet_v3_small"):
        training.init_from_state(compact, gre_state, gre.checkpoint)


def test_the_training_estimate_follows_the_backbone_and_the_input_size():
    from bayesgrasp.cli.train import CPU_S_PER_SAMPLE_EPOCH, estimate_text

    data = _bars(n_scenes=150, per_scene=10)  # 1500 grasps, 3000 with the 180 deg copies
    compact = training.TrainConfig(arch="compact", epochs=20)
    # 2400 training samples x 20 epochs x 2.5 ms, plus a third of the 600 test samples: 129 s
    assert estimate_text(data, "scg", compact) == "20 epochs x 2400 training samples: about 2 min on CPU (2 cores)"
    quick = estimate_text(data, "scg", training.TrainConfig.quick(epochs=20))
    assert quick.startswith("20 epochs x ") and quick.endswith("about 1 min on CPU (2 cores)")
    paper = estimate_text(data, "scg", training.TrainConfig(arch="paper", epochs=20))
    ratio = CPU_S_PER_SAMPLE_EPOCH["resnet50"] / (CPU_S_PER_SAMPLE_EPOCH["cnn4"] / 4)
    assert paper.endswith(f"h on CPU (2 cores); --quick trains the plain CNN at 32 px, about {ratio:.0f} x faster")
    # the GRE trains VGG-16 in the paper family: slower per sample than the ResNet-50 of the SCG
    gre = training.TrainConfig(arch="paper", epochs=1, max_train_samples=1000, max_test_samples=1)
    scg = dataclasses.replace(gre)
    assert float(estimate_text(data, "gre", gre).split("about ")[1].split()[0]) > float(
        estimate_text(data, "scg", scg).split("about ")[1].split()[0]
    )


def test_materialise_cuts_a_prefix_and_class_weights_invert_the_frequencies():
    data = _bars()
    cfg = training.TrainConfig(epochs=1, test_fraction=0.2, augment_180=False).resolved("scg")
    train_ds, _, _ = training.make_splits(data, "scg", cfg)
    x, y = training.materialise(train_ds)
    x5, y5 = training.materialise(train_ds, first=5)
    assert x5.shape[0] == 5 and torch.equal(x5, x[:5]) and torch.equal(y5, y[:5])
    w = training.class_weights(torch.tensor([0, 0, 0, 1]))
    torch.testing.assert_close(w, torch.tensor([4 / 6, 4 / 2]))
    # an absent class counts once: counts (1, 2), n = 3
    torch.testing.assert_close(training.class_weights(torch.tensor([1, 1])), torch.tensor([3 / 2, 3 / 4]))


def test_mirror_batch_flips_each_sample_by_its_own_draws_and_keeps_the_batch_order():
    from bayesgrasp.learning.fitting import mirror_batch

    x = torch.arange(6 * 3 * 4 * 4, dtype=torch.uint8).reshape(6, 3, 4, 4)
    out = mirror_batch(x, torch.Generator().manual_seed(5))
    g = torch.Generator().manual_seed(5)
    lr, ud = torch.rand(6, generator=g) < 0.5, torch.rand(6, generator=g) < 0.5
    assert lr.any() and (~lr).any() and ud.any() and (~ud).any()  # the seed draws every case
    for i in range(6):
        want = x[i]
        want = want.flip(-1) if lr[i] else want
        want = want.flip(-2) if ud[i] else want
        assert torch.equal(out[i], want), i
    assert torch.equal(x, torch.arange(6 * 3 * 4 * 4, dtype=torch.uint8).reshape(6, 3, 4, 4))  # input untouched


def test_mirror_augment_changes_the_weights_and_is_reproducible(tmp_path):
    base = dict(epochs=3, batch_size=8, test_fraction=0.2, augment_180=False, seed=3)
    runs = {}
    for name, mirror in (("plain", False), ("mirror_a", True), ("mirror_b", True)):
        cfg = training.TrainConfig(**base, mirror_augment=mirror)
        res = training.train(_bars(), "scg", cfg, tmp_path / name, progress=False)
        runs[name] = torch.cat([p.detach().flatten() for p in res.model.parameters()])
    assert torch.equal(runs["mirror_a"], runs["mirror_b"])
    assert not torch.equal(runs["plain"], runs["mirror_a"])
    saved = json.loads((tmp_path / "mirror_a" / "config.json").read_text())
    assert saved["config"]["mirror_augment"] is True
