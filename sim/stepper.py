"""One stepping loop for every batched simulation of the cell: trials and Hogan's benchmark.

Each simulation of a ``mujoco.batch.Batch`` follows its own ``Timeline``: the controls it
is fed and the steps at which something happens to it (a settle check, a read, the next
segment, a video frame, a drop check). ``drive`` steps all unfinished simulations together
up to the earliest event of any of them, hands each simulation its own event, and repeats.
A simulation's controls and events depend only on its own state, and ``Batch`` steps each
simulation independently (bit-identical at any thread count), so a trial gives the same bits
alone, in any batch and with any ``nthread``. When settle lengths are multiples of one check
period (``sim/protocol.py`` rounds them so), all events fall on that period's grid and a
batch needs one ``rollout`` call per check period at most.

``ProtocolTimeline`` runs a ``Plan`` (``sim/protocol.py``): segment by segment, each a
motion and a settle that ends at the first check where the simulation is at rest (or at
its cap), reading at the end of the segments that are read.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import mujoco
import mujoco.batch
import numpy as np

from bayesgrasp.sim.protocol import Plan, ProtocolConfig
from bayesgrasp.sim.scene import CellIndex

NEVER = np.iinfo(np.int64).max


class Timeline:
    """One simulation's schedule (subclass it). ``sim``: its index in the batch."""

    sim: int
    done: bool = False

    def next_event(self) -> int:
        """Physics step (counted from the batch's start) of this simulation's next event."""
        raise NotImplementedError

    def controls(self, t0: int, out: np.ndarray) -> None:
        """Write the controls (n, nu) of physics steps t0 .. t0 + n - 1 into ``out``."""
        raise NotImplementedError

    def on_event(self, t: int) -> None:
        """Handle this simulation's event at step t (it is at ``next_event()``)."""
        raise NotImplementedError


def drive(
    batch: mujoco.batch.Batch, timelines: list[Timeline], nu: int, progress: Callable[[int], None] | None = None
) -> int:
    """Step ``batch`` until every timeline is done; returns the number of rollout calls.

    progress(t, n_active), if given, after every call (t: steps since the start)."""
    t, calls = 0, 0
    active = [tl for tl in timelines if not tl.done]
    while active:
        events = [tl.next_event() for tl in active]
        t1 = min(events)
        if t1 > t:
            n = t1 - t
            ctrl = np.empty((len(active), n, nu))
            for j, tl in enumerate(active):
                tl.controls(t, ctrl[j])
            batch.rollout(n, control=ctrl, record=(), ids=[tl.sim for tl in active])
            calls += 1
            t = t1
            if progress is not None:
                progress(t, len(active))
        for tl, e in zip(active, events):
            if e == t:
                tl.on_event(t)
        active = [tl for tl in active if not tl.done]
    return calls


class RestTest:
    """Whether a simulation has come to rest (``ProtocolConfig``'s settle thresholds).

    ``mark(sim)`` keeps the simulation's positions; ``sim_at_rest(sim, dt_s)`` compares the
    current ones with them and marks again. A simulation is at rest when over those
    ``dt_s`` every arm joint turned less than ``settle_arm_rad_s * dt_s``, both fingers moved
    less than ``settle_finger_m_s * dt_s`` and every object moved less than
    ``settle_object_m_s * dt_s`` and turned less than ``settle_object_rad_s * dt_s``: mean
    speeds over the check period, not the instantaneous velocities. (The grip servo rings
    at the Nyquist frequency while it holds free fingers, about +-0.2 m/s step to step with
    sub-millimetre amplitude, so an instantaneous finger speed says nothing about rest.)
    """

    def __init__(self, model: mujoco.MjModel, index: CellIndex, proto: ProtocolConfig, qpos: np.ndarray):
        self.qpos = qpos  # (nsim, nq), live view of the batch's state rows
        self.arm = np.asarray(index.arm_qpos_adr)
        self.fingers = np.asarray(index.finger_qpos_adr)
        adr = np.asarray(index.object_qpos_adr)
        self.obj_pos = (adr[:, None] + np.arange(3)[None]).ravel()
        self.obj_quat = (adr[:, None] + np.arange(3, 7)[None]).ravel()
        self.n_obj = len(adr)
        self.proto = proto
        self._marks: dict[int, np.ndarray] = {}

    def mark(self, sim: int) -> None:
        self._marks[sim] = self.qpos[sim].copy()

    def __call__(self, sim: int, dt_s: float) -> bool:
        q0, q1, p = self._marks[sim], self.qpos[sim], self.proto
        self.mark(sim)
        if np.abs(q1[self.arm] - q0[self.arm]).max() >= p.settle_arm_rad_s * dt_s:
            return False
        if np.abs(q1[self.fingers] - q0[self.fingers]).max() >= p.settle_finger_m_s * dt_s:
            return False
        d = (q1[self.obj_pos] - q0[self.obj_pos]).reshape(self.n_obj, 3)
        if (d * d).sum(axis=1).max() >= (p.settle_object_m_s * dt_s) ** 2:
            return False
        a, b = q0[self.obj_quat].reshape(self.n_obj, 4), q1[self.obj_quat].reshape(self.n_obj, 4)
        # rotation angle between unit quaternions a and b: 2 acos |<a, b>|
        cos_half = np.abs((a * b).sum(axis=1)).min()
        # math.acos: a scalar, the C library's bits (core/fpmath.py), no array dispatch in this per-check test
        return bool(2.0 * math.acos(min(1.0, float(cos_half))) < p.settle_object_rad_s * dt_s)


class ProtocolTimeline(Timeline):
    """A ``Plan`` run on simulation ``sim`` (see the module docstring).

    at_rest decides a measured settle; on_read(name, t) is called at the end of each read
    segment (a true result ends the protocol there: the caller knows the remaining reads); on_frame(t), if given, every ``frame_steps`` physics steps (a video). After the
    last segment, ``on_protocol_end(t)`` (ends the timeline; subclasses may go on).
    ``segment_steps``: each segment's realized (start, length) in physics steps, by name.
    """

    def __init__(
        self,
        sim: int,
        plan: Plan,
        index: CellIndex,
        substeps: int,
        at_rest: RestTest,
        on_read: Callable[[str, int], None],
        on_frame: Callable[[int], None] | None = None,
        frame_steps: int = 0,
    ):
        self.sim, self.plan, self.sub = sim, plan, substeps
        self.dt_s = plan.dt_s / substeps  # physics timestep [s]
        self.pos_act, self.vel_act, self.grip_act = index.arm_pos_act, index.arm_vel_act, index.grip_act
        self.at_rest, self.on_read = at_rest, on_read
        self.on_frame, self.frame_steps = on_frame, frame_steps
        self.next_frame = frame_steps if on_frame is not None and frame_steps > 0 else NEVER
        self.seg_i, self.seg_start, self.close_start = -1, 0, -1
        self._block_of, self._ctrl_block = -1, np.zeros((0, 0))
        self.segment_steps: dict[str, tuple[int, int]] = {}
        self.protocol_done = False
        self.end_step = 0
        self._enter(0)

    # ------------------------------------------------------------ schedule
    def _enter(self, t: int) -> None:
        """Start the next segment at step t (or finish the protocol)."""
        self.seg_i += 1
        if self.seg_i >= len(self.plan.segments):
            self.protocol_done = True
            self.end_step = t
            self._next = NEVER
            self.on_protocol_end(t)
            return
        seg = self.plan.segments[self.seg_i]
        self.seg_start = t
        if seg.grip_ramp:
            self.close_start = t
        self._next = t + (seg.n_motion + seg.settle_min) * self.sub

    def on_protocol_end(self, t: int) -> None:
        self.done = True

    def next_event(self) -> int:
        return min(self._next, self.next_frame)

    def on_event(self, t: int) -> None:
        if t == self.next_frame:
            self.on_frame(t)
            self.next_frame += self.frame_steps
        if t == self._next:
            self._protocol_event(t)

    def _protocol_event(self, t: int) -> None:
        seg = self.plan.segments[self.seg_i]
        last = self.seg_start + seg.n_max * self.sub
        if seg.settle_max > seg.settle_min:  # a measured settle: checked every period after the minimum
            period = seg.check * self.sub
            first = self.seg_start + (seg.n_motion + seg.settle_min) * self.sub
            if t == first:
                self.at_rest.mark(self.sim)
                self._next = t + period
                return
            if t < last and not self.at_rest(self.sim, period * self.dt_s):
                self._next = min(t + period, last)
                return
        self.segment_steps[seg.name] = (self.seg_start, t - self.seg_start)
        if seg.read and self.on_read(seg.read, t):
            self.seg_i = len(self.plan.segments) - 1  # on_read says the rest is known: stop here
        self._enter(t)

    # ------------------------------------------------------------ controls
    def segment_controls(self, seg_i: int, j: np.ndarray, t_abs: np.ndarray, out: np.ndarray) -> None:
        """Controls of segment ``seg_i`` at its physics steps j (n,) (absolute steps t_abs)."""
        seg = self.plan.segments[seg_i]
        k = j // self.sub
        out[:, :] = 0.0
        out[:, self.pos_act] = seg.q[k]
        out[:, self.vel_act] = seg.qd[k]
        if self.close_start >= 0:  # the close and everything after it
            out[:, self.grip_act] = self.plan.grip_ramp((t_abs - self.close_start) // self.sub)
        else:
            out[:, self.grip_act] = self.plan.grip_open_m

    def _block(self, nu: int) -> np.ndarray:
        """The current segment's controls (n, nu) at every physics step it may last, made once."""
        if self._block_of != self.seg_i:
            seg = self.plan.segments[self.seg_i]
            j = np.arange(seg.n_max * self.sub)
            self._ctrl_block = np.empty((len(j), nu))
            self.segment_controls(self.seg_i, j, self.seg_start + j, self._ctrl_block)
            self._block_of = self.seg_i
        return self._ctrl_block

    def controls(self, t0: int, out: np.ndarray) -> None:
        j = t0 - self.seg_start
        out[:] = self._block(out.shape[1])[j : j + len(out)]


class RecordingTimeline(ProtocolTimeline):
    """A ``ProtocolTimeline`` that keeps every control it serves (``recorded()``: (n, nu)), so
    the realized run can be replayed open loop (``benchmarks/sim_speed.py``)."""

    def __init__(self, *args, **kw):
        super().__init__(*args, **kw)
        self._served: list[np.ndarray] = []

    def controls(self, t0: int, out: np.ndarray) -> None:
        super().controls(t0, out)
        self._served.append(out.copy())

    def recorded(self) -> np.ndarray:
        return np.concatenate(self._served) if self._served else np.zeros((0, 0))
