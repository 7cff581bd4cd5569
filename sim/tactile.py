"""Simulated TakkStrip: 5 barometric taxels, 8 mm apart, in a line along the left pad.

Where the strip sits (docs/design-notes/physics.md): glued along the middle of the left
finger's pad, its rubber band (``GripperConfig.strip_width_m``, 8 mm wide) standing proud of
the pad, so it is that finger's contact surface; the taxels lie on the pad's centre line at
s = -16, -8, 0, 8, 16 mm (s along the tool axis from the pad centre, towards the fingertip:
taxel 0 nearest the palm, taxel 4 nearest the fingertip). The grasp height
(``ProtocolConfig.grasp_height_fraction``) puts the pad centre at mid-height of the object
under the fingers, so a lying bottle, tube or bar presses on the strip's middle taxels.

From contact forces to counts:
1. The strip's contact elements (``sim/gripper.py``: 2 columns x 9 rows of sphere elements,
   4 mm apart along the strip) are the rubber's surface; a MuJoCo contact sensor on their
   body reports every contact's force, torque, position and frame.
2. The rubber over the barometers spreads a load: a taxel at s_k sees an element contact at s
   with weight exp(-(s - s_k)^2 / (2 sigma^2)), sigma = ``spread_sigma_m`` (3 mm: "a point
   load spread over a few millimetres"; published characterisations: responses add
   linearly, so contributions add). The whole band is over the line of barometers, so the
   position across it does not matter.
3. Counts = ``gain`` x ``counts_per_n`` x weighted load, plus seeded Gaussian noise of
   ``noise_n`` newtons (default 0.01 N, the published noise floor), rounded to integers and
   clipped to the 10-bit range [0, 1023]. With noise, readings are clipped at 0, as the
   strip's offset-compensated counts are; without contact a reading is exactly 0 only when
   ``noise_n`` is 0.

Beyond the paper, the same contacts give the strip pad's shear, twist and centre of pressure
(``pad_channels``; ``bayesgrasp.sim.record.PAD_CHANNELS``).
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from bayesgrasp.core import fpmath
from bayesgrasp.core.errors import InputError
from bayesgrasp.sim.gripper import contact_body_name

N_TAXELS = 5
COUNTS_MAX = 1023
SENSOR_FIELDS = ("found", "force", "torque", "pos", "normal", "tangent")  # in MuJoCo's field order
VALUES_PER_CONTACT = 16  # found 1, force 3, torque 3 (contact frame), position 3, normal 3, tangent 3 (world)
_REDUCE_NONE = 0  # contact sensor reduce mode "none": every contact, in the order found


def max_contacts(n_elements: int) -> int:
    """Contact slots of the strip sensor: two per element (an element may touch two geoms at once)."""
    return 2 * int(n_elements)


@dataclass(frozen=True)
class TactileConfig:
    """TakkStrip model.

    pitch_m: taxel spacing [m] (TakkStrip: 8 mm).
    spread_sigma_m: rubber spread of a load along the strip [m].
    counts_per_n: calibration, raw counts per newton of weighted load; the one calibration
      constant of the model, chosen by ``python -m bayesgrasp.benchmarks.tactile_calibration
      --preset paper`` (docs/design-notes/metric_validation.md): 16 since the contact model of
      issue 13 and the fast protocol (20 before; 18 and above saturate a taxel in more than 1 %
      of the images, the strip now carrying all of its finger's load, a lying cylinder's on one
      or two taxels).
    gain: multiplies counts_per_n (1; domain randomisation draws it per scene).
    noise_n: standard deviation of the reading noise [N]; default 0.01 N, the noise floor
      published for these sensors (Tenzer, Jentoft and Howe 2014: "low noise (< 0.01 N)").
    side: the pad carrying the strip ("left").
    """

    pitch_m: float = 0.008
    spread_sigma_m: float = 0.003
    counts_per_n: float = 16.0
    gain: float = 1.0
    noise_n: float = 0.01
    side: str = "left"

    def __post_init__(self) -> None:
        if not self.pitch_m > 0 or not self.spread_sigma_m > 0:
            raise InputError("pitch_m and spread_sigma_m must be > 0")
        if not self.counts_per_n > 0:
            raise InputError(f"counts_per_n must be > 0, got {self.counts_per_n}")
        if not self.gain > 0:
            raise InputError(f"gain must be > 0, got {self.gain}")
        if not self.noise_n >= 0:
            raise InputError(f"noise_n must be >= 0 N, got {self.noise_n}")
        if self.side not in ("left", "right"):
            raise InputError(f"side must be 'left' or 'right', got {self.side!r}")

    @property
    def taxel_s_m(self) -> np.ndarray:
        """(5,) strip coordinates of the taxels [m]."""
        return (np.arange(N_TAXELS) - (N_TAXELS - 1) / 2) * self.pitch_m

    @property
    def counts_per_n_effective(self) -> float:
        """counts_per_n x gain [counts/N]."""
        return self.counts_per_n * self.gain


SENSOR_NAME = "tactile_pad"


def add_strip_sensor(spec: mujoco.MjSpec, cfg: TactileConfig, n_elements: int, prefix: str = "") -> None:
    """The strip's contact sensor: every contact of its contact elements (force, torque, position, frame)."""
    bits = 0
    for name in SENSOR_FIELDS:
        bits |= 1 << int(getattr(mujoco.mjtConDataField, f"mjCONDATA_{name.upper()}"))
    spec.add_sensor(
        name=f"{prefix}{SENSOR_NAME}",
        type=mujoco.mjtSensor.mjSENS_CONTACT,
        objtype=mujoco.mjtObj.mjOBJ_BODY,
        objname=contact_body_name(cfg.side, prefix),
        intprm=[bits, _REDUCE_NONE, max_contacts(n_elements)],
    )


@dataclass(frozen=True)
class StripContacts:
    """The strip pad's contacts in the pad frame; every array has shape (..., C) or (..., C, 3).

    Pad frame (right-handed): e_x across the pad (tool x for the left pad), e_s along it
    towards the fingertip (tool z), e_n = e_x x e_s, the pad normal pointing from the pad into
    the grasp. x_m, s_m: contact positions [m] from the pad centre. force_on_pad_n: the force
    the object exerts on the pad, (e_x, e_s, e_n) components [N] (the object presses the pad
    along -e_n: the e_n component of a compressive contact is negative). torque_n_nm: torsional friction torque the object exerts on the pad about
    e_n [N m]. Empty slots are zero.
    """

    x_m: np.ndarray
    s_m: np.ndarray
    force_on_pad_n: np.ndarray
    torque_n_nm: np.ndarray

    @property
    def normal_n(self) -> np.ndarray:
        """(..., C) compressive normal force on the pad [N], >= 0."""
        return np.maximum(-self.force_on_pad_n[..., 2], 0.0)


def pad_axes(tcp_rot: np.ndarray, side: str) -> np.ndarray:
    """(..., 3, 3) rows e_x, e_s, e_n of the ``side`` pad's frame in world coordinates."""
    sign = 1.0 if side == "left" else -1.0
    e_s = tcp_rot[..., :, 2]
    e_n = -sign * tcp_rot[..., :, 1]
    e_x = np.cross(e_s, e_n)
    return np.stack([e_x, e_s, e_n], axis=-2)


def strip_contacts(sensor: np.ndarray, tcp_pos: np.ndarray, tcp_rot: np.ndarray, side: str) -> StripContacts:
    """The strip's contacts from its sensor values (..., C, 16), TCP position (..., 3) and
    rotation (..., 3, 3).

    MuJoCo's contact sensor reports the force and torque the sensor's body (the strip)
    exerts on the other geom, in a contact frame whose normal points from the strip to it;
    they are turned into world vectors, negated (the object on the pad) and projected onto
    the pad frame.
    """
    sensor = np.asarray(sensor, dtype=float)
    found = sensor[..., 0] > 0
    f_c, tau_c = sensor[..., 1:4], sensor[..., 4:7]
    pos, normal, tangent = sensor[..., 7:10], sensor[..., 10:13], sensor[..., 13:16]
    bitangent = np.cross(normal, tangent)
    f_world = f_c[..., 0:1] * normal + f_c[..., 1:2] * tangent + f_c[..., 2:3] * bitangent
    axes = pad_axes(np.asarray(tcp_rot, dtype=float), side)  # (..., 3, 3)
    force_on_pad = -np.einsum("...ij,...cj->...ci", axes, f_world)
    tau_on_pad = -tau_c[..., 0] * np.einsum("...cj,...j->...c", normal, axes[..., 2, :])
    rel = pos - np.asarray(tcp_pos, dtype=float)[..., None, :]
    x = np.einsum("...cj,...j->...c", rel, axes[..., 0, :])
    s = np.einsum("...cj,...j->...c", rel, axes[..., 1, :])
    f = found[..., None]
    return StripContacts(
        x_m=np.where(found, x, 0.0),
        s_m=np.where(found, s, 0.0),
        force_on_pad_n=np.where(f, force_on_pad, 0.0),
        torque_n_nm=np.where(found, tau_on_pad, 0.0),
    )


def taxel_forces(force_n: np.ndarray, s_m: np.ndarray, cfg: TactileConfig) -> np.ndarray:
    """(..., 5) weighted loads [N] seen by the taxels, from normal forces (..., C) [N] at strip
    coordinates s (..., C) [m] (step 2 of the module docstring)."""
    force_n, s_m = np.asarray(force_n, dtype=float), np.asarray(s_m, dtype=float)
    if force_n.shape[-1] == 0:  # no contact slots at all: nothing pressed
        return np.zeros(force_n.shape[:-1] + (N_TAXELS,))
    w = fpmath.exp(-0.5 * ((s_m[..., None, :] - cfg.taxel_s_m[:, None]) / cfg.spread_sigma_m) ** 2)  # (..., 5, C)
    return np.einsum("...kc,...c->...k", w, force_n)


def load_counts(load_n: np.ndarray, cfg: TactileConfig, rng: np.random.Generator | None = None) -> np.ndarray:
    """Integer raw counts (same shape) from the weighted taxel loads ``load_n`` [N] of ``taxel_forces``:
    gain x ``counts_per_n`` x load, plus ``noise_n`` Gaussian noise [N] (needs ``rng``), rounded and
    clipped to [0, 1023] (step 3 of the module docstring); the calibration re-applies it to saved loads."""
    force = np.asarray(load_n, dtype=float)
    if cfg.noise_n > 0:
        if rng is None:
            raise InputError("tactile counts with noise_n > 0 need a numpy Generator")
        force = force + rng.normal(0.0, cfg.noise_n, size=force.shape)
    counts = np.rint(cfg.counts_per_n_effective * force)
    return np.clip(counts, 0, COUNTS_MAX).astype(np.int32)


def taxel_counts(
    force_n: np.ndarray, s_m: np.ndarray, cfg: TactileConfig, rng: np.random.Generator | None = None
) -> np.ndarray:
    """(..., 5) integer raw counts from contact normal forces (..., C) [N] at strip coordinates (..., C) [m]."""
    return load_counts(taxel_forces(force_n, s_m, cfg), cfg, rng)


def pad_channels(contacts: StripContacts) -> np.ndarray:
    """(..., 4) the strip pad's ``PAD_CHANNELS`` (bayesgrasp.sim.record) from its contacts.

    shear_along_n: sum of the object's forces on the pad along e_s [N] (> 0: dragging the pad
      towards the fingertip, as a held object's weight does in the top-down pose).
    shear_across_n: the same along e_x [N].
    twist_n_mm: moment about the pad normal e_n of the forces and torsional torques the
      object exerts on the pad, taken about the centre of pressure (x_c, s_c) of the normal
      load [N mm]: sum((x - x_c) f_s - (s - s_c) f_x) + sum(tau_n). About the centre of
      pressure, so that a shear across the pad at a contact away from the pad centre adds
      nothing: the moment is the contact's own twist, the load a pivot has to overcome (> 0
      counter-clockwise seen from the object looking at the pad; the weight of an object
      whose centre of mass lies at +x from the grasp twists the pad positively). 0 without load.
    cop_across_mm: the centre of pressure across the pad, x_c [mm]; NaN when the pad carries
      no normal load.
    """
    f = contacts.force_on_pad_n
    fn = contacts.normal_n
    along = f[..., 1].sum(-1)
    across = f[..., 0].sum(-1)
    total = fn.sum(-1)
    loaded = total > 1e-9
    safe = np.where(loaded, total, 1.0)
    x_c = (fn * contacts.x_m).sum(-1) / safe
    s_c = (fn * contacts.s_m).sum(-1) / safe
    dx = contacts.x_m - x_c[..., None]
    ds = contacts.s_m - s_c[..., None]
    twist = np.where(loaded, (dx * f[..., 1] - ds * f[..., 0]).sum(-1) + contacts.torque_n_nm.sum(-1), 0.0)
    cop = np.where(loaded, x_c, np.nan)
    return np.stack([along, across, 1e3 * twist, 1e3 * cop], axis=-1)
