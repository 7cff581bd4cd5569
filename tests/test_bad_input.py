"""Bad input to every command: one line naming the bad value, exit 2, no traceback, nothing on disk.

One table over every ``bayesgrasp`` command and the benchmark scripts (issue 10): each row is
the arguments, the expected exit status and a piece of the one line the user must see. Every
row runs in an empty working folder (the default outputs land there) with its input files
in a separate folder; afterwards both must be as they were: no output, no empty folder, no
temporary file. The refusals come before any simulation or training (the whole table runs
in seconds per row).

Paths that cannot be written even by root: ``/sys`` (sysfs refuses new files and folders),
a path under a regular file, and an existing folder where a file should go.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest
import torch
from test_train_cli import write_synthetic_vpt

from bayesgrasp.cli import main

UNWRITABLE = "/sys/bayesgrasp-test-out"
BOX = ["--object", "box", "--u", "199.5", "--v", "149.5", "--angle-deg", "90"]


@pytest.fixture(scope="module")
def inputs(tmp_path_factory) -> Path:
    """The input files the table refers to as ``{in}/NAME``."""
    d = tmp_path_factory.mktemp("inputs")
    write_synthetic_vpt(d / "vpt.h5", n_scenes=4, grasps_per_scene=4)
    (d / "garbage.bin").write_bytes(b"\x00not a file of any kind\xff" * 10)
    for name in ("garbage.h5", "garbage.npy", "garbage.pt"):
        (d / name).write_bytes(b"\x00not a file of any kind\xff" * 10)
    (d / "a_file").write_text("a plain file\n")
    (d / "exists.h5").write_bytes(b"")
    (d / "folder.h5").mkdir()
    (d / "folder.png").mkdir()
    (d / "folder.mp4").mkdir()
    (d / "bad.json").write_text("{not json")
    (d / "dict.json").write_text('{"a": 1}')
    (d / "ragged.json").write_text("[[1, 2], [3]]")
    (d / "text.txt").write_text("hello")
    (d / "noext").write_text("hello")
    np.save(d / "shape44.npy", np.zeros((4, 4)))
    np.save(d / "nan.npy", np.full((5, 5), np.nan))
    np.save(d / "negative.npy", np.full((5, 5), -1))
    np.save(d / "huge.npy", np.full((5, 5), 5000))
    import h5py

    with h5py.File(d / "noschema.h5", "w") as f:
        f.create_dataset("grasps/tactile_counts", data=np.zeros((1, 5, 5), np.int32))
    with h5py.File(d / "schema3.h5", "w") as f:
        f.attrs["schema_version"] = 3  # a version no reader of this package knows
    with h5py.File(d / "notactile.h5", "w") as f:
        f.attrs["schema_version"] = 1
    torch.save({"fc.weight": torch.zeros(2, 2)}, d / "wrong_weights.pt")
    torch.save([1, 2, 3], d / "list.pt")
    import h5py as _h5

    shutil.copy(d / "vpt.h5", d / "nodepth.h5")
    with _h5.File(d / "nodepth.h5", "a") as f:
        del f["scenes/depth"]
    from bayesgrasp.learning import training, vpt

    quick = training.TrainConfig(arch="cnn", input_px=32, epochs=1, batch_size=8, augment_180=False)
    gre = training.train(
        vpt.synthetic_bar_data(np.random.default_rng(0), 2, 4), "gre", quick, d / "gre", progress=False
    )
    shutil.copy(gre.checkpoint, d / "gre.pt")
    from bayesgrasp.learning import pretraining

    tiny = pretraining.PretrainConfig(n_patches=16, epochs=1, batch_size=8)  # --quick's 32 px and 160 px patch
    pretraining.pretrain(vpt.load_vpt(d / "vpt.h5", with_depth=True), tiny, d / "pretext", progress=False)
    (d / "models_empty").mkdir()
    (d / "mesh_dir_nomanifest").mkdir()
    (d / "mesh_dir_badjson").mkdir()
    (d / "mesh_dir_badjson" / "manifest.json").write_text("{oops")
    (d / "mesh_dir_nomass").mkdir()
    (d / "mesh_dir_nomass" / "manifest.json").write_text(json.dumps({"m.stl": {"scale": 1}}))
    (d / "plots_under_file").write_text("")
    return d


def _train(*extra: str) -> list[str]:
    return ["train", "--data", "{in}/vpt.h5", "--model", "scg", "--out", "runs/x", "--quick", *extra]


def _pretrain(*extra: str) -> list[str]:
    return ["pretrain", "--data", "{in}/vpt.h5", "--out", "p", *extra]


def _datagen(*extra: str) -> list[str]:
    return ["datagen", "--objects", "screw", "--grasps-per-object", "2", "--out", "d.h5", *extra]


def _table1(*extra: str) -> list[str]:
    return ["table1", "--policies", "random", "--sets", "known", "--attempts", "1", "--out", "t1", *extra]


# (id, argv, exit status, a piece of the one line); "{in}" is the inputs folder
CASES = [
    # ------------------------------------------------------------------ bayesgrasp itself
    ("no-command", [], 2, "required: COMMAND"),
    ("unknown-command", ["bogus"], 2, "invalid choice: 'bogus'"),
    # ------------------------------------------------------------------ trial
    ("trial-unknown-object", ["trial", "--object", "nope", "--u", "1", "--v", "1", "--angle-deg", "0"], 2, "'nope'"),
    ("trial-no-object", ["trial", "--u", "1", "--v", "1", "--angle-deg", "0"], 2, "name an object with --object"),
    ("trial-u-right", ["trial", "--object", "box", "--u", "400", "--v", "1", "--angle-deg", "0"], 2, "u must be in"),
    ("trial-u-left", ["trial", "--object", "box", "--u", "-1", "--v", "1", "--angle-deg", "0"], 2, "got -1"),
    ("trial-u-nan", ["trial", "--object", "box", "--u", "nan", "--v", "1", "--angle-deg", "0"], 2, "nan"),
    ("trial-v-low", ["trial", "--object", "box", "--u", "1", "--v", "300", "--angle-deg", "0"], 2, "v must be in"),
    ("trial-u-text", ["trial", "--object", "box", "--u", "left", "--v", "1", "--angle-deg", "0"], 2, "'left'"),
    ("trial-angle-inf", ["trial", "--object", "box", "--u", "1", "--v", "1", "--angle-deg", "inf"], 2, "inf"),
    ("trial-angle-nan", ["trial", "--object", "box", "--u", "1", "--v", "1", "--angle-deg", "nan"], 2, "nan"),
    ("trial-no-u", ["trial", "--object", "box", "--v", "1", "--angle-deg", "0"], 2, "--u"),
    ("trial-seed-negative", ["trial", *BOX, "--seed", "-1"], 2, "--seed must be an integer >= 0, got -1"),
    ("trial-seed-text", ["trial", *BOX, "--seed", "x"], 2, "'x'"),
    ("trial-seed-float", ["trial", *BOX, "--seed", "1.5"], 2, "'1.5'"),
    ("trial-seed-huge", ["trial", *BOX, "--seed", str(2**64)], 2, str(2**64)),
    ("trial-grip-low", ["trial", *BOX, "--grip-force-n", "19"], 2, "--grip-force-n must be in [20, 235] N, got 19"),
    ("trial-grip-high", ["trial", *BOX, "--grip-force-n", "236"], 2, "got 236"),
    ("trial-grip-nan", ["trial", *BOX, "--grip-force-n", "nan"], 2, "--grip-force-n"),
    ("trial-place-outside", ["trial", *BOX, "--place", "5", "5", "0"], 2, "--place 5 5"),
    ("trial-place-outside-y", ["trial", *BOX, "--place", "0.5", "0.3", "0"], 2, "--place 0.5 0.3"),
    ("trial-place-nan", ["trial", *BOX, "--place", "nan", "0", "0"], 2, "--place must be three finite numbers"),
    ("trial-place-yaw-inf", ["trial", *BOX, "--place", "0.5", "0", "inf"], 2, "inf"),
    ("trial-place-two", ["trial", *BOX, "--place", "0.5", "0"], 2, "--place"),
    ("trial-video-suffix", ["trial", *BOX, "--video", "clip.avi"], 2, "--video must name a .mp4 file"),
    ("trial-video-folder", ["trial", *BOX, "--video", "{in}/folder.mp4"], 2, "folder.mp4 is a folder"),
    ("trial-video-under-file", ["trial", *BOX, "--video", "{in}/a_file/c.mp4"], 2, "a_file is a file"),
    ("trial-video-unwritable", ["trial", *BOX, "--video", f"{UNWRITABLE}/c.mp4"], 2, UNWRITABLE),
    ("trial-mesh-missing", ["trial", "--mesh", "{in}/gone.stl", "--mass-g", "10", *BOX[2:]], 2, "gone.stl"),
    ("trial-mesh-garbage", ["trial", "--mesh", "{in}/garbage.bin", "--mass-g", "10", *BOX[2:]], 2, "garbage.bin"),
    ("trial-mesh-no-mass", ["trial", "--mesh", "{in}/gone.stl", *BOX[2:]], 2, "--mesh needs --mass-g"),
    ("trial-mass-no-mesh", ["trial", *BOX, "--mass-g", "10"], 2, "--mass-g is the mass of a --mesh"),
    ("trial-object-and-mesh", ["trial", *BOX, "--mesh", "{in}/gone.stl", "--mass-g", "1"], 2, "not both"),
    # ------------------------------------------------------------------ objects
    ("objects-no-action", ["objects"], 2, "required: SUBCOMMAND"),
    ("objects-bad-action", ["objects", "draw"], 2, "'draw'"),
    ("objects-list-bad-set", ["objects", "list", "--set", "huge"], 2, "'huge'"),
    ("objects-show-unknown", ["objects", "show", "nope", "--out", "o.png"], 2, "'nope'"),
    ("objects-show-no-name", ["objects", "show", "--out", "o.png"], 2, "name an object with NAME"),
    ("objects-show-jpg", ["objects", "show", "screw", "--out", "o.jpg"], 2, "--out must name a .png file"),
    ("objects-show-folder", ["objects", "show", "screw", "--out", "{in}/folder.png"], 2, "folder.png is a folder"),
    ("objects-show-under-file", ["objects", "show", "screw", "--out", "{in}/a_file/o.png"], 2, "a_file is a file"),
    ("objects-show-unwritable", ["objects", "show", "screw", "--out", f"{UNWRITABLE}/o.png"], 2, UNWRITABLE),
    ("objects-show-new-folder-bad-name", ["objects", "show", "nope", "--out", "new/deeper/o.png"], 2, "'nope'"),
    ("objects-show-no-out", ["objects", "show", "screw"], 2, "--out"),
    ("objects-show-mesh-no-mass", ["objects", "show", "--mesh", "{in}/gone.stl", "--out", "o.png"], 2, "--mass-g"),
    (
        "objects-show-mesh-zero-mass",
        ["objects", "show", "--mesh", "{in}/gone.stl", "--mass-g", "0", "--out", "o.png"],
        2,
        "--mass-g must be a finite number > 0 g, got 0",
    ),
    # ------------------------------------------------------------------ metric
    ("metric-missing", ["metric", "{in}/gone.json"], 2, "gone.json"),
    ("metric-folder", ["metric", "{in}"], 2, "is a folder; give a tactile image file"),
    ("metric-folder-h5", ["metric", "{in}/folder.h5"], 2, "folder.h5' is a folder"),
    ("metric-suffix", ["metric", "{in}/text.txt"], 2, "unknown input file type '.txt'"),
    ("metric-no-suffix", ["metric", "{in}/noext"], 2, "unknown input file type '(none)'"),
    ("metric-bad-json", ["metric", "{in}/bad.json"], 2, "is not valid JSON"),
    ("metric-dict-json", ["metric", "{in}/dict.json"], 2, "got a JSON dict"),
    ("metric-ragged-json", ["metric", "{in}/ragged.json"], 2, "unequal lengths"),
    ("metric-garbage-npy", ["metric", "{in}/garbage.npy"], 2, "cannot read"),
    ("metric-shape", ["metric", "{in}/shape44.npy"], 2, "(4, 4)"),
    ("metric-nan", ["metric", "{in}/nan.npy"], 2, "nan.npy"),
    ("metric-negative", ["metric", "{in}/negative.npy"], 2, "negative.npy"),
    ("metric-huge", ["metric", "{in}/huge.npy"], 2, "huge.npy"),
    ("metric-garbage-h5", ["metric", "{in}/garbage.h5"], 2, "cannot read"),
    ("metric-no-schema", ["metric", "{in}/noschema.h5"], 2, "no schema_version"),
    ("metric-schema-3", ["metric", "{in}/schema3.h5"], 2, "schema_version 3"),
    ("metric-no-tactile", ["metric", "{in}/notactile.h5"], 2, "/grasps/tactile_counts"),
    ("metric-no-input", ["metric"], 2, "INPUT"),
    # ------------------------------------------------------------------ datagen
    ("datagen-no-objects", ["datagen", "--grasps-per-object", "2", "--out", "d.h5"], 2, "name the objects"),
    (
        "datagen-dense-part-window",
        _datagen("--sampler", "dense", "--grasps-per-scene", "10"),
        2,
        "--grasps-per-scene must be a multiple of 54 with the dense sampler (it simulates whole GRE windows of 54 "
        "candidates), got 10",
    ),
    ("datagen-unknown-object", _datagen()[:2] + ["nope"] + _datagen()[3:], 2, "unknown object 'nope'"),
    ("datagen-duplicate", ["datagen", "--objects", "screw,screw", *_datagen()[3:]], 2, "screw, screw"),
    ("datagen-duplicate-set", ["datagen", "--objects", "known,screw", *_datagen()[3:]], 2, "must not repeat"),
    ("datagen-empty-name", ["datagen", "--objects", "screw,,yogurt", *_datagen()[3:]], 2, "'screw,,yogurt'"),
    ("datagen-empty-objects", ["datagen", "--objects", "", *_datagen()[3:]], 2, "--objects"),
    ("datagen-n-zero", ["datagen", "--objects", "screw", "--grasps-per-object", "0", "--out", "d.h5"], 2, "got 0"),
    ("datagen-n-negative", ["datagen", "--objects", "screw", "--grasps-per-object", "-5", "--out", "d.h5"], 2, "-5"),
    ("datagen-n-text", ["datagen", "--objects", "screw", "--grasps-per-object", "many", "--out", "d.h5"], 2, "many"),
    ("datagen-n-missing", ["datagen", "--objects", "screw", "--out", "d.h5"], 2, "--grasps-per-object"),
    (
        "datagen-n-huge",
        ["datagen", "--objects", "known", "--grasps-per-object", "1000000000000", "--out", "d.h5"],
        2,
        "5,000,000,000,000 grasps; a dataset holds at most 1,000,000",
    ),
    ("datagen-k-zero", _datagen("--grasps-per-scene", "0"), 2, "--grasps-per-scene must be an integer >= 1"),
    ("datagen-k-huge", _datagen("--grasps-per-scene", "100000"), 2, "one batch in one worker"),
    ("datagen-m-zero", _datagen("--objects-per-scene", "0"), 2, "--objects-per-scene must be an integer in [1, 5]"),
    ("datagen-m-six", _datagen("--objects-per-scene", "6"), 2, "in [1, 5], got 6"),
    ("datagen-m-too-many", _datagen("--objects-per-scene", "2"), 2, "needs at least 2 objects; there are 1 (screw)"),
    ("datagen-shard-zero", _datagen("--scenes-per-shard", "0"), 2, "--scenes-per-shard"),
    ("datagen-shard-huge", _datagen("--scenes-per-shard", "100000"), 2, "about 1 MB per scene"),
    ("datagen-attempts-zero", _datagen("--max-scene-attempts", "0"), 2, "--max-scene-attempts"),
    ("datagen-seed-negative", _datagen("--seed", "-1"), 2, "--seed must be an integer in [0,"),
    ("datagen-workers-zero", _datagen("--workers", "0"), 2, "--workers must be an integer >= 1, got 0"),
    ("datagen-workers-huge", _datagen("--workers", "100000"), 2, "about 0.3 GB"),
    ("datagen-engine", _datagen("--engine", "spark"), 2, "'spark'"),
    ("datagen-address-local", _datagen("--address", "1.2.3.4:6379"), 2, "--address is only used with --engine ray"),
    ("datagen-resume-and-overwrite", _datagen("--resume", "--overwrite"), 2, "not allowed with argument"),
    ("datagen-out-suffix", ["datagen", "--objects", "screw", "--grasps-per-object", "2", "--out", "d.txt"], 2, "d.txt"),
    ("datagen-out-folder", _datagen()[:-1] + ["{in}/folder.h5"], 2, "folder.h5 is a folder"),
    ("datagen-out-under-file", _datagen()[:-1] + ["{in}/a_file/d.h5"], 2, "a_file is a file"),
    ("datagen-out-unwritable", _datagen()[:-1] + [f"{UNWRITABLE}/d.h5"], 2, UNWRITABLE),
    ("datagen-out-exists", _datagen()[:-1] + ["{in}/exists.h5"], 2, "exists; pass --overwrite"),
    ("datagen-out-missing", ["datagen", "--objects", "screw", "--grasps-per-object", "2"], 2, "--out"),
    ("datagen-mesh-no-mass", ["datagen", "--mesh", "{in}/gone.stl", *_datagen()[3:]], 2, "--mesh needs --mass-g"),
    ("datagen-mass-no-mesh", _datagen("--mass-g", "10"), 2, "--mass-g is the mass of a --mesh"),
    ("datagen-scale-no-mesh", _datagen("--scale", "0.001"), 2, "--scale is the unit factor"),
    (
        "datagen-mesh-mass-count",
        ["datagen", "--mesh", "{in}/a.stl", "--mesh", "{in}/b.stl", "--mass-g", "1", *_datagen()[3:]],
        2,
        "--mesh given 2 time(s) but --mass-g 1",
    ),
    ("datagen-mesh-missing", ["datagen", "--mesh", "{in}/gone.stl", "--mass-g", "10", *_datagen()[3:]], 2, "gone.stl"),
    (
        "datagen-mesh-garbage",
        ["datagen", "--mesh", "{in}/garbage.bin", "--mass-g", "10", *_datagen()[3:]],
        2,
        "garbage",
    ),
    # ------------------------------------------------------------------ dataset info
    ("dataset-no-action", ["dataset"], 2, "required: ACTION"),
    ("dataset-info-missing", ["dataset", "info", "{in}/gone.h5"], 2, "gone.h5"),
    ("dataset-info-garbage", ["dataset", "info", "{in}/garbage.h5"], 2, "garbage.h5"),
    ("dataset-info-schema", ["dataset", "info", "{in}/schema3.h5"], 2, "schema_version 3"),
    ("dataset-info-near-negative", ["dataset", "info", "{in}/vpt.h5", "--near-mm", "-1"], 2, "--near-mm"),
    ("dataset-info-near-huge", ["dataset", "info", "{in}/vpt.h5", "--near-mm", "5000"], 2, "at most 1000 mm"),
    ("dataset-info-far-nan", ["dataset", "info", "{in}/vpt.h5", "--far-mm", "nan"], 2, "--far-mm"),
    ("dataset-info-far-below-near", ["dataset", "info", "{in}/vpt.h5", "--far-mm", "5"], 2, "--far-mm must be >="),
    ("dataset-info-plots-file", ["dataset", "info", "{in}/vpt.h5", "--plots", "{in}/a_file"], 2, "a_file is a file"),
    ("dataset-info-plots-unwritable", ["dataset", "info", "{in}/vpt.h5", "--plots", UNWRITABLE], 2, UNWRITABLE),
    (
        "dataset-info-plots-new-bad-data",
        ["dataset", "info", "{in}/gone.h5", "--plots", "new/plots"],
        2,
        "gone.h5",
    ),
    # ------------------------------------------------------------------ train
    (
        "train-data-missing",
        ["train", "--data", "{in}/gone.h5", "--model", "scg", "--out", "r", "--quick"],
        2,
        "gone.h5",
    ),
    ("train-data-garbage", ["train", "--data", "{in}/garbage.h5", "--model", "scg", "--out", "r"], 2, "garbage.h5"),
    ("train-data-schema", ["train", "--data", "{in}/schema3.h5", "--model", "scg", "--out", "r"], 2, "schema_version"),
    ("train-no-model", ["train", "--data", "{in}/vpt.h5", "--out", "r"], 2, "--model"),
    ("train-model", ["train", "--data", "{in}/vpt.h5", "--model", "big", "--out", "r"], 2, "'big'"),
    ("train-arch", _train("--arch", "huge"), 2, "invalid choice: 'huge'"),
    ("train-epochs-zero", _train("--epochs", "0"), 2, "--epochs must be an integer >= 1, got 0"),
    ("train-epochs-huge", _train("--epochs", "1000000"), 2, "--epochs must be at most 10000"),
    ("train-epochs-text", _train("--epochs", "ten"), 2, "'ten'"),
    ("train-batch-zero", _train("--batch-size", "0"), 2, "--batch-size"),
    ("train-batch-huge", _train("--batch-size", "100000"), 2, "2.5 GB of input"),
    ("train-lr-zero", _train("--lr", "0"), 2, "--lr must be > 0"),
    ("train-lr-nan", _train("--lr", "nan"), 2, "--lr must be a finite number"),
    ("train-lr-negative", _train("--lr", "-0.1"), 2, "--lr"),
    ("train-momentum-inf", _train("--momentum", "inf"), 2, "--momentum"),
    ("train-test-fraction-one", _train("--test-fraction", "1"), 2, "--test-fraction must be in [0, 1)"),
    ("train-test-fraction-negative", _train("--test-fraction", "-0.2"), 2, "-0.2"),
    ("train-input-small", _train("--input-px", "16"), 2, "--input-px must be >= 32"),
    ("train-input-huge", _train("--input-px", "5000"), 2, "made for 224 px"),
    ("train-max-train-zero", _train("--max-train-samples", "0"), 2, "--max-train-samples"),
    ("train-threads-zero", _train("--num-threads", "0"), 2, "--num-threads"),
    ("train-seed-negative", _train("--seed", "-3"), 2, "--seed must be an integer >= 0, got -3"),
    ("train-device-bogus", _train("--device", "toaster"), 2, "toaster"),
    ("train-weights-missing", _train("--weights", "{in}/gone.pt"), 2, "gone.pt does not exist"),
    ("train-weights-garbage", _train("--weights", "{in}/garbage.pt"), 2, "not a readable torch state dict"),
    ("train-weights-list", _train("--weights", "{in}/list.pt"), 2, "not a state dict"),
    ("train-weights-wrong", _train("--weights", "{in}/wrong_weights.pt"), 2, "not an ImageNet"),
    ("train-init-from-missing", _train("--init-from", "{in}/gone.pt"), 2, "checkpoint not found"),
    ("train-init-from-garbage", _train("--init-from", "{in}/garbage.pt"), 2, "cannot read"),
    ("train-init-from-not-ours", _train("--init-from", "{in}/wrong_weights.pt"), 2, "not a bayesgrasp checkpoint"),
    ("train-holdout", _train("--holdout", "yogurt"), 2, "--holdout 'yogurt' is not an object"),
    ("train-depth-gre", _train("--model", "gre", "--depth-channel"), 2, "--depth-channel applies to the patch"),
    (
        "train-depth-no-depth",
        ["train", "--data", "{in}/nodepth.h5", "--model", "scg", "--out", "r", "--quick", "--depth-channel"],
        2,
        "nodepth.h5 has no depth images",
    ),
    (
        "train-init-from-pretext-rgb",
        _train("--init-from", "{in}/pretext/model.pt", "--depth-channel"),
        2,
        "its first convolution takes 3 input channels, this network 4",
    ),
    (
        "train-init-from-pretext-size",
        _train("--init-from", "{in}/pretext/model.pt", "--input-px", "64"),
        2,
        "was pretrained on input_px 32, this training uses 64",
    ),
    (
        "train-init-from-pretext-patch",
        _train("--init-from", "{in}/pretext/model.pt", "--patch-px", "96"),
        2,
        "was pretrained on patch_px 160, this training uses 96: give --patch-px 160",
    ),
    (
        "train-init-from-holdout",
        _train("--init-from", "{in}/pretext/model.pt", "--holdout", "screw"),
        2,
        "with --holdout screw: the checkpoint saw every object",
    ),
    (
        "train-out-file",
        ["train", "--data", "{in}/vpt.h5", "--model", "scg", "--out", "{in}/a_file"],
        2,
        "a_file is a file",
    ),
    (
        "train-out-under-file",
        ["train", "--data", "{in}/vpt.h5", "--model", "scg", "--out", "{in}/a_file/r"],
        2,
        "a_file",
    ),
    ("train-out-unwritable", ["train", "--data", "{in}/vpt.h5", "--model", "scg", "--out", UNWRITABLE], 2, UNWRITABLE),
    ("train-out-missing", ["train", "--data", "{in}/vpt.h5", "--model", "scg"], 2, "--out"),
    # ------------------------------------------------------------------ pretrain
    ("pretrain-no-data", ["pretrain", "--out", "p"], 2, "--data"),
    ("pretrain-no-out", ["pretrain", "--data", "{in}/vpt.h5"], 2, "--out"),
    ("pretrain-data-missing", ["pretrain", "--data", "{in}/gone.h5", "--out", "p"], 2, "gone.h5"),
    ("pretrain-data-garbage", ["pretrain", "--data", "{in}/garbage.h5", "--out", "p"], 2, "garbage.h5"),
    ("pretrain-no-depth", ["pretrain", "--data", "{in}/nodepth.h5", "--out", "p"], 2, "has no depth images"),
    ("pretrain-patches-zero", _pretrain("--n-patches", "0"), 2, "--n-patches"),
    ("pretrain-grid-huge", _pretrain("--height-grid", "40"), 2, "--height-grid must be at most 32"),
    (
        "pretrain-object-fraction",
        _pretrain("--object-fraction", "1.5"),
        2,
        "--object-fraction must be in [0.0, 1.0], got 1.5",
    ),
    ("pretrain-lr-nan", _pretrain("--lr", "nan"), 2, "--lr must be a finite"),
    ("pretrain-arch", _pretrain("--arch", "huge"), 2, "invalid choice"),
    ("pretrain-out-file", ["pretrain", "--data", "{in}/vpt.h5", "--out", "{in}/a_file"], 2, "a_file is a file"),
    ("pretrain-out-unwritable", ["pretrain", "--data", "{in}/vpt.h5", "--out", UNWRITABLE], 2, UNWRITABLE),
    # ------------------------------------------------------------------ eval
    (
        "eval-holdout-unknown",
        ["eval", "--data", "{in}/vpt.h5", "--out", "e", "--quick", "--holdout", "yogurt"],
        2,
        "'yogurt'",
    ),
    (
        "eval-holdout-twice",
        ["eval", "--data", "{in}/vpt.h5", "--out", "e", "--quick", "--holdout", "screw", "screw"],
        2,
        "--holdout names 'screw' twice",
    ),
    (
        "eval-holdout-and-known-only",
        ["eval", "--data", "{in}/vpt.h5", "--out", "e", "--known-only", "--holdout", "screw"],
        2,
        "not allowed with argument",
    ),
    ("eval-epochs-zero", ["eval", "--data", "{in}/vpt.h5", "--out", "e", "--epochs", "0"], 2, "--epochs"),
    ("eval-data-missing", ["eval", "--data", "{in}/gone.h5", "--out", "e"], 2, "gone.h5"),
    ("eval-out-unwritable", ["eval", "--data", "{in}/vpt.h5", "--out", UNWRITABLE, "--quick"], 2, UNWRITABLE),
    ("eval-device-index", ["eval", "--data", "{in}/vpt.h5", "--out", "e", "--device", "cuda:99"], 2, "cuda:99"),
    (
        "eval-init-from-with-holdouts",
        ["eval", "--data", "{in}/vpt.h5", "--out", "e", "--quick", "--init-from", "{in}/gre.pt"],
        2,
        "add --known-only",
    ),
    (
        "eval-weights-garbage",
        ["eval", "--data", "{in}/vpt.h5", "--out", "e", "--weights", "{in}/garbage.pt"],
        2,
        "garbage",
    ),
    # ------------------------------------------------------------------ table1
    ("table1-attempts-zero", _table1()[:-3] + ["0", "--out", "t1"], 2, "--attempts must be an integer >= 1, got 0"),
    ("table1-attempts-huge", _table1()[:-3] + ["100000", "--out", "t1"], 2, "--attempts must be at most 1000"),
    ("table1-attempts-text", _table1()[:-3] + ["some", "--out", "t1"], 2, "'some'"),
    (
        "table1-set",
        ["table1", "--policies", "random", "--sets", "famous", "--out", "t1"],
        2,
        "unknown object set 'famous'",
    ),
    ("table1-set-empty", ["table1", "--policies", "random", "--sets", ",", "--out", "t1"], 2, "--sets"),
    ("table1-policy", ["table1", "--policies", "psychic", "--out", "t1"], 2, "unknown policy 'psychic'"),
    ("table1-processes-zero", _table1("--processes", "0"), 2, "--processes must be an integer >= 1, got 0"),
    ("table1-learned-no-models", ["table1", "--policies", "bayesian", "--out", "t1"], 2, "need --models DIR"),
    (
        "table1-models-empty",
        ["table1", "--policies", "bayesian", "--models", "{in}/models_empty", "--out", "t1"],
        2,
        "missing checkpoint(s)",
    ),
    ("table1-oracle-zero", _table1("--oracle-samples", "0"), 2, "--oracle-samples"),
    ("table1-oracle-huge", _table1("--oracle-samples", "1000"), 2, "one more simulated trial"),
    ("table1-radius-negative", _table1("--miss-radius-px", "-1"), 2, "--miss-radius-px must be in [0, 500] px"),
    ("table1-radius-nan", _table1("--miss-radius-px", "nan"), 2, "--miss-radius-px"),
    ("table1-seed-negative", _table1("--seed", "-1"), 2, "--seed"),
    ("table1-grip", _table1("--grip-force-n", "5"), 2, "--grip-force-n must be in [20, 235] N"),
    ("table1-max-scenes", _table1("--max-scenes-per-set", "-1"), 2, "--max-scenes-per-set"),
    ("table1-select", _table1("--select", "best"), 2, "'best'"),
    ("table1-out-file", _table1()[:-1] + ["{in}/a_file"], 2, "a_file is a file"),
    ("table1-out-unwritable", _table1()[:-1] + [UNWRITABLE], 2, UNWRITABLE),
    ("table1-out-missing", ["table1", "--policies", "random"], 2, "--out"),
    ("table1-novel-no-manifest", _table1("--novel-mesh", "{in}/mesh_dir_nomanifest"), 2, "no manifest.json"),
    ("table1-novel-bad-json", _table1("--novel-mesh", "{in}/mesh_dir_badjson"), 2, "not valid JSON"),
    ("table1-novel-no-mass", _table1("--novel-mesh", "{in}/mesh_dir_nomass"), 2, "needs a mass_g"),
    # ------------------------------------------------------------------ reproduce
    (
        "reproduce-preset",
        ["reproduce", "--preset", "huge"],
        2,
        "invalid choice: 'huge'",
    ),
    ("reproduce-seed-negative", ["reproduce", "--preset", "tiny", "--seed", "-1"], 2, "--seed must be an integer >= 0"),
    ("reproduce-seed-text", ["reproduce", "--seed", "one"], 2, "'one'"),
    ("reproduce-out-file", ["reproduce", "--preset", "tiny", "--out", "{in}/a_file"], 2, "a_file is a file"),
    ("reproduce-out-under-file", ["reproduce", "--preset", "tiny", "--out", "{in}/a_file/r"], 2, "a_file is a file"),
    ("reproduce-out-unwritable", ["reproduce", "--preset", "tiny", "--out", UNWRITABLE], 2, UNWRITABLE),
]

# the benchmark scripts: (id, module, argv, exit status, a piece of the line)
BENCHMARK_CASES = [
    ("mc-preset", "metric_consistency", ["--preset", "huge"], 2, "'huge'"),
    ("mc-n-zero", "metric_consistency", ["--grasps-per-object", "0"], 2, "--grasps-per-object"),
    ("mc-n-huge", "metric_consistency", ["--grasps-per-object", "100000"], 2, "h simulated"),
    ("mc-time-negative", "metric_consistency", ["--max-time-s", "-1"], 2, "--max-time-s"),
    ("mc-time-huge", "metric_consistency", ["--max-time-s", "1e9"], 2, "--max-time-s must be in [0, 3600] s"),
    ("mc-counts-zero", "metric_consistency", ["--counts-per-n", "0"], 2, "--counts-per-n"),
    ("mc-nthread-negative", "metric_consistency", ["--nthread", "-1"], 2, "--nthread"),
    ("mc-seed-negative", "metric_consistency", ["--seed", "-1"], 2, "--seed"),
    ("mc-out-unwritable", "metric_consistency", ["--preset", "tiny", "--out", UNWRITABLE], 2, UNWRITABLE),
    ("tc-preset", "tactile_calibration", ["--preset", "huge"], 2, "'huge'"),
    ("tc-nthread-negative", "tactile_calibration", ["--nthread", "-1"], 2, "--nthread"),
    ("tc-out-unwritable", "tactile_calibration", ["--out", UNWRITABLE], 2, UNWRITABLE),
    ("ss-out-unwritable", "sim_speed", ["--out", UNWRITABLE], 2, UNWRITABLE),
    ("ss-out-under-file", "sim_speed", ["--out", "{in}/a_file/bench"], 2, "a_file"),
    ("ss-repeats-zero", "sim_speed", ["--repeats", "0"], 2, "--repeats"),
    ("ds-out-unwritable", "datagen_speed", ["--quick", "--out", UNWRITABLE], 2, UNWRITABLE),
    ("mi-out-unwritable", "mesh_import", ["--out", UNWRITABLE], 2, UNWRITABLE),
    ("pa-out-unwritable", "protocol_agreement", ["--out", UNWRITABLE], 2, UNWRITABLE),
    ("pa-nthread-zero", "protocol_agreement", ["--nthread", "0"], 2, "--nthread"),
    ("pf-out-unwritable", "physics_fidelity", ["--out", UNWRITABLE], 2, UNWRITABLE),
    ("pf-dataset-garbage", "physics_fidelity", ["--dataset", "{in}/garbage.h5", "--out", "pf"], 2, "garbage.h5"),
    ("sp-recall-zero", "slip_separability", ["--fit", "a.npz", "--test", "b.npz", "--recall", "0"], 2, "--recall"),
    ("sp-fit-missing", "slip_separability", ["--fit", "{in}/none.npz", "--test", "b.npz"], 2, "none.npz"),
    ("sp-fit-garbage", "slip_separability", ["--fit", "{in}/garbage.npy", "--test", "b.npz"], 2, "garbage.npy"),
    (
        "sp-out-unwritable",
        "slip_separability",
        ["--fit", "a.npz", "--test", "b.npz", "--out", UNWRITABLE],
        2,
        UNWRITABLE,
    ),
    ("pl-arch", "policy_latency", ["--archs", "huge"], 2, "unknown arch 'huge'"),
    ("pl-decisions-zero", "policy_latency", ["--decisions", "0"], 2, "--decisions"),
    ("pl-warmup-negative", "policy_latency", ["--warmup", "-1"], 2, "--warmup"),
    ("pl-device", "policy_latency", ["--device", "cuda:99"], 2, "cuda:99"),
    ("pl-out-suffix", "policy_latency", ["--out", "latency.txt"], 2, "--out must name a .json file"),
    ("pl-out-unwritable", "policy_latency", ["--out", f"{UNWRITABLE}/l.json"], 2, UNWRITABLE),
    ("ts-arch", "train_speed", ["--archs", "cnn,huge"], 2, "--archs 'cnn,huge': valid names are cnn, compact, paper"),
    ("ts-models-empty", "train_speed", ["--models", ","], 2, "--models ',': valid names are gre, scg, vision"),
    ("ts-steps-zero", "train_speed", ["--steps", "0"], 2, "--steps"),
    ("ts-threads-zero", "train_speed", ["--threads", "0"], 2, "--threads"),
    ("ts-data-missing", "train_speed", ["--data", "{in}/none.h5"], 2, "none.h5"),
    ("ts-data-garbage", "train_speed", ["--data", "{in}/garbage.npy"], 2, "garbage.npy"),
    ("ts-out-unwritable", "train_speed", ["--out", UNWRITABLE], 2, UNWRITABLE),
    ("dsc-out-unwritable", "data_scaling", ["--sizes", "50", "--out", UNWRITABLE], 2, UNWRITABLE),
    ("dsc-sizes-odd", "data_scaling", ["--sizes", "75", "--out", "o"], 2, "--sizes: 75 is not a multiple of 50"),
    (
        "dsc-bank-garbage",
        "data_scaling",
        ["--bank-known", "{in}/garbage.npy", "--bank-novel", "{in}/garbage.npy", "--out", "o"],
        2,
        "not a readable candidate bank",
    ),
]

if not torch.cuda.is_available():  # on a machine with a GPU these are valid devices
    CASES += [
        ("train-device-cuda", _train("--device", "cuda"), 2, "--device cuda: torch sees no CUDA GPU here"),
        ("eval-device-cuda", ["eval", "--data", "{in}/vpt.h5", "--out", "e", "--device", "cuda:0"], 2, "cuda:0"),
    ]


def _snapshot(folder: Path) -> list[str]:
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*"))


def _check(rc, err: str, expected_rc: int, piece: str, cwd: Path, inputs: Path, before: list[str]) -> None:
    assert rc == expected_rc, err
    assert "Traceback" not in err
    assert err.endswith("\n") and err.count("\n") == 1, f"not one line: {err!r}"
    assert piece in err, err
    assert _snapshot(cwd) == [], f"left behind: {_snapshot(cwd)}"
    assert _snapshot(inputs) == before, "the inputs folder changed"


@pytest.mark.parametrize("case_id, argv, expected_rc, piece", CASES, ids=[c[0] for c in CASES])
def test_bayesgrasp_refuses(case_id, argv, expected_rc, piece, inputs, tmp_path, monkeypatch, capsys):
    cwd = tmp_path / "cwd"
    cwd.mkdir()
    monkeypatch.chdir(cwd)
    before = _snapshot(inputs)
    args = [a.replace("{in}", str(inputs)) for a in argv]
    try:
        rc = main(args)
    except SystemExit as exc:  # argparse's own refusals
        rc = exc.code
    err = capsys.readouterr().err
    _check(rc, err, expected_rc, piece.replace("{in}", str(inputs)), cwd, inputs, before)


@pytest.mark.parametrize(
    "case_id, module, argv, expected_rc, piece", BENCHMARK_CASES, ids=[c[0] for c in BENCHMARK_CASES]
)
def test_benchmark_scripts_refuse(case_id, module, argv, expected_rc, piece, inputs, tmp_path, monkeypatch, capsys):
    import importlib

    cwd = tmp_path / "cwd"
    cwd.mkdir()
    monkeypatch.chdir(cwd)
    before = _snapshot(inputs)
    mod = importlib.import_module(f"bayesgrasp.benchmarks.{module}")
    args = [a.replace("{in}", str(inputs)) for a in argv]
    try:
        rc = mod.main(args)
    except SystemExit as exc:
        rc = exc.code
    _check(rc, capsys.readouterr().err, expected_rc, piece.replace("{in}", str(inputs)), cwd, inputs, before)


def test_the_table_covers_every_command():
    from bayesgrasp.cli import COMMANDS

    covered = {c[1][0] for c in CASES if c[1]}
    assert {c.name for c in COMMANDS} <= covered
    assert len(CASES) + len(BENCHMARK_CASES) >= 148  # the sweep had 148
