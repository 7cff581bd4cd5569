"""The training-throughput benchmark (benchmarks/train_speed.py) on real networks and real patches."""

from __future__ import annotations

import json

import numpy as np
import pytest

from bayesgrasp.benchmarks import train_speed
from bayesgrasp.learning import training, vpt


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("ts")
    argv = ["--archs", "cnn,compact", "--models", "gre,scg", "--steps", "2", "--warmup", "1", "--threads", "2"]
    argv += ["--cut-samples", "96", "--seed", "4", "--out", str(out), "--no-progress"]
    assert train_speed.main(argv) == 0
    return json.loads((out / "train_speed.json").read_text())


def test_every_family_and_network_is_measured_on_the_split_training_reads(run):
    rows = run["results"]["rows"]
    assert [(r["arch"], r["model"]) for r in rows] == [
        ("cnn", "gre"),
        ("cnn", "scg"),
        ("compact", "gre"),
        ("compact", "scg"),
    ]
    data = vpt.synthetic_bar_data(np.random.default_rng(4), n_scenes=150, grasps_per_scene=10)
    for r in rows:
        cfg = train_speed.train_config(r["arch"]).resolved(r["model"])
        tr, va, te = training.make_splits(data, r["model"], cfg)
        assert (r["train_samples"], r["eval_samples"]) == (len(tr), len(va) + len(te))
        assert (r["input_px"], r["batch_size"]) == (cfg.input_px, cfg.batch_size)
    by = {(r["arch"], r["model"]): r for r in rows}
    assert by[("cnn", "scg")]["input_px"] == 32 and by[("compact", "scg")]["input_px"] == 64
    assert by[("cnn", "gre")]["backbone"] == "cnn4s" and by[("compact", "gre")]["backbone"] == "mobilenet_v3_small"


def test_rates_and_the_epoch_they_predict(run):
    for r in run["results"]["rows"]:
        rates = r["train_images_per_s"]
        expected = {"1 thread", "2 threads"} | ({"2 threads, channels-last"} if r["arch"] != "cnn" else set())
        assert set(rates) == expected
        assert all(v > 0 for v in rates.values()) and r["infer_images_per_s"] > 0 and r["cut_images_per_s"] > 0
        assert r["best_train"] == max(rates, key=rates.get)
        epoch = r["train_samples"] / rates[r["best_train"]] + r["eval_samples"] / r["infer_images_per_s"]
        assert r["epoch_s"] == pytest.approx(epoch) and r["epochs_20_s"] == pytest.approx(20 * epoch)
    assert run["args"]["archs"] == "cnn,compact" and run["results"]["data"].startswith("synthetic bar scenes")
