"""Table I of the paper in simulation: grasp success per object and policy (issue 7).

Protocol (paper Sec. V.D, with what it leaves open made explicit):

* The five objects of a set lie at random, non-overlapping poses in the 400 x 300 mm
  workspace for every scene (``Cell.new_scene`` with a seed derived from the master seed).
  Every policy sees the same scene (the same settled state and global image) and the trial
  seeds are shared, so policies differ only in the grasp they choose.
* Each policy makes one attempt per scene; the cell executes it with the full shake protocol
  and the eq. 1 score decides success (score > 0.85, as in the paper).
* **Attribution**: an attempt belongs to the object that touched both pads when the fingers
  closed (``Truth.grasped_object``). An attempt with nothing between the fingers belongs to
  the object whose pixels are nearest the grasp point, if it is within ``miss_radius_px``
  (a failed attempt at that object); farther away it is a *miss*, counted per policy and
  reported, but not attributed to any object.
* Scenes are drawn until every policy has ``attempts_per_object`` attempts on every object
  (or ``max_scenes_per_set`` is reached, which the report says); each object's first N
  attempts in scene order are scored.
* Policies: ``vision_based`` and ``bayesian`` (the paper's two: the same two-phase policy
  with the vision-only network or the SCG), plus three references the paper lacks:
  ``random`` (a random pixel of a random object, random angle), ``heuristic`` (the centroid
  of a random object's pixels, fingers across its principal axis) and ``oracle`` (the best by
  score of ``oracle_samples`` grasps on a random object, each simulated: the heuristic grasp
  and ``oracle_samples - 1`` random ones drawn like the random policy's (the first is its
  grasp; identical grasps are simulated once), so the ceiling is never below the heuristic on the
  same scene).
  The reference policies pick their object uniformly so every object gets attempts.
* No per-object tuning: one config for all objects.

Outputs (``run_table1`` -> ``write_outputs``): ``table1.csv`` (one row per set, object and
policy: attempts, successes, rate, Wilson 95 % interval), ``table1.md`` (our rates beside the
paper's, relative improvement of Bayesian Grasp over the vision baseline), ``table1.png``
(bar chart with intervals), ``table1_config.json`` (config, seeds, package versions) and
``table1_attempts.csv`` (every attempt).
"""

from __future__ import annotations

import csv
import dataclasses
import json
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from bayesgrasp.core.constants import STABLE_MIN_SCORE
from bayesgrasp.core.errors import InputError, UnknownNameError, check_count, check_range
from bayesgrasp.core.formatting import pct
from bayesgrasp.core.options import option
from bayesgrasp.core.outputs import atomic_path, atomic_write_text
from bayesgrasp.core.stats import PairedTest, mcnemar_exact, wilson_interval

PAPER_POLICIES = ("vision_based", "bayesian")
BETTER_POLICIES = ("bayesian_best",)
"""This project's configuration choice on the same networks and the same window: the candidate
with the largest P_SCG(stable) x P_vision(not falling) (``benchmarks.policies.PRIOR_NETWORK``).
(The other variant measured, the best SCG candidate of the three most confident windows,
``select="best_of_top_windows"``, gained nothing: 51 % against the paper policy's 51 %.)"""
LEARNED_POLICIES = PAPER_POLICIES + BETTER_POLICIES
REFERENCE_POLICIES = ("random", "heuristic", "oracle")
ALL_POLICIES = PAPER_POLICIES + BETTER_POLICIES + REFERENCE_POLICIES
PAIRED = (("bayesian", "vision_based"), ("bayesian_best", "vision_based"))
"""(policy, against) of the paired tests, each on the scenes where both made a valid attempt."""
SETS = ("known", "novel")
SUCCESS_SCORE = STABLE_MIN_SCORE  # Sec. V.D: success is an eq. 1 score > 0.85
MAX_ATTEMPTS = 1000
"""Most attempts per object and policy (the paper makes 50)."""
S_PER_ATTEMPT = 0.5
"""Rough wall time of one attempt (policy, trial, attribution) on the 2-core development
machine [s], for the estimate in the bound's message."""


@dataclass(frozen=True)
class Table1Config:
    """What a Table I run does; saved with its outputs.

    attempts_per_object: N attempts scored per object and policy (paper: 50).
    sets: object sets to run ("known", "novel"). policies: which of ALL_POLICIES.
    oracle_samples: grasps simulated by the oracle per attempt. miss_radius_px: attribution
    radius for attempts with nothing between the fingers. max_scenes_per_set: safety stop.
    seed: master seed (scenes, policy draws and trial seeds derive from it).
    """

    attempts_per_object: int = option(50, "attempts per object and policy (paper: 50)", flag="--attempts", metavar="N")
    sets: tuple[str, ...] = option(SETS, "object sets, comma-separated", metavar="SET[,SET...]")
    policies: tuple[str, ...] = option(ALL_POLICIES, "policies, comma-separated", metavar="POLICY[,POLICY...]")
    oracle_samples: int = option(8, "grasps simulated per oracle attempt", metavar="M")
    miss_radius_px: float = option(
        30.0, "attribution radius for attempts with nothing between the fingers [px]", metavar="PX"
    )
    max_scenes_per_set: int = option(
        0, "safety stop: most scenes drawn per set (0: 6 x attempts x objects)", metavar="S"
    )
    seed: int = option(0, "master seed, >= 0", metavar="S")
    targeted: bool = option(
        True,
        "each scene names a target object (the objects in turn) and every policy "
        "grasps at it: the learned ones choose among the GRE windows that show it; --no-targeted lets them "
        "choose any window and attributes each attempt to the object it touched",
    )
    grip_force_n: float | None = option(None, "grip force per pad [N], 20-235 (default: the world's)", metavar="F")
    world: str = option(
        "text",
        "the simulated world (sim/worlds.py: text, paper, harsh); with --models the default is the networks' "
        "training world",
        metavar="NAME",
    )
    sleep: bool = option(
        True,
        "let the objects at rest sleep until touched (MuJoCo's sleeping islands, sim.scene.PhysicsConfig.sleep): "
        "1.8 x faster in five-object scenes, the same classes",
    )

    def __post_init__(self) -> None:
        n_trials = self.attempts_per_object if isinstance(self.attempts_per_object, int) else 0
        check_count(
            "attempts_per_object",
            self.attempts_per_object,
            1,
            MAX_ATTEMPTS,
            f"{n_trials} attempts x 5 objects x 5 policies x 2 sets take about "
            f"{n_trials * 50 * S_PER_ATTEMPT / 3600:,.0f} h",
        )
        for s in self.sets:
            if s not in SETS:
                raise UnknownNameError(f"unknown object set {s!r}; valid: {', '.join(SETS)}")
        if not self.sets:
            raise InputError("at least one object set is needed")
        for p in self.policies:
            if p not in ALL_POLICIES:
                raise UnknownNameError(f"unknown policy {p!r}; valid: {', '.join(ALL_POLICIES)}")
        if not self.policies:
            raise InputError("at least one policy is needed")
        check_count("oracle_samples", self.oracle_samples, 1, 64, "each sample is one more simulated trial per attempt")
        check_range("miss_radius_px", self.miss_radius_px, 0.0, 500.0, "px")
        check_count("max_scenes_per_set", self.max_scenes_per_set, 0, 100_000, "each scene settles five objects")
        check_count("seed", self.seed, 0, 2**63 - 1)
        if self.grip_force_n is not None:
            check_range("grip_force_n", self.grip_force_n, 20.0, 235.0, "N")
        from bayesgrasp.sim.worlds import check_world_name

        check_world_name(self.world)

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


@dataclass(frozen=True)
class Attempt:
    """One attempt: which scene, policy and grasp, to which object it counts, and its outcome."""

    set_name: str
    scene: int
    policy: str
    object_name: str  # '' for a miss
    u_px: float
    v_px: float
    angle_deg: float
    score: float
    success: bool
    grasped: bool
    valid: bool
    note: str = ""
    grasped_object: str = ""  # the object between the pads once closed ('' if none)

    @property
    def held_unstable(self) -> bool:
        """A valid attempt that held its object (the one it counts for) without a stable score:
        it fell or slipped in the shakes. Only these can a stability label win back."""
        return bool(
            self.valid
            and self.object_name
            and self.grasped_object == self.object_name
            and 0.0 < self.score <= SUCCESS_SCORE
        )


@dataclass
class Table1Result:
    config: Table1Config
    attempts: list[Attempt] = field(default_factory=list)
    objects: dict[str, tuple[str, ...]] = field(default_factory=dict)  # set -> object names
    scenes_used: dict[str, int] = field(default_factory=dict)
    shortfall: dict[str, dict[str, int]] = field(default_factory=dict)  # "set/policy" -> object -> missing

    def scored(self, set_name: str, policy: str, obj: str) -> list[Attempt]:
        """The first N valid attempts of ``policy`` at ``obj`` in scene order."""
        n = self.config.attempts_per_object
        rows = [
            a
            for a in self.attempts
            if a.set_name == set_name and a.policy == policy and a.object_name == obj and a.valid
        ]
        return rows[:n]

    def rate(self, set_name: str, policy: str, obj: str) -> tuple[int, int]:
        rows = self.scored(set_name, policy, obj)
        return sum(a.success for a in rows), len(rows)

    def misses(self, set_name: str, policy: str) -> int:
        return sum(1 for a in self.attempts if a.set_name == set_name and a.policy == policy and not a.object_name)

    def paired(self, set_name: str, policy: str, against: str) -> PairedTest:
        """The paired comparison of ``policy`` with ``against`` over every scene of ``set_name``
        in which both made a valid attempt (a miss is a failed attempt), whichever object each
        chose: both saw the same settled scene, image and trial seed."""
        by = {}
        for a in self.attempts:
            if a.set_name == set_name and a.policy in (policy, against) and a.valid:
                by.setdefault(a.scene, {})[a.policy] = a
        pairs = [(d[policy], d[against]) for d in by.values() if policy in d and against in d]
        both = sum(1 for x, y in pairs if x.success and y.success)
        only_p = sum(1 for x, y in pairs if x.success and not y.success)
        only_a = sum(1 for x, y in pairs if y.success and not x.success)
        neither = len(pairs) - both - only_p - only_a
        unstable = sum(1 for _, y in pairs if y.held_unstable)
        return PairedTest(
            set_name,
            policy,
            against,
            len(pairs),
            both,
            only_p,
            only_a,
            neither,
            mcnemar_exact(only_p, only_a),
            unstable,
        )

    def paired_tests(self) -> list[PairedTest]:
        """Every ``PAIRED`` comparison whose two policies ran, per set."""
        pols = set(self.config.policies)
        return [self.paired(set_name, p, q) for set_name in self.objects for p, q in PAIRED if p in pols and q in pols]


# --------------------------------------------------------------------------- reference policies
def _object_pixels(mask: np.ndarray, k: int) -> np.ndarray:
    """(n, 2) (u, v) pixels of object k (0-based) in the scene mask."""
    vs, us = np.nonzero(mask == k + 1)
    return np.stack([us, vs], axis=1).astype(float)


def random_grasp(mask: np.ndarray, k: int, rng: np.random.Generator) -> tuple[float, float, float]:
    """A random pixel of object k and a random angle in [0, 180)."""
    px = _object_pixels(mask, k)
    if len(px) == 0:
        return (
            float(rng.uniform(0, mask.shape[1] - 1)),
            float(rng.uniform(0, mask.shape[0] - 1)),
            float(rng.uniform(0, 180)),
        )
    u, v = px[rng.integers(len(px))]
    return float(u), float(v), float(rng.uniform(0.0, 180.0))


def heuristic_grasp(mask: np.ndarray, k: int) -> tuple[float, float, float]:
    """Centroid of object k's pixels, finger line across its principal axis (image moments)."""
    px = _object_pixels(mask, k)
    if len(px) == 0:
        return (mask.shape[1] - 1) / 2, (mask.shape[0] - 1) / 2, 0.0
    c = px.mean(axis=0)
    d = px - c
    cov = d.T @ d / len(d)
    w, vecs = np.linalg.eigh(cov)
    du, dv = vecs[:, np.argmax(w)]  # principal (long) axis in (u, v)
    axis_deg = math.degrees(math.atan2(-dv, du))  # from +u towards -v
    return float(c[0]), float(c[1]), float((axis_deg + 90.0) % 180.0)


def attribute(mask: np.ndarray, names: Sequence[str], grasped: str, u: float, v: float, radius_px: float) -> str:
    """The object an attempt counts for: the grasped one, else the nearest within radius, else ''."""
    if grasped:
        return grasped
    best, best_d = "", float("inf")
    for k, name in enumerate(names):
        px = _object_pixels(mask, k)
        if len(px):
            dist = float(np.min(np.hypot(px[:, 0] - u, px[:, 1] - v)))
            if dist < best_d:
                best, best_d = name, dist
    return best if best_d <= radius_px else ""


# --------------------------------------------------------------------------- the run
PolicyFn = Callable[[np.ndarray, np.random.Generator, "np.ndarray | None", np.ndarray], tuple[float, float, float]]
"""A learned policy: (rgb, rng, allowed_windows, depth) -> (u_px, v_px, angle_deg) (``TwoPhasePolicy.grasp``)."""


def set_objects(set_name: str, extra_novel: Sequence = ()) -> list[list]:
    """Groups of at most 5 ObjectModels for one set; user meshes extend the novel set."""
    from bayesgrasp.sim.objects.registry import get_object, object_names

    objs = [get_object(n) for n in object_names(set_name)]
    groups = [objs]
    if set_name == "novel" and extra_novel:
        extra = list(extra_novel)
        groups += [extra[i : i + 5] for i in range(0, len(extra), 5)]
    return groups


def cell_config(config: Table1Config):
    """The ``sim.CellConfig`` of a Table I run: the cell of ``config.world`` with ``config``'s grip
    force (when given) and sleeping islands."""
    from bayesgrasp.sim.worlds import get_world

    base = get_world(config.world).cell
    grip = base.gripper.grip_force_n if config.grip_force_n is None else config.grip_force_n
    return dataclasses.replace(
        base,
        gripper=dataclasses.replace(base.gripper, grip_force_n=grip),
        physics=dataclasses.replace(base.physics, sleep=config.sleep),
    )


def _set_seed_sequences(seed: int) -> list[np.random.SeedSequence]:
    """One ``SeedSequence`` per set of ``SETS``, from the Table I seed domain (``core.seeds``)."""
    from bayesgrasp.core.seeds import TABLE1, domain_seed_sequence

    return domain_seed_sequence(TABLE1, seed).spawn(len(SETS))


def scene_seeds(ss: np.random.SeedSequence) -> tuple[int, int, int]:
    """(placement, policy, trial) seeds of one scene (Table I and the candidate-ceiling benchmark)."""
    scene_seed, pol_seed, trial_seed = (int(x.generate_state(1)[0]) for x in ss.spawn(3))
    return scene_seed, pol_seed, trial_seed


def scene_placement_seeds(seed: int, set_name: str, n: int, group: int = 0, n_groups: int = 1) -> list[int]:
    """The placement seeds of the first ``n`` scenes of ``set_name`` (object group ``group``) in a
    run with master seed ``seed``: what ``run_table1`` passes to ``Cell.new_scene``."""
    gseed = dict(zip(SETS, _set_seed_sequences(seed)))[set_name].spawn(n_groups)[group]
    return [scene_seeds(ss)[0] for ss in gseed.spawn(n)]


def run_table1(
    config: Table1Config,
    learned: dict[str, PolicyFn] | None = None,
    extra_novel: Sequence = (),
    progress: bool = True,
) -> Table1Result:
    """Run Table I. ``learned`` maps "vision_based"/"bayesian" to callables (rgb, rng, allowed_windows, depth) -> grasp."""
    from tqdm import tqdm

    from bayesgrasp.core.errors import SimulationError
    from bayesgrasp.core.metric import score_tactile
    from bayesgrasp.sim import Cell, Grasp

    learned = dict(learned or {})
    for p in config.policies:
        if p in LEARNED_POLICIES and p not in learned:
            raise InputError(f"policy {p!r} needs trained networks (give the checkpoints), or leave it out")
    cell_cfg = cell_config(config)
    # A policy stops once it has N attempts on every object, except that the policies of a paired
    # test run until both are done (their pairs are whole scenes).
    partners = {p: {q for pair in PAIRED if p in pair for q in pair} & set(config.policies) for p in config.policies}
    result = Table1Result(config)
    set_seeds = dict(zip(SETS, _set_seed_sequences(config.seed)))
    n_target = config.attempts_per_object
    for set_name in config.sets:
        groups = set_objects(set_name, extra_novel)
        result.objects[set_name] = tuple(o.name for g in groups for o in g)
        group_seeds = set_seeds[set_name].spawn(len(groups))
        scenes_total = 0
        for gi, (objs, gseed) in enumerate(zip(groups, group_seeds)):
            cell = Cell(objs, cell_cfg)
            names = cell.object_names()
            max_scenes = config.max_scenes_per_set or 6 * n_target * len(objs)
            bar = tqdm(
                total=n_target * len(objs) * len(config.policies),
                desc=f"table1 {set_name}" + (f" group {gi + 1}" if gi else ""),
                unit="attempt",
                disable=not progress,
            )
            counts = {(p, n): 0 for p in config.policies for n in names}
            scene_seq = gseed.spawn(max_scenes)

            def done(p: str, counts=counts, names=names) -> bool:
                return all(counts[(p, n)] >= n_target for n in names)

            for s in range(max_scenes):
                if all(done(p) for p in config.policies):
                    break
                scene_seed, pol_seed, trial_seed = scene_seeds(scene_seq[s])
                active = [p for p in config.policies if not all(done(q) for q in partners[p] | {p})]
                try:
                    scene = cell.new_scene(scene_seed)
                except SimulationError:
                    continue  # a placement that does not settle is skipped, deterministically
                rng_pol = np.random.default_rng(pol_seed)
                target = int(rng_pol.integers(len(names)))  # the reference policies' object
                allowed = None
                if config.targeted:
                    # the objects in turn (by the count of settled scenes), skipping one that no
                    # policy needs any more: the sequence does not depend on the outcomes until
                    # an object is done for every policy, so adding a policy leaves the others'
                    # scenes and targets as they were
                    order = [(scenes_total + j) % len(names) for j in range(len(names))]
                    target = next(k for k in order if any(counts[(p, names[k])] < n_target for p in config.policies))
                    needs = {p for p in config.policies if counts[(p, names[target])] < n_target}
                    active = [p for p in config.policies if (partners[p] | {p}) & needs]
                    if any(p in LEARNED_POLICIES for p in active):  # (the learning stack is an extra)
                        from bayesgrasp.learning.windows import target_windows

                        allowed = target_windows(scene.object_mask, target)
                scenes_total += 1
                grasps: list[tuple[str, tuple[float, float, float]]] = []
                for p in active:
                    prng = np.random.default_rng([pol_seed, ALL_POLICIES.index(p)])
                    if p in LEARNED_POLICIES:
                        grasps.append((p, learned[p](scene.rgb, prng, allowed, scene.depth)))
                    elif p == "random":
                        grasps.append((p, random_grasp(scene.object_mask, target, prng)))
                    elif p == "heuristic":
                        grasps.append((p, heuristic_grasp(scene.object_mask, target)))
                    else:  # the heuristic grasp and oracle_samples - 1 random ones, best by simulation
                        # drawn like the random policy's, so its first random candidate is that
                        # policy's grasp (the same trial, simulated once below)
                        orng = np.random.default_rng([pol_seed, ALL_POLICIES.index("random")])
                        grasps.append(("oracle?", heuristic_grasp(scene.object_mask, target)))
                        for _ in range(config.oracle_samples - 1):
                            grasps.append(("oracle?", random_grasp(scene.object_mask, target, orng)))
                # Identical grasps on the same scene with the same trial seed give identical
                # trials (batched = single, bit for bit): each distinct grasp is simulated once.
                unique: dict[tuple[float, float, float], int] = {}
                for _, g in grasps:
                    unique.setdefault(tuple(float(x) for x in g), len(unique))
                distinct = list(unique)
                sims = cell.run_trials(
                    [scene] * len(distinct),
                    [Grasp(*g) for g in distinct],
                    [trial_seed] * len(distinct),
                    nthread=0,  # this machine's CPUs; results do not depend on it
                )
                recs = [sims[unique[tuple(float(x) for x in g)]] for _, g in grasps]
                scores = score_tactile(np.stack([r.tactile_counts for r in recs])).score
                oracle_idx = [i for i, (p, _) in enumerate(grasps) if p == "oracle?"]
                chosen = [i for i, (p, _) in enumerate(grasps) if p != "oracle?"]
                if oracle_idx:
                    valid_o = [i for i in oracle_idx if recs[i].valid] or oracle_idx
                    best = max(valid_o, key=lambda i: scores[i])
                    chosen.append(best)
                for i in chosen:
                    p = grasps[i][0] if grasps[i][0] != "oracle?" else "oracle"
                    u, v, a = grasps[i][1]
                    rec = recs[i]
                    sc = float(scores[i]) if rec.valid else float("nan")
                    note = rec.invalid_reason
                    success = bool(rec.valid and sc > SUCCESS_SCORE)
                    if config.targeted:  # the attempt is at the target; lifting another object fails it
                        obj = names[target]
                        other = rec.truth.grasped_object
                        if other and other != obj:
                            success, note = False, (note + "; " if note else "") + f"grasped {other}, not the target"
                    else:
                        obj = attribute(scene.object_mask, names, rec.truth.grasped_object, u, v, config.miss_radius_px)
                    result.attempts.append(
                        Attempt(
                            set_name,
                            scenes_total - 1,
                            p,
                            obj,
                            float(u),
                            float(v),
                            float(a),
                            sc,
                            success,
                            bool(rec.truth.grasped_object),
                            bool(rec.valid),
                            note,
                            rec.truth.grasped_object,
                        )
                    )
                    if obj and rec.valid and counts[(p, obj)] < n_target:
                        counts[(p, obj)] += 1
                        bar.update(1)
            bar.close()
            for p in config.policies:
                missing = {n: n_target - counts[(p, n)] for n in names if counts[(p, n)] < n_target}
                if missing:
                    result.shortfall.setdefault(f"{set_name}/{p}", {}).update(missing)
        result.scenes_used[set_name] = scenes_total
    return result


# --------------------------------------------------------------------------- outputs
def _paper() -> dict:
    from bayesgrasp.core.paper import paper_table1

    return paper_table1()


def summary_rows(result: Table1Result) -> list[dict]:
    """One row per set, object and policy (plus the set average per policy)."""
    paper = _paper().get("objects", {})
    rows = []
    for set_name, names in result.objects.items():
        for p in result.config.policies:
            rates = []
            for obj in names:
                k, n = result.rate(set_name, p, obj)
                lo, hi = wilson_interval(k, n)
                rate = k / n if n else float("nan")
                rates.append(rate)
                rows.append(
                    {
                        "set": set_name,
                        "object": obj,
                        "policy": p,
                        "attempts": n,
                        "successes": k,
                        "rate": rate,
                        "wilson_low": lo,
                        "wilson_high": hi,
                        "paper_rate": paper.get(obj, {}).get(p, float("nan")) if p in PAPER_POLICIES else float("nan"),
                    }
                )
            k_all = sum(
                r["successes"] for r in rows if r["set"] == set_name and r["policy"] == p and r["object"] != "average"
            )
            n_all = sum(
                r["attempts"] for r in rows if r["set"] == set_name and r["policy"] == p and r["object"] != "average"
            )
            lo, hi = wilson_interval(k_all, n_all)
            rows.append(
                {
                    "set": set_name,
                    "object": "average",
                    "policy": p,
                    "attempts": n_all,
                    "successes": k_all,
                    "rate": float(np.nanmean(rates)) if rates else float("nan"),
                    "wilson_low": lo,
                    "wilson_high": hi,
                    "paper_rate": _paper().get("averages", {}).get(set_name, {}).get(p, float("nan"))
                    if p in PAPER_POLICIES
                    else float("nan"),
                }
            )
    return rows


def markdown_table(result: Table1Result) -> str:
    rows = summary_rows(result)
    pols = result.config.policies
    lines = []
    for set_name in result.objects:
        lines.append(
            f"### {set_name} objects ({result.config.attempts_per_object} attempts per object and policy; success = score > {SUCCESS_SCORE})\n"
        )
        head = ["object"] + [f"{p} % [95 % CI]" for p in pols]
        if "bayesian" in pols and "vision_based" in pols:
            head += ["improvement (bayes / vision - 1)", "paper vision %", "paper bayesian %", "paper improvement"]
        lines.append("| " + " | ".join(head) + " |")
        lines.append("|" + "---|" * len(head))
        for obj in list(result.objects[set_name]) + ["average"]:
            r = {
                p: next(x for x in rows if x["set"] == set_name and x["object"] == obj and x["policy"] == p)
                for p in pols
            }
            cells = [obj if obj != "average" else "**average**"]
            for p in pols:
                x = r[p]
                cells.append(f"{pct(x['rate'])} [{pct(x['wilson_low'])}-{pct(x['wilson_high'])}] (n={x['attempts']})")
            if "bayesian" in pols and "vision_based" in pols:
                b, vb = r["bayesian"]["rate"], r["vision_based"]["rate"]
                imp = (b / vb - 1) if np.isfinite(b) and np.isfinite(vb) and vb > 0 else float("nan")
                pb, pv = r["bayesian"]["paper_rate"], r["vision_based"]["paper_rate"]
                pimp = (pb / pv - 1) if np.isfinite(pb) and np.isfinite(pv) and pv > 0 else float("nan")
                mark = "" if not np.isfinite(imp) or imp > 0 else " (no gain)"
                cells += [
                    "-" if not np.isfinite(imp) else f"{100 * imp:+.0f} %{mark}",
                    pct(pv),
                    pct(pb),
                    "-" if not np.isfinite(pimp) else f"{100 * pimp:+.0f} %",
                ]
            lines.append("| " + " | ".join(cells) + " |")
        lines.append("")
        if result.config.targeted:
            lines.append(
                f"Targeted attempts: every attempt counts for its scene's target object. "
                f"Scenes: {result.scenes_used.get(set_name, 0)}."
            )
        else:
            misses = {p: result.misses(set_name, p) for p in pols}
            lines.append(
                "Attempts with nothing between the fingers and no object within "
                f"{result.config.miss_radius_px:g} px (not attributed): "
                + ", ".join(f"{p} {m}" for p, m in misses.items())
                + f". Scenes: {result.scenes_used.get(set_name, 0)}."
            )
        tests = [t for t in result.paired_tests() if t.set_name == set_name]
        if tests:
            lines.append("")
            lines.append(
                "Paired test (McNemar's exact test on the scenes where both policies made a valid attempt; "
                "every policy saw the same scenes):"
            )
            lines.append("")
            lines += [f"- {t.line()}" for t in tests]
            lines.append("")
            lines.append(
                "Tactile headroom (what a stability label can win at most: the baseline's attempts that held "
                "the target but slipped or fell):"
            )
            lines.append("")
            lines += [f"- {t.headroom_line()}" for t in tests if t.policy == "bayesian"] or [
                f"- {tests[0].headroom_line()}"
            ]
        short = {k: v for k, v in result.shortfall.items() if k.startswith(set_name + "/")}
        if short:
            lines.append(
                "Shortfall (objects a policy did not reach N attempts on before the scene limit): "
                + "; ".join(f"{k}: {v}" for k, v in short.items())
            )
        lines.append("")
    return "\n".join(lines)


def bar_chart(result: Table1Result, path: Path) -> None:
    from matplotlib.figure import Figure

    rows = summary_rows(result)
    pols = result.config.policies
    sets = list(result.objects)
    fig = Figure(figsize=(12, 3.6 * len(sets)))
    axes = fig.subplots(len(sets), 1, squeeze=False)
    colours = {
        "vision_based": "#9e9e9e",
        "bayesian": "#1f77b4",
        "bayesian_best": "#17becf",
        "random": "#d62728",
        "heuristic": "#ff7f0e",
        "oracle": "#2ca02c",
    }
    for ax, set_name in zip(axes[:, 0], sets):
        objs = list(result.objects[set_name]) + ["average"]
        x = np.arange(len(objs))
        w = 0.8 / len(pols)
        for j, p in enumerate(pols):
            r = [next(x for x in rows if x["set"] == set_name and x["object"] == o and x["policy"] == p) for o in objs]
            rate = np.array([q["rate"] for q in r])
            lo = rate - np.array([q["wilson_low"] for q in r])
            hi = np.array([q["wilson_high"] for q in r]) - rate
            ax.bar(x + (j - (len(pols) - 1) / 2) * w, rate, w, yerr=[lo, hi], capsize=2, label=p, color=colours.get(p))
            if p in PAPER_POLICIES:
                pr = np.array([q["paper_rate"] for q in r])
                ax.scatter(
                    x + (j - (len(pols) - 1) / 2) * w,
                    pr,
                    marker="_",
                    s=200,
                    color="k",
                    zorder=3,
                    label="paper" if j == 0 else None,
                )
        ax.set_xticks(x, objs, rotation=20)
        ax.set_ylim(0, 1.05)
        ax.set_ylabel("success rate (score > 0.85)")
        ax.set_title(f"Table I in simulation: {set_name} objects (bars: 95 % Wilson intervals; black ticks: paper)")
        ax.legend(ncol=len(pols) + 1, fontsize=8, loc="upper left")
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110)


def write_outputs(result: Table1Result, out_dir: Path, extra: dict | None = None) -> dict[str, Path]:
    """Write table1.csv/.md/.png, table1_attempts.csv, table1_config.json, table1_paired.json and
    table1_outcomes.png (where the attempts go, ``benchmarks.attempt_outcomes``) into ``out_dir``."""
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = {
        k: out_dir / f"table1{k}"
        for k in (".csv", ".md", ".png", "_attempts.csv", "_config.json", "_paired.json", "_outcomes.png")
    }
    atomic_write_text(paths["_paired.json"], json.dumps([t.to_dict() for t in result.paired_tests()], indent=2))
    rows = summary_rows(result)
    import io

    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=list(rows[0]))
    w.writeheader()
    w.writerows(rows)
    atomic_write_text(paths[".csv"], buf.getvalue())
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=[f.name for f in dataclasses.fields(Attempt)])
    w.writeheader()
    w.writerows(dataclasses.asdict(a) for a in result.attempts)
    atomic_write_text(paths["_attempts.csv"], buf.getvalue())
    from bayesgrasp.benchmarks import attempt_outcomes

    atomic_write_text(
        paths[".md"],
        "# Table I in simulation\n\n" + markdown_table(result) + "\n" + attempt_outcomes.markdown(result.attempts),
    )
    bar_chart(result, paths[".png"])
    attempt_outcomes.plot(result.attempts, paths["_outcomes.png"])
    from bayesgrasp.core.provenance import float_path, package_versions

    meta = {
        "config": result.config.to_dict(),
        "objects": result.objects,
        "scenes_used": result.scenes_used,
        "shortfall": result.shortfall,
        "package_versions": package_versions(),
        "float_path": float_path(),
        **(extra or {}),
    }
    atomic_write_text(paths["_config.json"], json.dumps(meta, indent=2))
    return paths
