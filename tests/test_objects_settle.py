"""Every registered object settles on the table in the real cell; placements are seeded and clear.

Physics, not bookkeeping: each object is dropped alone into the full cell (UR5 at home,
gripper, table), settled by ``Cell.new_scene`` and then stepped a further second, during
which it must not sink into the table, creep, turn or rock. The object-building checks
(mass, axial size, widths) are in tests/test_objects.py.
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from objects_fixtures import built_object, hull_cache_dir  # noqa: F401  (pytest fixtures)

from bayesgrasp.sim import Cell, CellConfig
from bayesgrasp.sim.objects import object_names

EXTRA_S = 1.0  # stepped after the scene has settled [s]
MAX_PENETRATION_M = 1e-3  # deepest object-table overlap [m]
MAX_DRIFT_M = 1e-3  # xy motion during the extra second [m]
MAX_TURN_DEG = 1.0  # yaw, and any rotation, during the extra second [deg]
MAX_SPEED_M_S = 1e-3  # body-origin speed at any step of the extra second [m/s]
MAX_SPIN_RAD_S = 1e-2  # angular speed at any step of the extra second (1 mm/s at 100 mm) [rad/s]
MAX_TILT_DEG = 5.0  # settled object z axis from vertical: it rests in its documented pose
STROKE_M = 0.085
WORKSPACE_M = (0.300, 0.400)  # along world x, y: the paper's 400 x 300 mm, long side along y


def _yaw(quat: np.ndarray) -> float:
    w, x, y, z = quat
    return float(np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)))


def _rotation_deg(q0: np.ndarray, q1: np.ndarray) -> float:
    dq = np.zeros(3)
    mujoco.mju_subQuat(dq, q1, q0)
    return float(np.degrees(np.linalg.norm(dq)))


def _data(cell: Cell, scene) -> mujoco.MjData:
    d = mujoco.MjData(cell.model)
    mujoco.mj_setState(cell.model, d, scene.state, mujoco.mjtState.mjSTATE_INTEGRATION)
    mujoco.mj_forward(cell.model, d)
    return d


SEEDS = (0, 1)  # two random placements (yaws) per object

SETTLE_CASES = object_names()


@pytest.mark.parametrize("name", SETTLE_CASES)
def test_settles_on_the_table_without_penetration_drift_or_rocking(name, built_object):
    obj = built_object(name)
    assert obj.min_width_m < STROKE_M, f"{name}: no width under the 85 mm stroke ({obj.extents_m * 1e3} mm)"
    cell = Cell([obj], CellConfig())
    for seed in SEEDS:
        _check_settled(cell, seed, f"{name} (seed {seed})")


def _check_settled(cell: Cell, seed: int, label: str) -> None:
    scene = cell.new_scene(seed)  # raises SimulationError if it is still moving after 1 s
    m, d = cell.model, _data(cell, scene)
    body, dof = cell.index.object_bodies[0], cell.index.object_dof_adr[0]
    table = m.geom("table").id
    own = np.zeros(m.ngeom, dtype=bool)
    own[m.geom_bodyid == body] = True

    tilt = np.degrees(np.arccos(np.clip(d.xmat[body].reshape(3, 3)[2, 2], -1.0, 1.0)))
    assert tilt < MAX_TILT_DEG, f"{label} settled {tilt:.1f} deg away from its resting pose"

    p0, q0 = d.xpos[body].copy(), d.xquat[body].copy()
    steps = int(round(EXTRA_S / m.opt.timestep))
    penetration, speed, spin, touching = 0.0, 0.0, 0.0, 0
    for _ in range(steps):
        mujoco.mj_step(m, d)
        con = d.contact[: d.ncon]
        if d.ncon:
            g = con.geom
            on_table = ((g[:, 0] == table) & own[g[:, 1]]) | ((g[:, 1] == table) & own[g[:, 0]])
            if on_table.any():
                touching += 1
                # dist < 0 is overlap; a contact margin only makes contacts start at dist > 0
                penetration = max(penetration, float(-con.dist[on_table].min()))
        speed = max(speed, float(np.linalg.norm(d.qvel[dof : dof + 3])))
        spin = max(spin, float(np.linalg.norm(d.qvel[dof + 3 : dof + 6])))
    assert touching == steps, f"{label} lost contact with the table in {steps - touching} steps"
    assert penetration <= MAX_PENETRATION_M, f"{label} sinks {penetration * 1e3:.3f} mm into the table"
    drift = float(np.linalg.norm(d.xpos[body][:2] - p0[:2]))
    assert drift < MAX_DRIFT_M, f"{label} drifts {drift * 1e3:.3f} mm in {EXTRA_S:g} s"
    yaw = abs(np.degrees(np.angle(np.exp(1j * (_yaw(d.xquat[body]) - _yaw(q0))))))
    assert yaw < MAX_TURN_DEG, f"{label} turns {yaw:.3f} deg in {EXTRA_S:g} s"
    assert _rotation_deg(q0, d.xquat[body]) < MAX_TURN_DEG, f"{label} rotates in {EXTRA_S:g} s"
    assert speed < MAX_SPEED_M_S, f"{label} moves at up to {speed * 1e3:.3f} mm/s after settling"
    assert spin < MAX_SPIN_RAD_S, f"{label} rocks at up to {spin:.4f} rad/s after settling"


# --------------------------------------------------------------------------- placement
def _footprint(extents: np.ndarray, pos: np.ndarray, quat: np.ndarray) -> np.ndarray:
    """(8, 2) xy of the settled bounding box's corners (the object frame is centred on it)."""
    rot = np.zeros(9)
    mujoco.mju_quat2Mat(rot, quat)
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    corners = (signs * extents / 2) @ rot.reshape(3, 3).T + pos
    return corners[:, :2]


def _separated(a: np.ndarray, b: np.ndarray) -> bool:
    """True if the convex hulls of point sets a, b (n, 2) are disjoint (separating axis)."""
    from scipy.spatial import ConvexHull

    for pts in (a, b):
        hull = pts[ConvexHull(pts).vertices]
        for i in range(len(hull)):
            edge = hull[(i + 1) % len(hull)] - hull[i]
            axis = np.array([-edge[1], edge[0]])
            if (a @ axis).max() < (b @ axis).min() or (b @ axis).max() < (a @ axis).min():
                return True
    return False


@pytest.fixture(scope="module")
def known_cells(built_object):
    """Cells holding the first n of the five known objects, n = 1..5."""
    names = object_names("known")
    assert len(names) == 5
    return {n: Cell([built_object(k) for k in names[:n]], CellConfig()) for n in range(1, 6)}


@pytest.mark.parametrize("n, seeds", [(1, [0]), (2, [0]), (3, [0]), (4, [0]), (5, [0, 1, 2])])
def test_objects_are_placed_apart_inside_the_workspace(known_cells, n, seeds):
    cell = known_cells[n]
    assert cell.config.scene.workspace_size_m == WORKSPACE_M
    cx, cy = cell.config.scene.workspace_center_xy_m
    half = np.array(WORKSPACE_M) / 2
    for seed in seeds:
        scene = cell.new_scene(seed)
        assert scene.object_poses.shape == (n, 7)
        feet = [_footprint(o.extents_m, p[:3], p[3:]) for o, p in zip(cell.cell_model.objects, scene.object_poses)]
        for k, foot in enumerate(feet):
            off = np.abs(foot - (cx, cy))
            assert np.all(off <= half), f"seed {seed}: {cell.index.object_names[k]} leaves the workspace"
            assert 0 < scene.object_poses[k, 2] < 0.1  # on the table
        for i in range(n):
            for j in range(i + 1, n):
                assert _separated(feet[i], feet[j]), f"seed {seed}: objects {i} and {j} overlap"
        d = _data(cell, scene)
        bodies = cell.model.geom_bodyid[d.contact.geom[: d.ncon]]
        objs = set(cell.index.object_bodies.tolist())
        assert not any(a in objs and b in objs for a, b in bodies), f"seed {seed}: objects touch"
        # every object is seen by the camera: the mask holds each label
        assert set(np.unique(scene.object_mask)) == set(range(n + 1))


def test_same_seed_same_scene_other_seed_other_scene(known_cells, built_object):
    cell = known_cells[5]
    a, b = cell.new_scene(7), cell.new_scene(7)
    fresh = Cell([built_object(k) for k in object_names("known")], CellConfig()).new_scene(7)
    for other in (b, fresh):
        assert other.rgb.tobytes() == a.rgb.tobytes()
        assert other.depth.tobytes() == a.depth.tobytes()
        assert other.object_poses.tobytes() == a.object_poses.tobytes()
        assert other.state.tobytes() == a.state.tobytes()
    c = cell.new_scene(8)
    assert np.abs(c.object_poses[:, :2] - a.object_poses[:, :2]).max() > 0.01
    assert c.rgb.tobytes() != a.rgb.tobytes()
