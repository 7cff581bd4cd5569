"""The two-phase Bayesian Grasp policy (paper Sec. IV): global image -> one grasp (u, v, angle).

1. Grasp region estimation: the 20 windows of the 400 x 300 px image (``windows.py``) go through
   the GRE network; a window is positive when P(graspable) > 0.5. One positive window is drawn
   at random with the caller's ``numpy.random.Generator`` (as the paper), or the most confident
   one with ``select="most_confident"``. With no positive window the most confident window is
   used and the decision's ``notes`` say so.
2. Stable configuration generation: the 54 candidates of that window (3 x 3 positions x 6
   angles, ``patches.py``) go through the configuration network (the SCG, or the vision-only
   baseline for the comparison of Sec. V.D: same class, other network); the most probable one is
   returned (``candidate_rule="most_probable"``). When none has P > 0.5 it is still returned,
   with a note. ``candidate_rule="authors"`` is the authors' code's rule (``CANDIDATE_RULES``): a
   positive candidate drawn at random, and a window without one passed over for another
   positive window.

The grasp is always inside the image: candidate points lie 24.5 .. 74.5 px inside a window.

Use from a benchmark (Table I), with checkpoints written by ``bayesgrasp train``::

    from bayesgrasp.policy import load_policy
    bayesian = load_policy("runs/gre/model.pt", "runs/scg/model.pt")        # GRE + SCG
    vision = load_policy("runs/gre/model.pt", "runs/vision/model.pt")       # GRE + vision net
    u, v, angle_deg = bayesian.grasp(rgb, rng)   # rgb (300, 400, 3) uint8, rng np.random.Generator
    u, v, angle_deg = bayesian.grasp(rgb, rng, depth=depth)  # networks trained with --depth-channel

``u``, ``v`` [px] and ``angle_deg`` [deg] in [0, 180) follow docs/dataset_schema.md (u column,
v row, angle of the finger line from +u towards -v), i.e. what ``sim.Grasp`` takes. ``policy(rgb,
rng)`` returns the full ``GraspDecision`` (probabilities, chosen indices, notes, phase times);
``policy.name`` is "bayesian" or "vision_based", the column names of shared/reference/table1.json.
"""

from __future__ import annotations

import dataclasses
import time
from pathlib import Path

import numpy as np

from bayesgrasp.core.errors import InputError, UnknownNameError
from bayesgrasp.learning import networks
from bayesgrasp.learning import patches as patches_mod
from bayesgrasp.learning import windows as windows_mod

SELECT_MODES = ("random", "most_confident", "best_of_top_windows")
"""How the window is chosen: "random" among the positive ones (the paper), "most_confident", or
"best_of_top_windows" (this project's): the best candidate by the configuration network over the
``TOP_WINDOWS`` most confident positive windows (162 candidates instead of 54)."""

CANDIDATE_RULES = ("most_probable", "authors")
"""How phase 2 picks among a window's 54 candidates: "most_probable" (this project's first
reading of the paper, whose text does not say), or "authors", the rule of the authors' Table I
code (``predict_stage2`` of ``Bayesiangrasp.py``, looped in ``bayesianact.py``): a candidate
drawn at random among those classified positive (P > 0.5); a window with none is not grasped
at: their loop draws a positive window again, which here is the next one of the positive
windows in a random order (their networks are deterministic, so a redraw of the same window
gives the same answer). When no positive window has a positive candidate, the most probable
candidate of the first window is returned, with a note (their loop would keep redrawing)."""

TOP_WINDOWS = 3
"""Windows searched by ``select="best_of_top_windows"``."""
IMAGE_SHAPE = (300, 400, 3)
"""(height, width, channels) of the global RGB image the policy takes."""

POSITIVE_P = 0.5


@dataclasses.dataclass(frozen=True, eq=False)
class GraspDecision:
    """One grasp in global image pixels and how it was chosen.

    ``u_px``, ``v_px`` [px], ``angle_deg`` [deg] in [0, 180) (schema conventions);
    ``window_probs`` (20,) P(graspable) of every window; ``config_probs`` (54,) P(positive) of
    every candidate of the chosen window (index = position * 6 + angle); ``notes`` the fallbacks;
    ``phase_seconds`` the wall time [s] of phase 1 (GRE, 20 windows) and phase 2 (54 patches
    per window tried); ``windows_tried`` how many windows phase 2 searched (more than one only
    under the "authors" candidate rule, when a window had no positive candidate).
    """

    u_px: float
    v_px: float
    angle_deg: float
    window_index: int
    config_index: int
    window_probs: np.ndarray
    config_probs: np.ndarray
    notes: tuple[str, ...] = ()
    phase_seconds: tuple[float, float] = (float("nan"), float("nan"))
    windows_tried: int = 1

    @property
    def grasp(self) -> tuple[float, float, float]:
        return (self.u_px, self.v_px, self.angle_deg)

    @property
    def window_prob(self) -> float:
        return float(self.window_probs[self.window_index])

    @property
    def config_prob(self) -> float:
        return float(self.config_probs[self.config_index])


class TwoPhasePolicy:
    """Bayesian Grasp with ``config_net`` = SCG, or the vision-only baseline with the vision network.

    ``region_net`` is a GRE ``GraspNet``; ``config_net`` a patch ``GraspNet`` (kind "scg" or
    "vision"). ``select`` is one of ``SELECT_MODES`` ("random": the paper). ``prior_net``
    (optional, a "vision" network): candidates are ranked by P_config x P_prior instead of
    P_config alone (this project's ``bayesian_best``: the SCG's P(stable) times the vision
    network's P(not falling); ``config_probs`` then holds the products). ``candidate_rule``, one
    of ``CANDIDATE_RULES``: how phase 2 picks ("most_probable", or "authors": at random among
    the positive candidates, passing over windows that have none).
    """

    def __init__(
        self,
        region_net: networks.GraspNet,
        config_net: networks.GraspNet,
        select: str = "random",
        prior_net: networks.GraspNet | None = None,
        candidate_rule: str = "most_probable",
    ) -> None:
        if select not in SELECT_MODES:
            raise UnknownNameError(f"unknown select mode {select!r}; valid: {', '.join(SELECT_MODES)}")
        if candidate_rule not in CANDIDATE_RULES:
            raise UnknownNameError(f"unknown candidate rule {candidate_rule!r}; valid: {', '.join(CANDIDATE_RULES)}")
        if candidate_rule == "authors" and select == "best_of_top_windows":
            raise InputError(
                "the authors' candidate rule searches one window at a time: use select random or most_confident"
            )
        self.candidate_rule = candidate_rule
        if region_net.kind != "gre":
            raise InputError(f"region_net must be a 'gre' network, got kind {region_net.kind!r}")
        if config_net.kind not in ("scg", "vision"):
            raise InputError(f"config_net must be an 'scg' or 'vision' network, got kind {config_net.kind!r}")
        if prior_net is not None and prior_net.kind != "vision":
            raise InputError(f"prior_net must be a 'vision' network, got kind {prior_net.kind!r}")
        self.region_net, self.config_net, self.select = region_net.eval(), config_net.eval(), select
        self.prior_net = prior_net.eval() if prior_net is not None else None
        self.name = "bayesian" if config_net.kind == "scg" else "vision_based"
        if self.prior_net is not None:
            self.name = "bayesian_best"
        self.origins = windows_mod.window_origins(IMAGE_SHAPE[1], IMAGE_SHAPE[0])

    @property
    def needs_depth(self) -> bool:
        """Whether a configuration network takes the depth channel (``__call__`` then needs ``depth``)."""
        return any(n is not None and n.channels == 4 for n in (self.config_net, self.prior_net))

    def __call__(
        self,
        rgb: np.ndarray,
        rng: np.random.Generator,
        allowed_windows: np.ndarray | None = None,
        depth: np.ndarray | None = None,
    ) -> GraspDecision:
        """The grasp for the global image ``rgb`` (300, 400, 3) uint8; ``rng`` draws the window.

        ``allowed_windows`` (20,) bool, optional: only these windows may be chosen (a targeted
        grasp: the windows that show the object asked for, ``learning.windows.target_windows``); all when None
        or when it allows none. The GRE still ranks and thresholds them. ``depth`` (300, 400)
        float [m], the camera's depth image: required when a configuration network takes the
        depth channel (``needs_depth``), ignored otherwise.
        """
        rgb = np.asarray(rgb)
        if rgb.shape != IMAGE_SHAPE or rgb.dtype != np.uint8:
            raise InputError(f"rgb must be {IMAGE_SHAPE} uint8, got {rgb.shape} {rgb.dtype}")
        if self.needs_depth and depth is None:
            raise InputError(f"the {self.name} policy's networks take the depth channel: give depth (300, 400) [m]")
        notes: list[str] = []
        t0 = time.perf_counter()
        crops = windows_mod.crop_windows(rgb, self.origins)
        p_win = self.region_net.predict_proba(windows_mod.resize_windows(crops, self.region_net.input_px))
        allowed = np.ones(len(p_win), dtype=bool)
        if allowed_windows is not None:
            allowed_windows = np.asarray(allowed_windows, dtype=bool)
            if allowed_windows.shape != allowed.shape:
                raise InputError(f"allowed_windows must be ({len(allowed)},) bool, got shape {allowed_windows.shape}")
            if allowed_windows.any():
                allowed = allowed_windows
        positive = np.flatnonzero((p_win > POSITIVE_P) & allowed)
        if len(positive) == 0:
            k = int(np.flatnonzero(allowed)[np.argmax(p_win[allowed])])
            notes.append(
                f"no window classified graspable (max P={p_win[k]:.3f}); fell back to the most confident window"
            )
        elif self.select == "random":
            k = int(rng.choice(positive))
        else:
            k = int(positive[np.argmax(p_win[positive])])
        if self.candidate_rule == "authors":
            return self._authors_pick(rgb, depth, rng, k, positive, p_win, notes, t0, time.perf_counter())
        searched = [k]
        if self.select == "best_of_top_windows" and len(positive):
            searched = [int(w) for w in positive[np.argsort(-p_win[positive], kind="stable")][:TOP_WINDOWS]]
        t1 = time.perf_counter()
        per_window, p_all = self._window_probs(rgb, depth, searched)
        best = int(np.argmax(p_all))
        n_per = len(per_window[0])
        k = searched[best // n_per]
        candidates, p_cfg = per_window[best // n_per], p_all[(best // n_per) * n_per : (best // n_per + 1) * n_per]
        c = best % n_per
        if p_cfg[c] <= POSITIVE_P:
            notes.append(f"no configuration classified positive (max P={p_cfg[c]:.3f}); returned the most probable")
        t2 = time.perf_counter()
        u, v, a = candidates[c]
        p_win.flags.writeable = False
        p_cfg.flags.writeable = False
        return GraspDecision(float(u), float(v), float(a), k, c, p_win, p_cfg, tuple(notes), (t1 - t0, t2 - t1))

    def _window_probs(
        self, rgb: np.ndarray, depth: np.ndarray | None, windows: list[int]
    ) -> tuple[list[np.ndarray], np.ndarray]:
        """(candidates (54, 3) per window, P (54 x len(windows),)) of ``windows``, in one pass of
        each network: the configuration network's P, times the prior network's when there is one
        (P(stable) x P(not falling): both networks must agree)."""
        per_window = [patches_mod.window_candidates(tuple(self.origins[w])) for w in windows]
        candidates = np.concatenate(per_window)
        p = candidate_probs(self.config_net, rgb, depth, candidates)
        if self.prior_net is not None:
            p = p * candidate_probs(self.prior_net, rgb, depth, candidates)
        return per_window, p

    def _authors_pick(self, rgb, depth, rng, k, positive, p_win, notes, t0, t1) -> GraspDecision:
        """Phase 2 under the "authors" rule (``CANDIDATE_RULES``): window ``k`` first, then the
        other positive windows in a random order (``rng``), until one has a positive candidate;
        that window's candidate drawn at random among its positives."""
        rest = [int(w) for w in positive if w != k]
        order = [k] + [rest[i] for i in rng.permutation(len(rest))] if rest else [k]
        first = None
        for n, w in enumerate(order, start=1):
            (candidates,), p_cfg = self._window_probs(rgb, depth, [w])
            if first is None:
                first = (w, candidates, p_cfg)
            pos = np.flatnonzero(p_cfg > POSITIVE_P)
            if len(pos):
                c = int(rng.choice(pos))
                if n > 1:
                    notes.append(f"{n - 1} positive window(s) had no positive configuration; grasped in window {w}")
                break
        else:
            w, candidates, p_cfg = first
            c = int(np.argmax(p_cfg))
            notes.append(
                f"no configuration classified positive in {len(order)} window(s) (max P={p_cfg[c]:.3f} in the first); "
                "returned its most probable"
            )
            n = len(order)
        t2 = time.perf_counter()
        u, v, a = candidates[c]
        p_win.flags.writeable = False
        p_cfg.flags.writeable = False
        return GraspDecision(float(u), float(v), float(a), w, c, p_win, p_cfg, tuple(notes), (t1 - t0, t2 - t1), n)

    def grasp(
        self,
        rgb: np.ndarray,
        rng: np.random.Generator,
        allowed_windows: np.ndarray | None = None,
        depth: np.ndarray | None = None,
    ) -> tuple[float, float, float]:
        """(u_px, v_px, angle_deg) of the grasp for ``rgb`` (300, 400, 3) uint8, in image pixels."""
        return self(rgb, rng, allowed_windows, depth).grasp


def candidate_probs(
    net: networks.GraspNet, rgb: np.ndarray, depth: np.ndarray | None, candidates: np.ndarray
) -> np.ndarray:
    """(K,) P(positive) of patch network ``net`` for ``candidates`` (K, 3) rows (u, v, angle_deg)
    of the scene ``rgb`` (H, W, 3) uint8, with its ``depth`` (H, W) [m] when ``net`` takes the
    depth channel (``patches.network_image``)."""
    image = patches_mod.network_image(rgb, depth, net.channels)
    return net.predict_proba(patches_mod.extract_patches(image, candidates, net.input_px, net.patch_px))


def load_policy(
    region_checkpoint: str | Path,
    config_checkpoint: str | Path,
    select: str = "random",
    device: str = "cpu",
    prior_checkpoint: str | Path | None = None,
    candidate_rule: str = "most_probable",
) -> TwoPhasePolicy:
    """A ``TwoPhasePolicy`` from ``bayesgrasp train`` checkpoints (``model.pt``).

    ``region_checkpoint`` must hold a GRE network; ``config_checkpoint`` an SCG network (the
    Bayesian Grasp policy, ``name`` "bayesian") or a vision network (the vision-only baseline,
    "vision_based"). ``select``: "random" (the paper) or "most_confident"; ``candidate_rule``:
    one of ``CANDIDATE_RULES``. ``InputError`` for a missing file or a network of the wrong kind.
    """
    from bayesgrasp.learning import training

    if select not in SELECT_MODES:
        raise UnknownNameError(f"unknown select mode {select!r}; valid: {', '.join(SELECT_MODES)}")
    region = training.load_checkpoint(region_checkpoint, device, kinds=("gre",))
    config = training.load_checkpoint(config_checkpoint, device, kinds=("scg", "vision"))
    prior = None
    if prior_checkpoint is not None:
        prior = training.load_checkpoint(prior_checkpoint, device, kinds=("vision",))
    return TwoPhasePolicy(region, config, select, prior, candidate_rule)
