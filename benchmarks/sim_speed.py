"""Simulation speed: what a labelled grasp costs, measured in one run (issues 2 and 11).

The main figure is the cost of one labelled trial (``Cell.run_trials`` on batches of K
grasps drawn by the dataset sampler: planning, the protocol with its measured settles,
the reads, the truth) in two units of the same compiled models, so that it does not depend
on the machine or its load:

  * bare-``mj_step`` equivalents: the trial's wall time over the time of one bare
    ``mujoco.mj_step`` of the same model from the scene's state with the arm held at home and
    nothing in the gripper (the unit issue 11's 10,700 was measured in; target <= 4000);
  * a fraction of the open-loop rollout of the same protocol: the controls each trial was
    fed (its settles as they were measured) replayed from its start state with
    ``mujoco.batch.Batch.rollout``, no Python between steps, one thread: the same contacts,
    so the fair lower bound (trial / rollout >= 1; the report also gives rollout / trial).

Both are given for the default protocol (``fast``) and the original timing (``full``) on
the same scenes and grasps. Also printed: physics steps per trial, planning ms per trial,
trials/s with 1 and 2 threads, a single trial of the default scene (the 200 g box, centred
grasp) and milliseconds per rendered frame (global RGB, depth and segmentation image; a
side-camera video frame).

    python -m bayesgrasp.benchmarks.sim_speed [--scenes N] [--out results/benchmarks]

Ratios are only meaningful within one run (same machine, same load).
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import platform
import time

import mujoco
import mujoco.batch
import numpy as np

from bayesgrasp.benchmarks.result_file import write_results
from bayesgrasp.core.options import Parser, run_guarded
from bayesgrasp.core.outputs import check_dir

OBJECTS = ("metal_bar", "yogurt")
GRASPS_PER_SCENE = 10


def _time(fn, repeats: int) -> float:
    t = time.perf_counter()
    for _ in range(repeats):
        fn()
    return (time.perf_counter() - t) / repeats


def _bare_step_s(cell, scene, n_steps: int) -> float:
    """Seconds per bare mj_step of the cell's model from the scene's state, arm held at home."""
    from bayesgrasp.sim.cell import STATE_SPEC

    m = cell.model
    d = mujoco.MjData(m)
    mujoco.mj_setState(m, d, scene.state, STATE_SPEC)
    d.ctrl[:] = cell.home_data().ctrl
    t = time.perf_counter()
    mujoco.mj_step(m, d, n_steps)
    return (time.perf_counter() - t) / n_steps


def _workload(n_scenes: int, protocol):
    """(cell, scene, grasps, seeds) per scene: the dataset sampler's grasps, objects alternating."""
    from bayesgrasp.datagen.sampling import SamplingConfig, object_frame, sample_grasps
    from bayesgrasp.sim import Cell, CellConfig, Grasp
    from bayesgrasp.sim.objects.registry import get_object

    cfg = dataclasses.replace(CellConfig(), protocol=protocol)
    cells = {name: Cell([get_object(name)], cfg) for name in OBJECTS}
    out = []
    for s in range(n_scenes):
        cell = cells[OBJECTS[s % len(OBJECTS)]]
        scene = cell.new_scene(1000 + s)
        rng = np.random.default_rng(s)
        uva = sample_grasps(object_frame(scene.object_mask, 1), GRASPS_PER_SCENE, rng, SamplingConfig(), 400, 300)
        grasps = [Grasp(float(u), float(v), float(a)) for u, v, a in uva]
        out.append((cell, scene, grasps, list(range(s * GRASPS_PER_SCENE, (s + 1) * GRASPS_PER_SCENE))))
    return out


def labelled_cost(n_scenes: int, protocol, repeats: int = 2) -> dict:
    """Cost of labelled trials of ``protocol`` in bare-step and open-loop-rollout units.

    Each scene's trials, its open-loop rollout and its bare steps are timed ``repeats`` times,
    interleaved, and the fastest of each is kept: a shared or virtual machine's speed drifts by
    tens of percent within a minute, and the minimum is the measurement least disturbed by it."""
    work = _workload(n_scenes, protocol)
    for cell, scene, grasps, seeds in work[: len(OBJECTS)]:  # warm-up: allocations, caches
        cell.run_trials([scene] * 2, grasps[:2], seeds[:2])
    t_trials, t_bare_equiv, t_roll, t_plan, steps, n, t_threads = 0.0, 0.0, 0.0, 0.0, 0, 0, 0.0
    for cell, scene, grasps, seeds in work:
        k = len(grasps)
        plans, _, _ = cell.plan_all([scene] * k, grasps)
        ok = [i for i, p in enumerate(plans) if p is not None]
        ctrl = cell.open_loop_controls([scene] * len(ok), [plans[i] for i in ok], [seeds[i] for i in ok])
        starts = [cell.start_state(scene, plans[i]) for i in ok]
        best = {"trial": math.inf, "threads": math.inf, "plan": math.inf, "roll": math.inf, "bare": math.inf}
        for _ in range(repeats):
            t = time.perf_counter()
            recs = cell.run_trials([scene] * k, grasps, seeds, nthread=1)
            best["trial"] = min(best["trial"], time.perf_counter() - t)
            t = time.perf_counter()
            cell.run_trials([scene] * k, grasps, seeds, nthread=2)
            best["threads"] = min(best["threads"], time.perf_counter() - t)
            t = time.perf_counter()
            cell.plan_all([scene] * k, grasps)
            best["plan"] = min(best["plan"], time.perf_counter() - t)
            b = mujoco.batch.Batch(cell.model, nsim=len(ok), nthread=1)
            for j, st in enumerate(starts):
                b.state[j] = st
            t = time.perf_counter()
            for j, c in enumerate(ctrl):  # each trial's own length: one call each, no padding
                b.rollout(len(c), control=c[None], record=(), ids=[j])
            best["roll"] = min(best["roll"], time.perf_counter() - t)
            n_steps = sum(r.n_steps for r in recs)
            best["bare"] = min(best["bare"], _bare_step_s(cell, scene, max(2000, n_steps // k)))
        t_trials += best["trial"]
        t_threads += best["threads"]
        t_plan += best["plan"]
        t_roll += best["roll"]
        t_bare_equiv += k * best["bare"]
        steps += n_steps
        n += k
    per_trial = t_trials / n
    return {
        "protocol": dataclasses.asdict(protocol),
        "trials": n,
        "steps_per_trial": steps / n,
        "sim_time_per_trial_s": steps / n * work[0][0].model.opt.timestep,
        "ms_per_trial": 1e3 * per_trial,
        "trials_per_s_1_thread": n / t_trials,
        "trials_per_s_2_threads": n / t_threads,
        "planning_ms_per_trial": 1e3 * t_plan / n,
        "bare_step_equivalents_per_trial": t_trials / t_bare_equiv,
        "open_loop_rollout_ms_per_trial": 1e3 * t_roll / n,
        "trial_over_open_loop_rollout": t_trials / t_roll,
        "open_loop_rollout_over_trial": t_roll / t_trials,
    }


def default_scene(trials: int, frames: int) -> dict:
    """The default scene's single-trial figures and the rendering times."""
    from bayesgrasp.sim import Cell, CellConfig, Grasp
    from bayesgrasp.sim.cell import STATE_SPEC
    from bayesgrasp.sim.objects.registry import get_object

    cell = Cell([get_object("box")], CellConfig())
    scene = cell.new_scene(0, np.array([[0.5, 0.0, 0.0]]))
    grasp = Grasp(199.5, 149.5, 90.0)
    cell.run_trial(scene, grasp, seed=0)  # warm-up
    single_s, bare = math.inf, math.inf
    for i in range(trials):  # the fastest of each, interleaved (see labelled_cost)
        t = time.perf_counter()
        rec = cell.run_trial(scene, grasp, seed=i)
        single_s = min(single_s, time.perf_counter() - t)
        bare = min(bare, _bare_step_s(cell, scene, rec.n_steps))
    n_steps = rec.n_steps
    m = cell.model
    d = mujoco.MjData(m)
    mujoco.mj_setState(m, d, scene.state, STATE_SPEC)
    mujoco.mj_forward(m, d)
    cell.render_top(d)  # warm-up (GL context)
    top = 1e3 * _time(lambda: cell.render_top(d), frames)
    cell.render_side(d)
    side = 1e3 * _time(lambda: cell.render_side(d), frames)
    return {
        "steps_per_trial": n_steps,
        "sim_time_per_trial_s": n_steps * m.opt.timestep,
        "trials_per_s_single": 1.0 / single_s,
        "bare_step_equivalents_single": single_s / bare,
        "realtime_factor": n_steps * m.opt.timestep / single_s,
        "global_rgb_depth_mask_ms": top,
        "side_video_frame_ms": side,
    }


def run(scenes: int = 6, trials: int = 4, frames: int = 20, repeats: int = 2) -> dict:
    from bayesgrasp.sim.protocol import PROTOCOLS

    return {
        "machine": platform.processor() or platform.machine(),
        "mujoco": mujoco.__version__,
        "objects": list(OBJECTS),
        "grasps_per_scene": GRASPS_PER_SCENE,
        "labelled": {name: labelled_cost(scenes, proto, repeats) for name, proto in PROTOCOLS.items()},
        "default_scene": default_scene(trials, frames),
    }


def main(argv: list[str] | None = None) -> int:
    p = Parser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--scenes", type=int, default=6, help=f"scenes of {GRASPS_PER_SCENE} sampled grasps (default 6)")
    p.add_argument("--trials", type=int, default=4, help="single trials of the default scene timed (default 4)")
    p.add_argument(
        "--repeats", type=int, default=2, help="timings of each scene, interleaved; the fastest is kept (default 2)"
    )
    p.add_argument("--out", default="results/benchmarks", help="folder for sim_speed.json")
    a = p.parse_args(argv)
    if a.scenes < 1 or a.trials < 1 or a.repeats < 1:
        p.error(f"--scenes, --trials and --repeats must be >= 1, got {a.scenes}, {a.trials}, {a.repeats}")

    def body() -> int:
        out = check_dir(a.out)  # refused now, not after minutes of measuring
        res = run(a.scenes, a.trials, repeats=a.repeats)
        print(
            f"labelled trials: {a.scenes} scenes x {GRASPS_PER_SCENE} sampled grasps ({', '.join(OBJECTS)}), "
            "batched, 1 thread; units of the same compiled models"
        )
        print(f"{'':<44}{'fast (default)':>16}{'full':>12}")
        rows = [
            ("physics steps per trial", "steps_per_trial", "{:,.0f}"),
            ("simulated s per trial", "sim_time_per_trial_s", "{:.2f}"),
            ("bare mj_step equivalents per trial", "bare_step_equivalents_per_trial", "{:,.0f}"),
            ("trial / open-loop rollout (cost)", "trial_over_open_loop_rollout", "{:.2f}"),
            ("open-loop rollout / trial (of the bound)", "open_loop_rollout_over_trial", "{:.2f}"),
            ("ms per trial", "ms_per_trial", "{:.1f}"),
            ("planning ms per trial", "planning_ms_per_trial", "{:.2f}"),
            ("trials/s, 1 thread", "trials_per_s_1_thread", "{:.2f}"),
            ("trials/s, 2 threads", "trials_per_s_2_threads", "{:.2f}"),
        ]
        lab = res["labelled"]
        for label, key, fmt in rows:
            print(f"{label:<44}{fmt.format(lab['fast'][key]):>16}{fmt.format(lab['full'][key]):>12}")
        d = res["default_scene"]
        print(
            f"default scene (box, centred grasp): {d['steps_per_trial']} steps = {d['sim_time_per_trial_s']:.2f} s "
            f"simulated, {d['trials_per_s_single']:.2f} trials/s alone ({d['bare_step_equivalents_single']:,.0f} "
            f"bare-step equivalents), real-time x{d['realtime_factor']:.1f}"
        )
        print(f"{'ms per global image (RGB+depth+mask)':<44}{d['global_rgb_depth_mask_ms']:>16.1f}")
        print(f"{'ms per side video frame (480x360)':<44}{d['side_video_frame_ms']:>16.1f}")
        write_results(out, "sim_speed.json", a, res)
        return 0

    return run_guarded("python -m bayesgrasp.benchmarks.sim_speed", body)


if __name__ == "__main__":
    raise SystemExit(main())
