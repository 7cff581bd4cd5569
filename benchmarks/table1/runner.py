"""``run_table1``: every set, object group and scene of a Table I run (the protocol is the
package docstring's)."""

from __future__ import annotations

from collections.abc import Sequence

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


def run_table1(
    config: Table1Config,
    learned: dict[str, PolicyFn] | None = None,
    extra_novel: Sequence = (),
    progress: bool = True,
) -> Table1Result:
    """Run Table I. ``learned`` maps "vision_based"/"bayesian"/"bayesian_best" to callables
    (rgb, rng, allowed_windows, depth) -> grasp."""
    policies = make_policies(config, learned)
    result = Table1Result(config)
    set_seeds = dict(zip(SETS, set_seed_sequences(config.seed)))
    for set_name in config.sets:
        groups = set_objects(set_name, extra_novel)
        result.objects[set_name] = tuple(o.name for g in groups for o in g)
        settled = 0
        for gi, (objs, gseed) in enumerate(zip(groups, set_seeds[set_name].spawn(len(groups)))):
            settled = _run_group(config, policies, result, set_name, gi, objs, gseed, settled, progress)
        result.scenes_used[set_name] = settled
    return result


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
) -> int:
    """The scenes of one object group until every policy has its attempts (or the scene limit);
    appends the attempts and shortfalls to ``result``; returns the set's settled-scene count."""
    from tqdm import tqdm

    from bayesgrasp.core.errors import SimulationError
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
            cell, scene, trial_seed, view, [p for p in policies if p.name in active], config, set_name, settled, names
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
) -> list[Attempt]:
    """One attempt per policy on ``scene``: every policy's candidates, each distinct grasp
    simulated once (identical grasps on the same scene with the same trial seed give identical
    trials: batched = single, bit for bit), then each policy's pick; the policies that pick
    after the simulation come last."""
    from bayesgrasp.core.metric import score_tactile
    from bayesgrasp.sim import Grasp

    proposed = [(p, p.candidates(view)) for p in policies]
    unique: dict[GraspTuple, int] = {}
    for _, cands in proposed:
        for g in cands:
            unique.setdefault(_key(g), len(unique))
    distinct = list(unique)
    sims = cell.run_trials(
        [scene] * len(distinct),
        [Grasp(*g) for g in distinct],
        [trial_seed] * len(distinct),
        nthread=0,  # this machine's CPUs; results do not depend on it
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
    sc = score if rec.valid else float("nan")
    note = rec.invalid_reason
    success = bool(rec.valid and sc > SUCCESS_SCORE)
    grasped = rec.truth.grasped_object
    if config.targeted:
        obj = names[view.target]
        if grasped and grasped != obj:
            success, note = False, (note + "; " if note else "") + f"grasped {grasped}, not the target"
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
