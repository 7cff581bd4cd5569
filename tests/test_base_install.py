"""What the plain install (``pip install bayesgrasp``, no extras) promises: the simulator on a user
mesh, the dataset factory and reader, the metric and the dm_env environment; a command that needs
an extra says so in one line (issue 23).

These tests run in the full environment like every other, and ``.ci/run`` runs them again in an
environment with the package installed without extras (``.venv-base``, ``BAYESGRASP_BASE_INSTALL=1``),
where the learning stack is absent: a dependency the base install forgets (networkx, which trimesh
imports lazily for user meshes, was one) fails them there.
"""

from __future__ import annotations

import importlib.util
import json
import os

import numpy as np
import pytest
import trimesh

from bayesgrasp.cli import main

BASE_ENV = os.environ.get("BAYESGRASP_BASE_INSTALL") == "1"
pytestmark = pytest.mark.base_install


@pytest.fixture(autouse=True)
def _hull_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("BAYESGRASP_CACHE_DIR", str(tmp_path / "hulls"))


@pytest.fixture
def household_mesh(tmp_path):
    """A user's mesh as such files come: an OBJ of a 60 x 100 mm can with a hole (two faces
    missing, open edges: trimesh's repair closes them, through networkx) and faces in no
    particular order."""
    can = trimesh.creation.cylinder(radius=0.03, height=0.1, sections=32)
    can.update_faces(np.random.default_rng(0).permutation(np.arange(2, len(can.faces))))
    path = tmp_path / "Soup Can.obj"
    can.export(path)
    return path


def test_this_environment_is_the_one_it_claims():
    has_torch = importlib.util.find_spec("torch") is not None
    assert has_torch is not BASE_ENV, "BAYESGRASP_BASE_INSTALL=1 must mean: installed without the learn extra"


def test_a_user_mesh_renders_becomes_a_dataset_and_runs_a_trial(household_mesh, tmp_path, capsys):
    mesh = str(household_mesh)
    png, h5 = tmp_path / "can.png", tmp_path / "can.h5"
    assert main(["objects", "show", "--mesh", mesh, "--mass-g", "250", "--out", str(png)]) == 0
    assert png.stat().st_size > 1000
    args = ["datagen", "--mesh", mesh, "--mass-g", "250", "--grasps-per-object", "3", "--seed", "1", "--out", str(h5)]
    assert main(args) == 0
    capsys.readouterr()
    assert main(["dataset", "info", str(h5)]) == 0
    info = capsys.readouterr().out
    assert "3 grasps" in info and "soup_can" in info
    assert main(["metric", str(h5), "--json"]) == 0
    scored = json.loads(capsys.readouterr().out)
    assert len(scored["results"] if isinstance(scored, dict) else scored) == 3
    trial = ["trial", "--mesh", mesh, "--mass-g", "250", "--u", "199.5", "--v", "149.5", "--angle-deg", "0"]
    assert main([*trial, "--json"]) == 0
    record = json.loads(capsys.readouterr().out)
    assert record["valid"] and record["metric"]["class"] in ("failure", "falling", "slippery", "stable")


def test_the_readmes_dm_env_example_runs():
    from bayesgrasp.sim.env import GraspEnv

    env = GraspEnv(seed=0)
    timestep = env.reset()
    v, u = np.nonzero(timestep.observation["object_mask"])
    timestep = env.step(np.array([u.mean(), v.mean(), 90.0]))
    assert 0.0 <= timestep.reward <= 1.0
    assert timestep.observation["truth_class"] in (0, 1, 2, 3)


@pytest.mark.skipif(
    not BASE_ENV,
    reason="the refusal needs an install without PyTorch; .ci/run checks it in .venv-base (BAYESGRASP_BASE_INSTALL=1)",
)
@pytest.mark.parametrize(
    "argv",
    [
        ["train", "--data", "x.h5", "--model", "scg", "--out", "m"],
        ["eval", "--data", "x.h5", "--out", "m"],
        ["reproduce", "--preset", "tiny", "--out", "r"],
    ],
)
def test_a_command_that_needs_the_learn_extra_says_so_in_one_line(argv, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "pip install 'bayesgrasp[learn]'" in err[0], err
    assert not any(tmp_path.iterdir()), "nothing may be written"
