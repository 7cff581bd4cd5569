"""Which scenes Table I draws and at which object each policy grasps in them: the objects of a
set, the cell of a run, the seeds of every scene (shared with the candidate-ceiling benchmark and
the dataset's disjointness test) and ``TargetSchedule``, which counts the attempts and says, per
scene, the target object and the policies that still need attempts.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from bayesgrasp.benchmarks.table1.config import PAIRED, SETS, Table1Config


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


def set_seed_sequences(seed: int) -> list[np.random.SeedSequence]:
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
    gseed = dict(zip(SETS, set_seed_sequences(seed)))[set_name].spawn(n_groups)[group]
    return [scene_seeds(ss)[0] for ss in gseed.spawn(n)]


@dataclass
class TargetSchedule:
    """The attempts counted so far in one object group, and what each scene asks for.

    A policy stops once it has ``n_target`` attempts on every object, except that the policies of
    a paired test run until both are done (their pairs are whole scenes). Targeted runs name the
    objects in turn (by the count of settled scenes), skipping one that no policy needs any more:
    the sequence does not depend on the outcomes until an object is done for every policy, so
    adding a policy leaves the others' scenes and targets as they were. Untargeted runs draw the
    reference policies' object from the scene's policy seed.
    """

    policies: tuple[str, ...]
    names: tuple[str, ...]
    n_target: int
    targeted: bool
    counts: dict[tuple[str, str], int] = field(init=False)
    partners: dict[str, set[str]] = field(init=False)

    def __post_init__(self) -> None:
        self.counts = {(p, n): 0 for p in self.policies for n in self.names}
        pols = set(self.policies)
        self.partners = {p: {q for pair in PAIRED if p in pair for q in pair} & pols | {p} for p in self.policies}

    def done(self, policy: str) -> bool:
        return all(self.counts[(policy, n)] >= self.n_target for n in self.names)

    def finished(self) -> bool:
        return all(self.done(p) for p in self.policies)

    def scene(self, settled: int, policy_seed: int) -> tuple[int, list[str]]:
        """(target object index, the policies that attempt) of the scene after ``settled`` settled
        scenes of this set."""
        target = int(np.random.default_rng(policy_seed).integers(len(self.names)))
        if not self.targeted:
            return target, [p for p in self.policies if not all(self.done(q) for q in self.partners[p])]
        order = [(settled + j) % len(self.names) for j in range(len(self.names))]
        target = next(k for k in order if any(self.counts[(p, self.names[k])] < self.n_target for p in self.policies))
        needs = {p for p in self.policies if self.counts[(p, self.names[target])] < self.n_target}
        return target, [p for p in self.policies if self.partners[p] & needs]

    def count(self, policy: str, obj: str, valid: bool) -> bool:
        """Count a valid attempt at ``obj`` while the policy needs it; True when it counted."""
        if obj and valid and self.counts[(policy, obj)] < self.n_target:
            self.counts[(policy, obj)] += 1
            return True
        return False

    def shortfall(self, policy: str) -> dict[str, int]:
        """The attempts ``policy`` still lacks, per object (empty when done)."""
        return {
            n: self.n_target - self.counts[(policy, n)] for n in self.names if self.counts[(policy, n)] < self.n_target
        }
