"""The comparison with the authors' published VPT dataset (benchmarks/published_vpt.py): on a real
dataset of ours, on the shipped reference figures and on a ``VPT Dataset`` folder written here."""

from __future__ import annotations

import contextlib
import io
import json
import math
from pathlib import Path

import numpy as np
import pytest

from bayesgrasp.benchmarks.published_vpt import (
    KNOWN_OBJECTS,
    REFERENCE_JSON,
    compare,
    load_reference,
    main,
    object_of,
    read_vpt_dir,
    shares,
)
from bayesgrasp.cli import main as cli_main
from bayesgrasp.core.constants import CLASS_NAMES
from bayesgrasp.core.errors import InputError
from bayesgrasp.datagen.info import dataset_info
from bayesgrasp.datagen.reader import open_vpt

Z95 = 1.959963984540054
SHARED_REFERENCE = Path("/work/shared/reference/vpt_published.json")


def wilson(k: int, n: int) -> tuple[float, float]:
    """The Wilson 95 % interval, written out here independently of the module."""
    centre = (k + Z95**2 / 2) / (n + Z95**2)
    half = Z95 * math.sqrt(k * (n - k) / n + Z95**2 / 4) / (n + Z95**2)
    return max(0.0, centre - half), min(1.0, centre + half)


@pytest.fixture(scope="module")
def dataset(tmp_path_factory) -> Path:
    """A real dataset of ours: metal bar and yogurt, 6 grasps each."""
    path = tmp_path_factory.mktemp("pvt") / "grasps.h5"
    args = ["datagen", "--objects", "metal_bar,yogurt", "--grasps-per-object", "6", "--seed", "1"]
    assert cli_main([*args, "--no-progress", "--out", str(path)]) == 0
    return path


@pytest.fixture(scope="module")
def result(dataset, tmp_path_factory) -> tuple[Path, str]:
    """(output folder, printed text) of the command on ``dataset`` against the shipped figures."""
    out = tmp_path_factory.mktemp("pvt_out") / "out"
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        assert main(["--dataset", str(dataset), "--out", str(out)]) == 0
    return out, buf.getvalue()


def _counts_by_hand(path: Path) -> dict[str, np.ndarray]:
    """Valid grasps per object and class, from the grasp table: the object between the fingers,
    else the scene's only object."""
    with open_vpt(path) as f:
        cls = f.read("grasps/class")
        valid = f.read("grasps/valid").astype(bool)
        names = f.read("grasps/object_name")
        si = f.read("grasps/scene_index")
        scenes = [json.loads(s) for s in f.read("scenes/object_names")]
    out: dict[str, np.ndarray] = {}
    for c, ok, name, s in zip(cls, valid, names, si):
        if not ok:
            continue
        obj = name or (scenes[s][0] if len(scenes[s]) == 1 else "(none)")
        out.setdefault(obj, np.zeros(4, np.int64))[int(c)] += 1
    return out


def test_the_shipped_reference_is_the_projects_file_and_its_figures_follow_from_its_counts():
    if SHARED_REFERENCE.is_file():
        assert REFERENCE_JSON.read_bytes() == SHARED_REFERENCE.read_bytes()
    doc = json.loads(REFERENCE_JSON.read_text())
    for key, labels in (("training_labels", "training"), ("raw_scores", "raw")):
        pub = load_reference(labels)
        for o in KNOWN_OBJECTS:
            assert pub.counts[o].tolist() == doc[key][o]["grasps_by_class"]
            for fig, share in shares(pub.counts[o]).items():
                assert round(share.value, 3) == pytest.approx(doc[key][o][fig], abs=1e-9)
                if f"{fig}_ci95" in doc[key][o]:
                    assert [round(x, 3) for x in share.ci95] == pytest.approx(doc[key][o][f"{fig}_ci95"], abs=1e-9)


def test_counts_and_shares_of_a_real_dataset(dataset, result):
    out, _ = result
    doc = json.loads((out / "published_vpt.json").read_text())
    res = doc["results"]
    by_hand = _counts_by_hand(dataset)
    info = dataset_info(dataset).counts
    assert {o: c.tolist() for o, c in info.items()} == {o: c.tolist() for o, c in by_hand.items()}
    assert set(res["objects"]) == {"metal_bar", "yogurt"} and res["sim_only"] == {}
    assert res["known_not_in_dataset"] == ["flashlight", "screw", "tennis_container"]
    with open_vpt(dataset) as f:
        world = f.attr("world")  # None in files written before the attribute existed
    assert res["dataset"] == str(dataset) and res["world"] == world and "numpy" in res["package_versions"]
    ref = json.loads(REFERENCE_JSON.read_text())["training_labels"]
    diffs = {"p_stable_given_held": [], "p_held_given_closed": []}
    for o, row in res["objects"].items():
        failure, falling, slippery, stable = (int(x) for x in by_hand[o])
        assert row["sim_counts"] == dict(zip(CLASS_NAMES, info[o].tolist()))
        assert list(row["published_counts"].values()) == ref[o]["grasps_by_class"]
        expect = {
            "p_stable_given_held": (stable, slippery + stable),
            "p_held_given_closed": (slippery + stable, falling + slippery + stable),
        }
        for fig, (k, n) in expect.items():
            sim = row[fig]["sim"]
            assert (sim["k"], sim["n"]) == (k, n)
            assert sim["value"] == pytest.approx(k / n)
            assert sim["ci95"] == pytest.approx(wilson(k, n))
            pub = row[fig]["published"]
            assert pub["value"] == pytest.approx(ref[o][fig], abs=5e-4)
            assert row[fig]["diff_points"] == pytest.approx(100 * (k / n - pub["value"]))
            lo, hi = ref[o][f"{fig}_ci95"]
            if not (abs(k / n - lo) < 1e-3 or abs(k / n - hi) < 1e-3):  # clear of the rounding of the stored ends
                assert row[fig]["inside_training_ci95"] == (lo <= k / n <= hi)
            diffs[fig].append(abs(row[fig]["diff_points"]))
    for fig, d in diffs.items():
        assert res["mean_abs_diff_points"][fig] == {"value": pytest.approx(np.mean(d)), "objects": 2}


def test_the_table_and_the_figure(result):
    out, text = result
    assert "P(stable | held)" in text and "P(held | closed)" in text
    assert "metal_bar" in text and "yogurt" in text and "mean |ours - published|" in text
    png = out / "published_vpt.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10_000
    from matplotlib.image import imread

    img = imread(png)
    assert img.shape[0] > 300 and img.shape[1] > 600 and float(img[..., :3].std()) > 0.05
    assert sorted(p.name for p in out.iterdir()) == ["published_vpt.json", "published_vpt.png"]


def test_raw_labels_compare_with_the_raw_scores(dataset, tmp_path, capsys):
    assert main(["--dataset", str(dataset), "--labels", "raw", "--out", str(tmp_path / "raw")]) == 0
    res = json.loads((tmp_path / "raw" / "published_vpt.json").read_text())["results"]
    ref = json.loads(REFERENCE_JSON.read_text())
    assert res["labels"] == "raw"
    for o, row in res["objects"].items():
        assert list(row["published_counts"].values()) == ref["raw_scores"][o]["grasps_by_class"]
        assert row["p_stable_given_held"]["published"]["value"] == pytest.approx(
            ref["raw_scores"][o]["p_stable_given_held"], abs=5e-4
        )
        k, n = row["p_stable_given_held"]["sim"]["k"], row["p_stable_given_held"]["sim"]["n"]
        lo, hi = ref["training_labels"][o]["p_stable_given_held_ci95"]
        if not (abs(k / n - lo) < 1e-3 or abs(k / n - hi) < 1e-3):
            assert row["p_stable_given_held"]["inside_training_ci95"] == (lo <= k / n <= hi)


# ---------------------------------------------------------------------------------------------
# a 'VPT Dataset' folder of our own making

# object folder -> scores of its grasps (each written twice below, as the authors' lists do)
FAKE_GRASPS = {
    "metalbar": [0, 0, 0.3, 0.6, 0.7, 0.9, 1.0],  # 2 failure, 1 falling, 2 slippery, 2 stable
    "tennis": [0, 0.5, 0.85, 0.86],  # one of each class, at the class ends
    "yogurt": [0.95, 0.95, 0.95],
}
FAKE_COUNTS = {"metal_bar": [2, 1, 2, 2], "tennis_container": [1, 1, 1, 1], "yogurt": [0, 0, 0, 3]}


def _write_vpt_dir(root: Path, extra_train: str = "") -> Path:
    folder = root / "VPT Dataset"
    folder.mkdir(parents=True)
    train, test = [], []
    i = 0
    for obj, scores in FAKE_GRASPS.items():
        for j, s in enumerate(scores):
            lines = train if j % 2 == 0 else test
            for _ in range(2):  # the patch and its 180 deg copy
                lines.append(f"/home/someone/IROS/data/datapath/{obj}/trainset/cropimg{i}.png#{s}")
                i += 1
    train += ["/home/someone/IROS/data/train_dataset/cropimg1.png#0.1"] * 2  # in no object's folder
    (folder / "train_dataset.txt").write_text("\n".join(train) + "\n" + extra_train)
    (folder / "test_dataset.txt").write_text("\n".join(test) + "\n")
    return folder


def test_object_folders_are_read_from_the_authors_paths():
    assert object_of("/a/datapath/metalbar/trainset/x.png") == "metal_bar"
    assert object_of("C:\\data\\tennis\\testset\\score0.9*3.png") == "tennis_container"
    assert object_of("/a/train_dataset/cropimg1.png") is None
    assert object_of("/a/screw.png") is None  # a file name is not a folder


def test_a_vpt_folder_is_read_to_grasps_per_object_and_class(tmp_path):
    pub = read_vpt_dir(_write_vpt_dir(tmp_path))
    assert {o: c.tolist() for o, c in pub.counts.items()} == FAKE_COUNTS
    assert pub.patches["unattributed"] == 2 and sum(pub.patches["lines"].values()) == 2 * 14 + 2
    assert pub.training is pub.counts and pub.labels == "training"


def test_the_command_with_a_vpt_folder(dataset, tmp_path, capsys):
    folder = _write_vpt_dir(tmp_path)
    assert main(["--dataset", str(dataset), "--vpt-dir", str(folder), "--out", str(tmp_path / "o")]) == 0
    res = json.loads((tmp_path / "o" / "published_vpt.json").read_text())["results"]
    assert list(res["objects"]["metal_bar"]["published_counts"].values()) == FAKE_COUNTS["metal_bar"]
    assert list(res["objects"]["yogurt"]["published_counts"].values()) == FAKE_COUNTS["yogurt"]
    assert res["objects"]["yogurt"]["p_stable_given_held"]["published"]["value"] == 1.0
    assert res["objects"]["metal_bar"]["p_held_given_closed"]["published"]["k"] == 4
    assert res["published_patches"]["unattributed"] == 2
    assert "grasps = patches / 2" in capsys.readouterr().out


def test_an_odd_number_of_patches_is_refused(tmp_path):
    folder = _write_vpt_dir(tmp_path, extra_train="/x/datapath/screw/trainset/a.png#0.9\n")
    with pytest.raises(InputError, match="1 stable patches of screw, an odd number"):
        read_vpt_dir(folder)


def test_a_dataset_without_the_five_objects_is_refused_and_other_objects_are_sim_only():
    with pytest.raises(InputError, match="none of the authors' five objects.*it holds box, cylinder"):
        compare({"box": [1, 0, 0, 1], "cylinder": [0, 0, 0, 2]}, load_reference())
    comp = compare({"box": [1, 0, 0, 1], "yogurt": [0, 1, 0, 0]}, load_reference())
    assert [r.name for r in comp.known] == ["yogurt"] and [r.name for r in comp.sim_only] == ["box"]
    d = comp.to_dict()
    box = d["sim_only"]["box"]["p_stable_given_held"]
    assert list(box) == ["sim"] and box["sim"]["value"] == 1.0 and box["sim"]["ci95"] == pytest.approx(wilson(1, 1))
    assert d["objects"]["yogurt"]["p_stable_given_held"]["sim"]["value"] is None  # nothing held: undefined
    assert d["objects"]["yogurt"]["p_stable_given_held"]["diff_points"] is None
    assert d["mean_abs_diff_points"]["p_stable_given_held"] == {"value": None, "objects": 0}


BAD_LINES = {
    "no_hash": ("/x/datapath/yogurt/trainset/a.png 0.9\n", "expected 'path#score'"),
    "not_a_float": ("/x/datapath/yogurt/trainset/a.png#high\n", "must be a number in [0, 1]"),
    "out_of_range": ("/x/datapath/yogurt/trainset/a.png#1.2\n", "must be in [0, 1], got 1.2"),
    "nan": ("/x/datapath/yogurt/trainset/a.png#nan\n", "must be in [0, 1], got nan"),
}


@pytest.mark.parametrize(
    "case",
    ["missing", "suffix", "folder", "not_a_dir", "no_lists", "raw_with_dir", *BAD_LINES],
)
def test_bad_input_gets_one_line_exit_2_and_writes_nothing(dataset, tmp_path, capsys, case):
    out = tmp_path / "out"
    args = ["--dataset", str(dataset), "--out", str(out)]
    message = ""
    if case == "missing":
        args[1], message = str(tmp_path / "nope.h5"), "file not found"
    elif case == "suffix":
        (tmp_path / "grasps.txt").write_text("x")
        args[1], message = str(tmp_path / "grasps.txt"), "--dataset must name a .h5 or .hdf5"
    elif case == "folder":
        (tmp_path / "d.h5").mkdir()
        args[1], message = str(tmp_path / "d.h5"), "is a folder"
    elif case == "not_a_dir":
        args += ["--vpt-dir", str(tmp_path / "nowhere")]
        message = "not a folder"
    elif case == "no_lists":
        (tmp_path / "VPT Dataset").mkdir()
        (tmp_path / "VPT Dataset" / "train_dataset.txt").write_text("")
        args += ["--vpt-dir", str(tmp_path / "VPT Dataset")]
        message = "missing test_dataset.txt"
    elif case == "raw_with_dir":
        args += ["--vpt-dir", str(_write_vpt_dir(tmp_path)), "--labels", "raw"]
        message = "--vpt-dir gives the training labels only"
    else:
        line, message = BAD_LINES[case]
        args += ["--vpt-dir", str(_write_vpt_dir(tmp_path, extra_train=line))]
    capsys.readouterr()
    try:
        rc = main(args)
    except SystemExit as exc:  # the parser's refusals
        rc = exc.code
    err = capsys.readouterr().err
    assert rc == 2
    assert err.count("\n") == 1 and message in err, err
    assert not out.exists()
