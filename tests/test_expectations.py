"""Recorded metric expectations (issue 25): ``metric --record / --expect``, ``trial --record /
--expect``, the pytest helper ``bayesgrasp.testing`` and the README's recipe, on real datasets and
real trials."""

from __future__ import annotations

import json
import re
import shlex
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from bayesgrasp.cli import main
from bayesgrasp.core.errors import InputError
from bayesgrasp.core.metric import MetricConfig, score_tactile
from bayesgrasp.testing import assert_metric, check_metric, record_metric

README = Path(__file__).resolve().parents[1] / "README.md"


@pytest.fixture(scope="module")
def dataset(tmp_path_factory) -> Path:
    """A real dataset of ours: 3 known objects, 8 grasps each."""
    out = tmp_path_factory.mktemp("expect") / "grasps.h5"
    args = ["datagen", "--objects", "metal_bar,yogurt,tennis_container", "--grasps-per-object", "8"]
    assert main([*args, "--seed", "4", "--no-progress", "--out", str(out)]) == 0
    return out


@pytest.fixture(scope="module")
def recorded(dataset, tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("rec") / "expected.json"
    assert main(["metric", str(dataset), "--record", str(path)]) == 0
    return path


def _moved_indices(text: str) -> set[int]:
    return {int(m) for m in re.findall(r"^image (\d+): class \w+ -> \w+", text, flags=re.M)}


def test_record_then_expect_passes_on_a_dataset_of_ours(dataset, recorded, capsys):
    doc = json.loads(recorded.read_text())
    assert doc["kind"] == "metric" and doc["count"] == len(doc["images"]) >= 20
    assert doc["metric_config"] == MetricConfig().to_dict() and "mujoco" in doc["package_versions"]
    assert "float_path_id" in doc["float_path"]
    capsys.readouterr()
    assert main(["metric", str(dataset), "--expect", str(recorded)]) == 0
    assert "metric expectations OK" in capsys.readouterr().out


def test_a_changed_threshold_fails_and_names_every_image_whose_class_moved(dataset, recorded, capsys):
    doc = json.loads(recorded.read_text())
    scores = {e["index"]: e["score"] for e in doc["images"]}
    threshold = 0.95
    # the images whose class a stable threshold of 0.95 moves: stable now (score > 0.85), <= 0.95
    want = {i for i, s in scores.items() if 0.85 < s <= threshold}
    assert want, "the fixture needs stable grasps scoring at most 0.95"
    capsys.readouterr()
    rc = main(["metric", str(dataset), "--expect", str(recorded), "--stable-min-score", str(threshold)])
    out = capsys.readouterr().out
    assert rc == 1
    assert _moved_indices(out) == want
    assert (
        out.strip()
        .splitlines()[-1]
        .startswith(f"metric expectations FAILED: {len(scores)} image(s), {len(want)} class")
    )
    assert "stable_min_score 0.85 -> 0.95" in out


def test_a_changed_tactile_image_fails_and_is_shown_with_its_changed_counts(tmp_path, capsys):
    rng = np.random.default_rng(0)
    base = rng.integers(80, 120, size=(6, 1, 5)).repeat(5, axis=1)  # steady loads: stable
    images = tmp_path / "images.json"
    images.write_text(json.dumps(base.tolist()))
    exp = tmp_path / "exp.json"
    assert main(["metric", str(images), "--record", str(exp)]) == 0
    changed = base.copy()
    changed[3, 2:] = 0  # image 3 lost its load after action 1: a fall
    images.write_text(json.dumps(changed.tolist()))
    capsys.readouterr()
    assert main(["metric", str(images), "--expect", str(exp)]) == 1
    out = capsys.readouterr().out
    assert _moved_indices(out) == {3}
    assert "image 3: class stable -> falling" in out and "0*" in out
    assert "1 tactile image(s) differ" in out


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda p, d: None, "expectations file not found"),
        (lambda p, d: p.write_text("{not json"), "is not valid JSON"),
        (lambda p, d: p.write_text(json.dumps({**d, "kind": "trial"})), "holds 'trial' expectations"),
        (lambda p, d: p.write_text(json.dumps({**d, "count": d["count"] + 1})), "is malformed: count"),
        (lambda p, d: p.write_text(json.dumps({**d, "images": d["images"][:-1], "count": d["count"] - 1})), "recorded"),
        (
            lambda p, d: p.write_text(json.dumps({**d, "metric_config": {**d["metric_config"], "fall_fraction": 0.4}})),
            "fall_fraction 0.4 -> 0.3",
        ),
        (
            lambda p, d: p.write_text(
                json.dumps({**d, "images": [{**d["images"][0], "class": "wobbly"}] + d["images"][1:]})
            ),
            "wobbly",
        ),
    ],
)
def test_bad_expectations_get_one_line_and_exit_2(dataset, recorded, tmp_path, capsys, make, message):
    bad = tmp_path / "bad.json"
    make(bad, json.loads(recorded.read_text()))
    capsys.readouterr()
    assert main(["metric", str(dataset), "--expect", str(bad)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len([line for line in err if "warning" not in line]) == 1, err
    assert message in err[-1] and err[-1].startswith("bayesgrasp metric: error:"), err


def test_record_refuses_a_bad_path_before_any_work(dataset, tmp_path, capsys):
    assert main(["metric", str(dataset), "--record", str(tmp_path / "exp.txt")]) == 2
    assert "--record must name a .json file" in capsys.readouterr().err
    assert main(["metric", str(dataset), "--score-tol", "0.1"]) == 2


def test_the_pytest_helper_passes_and_fails_as_the_command(dataset, recorded):
    from bayesgrasp.cli.metric import load_hdf5_rows

    images, _ = load_hdf5_rows(dataset, warn=lambda _: None)
    result = assert_metric(images, recorded)
    assert result.ok and result.count == len(images)
    strict = MetricConfig(stable_min_score=0.95)
    failed = check_metric(images, recorded, config=strict)
    # the rows whose class the stricter threshold changes, computed with the metric directly
    rows = [e["index"] for e in json.loads(recorded.read_text())["images"]]
    now, strict_cls = score_tactile(images).cls, score_tactile(images, strict).cls
    moved_by_hand = {rows[k] for k in np.flatnonzero(now != strict_cls)}
    assert not failed.ok and {m.index for m in failed.class_moves} == moved_by_hand != set()
    with pytest.raises(AssertionError, match=r"metric expectations FAILED") as exc:
        assert_metric(images, recorded, config=strict)
    assert str(exc.value) == failed.report()
    with pytest.raises(InputError, match="2 tactile image"):
        check_metric(images[:2], recorded)
    # an in-memory record works the same
    assert check_metric(images, record_metric(images)).ok


def test_trial_record_then_expect_and_a_moved_outcome(tmp_path, capsys):
    exp = tmp_path / "trial.json"
    args = ["trial", "--object", "metal_bar", "--u", "199.5", "--v", "149.5", "--angle-deg", "0", "--seed", "3"]
    assert main([*args, "--record", str(exp)]) == 0
    doc = json.loads(exp.read_text())
    assert doc["kind"] == "trial" and doc["result"]["class"] == "stable" and doc["trial"]["seed"] == 3
    capsys.readouterr()
    assert main([*args, "--expect", str(exp)]) == 0
    assert "trial expectations OK" in capsys.readouterr().err
    # the recorded outcome differs from what the cell does now: exit 1, the differences named
    moved = {**doc, "result": {**doc["result"], "class": "slippery", "score": doc["result"]["score"] - 0.2}}
    moved["result"]["tactile_counts"] = (np.array(doc["result"]["tactile_counts"]) + 30).tolist()
    exp.write_text(json.dumps(moved))
    assert main([*args, "--expect", str(exp)]) == 1
    err = capsys.readouterr().err
    assert "class: recorded 'slippery', now 'stable'" in err and "score: recorded" in err
    assert "counts moved by up to 30" in err and "*" in err
    # another trial than the recorded one is bad input
    assert main([*args[:-1], "4", "--expect", str(exp)]) == 2
    assert "recorded another trial (seed 3 -> 4)" in capsys.readouterr().err


def test_the_readme_recipe_runs_as_written(tmp_path):
    text = README.read_text()
    section = text[text.index("## Regression-testing metric behaviour") :]
    block = section[section.index("```bash") + len("```bash") : section.index("```", section.index("```bash") + 7)]
    commands = [line.split("#")[0].strip() for line in block.strip().splitlines()]
    assert len(commands) >= 4 and all(c.startswith("bayesgrasp ") for c in commands)
    for command in commands:
        argv = shlex.split(command)
        r = subprocess.run(
            [sys.executable, "-m", "bayesgrasp", *argv[1:]], cwd=tmp_path, capture_output=True, text=True
        )
        expect_fail = "--stable-min-score" in command  # the README says it shows a moved label
        assert r.returncode == (1 if expect_fail else 0), (command, r.stdout[-2000:], r.stderr[-2000:])
