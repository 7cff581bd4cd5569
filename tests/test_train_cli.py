"""``bayesgrasp train`` and ``bayesgrasp eval`` on a small VPT file written with h5py per docs/dataset_schema.md.

Real trainings (compact arch, 1-3 epochs) on synthetic bar scenes; the checkpoints they write
are then loaded into the two-phase policy, as the Table I benchmark will.
"""

import csv
import json

import h5py
import numpy as np
import pytest
import torch

from bayesgrasp import policy
from bayesgrasp.cli import main
from bayesgrasp.core.errors import InputError
from bayesgrasp.learning import vpt

torch.set_num_threads(1)

OBJECTS = ("screw", "metal_bar")  # two of the paper's objects, so the eval table shows its numbers


def write_synthetic_vpt(path, n_scenes=4, grasps_per_scene=8, seed=0):
    """A complete schema-version-1 file (every attribute and dataset) of synthetic bar scenes.

    Even scenes hold a 'screw', odd ones a 'metal_bar' (both drawn as bars); returns the VPTData.
    """
    d = vpt.synthetic_bar_data(np.random.default_rng(seed), n_scenes=n_scenes, grasps_per_scene=grasps_per_scene)
    s, n = d.n_scenes, d.n_grasps
    names = [[OBJECTS[i % 2]] for i in range(s)]
    obj = np.array([OBJECTS[i % 2] for i in d.scene_index], dtype=object)
    str_t = h5py.string_dtype()
    kw = dict(compression="gzip", compression_opts=4)
    with h5py.File(path, "w") as f:
        f.attrs["schema_version"] = 1
        f.attrs["created_by"] = "bayesgrasp 0.1.0"
        f.attrs["config_json"] = json.dumps({"synthetic": "bars", "seed": seed})
        f.attrs["seed"] = seed
        f.attrs["package_versions_json"] = json.dumps({"numpy": np.__version__, "h5py": h5py.__version__})
        f.attrs["image_width_px"] = 400
        f.attrs["image_height_px"] = 300
        f.attrs["complete"] = True
        sc = f.create_group("scenes")
        sc.create_dataset("rgb", data=d.rgb, chunks=(1, 300, 400, 3), **kw)
        sc.create_dataset("depth", data=np.full((s, 300, 400), 0.95, np.float32), chunks=(1, 300, 400), **kw)
        sc.create_dataset("object_mask", data=d.object_mask, chunks=(1, 300, 400), **kw)
        sc.create_dataset("object_names", data=np.array([json.dumps(x) for x in names], dtype=object), dtype=str_t)
        sc.create_dataset("object_poses", data=np.full((s, 5, 7), np.nan), **kw)
        sc.create_dataset("seed", data=np.arange(s, dtype=np.int64))
        g = f.create_group("grasps")
        g.create_dataset("scene_index", data=d.scene_index.astype(np.int32))
        for k in ("u_px", "v_px", "angle_deg", "score"):
            g.create_dataset(k, data=getattr(d, k).astype(np.float32))
        g.create_dataset("pose_world", data=np.zeros((n, 7)))
        g.create_dataset("tactile_counts", data=np.zeros((n, 5, 5), np.int32))
        g.create_dataset("class", data=d.grasp_class.astype(np.int8))
        g.create_dataset("object_name", data=obj, dtype=str_t)
        g.create_dataset("lifted", data=d.score > 0)
        g.create_dataset("drop_phase", data=np.where(d.score > 0.5, -1, 2).astype(np.int8))
        g.create_dataset("rotation_deg", data=np.zeros((n, 4), np.float32))
        g.create_dataset("slide_mm", data=np.zeros((n, 4), np.float32))
        g.create_dataset("valid", data=np.ones(n, bool))
        g.create_dataset("invalid_reason", data=np.array([""] * n, dtype=object), dtype=str_t)
        g.create_dataset("trial_seed", data=np.arange(n, dtype=np.int64))
    return d


def run_cli(argv, capsys):
    """(exit status, stdout, stderr) of ``bayesgrasp ARGV``."""
    try:
        rc = main([str(a) for a in argv])
    except SystemExit as exc:  # argparse errors
        rc = exc.code
    out, err = capsys.readouterr()
    return rc, out, err


@pytest.fixture(scope="module")
def data_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("data") / "vpt.h5"
    write_synthetic_vpt(path)
    return path


@pytest.fixture(scope="module")
def trained(data_file, tmp_path_factory):
    """Checkpoints of the three kinds, trained through the CLI (module-scoped: shared by tests)."""
    root = tmp_path_factory.mktemp("runs")
    runs = {}
    for kind, epochs in (("scg", 3), ("gre", 1), ("vision", 1)):
        argv = [
            "train",
            "--data",
            data_file,
            "--model",
            kind,
            "--out",
            root / kind,
            "--epochs",
            epochs,
            "--batch-size",
            8,
            "--seed",
            4,
            "--no-progress",
        ]
        try:
            rc = main([str(a) for a in argv])
        except SystemExit as exc:
            rc = exc.code
        assert rc == 0, kind
        runs[kind] = root / kind
    return runs


def test_train_writes_checkpoint_curves_and_config(trained, data_file):
    out = trained["scg"]
    for name in ("model.pt", "config.json", "results.json", "history.csv", "history.png"):
        assert (out / name).is_file(), name
    meta = json.loads((out / "config.json").read_text())
    res = json.loads((out / "results.json").read_text())
    assert meta["model_kind"] == "scg" and meta["arch"] == "compact" and meta["backbone"] == "mobilenet_v3_small"
    assert meta["config"]["epochs"] == 3 and meta["config"]["batch_size"] == 8 and meta["seed"] == 4
    assert res["split"] == "by grasp" and res["holdout_object"] is None and meta["holdout_object"] is None
    # what made it and what it gave, each in its own file
    assert "test" not in meta and "n_train" not in meta and "config" not in res
    # 32 grasps x 2 (180-degree copies), 20 % of the grasps (with both copies) in the test set
    assert res["n_train"] + res["n_test"] == 64 and res["n_test"] == 12
    assert meta["weights_source"].startswith(("scratch:", "imagenet:"))
    with open(out / "history.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert [int(r["epoch"]) for r in rows] == [1, 2, 3]
    ckpt = torch.load(out / "model.pt", weights_only=True)
    assert ckpt["config"] == meta["config"] and ckpt["model_kind"] == "scg"
    assert json.loads((trained["gre"] / "results.json").read_text())["split"] == "by scene"
    assert json.loads((trained["vision"] / "config.json").read_text())["threshold"] == 0.5


def test_train_prints_weights_source_split_and_accuracy(data_file, tmp_path, capsys):
    rc, out, err = run_cli(
        [
            "train",
            "--data",
            data_file,
            "--model",
            "vision",
            "--out",
            tmp_path,
            "--quick",
            "--epochs",
            1,
            "--holdout",
            "metal_bar",
            "--seed",
            2,
        ],
        capsys,
    )
    assert rc == 0, err
    lines = out.splitlines()
    assert lines[0] == f"data: {data_file}: 4 scenes, 32 valid grasps, objects: metal_bar, screw"
    assert lines[1] == "vision: cnn4 (cnn, 32 px), weights: scratch: no ImageNet weights exist for cnn4"
    assert lines[2].startswith("split leave-one-object-out (metal_bar: every grasp aimed at it, misses included): ")
    assert "1 epochs" in lines[2]
    assert lines[3].startswith("accuracy: train ") and " %, test " in lines[3]
    assert "train vision" in err  # the tqdm progress bar
    meta = json.loads((tmp_path / "config.json").read_text())
    # --quick sets the plain CNN and the 160 px patch; --epochs overrides its 60 epochs
    assert meta["config"]["epochs"] == 1 and meta["config"]["patch_px"] == 160 and meta["arch"] == "cnn"
    assert meta["holdout_object"] == "metal_bar"
    assert json.loads((tmp_path / "results.json").read_text())["n_test"] == 32  # 16 grasps x 2 copies
    assert meta["weights_source"] in lines[1]


def test_checkpoints_make_both_policies(trained):
    bayes = policy.load_policy(trained["gre"] / "model.pt", trained["scg"] / "model.pt")
    vision = policy.load_policy(trained["gre"] / "model.pt", trained["vision"] / "model.pt", select="most_confident")
    assert (bayes.name, vision.name) == ("bayesian", "vision_based")
    img = vpt.synthetic_bar_data(np.random.default_rng(9), n_scenes=1, grasps_per_scene=0).rgb[0]
    for pol in (bayes, vision):
        u, v, a = pol.grasp(np.array(img), np.random.default_rng(0))
        assert 0 <= u <= 399 and 0 <= v <= 299 and 0 <= a < 180
    with pytest.raises(InputError, match=r"holds a 'scg' network; expected one of: gre"):
        policy.load_policy(trained["scg"] / "model.pt", trained["scg"] / "model.pt")
    with pytest.raises(InputError, match=r"holds a 'gre' network; expected one of: scg, vision"):
        policy.load_policy(trained["gre"] / "model.pt", trained["gre"] / "model.pt")
    with pytest.raises(InputError, match="checkpoint not found"):
        policy.load_policy(trained["gre"] / "nope.pt", trained["scg"] / "model.pt")


def test_eval_prints_ours_beside_the_paper(data_file, tmp_path, capsys):
    rc, out, err = run_cli(
        [
            "eval",
            "--data",
            data_file,
            "--out",
            tmp_path,
            "--epochs",
            1,
            "--batch-size",
            8,
            "--no-augment-180",
            "--no-progress",
        ],
        capsys,
    )
    assert rc == 0, err
    lines = out.splitlines()
    row = {ln.split("  ")[1].strip(): ln for ln in lines if ln.startswith("  ") and "%" in ln}
    assert set(row) == {
        "known objects, train",
        "known objects, test",
        "leave-one-out metal_bar",
        "leave-one-out screw",
        "leave-one-out mean",
    }
    # 32 grasps without the 180-degree copies: 6 (20 %) test, 26 train; 16 per held-out object
    assert row["known objects, train"].split()[-2:] == ["92%", "26"]
    assert row["known objects, test"].split()[-2:] == ["86%", "6"]
    assert row["leave-one-out screw"].split()[-2:] == ["66%", "16"]
    assert row["leave-one-out metal_bar"].split()[-2:] == ["83%", "16"]
    assert lines[0] == f"data: {data_file}: 4 scenes, 32 valid grasps"
    assert "scg classification (1 if score > 0.85 else 0)" in out and "bal.acc" in out
    report = json.loads((tmp_path / "report.json").read_text())
    assert [h["object_name"] for h in report["holdout"]] == ["metal_bar", "screw"]
    assert report["n_train"] + report["n_test"] == 32 and report["holdout"][1]["n_test"] == 16
    assert report["paper_test"] == 0.86 and report["paper_holdout_mean"] == pytest.approx(0.745)
    assert report["config"]["epochs"] == 1 and report["config"]["augment_180"] is False
    for sub in ("known", "holdout_metal_bar", "holdout_screw"):
        assert (tmp_path / sub / "model.pt").is_file()
    ours = f"{100 * report['holdout'][1]['test_accuracy']:3.0f}%"
    assert row["leave-one-out screw"].split()[-6] == ours.strip()


def test_eval_json_known_only(data_file, tmp_path, capsys):
    rc, out, err = run_cli(
        [
            "eval",
            "--data",
            data_file,
            "--model",
            "vision",
            "--out",
            tmp_path,
            "--epochs",
            1,
            "--known-only",
            "--no-augment-180",
            "--no-progress",
            "--json",
        ],
        capsys,
    )
    assert rc == 0, err
    doc = json.loads(out)
    assert doc["model_kind"] == "vision" and doc["holdout"] == [] and doc["paper_test"] is None
    assert 0.0 <= doc["train_accuracy"] <= 1.0


@pytest.mark.parametrize(
    "argv, message",
    [
        (
            ["train", "--model", "tactile"],
            "argument --model: invalid choice: 'tactile' (choose from 'gre', 'scg', 'vision')",
        ),
        (
            ["eval", "--model", "tactile"],
            "argument --model: invalid choice: 'tactile' (choose from 'gre', 'scg', 'vision')",
        ),
        (
            ["train", "--model", "scg", "--arch", "huge"],
            "argument --arch: invalid choice: 'huge' (choose from 'paper', 'cnn', 'compact')",
        ),
        (["train", "--model", "scg", "--epochs", "0"], "--epochs must be an integer >= 1, got 0"),
        (["eval", "--epochs", "0"], "--epochs must be an integer >= 1, got 0"),
        (["train", "--model", "scg", "--quick", "--test-fraction", "1"], r"--test-fraction must be in [0, 1), got 1.0"),
        (
            ["train", "--model", "scg", "--holdout", "cup"],
            "--holdout 'cup' is not an object of {data}; valid: metal_bar, screw",
        ),
        (["eval", "--holdout", "screw", "cup"], "--holdout 'cup' is not an object of {data}; valid: metal_bar, screw"),
        (["train", "--model", "scg", "--data", "{missing}"], "VPT file not found: {missing}"),
        (["eval", "--data", "{missing}"], "VPT file not found: {missing}"),
        (
            ["train", "--model", "gre", "--weights", "{missing}"],
            "--weights {missing} does not exist; give a torchvision ImageNet state dict of the backbone",
        ),
    ],
)
def test_bad_input_exits_2_with_one_line(argv, message, data_file, tmp_path, capsys):
    missing = tmp_path / "missing.h5"
    argv = [a.format(data=data_file, missing=missing) for a in argv]
    if "--data" not in argv:
        argv += ["--data", str(data_file)]
    rc, out, err = run_cli(argv + ["--out", tmp_path / "out", "--no-progress"], capsys)
    message = message.format(data=data_file, missing=missing)
    assert rc == 2
    assert err.count("\n") == 1 and err.endswith(message + "\n"), err
    assert err.startswith(f"bayesgrasp {argv[0]}: error: ")
    assert not (tmp_path / "out" / "model.pt").exists()


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["gre", "scg"])
def test_paper_arch_trains_through_the_cli(kind, data_file, tmp_path, capsys):
    """VGG-16 / ResNet-50 at 224 px, one epoch on 4 samples (minutes on a CPU)."""
    rc, out, err = run_cli(
        [
            "train",
            "--data",
            data_file,
            "--model",
            kind,
            "--out",
            tmp_path,
            "--arch",
            "paper",
            "--epochs",
            1,
            "--batch-size",
            2,
            "--max-train-samples",
            4,
            "--max-test-samples",
            2,
            "--no-progress",
        ],
        capsys,
    )
    assert rc == 0, err
    meta = json.loads((tmp_path / "config.json").read_text())
    assert meta["backbone"] == {"gre": "vgg16", "scg": "resnet50"}[kind] and meta["input_px"] == 224


@pytest.mark.parametrize("command", ["train", "eval", "pretrain", "reproduce", "table1", "datagen"])
def test_help_does_not_load_torch(command):
    """The options are generated from configs and tables that live without PyTorch, so --help
    answers at once (loading torch and torchvision took 4 s here)."""
    import subprocess
    import sys

    code = (
        "import sys\nfrom bayesgrasp.cli import main\n"
        f"try:\n    main([{command!r}, '--help'])\nexcept SystemExit:\n    pass\n"
        "print('TORCH-LOADED' if 'torch' in sys.modules else 'NO-TORCH')"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip().endswith("NO-TORCH") and "usage: bayesgrasp" in out


def test_checkpoints_record_the_world_and_table1_runs_in_it(trained, data_file, tmp_path, capsys):
    """A network remembers the world its data came from (the file's ``world`` attribute; ``text``
    for files before worlds); ``table1 --models`` simulates in that world unless ``--world`` says
    otherwise, and networks of two worlds are refused."""
    import argparse
    import shutil

    import torch

    from bayesgrasp.cli.table1 import _with_models_world
    from bayesgrasp.core.errors import InputError
    from bayesgrasp.learning.checkpoints import in_models_world, models_world
    from bayesgrasp.learning.training import read_checkpoint

    for kind in ("gre", "scg", "vision"):
        assert read_checkpoint(trained[kind] / "model.pt")["world"] == "text"  # the synthetic file has none
    models = tmp_path / "models"
    for kind in ("gre", "scg", "vision"):
        shutil.copytree(trained[kind], models / kind)
        ckpt = torch.load(models / kind / "model.pt", weights_only=False)
        torch.save({**ckpt, "world": "paper"}, models / kind / "model.pt")
    assert models_world(models) == "paper"
    from bayesgrasp.benchmarks.table1 import Table1Config

    args = argparse.Namespace(models=str(models), cfg_table1config_world=None)
    assert _with_models_world(Table1Config(), args).world == "paper"
    assert "table1: world paper (the networks were trained in it)" in capsys.readouterr().err
    args = argparse.Namespace(models=str(models), cfg_table1config_world="text")
    assert _with_models_world(Table1Config(world="text"), args).world == "text"
    assert "world text as asked; the networks were trained in paper" in capsys.readouterr().err
    # the candidate ceiling simulates where its networks learned too
    from bayesgrasp.benchmarks import candidate_ceiling

    said = []
    assert in_models_world(candidate_ceiling.CeilingConfig(), models, None, "ceiling", said.append).world == "paper"
    assert said == ["ceiling: world paper (the networks were trained in it)"]
    ckpt = torch.load(models / "scg" / "model.pt", weights_only=False)
    torch.save({**ckpt, "world": "harsh"}, models / "scg" / "model.pt")
    with pytest.raises(InputError, match="trained in different worlds"):
        models_world(models)
    # candidate_ceiling's command asks before it simulates anything: refused, nothing written
    out = tmp_path / "ceiling"
    assert candidate_ceiling.main(["--models", str(models), "--out", str(out), "--scenes", "1", "--no-progress"]) == 2
    assert "trained in different worlds" in capsys.readouterr().err and not out.exists()
