"""``run_table1``: every set, object group and scene of a Table I run (the protocol is the
package docstring's)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from bayesgrasp.benchmarks.table1.config import LEARNED_POLICIES, SETS, SUCCESS_SCORE, Table1Config
from bayesgrasp.benchmarks.table1.policies import GraspTuple, Policy, PolicyFn, SceneView, attribute, make_policies
from bayesgrasp.benchmarks.table1.result import Attempt, Table1Result
from bayesgrasp.benchmarks.table1.scheduling import (
    TargetSchedule,
    cell_config,
    scene_seeds,
    set_objects,
    set_seed_sequences,
)
from bayesgrasp.core.errors import InputError, SimulationError, check_count

if TYPE_CHECKING:
    from bayesgrasp.benchmarks.policies import LearnedSource


def default_processes() -> int:
    """Table I's processes when the user names none: one per set (2) where the machine has two
    CPUs or more (each set's trials then run on half the CPUs), else 1."""
    import os

    return 2 if (os.cpu_count() or 1) >= 2 else 1


def run_table1(
    config: Table1Config,
    learned: dict[str, PolicyFn] | LearnedSource | None = None,
    extra_novel: Sequence = (),
    progress: bool = True,
    processes: int = 1,
) -> Table1Result:
    """Run Table I. ``learned`` maps "vision_based"/"bayesian"/"bayesian_best" to callables
    (rgb, rng, allowed_windows, depth) -> grasp, or is a ``benchmarks.policies.LearnedSource``
    (a models folder, loaded where each set runs).

    ``processes`` > 1 runs the object sets side by side, this process the first and a spawned
    one each other set (at most one per set), the CPUs shared out between them (MuJoCo's and
    torch's threads). The result is the same attempt for attempt as in one process: each set
    draws its scenes, policy draws and trial seeds from its own seed sequence
    (``set_seed_sequences``), a trial does not depend on the threads it runs on
    (``Cell.run_trials``) and the merged result lists the sets in ``config.sets`` order
    (tests/test_table1.py). A dict of callables cannot cross processes: with ``processes`` > 1
    the learned policies must come as a ``LearnedSource``.
    """
    check_count("processes", processes, 1, 64, "Table I runs at most one process per object set")
    n_proc = min(processes, len(config.sets))
    if n_proc > 1:
        if isinstance(learned, dict) and learned:
            raise InputError(
                "run_table1(processes > 1) needs the learned policies as a LearnedSource (a models folder), "
                "not as callables: they cannot cross processes"
            )
        return _run_sets_in_processes(config, learned, tuple(extra_novel), progress, n_proc)
    return _run_sets(config, config.sets, learned, extra_novel, progress, nthread=0)


def _run_sets(
    config: Table1Config, sets: Sequence[str], learned, extra_novel: Sequence, progress: bool, nthread: int
) -> Table1Result:
    """The sets ``sets`` of ``config`` in this process, trials (and, when the networks are loaded,
    torch's intra-op work) on ``nthread`` threads (0: every CPU, torch as it is)."""
    import contextlib
    import sys

    if learned is not None and not isinstance(learned, dict):  # a LearnedSource
        learned = learned.policies(config.policies, config.candidate_rule)
    policies = make_policies(config, learned)
    threads = contextlib.nullcontext()
    if nthread and "torch" in sys.modules:  # loaded with the networks (a reference-only run never loads it)
        from bayesgrasp.learning.device import torch_threads

        threads = torch_threads(nthread)
    result = Table1Result(config)
    set_seeds = dict(zip(SETS, set_seed_sequences(config.seed)))
    with threads:
        for set_name in sets:
            groups = set_objects(set_name, extra_novel)
            result.objects[set_name] = tuple(o.name for g in groups for o in g)
            settled = 0
            for gi, (objs, gseed) in enumerate(zip(groups, set_seeds[set_name].spawn(len(groups)))):
                settled = _run_group(config, policies, result, set_name, gi, objs, gseed, settled, progress, nthread)
            result.scenes_used[set_name] = settled
    return result


def _run_sets_in_processes(
    config: Table1Config, learned, extra_novel: tuple, progress: bool, n_proc: int
) -> Table1Result:
    """``run_table1`` with the first set here and each other set in a spawned process (a fresh
    interpreter, as datagen's workers: nothing of this one's MuJoCo, GL or torch state is
    inherited). A failed set raises its error here; on any exit (Ctrl-C, SIGTERM through
    ``run_guarded``, an error) the spawned processes are terminated."""
    import multiprocessing as mp
    import os
    import queue

    nthread = max(1, (os.cpu_count() or 1) // n_proc)
    ctx = mp.get_context("spawn")
    results = ctx.Queue()
    others = config.sets[1:]
    procs = [
        ctx.Process(
            target=_set_process,
            args=(results, config, s, learned, extra_novel, progress, nthread),
            name=f"table1-{s}",
            daemon=True,
        )
        for s in others
    ]
    try:
        for proc in procs:
            proc.start()
        parts = {config.sets[0]: _run_sets(config, config.sets[:1], learned, extra_novel, progress, nthread)}
        while len(parts) < len(config.sets):
            try:
                set_name, error, part = results.get(timeout=1.0)
            except queue.Empty:
                gone = [p for p in procs if not p.is_alive() and p.exitcode not in (0, None)]
                if gone:  # it died without a word (killed, out of memory)
                    raise SimulationError(
                        f"the Table I process of set {gone[0].name[7:]} ended with exit status {gone[0].exitcode}"
                    ) from None
                continue
            if error is not None:
                raise error
            parts[set_name] = part
    finally:
        for proc in procs:
            if proc.pid is None:  # never started
                continue
            if proc.is_alive():
                proc.terminate()
            proc.join(timeout=10)
    merged = Table1Result(config)
    for set_name in config.sets:
        part = parts[set_name]
        merged.attempts += part.attempts
        merged.objects[set_name] = part.objects[set_name]
        merged.scenes_used[set_name] = part.scenes_used[set_name]
        merged.shortfall.update(part.shortfall)
    return merged


def _set_process(results, config: Table1Config, set_name: str, learned, extra_novel, progress, nthread) -> None:
    """A spawned process's work: one set, its result (or its error) on ``results``. The parent
    ends it with SIGTERM (``_run_sets_in_processes``); that signal exits it through SystemExit, so
    multiprocessing's exit handlers release what the process made (tqdm's lock is a named
    semaphore: killed outright, it would be reported leaked on the terminal)."""
    import signal
    import sys

    signal.signal(signal.SIGTERM, lambda signum, frame: sys.exit(128 + signum))
    try:
        part = _run_sets(config, (set_name,), learned, extra_novel, progress, nthread)
        results.put((set_name, None, part))
    except KeyboardInterrupt:  # Ctrl-C reaches the whole process group: the parent says what happened
        return
    except Exception as e:  # the parent raises it
        results.put((set_name, e, None))


def _run_group(
    config: Table1Config,
    policies: list[Policy],
    result: Table1Result,
    set_name: str,
    group: int,
    objs: list,
    gseed: np.random.SeedSequence,
    settled: int,
    progress: bool,
    nthread: int = 0,
) -> int:
    """The scenes of one object group until every policy has its attempts (or the scene limit);
    appends the attempts and shortfalls to ``result``; returns the set's settled-scene count."""
    from tqdm import tqdm

    from bayesgrasp.sim import Cell

    cell = Cell(objs, cell_config(config))
    names = tuple(cell.object_names())
    n_target = config.attempts_per_object
    schedule = TargetSchedule(config.policies, names, n_target, config.targeted)
    max_scenes = config.max_scenes_per_set or 6 * n_target * len(objs)
    bar = tqdm(
        total=n_target * len(objs) * len(config.policies),
        desc=f"table1 {set_name}" + (f" group {group + 1}" if group else ""),
        unit="attempt",
        disable=not progress,
        position=config.sets.index(set_name) if nthread else None,  # side by side: one line per set
    )
    for ss in gseed.spawn(max_scenes):
        if schedule.finished():
            break
        scene_seed, pol_seed, trial_seed = scene_seeds(ss)
        try:
            scene = cell.new_scene(scene_seed)
        except SimulationError:
            continue  # a placement that does not settle is skipped, deterministically
        target, active = schedule.scene(settled, pol_seed)
        allowed = None
        if config.targeted and any(p in LEARNED_POLICIES for p in active):  # (the learning stack is an extra)
            from bayesgrasp.learning.windows import target_windows

            allowed = target_windows(scene.object_mask, target)
        view = SceneView(scene.rgb, scene.depth, scene.object_mask, target, allowed, pol_seed)
        attempts = scene_attempts(
            cell,
            scene,
            trial_seed,
            view,
            [p for p in policies if p.name in active],
            config,
            set_name,
            settled,
            names,
            nthread,
        )
        settled += 1
        for a in attempts:
            result.attempts.append(a)
            if schedule.count(a.policy, a.object_name, a.valid):
                bar.update(1)
    bar.close()
    for p in config.policies:
        missing = schedule.shortfall(p)
        if missing:
            result.shortfall.setdefault(f"{set_name}/{p}", {}).update(missing)
    return settled


def scene_attempts(
    cell,
    scene,
    trial_seed: int,
    view: SceneView,
    policies: list[Policy],
    config: Table1Config,
    set_name: str,
    scene_index: int,
    names: Sequence[str],
    nthread: int = 0,
) -> list[Attempt]:
    """One attempt per policy on ``scene``: every policy's candidates, each distinct grasp
    simulated once (identical grasps on the same scene with the same trial seed give identical
    trials: batched = single, bit for bit), then each policy's pick; the policies that pick
    after the simulation come last. ``nthread``: the trials' threads (0: every CPU)."""
    from bayesgrasp.core.metric import score_tactile
    from bayesgrasp.sim import Grasp

    proposed = [(p, p.candidates(view)) for p in policies]
    unique: dict[GraspTuple, int] = {}
    for _, cands in proposed:
        for g in cands:
            unique.setdefault(_key(g), len(unique))
    distinct = list(unique)
    targets = None
    if config.targeted:
        # a trial that closes on a neighbour stops at its close (the attempt failed whatever the
        # shakes do), except a candidate of a policy that picks by the simulated score (the
        # oracle), whose choice needs every candidate's whole trial
        by_score = {_key(g) for p, cands in proposed if p.picks_after_simulation for g in cands}
        targets = [None if g in by_score else view.target for g in distinct]
    sims = cell.run_trials(
        [scene] * len(distinct),
        [Grasp(*g) for g in distinct],
        [trial_seed] * len(distinct),
        nthread=nthread,  # 0: this machine's CPUs; results do not depend on it
        targets=targets,
    )
    flat = [(p, g, sims[unique[_key(g)]]) for p, cands in proposed for g in cands]
    scores = score_tactile(np.stack([rec.tactile_counts for _, _, rec in flat])).score
    attempts = []
    for p, cands in sorted(proposed, key=lambda pc: pc[0].picks_after_simulation):
        start = next(i for i, (q, _, _) in enumerate(flat) if q is p)
        recs = [rec for _, _, rec in flat[start : start + len(cands)]]
        i = p.pick([r.valid for r in recs], [float(s) for s in scores[start : start + len(cands)]])
        attempts.append(
            _attempt(config, set_name, scene_index, p.name, cands[i], recs[i], float(scores[start + i]), view, names)
        )
    return attempts


def _key(g: GraspTuple) -> GraspTuple:
    return tuple(float(x) for x in g)  # type: ignore[return-value]


def _attempt(
    config: Table1Config,
    set_name: str,
    scene_index: int,
    policy: str,
    grasp: GraspTuple,
    rec,
    score: float,
    view: SceneView,
    names: Sequence[str],
) -> Attempt:
    """The attempt of ``policy`` with ``grasp`` and its simulated record ``rec``: targeted, it
    counts for the target (lifting another object fails it); untargeted, for the object between
    the fingers or nearest the grasp point (``attribute``)."""
    u, v, a = grasp
    sc = score if rec.valid and not rec.off_target else float("nan")  # off target: not simulated past the close
    note = rec.invalid_reason
    success = bool(rec.valid and sc > SUCCESS_SCORE)
    grasped = rec.truth.grasped_object
    if config.targeted:
        obj = names[view.target]
        if grasped and grasped != obj:
            stopped = ", stopped at the close" if rec.off_target else ""
            success, note = False, (note + "; " if note else "") + f"grasped {grasped}, not the target{stopped}"
    else:
        obj = attribute(view.mask, names, grasped, u, v, config.miss_radius_px)
    return Attempt(
        set_name=set_name,
        scene=scene_index,
        policy=policy,
        object_name=obj,
        u_px=float(u),
        v_px=float(v),
        angle_deg=float(a),
        score=sc,
        success=success,
        grasped=bool(grasped),
        valid=bool(rec.valid),
        note=note,
        grasped_object=grasped,
    )
