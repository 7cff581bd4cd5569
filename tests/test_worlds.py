"""Named worlds (sim/worlds.py, issue 21): the registry, the authors' protocol as a plan, their
grasp sampler, and ``--world`` through datagen, trial and the dm_env environment."""

from __future__ import annotations

import dataclasses
import json
import math

import h5py
import numpy as np
import pytest

from bayesgrasp.cli import main
from bayesgrasp.core.errors import InputError, UnknownNameError
from bayesgrasp.datagen.config import DatagenConfig
from bayesgrasp.datagen.sampling import angle_of, sample_authors_grasps
from bayesgrasp.sim import Cell, Grasp
from bayesgrasp.sim.objects.registry import get_object
from bayesgrasp.sim.protocol import ProtocolConfig
from bayesgrasp.sim.trajectory import trapezoid
from bayesgrasp.sim.worlds import WORLD_NAMES, get_world


def test_every_world_builds_and_names_itself():
    assert set(WORLD_NAMES) >= {"text", "paper", "harsh"}
    for name in WORLD_NAMES:
        w = get_world(name)
        assert w.name == name and w.summary
        json.dumps(w.to_dict())
    assert get_world("text").cell == get_world("text").cell.__class__()  # today's cell, unchanged
    assert get_world("paper").cell.protocol == ProtocolConfig.authors()
    assert get_world("harsh").cell.gripper.pad_friction_scale == 0.7
    with pytest.raises(UnknownNameError, match="valid worlds: text, paper, harsh"):
        get_world("mars")


@pytest.mark.parametrize(
    ("length", "accel", "speed"), [(0.276, 3.0, 1.8), (1.5, 5.0, 3.0), (2.0, 1.0, 0.5), (0.262, 0.3, 0.3)]
)
def test_the_trapezoid_is_the_controllers_profile(length, accel, speed):
    dt = 0.004
    s, ds, total = trapezoid(length, accel, speed, dt)
    pos, vel = s * length, ds * length
    t_acc = min(speed / accel, math.sqrt(length / accel))
    expected = 2 * t_acc + max(0.0, length - accel * t_acc * t_acc) / speed
    assert expected <= total < expected + dt + 1e-12
    assert pos[-1] == pytest.approx(length) and np.all(np.diff(pos) > 0)
    assert vel.max() <= speed + 1e-12 and vel.max() == pytest.approx(min(speed, accel * t_acc), rel=0.02)
    acc = np.diff(np.concatenate([[0.0], vel])) / dt
    assert np.abs(acc).max() <= accel * 1.001  # never above the commanded acceleration
    assert np.allclose(np.cumsum(vel) * dt, pos, atol=accel * dt * dt + 1e-9 + 2 * speed * dt)


@pytest.fixture(scope="module")
def paper_cell():
    return Cell([get_object("metal_bar")], get_world("paper").cell)


def test_the_paper_plan_follows_the_authors_code(paper_cell):
    scene = paper_cell.new_scene(0, np.array([[0.5, 0.0, 0.0]]))
    plan, _ = paper_cell.plan(scene, Grasp(199.5, 149.5, 0.0))
    names = [s.name for s in plan.segments]
    assert names[-4:] == ["ee_move_1", "ee_move_2", "shake_1", "shake_2"]
    for s in plan.segments[-4:]:
        assert s.settle_min == s.settle_max == 0 and s.read == s.name  # read on arrival
    dt = plan.dt_s
    kin = paper_cell.kinematics
    # the strokes: vertical, 200 mm up then 276 mm down and up, at most 3 m/s^2 and 1.8 m/s
    ee1 = plan.segment("ee_move_1")
    tcp = np.array([kin.fk(q)[0] for q in ee1.q[: ee1.n_motion]])
    z0 = kin.fk(plan.segment("hold").q[-1])[0][2]
    assert tcp[-1, 2] - z0 == pytest.approx(0.20, abs=1e-6)
    v = np.diff(tcp[:, 2]) / dt
    assert v.max() <= 1.8 and np.abs(np.diff(v) / dt).max() < 3.0 * 1.05
    ee2 = plan.segment("ee_move_2")
    z = np.array([kin.fk(q)[0][2] for q in ee2.q[: ee2.n_motion]])
    assert z.min() == pytest.approx(tcp[-1, 2] - 0.276, abs=1e-6) and z[-1] == pytest.approx(tcp[-1, 2], abs=1e-6)
    # the swings: wrist 2 to +40 deg, then -46 and back, at most 3 rad/s
    w0 = plan.segment("ee_move_2").q[-1][4]
    s1, s2 = plan.segment("shake_1"), plan.segment("shake_2")
    assert math.degrees(s1.q[s1.n_motion - 1][4] - w0) == pytest.approx(40.0, abs=1e-6)
    w = s2.q[: s2.n_motion, 4]
    assert math.degrees(w.min() - w0) == pytest.approx(-46.0, abs=1e-6)
    assert np.abs(s2.qd[:, 4]).max() <= 3.0 + 1e-9


@pytest.mark.parametrize("angle_deg", [0.0, 35.0, 90.0, 150.0])
def test_the_swings_meet_the_finger_line_as_from_the_authors_start_configuration(paper_cell, angle_deg):
    """Their wrist 3 sits at 11 deg when the swings start, so the wrist-2 axis is 11 deg from the
    finger line whatever the grasp's yaw; the lift turns the tool to it (wrist 3 alone: the TCP
    keeps to the lift's straight line), the swings start at that angle (mod 180 deg)."""
    from bayesgrasp.sim.protocol import swing_angle_rad

    scene = paper_cell.new_scene(0, np.array([[0.47, -0.05, 0.3]]))
    kin = paper_cell.kinematics
    grasp = Grasp(199.5, 149.5, angle_deg)
    plan, _ = paper_cell.plan(scene, grasp)
    q_swing = plan.segment("ee_move_2").q[-1]  # the swings start where the strokes end
    angle = math.degrees(swing_angle_rad(kin, q_swing, kin.fk(q_swing)[1], "wrist_2"))
    assert (angle - 11.0 + 90.0) % 180.0 - 90.0 == pytest.approx(0.0, abs=1e-6)
    # without the start configuration the swings start at the grasp's yaw: the angle follows it
    untouched = dataclasses.replace(
        paper_cell.config, protocol=dataclasses.replace(paper_cell.config.protocol, swing_start_deg=None)
    )
    old_cell = Cell([get_object("metal_bar")], untouched)
    old_plan, _ = old_cell.plan(old_cell.new_scene(0, np.array([[0.47, -0.05, 0.3]])), grasp)
    lift, old_lift = plan.segment("lift"), old_plan.segment("lift")
    n = lift.n_motion
    assert n == old_lift.n_motion  # the turn takes no time of its own
    assert np.allclose(lift.q[:n, :5], old_lift.q[:n, :5], atol=1e-9)  # wrist 3 alone turns
    tcp = np.array([kin.fk(q)[0] for q in lift.q[:n]])
    old_tcp = np.array([kin.fk(q)[0] for q in old_lift.q[:n]])
    assert np.abs(tcp - old_tcp).max() < 1e-9
    assert np.abs(lift.qd[:n, 5]).max() < math.pi  # under wrist 3's 180 deg/s
    q_old = old_plan.segment("ee_move_2").q[-1]
    old_angle = math.degrees(swing_angle_rad(kin, q_old, kin.fk(q_old)[1], "wrist_2"))
    turn = (old_angle - angle + 90.0) % 180.0 - 90.0
    assert math.degrees(lift.q[n - 1, 5] - old_lift.q[n - 1, 5]) == pytest.approx(-turn, abs=1e-6)


def test_the_paper_world_runs_each_known_object(paper_cell):
    from bayesgrasp.core.metric import score_tactile

    for name in ("flashlight", "metal_bar", "screw", "tennis_container", "yogurt"):
        cell = paper_cell if name == "metal_bar" else Cell([get_object(name)], get_world("paper").cell)
        scene = cell.new_scene(1, np.array([[0.5, 0.0, 0.0]]))
        rec = cell.run_trial(scene, Grasp(199.5, 149.5, 0.0), seed=2)
        assert rec.valid, (name, rec.invalid_reason)
        assert rec.truth.lifted and score_tactile(rec.tactile_counts).score > 0.5, name


def test_the_authors_sampler_takes_the_local_axis():
    mask = np.zeros((300, 400), dtype=np.uint8)
    mask[100:110, 100:300] = 1  # a horizontal bar (long along u) ...
    mask[110:250, 290:300] = 1  # ... with a vertical arm at its right end (long along v)
    g = sample_authors_grasps(mask, 1, 400, np.random.default_rng(0), 40.0, 400, 300)
    assert g.dtype == np.float32 and g.shape == (400, 3)
    assert np.all(mask[g[:, 1].astype(int), g[:, 0].astype(int)] == 1)  # a pixel of the object
    bar = (g[:, 0] < 250) & (g[:, 1] < 110)
    arm = g[:, 1] > 160
    assert bar.sum() > 50 and arm.sum() > 50
    assert np.allclose(g[bar, 2], angle_of(np.array([0.0, 1.0])), atol=1.0)  # fingers across the bar
    assert np.all(np.minimum(g[arm, 2], 180 - g[arm, 2]) < 1.0)  # and across the arm
    with pytest.raises(InputError):
        sample_authors_grasps(mask, 2, 3, np.random.default_rng(0), 40.0, 400, 300)


def test_datagen_and_trial_take_world_and_record_it(tmp_path, capsys):
    out = tmp_path / "p.h5"
    args = ["datagen", "--objects", "screw", "--grasps-per-object", "4", "--world", "paper", "--no-progress"]
    assert main([*args, "--out", str(out)]) == 0
    with h5py.File(out) as f:
        assert f.attrs["world"] == "paper"
        cfg = json.loads(f.attrs["config_json"])
    assert cfg["world"] == "paper" and cfg["sampling"]["scheme"] == "authors"
    assert cfg["cell"]["protocol"]["actions"] == "authors"
    want = DatagenConfig.in_world("paper", objects=("screw",), grasps_per_object=4)
    assert cfg == json.loads(want.to_json())
    capsys.readouterr()
    trial = ["trial", "--object", "screw", "--u", "199.5", "--v", "149.5", "--angle-deg", "0", "--json"]
    assert main([*trial, "--world", "paper"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["world"] == "paper" and doc["config"]["protocol"]["actions"] == "authors"
    with pytest.raises(SystemExit) as exc:  # argparse's choices: one line, exit 2
        main([*trial, "--world", "mars"])
    assert exc.value.code == 2 and "invalid choice: 'mars'" in capsys.readouterr().err


def test_the_dm_env_environment_takes_a_world():
    from bayesgrasp.sim.env import GraspEnv, GraspEnvConfig

    env = GraspEnv(seed=0, world="paper")
    assert env.world == "paper" and env._cell.config.protocol.actions == "authors"
    ts = env.reset()
    v, u = np.nonzero(ts.observation["object_mask"])
    ts = env.step(np.array([u.mean(), v.mean(), 90.0]))
    assert 0.0 <= ts.reward <= 1.0
    with pytest.raises(InputError, match="not both"):
        GraspEnv(GraspEnvConfig(), world="paper")
