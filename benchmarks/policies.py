"""The learned Table I policies from a models folder, as ``bayesgrasp reproduce`` writes it.

A models folder holds one subfolder per network, each with the ``model.pt`` that
``bayesgrasp train`` / ``eval`` saves: ``gre/`` (grasp region estimation), ``scg/`` (stable
configuration generation) and ``vision/`` (the vision-only baseline). The paper's two policies
share the GRE: ``bayesian`` = GRE + SCG, ``vision_based`` = GRE + vision network.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from bayesgrasp.core.errors import InputError

NETWORKS = ("gre", "scg", "vision")
"""Subfolders of a models folder, one per network, each holding ``model.pt``."""

RANKING_NETWORK = {"bayesian": "scg", "vision_based": "vision", "bayesian_best": "scg"}
"""The network that ranks each learned policy's candidates in its GRE window (phase 2; all use
the GRE first): the SCG (stable-configuration generation) or the vision-only baseline."""

SECOND_FACTOR_NETWORK = {"bayesian_best": "vision"}
"""Learned policies that rank candidates by the product P_SCG(stable) x P_vision(not falling):
the network of the second factor (``policy.TwoPhasePolicy``'s ``prior_net``; the paper's prior
is the tactile one, so it is not called the prior here): ``bayesian_best`` = GRE + SCG x vision network. Chosen on the candidate-ceiling
benchmark (its own seeds), never on Table I scenes: the product's top candidate succeeded in
70 % of 20 known scenes against 60 % (vision) and 50 % (SCG), 60 / 60 / 45 % on 20 novel ones."""


def checkpoint_files(models: str | Path, kinds) -> dict[str, Path]:
    """{kind: models/kind/model.pt} for ``kinds`` (of ``NETWORKS``); InputError naming every one missing."""
    root = Path(models)
    files = {k: root / k / "model.pt" for k in kinds}
    missing = [str(f) for f in files.values() if not f.is_file()]
    if missing:
        raise InputError(f"--models {root}: missing checkpoint(s) {', '.join(missing)}")
    return files


def load_networks(models: str | Path, kinds) -> dict:
    """{kind: GraspNet} loaded from ``models`` for ``kinds`` (checked first, see ``checkpoint_files``)."""
    from bayesgrasp.learning.training import load_checkpoint

    return {k: load_checkpoint(f, kinds=(k,)) for k, f in checkpoint_files(models, kinds).items()}


def needed_checkpoints(models: str | Path | None, wanted: tuple[str, ...]) -> tuple[list[str], dict[str, Path]]:
    """(the learned policies in ``wanted``, {network kind: checkpoint} they need), checked without
    loading anything: InputError when a learned policy is wanted and ``models`` is None or lacks
    a checkpoint it needs."""
    need = [p for p in wanted if p in RANKING_NETWORK]
    if not need:
        return [], {}
    if models is None:
        raise InputError(
            f"policies {', '.join(need)} need --models DIR (gre/, scg/, vision/ with model.pt); "
            "or choose --policies random,heuristic,oracle"
        )
    required = (
        {"gre"}
        | {RANKING_NETWORK[p] for p in need}
        | {SECOND_FACTOR_NETWORK[p] for p in need if p in SECOND_FACTOR_NETWORK}
    )
    return need, checkpoint_files(models, sorted(required))


def learned_policies(
    models: str | Path | None, wanted: tuple[str, ...], select: str, candidate_rule: str = "most_probable"
) -> dict:
    """{"vision_based"/"bayesian"/"bayesian_best": callable(rgb, rng, allowed_windows, depth) -> grasp} for the
    learned policies in ``wanted``.

    ``select``: the GRE window choice among positives ("random", as the paper, or
    "most_confident"); ``candidate_rule`` (``bayesgrasp.policy.CANDIDATE_RULES``): how the
    paper's two policies pick among a window's candidates (``bayesian_best``, this project's
    ranking, always takes its most probable). InputError when a learned policy is wanted and
    ``models`` is None or lacks a checkpoint it needs.
    """
    need, files = needed_checkpoints(models, wanted)
    if not need:
        return {}
    from bayesgrasp.policy import load_policy

    out = {}
    for p in ("bayesian", "vision_based", "bayesian_best"):  # the order the CLI always loaded them in
        if p in need:
            prior = files[SECOND_FACTOR_NETWORK[p]] if p in SECOND_FACTOR_NETWORK else None
            rule = "most_probable" if p == "bayesian_best" else candidate_rule
            out[p] = load_policy(
                files["gre"], files[RANKING_NETWORK[p]], select=select, prior_checkpoint=prior, candidate_rule=rule
            ).grasp
    return out


@dataclass(frozen=True)
class LearnedSource:
    """Where the learned policies come from: a models folder and the GRE window choice
    (``learned_policies``' arguments). Unlike the policies themselves (closures over loaded
    networks) it pickles, so a Table I set run in another process loads its own
    (``run_table1(processes=2)``)."""

    models: str | Path | None
    select: str = "random"

    def policies(self, wanted: tuple[str, ...], candidate_rule: str = "most_probable") -> dict:
        """``learned_policies(self.models, wanted, self.select, candidate_rule)``."""
        return learned_policies(self.models, wanted, self.select, candidate_rule)

    def check(self, wanted: tuple[str, ...]) -> None:
        """The checkpoints ``policies(wanted)`` would load are there (``needed_checkpoints``)."""
        needed_checkpoints(self.models, wanted)
