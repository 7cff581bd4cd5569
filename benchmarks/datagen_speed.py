"""Dataset-factory speed and memory, measured in one run (issues 5 and 11).

Prints and saves (``OUT/datagen_speed.json``):

* end-to-end labelled trials per second of ``bayesgrasp.datagen.generate`` (placement, settling, the
  global RGB-D image, sampling, the batched trials, scoring, shard files, the merge), wall
  clock around the whole call, 40 trials (``--quick``) or 1000: with 1 worker (in this
  process) and a pool of 2 worker processes, one simulation thread each, both *cold* (the
  run starts and stops its own pool: process start, imports, compiling the cells, opening
  the renderers are in the time) and *warm* (the engine's pool started and warmed before
  the clock, as one engine serving many runs is; the start time is reported); and 1 worker
  with 2 threads (warm). Every run must give the same file (checked by its SHA-256);
* the bare-physics bound: the same compiled model stepped by ``mujoco.batch.Batch.rollout``
  for the same number of physics steps per trial, no Python between steps, one thread,
  (a) zero controls and (b) the trials' own open-loop controls (same contacts), measured
  before and after the end-to-end runs (the faster counts); the ratio
  of end-to-end trials/s to this bound (1 worker vs 1 thread; 2 workers vs 2 x the bound);
* peak memory (maximum RSS) of a whole ``bayesgrasp.datagen.generate`` run in a fresh process for
  100 and for 1000 trials (``--quick``: 100 and 300): it must not grow with the trial count.

    python -m bayesgrasp.benchmarks.datagen_speed [--quick] [--out results/benchmarks]

Ratios are meaningful only within one run (same machine, same load).
"""

from __future__ import annotations

import argparse
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from bayesgrasp.benchmarks.result_file import write_results
from bayesgrasp.core.options import Parser, run_guarded
from bayesgrasp.core.outputs import check_dir
from bayesgrasp.core.provenance import file_sha256

OBJECTS = ("metal_bar", "yogurt")
GRASPS_PER_SCENE = 10


def _config(n_trials: int):
    from bayesgrasp.datagen.config import DatagenConfig

    return DatagenConfig(
        objects=OBJECTS,
        grasps_per_object=n_trials // len(OBJECTS),
        grasps_per_scene=GRASPS_PER_SCENE,
        scenes_per_shard=1,
        seed=0,
    )


def end_to_end(n_trials: int, workers: int, folder: Path, threads: int = 1, warm: bool = False) -> dict:
    """One ``generate`` run, wall clock around the call. warm: the engine (its worker pool,
    compiled cells and renderers) is opened and warmed before the clock starts, as a pool
    serving many runs is; cold: the run opens and closes its own."""
    from bayesgrasp.datagen.config import RunOptions
    from bayesgrasp.datagen.engines import open_engine
    from bayesgrasp.datagen.factory import generate

    cfg = _config(n_trials)
    opts = RunOptions(workers=workers, threads=threads, progress=False)
    out = folder / f"e2e_w{workers}_t{threads}_{'warm' if warm else 'cold'}.h5"
    cpu0 = _cpu_s()
    if warm:
        t = time.perf_counter()
        with open_engine(cfg, opts) as engine:
            engine.wait_ready()
            start_s = time.perf_counter() - t
            t = time.perf_counter()
            s = generate(cfg, out, opts, overwrite=True, engine=engine)
            wall = time.perf_counter() - t
    else:
        start_s = float("nan")
        t = time.perf_counter()
        s = generate(cfg, out, opts, overwrite=True)
        wall = time.perf_counter() - t
    cpu = _cpu_s() - cpu0  # this process and its finished worker processes (warm: start included)
    return {
        "cpu_s": cpu,
        "cores_used": cpu / (wall + (0.0 if np.isnan(start_s) else start_s)),
        "workers": workers,
        "threads_per_worker": threads,
        "warm": warm,
        "engine_start_s": start_s,
        "trials": s.trials_run,
        "wall_s": wall,
        "trials_per_s": s.trials_run / wall,
        "worker_peak_rss_mib": s.peak_worker_rss_kib / 1024,
        "class_counts": list(s.class_counts),
        "file_sha256": file_sha256(out),
    }


def _cpu_s() -> float:
    """CPU seconds (user + system) of this process and of its waited-for children so far."""
    import resource

    a, b = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return a.ru_utime + a.ru_stime + b.ru_utime + b.ru_stime


def bare_physics(k: int = GRASPS_PER_SCENE) -> dict:
    """Trials/s of ``Batch.rollout`` over the same steps as a trial, zero and open-loop controls."""
    import mujoco
    import mujoco.batch

    from bayesgrasp.datagen.plan import scene_specs
    from bayesgrasp.datagen.sampling import object_frame, sample_grasps
    from bayesgrasp.sim import Cell, Grasp
    from bayesgrasp.sim.objects.registry import get_object

    cfg = _config(2 * k)
    spec = scene_specs(cfg)[0]
    cell = Cell([get_object(n) for n in spec.object_names], cfg.cell)
    scene = cell.new_scene(spec.placement_seed(cfg.seed, 0))
    uva = sample_grasps(object_frame(scene.object_mask, 1), k, spec.grasp_rng(cfg.seed), cfg.sampling, 400, 300)
    grasps = [Grasp(float(u), float(v), float(a)) for u, v, a in uva]
    plans = [cell.plan(scene, g)[0] for g in grasps]
    seeds = list(range(k))
    # the trials' own controls, their settles as measured; each trial is replayed for its own length
    ctrl = cell.open_loop_controls([scene] * k, plans, seeds)
    n_steps = int(np.mean([len(c) for c in ctrl]))
    out = {"steps_per_trial": n_steps, "nsim": k}
    for name in ("zero_control", "open_loop_control"):
        b = mujoco.batch.Batch(cell.model, nsim=k, nthread=1)
        for i in range(k):
            b.state[i] = cell.start_state(scene, plans[i])
        t = time.perf_counter()
        for i, c in enumerate(ctrl):
            b.rollout(len(c), control=(np.zeros_like(c) if name == "zero_control" else c)[None], record=(), ids=[i])
        out[f"{name}_trials_per_s"] = k / (time.perf_counter() - t)
    t = time.perf_counter()
    cell.run_trials([scene] * k, grasps, list(range(k)), nthread=1)
    out["run_trials_trials_per_s"] = k / (time.perf_counter() - t)  # Python control + reads, no scene/image/IO
    return out


def peak_memory(n_trials: int, folder: Path) -> dict:
    """Max RSS of a fresh process running ``bayesgrasp.datagen.generate`` with 1 worker (all work in it).

    The child is this module (``--memory-child``), not the ``bayesgrasp`` command: building the
    command's parser imports torch for ``bayesgrasp train`` (about 0.7 GB more RSS)."""
    out = folder / f"mem_{n_trials}.h5"
    cmd = [sys.executable, "-m", "bayesgrasp.benchmarks.datagen_speed", "--memory-child", str(n_trials), str(out)]
    t = time.perf_counter()
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _, status, usage = os.wait4(p.pid, 0)
    if os.waitstatus_to_exitcode(status) != 0:
        raise RuntimeError(f"datagen run failed: {p.stderr.read().decode()}")
    return {
        "trials": _config(n_trials).n_grasps,
        "peak_rss_mib": usage.ru_maxrss / 1024,
        "wall_s": time.perf_counter() - t,
        "file_mib": out.stat().st_size / 2**20,
    }


def _memory_child(n_trials: int, out: str) -> None:
    from bayesgrasp.datagen.config import RunOptions
    from bayesgrasp.datagen.factory import generate

    generate(_config(n_trials), out, RunOptions(workers=1, progress=False), overwrite=True)


RUNS = ((1, 1, False), (2, 1, False), (1, 1, True), (2, 1, True), (1, 2, True))
"""(workers, threads per worker, warm) of the end-to-end runs."""


def run(quick: bool) -> dict:
    import mujoco

    n_speed = 40 if quick else 1000
    n_mem = (100, 300) if quick else (100, 1000)
    with tempfile.TemporaryDirectory(prefix="datagen_speed_") as tmp:
        folder = Path(tmp)
        before = bare_physics()
        e2e = [end_to_end(n_speed, w, folder, threads, warm) for w, threads, warm in RUNS]
        after = bare_physics()
        mem = [peak_memory(n, folder) for n in n_mem]
    # the bound: the faster of the two measurements (before and after), per quantity
    bare = {k: max(before[k], after[k]) for k in before}
    bare["measured_before"], bare["measured_after"] = before, after
    for r in e2e:
        cores = r["workers"] * r["threads_per_worker"]
        r["ratio_to_bare_zero_control"] = r["trials_per_s"] / (cores * bare["zero_control_trials_per_s"])
        r["ratio_to_bare_open_loop"] = r["trials_per_s"] / (cores * bare["open_loop_control_trials_per_s"])
        r["ratio_to_run_trials"] = r["trials_per_s"] / (cores * bare["run_trials_trials_per_s"])

    def rate(w: int, t: int, warm: bool) -> float:
        return next(
            r["trials_per_s"] for r in e2e if (r["workers"], r["threads_per_worker"], r["warm"]) == (w, t, warm)
        )

    return {
        "machine": platform.processor() or platform.machine(),
        "cpu_count": os.cpu_count(),
        "mujoco": mujoco.__version__,
        "objects": list(OBJECTS),
        "grasps_per_scene": GRASPS_PER_SCENE,
        "trials_per_speed_run": n_speed,
        "bare_physics": bare,
        "end_to_end": e2e,
        "speedup_2_workers_over_1_cold": rate(2, 1, False) / rate(1, 1, False),
        "speedup_2_workers_over_1_warm": rate(2, 1, True) / rate(1, 1, True),
        "speedup_2_threads_over_1_warm": rate(1, 2, True) / rate(1, 1, True),
        "same_file_for_every_run": len({r["file_sha256"] for r in e2e}) == 1,
        "peak_memory": mem,
        "memory_growth_ratio": mem[1]["peak_rss_mib"] / mem[0]["peak_rss_mib"],
    }


def main(argv: list[str] | None = None) -> int:
    p = Parser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument(
        "--quick", action="store_true", help="40 trials per speed run (default 1000), memory at 100 and 300 trials"
    )
    p.add_argument("--out", default="results/benchmarks", help="folder for datagen_speed.json")
    p.add_argument("--memory-child", nargs=2, metavar=("N", "PATH"), help=argparse.SUPPRESS)
    a = p.parse_args(argv)
    if a.memory_child:
        _memory_child(int(a.memory_child[0]), a.memory_child[1])
        return 0

    def body() -> int:
        out = check_dir(a.out)  # refused now, not after minutes of measuring
        res = run(a.quick)
        b = res["bare_physics"]
        print(
            f"objects {', '.join(res['objects'])}; {b['steps_per_trial']} physics steps per trial; "
            f"{res['cpu_count']} CPUs (shared machines: ratios only within this run)"
        )
        print(f"{'':<44}{'trials/s':>10}{'/ bare 0-ctrl':>15}{'/ bare open-loop':>18}")
        print(f"{'bare Batch.rollout, zero control, 1 thread':<44}{b['zero_control_trials_per_s']:>10.2f}")
        print(f"{'bare Batch.rollout, open-loop control':<44}{b['open_loop_control_trials_per_s']:>10.2f}")
        print(f"{'Cell.run_trials (batch of ' + str(b['nsim']) + ')':<44}{b['run_trials_trials_per_s']:>10.2f}")
        for r in res["end_to_end"]:
            label = (
                f"datagen, {r['workers']} worker(s) x {r['threads_per_worker']} thread(s), "
                f"{'warm' if r['warm'] else 'cold'}, {r['trials']} trials"
            )
            print(
                f"{label:<44}{r['trials_per_s']:>10.2f}{r['ratio_to_bare_zero_control']:>15.2f}"
                f"{r['ratio_to_bare_open_loop']:>18.2f}"
            )
        starts = ", ".join(f"{r['engine_start_s']:.1f}" for r in res["end_to_end"] if r["warm"])
        print(
            "(bounds: the faster of two measurements, before and after the end-to-end runs; ratios are against "
            "(workers x threads) x the one-thread bound; warm: the engine's pool started and warmed before the clock, "
            f"which took {starts} s)"
        )
        print(
            "cores the runs got (CPU s / wall s; a loaded machine gives 2 workers less than 2): "
            + ", ".join(
                f"{r['workers']}x{r['threads_per_worker']} {'warm' if r['warm'] else 'cold'} {r['cores_used']:.2f}"
                for r in res["end_to_end"]
            )
        )
        print(
            f"2 workers over 1: x{res['speedup_2_workers_over_1_cold']:.2f} cold (pool start included), "
            f"x{res['speedup_2_workers_over_1_warm']:.2f} warm; 2 threads over 1 (one worker, warm): "
            f"x{res['speedup_2_threads_over_1_warm']:.2f}; the same file from every run: {res['same_file_for_every_run']}"
        )
        for m in res["peak_memory"]:
            print(
                f"peak RSS, bayesgrasp.datagen.generate, 1 worker, {m['trials']:>5} trials: {m['peak_rss_mib']:7.0f} MiB"
                f"  ({m['wall_s']:.0f} s, file {m['file_mib']:.1f} MiB)"
            )
        print(
            f"memory growth {res['peak_memory'][0]['trials']} -> {res['peak_memory'][1]['trials']} trials: "
            f"x{res['memory_growth_ratio']:.3f}"
        )
        write_results(out, "datagen_speed.json", a, res)
        return 0

    return run_guarded("python -m bayesgrasp.benchmarks.datagen_speed", body)


if __name__ == "__main__":
    raise SystemExit(main())
