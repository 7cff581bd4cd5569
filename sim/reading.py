"""Reading a simulation at a read point of the protocol (issue 26: Cell's reading, as public API):
``Reader.read`` forwards a copy of the state and gives a ``SimRead`` (tactile counts and loads,
pad channels, poses, pad contacts, stability problems); ``SimResult`` is what stepping one trial
through the protocol gives (its reads by name, problem, steps and segment steps), from which
``Cell.record`` builds the ``TrialRecord``; ``batch_warning`` names MuJoCo's warnings of a batch's
simulation."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import mujoco
import mujoco.batch
import numpy as np

from bayesgrasp.sim.protocol import READS
from bayesgrasp.sim.scene import CellIndex, strip_sensor_block
from bayesgrasp.sim.tactile import (
    VALUES_PER_CONTACT,
    TactileConfig,
    load_counts,
    pad_channels,
    strip_contacts,
    taxel_forces,
)


@dataclass(frozen=True)
class StabilityConfig:
    """Limits beyond which a trial is declared unstable (never a valid sample).

    max_penetration_m: deepest allowed contact penetration [m].
    max_speed_m_s: fastest allowed object speed at a read [m/s].
    """

    max_penetration_m: float = 0.005
    max_speed_m_s: float = 10.0


@dataclass
class SimRead:
    """What one read of one simulation gives: the strip's counts and loads, the pad channels, the
    TCP and object poses, which object touches which pad, and the first instability seen ('')."""

    counts: np.ndarray
    taxel_forces_n: np.ndarray  # (5,) weighted taxel loads [N] behind counts (before gain, noise, rounding)
    pad_channels: np.ndarray  # (4,) PAD_CHANNELS of the strip pad
    tcp_pos: np.ndarray
    tcp_rot: np.ndarray
    obj_pos: np.ndarray  # (n_obj, 3)
    obj_rot: np.ndarray  # (n_obj, 3, 3)
    pad_contact: np.ndarray  # (n_obj, 2) bool: object touches left / right pad
    problem: str


@dataclass(frozen=True)
class SimResult:
    """One trial stepped through the protocol: its reads by read name, the first problem ('' when
    valid), the steps it ran and each segment's (first step, steps)."""

    reads: dict[str, SimRead]
    problem: str
    n_steps: int
    segments: dict[str, tuple[int, int]]
    off_target: str = ""
    """The object the fingers closed on instead of the trial's target when the trial was stopped
    at its close for it (``Cell.run_trials(targets=...)``), '' otherwise."""


class Reader:
    """Reads the simulations of one compiled cell (``model``, its ``index``)."""

    def __init__(self, model: mujoco.MjModel, index: CellIndex, tactile: TactileConfig, stability: StabilityConfig):
        self.model, self.index, self.tactile, self.stability = model, index, tactile, stability
        self.geom_object = np.full(model.ngeom, -1, dtype=int)  # geom -> object (0-based), -1 none
        for k, b in enumerate(index.object_bodies):
            self.geom_object[model.geom_bodyid == b] = k
        self.pad_side = np.full(model.ngeom, -1, dtype=int)  # contact elements -> 0 left, 1 right
        for side, elements in enumerate(index.pad_element_geoms):
            self.pad_side[elements] = side
        self.floor_geom = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "floor")

    def read(self, d: mujoco.MjData, rng: np.random.Generator) -> SimRead:
        """Read ``d`` (a copy of a simulation's state: forwarded here, nothing else changes)."""
        m, ix = self.model, self.index
        # The forces a read reports come from the soft contact solution at the current state,
        # without the noslip post-processor the steps use: noslip removes slip but leaves the
        # friction forces of a statically indeterminate grasp (two pads, many elements) in an
        # arbitrary split (measured: 5 N of shear and 80 N mm of twist locked in on a 218 g bar),
        # while the regularised solution shares them by compliance, as elastic rubber does.
        # ``d`` is a copy of the simulation's state (``Batch.get_data``): reading changes nothing.
        noslip = m.opt.noslip_iterations
        m.opt.noslip_iterations = 0
        try:
            mujoco.mj_forward(m, d)
        finally:
            m.opt.noslip_iterations = noslip
        tcp_pos = d.site_xpos[ix.tcp_site].copy()
        tcp_rot = d.site_xmat[ix.tcp_site].reshape(3, 3).copy()
        tactile = self.tactile
        contacts = strip_contacts(strip_sensor_block(ix, d.sensordata), tcp_pos, tcp_rot, tactile.side)
        forces = taxel_forces(contacts.normal_n, contacts.s_m, tactile)
        counts = load_counts(forces, tactile, rng if tactile.noise_n > 0 else None)
        channels = pad_channels(contacts)
        n_obj = len(ix.object_bodies)
        pad_contact = np.zeros((n_obj, 2), dtype=bool)
        problem = ""
        ncon = d.ncon
        if ncon:
            geoms = d.contact.geom[:ncon]
            for g1, g2 in geoms:
                for a, b in ((g1, g2), (g2, g1)):
                    if self.pad_side[a] >= 0 and self.geom_object[b] >= 0:
                        pad_contact[self.geom_object[b], self.pad_side[a]] = True
            # contacts with the floor are left out: an object that fell off the table lands
            # there at up to 4 m/s and sinks in for a moment, but it is out of the cell and
            # touches nothing the trial measures
            dist = np.where((geoms == self.floor_geom).any(axis=1), np.inf, d.contact.dist[:ncon])
            deepest = int(np.argmin(dist))
            depth = -float(dist[deepest])
            if depth > self.stability.max_penetration_m:
                g1, g2 = (mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, int(g)) or f"geom {g}" for g in geoms[deepest])
                problem = (
                    f"contact penetration {depth * 1e3:.1f} mm ({g1} / {g2}) exceeds "
                    f"{self.stability.max_penetration_m * 1e3:.1f} mm"
                )
        if not (np.all(np.isfinite(d.qpos)) and np.all(np.isfinite(d.qvel))):
            problem = "non-finite state (NaN or inf) in the simulation"
        else:
            speeds = [np.linalg.norm(d.qvel[a : a + 3]) for a in ix.object_dof_adr]
            if max(speeds) > self.stability.max_speed_m_s:
                problem = f"object speed {max(speeds):.1f} m/s exceeds {self.stability.max_speed_m_s:g} m/s"
        obj_pos = d.xpos[ix.object_bodies].copy()
        obj_rot = d.xmat[ix.object_bodies].reshape(-1, 3, 3).copy()
        return SimRead(counts, forces, channels, tcp_pos, tcp_rot, obj_pos, obj_rot, pad_contact, problem)

    def empty_read(self, close: SimRead, rng: np.random.Generator) -> SimRead:
        """A later read of a trial that closed on nothing (``ProtocolConfig.stop_empty_close``):
        no contact, so the strip reads its noise alone (drawn as ``read`` draws it); the poses are
        the close read's (the truth of a trial that grasped nothing reads none of them)."""
        tactile = self.tactile
        nothing = strip_contacts(
            np.zeros((self.index.strip_sensor_slots, VALUES_PER_CONTACT)), close.tcp_pos, close.tcp_rot, tactile.side
        )
        forces = taxel_forces(nothing.normal_n, nothing.s_m, tactile)
        counts = load_counts(forces, tactile, rng if tactile.noise_n > 0 else None)
        return dataclasses.replace(
            close, counts=counts, taxel_forces_n=forces, pad_channels=pad_channels(nothing), problem=""
        )


def pad_channel_rows(reads: dict) -> np.ndarray:
    """(5, 4) float32 ``PAD_CHANNELS`` of the strip pad at the 5 reads (rows as the tactile image)."""
    return np.stack([reads[r].pad_channels for r in READS]).astype(np.float32)


def batch_warning(batch: mujoco.batch.Batch, i: int, when: str) -> str:
    """'' or the MuJoCo warnings simulation i of ``batch`` has raised, named, during ``when``."""
    warn = np.asarray(batch.warning)
    w = warn[i].reshape(-1, 2)[:, 0] if warn.ndim > 1 else np.zeros(1)
    if np.any(w > 0):
        names = [mujoco.mjtWarning(k).name for k in np.nonzero(w)[0]]
        return f"MuJoCo warning {', '.join(names)} during {when}"
    return ""
