"""The statistics of the paired policy comparisons (Table I, the candidate ceiling): the exact
McNemar test, the Wilson interval and ``PairedTest``. Standard library and NumPy only (issue 26:
one home, in ``core``, for what ``benchmarks.table1`` held and ``benchmarks.candidate_ceiling``
imported from it).

The McNemar p-value is computed exactly (integer binomial sums, one rounding at the end); it
agrees with ``scipy.stats.binomtest(b, b + c, 0.5).pvalue``, which this module used before, to
within 1e-13 relative (scipy's incomplete-beta route differs from the exact value in the last
bits). The normal quantiles are scipy's ``norm.ppf`` values, written out.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from bayesgrasp.core.formatting import pct

ALPHA = 0.05
"""Level of the paired test's verdict."""
Z_975 = 1.959963984540054
"""The standard normal's 0.975 quantile (two-sided 95 %; scipy ``norm.ppf(0.975)``)."""
Z_80 = 0.8416212335729143
"""The standard normal's 0.8 quantile (80 % power; scipy ``norm.ppf(0.8)``)."""


def mcnemar_exact(b: int, c: int) -> float:
    """Two-sided exact McNemar p-value for ``b`` pairs where only the first policy succeeded and
    ``c`` where only the second did: the binomial test of b against b + c trials at 1/2
    (the concordant pairs carry no information on the difference). 1.0 when b + c = 0."""
    if b < 0 or c < 0:
        raise ValueError(f"discordant counts must be >= 0, got {b}, {c}")
    n, k = int(b + c), int(min(b, c))
    if n == 0 or 2 * k == n:
        return 1.0
    tail = sum(math.comb(n, i) for i in range(k + 1))  # P(X <= k) * 2^n; the other tail is equal
    return float(min(Fraction(2 * tail, 2**n), Fraction(1)))


def wilson_interval(successes: int, n: int, z: float = Z_975) -> tuple[float, float]:
    """Wilson score interval for a binomial proportion (95 % by default); (nan, nan) for n = 0."""
    if n == 0:
        return float("nan"), float("nan")
    if not 0 <= successes <= n:
        raise ValueError(f"successes must be in [0, {n}], got {successes}")
    p = successes / n
    denom = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    lo = 0.0 if successes == 0 else max(0.0, centre - half)
    hi = 1.0 if successes == n else min(1.0, centre + half)
    return lo, hi


@dataclass(frozen=True)
class PairedTest:
    """``policy`` against ``against`` on the scenes of ``set_name`` where both made a valid attempt.

    ``only_policy`` / ``only_against``: pairs where only that one succeeded; ``both`` / ``neither``
    the concordant ones. ``verdict``: "better" or "worse" when ``p_value`` < ``ALPHA``, else
    "undecided".
    """

    set_name: str
    policy: str
    against: str
    n_pairs: int
    both: int
    only_policy: int
    only_against: int
    neither: int
    p_value: float
    against_held_unstable: int = 0
    """Pairs in which ``against`` failed by holding its object without stability (it slipped or
    fell): the most scenes a stability label could win back from it, everything else equal."""

    @classmethod
    def of(
        cls, set_name: str, policy: str, against: str, pairs: list[tuple[bool, bool]], against_held_unstable: int = 0
    ) -> PairedTest:
        """The test of ``pairs`` of (policy succeeded, against succeeded), one per scene."""
        both = sum(1 for x, y in pairs if x and y)
        only_p = sum(1 for x, y in pairs if x and not y)
        only_a = sum(1 for x, y in pairs if y and not x)
        return cls(
            set_name=set_name,
            policy=policy,
            against=against,
            n_pairs=len(pairs),
            both=both,
            only_policy=only_p,
            only_against=only_a,
            neither=len(pairs) - both - only_p - only_a,
            p_value=mcnemar_exact(only_p, only_a),
            against_held_unstable=against_held_unstable,
        )

    @property
    def headroom(self) -> float:
        """``against_held_unstable`` as a fraction of the pairs."""
        return self.against_held_unstable / self.n_pairs if self.n_pairs else float("nan")

    @property
    def pairs_needed(self) -> float:
        """Paired scenes a McNemar test at ``ALPHA`` needs for 80 % power to detect a gain of
        ``headroom`` (the policy winning back every held-but-unstable failure of ``against``) with
        the discordant share observed here: Connor's (1987) approximation
        n = (z_{1-a/2} sqrt(psi) + z_{0.8} sqrt(psi - d^2))^2 / d^2, d = headroom, psi = the
        discordant share (at least d). Infinite when there is no headroom."""
        d = self.headroom
        if not self.n_pairs or d <= 0:
            return float("inf")
        psi = max((self.only_policy + self.only_against) / self.n_pairs, d)
        za, zb = Z_975, Z_80  # ALPHA = 0.05, two-sided; power 0.8
        return float(np.ceil((za * np.sqrt(psi) + zb * np.sqrt(max(psi - d * d, 0.0))) ** 2 / (d * d)))

    def headroom_line(self) -> str:
        n = self.pairs_needed
        need = "no gain is possible" if not np.isfinite(n) else f"about {n:.0f} paired scenes for 80 % power"
        return (
            f"{self.set_name} set: {self.against} held the target but slipped or fell in {self.against_held_unstable} "
            f"of {self.n_pairs} scenes (headroom {pct(self.headroom)} %): a stability label that won back all of "
            f"them, other discordant scenes as here, needs {need}"
        )

    @property
    def rate_policy(self) -> float:
        return (self.both + self.only_policy) / self.n_pairs if self.n_pairs else float("nan")

    @property
    def rate_against(self) -> float:
        return (self.both + self.only_against) / self.n_pairs if self.n_pairs else float("nan")

    @property
    def verdict(self) -> str:
        if self.p_value < ALPHA and self.only_policy != self.only_against:
            return "better" if self.only_policy > self.only_against else "worse"
        return "undecided"

    def line(self) -> str:
        return (
            f"{self.set_name} set: {self.policy} {pct(self.rate_policy)} % vs {self.against} "
            f"{pct(self.rate_against)} % on the same {self.n_pairs} scenes; only {self.policy} succeeded in "
            f"{self.only_policy}, only {self.against} in {self.only_against}; McNemar exact p = {self.p_value:.3g}: "
            f"**{self.verdict}** at {ALPHA}"
        )

    def to_dict(self) -> dict:
        return {
            **dataclasses.asdict(self),
            "rate_policy": self.rate_policy,
            "rate_against": self.rate_against,
            "verdict": self.verdict,
            "headroom": self.headroom,
            "pairs_needed": self.pairs_needed if np.isfinite(self.pairs_needed) else None,
        }
