"""Table I's configuration: the policies, the object sets, the success threshold and
``Table1Config`` (saved with every run's outputs)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from bayesgrasp.core.constants import STABLE_MIN_SCORE
from bayesgrasp.core.errors import InputError, UnknownNameError, check_count, check_range
from bayesgrasp.core.options import option

PAPER_POLICIES = ("vision_based", "bayesian")
BETTER_POLICIES = ("bayesian_best",)
"""This project's configuration choice on the same networks and the same window: the candidate
with the largest P_SCG(stable) x P_vision(not falling) (``benchmarks.policies.SECOND_FACTOR_NETWORK``).
(The other variant measured, the best SCG candidate of the three most confident windows,
``select="best_of_top_windows"``, gained nothing: 51 % against the paper policy's 51 %.)"""
LEARNED_POLICIES = PAPER_POLICIES + BETTER_POLICIES
REFERENCE_POLICIES = ("random", "heuristic", "oracle")
ALL_POLICIES = PAPER_POLICIES + BETTER_POLICIES + REFERENCE_POLICIES
PAIRED = (("bayesian", "vision_based"), ("bayesian_best", "vision_based"))
"""(policy, against) of the paired tests, each on the scenes where both made a valid attempt."""
SETS = ("known", "novel")
CANDIDATE_RULES = ("most_probable", "authors")
"""``bayesgrasp.policy.CANDIDATE_RULES`` (repeated here so that the config loads without torch;
``tests/test_table1.py`` checks they agree)."""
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
    candidate_rule: str = option(
        "authors",
        "how the paper's two policies (vision_based, bayesian) pick among a window's 54 candidates: authors "
        "(their Table I code: at random among those classified positive, a window without any passed over for "
        "another positive window) or most_probable; bayesian_best always takes its most probable",
        metavar="RULE",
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
        if self.candidate_rule not in CANDIDATE_RULES:
            raise UnknownNameError(
                f"unknown candidate rule {self.candidate_rule!r}; valid: {', '.join(CANDIDATE_RULES)}"
            )
        from bayesgrasp.sim.worlds import check_world_name

        check_world_name(self.world)

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, d: dict) -> Table1Config:
        """The config of ``to_dict`` (lists back to tuples), validated again."""
        return cls(**{k: tuple(v) if isinstance(v, list) else v for k, v in d.items()})
