"""Robotiq 2F-85 as a parallel-jaw equivalent: same 85 mm stroke, pads and grip force.

The real gripper's four-bar linkage keeps the pads parallel in a parallel grip, and its two
fingers are driven together by one motor. We model that grip directly: two slide joints
coupled by an equality (the fingers stay centred, as the linkage makes them), driven by one
position servo on the tendon ``q_left + q_right`` whose force is clamped to
``grip_force_n``. The controller ramps the servo's target from open to beyond closed at
``closing_speed_m_s`` (gap rate), so the free fingers close at that speed; once the pads are
blocked by an object the servo saturates and pushes each finger with exactly
``grip_force_n``: the object is squeezed with that normal force, as the Robotiq's force
setting does. (A force motor with heavy joint damping to set the speed chatters against the
soft contacts: MuJoCo's implicit damping is not seen by the constraint solver.) What the
linkage's encompassing (wrap) grip would add is not modelled.

Gripper frame = flange frame: z along the tool axis (away from the wrist), y the closing
direction (the left finger sits at +y), x across the pad width. The tool centre point (TCP)
is the centre between the pads.

Pads (docs/design-notes/physics.md): the fingers touch objects only through contact
elements, a bed of sphere geoms whose tips lie in the pad face, each paired explicitly with
every object collision geom and the table (``sim/scene.py``). Each element is a point of the
rubber surface: it carries the pressure of its patch of the pad, so the pressure distribution
over a contact, its centre of pressure and its resistance to twisting about the pad normal
(sum of friction x lever arm over the elements) follow from the object's shape rather than
from MuJoCo's box-box contact points, which sit at the corners of the overlap and resist a
twist about twice as much as a uniformly pressed patch (for a 22 x 21 mm patch: corners at
15.2 mm, uniform pressure 8.2 mm mean lever arm; the 3 x 5 grid below: 8.6 mm).

- The plain pad (the right finger): the Robotiq's 22 x 38 mm rubber pad, a 3 x 5 grid at
  8 mm pitch (x = 0, +-8 mm across, s = 0, +-8, +-16 mm along).
- The strip pad (the left finger): the TakkStrip glued along the middle of the pad. Its
  rubber stands proud of the pad, so it is that finger's contact surface: an 8 mm wide band
  (``strip_width_m``) along the pad's length covering the 5 taxels (s = -16 ... +16 mm), two
  columns of elements at +-2 mm and 9 rows 4 mm apart. Everything the left finger holds
  presses on the strip, and the strip side resists a twist little (its patch is narrow);
  the wide pad opposite provides most of the twist resistance, as on the real gripper.

Spheres (radius ``element_radius_m``) rather than boxes: a sphere meets a face, an edge or a
curved surface at one point with a well-defined normal, so there is no feature switching
under load (thin box segments were tried earlier and chattered). The contact margin
(``pad_margin_m``, 1 mm) stands for the rubber's compliance: an element engages when the
object's surface comes within 1 mm of its tip, so a curved object loads the elements within
sqrt(2 R margin) of its contact line (8.6 mm for the 75 mm tennis tube, 4.5 mm for a 20 mm
barrel), flat faces load every element under them. The pad boxes remain as the fingers'
visible rubber; they have no contacts.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from bayesgrasp.core.errors import InputError, check_range
from bayesgrasp.core.options import option

GRIP_FORCE_RANGE_N = (20.0, 235.0)
CLOSING_SPEED_RANGE_M_S = (0.020, 0.150)
STROKE_M = 0.085
# Grip servo on the tendon q_left + q_right: stiff enough to track the closing ramp, critically
# damped (ratio ~0.7) for the 0.09 kg finger; its target runs this far past the stops so it saturates.
GRIP_SERVO_KP_N_M = 1.0e4
GRIP_SERVO_KV_NS_M = 40.0
GRIP_TARGET_OVERSHOOT_M = 0.010
# the housing and finger links: hard metal (an object shaken against the palm must not sink into it)
METAL_SOLREF = (0.01, 1.0)
METAL_SOLIMP = (0.95, 0.99, 0.001, 0.5, 2.0)
STRIP_TAXEL_PITCH_M = 0.008  # TakkStrip: 5 taxels 8 mm apart (sim/tactile.py); the strip's band covers them


@dataclass(frozen=True)
class GripperConfig:
    """Gripper geometry, grip force and the contact model of the pads.

    grip_force_n: normal force each pad presses with once blocked [N], 20-235 (Robotiq range).
      Default 20 N, the Robotiq's lowest setting (the paper gives none): at it a grasp at the
      centre of mass holds through the shakes while one far from it pivots; at 40 N a 300 g
      bar grasped 50 mm off its centre of mass held, so grasp position would barely matter
      for the labels: the tactile knowledge the paper learns is about where a light grip holds.
    closing_speed_m_s: rate at which the gap closes when free [m/s], 0.02-0.15.
    pad_width_m, pad_length_m, pad_thickness_m: pad box [m] (2F-85 pads: about 22 x 38 mm).
    pad_grid_pitch_m: spacing of the plain pad's 3 x 5 contact elements [m] (module docstring).
    strip_width_m: width of the TakkStrip's rubber band, the strip pad's contact surface [m].
    strip_pitch_m: spacing of the strip's element rows along it [m]; they cover the 5 taxels.
    element_radius_m: radius of the sphere contact elements [m] (tips in the pad face).
    pad_margin_m: contact margin of the elements [m] (rubber compliance, module docstring).
    pad_solref, pad_solimp: MuJoCo contact softness of the elements. Time constant 4 ms (twice
      the 2 ms step, MuJoCo's lower bound): a centred grasp slides 0.5-0.7 mm over the four
      actions (1.5-2 mm at the 10 ms used before), while the steady rubber compression under
      20 N stays under 1 mm (docs/design-notes/physics.md).
    table_friction: sliding friction of the rubber against the table (a fingertip on the
      table); the object pairs take theirs from the object's material.
    tcp_offset_m: flange to TCP (centre of the pads) along z [m].
    mass_kg: whole gripper [kg] (2F-85: about 0.9 kg).
    pad_friction_scale: factor on the sliding friction of every pad-object pair (the
      material's rubber-on-surface coefficient), in [0.2, 2]: a world's knob for worn, dusty or
      softer pads (``sim/worlds.py``); 1 keeps the materials' figures.

    The torsional friction of each element (``element_torsional_m``) is not a constant: it
    is (2/3) mu a, the maximal friction torque per newton of a circular patch of radius a
    under uniform pressure, with a = sqrt(R* margin) the radius of the element's own contact
    spot (R* the element's and the object's combined radius of curvature), set per pair in
    ``sim/scene.py``. The twist resistance of a whole contact comes mostly from the elements'
    sliding friction at their lever arms.
    """

    grip_force_n: float = option(20.0, "grip force per pad [N], 20-235 (the Robotiq's range)", metavar="F")
    closing_speed_m_s: float = 0.10
    pad_width_m: float = 0.022
    pad_length_m: float = 0.038
    pad_thickness_m: float = 0.006
    pad_grid_pitch_m: float = 0.008
    strip_width_m: float = 0.008
    strip_pitch_m: float = 0.004
    element_radius_m: float = 0.008
    pad_margin_m: float = 0.001
    pad_solref: tuple[float, float] = (0.004, 1.0)
    pad_solimp: tuple[float, float, float, float, float] = (0.95, 0.99, 0.001, 0.5, 2.0)
    table_friction: float = 0.5
    tcp_offset_m: float = 0.145
    mass_kg: float = 0.9
    pad_friction_scale: float = 1.0

    def __post_init__(self) -> None:
        check_range("grip_force_n", self.grip_force_n, *GRIP_FORCE_RANGE_N, unit="N")
        check_range("closing_speed_m_s", self.closing_speed_m_s, *CLOSING_SPEED_RANGE_M_S, unit="m/s")
        check_range("pad_friction_scale", self.pad_friction_scale, 0.2, 2.0)
        if not (self.pad_length_m > 0 and self.pad_width_m > 0 and self.pad_thickness_m > 0):
            raise InputError("pad dimensions must be > 0 m")
        for name in ("pad_grid_pitch_m", "strip_width_m", "strip_pitch_m", "element_radius_m", "pad_margin_m"):
            if not getattr(self, name) > 0:
                raise InputError(f"GripperConfig.{name} must be > 0 m, got {getattr(self, name)!r}")
        if self.pad_grid_pitch_m > self.pad_width_m / 2 or 2 * self.pad_grid_pitch_m > self.pad_length_m / 2:
            raise InputError(f"pad_grid_pitch_m {self.pad_grid_pitch_m} m does not fit the 3 x 5 grid on the pad")
        if self.strip_width_m > self.pad_width_m:
            raise InputError(f"strip_width_m {self.strip_width_m} m is wider than the pad ({self.pad_width_m} m)")

    def element_positions_m(self, strip: bool) -> np.ndarray:
        """(n, 2) pad-face coordinates (x across the pad, s along it towards the fingertip) [m]
        of the contact elements of the strip pad (``strip`` True) or of the plain pad."""
        if strip:
            xs = np.array([-0.25, 0.25]) * self.strip_width_m
            half = 2 * STRIP_TAXEL_PITCH_M  # the outer taxels
            ss = np.arange(-half, half + 1e-9, self.strip_pitch_m)
        else:
            xs = np.array([-1.0, 0.0, 1.0]) * self.pad_grid_pitch_m
            ss = np.array([-2.0, -1.0, 0.0, 1.0, 2.0]) * self.pad_grid_pitch_m
        return np.array([(x, s) for s in ss for x in xs])

    def grip_targets_m(self, n: int, dt_s: float, closing: bool) -> np.ndarray:
        """(n,) grip servo targets [m of tendon length] over n control samples.

        Closing ramps from open to past closed at the closing speed, then stays there; opening
        holds the target past open.
        """
        if not closing:
            return np.full(n, -GRIP_TARGET_OVERSHOOT_M)
        end = 2 * self.max_finger_travel_m + GRIP_TARGET_OVERSHOOT_M
        t = np.arange(1, n + 1) * dt_s
        return np.minimum(-GRIP_TARGET_OVERSHOOT_M + self.closing_speed_m_s * t, end)

    @property
    def max_finger_travel_m(self) -> float:
        """Travel of each finger from open to closed; the stop leaves a 1 mm gap."""
        return (STROKE_M - 0.001) / 2.0


def pad_name(side: str, prefix: str = "") -> str:
    """Geom name of the ``side`` ("left" or "right") pad box (visual rubber, no contacts)."""
    return f"{prefix}{side}_pad"


def element_name(side: str, j: int, prefix: str = "") -> str:
    """Geom name of contact element ``j`` of the ``side`` pad."""
    return f"{prefix}{side}_pad_e{j}"


def contact_body_name(side: str, prefix: str = "") -> str:
    """Body holding the contact elements of the ``side`` pad (the strip's contact sensor matches it)."""
    return f"{prefix}{side}_pad_contact"


def add_gripper(
    spec: mujoco.MjSpec, flange: mujoco.MjsBody, cfg: GripperConfig, prefix: str = "", strip_side: str = "left"
) -> None:
    """Add the gripper under the flange body: housing, two fingers, pads and their contact
    elements (the TakkStrip band on ``strip_side``), TCP site, actuator."""
    base = flange.add_body(name=f"{prefix}gripper")
    base.gravcomp = 1.0
    finger_mass = 0.08
    housing_mass = cfg.mass_kg - 2 * finger_mass
    tip_z = cfg.tcp_offset_m + cfg.pad_length_m / 2
    housing_top, housing_bottom = 0.0, tip_z - 0.075
    hz = (housing_bottom - housing_top) / 2
    base.add_geom(
        name=f"{prefix}gripper_housing",
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[0.030, 0.050, hz],
        pos=[0, 0, housing_top + hz],
        mass=housing_mass,
        rgba=[0.15, 0.15, 0.17, 1],
        # hard metal: an object shaken up against the palm must not sink centimetres into it
        solref=list(METAL_SOLREF),
        solimp=list(METAL_SOLIMP),
        solmix=1000.0,
    )
    base.add_site(name=f"{prefix}tcp", pos=[0, 0, cfg.tcp_offset_m], size=[0.004, 0, 0], rgba=[1, 0, 0, 0.5], group=4)
    half_open = STROKE_M / 2
    t = cfg.pad_thickness_m
    for side, sign in (("left", 1.0), ("right", -1.0)):
        finger = base.add_body(name=f"{prefix}{side}_finger", pos=[0, sign * half_open, 0])
        finger.gravcomp = 1.0
        finger.add_joint(
            name=f"{prefix}{side}_finger_slide",
            type=mujoco.mjtJoint.mjJNT_SLIDE,
            axis=[0, -sign, 0],
            range=[0, cfg.max_finger_travel_m],
            damping=0.0,
            armature=0.01,
            solref_limit=[0.004, 1.0],
        )
        # finger link from the housing down to the pad, behind the pad face
        link_top, link_bottom = housing_bottom, tip_z
        lz = (link_bottom - link_top) / 2
        finger.add_geom(
            name=f"{prefix}{side}_finger_link",
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=[cfg.pad_width_m / 2, 0.004, lz],
            pos=[0, sign * (t + 0.004), link_top + lz],
            mass=finger_mass,
            rgba=[0.2, 0.2, 0.22, 1],
            solref=list(METAL_SOLREF),
            solimp=list(METAL_SOLIMP),
            solmix=1000.0,
        )
        finger.add_geom(
            name=pad_name(side, prefix),
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=[cfg.pad_width_m / 2, t / 2, cfg.pad_length_m / 2],
            pos=[0, sign * t / 2, cfg.tcp_offset_m],
            # no contacts: the elements below carry them (module docstring)
            mass=0.0,
            contype=0,
            conaffinity=0,
            rgba=[0.1, 0.1, 0.1, 1],
        )
        strip = side == strip_side
        if strip:  # the TakkStrip's rubber band, drawn proud of the pad (visual only)
            finger.add_geom(
                name=f"{prefix}{side}_takkstrip",
                type=mujoco.mjtGeom.mjGEOM_BOX,
                size=[cfg.strip_width_m / 2, 0.0005, 2.5 * STRIP_TAXEL_PITCH_M],
                pos=[0, -sign * 0.0005, cfg.tcp_offset_m],
                mass=0.0,
                contype=0,
                conaffinity=0,
                rgba=[0.85, 0.55, 0.1, 1],
            )
        # the contact elements, in a body of their own so that a contact sensor can match them
        contact = finger.add_body(name=contact_body_name(side, prefix), pos=[0, 0, cfg.tcp_offset_m])
        rho = cfg.element_radius_m
        for j, (x, s_m) in enumerate(cfg.element_positions_m(strip)):
            contact.add_geom(
                name=element_name(side, j, prefix),
                type=mujoco.mjtGeom.mjGEOM_SPHERE,
                size=[rho, 0, 0],
                pos=[x, sign * rho, s_m],  # tip in the pad face (finger-local y = 0)
                mass=0.0,
                contype=0,  # explicit pairs only (sim/scene.py)
                conaffinity=0,
                group=3,
                rgba=[0.9, 0.3, 0.1, 0.5],
            )
        finger.add_site(name=f"{prefix}{side}_pad_face", pos=[0, 0, cfg.tcp_offset_m], size=[0.002, 0, 0], group=4)
    spec.add_exclude(bodyname1=f"{prefix}left_finger", bodyname2=f"{prefix}right_finger")
    eq = spec.add_equality(
        type=mujoco.mjtEq.mjEQ_JOINT,
        name=f"{prefix}finger_coupling",
        name1=f"{prefix}left_finger_slide",
        name2=f"{prefix}right_finger_slide",
    )
    eq.data[:5] = [0, 1, 0, 0, 0]
    tendon = spec.add_tendon(name=f"{prefix}grip")
    tendon.wrap_joint(f"{prefix}left_finger_slide", 1.0)
    tendon.wrap_joint(f"{prefix}right_finger_slide", 1.0)
    act = spec.add_actuator(name=f"{prefix}grip", target=f"{prefix}grip", trntype=mujoco.mjtTrn.mjTRN_TENDON)
    act.set_to_position(kp=GRIP_SERVO_KP_N_M, kv=GRIP_SERVO_KV_NS_M)
    act.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
    act.forcerange = [-cfg.grip_force_n, cfg.grip_force_n]
    act.ctrlrange = [-GRIP_TARGET_OVERSHOOT_M, 2 * cfg.max_finger_travel_m + GRIP_TARGET_OVERSHOOT_M]
