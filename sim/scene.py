"""Compose the grasp cell into one MuJoCo model: table, UR5, gripper, strip, camera, objects.

This is the only module that knows how the model is put together. Everyone else receives
the compiled ``MjModel`` and a :class:`CellIndex` of the ids and addresses they need.

World frame: the table top is the plane z = 0, the robot base stands on it at the origin,
the 400 x 300 mm workspace is centred at (0.5, 0) m, its 400 mm side along y.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import mujoco
import numpy as np

from bayesgrasp.core.errors import InputError
from bayesgrasp.sim.camera import CameraConfig, add_camera
from bayesgrasp.sim.gripper import GripperConfig, add_gripper, element_name, pad_name
from bayesgrasp.sim.objects.model import ObjectModel
from bayesgrasp.sim.tactile import SENSOR_NAME, VALUES_PER_CONTACT, TactileConfig, add_strip_sensor, max_contacts
from bayesgrasp.sim.ur5 import JOINT_NAMES, UR5Config, add_ur5, add_ur5_actuators

OBJECT_PREFIX = "obj"
# Sliding friction of the object geoms themselves. The pads never use it (their pairs state the
# object's friction against rubber); it matters against the table, where MuJoCo takes the larger
# of the two (the table's 0.5), and between objects.
OBJECT_GEOM_SLIDING = 0.3


@dataclass(frozen=True)
class PhysicsConfig:
    """Solver options. facts.md: elliptic cones, impratio about 10 and the Newton solver are
    the maintainers' fix for unstable grasps.

    Integrator: semi-implicit Euler, not implicitfast. The implicit integrators fold the
    servos' velocity damping into the velocity update after the constraint solver has run,
    so a grasped object lags the wrist like a viscous coupling (we measured an 18 deg
    rotation in the grip during the wrist shake with Menagerie's gains, 0.001 deg with
    Euler). With Euler the damping is explicit, which is stable while timestep * kd / inertia
    < 2 on every joint (wrist 3, the lightest: 0.002 * 60 / 0.10 = 1.2).

    noslip_iterations: 4. MuJoCo's soft contacts never fully stick: without the noslip
    post-processor a pinched object creeps at 0.04-0.26 mm/s (facts.md: 50-155 um/s) and a
    misaligned centred grasp of a tube twisted 10 deg over the four actions, ratcheting a
    little further with every shake, where a real rubber contact loaded below its friction
    limit does not move. Noslip solves the friction constraints again without the
    regularisation, so a contact sticks until its friction cone is exhausted and then slides:
    Coulomb friction. Measured: hold creep 0.000-0.006 mm/s, misaligned centred grasps
    0.0 deg, and a grasp pivots when, and only when, its load exceeds the pads' twist
    resistance (docs/design-notes/physics.md), at 1.1-1.3x the cost of a step.
    """

    timestep_s: float = 0.002
    impratio: float = 10.0
    iterations: int = 50
    ls_iterations: int = 20
    noslip_iterations: int = 4
    tolerance: float = 1e-8
    sleep: bool = False
    """Let bodies at rest sleep (MuJoCo's ``mjENBL_SLEEP``, tolerance 1 mm/s): a sleeping body is
    not simulated until an awake one touches it. Off by default (datasets, goldens and the
    calibration are made without it); Table I turns it on for its five-object scenes, where the
    four objects the gripper does not touch lie still: 1.8 x faster per trial, the same class on
    30 of 30 test grasps (largest score difference 0.012; ``benchmarks/table1/``)."""

    def __post_init__(self) -> None:
        if not 1e-4 <= self.timestep_s <= 0.005:
            raise InputError(f"timestep_s must be in [1e-4, 5e-3] s, got {self.timestep_s}")


@dataclass(frozen=True)
class SceneConfig:
    """Table and workspace layout [m]."""

    workspace_center_xy_m: tuple[float, float] = (0.5, 0.0)
    workspace_size_m: tuple[float, float] = (0.300, 0.400)  # along world x, y
    table_friction: tuple[float, float, float] = (0.5, 0.005, 0.0001)
    # the table and the gripper's metal parts are stiffer than MuJoCo's default contact
    # (solref 0.02): with it a tube wedged by the pads sank 6-11 mm into the table and objects
    # shaken against the palm sank 5-6 mm into it, and those trials were rejected as unstable
    # (6 % of a datagen run; 1 % after). solmix 1000 makes these values win in the mix.
    # (0.005 was too stiff: a yogurt bottle bounced and never settled.)
    table_solref: tuple[float, float] = (0.01, 1.0)
    table_solimp: tuple[float, float, float, float, float] = (0.95, 0.99, 0.001, 0.5, 2.0)
    table_rgba: tuple[float, float, float, float] = (0.78, 0.74, 0.66, 1.0)
    table_height_m: float = 0.75  # the floor lies this far below the table top (a lab bench)


@dataclass(frozen=True)
class CellIndex:
    """Ids and addresses in the compiled model (resolved once after compiling)."""

    arm_qpos_adr: np.ndarray  # (6,)
    arm_dof_adr: np.ndarray  # (6,)
    arm_pos_act: np.ndarray  # (6,) actuator ids of the position servos
    arm_vel_act: np.ndarray  # (6,) actuator ids of the velocity servos
    grip_act: int
    finger_qpos_adr: np.ndarray  # (2,) left, right
    tcp_site: int
    pad_face_sites: np.ndarray  # (2,) left, right
    object_bodies: np.ndarray  # (n_obj,)
    object_qpos_adr: np.ndarray  # (n_obj,) start of each freejoint's 7 qpos
    object_dof_adr: np.ndarray  # (n_obj,) start of each freejoint's 6 dofs
    object_names: tuple[str, ...]
    pad_geoms: np.ndarray  # (2,) left, right pad boxes (visual; no contacts)
    pad_element_geoms: tuple[np.ndarray, np.ndarray]  # contact elements of the left, right pad
    gripper_bodies: np.ndarray  # bodies of the gripper (housing, fingers)
    strip_sensor_adr: int  # sensordata address of the strip's contact sensor
    strip_sensor_slots: int  # contacts it reports (``tactile.max_contacts``)
    camera: int
    side_camera: int


@dataclass(frozen=True)
class CellModel:
    """A compiled cell and what produced it."""

    model: mujoco.MjModel
    index: CellIndex
    objects: tuple[ObjectModel, ...]
    gripper: GripperConfig
    tactile: TactileConfig
    camera: CameraConfig
    scene: SceneConfig
    physics: PhysicsConfig
    ur5: UR5Config = field(default_factory=UR5Config)
    spec: mujoco.MjSpec | None = None  # the compiled spec (``spec.to_xml()`` exports MJCF)


def _add_object(spec: mujoco.MjSpec, obj: ObjectModel, i: int) -> None:
    name = f"{OBJECT_PREFIX}{i}"
    # parked off the table until the scene is placed
    body = spec.worldbody.add_body(name=name, pos=[2.0 + 0.5 * i, 2.0, 0.5])
    body.add_freejoint(name=f"{name}_free")
    body.explicitinertial = True
    body.mass = obj.mass_kg
    body.ipos = np.asarray(obj.com_m, dtype=float).tolist()
    evals, evecs = np.linalg.eigh(np.asarray(obj.inertia_kgm2, dtype=float))
    if np.linalg.det(evecs) < 0:
        evecs[:, 0] *= -1
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, evecs.flatten())
    body.iquat = q.tolist()
    body.inertia = evals.tolist()
    visible_collision = not obj.visual
    for j, shape in enumerate(obj.collision):
        kw = dict(
            name=f"{name}_col{j}",
            pos=list(shape.pos),
            quat=list(shape.quat),
            friction=[OBJECT_GEOM_SLIDING, float(obj.friction[1]), float(obj.friction[2])],
            condim=4,
            mass=0.0,
            group=0 if visible_collision else 3,
            rgba=[0.6, 0.6, 0.6, 1],
        )
        if shape.kind == "mesh":
            mesh_name = f"{name}_hull{j}"
            spec.add_mesh(name=mesh_name, uservert=np.asarray(shape.vertices, dtype=np.float32).flatten().tolist())
            body.add_geom(type=mujoco.mjtGeom.mjGEOM_MESH, meshname=mesh_name, **kw)
        else:
            gtype = {
                "box": mujoco.mjtGeom.mjGEOM_BOX,
                "cylinder": mujoco.mjtGeom.mjGEOM_CYLINDER,
                "capsule": mujoco.mjtGeom.mjGEOM_CAPSULE,
                "sphere": mujoco.mjtGeom.mjGEOM_SPHERE,
            }[shape.kind]
            size = list(shape.size) + [0.0] * (3 - len(shape.size))
            body.add_geom(type=gtype, size=size, **kw)
    for j, part in enumerate(obj.visual):
        mesh_name = f"{name}_vis{j}"
        m = spec.add_mesh(
            name=mesh_name,
            uservert=np.asarray(part.mesh.vertices, dtype=np.float32).flatten().tolist(),
            userface=np.asarray(part.mesh.faces, dtype=np.int32).flatten().tolist(),
        )
        m.inertia = mujoco.mjtMeshInertia.mjMESH_INERTIA_SHELL
        body.add_geom(
            name=f"{name}_vis{j}",
            type=mujoco.mjtGeom.mjGEOM_MESH,
            meshname=mesh_name,
            contype=0,
            conaffinity=0,
            group=0,
            mass=0.0,
            rgba=list(part.rgba),
        )


def element_torsional_m(mu: float, element_radius_m: float, margin_m: float, object_radius_m: float) -> float:
    """MuJoCo torsional coefficient [m] of one pad element against a surface of curvature radius
    ``object_radius_m`` (inf: flat): (2/3) mu a, the maximal friction torque per newton of a
    circular patch of radius a under uniform pressure, with a = sqrt(R* margin) the radius of
    the element's contact spot at the rubber compression it engages over (the margin),
    1/R* = 1/element_radius + 1/object_radius."""
    inv = 1.0 / element_radius_m + (0.0 if not np.isfinite(object_radius_m) else 1.0 / object_radius_m)
    a = np.sqrt(margin_m / inv)
    return float(2.0 / 3.0 * mu * a)


def _surface_radius_m(shape) -> float:
    """Curvature radius [m] an object collision shape presents to a pad (inf: flat or unknown)."""
    if shape.kind in ("cylinder", "capsule", "sphere"):
        return float(shape.size[0])
    return float("inf")  # boxes; convex hulls (their faces are flat, their curvature unknown: an upper bound)


def _add_pad_pairs(
    spec: mujoco.MjSpec, objects: tuple[ObjectModel, ...], gripper: GripperConfig, strip_side: str
) -> None:
    """Explicit contact pairs: every pad contact element x (each object collision geom, table).

    MuJoCo's dynamic contacts would mix the two geoms' friction by taking the larger, so a
    steel bar would grip as well as cardboard; a pair states the coefficient directly:
    sliding = the object's surface against rubber (``ObjectModel.friction[0]``, from
    ``sim/objects/materials.py``), torsional = ``element_torsional_m`` for the element and
    that surface, condim 4, the pad's solref, solimp and margin.
    """
    rho, margin = gripper.element_radius_m, gripper.pad_margin_m
    for side in ("left", "right"):
        n = len(gripper.element_positions_m(side == strip_side))
        targets = [("table", gripper.table_friction, float("inf"))]
        for i, obj in enumerate(objects):
            targets += [
                (
                    f"{OBJECT_PREFIX}{i}_col{j}",
                    float(obj.friction[0]) * gripper.pad_friction_scale,
                    _surface_radius_m(shape),
                )
                for j, shape in enumerate(obj.collision)
            ]
        for j in range(n):
            for geom, mu, radius in targets:
                spec.add_pair(
                    geomname1=element_name(side, j),
                    geomname2=geom,
                    condim=4,
                    friction=[mu, mu, element_torsional_m(mu, rho, margin, radius), 0.0, 0.0],
                    solref=list(gripper.pad_solref),
                    solimp=list(gripper.pad_solimp),
                    margin=margin,
                )


def build_cell_model(
    objects: tuple[ObjectModel, ...] | list[ObjectModel],
    gripper: GripperConfig = GripperConfig(),
    tactile: TactileConfig = TactileConfig(),
    camera: CameraConfig = CameraConfig(),
    scene: SceneConfig = SceneConfig(),
    physics: PhysicsConfig = PhysicsConfig(),
    ur5: UR5Config = UR5Config(),
) -> CellModel:
    """Compose and compile the cell with ``objects`` (parked off the table until placed)."""
    objects = tuple(objects)
    if camera.center_xy_m != scene.workspace_center_xy_m:
        raise InputError("the camera must look at the workspace centre")
    spec = mujoco.MjSpec()
    spec.modelname = "bayesgrasp_cell"
    spec.compiler.degree = False  # joint ranges and angles below are in radians
    opt = spec.option
    opt.timestep = physics.timestep_s
    opt.integrator = mujoco.mjtIntegrator.mjINT_EULER
    opt.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    opt.solver = mujoco.mjtSolver.mjSOL_NEWTON
    opt.impratio = physics.impratio
    opt.iterations = physics.iterations
    opt.ls_iterations = physics.ls_iterations
    opt.noslip_iterations = physics.noslip_iterations
    if physics.sleep:
        opt.enableflags |= int(mujoco.mjtEnableBit.mjENBL_SLEEP)
    opt.tolerance = physics.tolerance
    spec.visual.global_.offwidth = max(640, camera.width_px)
    spec.visual.global_.offheight = max(480, camera.height_px)
    spec.visual.quality.shadowsize = 2048
    spec.stat.extent = 1.0
    spec.stat.center = [0.4, 0.0, 0.3]

    wb = spec.worldbody
    wb.add_geom(
        name="table",
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[0.55, 0.60, 0.02],
        pos=[0.35, 0.0, -0.02],
        friction=list(scene.table_friction),
        rgba=list(scene.table_rgba),
        solref=list(scene.table_solref),
        solimp=list(scene.table_solimp),
        solmix=1000.0,
    )
    # The floor under the table (issue 21): an object pushed or rolled off the table (a lying
    # tube nudged by a finger rolls on without rolling resistance) falls onto it and lies there,
    # as in a real cell, instead of falling without end until the speed check calls the trial
    # unstable (3.1 % of the quick preset's Table I attempts were such falls, not blow-ups).
    wb.add_geom(
        name="floor",
        type=mujoco.mjtGeom.mjGEOM_PLANE,
        size=[0.0, 0.0, 1.0],
        pos=[0.0, 0.0, -scene.table_height_m],
        friction=list(scene.table_friction),
        rgba=[0.35, 0.35, 0.38, 1.0],
        solref=list(scene.table_solref),
        solimp=list(scene.table_solimp),
        solmix=1000.0,
    )
    wb.add_light(
        name="key",
        pos=[0.6, 0.3, 1.6],
        dir=[-0.1, -0.2, -1.0],
        diffuse=[0.45, 0.45, 0.45],
        specular=[0.1, 0.1, 0.1],
        castshadow=True,
    )
    wb.add_light(
        name="fill",
        pos=[0.2, -0.5, 1.4],
        dir=[0.2, 0.3, -1.0],
        diffuse=[0.15, 0.15, 0.15],
        specular=[0, 0, 0],
        castshadow=False,
    )
    spec.visual.headlight.ambient = [0.2, 0.2, 0.2]
    spec.visual.headlight.diffuse = [0.1, 0.1, 0.1]
    add_camera(spec, camera, table_top_z_m=0.0)
    side = wb.add_camera(name="side", pos=[0.5, -0.95, 0.45], fovy=45.0)
    side.alt.type = mujoco.mjtOrientation.mjORIENTATION_XYAXES
    side.alt.xyaxes = [1, 0, 0, 0, 0.35, 0.94]

    flange = add_ur5(spec, wb, ur5)
    add_ur5_actuators(spec, ur5)
    add_gripper(spec, flange, gripper, strip_side=tactile.side)
    add_strip_sensor(spec, tactile, len(gripper.element_positions_m(strip=True)))
    for i, obj in enumerate(objects):
        _add_object(spec, obj, i)
    _add_pad_pairs(spec, objects, gripper, tactile.side)

    model = spec.compile()
    index = _resolve(model, len(objects), tuple(o.name for o in objects), gripper, tactile.side)
    return CellModel(model, index, objects, gripper, tactile, camera, scene, physics, ur5, spec)


def _resolve(
    model: mujoco.MjModel, n_obj: int, names: tuple[str, ...], gripper: GripperConfig, strip_side: str
) -> CellIndex:
    jid = [model.joint(j).id for j in JOINT_NAMES]
    obj_bodies = np.array([model.body(f"{OBJECT_PREFIX}{i}").id for i in range(n_obj)], dtype=int)
    obj_joints = [model.joint(f"{OBJECT_PREFIX}{i}_free").id for i in range(n_obj)]
    return CellIndex(
        arm_qpos_adr=model.jnt_qposadr[jid].copy(),
        arm_dof_adr=model.jnt_dofadr[jid].copy(),
        arm_pos_act=np.array([model.actuator(f"{j}_pos").id for j in JOINT_NAMES]),
        arm_vel_act=np.array([model.actuator(f"{j}_vel").id for j in JOINT_NAMES]),
        grip_act=model.actuator("grip").id,
        finger_qpos_adr=np.array([model.jnt_qposadr[model.joint(f"{s}_finger_slide").id] for s in ("left", "right")]),
        tcp_site=model.site("tcp").id,
        pad_face_sites=np.array([model.site(f"{s}_pad_face").id for s in ("left", "right")]),
        object_bodies=obj_bodies,
        object_qpos_adr=np.array([model.jnt_qposadr[j] for j in obj_joints], dtype=int),
        object_dof_adr=np.array([model.jnt_dofadr[j] for j in obj_joints], dtype=int),
        object_names=names,
        pad_geoms=np.array([model.geom(pad_name(s)).id for s in ("left", "right")]),
        pad_element_geoms=tuple(
            np.array(
                [model.geom(element_name(s, j)).id for j in range(len(gripper.element_positions_m(s == strip_side)))]
            )
            for s in ("left", "right")
        ),
        gripper_bodies=np.array([model.body(b).id for b in ("gripper", "left_finger", "right_finger")]),
        strip_sensor_adr=int(model.sensor_adr[model.sensor(SENSOR_NAME).id]),
        strip_sensor_slots=max_contacts(len(gripper.element_positions_m(strip=True))),
        camera=model.camera("top").id,
        side_camera=model.camera("side").id,
    )


def strip_sensor_block(index: CellIndex, sensordata: np.ndarray) -> np.ndarray:
    """(..., slots, 16) view of the strip sensor's values in sensordata (..., nsensordata)."""
    a = index.strip_sensor_adr
    n = index.strip_sensor_slots * VALUES_PER_CONTACT
    return sensordata[..., a : a + n].reshape(*sensordata.shape[:-1], index.strip_sensor_slots, VALUES_PER_CONTACT)
