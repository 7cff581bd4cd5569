"""The grasp-and-shake protocol of the paper (Sec. III.A), as a reference trajectory.

Why one module of about 550 lines: it holds the protocol's configuration (every timing and
amplitude, both named schemes and their checks) and the one planner that turns it into segments;
splitting the planner from the scheme it plans would put each half's invariants in the other's
file.

Segments, in order; each is a motion followed by a settle, and the simulation is read at
the end of the segments marked READ:
  pregrasp   ``start="pregrasp"``: the arm is *set* at the pregrasp configuration
             (``approach_height_m`` above the grasp pose) in the trial's start state, the
             gripper set open to ``Opening.width_m``; then a short settle.
             ``start="home"``: joint-space move from home there in ``pregrasp_s``.
  descend    straight down to the grasp pose in ``approach_s`` (a pregrasp raised over
             an object under the open fingers: longer, with the same peak acceleration)
  close      grip force on; the fingers close at the set speed and squeeze;     READ close
  lift       straight up by ``lift_height_m`` in ``lift_s``;                     READ hold_start
  hold       a ``hold_s`` hold (creep is measured over it);                      READ row 0 ("lift")
  ee_move_1  fast end-effector move up by ``ee_move_m`` (world +z);              READ row 1
  ee_move_2  fast end-effector move back down;                                    READ row 2
  shake_1    fast oscillation of joint ``shake_joints[0]``;                       READ row 3
  shake_2    fast oscillation of joint ``shake_joints[1]``;                       READ row 4

Settles end on a measured criterion: from ``settle_min_s`` after the motion on, the
simulation is checked every ``settle_check_s``, and the segment ends at the first check for
which, over the check period just passed, every arm joint turned slower than
``settle_arm_rad_s``, both fingers moved slower than ``settle_finger_m_s`` and every object
moved slower than ``settle_object_m_s`` and turned slower than ``settle_object_rad_s``
(mean speeds: ``bayesgrasp.sim.stepper.RestTest``), or at ``settle_max_s``. With
``settle_min_s == settle_max_s`` the settle is a fixed wait. Each simulation decides for
itself (a batch is not held back by its slowest member, and a trial's result does not
depend on the batch it runs in or on the number of threads). Segment lengths are rounded up
to whole check periods, so that the trials of a batch stay on one grid of events.

Two named configurations (``PROTOCOLS``):

- ``fast`` (the default, ``ProtocolConfig()``): the arm set at the pregrasp 30 mm above the
  grasp, a 0.3 s approach, the gripper pre-opened to the object's width seen in the depth
  image along the finger line plus 6 mm a side (``bayesgrasp.sim.opening``: closing travels
  about 12 mm instead of the 85 mm stroke), measured settles (at most 0.3 s, as long as
  the full protocol's: an object dropped from the gripper lands and comes to rest in it; the
  close at most 0.3 s plus the time to close on the object), a 0.6 s lift and a 0.2 s hold. About
  4.4 s simulated (2200 steps) instead of 11 s.
- ``full`` (``ProtocolConfig.full()``): the timing this project used first: a 2.5 s joint
  move from home, a 100 mm approach in 1 s, the gripper closing from fully open, fixed
  0.3 s settles (0.4 s after the close), lift in 1 s, hold 0.5 s (5474 steps).

The four actions are the same in both, and so are the grasp pose and the reads.

``benchmarks/protocol_agreement.py`` runs both on the same grasps: see
docs/design-notes/speed.md for how far their labels agree, and why no faster protocol
can agree with the full one better than the full one agrees with itself under a nanometre
change of the grasp (chaotic borderline grasps).

The authors' protocol (``ProtocolConfig.authors()``, ``actions="authors"``; the ``paper`` world
of ``sim/worlds.py``), read from their published code (``tactile_prior/tactile_prior.py``,
``ur5.py``): after the close, a ``movel`` lift at 0.3 m/s^2 and 0.3 m/s to a fixed lift pose
(their 262 mm above the grasp height; ours 200 mm, ``ProtocolConfig.authors``), a 2 s wait
(row 0); then ``movel`` strokes at a = 3 m/s^2, v = 1.8 m/s (their ``quick_acc``, ``quick_vel``) on the UR controller's trapezoidal profile: 200 mm up to the
top (row 1), 276 mm down and up again (row 2), down again; then ``movej`` swings of wrist 2 at
a = 5 rad/s^2, v = 3 rad/s to +40 deg from the top-down pose (their -50 deg from -90; row 3),
to -46 deg (their -136) and back to +40 (row 4). Their code reads the strip as soon as the arm
is within its tolerance of the target and sends the next move at once, so these segments have no
settle. Their ``movej`` to a fixed start configuration before the swings is copied in what loads
a grasp: its wrist 3 (11 deg) sets the angle between the wrist-2 axis and the finger line, which
``swing_start_deg`` reproduces by turning the tool during the lift (as their lift to a pose of
fixed orientation does); the rest of that move (to another place of their cell) is not simulated
and the swings start where the last stroke ends. Not copied either: their last swing back to
-136 deg after the last read (it changes no label) and their fixed grasp height (z = 0.1416 m
in their base frame, which the paper's text does not relate to the objects; ours keeps the
contact at half the object's height). Peak speeds: strokes 0.91 m/s (a triangle: 276 mm at 3 m/s^2 never reaches 1.8 m/s),
joints under 160 deg/s; swings 2.74 rad/s (157 deg/s).

The paper does not give amplitudes or speeds; the defaults below are fast but inside the
UR5's limits (every reference is checked against 180 deg/s): the end-effector moves reach
about 0.75 m/s and 7.7 m/s^2, the wrist-1 shake (0.15 rad at 2 Hz) about 110 deg/s and 24
rad/s^2. The moves are vertical: their accelerations add to and subtract from gravity (up
to 1.8 g), which is what loads a grasp far from the centre of mass. Wrist 1 and wrist 2 turn
about two perpendicular horizontal axes in the top-down pose, so whatever the finger line's
yaw the shakes put an angular acceleration about it (the axis a pinched object pivots
about). A wrist-3 shake (about the vertical tool axis) was tried and dropped: the two pads
resist it as a couple, so it tests almost nothing.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from bayesgrasp.core.errors import InputError
from bayesgrasp.sim.gripper import GRIP_TARGET_OVERSHOOT_M, STROKE_M, GripperConfig
from bayesgrasp.sim.kinematics import ArmKinematics, top_down_rotation
from bayesgrasp.sim.trajectory import cartesian_lines, check_speed, joint_move, joint_shake, joint_swing
from bayesgrasp.sim.ur5 import JOINT_NAMES, SPEED_LIMIT_RAD_S

ACTIONS = ("ee_move_1", "ee_move_2", "shake_1", "shake_2")
PHASES = ("pregrasp", "descend", "close", "lift", "hold") + ACTIONS
"""The segments of a plan, in order: the ``lift`` moves the grasp up (read ``hold_start`` at its
end), the ``hold`` keeps it there (read ``lift`` at its end: tactile row 0, the paper's reading
"after the lift"), then the four actions, each read at its end."""
AUTHORS_SWING_START_DEG = (45.0, -110.0, 110.0, -90.0, -90.0, 11.0)
"""``shake_startpoint`` of the authors' ``tactile_prior.py`` [deg]: the configuration their
wrist-2 swings start from (``ProtocolConfig.swing_start_deg``)."""
READS = ("lift",) + ACTIONS  # reads that become tactile rows 0..4 (read names, not segment names)
STARTS = ("pregrasp", "home")
ACTION_SCHEMES = ("text", "authors")


@dataclass(frozen=True)
class ProtocolConfig:
    """Timings [s], distances [m], amplitudes [rad] and settle thresholds of the protocol
    (see the module docstring). The default is the ``fast`` protocol; ``full()`` gives the
    original timing."""

    control_substeps: int = 2
    home_tcp_m: tuple[float, float, float] = (0.22, 0.0, 0.40)
    start: str = "pregrasp"
    pregrasp_s: float = 2.5
    approach_height_m: float = 0.03
    approach_s: float = 0.3
    approach_scaling: float = 0.5
    grasp_height_fraction: float = 0.5
    fingertip_clearance_m: float = 0.004
    preopen: bool = True
    preopen_margin_m: float = 0.006
    close_settle_min_s: float = 0.02
    close_settle_max_s: float = 0.3
    lift_height_m: float = 0.10
    lift_s: float = 0.6
    hold_s: float = 0.2
    settle_min_s: float = 0.0
    settle_max_s: float = 0.3
    settle_check_s: float = 0.02
    settle_arm_rad_s: float = 0.02
    settle_finger_m_s: float = 0.005
    settle_object_m_s: float = 0.01
    settle_object_rad_s: float = 0.1
    ee_move_m: float = 0.12
    ee_move_s: float = 0.30
    shake_joints: tuple[str, str] = ("wrist_1", "wrist_2")
    shake_amplitude_rad: tuple[float, float] = (0.15, 0.08)
    shake_frequency_hz: float = 2.0
    shake_cycles: int = 2
    # The authors' actions (``actions="authors"``; module docstring, "The authors' protocol")
    actions: str = "text"
    lift_accel_m_s2: float = 0.0
    lift_speed_m_s: float = 0.0
    lift_xy_m: tuple[float, float] | None = None
    stroke_up_m: float = 0.20
    stroke_m: float = 0.276
    stroke_accel_m_s2: float = 3.0
    stroke_speed_m_s: float = 1.8
    swing_joint: str = "wrist_2"
    swing_deg: tuple[float, float] = (40.0, -46.0)
    swing_accel_rad_s2: float = 5.0
    swing_speed_rad_s: float = 3.0
    swing_start_deg: tuple[float, float, float, float, float, float] | None = None
    """The arm configuration [deg] the authors' swings start from (theirs: [45, -110, 110, -90,
    -90, 11], ``shake_startpoint`` of ``tactile_prior.py``), or None. What of it matters to a
    grasp is the angle between the swing joint's axis and the finger line, which wrist 3 sets
    (11 deg in theirs: the wrist-2 swings tilt the tool about an axis 11 deg from the closing
    direction, so the held object turns in the pads' plane and its weight stays shared by both
    pads). With it set, the lift turns the tool about its vertical axis, in step with the
    position as a ``movel`` to a pose of another yaw does (theirs goes to a fixed orientation),
    so that at the swings the finger line makes that angle with the swing axis, modulo 180 deg
    (the gripper is symmetric; the turn is at most 90 deg, which keeps wrist 3 under its speed
    limit: which finger carries the strip may differ from theirs). Their move to that
    configuration also carries the arm to another place of their cell at 1 rad/s^2 and 1 rad/s;
    that move is not simulated (the swings start where the strokes end). None: the swings start
    at the grasp's own yaw (the angle then varies from grasp to grasp)."""
    stop_empty_close: bool = True
    """Simulate only what the label needs (issue 22): a trial whose fingers closed completely on
    nothing (no object touches either pad, both fingers at their closed stop at the ``close``
    read) is stopped there; its later reads are filled in as the
    full trial would read them (no contact: the strip's noise alone, drawn from the trial's
    generator in the same order), so its record (tactile image, truth, pad channels: failure)
    is the full trial's bit for bit (``tests/test_empty_close.py``). Not seen: a blow-up that
    the full trial would have met later among the other objects (it would have been invalid)."""
    stop_empty_hand: bool = True
    """The same after the close (``stop_empty_close`` must be on): a trial is stopped at the first
    later read (``hold_start`` and on) at which its hand is empty and the scene rests: the fingers
    at their closed stop, no object touching any part of the gripper, every object slower than
    ``settle_object_m_s`` and ``settle_object_rad_s``. Its later reads are filled in as for an
    empty close. Such a trial touched an object at the close without holding it (one pad on it,
    fingers on its end) or lost the object in the lift or an action; by then the gripper is
    200 mm above its grasp and nothing at rest on the table comes between closed pads, so the
    full trial would read the strip's noise alone to its end and label it the same (its truth
    reads no pose after the object left the pads). The rest test keeps a falling or rolling object
    (which might still blow up) in the simulation. Checked (``tests/test_empty_close.py``,
    ``benchmarks.window_labels``, docs/design-notes/worlds.md): the records are the full trials'
    bit for bit."""

    @classmethod
    def fast(cls) -> ProtocolConfig:
        """The default protocol (module docstring)."""
        return cls()

    @classmethod
    def authors(cls) -> ProtocolConfig:
        """The authors' protocol as their code commands it (module docstring): a ``movel`` lift
        (0.3 m/s^2, 0.3 m/s) to one place of the workspace (theirs: a fixed pose 0.35 m from their
        base, 262 mm above their grasp height; ours (0.40, 0) m, 200 mm above the grasp), a 2 s
        wait, the strokes and the wrist-2 swings, each read on arrival. The height is where our arm
        can make the strokes: with their 262 mm the strokes' top (461 mm above the grasp) needs the
        elbow's full 150 N m at the reversal (``benchmarks.protocol_torques``); at 200 mm the peak
        is 63 N m, and the accelerations, speeds and tilts, which are what loads a grasp, are theirs."""
        return cls(
            actions="authors",
            lift_height_m=0.20,
            lift_accel_m_s2=0.3,
            lift_speed_m_s=0.3,
            lift_xy_m=(0.40, 0.0),
            hold_s=2.0,
            swing_start_deg=AUTHORS_SWING_START_DEG,
        )

    @classmethod
    def full(cls) -> ProtocolConfig:
        """The original timing: from home, 100 mm approach, closing from open, fixed settles."""
        return cls(
            start="home",
            pregrasp_s=2.5,
            approach_height_m=0.10,
            approach_s=1.0,
            preopen=False,
            close_settle_min_s=0.4,
            close_settle_max_s=0.4,
            lift_s=1.0,
            hold_s=0.5,
            settle_min_s=0.3,
            settle_max_s=0.3,
            settle_check_s=0.004,
        )

    def __post_init__(self) -> None:
        if self.start not in STARTS:
            raise InputError(f"ProtocolConfig.start must be one of {STARTS}, got {self.start!r}")
        for name in (
            "pregrasp_s",
            "approach_s",
            "lift_s",
            "ee_move_s",
            "settle_check_s",
            "approach_height_m",
        ):
            if not getattr(self, name) > 0:
                raise InputError(f"ProtocolConfig.{name} must be > 0, got {getattr(self, name)}")
        for name in (
            "hold_s",
            "settle_min_s",
            "close_settle_min_s",
            "preopen_margin_m",
            "settle_arm_rad_s",
            "settle_finger_m_s",
            "settle_object_m_s",
            "settle_object_rad_s",
        ):
            if not getattr(self, name) >= 0:
                raise InputError(f"ProtocolConfig.{name} must be >= 0, got {getattr(self, name)}")
        if not 0.0 <= self.approach_scaling <= 1.0:
            raise InputError(f"ProtocolConfig.approach_scaling must be in [0, 1], got {self.approach_scaling}")
        for lo, hi in (("settle_min_s", "settle_max_s"), ("close_settle_min_s", "close_settle_max_s")):
            if not getattr(self, hi) >= getattr(self, lo):
                raise InputError(f"ProtocolConfig.{hi} ({getattr(self, hi)}) must be >= {lo} ({getattr(self, lo)})")
        if not 0.0 < self.grasp_height_fraction <= 1.0:
            raise InputError(
                f"ProtocolConfig.grasp_height_fraction must be in (0, 1], got {self.grasp_height_fraction}"
            )
        if not 1 <= self.control_substeps <= 10:
            raise InputError("control_substeps must be in [1, 10]")
        for j in self.shake_joints:
            if j not in JOINT_NAMES:
                raise InputError(f"shake joint {j!r} is not one of {JOINT_NAMES}")
        if self.shake_cycles < 1:
            raise InputError("shake_cycles must be >= 1")
        if self.actions not in ACTION_SCHEMES:
            raise InputError(f"ProtocolConfig.actions must be one of {ACTION_SCHEMES}, got {self.actions!r}")
        if (self.lift_accel_m_s2 > 0) != (self.lift_speed_m_s > 0) or min(
            self.lift_accel_m_s2, self.lift_speed_m_s
        ) < 0:
            raise InputError(
                "ProtocolConfig.lift_accel_m_s2 and lift_speed_m_s must both be > 0 (a movel lift) or both 0 "
                f"(a minimum-jerk lift in lift_s), got {self.lift_accel_m_s2}, {self.lift_speed_m_s}"
            )
        for name in ("stroke_up_m", "stroke_m", "stroke_accel_m_s2", "stroke_speed_m_s", "swing_accel_rad_s2"):
            if not getattr(self, name) > 0:
                raise InputError(f"ProtocolConfig.{name} must be > 0, got {getattr(self, name)}")
        if not 0 < self.swing_speed_rad_s <= SPEED_LIMIT_RAD_S:
            raise InputError(
                f"ProtocolConfig.swing_speed_rad_s must be in (0, {SPEED_LIMIT_RAD_S:.4f}] (the UR5's 180 deg/s), "
                f"got {self.swing_speed_rad_s}"
            )
        if self.swing_joint not in JOINT_NAMES:
            raise InputError(f"swing joint {self.swing_joint!r} is not one of {JOINT_NAMES}")
        if len(self.swing_deg) != 2 or self.swing_deg[0] == self.swing_deg[1]:
            raise InputError(f"ProtocolConfig.swing_deg must be two different angles [deg], got {self.swing_deg}")
        q = self.swing_start_deg
        if q is not None and not (
            len(q) == 6 and all(isinstance(x, (int, float)) and math.isfinite(x) and abs(x) <= 360.0 for x in q)
        ):
            raise InputError(
                f"ProtocolConfig.swing_start_deg must be None or six joint angles in [-360, 360] deg, got {q!r}"
            )
        for a in self.shake_amplitude_rad:
            _, qd = joint_shake(np.zeros(6), 0, a, self.shake_frequency_hz, self.shake_cycles, 1e-3)
            peak = float(np.max(np.abs(qd)))
            if peak > SPEED_LIMIT_RAD_S:
                raise InputError(
                    f"shake amplitude {a} rad at {self.shake_frequency_hz} Hz peaks at "
                    f"{np.degrees(peak):.0f} deg/s, beyond the UR5's 180 deg/s joint speed limit"
                )

    @property
    def measured(self) -> bool:
        """Whether any settle ends on the measured criterion (rather than a fixed wait)."""
        return self.settle_max_s > self.settle_min_s or self.close_settle_max_s > self.close_settle_min_s

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


PROTOCOLS: dict[str, ProtocolConfig] = {
    "fast": ProtocolConfig.fast(),
    "full": ProtocolConfig.full(),
    "authors": ProtocolConfig.authors(),
}
"""The named protocol configurations (module docstring)."""


@dataclass(frozen=True)
class Opening:
    """How far the gripper opens before a grasp (``bayesgrasp.sim.opening``).

    width_m: the gap between the pads before closing [m] (<= the stroke).
    object_width_m: the object's extent along the finger line seen in the depth image [m]
      (what the pads should meet; 0 when nothing is between them).
    pregrasp_z_min_m: lowest TCP height [m] at which the open fingers clear everything
      under their footprints (the pregrasp is raised to it when the approach would start lower).
    """

    width_m: float
    object_width_m: float
    pregrasp_z_min_m: float


FULL_OPENING = Opening(STROKE_M, 0.0, -math.inf)


@dataclass(frozen=True)
class Segment:
    """One segment of a plan, at the control period.

    q, qd: (n_motion + settle_max, 6) arm references [rad, rad/s]: the motion, then its end
    held (qd 0). The settle is checked from ``n_motion + settle_min`` samples on, every
    ``check`` samples, and ends at ``n_motion + settle_max`` at the latest (all multiples of
    ``check``; settle_min == settle_max: a fixed wait). read: the name of the read at its end
    ('' for none). grip_ramp: the grip target ramps (closing) from this segment on.
    """

    name: str
    q: np.ndarray
    qd: np.ndarray
    n_motion: int
    settle_min: int
    settle_max: int
    check: int
    read: str = ""
    grip_ramp: bool = False

    @property
    def n_max(self) -> int:
        return self.n_motion + self.settle_max


@dataclass(frozen=True)
class Plan:
    """A trial's reference, segment by segment (control period ``dt_s``).

    q_start (6,): arm joints of the start state (home, or the pregrasp configuration);
    finger_start_m: each finger's travel from open in the start state [m];
    grip_open_m: grip servo target before the close [m of tendon, see ``GripperConfig``];
    grip_ramp_start_m, grip_end_m: the close ramps the target from the first to the second at
    the closing speed (then holds it); opening: the pre-opening; segments: in order.
    """

    q_start: np.ndarray
    finger_start_m: float
    grip_open_m: float
    grip_ramp_start_m: float
    grip_end_m: float
    closing_speed_m_s: float
    opening: Opening
    segments: tuple[Segment, ...]
    dt_s: float

    def segment(self, name: str) -> Segment:
        for s in self.segments:
            if s.name == name:
                return s
        raise KeyError(name)

    def grip_ramp(self, k: np.ndarray) -> np.ndarray:
        """Grip targets [m] at control samples k (>= 0) after the close started."""
        t = (np.asarray(k) + 1) * self.dt_s
        return np.minimum(self.grip_ramp_start_m + self.closing_speed_m_s * t, self.grip_end_m)

    @property
    def n_min(self) -> int:
        """Control samples of the shortest run of the plan (every settle at its minimum)."""
        return sum(s.n_motion + s.settle_min for s in self.segments)

    @property
    def n_max(self) -> int:
        """Control samples of the longest run (every settle at its cap)."""
        return sum(s.n_max for s in self.segments)


def _samples(duration_s: float, dt_s: float) -> int:
    return int(round(duration_s / dt_s))


def _up(n: int, k: int) -> int:
    """n rounded up to a multiple of k."""
    return -(-n // k) * k


def plan_trial(
    kin: ArmKinematics,
    q_home: np.ndarray,
    grasp_pos_m: np.ndarray,
    yaw_rad: float,
    cfg: ProtocolConfig,
    gripper: GripperConfig,
    dt_s: float,
    opening: Opening = FULL_OPENING,
) -> Plan:
    """Reference trajectory for a grasp at ``grasp_pos_m`` (TCP target (3,)) and ``yaw_rad``.

    Of the two equivalent yaws (the gripper is symmetric) the one needing less wrist-3
    rotation from home is used. ``opening`` (``cfg.preopen``) sets the gripper's opening and
    the lowest pregrasp. Raises SimulationError when IK or the speed limit fails.
    """
    check = max(1, _samples(cfg.settle_check_s, dt_s))
    grasp = np.asarray(grasp_pos_m, float)
    rot_a = top_down_rotation(yaw_rad)
    rot_b = top_down_rotation(yaw_rad + np.pi)
    if not cfg.preopen:
        opening = FULL_OPENING
    z_above = max(grasp[2] + cfg.approach_height_m, opening.pregrasp_z_min_m)
    above = np.array([grasp[0], grasp[1], z_above])
    qa, qb = kin.ik_batch(np.stack([above, above]), np.stack([rot_a, rot_b]), q_home)
    q_above, rot = (qa, rot_a) if abs(qa[5] - q_home[5]) <= abs(qb[5] - q_home[5]) else (qb, rot_b)

    segs: list[Segment] = []

    def add(name, q, qd, end, settle, read="", grip_ramp=False):
        """Append a segment: motion q, qd (n, 6) (may be empty), then ``end`` (6,) held."""
        check_speed(qd, name)
        n = len(q)
        n_up = _up(n, check)
        lo, hi = (_up(_samples(s, dt_s), check) for s in settle)
        total = n_up + hi
        q_full = np.repeat(np.asarray(end, float)[None], total, 0)
        qd_full = np.zeros((total, 6))
        q_full[:n], qd_full[:n] = q, qd
        segs.append(Segment(name, q_full, qd_full, n_up, lo, hi, check, read, grip_ramp))

    settle = (cfg.settle_min_s, cfg.settle_max_s)
    if cfg.start == "home":
        q_start = np.asarray(q_home, float)
        add("pregrasp", *joint_move(q_home, q_above, cfg.pregrasp_s, dt_s), q_above, settle)
    else:
        q_start = q_above
        add("pregrasp", np.zeros((0, 6)), np.zeros((0, 6)), q_above, settle)
    # a raised pregrasp (open fingers over an object) descends with the same peak acceleration
    descend_s = cfg.approach_s * max(1.0, (z_above - grasp[2]) / cfg.approach_height_m) ** cfg.approach_scaling
    lifted = grasp + np.array([0, 0, cfg.lift_height_m])
    if cfg.lift_xy_m is not None:  # the authors' lift goes to one pose, wherever the grasp was
        lifted = np.array([cfg.lift_xy_m[0], cfg.lift_xy_m[1], lifted[2]])
    lift_timing = (cfg.lift_accel_m_s2, cfg.lift_speed_m_s) if cfg.lift_accel_m_s2 > 0 else cfg.lift_s
    waypoints, timings = [above, grasp, lifted], [descend_s, lift_timing]
    if cfg.actions == "text":  # the end-effector moves up and back (the authors' are planned below)
        waypoints += [lifted + np.array([0, 0, cfg.ee_move_m]), lifted]
        timings += [cfg.ee_move_s, cfg.ee_move_s]
    turns = None
    if cfg.actions == "authors" and cfg.swing_start_deg is not None:
        # the lift's end, solved alone as the line solves its last sample (phase 1: grasp + (lifted - grasp))
        q_end = kin.ik_batch((grasp + 1.0 * (lifted - grasp))[None], rot, q_above)[0]
        turn = swing_turn_rad(kin, q_end, rot, cfg)
        turns = [0.0, turn]
    lines = cartesian_lines(kin, q_above, waypoints, rot, timings, dt_s, turns)
    if turns is not None and turns[1]:
        c, s = np.cos(turns[1]), np.sin(turns[1])
        rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]) @ rot
    q, qd = lines[0]
    q_grasp = q[-1]
    add("descend", q, qd, q_grasp, settle)

    # the close: the gap target runs from the opening at the closing speed; the segment's
    # motion ends when it reaches the object's width (full: the whole stroke), the settle
    # then waits for the squeeze (the target ramps on to past closed meanwhile)
    width = opening.width_m
    if width >= STROKE_M:
        grip_open = -GRIP_TARGET_OVERSHOOT_M  # pushed against the open stops, as a fully open 2F-85
        wait = GRIP_TARGET_OVERSHOOT_M  # the target first runs back from past open
    else:
        grip_open = STROKE_M - width
        wait = 0.0
    # full protocol: the whole stroke; pre-opened: until the pads reach the object's width
    travel = wait + width - opening.object_width_m if cfg.preopen else STROKE_M
    n_close = max(1, _samples(travel / gripper.closing_speed_m_s, dt_s))
    still = np.repeat(q_grasp[None], n_close, 0)
    close_settle = (cfg.close_settle_min_s, cfg.close_settle_max_s)
    if cfg.close_settle_max_s > cfg.close_settle_min_s:
        # a measured close may wait for the pads to travel the whole opening: an object
        # narrower at the pads' height than its silhouette, or a neighbour taken for it
        close_settle = (close_settle[0], close_settle[1] + opening.object_width_m / gripper.closing_speed_m_s)
    add("close", still, np.zeros((n_close, 6)), q_grasp, close_settle, read="close", grip_ramp=True)
    q, qd = lines[1]
    q_lift = q[-1]
    add("lift", q, qd, q_lift, settle, read="hold_start")
    n_hold = max(1, _samples(cfg.hold_s, dt_s))
    add("hold", np.repeat(q_lift[None], n_hold, 0), np.zeros((n_hold, 6)), q_lift, (0.0, 0.0), read="lift")
    if cfg.actions == "authors":
        _authors_actions(add, kin, q_lift, lifted, rot, cfg, dt_s)
    else:
        q, qd = lines[2]
        q_moved = q[-1]
        add("ee_move_1", q, qd, q_moved, settle, read="ee_move_1")
        q, qd = lines[3]
        q_back = q[-1]
        add("ee_move_2", q, qd, q_back, settle, read="ee_move_2")
        for name, joint, amp in zip(("shake_1", "shake_2"), cfg.shake_joints, cfg.shake_amplitude_rad):
            j = JOINT_NAMES.index(joint)
            q, qd = joint_shake(q_back, j, amp, cfg.shake_frequency_hz, cfg.shake_cycles, dt_s)
            add(name, q, qd, q_back, settle, read=name)
    return Plan(
        q_start=q_start,
        finger_start_m=max(0.0, (STROKE_M - width) / 2),
        grip_open_m=grip_open,
        grip_ramp_start_m=grip_open,
        grip_end_m=2 * gripper.max_finger_travel_m + GRIP_TARGET_OVERSHOOT_M,
        closing_speed_m_s=gripper.closing_speed_m_s,
        opening=opening,
        segments=tuple(segs),
        dt_s=dt_s,
    )


def swing_angle_rad(kin: ArmKinematics, q: np.ndarray, rot: np.ndarray, joint: str) -> float:
    """Signed angle [rad] from the axis of arm joint ``joint`` to the finger line (the closing
    direction, ``rot``'s y column) about the tool axis (its z column), at arm joints ``q`` (6,)
    with the tool at ``rot`` (3, 3)."""
    axis = kin.joint_axis(q, JOINT_NAMES.index(joint))
    finger, tool = rot[:, 1], rot[:, 2]
    return float(math.atan2(np.dot(np.cross(axis, finger), tool), np.dot(axis, finger)))


def swing_turn_rad(kin: ArmKinematics, q_lift: np.ndarray, rot: np.ndarray, cfg: ProtocolConfig) -> float:
    """The turn [rad] about the vertical, in (-pi/2, pi/2], that the lift ending at ``q_lift``
    (tool at ``rot``) must make so that the finger line meets the swing axis at the angle of
    ``cfg.swing_start_deg`` (modulo pi: the gripper is symmetric). A turn by t about the
    vertical turns the finger line about the (downward) tool axis by -t."""
    q_ref = np.radians(np.asarray(cfg.swing_start_deg, float))
    _, rot_ref = kin.fk(q_ref)
    want = swing_angle_rad(kin, q_ref, rot_ref, cfg.swing_joint)
    have = swing_angle_rad(kin, q_lift, rot, cfg.swing_joint)
    d = (have - want + math.pi / 2) % math.pi - math.pi / 2  # in [-pi/2, pi/2)
    return float(d)


def _authors_actions(add, kin: ArmKinematics, q_lift: np.ndarray, lifted: np.ndarray, rot, cfg: ProtocolConfig, dt_s):
    """The four actions as the authors' code commands them (module docstring), each segment
    ending on arrival (no settle: their code reads the strip as soon as the arm is within its
    tolerance of the target and sends the next move at once):

    ee_move_1  ``movel`` up by ``stroke_up_m`` to the top;                        READ row 1
    ee_move_2  down by ``stroke_m`` and up again;                                  READ row 2
    shake_1    down by ``stroke_m``; ``movej`` of ``swing_joint`` to +swing_deg[0]; READ row 3
    shake_2    to swing_deg[1] and back to swing_deg[0];                           READ row 4

    (their last swing, back to swing_deg[1] after the last read, changes no label: not simulated)."""
    top = lifted + np.array([0.0, 0.0, cfg.stroke_up_m])
    bottom = top - np.array([0.0, 0.0, cfg.stroke_m])
    prof = (cfg.stroke_accel_m_s2, cfg.stroke_speed_m_s)
    up, down1, up2, down2 = cartesian_lines(kin, q_lift, [lifted, top, bottom, top, bottom], rot, [prof] * 4, dt_s)
    arrive = (0.0, 0.0)
    add("ee_move_1", up[0], up[1], up[0][-1], arrive, read="ee_move_1")
    q, qd = np.vstack([down1[0], up2[0]]), np.vstack([down1[1], up2[1]])
    add("ee_move_2", q, qd, q[-1], arrive, read="ee_move_2")
    j = JOINT_NAMES.index(cfg.swing_joint)
    q_bottom = down2[0][-1]
    a, b = (q_bottom[j] + math.radians(d) for d in cfg.swing_deg)
    acc, vel = cfg.swing_accel_rad_s2, cfg.swing_speed_rad_s
    s1 = joint_swing(q_bottom, j, a, acc, vel, dt_s)
    q, qd = np.vstack([down2[0], s1[0]]), np.vstack([down2[1], s1[1]])
    add("shake_1", q, qd, q[-1], arrive, read="shake_1")
    s2 = joint_swing(q[-1], j, b, acc, vel, dt_s)
    s3 = joint_swing(s2[0][-1], j, a, acc, vel, dt_s)
    q, qd = np.vstack([s2[0], s3[0]]), np.vstack([s2[1], s3[1]])
    add("shake_2", q, qd, q[-1], arrive, read="shake_2")
