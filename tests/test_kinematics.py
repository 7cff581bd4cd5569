"""The UR5's closed-form inverse kinematics against MuJoCo's forward kinematics, and the
straight-line moves built on it."""

from __future__ import annotations

import numpy as np
import pytest

from bayesgrasp.core.errors import SimulationError
from bayesgrasp.sim import Cell
from bayesgrasp.sim.kinematics import top_down_rotation, wrap_to
from bayesgrasp.sim.objects.registry import get_object
from bayesgrasp.sim.trajectory import cartesian_line
from bayesgrasp.sim.ur5 import dh_forward


@pytest.fixture(scope="module")
def cell():
    return Cell([get_object("box")])


def test_every_branch_reaches_the_pose_mujoco_gives(cell):
    """300 random configurations: all their reachable solutions put the TCP where MuJoCo's
    own kinematics put it, to 1e-9 m and 1e-9 in the rotation matrix."""
    kin = cell.kinematics
    rng = np.random.default_rng(0)
    n_solutions = 0
    for _ in range(300):
        q = rng.uniform(-np.pi, np.pi, 6)
        p, r = kin.fk(q)
        q_all, ok = kin.ik_all(p[None], r)
        assert ok[0].sum() >= 2  # at least the configuration's own branch and its wrist flip
        for k in np.nonzero(ok[0])[0]:
            p2, r2 = kin.fk(q_all[0, k])
            np.testing.assert_allclose(p2, p, atol=1e-9)
            np.testing.assert_allclose(r2, r, atol=1e-9)
            n_solutions += 1
    assert n_solutions > 1500  # most random poses have all 8 solutions


def test_the_reference_branch_returns_the_configuration_itself(cell):
    """Away from the singularities (where two branches meet) the solution on the branch of a
    slightly perturbed configuration is that configuration."""
    kin = cell.kinematics
    rng = np.random.default_rng(1)
    keep = []
    for q in rng.uniform(-np.pi, np.pi, (400, 6)):
        p, r = kin.fk(q)
        q_all, ok = kin.ik_all(p[None], r)
        d = np.sort(np.where(ok[0], np.linalg.norm(np.nan_to_num(wrap_to(q_all[0], q) - q), axis=1), np.inf))
        if d[0] < 1e-9 and d[1] > 0.3 and abs(np.sin(q[4])) > 0.2 and abs(np.sin(q[2])) > 0.2:
            keep.append(q)
    q = np.array(keep)
    assert len(q) > 150
    poses = [kin.fk(qi) for qi in q]
    pos = np.stack([p for p, _ in poses])
    rot = np.stack([r for _, r in poses])
    got = kin.ik_batch(pos, rot, q + rng.normal(0, 0.01, q.shape))
    np.testing.assert_allclose(got, q, atol=1e-9)


def test_tool_transform_is_the_tcp_offset_along_tool_z(cell):
    t = cell.kinematics.tool
    np.testing.assert_allclose(t[:3, :3], np.eye(3), atol=1e-12)
    np.testing.assert_allclose(t[:3, 3], [0, 0, cell.config.gripper.tcp_offset_m], atol=1e-12)
    np.testing.assert_allclose(cell.kinematics.base, np.eye(4), atol=1e-12)
    q = np.array([0.3, -1.2, 1.4, -1.7, -1.5, 0.4])
    p, _ = cell.kinematics.fk(q)
    np.testing.assert_allclose((dh_forward(q) @ t)[:3, 3], p, atol=1e-12)


def test_home_and_grasp_poses_keep_the_branch_the_numerical_solver_finds(cell):
    """The damped-least-squares solver started at the nominal home, and from there at grasp
    poses over the workspace, lands on the branch the closed form picks (same shoulder,
    elbow and wrist; angles equal modulo 2 pi)."""
    kin = cell.kinematics
    guess = np.array([np.pi, -1.57, 1.57, -1.57, -1.57, 0.0])
    rot = top_down_rotation(0.0)
    home = np.array(cell.config.protocol.home_tcp_m)
    np.testing.assert_allclose(kin.ik(home, rot, guess), kin.ik_dls(home, rot, guess), atol=1e-6)
    rng = np.random.default_rng(2)
    for _ in range(20):
        pos = np.array([rng.uniform(0.35, 0.65), rng.uniform(-0.2, 0.2), rng.uniform(0.02, 0.3)])
        r = top_down_rotation(rng.uniform(-np.pi / 2, np.pi / 2))
        closed, dls = kin.ik(pos, r, cell.q_home), kin.ik_dls(pos, r, cell.q_home)
        np.testing.assert_allclose(wrap_to(closed, dls), dls, atol=1e-5)  # DLS stops at 1e-6 m


def test_straight_line_stays_on_the_line_and_within_the_speed_limit(cell):
    kin = cell.kinematics
    rot = top_down_rotation(0.7)
    p0, p1 = np.array([0.5, 0.05, 0.06]), np.array([0.5, 0.05, 0.16])
    q0 = kin.ik(p0, rot, cell.q_home)
    q, qd = cartesian_line(kin, q0, p0, p1, rot, 0.6, 0.004)
    d = p1 - p0
    for qi in q:
        p, r = kin.fk(qi)
        off = (p - p0) - np.dot(p - p0, d) / np.dot(d, d) * d
        assert np.linalg.norm(off) < 1e-9  # on the line
        np.testing.assert_allclose(r, rot, atol=1e-9)
    np.testing.assert_allclose(kin.fk(q[-1])[0], p1, atol=1e-9)
    assert np.max(np.abs(np.diff(q, axis=0))) < 0.01  # one branch all along
    assert np.max(np.abs(qd)) < np.deg2rad(180)


def test_unreachable_pose_raises(cell):
    with pytest.raises(SimulationError, match="out of the arm's reach"):
        cell.kinematics.ik(np.array([1.5, 0.0, 0.2]), top_down_rotation(0.0), cell.q_home)


def test_wrap_to_reference():
    ref = np.array([3.0, -3.0, 0.0])
    q = np.array([-3.0, 3.0, 2 * np.pi + 0.1])
    w = wrap_to(q, ref)
    assert np.all(np.abs(w - ref) <= np.pi)
    np.testing.assert_allclose(np.mod(w - q, 2 * np.pi) % (2 * np.pi), 0.0, atol=1e-12)


def test_vertical_lines_solve_as_the_general_closed_form(cell):
    kin = cell.kinematics
    rng = np.random.default_rng(4)
    for _ in range(10):
        xy = np.array([rng.uniform(0.35, 0.65), rng.uniform(-0.2, 0.2)])
        z = np.linspace(rng.uniform(0.02, 0.05), rng.uniform(0.2, 0.3), 200)
        pos = np.column_stack([np.repeat(xy[None], len(z), 0), z])
        rot = top_down_rotation(rng.uniform(-np.pi / 2, np.pi / 2))
        np.testing.assert_allclose(
            kin.ik_vertical(pos, rot, cell.q_home), kin.ik_batch(pos, rot, cell.q_home), atol=1e-12
        )
