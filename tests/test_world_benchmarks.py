"""The worlds' benchmarks (issue 21): peak joint torques of a protocol, and the fit against the
published labels, on real trials and real datasets (small)."""

from __future__ import annotations

import json

import pytest

from bayesgrasp.benchmarks import fit_world, protocol_torques


def test_the_paper_protocol_stays_inside_the_ur5s_torque_limits_and_loads_the_arm_more():
    paper = protocol_torques.peak_torques("paper", offsets_px=(30.0,), objects=("metal_bar",))
    text = protocol_torques.peak_torques("text", offsets_px=(30.0,), objects=("metal_bar",))
    limits = protocol_torques.TORQUE_LIMITS_NM
    assert all(0 < v < lim for v, lim in zip(paper["peak_nm"][:5], limits[:5])), paper["peak_nm"]
    # the authors' 276 mm strokes, reversing at 3 m/s^2, load the shoulder (which carries the arm
    # up and down) more than the text world's 0.12 m moves do
    assert paper["peak_nm"][1] > text["peak_nm"][1]


def test_the_fit_evaluates_real_datasets_and_keeps_every_evaluation(tmp_path, capsys):
    out = tmp_path / "fit"
    args = ["--world", "paper", "--grasps-per-object", "5", "--grip-force-n", "20", "--pad-friction-scale", "1.0,1.2"]
    assert fit_world.main([*args, "--refine", "0", "--workers", "1", "--out", str(out)]) == 0
    doc = json.loads((out / "fit_world.json").read_text())
    assert doc["n_evaluations"] == 2 and len(doc["evaluations"]) == 2
    best = doc["best"]
    assert best["objective_points"] == min(e["objective_points"] for e in doc["evaluations"])
    assert set(best["per_object"]) == {"flashlight", "metal_bar", "screw", "tennis_container", "yogurt"}
    assert best["n_grasps"] == 25 and doc["seed"] >= fit_world.FIT_SEED_DOMAIN
    assert "best of 2 evaluations" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--grip-force-n", "10"], "outside the 2F-85's 20-235 N"),
        (["--pad-friction-scale", "3"], "outside 0.6-1.4"),
        (["--grip-force-n", "a,b"], "comma-separated numbers"),
        (["--grasps-per-object", "1"], "--grasps-per-object"),
    ],
)
def test_the_fit_refuses_bad_input_in_one_line(tmp_path, capsys, args, message):
    assert fit_world.main([*args, "--out", str(tmp_path / "fit")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0]
    assert not (tmp_path / "fit").exists()
