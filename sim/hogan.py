"""Hogan's grasp-quality benchmark in the simulated cell (paper Sec. V.A, after Hogan et al. [6]).

    from bayesgrasp.sim import Cell, Grasp
    from bayesgrasp.sim.hogan import HoganConfig, run_hogan
    cell = Cell([get_object("metal_bar")])
    scene = cell.new_scene(0)
    res = run_hogan(cell, [scene], [Grasp(200, 150, 0)], [0], HoganConfig(max_time_s=60))[0]
    res.record           # the protocol trial, bit-identical to Cell.run_trials
    res.metric           # shake_time_s / max_time_s, in [0, 1]

What is simulated: the protocol of ``sim/protocol.py`` (approach, close, lift, hold, then the
4 actions ee_move_1, ee_move_2, shake_1, shake_2 with their settles), read exactly as
``Cell.run_trials`` reads it (so ``record`` and its tactile image are the same bits), and then
the 4 actions again and again, unchanged: each repetition replays the controls the protocol's
own 4 actions were fed, their measured settles included (so a trial's cycle, ``cycle_s``, is
its own; each cycle starts and ends at the lifted pose), until the grasped object drops or
``max_time_s`` of shaking has passed. The paper: "continued to shake until the object drops or shaking for 300 seconds.
The total shaking time was recorded and divided by 300".

Choices:
- The shaking clock starts at the end of the hold after the lift (row 0 of the tactile image),
  when action 1 starts: the protocol's own 4 actions count as shaking time.
- Drop = the grasped object (the one ``Truth.grasped_object`` names) touches neither pad, the
  contact test ``Truth.held`` uses, and still touches neither ``drop_confirm_s`` (0.5 s) later:
  a pivoting or bouncing object can lose both pads for a moment and be caught again (seen on
  the tennis container), while a dropped one lies on the table 0.1 m below the pads within
  0.15 s. Contact is checked every ``check_interval_s`` of shaking and at the end of every
  action; the drop time is the first check of the loss that was confirmed, at most
  ``check_interval_s`` after the real loss. A loss seen just before ``max_time_s`` is confirmed
  by stepping on past it; a drop confirmed for a loss after ``max_time_s`` does not count. A
  grasp that was never lifted (``Truth.lifted`` False: nothing pinched, or lost during the
  lift) has shaking time 0.
- The time survived is capped at ``max_time_s``; metric = time / max_time_s, in [0, 1].
- The protocol always runs to its end (the record needs all 5 reads), even if max_time_s is
  shorter than the 4 actions; only the shaking clock is capped.
- Trials are stepped together in one ``mujoco.batch.Batch`` by the cell's own stepping loop
  (``bayesgrasp.sim.stepper``): each trial is a ``ProtocolTimeline`` extended with the drop
  checks and the repeated cycle, so only trials still holding their object are stepped and
  the loop ends as soon as every trial has dropped or reached max_time_s. Results do not
  depend on the grouping or the threads.
- During the extra shaking, a MuJoCo warning or a non-finite state makes the Hogan result
  invalid (``hogan_invalid_reason``; shaking time NaN) while the protocol record stays as it
  was. A penetration or speed beyond ``StabilityConfig`` does not stop the shaking: it is
  noted (``stability_note``, the first one) and the trial goes on. Such events come mostly at
  the moment an object slides out past the end of a pad (its hull catches the pad's edge, a
  few mm deep for a step or two) and invalidating them would remove the drops; the benchmark
  reports how many trials carry a note.

Also returned: ``taxel_forces_n``, the (5, 5) weighted taxel loads [N] behind the tactile
image, before calibration, noise and rounding: with ``noise_n = 0`` the counts are exactly
``clip(rint(counts_per_n * taxel_forces_n), 0, 1023)``, so another calibration can be
evaluated without re-simulating (benchmarks/tactile_calibration.py).

Cost (one core, CPU MuJoCo 4.0.1): see docs/design-notes/metric_validation.md.

Why one module of about 470 lines (issue 26): Hogan's benchmark is one timeline subclass
(the shakes after the protocol), its run state and its drop watch, which read each other's
fields step by step; split apart, each would need the others' internals.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass

import mujoco
import mujoco.batch
import numpy as np

from bayesgrasp.core.errors import InputError, check_positive, check_range
from bayesgrasp.sim.cell import Cell
from bayesgrasp.sim.protocol import ACTIONS, READS
from bayesgrasp.sim.reading import SimResult, batch_warning
from bayesgrasp.sim.record import Grasp, Scene, TrialRecord
from bayesgrasp.sim.scene import strip_sensor_block
from bayesgrasp.sim.stepper import NEVER, ProtocolTimeline
from bayesgrasp.sim.tactile import strip_contacts, taxel_forces

PAPER_MAX_TIME_S = 300.0


@dataclass(frozen=True)
class HoganConfig:
    """Hogan's benchmark.

    max_time_s: longest shaking [s] (paper: 300 s); the metric is time survived / max_time_s.
    check_interval_s: period of the drop check [s] (plus one at the end of every action);
      the drop time is late by at most this.
    drop_confirm_s: how long contact must stay lost for a drop [s] (0: the first loss).
    """

    max_time_s: float = PAPER_MAX_TIME_S
    check_interval_s: float = 0.25
    drop_confirm_s: float = 0.5

    def __post_init__(self) -> None:
        check_positive("max_time_s", self.max_time_s, "s")
        check_positive("check_interval_s", self.check_interval_s, "s")
        check_range("drop_confirm_s", self.drop_confirm_s, 0.0, 10.0, "s")
        if self.check_interval_s > self.max_time_s:
            raise InputError(
                f"check_interval_s ({self.check_interval_s:g} s) must not exceed max_time_s ({self.max_time_s:g} s)"
            )

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


@dataclass(frozen=True)
class HoganResult:
    """One grasp under Hogan's benchmark.

    record: the protocol trial (tactile image, truth), as ``Cell.run_trials`` gives it.
    taxel_forces_n: (5, 5) weighted taxel loads [N] at the 5 reads (rows as the tactile image).
    shake_time_s: shaking survived [s], in [0, max_time_s]; NaN if not valid.
    max_time_s: the cap [s].
    dropped: the object dropped before max_time_s (False if never lifted).
    cycles: whole action cycles (4 actions each) survived.
    hogan_invalid_reason: '' or why the extra shaking is not valid (MuJoCo warning, NaN).
    stability_note: '' or the first stability limit exceeded during the extra shaking.
    sim_time_s: simulated time of this trial [s] (protocol + extra shaking).
    cycle_s: duration of this trial's cycle of the 4 actions with their settles [s] (NaN if the
      grasp could not be planned); every repetition replays the protocol's cycle.
    action_ends_s: (4,) when each action of the cycle ended, from the start of action 1 [s].
    """

    record: TrialRecord
    taxel_forces_n: np.ndarray
    shake_time_s: float
    max_time_s: float
    dropped: bool
    cycles: int
    hogan_invalid_reason: str
    stability_note: str
    sim_time_s: float
    cycle_s: float
    action_ends_s: np.ndarray

    @property
    def valid(self) -> bool:
        return bool(self.record.valid) and not self.hogan_invalid_reason

    @property
    def invalid_reason(self) -> str:
        return self.record.invalid_reason or self.hogan_invalid_reason

    @property
    def metric(self) -> float:
        """Hogan's metric: shake_time_s / max_time_s in [0, 1] (NaN if not valid)."""
        return self.shake_time_s / self.max_time_s

    def to_dict(self) -> dict:
        def _f(x: float):
            return None if not math.isfinite(x) else round(float(x), 4)

        return {
            "record": self.record.to_dict(),
            "taxel_forces_n": np.round(self.taxel_forces_n, 6).tolist(),
            "shake_time_s": _f(self.shake_time_s),
            "max_time_s": float(self.max_time_s),
            "hogan_metric": _f(self.metric),
            "dropped": bool(self.dropped),
            "cycles": int(self.cycles),
            "valid": self.valid,
            "invalid_reason": self.invalid_reason,
            "stability_note": self.stability_note,
            "sim_time_s": round(float(self.sim_time_s), 4),
            "cycle_s": _f(self.cycle_s),
            "action_ends_s": [_f(x) for x in self.action_ends_s],
        }


def _forces(cell: Cell, data: mujoco.MjData) -> np.ndarray:
    """(5,) weighted taxel loads [N] of a read; ``data`` has been through mj_forward (_read)."""
    ix = cell.index
    tcp_pos = data.site_xpos[ix.tcp_site]
    tcp_rot = data.site_xmat[ix.tcp_site].reshape(3, 3)
    contacts = strip_contacts(strip_sensor_block(ix, data.sensordata), tcp_pos, tcp_rot, cell.config.tactile.side)
    return taxel_forces(contacts.normal_n, contacts.s_m, cell.config.tactile)


def _boundaries(cycle_steps: int, action_ends: list[int], check_steps: int, start: int, end: int) -> list[int]:
    """Sorted step offsets (from the start of shaking) in (start, end] where the simulation is
    checked: every ``check_steps``, the end of every action of every cycle, and ``end``."""
    marks = set(range(check_steps, end + 1, check_steps))
    for c in range(0, end // cycle_steps + 1):
        marks.update(c * cycle_steps + e for e in action_ends)
    marks.add(end)
    return sorted(m for m in marks if start < m <= end)


def run_hogan(
    cell: Cell,
    scenes: list[Scene],
    grasps: list[Grasp],
    seeds: list[int],
    config: HoganConfig = HoganConfig(),
    nthread: int = 0,
    progress: bool = False,
) -> list[HoganResult]:
    """Run each grasp through the protocol, then keep shaking (see the module docstring).

    scenes[i], grasps[i], seeds[i] and nthread as in ``Cell.run_trials`` (0: this machine's
    CPUs). progress: a tqdm bar over the simulated time of the batch.
    """
    if not (len(scenes) == len(grasps) == len(seeds)):
        raise InputError(
            f"scenes, grasps and seeds must have the same length, got {len(scenes)}, {len(grasps)}, {len(seeds)}"
        )
    t_wall = time.perf_counter()
    n = len(grasps)
    plans, poses, reasons = cell.plan_all(scenes, grasps)
    results: list[HoganResult | None] = [None] * n
    nan55 = np.full((5, 5), np.nan)
    for i in range(n):
        if plans[i] is None:
            rec = cell.invalid_record(grasps[i], poses[i], seeds[i], scenes[i], reasons[i])
            results[i] = HoganResult(
                rec, nan55, float("nan"), config.max_time_s, False, 0, "", "", 0.0, float("nan"), np.full(4, np.nan)
            )
    ok = [i for i in range(n) if plans[i] is not None]
    if ok:
        out = _simulate(
            cell,
            [scenes[i] for i in ok],
            [plans[i] for i in ok],  # type: ignore[misc]
            [seeds[i] for i in ok],
            config,
            nthread,
            progress,
        )
        wall = (time.perf_counter() - t_wall) / len(ok)
        for j, i in enumerate(ok):
            o = out[j]
            rec = cell.record(grasps[i], poses[i], seeds[i], scenes[i], o["res"], wall)
            results[i] = HoganResult(
                rec,
                o["forces"],
                o["shake_time_s"],
                config.max_time_s,
                o["dropped"],
                o["cycles"],
                o["problem"],
                o["note"],
                o["sim_time_s"],
                o["cycle_s"],
                o["action_ends_s"],
            )
    return results  # type: ignore[return-value]


class _HoganTimeline(ProtocolTimeline):
    """The protocol, with drop checks from the start of action 1, then its 4 actions again
    and again (their realized controls, settles included) until a confirmed drop or the cap."""

    def __init__(self, *args, hogan: _HoganRun, **kw):
        super().__init__(*args, **kw)
        self.h = hogan
        self.shake_start = -1  # physics step where action 1 starts
        self.next_check = NEVER
        self.held: dict[int, np.ndarray] = {}  # first-cycle checks: shaking step -> (n_obj,) pad contact
        self.cycle: np.ndarray | None = None
        self.marks: list[int] = []
        self.mark_i = 0
        self.last_step = 0  # shaking steps simulated
        self.drop_obj = -1
        self.stop_reason = ""  # '' or why the extra shaking stopped early (warning / non-finite)
        self.note = ""

    # the protocol part ------------------------------------------------------
    def note_read(self, name: str, t: int, rd) -> None:
        if name == "lift":
            self.shake_start = t
            self.next_check = t + self.h.check_steps
        elif self.shake_start >= 0:
            self.held[t - self.shake_start] = rd.pad_contact.any(axis=1)

    def next_event(self) -> int:
        return min(super().next_event(), self.next_check)

    def on_event(self, t: int) -> None:
        if t == self.next_check:
            if self.cycle is None:  # during the protocol's own 4 actions
                self.held[t - self.shake_start] = self.h.contact(self.sim).pad_contact.any(axis=1)
                self.next_check = t + self.h.check_steps
            else:
                self._extra_check(t)
        if not self.done:
            super().on_event(t)

    def on_protocol_end(self, t: int) -> None:
        h = self.h
        self.next_check = NEVER
        self.last_step = t - self.shake_start
        truth = h.truth(self.sim)
        if h.problems[self.sim] or not truth.lifted:
            self.done = True
            return
        self.drop_obj = h.cell.index.object_names.index(truth.grasped_object)
        for off in sorted(self.held):
            if h.watch.update(self.sim, off, bool(self.held[off][self.drop_obj])):
                self.done = True
                return
        cycle_steps = t - self.shake_start
        ctrl = np.empty((cycle_steps, h.cell.model.nu))
        for a in ACTIONS:
            i = [s.name for s in self.plan.segments].index(a)
            start, length = self.segment_steps[a]
            j = np.arange(length)
            self.segment_controls(i, j, start + j, ctrl[start - self.shake_start : start - self.shake_start + length])
        self.cycle = ctrl
        self.marks = _boundaries(cycle_steps, h.action_ends(self), h.check_steps, cycle_steps, h.end_all(cycle_steps))
        self.mark_i = 0
        self.next_check = self.shake_start + self.marks[0] if self.marks else NEVER
        if not self.marks:
            self.done = True

    # the extra shaking ------------------------------------------------------
    def controls(self, t0: int, out: np.ndarray) -> None:
        if self.cycle is None:
            super().controls(t0, out)
            return
        idx = (t0 - self.shake_start + np.arange(len(out))) % len(self.cycle)
        out[:] = self.cycle[idx]

    def _extra_check(self, t: int) -> None:
        h = self.h
        off = t - self.shake_start
        self.last_step = off
        rd, data = h.contact(self.sim, with_data=True)
        when = f"shaking at {off * h.dt:.2f} s"
        w = batch_warning(h.batch, self.sim, when)
        finite = bool(np.all(np.isfinite(data.qpos)) and np.all(np.isfinite(data.qvel)))
        if w or not finite:
            self.stop_reason = w or f"{rd.problem} during {when}"
            self.done = True
            return
        if rd.problem and not self.note:
            self.note = f"{rd.problem} during {when}"
        if h.watch.update(self.sim, off, bool(rd.pad_contact[self.drop_obj].any())):
            self.done = True
            return
        self.mark_i += 1
        if self.mark_i < len(self.marks):
            self.next_check = self.shake_start + self.marks[self.mark_i]
        elif h.watch.pending[self.sim] >= 0:  # past max_time_s: only confirm a loss seen at the end
            self.next_check = t + h.check_steps
        else:
            self.done = True


class _HoganRun:
    """What the Hogan timelines of one batch share: the cell, the batch, the reads."""

    def __init__(self, cell: Cell, batch: mujoco.batch.Batch, scenes, config: HoganConfig):
        self.cell, self.batch, self.scenes = cell, batch, scenes
        self.dt = cell.model.opt.timestep
        self.n_max = int(round(config.max_time_s / self.dt))
        self.check_steps = max(1, int(round(config.check_interval_s / self.dt)))
        self.watch = _DropWatch(len(scenes), int(round(config.drop_confirm_s / self.dt)))
        self.data = mujoco.MjData(cell.model)
        self.check_rng = np.random.default_rng(0)  # only for the tactile noise of drop checks (unused)
        self.reads: list[dict] = []
        self.problems: list[str] = []

    def end_all(self, cycle_steps: int) -> int:
        return max(self.n_max, cycle_steps)

    def contact(self, sim: int, with_data: bool = False):
        self.batch.get_data(sim, self.data)
        rd = self.cell.reader.read(self.data, self.check_rng)
        return (rd, self.data) if with_data else rd

    def truth(self, sim: int):
        return self.cell.truth(self.reads[sim])[0]

    @staticmethod
    def action_ends(tl: ProtocolTimeline) -> list[int]:
        """Shaking steps (from the start of action 1) at which each action ended."""
        s0 = tl.segment_steps[ACTIONS[0]][0]
        return [tl.segment_steps[a][0] + tl.segment_steps[a][1] - s0 for a in ACTIONS]


def _simulate(cell: Cell, scenes, plans, seeds, config: HoganConfig, nthread: int, progress: bool):
    batch = cell.start_batch(scenes, plans, nthread)
    run = _HoganRun(cell, batch, scenes, config)
    forces: list[dict[str, np.ndarray]] = [{} for _ in plans]
    tls: list[_HoganTimeline] = []

    def after_read(i: int, name: str, t: int, data: mujoco.MjData, rd) -> None:
        forces[i][name] = _forces(cell, data)
        tls[i].note_read(name, t, rd)

    made, reads, problems = cell.protocol_timelines(
        batch, scenes, plans, seeds, after_read=after_read, timeline_cls=_HoganTimeline, hogan=run
    )
    tls.extend(made)
    run.reads, run.problems = reads, problems
    bar = None
    if progress:
        from tqdm import tqdm

        est = (max(p.n_min for p in plans) * cell.config.protocol.control_substeps + run.n_max) * run.dt
        bar = tqdm(total=round(est, 2), unit="sim s", desc=f"Hogan x{len(plans)}", leave=False)
    last = [0]

    def tick(t: int, n_active: int) -> None:
        if bar is not None:
            # refresh=False: tqdm redraws at most every mininterval (0.1 s); a refreshing postfix
            # redrew at every 20 ms check and wrote 1 MB of bars into a minute's log file
            bar.set_postfix(active=n_active, refresh=False)
            bar.update(round((t - last[0]) * run.dt, 2))
            last[0] = t

    cell.drive(batch, tls, tick if bar is not None else None)
    if bar is not None:
        bar.close()

    out = []
    dt = run.dt
    for i, tl in enumerate(tls):
        d = int(run.watch.drop[i])
        cycle_steps = tl.end_step - tl.shake_start if tl.shake_start >= 0 else 0
        truth_lifted = bool(reads[i] and run.truth(i).lifted)
        ran = tl.shake_start + tl.last_step
        if problems[i]:  # the protocol itself was invalid
            t_steps, dropped, ran = -1, False, tl.end_step
        elif tl.stop_reason:
            t_steps, dropped = -1, False
        elif not truth_lifted:
            t_steps, dropped, ran = 0, False, tl.end_step
        elif 0 <= d <= run.n_max:
            t_steps, dropped = d, True
        else:
            t_steps, dropped = run.n_max, False
        res = SimResult(reads[i], problems[i], tl.end_step, tl.segment_steps)
        out.append(
            {
                "res": res,
                "forces": np.stack([forces[i][r] for r in READS]),
                "shake_time_s": round(t_steps * dt, 9) if t_steps >= 0 else float("nan"),
                "dropped": bool(dropped),
                "cycles": int(t_steps // cycle_steps) if t_steps >= 0 and cycle_steps else 0,
                "problem": tl.stop_reason,
                "note": tl.note,
                "sim_time_s": float(ran * dt),
                "cycle_s": cycle_steps * dt,
                "action_ends_s": np.array(run.action_ends(tl), dtype=float) * dt,
            }
        )
    return out


class _DropWatch:
    """Per trial: the first check without pad contact, a drop once contact stays lost for
    ``confirm_steps`` (contact found again clears it)."""

    def __init__(self, nsim: int, confirm_steps: int):
        self.confirm_steps = confirm_steps
        self.pending = np.full(nsim, -1)  # step of the first check of the current loss
        self.drop = np.full(nsim, -1)  # confirmed drop step

    def update(self, i: int, step: int, contact: bool) -> bool:
        """Record a check; True once the drop of trial i is confirmed."""
        if contact:
            self.pending[i] = -1
            return False
        if self.pending[i] < 0:
            self.pending[i] = step
        if step - self.pending[i] >= self.confirm_steps:
            self.drop[i] = self.pending[i]
            return True
        return False
