"""The simulated grasp cell: build it with objects, make scenes, run grasp trials.

Why about 480 lines (issue 26): the cell keeps what composes a trial (placement, planning, the
protocol's timelines with the empty-close stop, records); reading, truth and rendering are modules
of their own (``sim.reading``, ``sim.truth``, ``sim.rendering``).

    from bayesgrasp.sim import Cell, Grasp
    from bayesgrasp.sim.objects import get_object
    cell = Cell([get_object("box")])
    scene = cell.new_scene(seed=0)            # place, settle, take the RGB-D image
    rec = cell.run_trial(scene, Grasp(200, 150, 0), seed=0)
    rec.tactile_counts, rec.truth

Trials of one cell are stepped together with ``mujoco.batch.Batch`` (``run_trials``); a
single trial is a batch of one, and both paths give bit-identical results at any thread
count. The reference trajectory of each trial is planned in advance, segment by segment
(the protocol is open loop, as the paper's is, but each settle ends when that trial's
simulation is at rest: ``bayesgrasp.sim.protocol``), and fed to the batch by the one stepping
loop of ``bayesgrasp.sim.stepper``; at the end of each read segment the simulation is read:
tactile strip, object poses, contacts, stability checks.

What the cell hands to modules of their own (issue 26): reading a simulation
(``bayesgrasp.sim.reading``: ``Reader``, ``SimRead``, ``SimResult``), the truth of a trial
(``bayesgrasp.sim.truth``), rendering (``bayesgrasp.sim.rendering``). This module keeps the cell:
compiling it, scenes, grasp poses and plans, and stepping trials into ``TrialRecord``s."""

from __future__ import annotations

import dataclasses
import json
import os
import time
from dataclasses import dataclass, field

import mujoco
import mujoco.batch
import numpy as np

from bayesgrasp.core.constants import PAD_CHANNELS
from bayesgrasp.core.errors import SimulationError
from bayesgrasp.sim.camera import CameraConfig, image_angle_to_world_yaw, pixel_to_world
from bayesgrasp.sim.gripper import STROKE_M, GripperConfig
from bayesgrasp.sim.kinematics import ArmKinematics, top_down_rotation
from bayesgrasp.sim.objects.model import ObjectModel
from bayesgrasp.sim.opening import finger_opening
from bayesgrasp.sim.placement import sample_placement
from bayesgrasp.sim.protocol import FULL_OPENING, READS, Plan, ProtocolConfig, plan_trial
from bayesgrasp.sim.reading import Reader, SimRead, SimResult, StabilityConfig, batch_warning, pad_channel_rows
from bayesgrasp.sim.record import DROP_NONE, Grasp, Scene, TrialRecord, Truth
from bayesgrasp.sim.rendering import Renderers
from bayesgrasp.sim.scene import CellModel, PhysicsConfig, SceneConfig, build_cell_model
from bayesgrasp.sim.stepper import ProtocolTimeline, RecordingTimeline, RestTest, Timeline, drive
from bayesgrasp.sim.tactile import TactileConfig
from bayesgrasp.sim.truth import grasped_index, trial_truth
from bayesgrasp.sim.ur5 import UR5Config

STATE_SPEC = mujoco.mjtState.mjSTATE_INTEGRATION
FLAT_SPAN_M = 0.003  # height span under a pad footprint below which the surface counts as flat


@dataclass(frozen=True)
class CellConfig:
    """Everything that defines the cell; saved with every output it produces."""

    gripper: GripperConfig = field(default_factory=GripperConfig)
    tactile: TactileConfig = field(default_factory=TactileConfig)
    camera: CameraConfig = field(default_factory=CameraConfig)
    scene: SceneConfig = field(default_factory=SceneConfig)
    physics: PhysicsConfig = field(default_factory=PhysicsConfig)
    ur5: UR5Config = field(default_factory=UR5Config)
    protocol: ProtocolConfig = field(default_factory=ProtocolConfig)
    stability: StabilityConfig = field(default_factory=StabilityConfig)
    settle_s: float = 1.0

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), sort_keys=True)


def _quat_to_mat(q: np.ndarray) -> np.ndarray:
    m = np.zeros(9)
    mujoco.mju_quat2Mat(m, q)
    return m.reshape(3, 3)


MAX_BATCH_TRIALS = 64
"""Most trials ``Cell.run_trials`` steps in one persistent batch: each keeps its own MjData (about
1 MiB resident, 15 MB reserved), so a scene of 1000 grasps runs as 16 batches, not one of 1 GB."""


class Cell:
    """A compiled cell holding ``objects``; see the module docstring."""

    def __init__(self, objects: list[ObjectModel] | tuple[ObjectModel, ...], config: CellConfig = CellConfig()):
        if not objects:
            raise ValueError("a cell needs at least one object")
        self.config = config
        self.cell_model: CellModel = build_cell_model(
            objects, config.gripper, config.tactile, config.camera, config.scene, config.physics, config.ur5
        )
        self.model = self.cell_model.model
        self.index = self.cell_model.index
        self.kinematics = ArmKinematics(
            self.model, self.index.arm_qpos_adr, self.index.arm_dof_adr, self.index.tcp_site
        )
        self.q_home = self.kinematics.ik(
            np.asarray(config.protocol.home_tcp_m),
            top_down_rotation(0.0),
            np.array([np.pi, -1.57, 1.57, -1.57, -1.57, 0.0]),
        )
        self.control_dt_s = config.physics.timestep_s * config.protocol.control_substeps
        self.renderers = Renderers(self.model)
        self._state_data: mujoco.MjData | None = None  # scratch data of start_state
        self._finger_dof = np.array(
            [self.model.joint(f"{side}_finger_slide").dofadr[0] for side in ("left", "right")], dtype=int
        )
        self._finger_joints = np.array(
            [self.model.joint(f"{side}_finger_slide").id for side in ("left", "right")], dtype=int
        )
        self.reader = Reader(self.model, self.index, config.tactile, config.stability)

    # ------------------------------------------------------------------ control
    def _ctrl(self, q: np.ndarray, qd: np.ndarray, grip: np.ndarray) -> np.ndarray:
        """(n, nu) controls from references (n, 6), (n, 6), (n,)."""
        u = np.zeros((len(q), self.model.nu))
        u[:, self.index.arm_pos_act] = q
        u[:, self.index.arm_vel_act] = qd
        u[:, self.index.grip_act] = grip
        return u

    def home_data(self) -> mujoco.MjData:
        """A fresh ``MjData`` with the arm at home and the gripper's controls open."""
        d = mujoco.MjData(self.model)
        d.qpos[self.index.arm_qpos_adr] = self.q_home
        d.ctrl[:] = self._ctrl(
            self.q_home[None], np.zeros((1, 6)), self.config.gripper.grip_targets_m(1, 1.0, closing=False)
        )[0]
        return d

    # ------------------------------------------------------------------ scenes
    def object_names(self) -> tuple[str, ...]:
        return self.index.object_names

    def new_scene(self, seed: int, poses_xyyaw: np.ndarray | None = None) -> Scene:
        """Place every object (seeded, or at ``poses_xyyaw`` (n, 3): x, y [m], yaw [rad]),
        let them settle with the arm at home, and take the global RGB-D image."""
        rng = np.random.default_rng(seed)
        objs = self.cell_model.objects
        if poses_xyyaw is None:
            poses_xyyaw = sample_placement(
                objs, self.config.scene.workspace_center_xy_m, self.config.scene.workspace_size_m, rng
            )
        poses_xyyaw = np.asarray(poses_xyyaw, dtype=float).reshape(len(objs), 3)
        d = self.home_data()
        for k, (obj, (x, y, yaw)) in enumerate(zip(objs, poses_xyyaw)):
            a = self.index.object_qpos_adr[k]
            z = obj.extents_m[2] / 2 + 0.002
            d.qpos[a : a + 3] = [x, y, z]
            d.qpos[a + 3 : a + 7] = [np.cos(yaw / 2), 0, 0, np.sin(yaw / 2)]
        mujoco.mj_forward(self.model, d)
        n_settle = int(round(self.config.settle_s / self.model.opt.timestep))
        mujoco.mj_step(self.model, d, n_settle)
        qv = np.concatenate([d.qvel[a : a + 6] for a in self.index.object_dof_adr])
        if not np.all(np.isfinite(d.qpos)) or np.max(np.abs(qv)) > 0.05:
            raise SimulationError(
                f"scene {seed} did not settle in {self.config.settle_s} s (max object speed "
                f"{np.max(np.abs(qv)):.3f}); the placement may be unstable"
            )
        d.time = 0.0
        state = np.empty(mujoco.mj_stateSize(self.model, STATE_SPEC))
        mujoco.mj_getState(self.model, d, state, STATE_SPEC)
        rgb, depth, mask = self.render_top(d)
        poses = np.array([np.concatenate([d.xpos[b], d.xquat[b]]) for b in self.index.object_bodies])
        return Scene(state, rgb, depth, mask, poses, self.index.object_names, int(seed))

    def render_top(self, d: mujoco.MjData) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """RGB (H, W, 3) uint8, depth (H, W) float32 [m], object mask (H, W) uint8 (``Renderers.top``)."""
        cam = self.config.camera
        return self.renderers.top(d, self.index.camera, cam.height_px, cam.width_px, self.reader.geom_object)

    def render_side(self, d: mujoco.MjData, height: int = 360, width: int = 480) -> np.ndarray:
        """The side camera's RGB view (``Renderers.side``)."""
        return self.renderers.side(d, self.index.side_camera, height, width)

    # ------------------------------------------------------------------ grasps
    def grasp_pose(self, scene: Scene, grasp: Grasp) -> tuple[np.ndarray, float]:
        """TCP target position (3,) [m] and yaw [rad] for a grasp in the scene's image.

        x, y: the pixel deprojected with its depth (median of the 3 x 3 neighbourhood). z:
        ``grasp_height_fraction`` (one half) of the height of the surface seen there, so that the
        pad centre, and the middle of the TakkStrip, comes level with the widest section of a
        lying bottle, tube or bar (docs/design-notes/physics.md), but never lower than leaving the
        fingertips ``fingertip_clearance_m`` above the table, nor so low that a fingertip
        lands on a flat surface under an open finger (read from the depth image over the two
        pad footprints): the arm then stops with the fingertips just above it, as a planner
        working from the depth image would, instead of ramming a finger into the object's
        top (a real UR5 would answer that with a protective stop, MuJoCo's soft contacts
        with centimetres of penetration). A sloped surface under a finger (the shoulder of
        a lying cylinder: heights spanning more than ``FLAT_SPAN_M``) is left alone; there the
        finger slides off and pushes the object aside, as a real one does.
        """
        cam, proto, grip = self.config.camera, self.config.protocol, self.config.gripper
        grasp.validate(cam.width_px, cam.height_px)
        u, v = int(round(grasp.u_px)), int(round(grasp.v_px))
        patch = scene.depth[max(0, v - 1) : v + 2, max(0, u - 1) : u + 2]
        depth = float(np.median(patch))
        p = pixel_to_world(cam, grasp.u_px, grasp.v_px, depth, 0.0)
        half_len = grip.pad_length_m / 2
        z_min = half_len + proto.fingertip_clearance_m
        z = max(proto.grasp_height_fraction * p[2], z_min)
        under = self._highest_under_fingers(scene.depth, grasp)
        z = max(z, under + half_len + proto.fingertip_clearance_m)
        return np.array([p[0], p[1], z]), image_angle_to_world_yaw(grasp.angle_deg)

    def _highest_under_fingers(self, depth: np.ndarray, grasp: Grasp) -> float:
        """Highest flat surface [m above the table] under the two open fingers' pad footprints
        (0 when both footprints see the table or a slope)."""
        cam, grip = self.config.camera, self.config.gripper
        px_per_m = 1.0 / (cam.mm_per_px_at_table * 1e-3)
        a = np.deg2rad(grasp.angle_deg)
        along = np.array([np.cos(a), -np.sin(a)])  # finger line in (u, v)
        across = np.array([np.sin(a), np.cos(a)])
        centre_off = (STROKE_M / 2 + grip.pad_thickness_m / 2) * px_per_m
        h_along = grip.pad_thickness_m / 2 * px_per_m + 1.0
        h_across = grip.pad_width_m / 2 * px_per_m
        s_al = np.linspace(-h_along, h_along, 5)
        s_ac = np.linspace(-h_across, h_across, 9)
        highest = 0.0
        for sign in (-1.0, 1.0):
            c = np.array([grasp.u_px, grasp.v_px]) + sign * centre_off * along
            pts = c + s_al[:, None, None] * along + s_ac[None, :, None] * across
            uu = np.clip(np.round(pts[..., 0]).astype(int), 0, depth.shape[1] - 1)
            vv = np.clip(np.round(pts[..., 1]).astype(int), 0, depth.shape[0] - 1)
            h = cam.height_m - depth[vv, uu].astype(float)
            if float(h.max() - h.min()) <= FLAT_SPAN_M:  # a flat surface under this finger
                highest = max(highest, float(h.max()))
        return highest

    def plan_all(self, scenes, grasps) -> tuple[list[Plan | None], list[np.ndarray], list[str]]:
        """Plans, TCP poses (7,) and failure reasons ('' when planned) of many grasps; a grasp
        that cannot be planned (IK, speed limit) gets plan None, a NaN pose and its reason."""
        plans: list[Plan | None] = []
        poses: list[np.ndarray] = []
        reasons: list[str] = []
        for sc, g in zip(scenes, grasps):
            try:
                plan, pose = self.plan(sc, g)
            except SimulationError as exc:
                plan, pose, reason = None, np.full(7, np.nan), f"planning failed: {exc}"
            else:
                reason = ""
            plans.append(plan)
            poses.append(pose)
            reasons.append(reason)
        return plans, poses, reasons

    def plan(self, scene: Scene, grasp: Grasp) -> tuple[Plan, np.ndarray]:
        """The trial's plan and its TCP pose at the grasp (7,: position, quaternion)."""
        pos, yaw = self.grasp_pose(scene, grasp)
        proto = self.config.protocol
        opening = FULL_OPENING
        if proto.preopen:
            opening = finger_opening(scene.depth, self.config.camera, self.config.gripper, proto, pos, yaw)
        plan = plan_trial(
            self.kinematics, self.q_home, pos, yaw, proto, self.config.gripper, self.control_dt_s, opening=opening
        )
        rot = top_down_rotation(yaw)
        q = np.zeros(4)
        mujoco.mju_mat2Quat(q, rot.flatten())
        return plan, np.concatenate([pos, q])

    # ------------------------------------------------------------------ trials
    def run_trial(self, scene: Scene, grasp: Grasp, seed: int = 0, video=None) -> TrialRecord:
        """Run one grasp trial from ``scene``; ``video``: optional callable(frame) at 30 fps."""
        return self.run_trials([scene], [grasp], [seed], video=video)[0]

    def run_trials(
        self,
        scenes: list[Scene],
        grasps: list[Grasp],
        seeds: list[int],
        nthread: int = 0,
        video=None,
        targets: list[int | None] | None = None,
    ) -> list[TrialRecord]:
        """Run trials together in one ``mujoco.batch.Batch``; one record per grasp.

        scenes[i] is the scene trial i starts from (the same Scene may repeat). Results do
        not depend on how trials are grouped into batches or on ``nthread`` (threads of the
        batch; 0: this machine's CPUs, at most one per trial).

        ``targets``: per trial, the object (0-based) its outcome is about, or None. A trial whose
        fingers close on another object (``sim.truth.grasped_index`` at the close read) is then
        stopped there, its record marked ``off_target`` (what Table I needs: such an attempt
        failed, whatever the shakes would do; the dataset never passes targets, its labels are
        every grasp's own). Trials with None, and every trial without ``targets``, run as before.
        """
        if not (len(scenes) == len(grasps) == len(seeds)):
            raise ValueError("scenes, grasps and seeds must have the same length")
        if targets is not None and len(targets) != len(grasps):
            raise ValueError("targets must have one entry per grasp")
        t_wall = time.perf_counter()
        n = len(grasps)
        plans, poses, reasons = self.plan_all(scenes, grasps)
        ok = [i for i in range(n) if plans[i] is not None]
        records: list[TrialRecord | None] = [None] * n
        for i in range(n):
            if plans[i] is None:
                records[i] = self.invalid_record(grasps[i], poses[i], seeds[i], scenes[i], reasons[i])
        if ok:
            results = []
            for c in range(0, len(ok), MAX_BATCH_TRIALS):  # results do not depend on the grouping
                part = ok[c : c + MAX_BATCH_TRIALS]
                results += self._simulate(
                    [scenes[i] for i in part],
                    [plans[i] for i in part],
                    [seeds[i] for i in part],
                    nthread,
                    video if c == 0 else None,
                    None if targets is None else [targets[i] for i in part],
                )
            wall = (time.perf_counter() - t_wall) / max(1, len(ok))
            for j, i in enumerate(ok):
                records[i] = self.record(grasps[i], poses[i], seeds[i], scenes[i], results[j], wall)
        return records  # type: ignore[return-value]

    def start_state(self, scene: Scene, plan: Plan) -> np.ndarray:
        """The trial's start state (mjSTATE_INTEGRATION): the scene's, with the arm at rest at
        ``plan.q_start`` (home, or set at the pregrasp) and the fingers at ``plan.finger_start_m``."""
        m, ix = self.model, self.index
        if self._state_data is None:
            self._state_data = mujoco.MjData(m)
        d = self._state_data
        mujoco.mj_setState(m, d, scene.state, STATE_SPEC)
        d.qpos[ix.arm_qpos_adr] = plan.q_start
        d.qvel[ix.arm_dof_adr] = 0.0
        d.qpos[ix.finger_qpos_adr] = plan.finger_start_m
        d.qvel[self._finger_dof] = 0.0
        d.ctrl[:] = self._ctrl(plan.q_start[None], np.zeros((1, 6)), np.array([plan.grip_open_m]))[0]
        state = np.empty(mujoco.mj_stateSize(m, STATE_SPEC))
        mujoco.mj_getState(m, d, state, STATE_SPEC)
        return state

    def start_batch(self, scenes, plans, nthread: int) -> mujoco.batch.Batch:
        """A ``mujoco.batch.Batch`` holding each trial's start state (``start_state``), on
        ``nthread`` threads (0: this machine's CPUs, at most one per trial)."""
        n = len(plans)
        threads = nthread if nthread > 0 else max(1, min(n, os.cpu_count() or 1))
        # Persistent: one MjData per trial, which each rollout call continues, instead of one per
        # thread that every call loads the state rows into and out of. The bits are the same (the
        # state rows hold the warm start: tests/test_cell.py) and the trials a little faster (1-6 %
        # in four interleaved runs of 40 trials, docs/design-notes/speed.md); and sleeping bodies
        # keep bookkeeping outside the state, which MuJoCo only allows in a persistent batch.
        batch = mujoco.batch.Batch(self.model, nsim=n, nthread=threads, persistent=True)
        for i, (sc, p) in enumerate(zip(scenes, plans)):
            batch.state[i] = self.start_state(sc, p)
        return batch

    def protocol_timelines(
        self,
        batch: mujoco.batch.Batch,
        scenes,
        plans,
        seeds,
        video=None,
        after_read=None,
        timeline_cls=ProtocolTimeline,
        stop_empty_close: bool = False,
        targets: list[int | None] | None = None,
        off_target: list[str] | None = None,
        **kw,
    ) -> tuple[list[ProtocolTimeline], list[dict[str, SimRead]], list[str]]:
        """One ``ProtocolTimeline`` per trial of ``batch``, reading into the returned dicts of
        reads (by read name) and problems ('' or the first instability seen at a read).
        after_read(i, name, t, data, read): called after each read (at step t) with the forwarded MjData.
        stop_empty_close: end a trial whose fingers closed on nothing at its close read
        (``ProtocolConfig.stop_empty_close``; the trials of ``run_trials``), and, with the
        protocol's ``stop_empty_hand``, one whose hand is empty and scene at rest at a later read.
        targets: per trial, None or the object (0-based) whose grasp it is about: a trial that
        closed on another one stops at its close (``run_trials``), and its entry of the list
        ``off_target`` (given with ``targets``, one '' per trial) is set to that object's name.
        ``timeline_cls`` and ``kw``: a subclass and its extra arguments (Hogan's benchmark)."""
        m = self.model
        rngs = [np.random.default_rng(s) for s in seeds]
        reads: list[dict[str, SimRead]] = [{} for _ in plans]
        problems = [""] * len(plans)
        data = mujoco.MjData(m)
        at_rest = RestTest(m, self.index, self.config.protocol, batch.bind("qpos"))
        # each trial's reads in order, and those it may stop at: the close, and with
        # ``stop_empty_hand`` every later read but its last (after which nothing is left to save)
        read_names = [[s.read for s in p.segments if s.read] for p in plans]
        stoppable = []
        for names in read_names:
            later = names[names.index("close") :] if "close" in names else []
            stoppable.append(set(later[:-1] if self.config.protocol.stop_empty_hand else later[:1]))

        def on_read(i: int, name: str, t: int) -> bool:
            batch.get_data(i, data)
            rd = self.reader.read(data, rngs[i])
            if not problems[i]:
                problems[i] = batch_warning(batch, i, name) or (f"{rd.problem} during {name}" if rd.problem else "")
            reads[i][name] = rd
            if after_read is not None:
                after_read(i, name, t, data, rd)
            if targets is not None and targets[i] is not None and name == "close":
                k = grasped_index(rd)
                if k >= 0 and k != targets[i]:
                    off_target[i] = self.index.object_names[k]
            empty = stop_empty_close and name in stoppable[i]
            if empty:  # the close's test, or the stricter one of a later read
                empty = self._closed_on_nothing(data, rd) if name == "close" else self._hand_empty_at_rest(data, rd)
            if not (empty or (off_target and off_target[i])):
                return False
            names = read_names[i]
            for later in names[names.index(name) + 1 :]:
                reads[i][later] = self.reader.empty_read(rd, rngs[i])
            return True

        def on_frame(t: int) -> None:
            batch.get_data(0, data)
            mujoco.mj_forward(m, data)
            video(self.render_side(data))

        frame_steps = max(1, int(round(1 / 30 / m.opt.timestep))) if video is not None else 0
        tls = [
            timeline_cls(
                i,
                p,
                self.index,
                self.config.protocol.control_substeps,
                at_rest,
                lambda name, t, i=i: on_read(i, name, t),
                on_frame if (video is not None and i == 0) else None,
                frame_steps,
                **kw,
            )
            for i, p in enumerate(plans)
        ]
        return tls, reads, problems

    def drive(self, batch: mujoco.batch.Batch, timelines: list[Timeline], progress=None) -> int:
        """Step ``batch`` through ``timelines`` (``bayesgrasp.sim.stepper.drive``)."""
        return drive(batch, timelines, self.model.nu, progress)

    def open_loop_controls(self, scenes, plans, seeds, nthread: int = 1) -> list[np.ndarray]:
        """The controls (n_i, nu) each trial was fed when run (its settles as measured): replayed
        open loop from ``start_state`` they give the same trajectory without the reads."""
        batch = self.start_batch(scenes, plans, nthread)
        tls, _, _ = self.protocol_timelines(batch, scenes, plans, seeds, timeline_cls=RecordingTimeline)
        self.drive(batch, tls)
        return [tl.recorded() for tl in tls]

    def _closed_on_nothing(self, d: mujoco.MjData, rd: SimRead) -> bool:
        """At the close read: no object touches a pad (the table may: the lift takes the pads off
        it for good) and both fingers are at their closed stop (within 0.5 mm), so nothing can
        come between the pads later."""
        if rd.pad_contact.any():
            return False
        closed = self.model.jnt_range[self._finger_joints, 1] - 5e-4
        return bool(np.all(d.qpos[self.index.finger_qpos_adr] >= closed))

    def _hand_empty_at_rest(self, d: mujoco.MjData, rd: SimRead) -> bool:
        """At a read after the close (``ProtocolConfig.stop_empty_hand``): the fingers closed on
        nothing (``_closed_on_nothing``), no object touches any gripper body, and every object
        moves slower than the protocol's settle thresholds (instantaneous speeds: objects do
        not ring as the grip servo does)."""
        if not self._closed_on_nothing(d, rd):
            return False
        if d.ncon:
            geom = d.contact.geom[: d.ncon]
            body = self.model.geom_bodyid[geom]
            on_gripper = np.isin(body, self.index.gripper_bodies)
            on_object = self.reader.geom_object[geom] >= 0
            if np.any((on_gripper[:, 0] & on_object[:, 1]) | (on_gripper[:, 1] & on_object[:, 0])):
                return False
        proto = self.config.protocol
        dof = self.index.object_dof_adr[:, None] + np.arange(6)[None]
        v = d.qvel[dof]
        lin, ang = (v[:, :3] ** 2).sum(axis=1), (v[:, 3:] ** 2).sum(axis=1)
        return bool(lin.max() < proto.settle_object_m_s**2 and ang.max() < proto.settle_object_rad_s**2)

    def _simulate(self, scenes, plans, seeds, nthread, video, targets=None) -> list[SimResult]:
        batch = self.start_batch(scenes, plans, nthread)
        stop = self.config.protocol.stop_empty_close
        off = [""] * len(plans)
        tls, reads, problems = self.protocol_timelines(
            batch, scenes, plans, seeds, video, stop_empty_close=stop, targets=targets, off_target=off
        )
        self.drive(batch, tls)
        return [
            SimResult(reads[i], problems[i], tls[i].end_step, tls[i].segment_steps, off[i]) for i in range(len(plans))
        ]

    def truth(self, reads: dict[str, SimRead]) -> tuple[Truth, np.ndarray]:
        """The trial's truth and (5, 5) tactile counts from its reads (``sim.truth.trial_truth``)."""
        return trial_truth(reads, self.index.object_names, self.config.protocol)

    def record(self, grasp, pose, seed, scene, res: SimResult, wall) -> TrialRecord:
        """The ``TrialRecord`` of a simulated trial (``res``; ``wall``: its share of the wall time [s])."""
        truth, counts = self.truth(res.reads)
        problem = res.problem
        return TrialRecord(
            pad_channels=pad_channel_rows(res.reads),
            grasp=grasp,
            pose_world=pose,
            tactile_counts=counts,
            truth=truth,
            valid=not problem,
            invalid_reason=problem,
            seed=int(seed),
            scene_seed=scene.seed,
            sim_time_s=res.n_steps * self.model.opt.timestep,
            wall_time_s=wall,
            n_steps=res.n_steps,
            rgb=scene.rgb,
            depth=scene.depth,
            off_target=res.off_target,
        )

    def invalid_record(self, grasp, pose, seed, scene, reason) -> TrialRecord:
        """The record of a trial refused before simulation (``reason``: why; no reads)."""
        nan4 = np.full(4, np.nan)
        truth = Truth(False, "", DROP_NONE, nan4, nan4.copy(), float("nan"), np.zeros(5, bool))
        return TrialRecord(
            pad_channels=np.full((len(READS), len(PAD_CHANNELS)), np.nan, dtype=np.float32),
            grasp=grasp,
            pose_world=pose,
            tactile_counts=np.zeros((5, 5), np.int32),
            truth=truth,
            valid=False,
            invalid_reason=reason,
            seed=int(seed),
            scene_seed=scene.seed,
            sim_time_s=0.0,
            wall_time_s=0.0,
            n_steps=0,
            rgb=scene.rgb,
            depth=scene.depth,
        )
