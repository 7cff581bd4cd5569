"""The ``windows`` grasp sampler (issue 22): grasps where the policy looks, mixed with the authors'."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from bayesgrasp.core.errors import InputError
from bayesgrasp.core.window_geometry import target_windows, window_candidates, window_origins
from bayesgrasp.datagen.sampling import SamplingConfig, sample_window_grasps


def _bar_mask() -> np.ndarray:
    mask = np.zeros((300, 400), dtype=np.uint8)
    mask[140:160, 120:280] = 1  # a 160 x 20 px bar lying along u
    return mask


def _nearest_candidate(g: np.ndarray, cands: np.ndarray) -> tuple[float, float]:
    """(distance [px], angle difference [deg]) to the nearest candidate of ``cands``."""
    d = np.hypot(cands[:, 0] - g[0], cands[:, 1] - g[1])
    da = np.abs((cands[:, 2] - g[2] + 90.0) % 180.0 - 90.0)
    j = int(np.argmin(d + da))
    return float(d[j]), float(da[j])


def _candidates(mask: np.ndarray) -> np.ndarray:
    origins = window_origins()[target_windows(mask, 0)]
    return np.concatenate([window_candidates(tuple(o)) for o in origins])


def test_policy_candidates_and_authors_grasps_come_in_the_documented_ratio():
    mask = _bar_mask()
    cfg = SamplingConfig(scheme="windows", policy_jitter_px=0.0, policy_jitter_deg=0.0)
    g = sample_window_grasps(mask, 1, 2000, np.random.default_rng(3), cfg, 400, 300)
    assert g.dtype == np.float32 and g.shape == (2000, 3)
    cands = {tuple(c) for c in _candidates(mask).astype(np.float32)}
    policy = np.array([tuple(x) in cands for x in g])  # the authors' grasps lie on whole pixels: never a candidate
    on_object = mask[np.rint(g[:, 1]).astype(int), np.rint(g[:, 0]).astype(int)] == 1
    assert np.all(policy | on_object)
    assert 0.66 <= policy.mean() <= 0.74, policy.mean()  # p_policy 0.7, 2000 draws
    # most candidates are off the object: what the networks must learn to rank below the good ones
    assert (~on_object[policy]).mean() > 0.5
    np.testing.assert_array_equal(g, sample_window_grasps(mask, 1, 2000, np.random.default_rng(3), cfg, 400, 300))


def test_the_jitter_spreads_the_candidates_by_the_configs_sigma():
    mask = _bar_mask()
    g = sample_window_grasps(mask, 1, 1000, np.random.default_rng(4), SamplingConfig(p_policy=1.0), 400, 300)
    near = np.array([_nearest_candidate(x, _candidates(mask)) for x in g])
    # a 2-d normal of 4 px per axis: mean distance 4 sqrt(pi / 2) = 5.0 px; angles: mean |N(0, 5)| = 4.0 deg
    assert 4.4 <= near[:, 0].mean() <= 5.6 and 3.5 <= near[:, 1].mean() <= 4.5, near.mean(axis=0)


def test_the_ratio_and_the_jitter_are_the_configs():
    mask = _bar_mask()
    none = sample_window_grasps(mask, 1, 300, np.random.default_rng(0), SamplingConfig(p_policy=0.0), 400, 300)
    assert np.all(mask[np.rint(none[:, 1]).astype(int), np.rint(none[:, 0]).astype(int)] == 1)  # the authors' alone
    exact = sample_window_grasps(
        mask,
        1,
        300,
        np.random.default_rng(0),
        SamplingConfig(p_policy=1.0, policy_jitter_px=0, policy_jitter_deg=0),
        400,
        300,
    )
    cands = {tuple(c) for c in _candidates(mask).astype(np.float32)}
    assert {tuple(x) for x in exact} <= cands and len({tuple(x) for x in exact}) > 50


def test_an_invisible_object_is_refused():
    with pytest.raises(InputError, match="not visible"):
        sample_window_grasps(np.zeros((300, 400), np.uint8), 1, 3, np.random.default_rng(0), SamplingConfig(), 400, 300)


def test_datagen_takes_the_sampler_and_records_it(tmp_path):
    out = tmp_path / "w.h5"
    cmd = [sys.executable, "-m", "bayesgrasp", "datagen", "--objects", "box", "--grasps-per-object", "3"]
    cmd += ["--sampler", "windows", "--workers", "1", "--seed", "2", "--out", str(out)]
    subprocess.run(cmd, check=True, capture_output=True, timeout=600)
    import h5py

    with h5py.File(out) as f:
        cfg = json.loads(f.attrs["config_json"])
    assert cfg["sampling"]["scheme"] == "windows" and cfg["sampling"]["p_policy"] == 0.7
    bad = subprocess.run(
        [*cmd[:-2], "--sampler", "moon", "--out", str(tmp_path / "x.h5")], capture_output=True, text=True
    )
    assert bad.returncode == 2 and "moon" in bad.stderr and not (tmp_path / "x.h5").exists()
