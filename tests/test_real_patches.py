"""The authors' VPT folder as patch datasets (learning.real_patches) and the real-patch benchmark
(benchmarks.real_patches), on a small folder of the same format that the tests draw themselves."""

from __future__ import annotations

import json
from pathlib import Path

import cv2
import numpy as np
import pytest
from test_train_cli import write_synthetic_vpt

from bayesgrasp.benchmarks.real_patches import main
from bayesgrasp.core.errors import InputError
from bayesgrasp.core.roc import mid_ranks, roc_auc
from bayesgrasp.datagen.vpt_lists import read_list
from bayesgrasp.learning.real_patches import RealPatchDataset, VPTFolder, grouped_split, straddling_grasps

AUTHOR_ROOT = "/home/someone/Desktop/IROS/tactile_prior/data/datapath"
OBJECT_FOLDERS = ("screw", "metalbar")
GRASPS = 24  # per object; every grasp is listed twice (its patch and the 180 deg copy)


def _patch(rng: np.random.Generator, stable: bool) -> np.ndarray:
    """A 100 px light table with a dark bar along the patch's vertical: through the grasp point
    (the centre) when ``stable``, 30 px to the side otherwise."""
    im = rng.integers(185, 215, size=(100, 100, 3), dtype=np.uint8)
    x = 50 + (0 if stable else int(rng.choice([-30, 30])))
    im[:, x - 8 : x + 8] = rng.integers(20, 50, size=3, dtype=np.uint8)
    return im


def make_vpt_folder(root: Path, seed: int = 0) -> Path:
    """A 'VPT Dataset' folder: per object GRASPS grasps as trainset/ patches 2k, 2k + 1 (the 180 deg
    copy), proset/ copies with a red line drawn, the known-split lists (a grasp in three to test),
    the leave-one-out lists, 3 listed patches of a folder of no object and 1 listed file absent."""
    rng = np.random.default_rng(seed)
    root.mkdir(parents=True)
    train, test = [], []
    per_object: dict[str, list[str]] = {}
    for o in OBJECT_FOLDERS:
        (root / o / "trainset").mkdir(parents=True)
        (root / o / "proset").mkdir()
        lines = []
        for k in range(GRASPS):
            stable = bool(k % 2)
            score = 0.95 if stable else 0.3
            im = _patch(rng, stable)
            for n, img in ((2 * k, im), (2 * k + 1, im[::-1, ::-1])):
                name = f"score{score}*{n}.png"
                cv2.imwrite(str(root / o / "trainset" / name), img[:, :, ::-1])
                drawn = img.copy()
                cv2.line(drawn, (50, 50), (50, 99), (255, 0, 0), 2)
                cv2.imwrite(str(root / o / "proset" / name), drawn[:, :, ::-1])
                line = f"{AUTHOR_ROOT}/{o}/trainset/{name}#{score}"
                lines.append(line)
                (test if k % 3 == 0 else train).append(line)
        per_object[o] = lines
    train += [
        f"/home/someone/Desktop/IROS/tactile_prior/data/train_dataset/cropimg{n}.png#0.1" for n in (900, 901, 902)
    ]
    test.append(f"{AUTHOR_ROOT}/screw/trainset/score0.95*999.png#0.95")  # listed, not in the folder
    (root / "train_dataset.txt").write_text("\n".join(train) + "\n")
    (root / "test_dataset.txt").write_text("\n".join(test) + "\n")
    for o in OBJECT_FOLDERS:
        others = [line for p in OBJECT_FOLDERS if p != o for line in per_object[p]]
        (root / o / "unknowntrain.txt").write_text("\n".join(others) + "\n")
        (root / o / "unknowntest.txt").write_text("\n".join(per_object[o]) + "\n")
    return root


@pytest.fixture(scope="module")
def folder(tmp_path_factory) -> Path:
    return make_vpt_folder(tmp_path_factory.mktemp("vpt") / "VPT Dataset")


def test_roc_auc_uses_mid_ranks_like_scipy():
    from scipy.stats import rankdata

    rng = np.random.default_rng(1)
    for n in (1, 2, 7, 50):
        v = rng.integers(0, 4, n).astype(float)
        assert np.array_equal(mid_ranks(v), rankdata(v))
    assert roc_auc(np.array([0, 0, 1, 1]), np.array([0.1, 0.4, 0.35, 0.8])) == 0.75
    assert roc_auc(np.array([0, 1]), np.array([0.5, 0.5])) == 0.5


def test_the_lists_are_mapped_onto_the_folder_and_the_missing_patches_counted(folder):
    f = VPTFolder(folder)
    train, test = f.read_list("train_dataset.txt"), f.read_list("test_dataset.txt")
    assert train.summary() == {
        "list": "train_dataset.txt",
        "listed": 2 * 16 * 2 + 3,
        "present": 64,
        "missing_no_object_folder": 3,
        "missing_file": 0,
        "present_by_object": {"metal_bar": 32, "screw": 32},
    }
    assert (test.n_unmapped, test.n_absent, len(test.present)) == (0, 1, 32)
    e = train.present[0]
    assert e.file == folder / "screw" / "trainset" / "score0.95*2.png" and e.object_name == "screw"
    assert e.grasp == ("screw", 1) and train.present[1].grasp == ("screw", 1)  # patches 2 and 3: one grasp
    assert straddling_grasps(train.present, test.present) == 0
    assert f.leave_one_out_objects() == ("metal_bar", "screw")


def test_patches_are_rgb_at_the_network_input_with_the_labels_of_each_network(folder):
    f = VPTFolder(folder)
    entries = f.read_list("test_dataset.txt").entries
    scg = RealPatchDataset(f, entries, 0.85, 32)
    assert len(scg) == 32 and scg.channels == 3  # the absent file is left out
    assert scg.image(0).shape == (32, 32, 3) and scg.image(0).dtype == np.uint8
    for i, e in enumerate(scg.entries[:4]):
        full = scg.full_image(i)
        assert np.array_equal(full, cv2.imread(str(e.file))[:, :, ::-1])  # RGB, as published
        assert (full[50, 50].max() < 60) == (e.score > 0.85)  # the dark bar through the grasp point: stable
    assert scg.labels.tolist() == [int(e.score > 0.85) for e in scg.entries]
    assert RealPatchDataset(f, entries, 0.2, 32).labels.sum() == 32  # the vision rule on other scores


def test_a_grouped_split_keeps_both_copies_of_a_grasp_together(folder):
    entries = VPTFolder(folder).read_list("train_dataset.txt").present
    is_test = grouped_split(entries, 0.3, np.random.default_rng(0))
    test_grasps = {e.grasp for e, t in zip(entries, is_test) if t}
    train_grasps = {e.grasp for e, t in zip(entries, is_test) if not t}
    assert not test_grasps & train_grasps
    assert len(test_grasps) == round(0.3 * 32)


def test_the_reader_refuses_drawn_patches_bad_lines_and_a_folder_without_lists(folder, tmp_path):
    bad = tmp_path / "bad"
    bad.mkdir()
    with pytest.raises(InputError, match=r"--vpt-dir .*bad: missing train_dataset.txt and test_dataset.txt"):
        VPTFolder(bad)
    (bad / "train_dataset.txt").write_text(f"{AUTHOR_ROOT}/screw/proset/score0.3*0.png#0.3\n")
    (bad / "test_dataset.txt").write_text("/a/screw/trainset/x.png#0.3\n\n/a/b.png#high\n")
    f = VPTFolder(bad)
    with pytest.raises(InputError, match="a patch of proset/, which has the grasp drawn on it"):
        f.read_list("train_dataset.txt")
    with pytest.raises(InputError, match=r"test_dataset.txt:3: the score must be a number in \[0, 1\], got 'high'"):
        read_list(bad / "test_dataset.txt")


def test_the_benchmark_trains_on_the_folder_and_both_ways_against_a_simulated_file(folder, tmp_path):
    sim = tmp_path / "sim.h5"
    write_synthetic_vpt(sim, n_scenes=4, grasps_per_scene=8)  # screw and metal_bar scenes
    out = tmp_path / "out"
    args = ["--vpt-dir", str(folder), "--out", str(out), "--epochs", "6", "--sim-data", str(sim), "--threads", "1"]
    assert main(args) == 0
    doc = json.loads((out / "results.json").read_text())
    known = doc["splits"]["known"]
    assert doc["known_test_accuracy"] == known["test_accuracy"]
    prior = known["training_prior"]  # the same network's answer under the training shares: same ranking
    assert doc["known_test_accuracy_training_prior"] == prior["accuracy"] and prior["n"] == known["n_test"]
    assert prior["auc"] == pytest.approx(known["auc"])
    assert known["n_test"] == 32 and known["straddling_grasps"] == 0 and known["paper_accuracy"] == 0.86
    assert known["auc"] > 0.9 and known["balanced_accuracy"] > 0.75  # the bar through the centre is learnt
    assert set(doc["splits"]["loo"]["objects"]) == {"metal_bar", "screw"}
    assert all(r["held_out_in_training"] == 0 for r in doc["splits"]["loo"]["objects"].values())
    assert doc["splits"]["loo"]["objects"]["screw"]["paper_accuracy"] == 0.66
    assert doc["lists"][0]["missing_no_object_folder"] == 3 and doc["lists"][1]["missing_file"] == 1
    assert doc["seed"] == 0 and doc["config"]["train_config"]["arch"] == "cnn"
    s2r = doc["sim_to_real"]
    assert s2r["trained_on_sim_evaluated_on_real"]["real_all"]["n"] == 96
    assert s2r["trained_on_real_evaluated_on_sim_test"]["n"] > 0
    for name in (
        "results.md",
        "curves_known.png",
        "curves_grouped.png",
        "curves_loo_screw.png",
        "sim_vs_real_patches.png",
        "sim_model.pt",
        "known_model.pt",
    ):
        assert (out / name).is_file(), name
    assert "| known (published lists) | 54 / 32 |" in (out / "results.md").read_text()  # 5 of 32 grasps validate
    assert "leave-one-out mean" in (out / "results.md").read_text()


def test_an_ensemble_answers_the_known_split_with_its_members_beside(folder, tmp_path):
    common = ["--vpt-dir", str(folder), "--epochs", "4", "--splits", "known", "--threads", "1"]
    assert main([*common, "--out", str(tmp_path / "one")]) == 0
    assert main([*common, "--out", str(tmp_path / "three"), "--ensemble", "3"]) == 0
    one = json.loads((tmp_path / "one" / "results.json").read_text())["splits"]["known"]
    doc = json.loads((tmp_path / "three" / "results.json").read_text())
    three = doc["splits"]["known"]
    assert doc["config"]["ensemble"] == 3 and three["ensemble"] == 3
    members = three["ensemble_members"]
    assert [m["seed"] for m in members] == [0, 1, 2]
    # the first member is the single network of the same seed and split, trained the same way
    assert members[0]["test_accuracy"] == one["test_accuracy"] and members[0]["auc"] == one["auc"]
    assert three["split"] == "known (published lists), ensemble of 3" and three["n_test"] == one["n_test"]
    assert doc["known_test_accuracy"] == three["test_accuracy"]
    text = (tmp_path / "three" / "results.md").read_text()
    assert "ensemble of 3" in text and "members alone" in text and "training set's class shares" in text
    # unweighted, the network's own answer is already the decision under the training shares
    assert main([*common, "--out", str(tmp_path / "plain"), "--unweighted"]) == 0
    plain = json.loads((tmp_path / "plain" / "results.json").read_text())["splits"]["known"]
    assert plain["training_prior"]["accuracy"] == plain["test_accuracy"]
    assert plain["training_prior"]["balanced_accuracy"] == plain["balanced_accuracy"]


def test_mirror_training_is_recorded_and_the_validation_accuracy_reported(folder, tmp_path):
    common = ["--vpt-dir", str(folder), "--epochs", "3", "--splits", "known", "--threads", "1"]
    assert main([*common, "--out", str(tmp_path / "plain")]) == 0
    assert main([*common, "--out", str(tmp_path / "mirror"), "--mirror"]) == 0
    plain, mirror = (json.loads((tmp_path / n / "results.json").read_text()) for n in ("plain", "mirror"))
    assert mirror["config"]["mirror_augment"] and mirror["config"]["train_config"]["mirror_augment"]
    assert not plain["config"]["train_config"]["mirror_augment"]
    for doc in (plain, mirror):  # 5 of the fixture's 32 training grasps validate
        assert 0.0 <= doc["splits"]["known"]["validation_accuracy"] <= 1.0
    assert plain["splits"]["known"]["n_validation"] == mirror["splits"]["known"]["n_validation"] == 10


@pytest.mark.parametrize(
    "args, message",
    [
        (["--vpt-dir", "{vpt}", "--ensemble", "0"], "--ensemble must be an integer in 1..20, got 0"),
        (["--vpt-dir", "{missing}"], "not a folder"),
        (["--vpt-dir", "{vpt}", "--splits", "known,all"], "--splits must be a comma-separated subset"),
        (["--vpt-dir", "{vpt}", "--sim-data", "{missing}.h5"], "--sim-data"),
    ],
)
def test_bad_input_is_one_line_exit_2_and_nothing_written(folder, tmp_path, capsys, args, message):
    out = tmp_path / "out"
    args = [a.format(missing=tmp_path / "none", vpt=folder) for a in args]
    assert main([*args, "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and message in err
    assert not out.exists()


def test_help_answers_without_loading_torch():
    import subprocess
    import sys

    code = (
        "import sys\nfrom bayesgrasp.benchmarks.real_patches import main\n"
        "try:\n    main(['--help'])\nexcept SystemExit:\n    pass\n"
        "print('TORCH-LOADED' if 'torch' in sys.modules else 'NO-TORCH')"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert "--vpt-dir DIR" in out and "leave-one-object-out" in out
    assert out.strip().endswith("NO-TORCH")
