"""Forward and inverse kinematics of the arm's TCP.

Inverse kinematics is the UR5's closed form (the standard-DH family of the UR arms has
three parallel axes, joints 2-4, and a spherical-ish wrist offset; K. P. Hawkins, "Analytic
inverse kinematics for the Universal Robots UR-5/UR-10 arms", 2013, the method of
ros-industrial's ``ur_kinematics``), written here in NumPy and vectorised over a batch of
poses: a straight-line move of 500 samples is solved in one call of well under a
few milliseconds (the damped-least-squares solver it replaces took about 45 us a sample,
650 solves per trial). Of the 8 solutions of a pose, the one on a reference configuration's
branch (shoulder, wrist and elbow signs) is returned, each joint wrapped to within pi of the
reference: the planner passes ``Cell.q_home`` (elbow up, wrist down; the branch the
numerical solver started there lands on) or the start of a path, which keeps every path on
one branch. Forward kinematics is MuJoCo's own
(``mj_kinematics`` on the compiled model), which is what the tests check the closed form
against; the transforms from the world to the arm base and from the flange to the TCP are
read from the compiled model once.

``ArmKinematics.ik_dls`` keeps the numerical solver (damped least squares on
``mj_jacSite``) for any TCP offset: the tests use it to show the closed form lands on the
same branch.
"""

from __future__ import annotations

import mujoco
import numpy as np

from bayesgrasp.core import fpmath
from bayesgrasp.core.errors import SimulationError
from bayesgrasp.sim.ur5 import DH_A_M, DH_ALPHA_RAD, DH_D_M, dh_forward

TWO_PI = 2.0 * np.pi
JOINT_RANGE_RAD = TWO_PI  # every arm joint's range is [-2 pi, 2 pi] (sim/ur5.py)
_UNREACHABLE_TOL = 1e-12  # slack on |cos| <= 1 and the shoulder-offset condition


def top_down_rotation(yaw_rad: float) -> np.ndarray:
    """(3, 3) gripper orientation pointing straight down with its x axis at ``yaw_rad``.

    Columns: gripper x = (cos, sin, 0), y = (sin, -cos, 0) (closing direction), z = (0, 0, -1).
    """
    c, s = np.cos(yaw_rad), np.sin(yaw_rad)
    return np.array([[c, s, 0.0], [s, -c, 0.0], [0.0, 0.0, -1.0]])


def rotation_error(target: np.ndarray, current: np.ndarray) -> np.ndarray:
    """(3,) rotation vector [rad] taking ``current`` to ``target`` (both (3, 3)), world frame."""
    qt, qc, qe = np.zeros(4), np.zeros(4), np.zeros(3)
    mujoco.mju_mat2Quat(qt, target.flatten())
    mujoco.mju_mat2Quat(qc, current.flatten())
    mujoco.mju_subQuat(qe, qt, qc)  # in the current frame
    return current @ qe


def _rz(q: np.ndarray) -> np.ndarray:
    """(..., 4, 4) rotations about z by angles q (...)."""
    c, s = np.cos(q), np.sin(q)
    out = np.zeros(q.shape + (4, 4))
    out[..., 0, 0], out[..., 0, 1], out[..., 1, 0], out[..., 1, 1] = c, -s, s, c
    out[..., 2, 2] = out[..., 3, 3] = 1.0
    return out


def _dh_fixed(i: int) -> np.ndarray:
    """(4, 4) Tz(d_i) Tx(a_i) Rx(alpha_i): the constant part of DH link i (0-based)."""
    ca, sa = np.cos(DH_ALPHA_RAD[i]), np.sin(DH_ALPHA_RAD[i])
    return np.array([[1.0, 0.0, 0.0, DH_A_M[i]], [0.0, ca, -sa, 0.0], [0.0, sa, ca, DH_D_M[i]], [0.0, 0.0, 0.0, 1.0]])


def _inv(t: np.ndarray) -> np.ndarray:
    """Inverse of rigid transforms (..., 4, 4)."""
    out = np.zeros_like(t)
    rt = np.swapaxes(t[..., :3, :3], -1, -2)
    out[..., :3, :3] = rt
    out[..., :3, 3] = -np.einsum("...ij,...j->...i", rt, t[..., :3, 3])
    out[..., 3, 3] = 1.0
    return out


_F_INV = [_inv(_dh_fixed(i)) for i in range(6)]


def ur5_ik_all(t06: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """All 8 closed-form solutions of flange poses in the arm's base frame.

    t06: (n, 4, 4) poses of DH frame 6. Returns q (n, 8, 6) [rad] and ok (n, 8) bool (False
    where that branch does not reach the pose; its q is then NaN). Branch index
    ``4 * shoulder + 2 * wrist + elbow``: shoulder picks q1 (+/- the shoulder-offset angle),
    wrist the sign of q5, elbow the sign of q3. At the wrist singularity (sin q5 = 0) q6 is
    not determined and is set to 0. Vectorised over poses and branches (one pass of numpy).
    """
    t06 = np.asarray(t06, dtype=float).reshape(-1, 4, 4)
    n = len(t06)
    d4, d6 = DH_D_M[3], DH_D_M[5]  # d1 enters through T01
    a2, a3 = DH_A_M[1], DH_A_M[2]
    p6, x6, y6, z6 = t06[:, :3, 3], t06[:, :3, 0], t06[:, :3, 1], t06[:, :3, 2]
    p5 = p6 - d6 * z6  # origin of frame 5: the flange sits d6 along its own z axis
    r = np.hypot(p5[:, 0], p5[:, 1])
    phi = fpmath.arctan2(p5[:, 1], p5[:, 0])
    # joint 1: frames 1-4 share the direction z1 = (sin q1, -cos q1, 0), and p5 . z1 = d4
    asn = fpmath.arcsin(np.clip(d4 / np.maximum(r, 1e-300), -1.0, 1.0))
    reach1 = r >= abs(d4) * (1 - _UNREACHABLE_TOL)
    q1 = np.stack([phi + asn, phi + np.pi - asn], axis=1)  # (n, 2)
    s1, c1 = np.sin(q1), np.cos(q1)
    # joint 5: z1 seen in frame 6 is (c6 s5, -s6 s5, c5), and p6 . z1 = d4 + d6 c5
    c5 = ((p6[:, None, 0] * s1 - p6[:, None, 1] * c1) - d4) / d6  # (n, 2)
    reach5 = np.abs(c5) <= 1 + _UNREACHABLE_TOL
    a5 = fpmath.arccos(np.clip(c5, -1.0, 1.0))
    q5 = np.stack([a5, -a5], axis=2)  # (n, 2 shoulder, 2 wrist)
    vx = x6[:, None, 0] * s1 - x6[:, None, 1] * c1
    vy = y6[:, None, 0] * s1 - y6[:, None, 1] * c1
    s5 = np.sin(q5)
    singular = np.abs(s5) < 1e-10
    safe = np.where(singular, 1.0, s5)
    q6 = np.where(singular, 0.0, fpmath.arctan2(-vy[:, :, None] / safe, vx[:, :, None] / safe))
    # frame 4 in frame 1: T14 = T01^-1 T06 T56^-1 T45^-1
    t10 = _F_INV[0] @ _rz(-q1)  # (n, 2, 4, 4)
    t65 = _F_INV[5] @ _rz(-q6)  # (n, 2, 2, 4, 4)
    t54 = _F_INV[4] @ _rz(-q5)
    t14 = (t10 @ t06[:, None])[:, :, None] @ t65 @ t54  # (n, 2, 2, 4, 4)
    px, py = t14[..., 0, 3], t14[..., 1, 3]
    c3 = (px**2 + py**2 - a2**2 - a3**2) / (2 * a2 * a3)
    reach3 = np.abs(c3) <= 1 + _UNREACHABLE_TOL
    a3ang = fpmath.arccos(np.clip(c3, -1.0, 1.0))
    q3 = np.stack([a3ang, -a3ang], axis=3)  # (n, 2, 2, 2 elbow)
    q234 = fpmath.arctan2(t14[..., 1, 0], t14[..., 0, 0])[..., None]
    q2 = fpmath.arctan2(py, px)[..., None] - fpmath.arctan2(a3 * np.sin(q3), a2 + a3 * np.cos(q3))
    q4 = q234 - q2 - q3
    shape = (n, 2, 2, 2)
    q = np.stack(
        [
            np.broadcast_to(q1[:, :, None, None], shape),
            q2,
            q3,
            q4,
            np.broadcast_to(q5[..., None], shape),
            np.broadcast_to(q6[..., None], shape),
        ],
        axis=-1,
    ).reshape(n, 8, 6)
    ok = (reach1[:, None, None, None] & reach5[:, :, None, None] & reach3[..., None]).repeat(2, axis=3).reshape(n, 8)
    ok = np.broadcast_to(ok, (n, 8)).copy()
    q = np.where(ok[..., None], q, np.nan)
    return q, ok


def wrap_to(q: np.ndarray, ref: np.ndarray) -> np.ndarray:
    """q wrapped joint by joint into [ref - pi, ref + pi) (same shapes, broadcast)."""
    return ref + np.mod(q - ref + np.pi, TWO_PI) - np.pi


def branch_index(q_all: np.ndarray, ref: np.ndarray) -> np.ndarray:
    """(n,) index of the branch of configurations ``ref`` (n, 6) among solutions q_all (n, 8, 6).

    Elbow and wrist: the signs of the reference's q3 and q5 (each wrapped into (-pi, pi]);
    shoulder: the one of the two q1 solutions nearer the reference's q1 (they are pi - 2
    asin(d4 / r) apart, over 2.5 rad anywhere in the workspace). No forward kinematics of
    the reference is needed, and a path of small steps keeps its branch.
    """
    elbow = (wrap_to(ref[:, 2], 0.0) < 0).astype(int)
    wrist = (wrap_to(ref[:, 4], 0.0) < 0).astype(int)
    # (n, 2): the two shoulder solutions, from any branch of each that reaches (NaN if none)
    q1 = np.stack([np.fmax.reduce(q_all[:, :4, 0], axis=1), np.fmax.reduce(q_all[:, 4:, 0], axis=1)], axis=1)
    d = np.abs(wrap_to(q1, ref[:, :1]) - ref[:, :1])
    shoulder = np.argmin(np.where(np.isnan(d), np.inf, d), axis=1)
    return 4 * shoulder + 2 * wrist + elbow


class ArmKinematics:
    """Forward (MuJoCo) and inverse (closed-form) kinematics of the TCP site.

    arm_qpos_adr (6,): addresses of the arm joints in qpos; the other joints stay at the
    model's reference configuration (they do not move the TCP). The base pose (world to DH
    frame 0) and the tool transform (DH frame 6 to the TCP site) are read from the model;
    ``joint_ids`` (6,) are the arm joints' ids in it.
    """

    def __init__(self, model: mujoco.MjModel, arm_qpos_adr: np.ndarray, arm_dof_adr: np.ndarray, tcp_site: int):
        self.model = model
        self.data = mujoco.MjData(model)
        self.qadr = np.asarray(arm_qpos_adr)
        self.dadr = np.asarray(arm_dof_adr)
        self.site = tcp_site
        self._jacp = np.zeros((3, model.nv))
        self._jacr = np.zeros((3, model.nv))
        # base: the body of the first arm joint, at q = 0 (its frame is DH frame 0 turned by q1)
        self.joint_ids = np.array([int(np.nonzero(model.jnt_qposadr == a)[0][0]) for a in self.qadr])
        base_body = int(model.jnt_bodyid[self.joint_ids[0]])
        p, r = self.fk(np.zeros(6))
        self.base = np.eye(4)
        self.base[:3, :3] = self.data.xmat[base_body].reshape(3, 3)
        self.base[:3, 3] = self.data.xpos[base_body]
        tcp = np.eye(4)
        tcp[:3, :3], tcp[:3, 3] = r, p
        self.tool = _inv(dh_forward(np.zeros(6))) @ _inv(self.base) @ tcp  # flange -> TCP
        self._base_inv = _inv(self.base)
        self._tool_inv = _inv(self.tool)

    def fk(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """TCP position (3,) [m] and orientation (3, 3) for arm joints q (6,) [rad] (MuJoCo)."""
        self.data.qpos[self.qadr] = q
        mujoco.mj_kinematics(self.model, self.data)
        return self.data.site_xpos[self.site].copy(), self.data.site_xmat[self.site].reshape(3, 3).copy()

    def joint_axis(self, q: np.ndarray, joint: int) -> np.ndarray:
        """(3,) unit axis in the world of arm joint ``joint`` (0-based: 4 is wrist 2) at arm
        joints ``q`` (6,) [rad] (MuJoCo)."""
        self.fk(q)
        return self.data.xaxis[self.joint_ids[joint]].copy()

    def ik_all(self, pos: np.ndarray, rot: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """All 8 solutions for TCP poses: pos (n, 3) [m], rot (n, 3, 3) or (3, 3).

        Returns q (n, 8, 6) [rad] and ok (n, 8); see ``ur5_ik_all``.
        """
        pos = np.asarray(pos, dtype=float).reshape(-1, 3)
        rot = np.broadcast_to(np.asarray(rot, dtype=float), (len(pos), 3, 3))
        t = np.zeros((len(pos), 4, 4))
        t[:, :3, :3], t[:, :3, 3], t[:, 3, 3] = rot, pos, 1.0
        return ur5_ik_all(self._base_inv @ t @ self._tool_inv)

    def ik_batch(self, pos: np.ndarray, rot: np.ndarray, q_ref: np.ndarray) -> np.ndarray:
        """Joint angles (n, 6) [rad] for TCP poses pos (n, 3) [m], rot (n, 3, 3) or (3, 3).

        The solution on the branch of ``q_ref`` (6,) or (n, 6) (``branch_index``: same
        shoulder, elbow and wrist; a smooth path stays on it), each joint wrapped to within
        pi of ``q_ref``. Raises SimulationError when a pose is out of that branch's reach or
        leaves the joint range.
        """
        pos = np.asarray(pos, dtype=float).reshape(-1, 3)
        ref = np.broadcast_to(np.asarray(q_ref, dtype=float), (len(pos), 6))
        q_all, ok = self.ik_all(pos, rot)
        rows = np.arange(len(pos))
        k = branch_index(q_all, ref)
        bad = ~ok[rows, k]
        if bad.any():
            i = int(np.argmax(bad))
            raise SimulationError(
                f"inverse kinematics: the TCP pose {np.round(pos[i], 4).tolist()} m is out of the arm's reach"
            )
        q = wrap_to(q_all[rows, k], ref)
        if np.any(np.abs(q) > JOINT_RANGE_RAD):
            i = int(np.argmax(np.any(np.abs(q) > JOINT_RANGE_RAD, axis=1)))
            raise SimulationError(
                f"inverse kinematics: the TCP pose {np.round(pos[i], 4).tolist()} m needs joint angles "
                f"{np.round(q[i], 3).tolist()} rad, outside the joints' +-2 pi range"
            )
        return q

    def ik_vertical(
        self, pos: np.ndarray, rot: np.ndarray, q_ref: np.ndarray, q_first: np.ndarray | None = None
    ) -> np.ndarray:
        """``ik_batch`` for poses that differ only in height: pos (n, 3) with one x, y and one
        rotation (3, 3) (the protocol's vertical lines). Solves the first pose in full; along
        a vertical line only the planar joints 2-4 change (with the flange pointing down the
        world z axis is frame 1's y axis, so frame 4's origin in frame 1 moves along y by the
        height change and its orientation stays), which are solved in closed form for all
        heights at once. Same solutions as ``ik_batch`` (tests: 1e-12). q_first: the solution
        at pos[0] when the caller has it (then no full solve at all)."""
        pos = np.asarray(pos, dtype=float).reshape(-1, 3)
        q0 = self.ik_batch(pos[:1], rot, q_ref)[0] if q_first is None else np.asarray(q_first, dtype=float)
        if len(pos) == 1:
            return q0[None]
        a2, a3 = DH_A_M[1], DH_A_M[2]
        # frame 4's origin in frame 1 at the first pose, from the planar chain of joints 2, 3
        px = a2 * np.cos(q0[1]) + a3 * np.cos(q0[1] + q0[2])
        py = a2 * np.sin(q0[1]) + a3 * np.sin(q0[1] + q0[2])
        q234 = q0[1] + q0[2] + q0[3]
        py = py + (pos[:, 2] - pos[0, 2]) * self._vertical_sign()
        c3 = (px**2 + py**2 - a2**2 - a3**2) / (2 * a2 * a3)
        if np.any(np.abs(c3) > 1 + _UNREACHABLE_TOL):
            i = int(np.argmax(np.abs(c3) > 1 + _UNREACHABLE_TOL))
            raise SimulationError(
                f"inverse kinematics: the TCP pose {np.round(pos[i], 4).tolist()} m is out of the arm's reach"
            )
        q3 = np.sign(np.sin(q0[2]) or 1.0) * fpmath.arccos(np.clip(c3, -1.0, 1.0))
        q2 = fpmath.arctan2(py, px) - fpmath.arctan2(a3 * np.sin(q3), a2 + a3 * np.cos(q3))
        q = np.repeat(q0[None], len(pos), axis=0)
        q[:, 1], q[:, 2], q[:, 3] = q2, q3, q234 - q2 - q3
        q[:, 1:4] = wrap_to(q[:, 1:4], q0[1:4])
        return q

    def _vertical_sign(self) -> float:
        """+1 when the world z axis is frame 1's y axis (a base standing upright)."""
        return float(np.sign(self.base[2, 2]) or 1.0)

    def ik(self, pos: np.ndarray, rot: np.ndarray, q_init: np.ndarray) -> np.ndarray:
        """Joint angles (6,) [rad] placing the TCP at ``pos`` (3,) [m] with orientation ``rot``,
        on the branch of ``q_init`` (closed form; SimulationError when out of reach)."""
        return self.ik_batch(np.asarray(pos, dtype=float)[None], rot, q_init)[0]

    def ik_dls(
        self,
        pos: np.ndarray,
        rot: np.ndarray,
        q_init: np.ndarray,
        tol_m: float = 1e-6,
        max_iter: int = 200,
        damping: float = 1e-3,
    ) -> np.ndarray:
        """Numerical IK: damped least squares on ``mj_jacSite`` from ``q_init`` (stays on its
        branch); SimulationError when the pose is not reached to ``tol_m`` / 1e-4 rad."""
        q = np.array(q_init, dtype=float)
        for _ in range(max_iter):
            p, r = self.fk(q)
            err = np.concatenate([pos - p, rotation_error(rot, r)])
            if np.linalg.norm(err[:3]) < tol_m and np.linalg.norm(err[3:]) < 1e-4:
                return q
            mujoco.mj_comPos(self.model, self.data)
            mujoco.mj_jacSite(self.model, self.data, self._jacp, self._jacr, self.site)
            jac = np.vstack([self._jacp[:, self.dadr], self._jacr[:, self.dadr]])
            dq = jac.T @ np.linalg.solve(jac @ jac.T + damping**2 * np.eye(6), err)
            step = np.linalg.norm(dq)
            if step > 0.3:  # trust region: keep to the branch
                dq *= 0.3 / step
            q = q + dq
        raise SimulationError(
            f"inverse kinematics did not reach the TCP pose {np.round(pos, 4).tolist()} m "
            f"(residual {np.linalg.norm(err[:3]) * 1e3:.2f} mm); it may be out of the arm's reach"
        )
