"""Grasp candidates on and around an object of a scene, drawn from its image alone; the one
principal-axis routine (``object_frame``) every grasp sampler and heuristic uses.

The distribution (docs/design-notes/datagen.md) is defined in the image, from the object's
pixels in ``/scenes/object_mask``: their centroid ``c``, principal (long) axis ``e1`` and
minor axis ``e2`` (PCA), and half-extents ``L`` along ``e1`` and ``D`` along ``e2`` [px].

Position, one of two modes:

- "on" (probability ``1 - p_around``): ``c + t e1 + n e2`` with ``t ~ U(-L, L)`` (the whole
  length, near and far from the centre of mass alike) and ``n ~ N(0, (lateral_sigma_frac D)^2)``.
- "around" (probability ``p_around``): uniform over the oriented box of the object grown by
  ``around_margin_px`` on every side: edges, ends and near misses (mostly failures).

Angle (finger line), one of two modes:

- "across" (probability ``1 - p_uniform_angle``): along ``e2`` (the fingers close across the
  long axis) plus ``N(0, angle_sigma_deg^2)``;
- "uniform" (probability ``p_uniform_angle``): ``U(0, 180)``, every SCG angle bin.

u, v are clipped into the image and every value is rounded to float32 *before* the trial,
so the stored grasp is exactly the grasp that was run.

``sample_window_grasps`` (scheme ``windows``, issue 22) draws grasps where the policy looks: with
probability ``p_policy`` one of the 54 candidates of one of the object's GRE windows (the windows
whose central region holds an object pixel, ``core.window_geometry.target_windows``; the window,
the 3 x 3 position and the 6 angles uniform), jittered by ``N(0, policy_jitter_px^2)`` in u and v
and ``N(0, policy_jitter_deg^2)`` in angle; else the authors' draw. Most such candidates lie beside
the object or across it at a wrong angle, which is what the networks must learn to rank; the
authors' share keeps the grasps on the object that the paper's dataset holds.

``sample_dense_grasps`` (scheme ``dense``, issue 22) simulates whole windows, as the candidate bank
does: each block of 54 grasps of a scene is every candidate of one of the object's GRE windows (the
windows drawn without repetition while the object has that many, uniformly; the candidates in
``window_candidates`` order, no jitter), and the file records each grasp's window and candidate
(``/grasps/window``, ``/grasps/candidate``), so that a loss over a window's candidates can be
written (``TrainConfig.window_loss_weight``). A scene's grasps must be a multiple of 54.

``sample_pixel_grasps`` is the metric-consistency benchmark's distribution: a pixel uniform
over the object's pixels (off-centre grasps as likely as their share of the object) and an
angle uniform in [0, 180) or across the object with a uniform jitter.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from bayesgrasp.core.errors import InputError

SCHEMES = ("text", "authors", "windows", "dense")
"""The grasp samplers (``SamplingConfig.scheme``); a world names one (``sim/worlds.py``)."""


@dataclass(frozen=True)
class SamplingConfig:
    """Parameters of the grasp-candidate distribution (see the module docstring).

    p_around: probability of the "around" position mode. around_margin_px: growth of the
    object's oriented box in that mode [px]. lateral_sigma_frac: sigma of the "on" mode's
    offset across the object, as a fraction of its half-width. p_uniform_angle: probability
    of a uniform angle. angle_sigma_deg: spread of the "across" angle [deg]. scheme: "text"
    (the distribution above, ``sample_grasps``) or "authors" (``sample_authors_grasps``: the
    authors' dataset sampler; the fields above are then unused) or "windows"
    (``sample_window_grasps``) or "dense" (``sample_dense_grasps``: whole windows). window_px: the authors' window around the drawn pixel whose
    principal axis sets the angle [px]. p_policy: the windows sampler's share of policy
    candidates (default 0.7: most of the data where the policy ranks, a third on the object as
    the paper's). policy_jitter_px, policy_jitter_deg: their jitter (default 4 px, a sixth of the
    25 px grid cell, and 5 deg, a sixth of the 30 deg angle step: between the candidates without
    blurring which one was meant).
    """

    p_around: float = 0.15
    around_margin_px: float = 25.0
    lateral_sigma_frac: float = 0.35
    p_uniform_angle: float = 0.25
    angle_sigma_deg: float = 12.0
    scheme: str = "text"
    window_px: float = 40.0
    p_policy: float = 0.7
    policy_jitter_px: float = 4.0
    policy_jitter_deg: float = 5.0

    def __post_init__(self) -> None:
        for name in ("p_around", "p_uniform_angle", "p_policy"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and 0.0 <= v <= 1.0):
                raise InputError(f"sampling {name} must be in [0, 1], got {v!r}")
        if self.scheme not in SCHEMES:
            raise InputError(f"sampling scheme must be one of {', '.join(SCHEMES)}, got {self.scheme!r}")
        if not (isinstance(self.window_px, (int, float)) and 3 <= self.window_px <= 400):
            raise InputError(f"sampling window_px must be in [3, 400] px, got {self.window_px!r}")
        for name in (
            "around_margin_px",
            "lateral_sigma_frac",
            "angle_sigma_deg",
            "policy_jitter_px",
            "policy_jitter_deg",
        ):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise InputError(f"sampling {name} must be a finite number >= 0, got {v!r}")


@dataclass(frozen=True)
class ObjectFrame:
    """An object's footprint in the image: centroid (u, v) [px], unit axes, half-extents [px]."""

    center_px: np.ndarray
    major: np.ndarray
    minor: np.ndarray
    half_length_px: float
    half_width_px: float

    @property
    def axis_deg(self) -> float:
        """Image angle [deg] in [0, 180) of the principal (long) axis, from +u towards -v."""
        return angle_of(self.major)

    @property
    def across_deg(self) -> float:
        """Finger-line angle [deg] in [0, 180) across the object (along the minor axis)."""
        return angle_of(self.minor)


def object_frame(mask: np.ndarray, label: int) -> ObjectFrame:
    """PCA frame of the pixels ``mask == label``; InputError when the object is not visible."""
    vs, us = np.nonzero(mask == label)
    if len(us) < 3:
        raise InputError(f"object {label - 1} is not visible in the scene image ({len(us)} pixels)")
    pts = np.stack([us, vs], axis=1).astype(np.float64)
    c = pts.mean(axis=0)
    cov = np.cov((pts - c).T)
    w, vecs = np.linalg.eigh(cov)
    major = vecs[:, 1]
    # fix the sign so the frame does not depend on eigh's choice
    if major[0] < 0 or (major[0] == 0 and major[1] < 0):
        major = -major
    minor = np.array([-major[1], major[0]])
    t = (pts - c) @ major
    n = (pts - c) @ minor
    half_len = max(float(np.max(np.abs(t))), 0.5)
    half_wid = max(float(np.max(np.abs(n))), 0.5)
    return ObjectFrame(c, major, minor, half_len, half_wid)


def angle_of(direction_uv: np.ndarray) -> float:
    """Finger-line angle [deg] in [0, 180) of an image direction (du, dv): from +u towards -v."""
    return math.degrees(math.atan2(-float(direction_uv[1]), float(direction_uv[0]))) % 180.0  # core/fpmath.py


def sample_grasps(
    frame: ObjectFrame, k: int, rng: np.random.Generator, cfg: SamplingConfig, width_px: int, height_px: int
) -> np.ndarray:
    """(k, 3) float32 grasps (u_px, v_px, angle_deg), drawn as the module docstring says."""
    around = rng.random(k) < cfg.p_around
    t_on = rng.uniform(-frame.half_length_px, frame.half_length_px, k)
    n_on = rng.normal(0.0, cfg.lateral_sigma_frac * frame.half_width_px, k)
    m = cfg.around_margin_px
    t_ar = rng.uniform(-frame.half_length_px - m, frame.half_length_px + m, k)
    n_ar = rng.uniform(-frame.half_width_px - m, frame.half_width_px + m, k)
    t = np.where(around, t_ar, t_on)
    n = np.where(around, n_ar, n_on)
    uv = frame.center_px[None] + t[:, None] * frame.major[None] + n[:, None] * frame.minor[None]
    uniform = rng.random(k) < cfg.p_uniform_angle
    across = angle_of(frame.minor)
    a_across = across + rng.normal(0.0, cfg.angle_sigma_deg, k)
    a_uniform = rng.uniform(0.0, 180.0, k)
    angle = np.mod(np.where(uniform, a_uniform, a_across), 180.0)
    out = np.empty((k, 3), dtype=np.float32)
    out[:, 0] = np.clip(uv[:, 0], 0, width_px - 1)
    out[:, 1] = np.clip(uv[:, 1], 0, height_px - 1)
    out[:, 2] = angle
    out[:, 2] = np.where(out[:, 2] >= 180.0, 0.0, out[:, 2])  # float32 rounding of 179.99999
    return out


def sample_authors_grasps(
    mask: np.ndarray, label: int, k: int, rng: np.random.Generator, window_px: float, width_px: int, height_px: int
) -> np.ndarray:
    """(k, 3) float32 grasps (u_px, v_px, angle_deg) as the authors' data collection drew them
    (their ``tactile_prior.py``): a pixel uniform over the object's pixels ``mask == label``, the
    fingers across the principal axis of the object's pixels in the ``window_px`` square around
    it (their 40 px window; PCA of the pixel coordinates, the second moments their
    ``theta_calculate`` uses). Their rule that redraws pixels within 50 px of the image border
    never applies to our objects near the image centre and is left out."""
    us, vs = _object_pixels(mask, label)
    out = np.empty((k, 3), dtype=np.float32)
    for i in range(k):
        out[i] = _authors_grasp(us, vs, rng, window_px, width_px, height_px)
    out[:, 2] = np.where(out[:, 2] >= 180.0, 0.0, out[:, 2])
    return out


def _object_pixels(mask: np.ndarray, label: int) -> tuple[np.ndarray, np.ndarray]:
    """(u, v) pixel coordinates of ``mask == label``, each (N,); refused below 3 pixels."""
    vs, us = np.nonzero(mask == label)
    if len(us) < 3:
        raise InputError(f"object {label - 1} is not visible in the scene image ({len(us)} pixels)")
    return us, vs


def _authors_grasp(
    us: np.ndarray, vs: np.ndarray, rng: np.random.Generator, window_px: float, width_px: int, height_px: int
) -> tuple[float, float, float]:
    """One grasp of the authors' draw over the object's pixels ``(us, vs)`` (one integer draw)."""
    half = window_px / 2.0
    j = int(rng.integers(len(us)))
    u, v = us[j], vs[j]
    near = (np.abs(us - u) <= half) & (np.abs(vs - v) <= half)
    pts = np.stack([us[near], vs[near]], axis=1).astype(np.float64)
    if len(pts) >= 3:
        _, vecs = np.linalg.eigh(np.cov((pts - pts.mean(axis=0)).T))
        major = vecs[:, 1]
    else:  # pragma: no cover - a window holds at least the pixel and its neighbours
        major = np.array([1.0, 0.0])
    return (min(u, width_px - 1), min(v, height_px - 1), angle_of(np.array([-major[1], major[0]])))


def sample_window_grasps(
    mask: np.ndarray, label: int, k: int, rng: np.random.Generator, cfg: SamplingConfig, width_px: int, height_px: int
) -> np.ndarray:
    """(k, 3) float32 grasps (u_px, v_px, angle_deg) of the ``windows`` scheme (module docstring).

    Per grasp, in this draw order: a uniform number against ``p_policy``; a policy candidate
    draws the window, the candidate of 54 and three normal jitters (u, v, angle); else the
    authors' draw (``sample_authors_grasps`` of one grasp, from the same generator)."""
    from bayesgrasp.core.window_geometry import target_windows, window_candidates, window_origins

    origins = window_origins(mask.shape[1], mask.shape[0])[target_windows(mask, label - 1)]
    if not len(origins):
        raise InputError(f"object {label - 1} is not visible in the scene image")
    us, vs = _object_pixels(mask, label)  # once per scene: the authors' draws share it
    out = np.empty((k, 3), dtype=np.float32)
    for i in range(k):
        if rng.random() < cfg.p_policy:
            cand = window_candidates(tuple(origins[int(rng.integers(len(origins)))]))[int(rng.integers(54))]
            du, dv, da = rng.normal(0.0, 1.0, 3) * (cfg.policy_jitter_px, cfg.policy_jitter_px, cfg.policy_jitter_deg)
            out[i] = (
                min(max(cand[0] + du, 0.0), width_px - 1),
                min(max(cand[1] + dv, 0.0), height_px - 1),
                (cand[2] + da) % 180.0,
            )
        else:
            out[i] = _authors_grasp(us, vs, rng, cfg.window_px, width_px, height_px)
    out[:, 2] = np.where(out[:, 2] >= 180.0, 0.0, out[:, 2])
    return out


def sample_dense_grasps(
    mask: np.ndarray, label: int, k: int, rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The ``dense`` scheme (module docstring): ((k, 3) float32 grasps (u_px, v_px, angle_deg),
    (k,) int16 window index into ``window_origins``, (k,) int8 candidate index 0..53).

    ``k`` must be a multiple of 54; block ``b`` is window ``w[b]`` of a random permutation of the
    object's windows (repeated from its start when the scene asks for more blocks than the object
    has windows)."""
    from bayesgrasp.core.window_geometry import (
        CANDIDATES_PER_WINDOW,
        target_windows,
        window_candidates,
        window_origins,
    )

    if k % CANDIDATES_PER_WINDOW:
        raise InputError(f"the dense sampler simulates whole windows: {k} grasps is not a multiple of 54")
    all_origins = window_origins(mask.shape[1], mask.shape[0])
    mine = np.flatnonzero(target_windows(mask, label - 1))
    if not len(mine):
        raise InputError(f"object {label - 1} is not visible in the scene image")
    blocks = k // CANDIDATES_PER_WINDOW
    chosen = np.resize(rng.permutation(mine), blocks)
    uva = np.concatenate([window_candidates(tuple(all_origins[w])) for w in chosen]).astype(np.float32)
    window = np.repeat(chosen, CANDIDATES_PER_WINDOW).astype(np.int16)
    candidate = np.tile(np.arange(CANDIDATES_PER_WINDOW), blocks).astype(np.int8)
    return uva, window, candidate


def sample_pixel_grasps(
    mask: np.ndarray, n: int, rng: np.random.Generator, uniform_angle_fraction: float, cross_jitter_deg: float
) -> np.ndarray:
    """(n, 3) float64 grasps (u_px, v_px, angle_deg) on the pixels of the bool mask (H, W).

    Per grasp, in this draw order: a pixel uniform over the mask; with probability
    ``uniform_angle_fraction`` an angle uniform in [0, 180), else ``across_deg`` of the object's
    frame plus a jitter uniform in +-``cross_jitter_deg`` [deg]; angles taken modulo 180.
    """
    mask = np.asarray(mask, dtype=bool)
    v, u = np.nonzero(mask)
    across = object_frame(mask.astype(np.uint8), 1).across_deg
    out = np.empty((n, 3), dtype=np.float64)
    for i in range(n):
        k = int(rng.integers(len(u)))
        if rng.random() < uniform_angle_fraction:
            a = rng.uniform(0.0, 180.0)
        else:
            a = across + rng.uniform(-cross_jitter_deg, cross_jitter_deg)
        out[i] = (float(u[k]), float(v[k]), float(a % 180.0))
    return out
