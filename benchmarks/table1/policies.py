"""The policies as Table I runs them, each an object with a name: the learned ones (the
two-phase policy's ``grasp``, ``benchmarks.policies`` loads the networks) and the three
references the paper lacks (``random``, ``heuristic``, ``oracle``), plus the attribution of an
attempt to an object.

A policy proposes one or more candidate grasps for a scene (``candidates``); the runner simulates
each distinct candidate once and the policy keeps one (``pick``): the first for every policy but
the oracle, which keeps its best by score (a choice made after the simulation, so its attempt is
listed after those of the policies that chose before it).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from bayesgrasp.benchmarks.table1.config import ALL_POLICIES, LEARNED_POLICIES, Table1Config
from bayesgrasp.core.errors import InputError

GraspTuple = tuple[float, float, float]
"""(u_px, v_px, angle_deg) in the scene's global image."""
PolicyFn = Callable[[np.ndarray, np.random.Generator, "np.ndarray | None", np.ndarray], GraspTuple]
"""A learned policy: (rgb, rng, allowed_windows, depth) -> (u_px, v_px, angle_deg) (``TwoPhasePolicy.grasp``)."""


@dataclass(frozen=True)
class SceneView:
    """What a policy sees of one scene: the global image, depth and object mask, the target
    object (0-based; the reference policies' object), the GRE windows allowed to the learned
    policies (None: any), and the scene's policy seed."""

    rgb: np.ndarray
    depth: np.ndarray
    mask: np.ndarray
    target: int
    allowed: np.ndarray | None
    policy_seed: int

    def rng(self, policy: str) -> np.random.Generator:
        """The random stream of ``policy`` in this scene (its own, whichever others run)."""
        return np.random.default_rng([self.policy_seed, ALL_POLICIES.index(policy)])


class Policy:
    """A Table I policy: ``candidates`` for a scene, and the one of them it ``pick``s."""

    name: str
    picks_after_simulation: ClassVar[bool] = False
    """True when the choice among the candidates needs their simulated outcomes (the oracle)."""

    def candidates(self, view: SceneView) -> list[GraspTuple]:
        raise NotImplementedError

    def pick(self, valid: Sequence[bool], scores: Sequence[float]) -> int:
        """The index of the candidate attempted, given each candidate's validity and score."""
        return 0


@dataclass(frozen=True)
class LearnedPolicy(Policy):
    """A network policy (``vision_based``, ``bayesian``, ``bayesian_best``): one grasp from ``fn``."""

    name: str
    fn: PolicyFn

    def candidates(self, view: SceneView) -> list[GraspTuple]:
        return [self.fn(view.rgb, view.rng(self.name), view.allowed, view.depth)]


@dataclass(frozen=True)
class RandomPolicy(Policy):
    """A random pixel of the target and a random angle."""

    name: str = "random"

    def candidates(self, view: SceneView) -> list[GraspTuple]:
        return [random_grasp(view.mask, view.target, view.rng(self.name))]


@dataclass(frozen=True)
class HeuristicPolicy(Policy):
    """The centroid of the target's pixels, fingers across its principal axis."""

    name: str = "heuristic"

    def candidates(self, view: SceneView) -> list[GraspTuple]:
        return [heuristic_grasp(view.mask, view.target)]


@dataclass(frozen=True)
class OraclePolicy(Policy):
    """The best by score of ``samples`` simulated grasps at the target: the heuristic grasp and
    ``samples - 1`` random ones drawn like the random policy's (the first is its grasp, the same
    trial simulated once), so the ceiling is never below the heuristic on the same scene. Of the
    valid candidates (all, if none is valid) the first with the largest score."""

    samples: int = 8
    name: str = "oracle"
    picks_after_simulation: ClassVar[bool] = True

    def candidates(self, view: SceneView) -> list[GraspTuple]:
        rng = view.rng(RandomPolicy.name)
        return [heuristic_grasp(view.mask, view.target)] + [
            random_grasp(view.mask, view.target, rng) for _ in range(self.samples - 1)
        ]

    def pick(self, valid: Sequence[bool], scores: Sequence[float]) -> int:
        among = [i for i, ok in enumerate(valid) if ok] or list(range(len(valid)))
        return max(among, key=lambda i: scores[i])


def make_policies(config: Table1Config, learned: dict[str, PolicyFn] | None = None) -> list[Policy]:
    """The policies of ``config``, in its order; InputError for a learned one without its callable."""
    learned = dict(learned or {})
    out: list[Policy] = []
    for p in config.policies:
        if p in LEARNED_POLICIES:
            if p not in learned:
                raise InputError(f"policy {p!r} needs trained networks (give the checkpoints), or leave it out")
            out.append(LearnedPolicy(p, learned[p]))
        elif p == "oracle":
            out.append(OraclePolicy(config.oracle_samples))
        else:
            out.append({"random": RandomPolicy, "heuristic": HeuristicPolicy}[p]())
    return out


def object_pixels(mask: np.ndarray, k: int) -> np.ndarray:
    """(n, 2) (u, v) pixels of object k (0-based) in the scene mask."""
    vs, us = np.nonzero(mask == k + 1)
    return np.stack([us, vs], axis=1).astype(float)


def random_grasp(mask: np.ndarray, k: int, rng: np.random.Generator) -> GraspTuple:
    """A random pixel of object k and a random angle in [0, 180)."""
    px = object_pixels(mask, k)
    if len(px) == 0:
        return (
            float(rng.uniform(0, mask.shape[1] - 1)),
            float(rng.uniform(0, mask.shape[0] - 1)),
            float(rng.uniform(0, 180)),
        )
    u, v = px[rng.integers(len(px))]
    return float(u), float(v), float(rng.uniform(0.0, 180.0))


def heuristic_grasp(mask: np.ndarray, k: int) -> GraspTuple:
    """Centroid of object k's pixels, finger line across its principal axis (image moments)."""
    px = object_pixels(mask, k)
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
        px = object_pixels(mask, k)
        if len(px):
            dist = float(np.min(np.hypot(px[:, 0] - u, px[:, 1] - v)))
            if dist < best_d:
                best, best_d = name, dist
    return best if best_d <= radius_px else ""
