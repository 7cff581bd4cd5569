"""What a Table I run gives: every ``Attempt`` and the ``Table1Result`` that counts them (the
scored attempts per object and policy, the misses, the paired tests)."""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass, field

from bayesgrasp.benchmarks.table1.config import PAIRED, SUCCESS_SCORE, Table1Config
from bayesgrasp.core.stats import PairedTest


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

    @classmethod
    def from_dict(cls, d: dict) -> Attempt:
        """The attempt of ``dataclasses.asdict`` (a null score, strict JSON's NaN, is NaN again)."""
        score = d["score"]
        return cls(**{**d, "score": float("nan") if score is None else float(score)})


@dataclass
class Table1Result:
    config: Table1Config
    attempts: list[Attempt] = field(default_factory=list)
    objects: dict[str, tuple[str, ...]] = field(default_factory=dict)  # set -> object names
    scenes_used: dict[str, int] = field(default_factory=dict)
    shortfall: dict[str, dict[str, int]] = field(default_factory=dict)  # "set/policy" -> object -> missing

    def to_json(self) -> str:
        """The run as strict JSON (NaN scores as null): what ``from_json`` reads back, equal."""
        from bayesgrasp.core.outputs import strict_json

        return strict_json(
            {
                "config": self.config.to_dict(),
                "attempts": [dataclasses.asdict(a) for a in self.attempts],
                "objects": self.objects,
                "scenes_used": self.scenes_used,
                "shortfall": self.shortfall,
            }
        )

    @classmethod
    def from_json(cls, text: str) -> Table1Result:
        d = json.loads(text)
        return cls(
            config=Table1Config.from_dict(d["config"]),
            attempts=[Attempt.from_dict(a) for a in d["attempts"]],
            objects={k: tuple(v) for k, v in d["objects"].items()},
            scenes_used=dict(d["scenes_used"]),
            shortfall={k: dict(v) for k, v in d["shortfall"].items()},
        )

    def scored(self, set_name: str, policy: str, obj: str) -> list[Attempt]:
        """The first N valid attempts of ``policy`` at ``obj`` in scene order."""
        n = self.config.attempts_per_object
        rows = [
            a
            for a in self.attempts
            if a.set_name == set_name and a.policy == policy and a.object_name == obj and a.valid
        ]
        return rows[:n]

    def successes(self, set_name: str, policy: str, obj: str) -> tuple[int, int]:
        """(successes, attempts) among the scored attempts of ``policy`` at ``obj``."""
        rows = self.scored(set_name, policy, obj)
        return sum(a.success for a in rows), len(rows)

    def rate(self, set_name: str, policy: str, obj: str) -> float:
        """The success rate of ``policy`` at ``obj`` (NaN without scored attempts)."""
        k, n = self.successes(set_name, policy, obj)
        return k / n if n else float("nan")

    def misses(self, set_name: str, policy: str) -> int:
        return sum(1 for a in self.attempts if a.set_name == set_name and a.policy == policy and not a.object_name)

    def paired(self, set_name: str, policy: str, against: str) -> PairedTest:
        """The paired comparison of ``policy`` with ``against`` over every scene of ``set_name``
        in which both made a valid attempt (a miss is a failed attempt), whichever object each
        chose: both saw the same settled scene, image and trial seed."""
        by: dict[int, dict[str, Attempt]] = {}
        for a in self.attempts:
            if a.set_name == set_name and a.policy in (policy, against) and a.valid:
                by.setdefault(a.scene, {})[a.policy] = a
        pairs = [(d[policy], d[against]) for d in by.values() if policy in d and against in d]
        return PairedTest.of(
            set_name,
            policy,
            against,
            [(x.success, y.success) for x, y in pairs],
            against_held_unstable=sum(1 for _, y in pairs if y.held_unstable),
        )

    def paired_tests(self) -> list[PairedTest]:
        """Every ``PAIRED`` comparison whose two policies ran, per set."""
        pols = set(self.config.policies)
        return [self.paired(set_name, p, q) for set_name in self.objects for p, q in PAIRED if p in pols and q in pols]
