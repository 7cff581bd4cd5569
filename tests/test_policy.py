"""The two-phase policy (bayesgrasp.policy): always a grasp inside the image, fallbacks reported."""

import json

import numpy as np
import pytest
import torch

from bayesgrasp import policy
from bayesgrasp.core.errors import InputError, UnknownNameError
from bayesgrasp.learning import networks, patches, vpt
from bayesgrasp.learning import windows as W

torch.set_num_threads(1)


def _net(kind, seed=0):
    torch.manual_seed(seed)
    return networks.build_network(kind, "compact", pretrained=False)[0].eval()


def _force(net, p_positive):
    """Make ``net`` answer P(label 1) = p_positive for every input (zero head weights, set bias)."""
    head = [m for m in net.modules() if isinstance(m, torch.nn.Linear)][-1]
    with torch.no_grad():
        head.weight.zero_()
        head.bias.copy_(torch.tensor([0.0, float(np.log(p_positive / (1 - p_positive)))]))
    return net


def _images(rng):
    yield np.zeros((300, 400, 3), np.uint8)
    yield np.full((300, 400, 3), 255, np.uint8)
    for _ in range(4):
        yield rng.integers(0, 256, size=(300, 400, 3), dtype=np.uint8)
    for _ in range(4):
        yield np.array(vpt.synthetic_bar_data(rng, n_scenes=1, grasps_per_scene=0).rgb[0])


@pytest.mark.parametrize("config_kind", ["scg", "vision"])
def test_always_a_grasp_inside_the_image(config_kind):
    pol = policy.TwoPhasePolicy(_net("gre"), _net(config_kind, 1))
    assert pol.name == ("bayesian" if config_kind == "scg" else "vision_based")
    rng = np.random.default_rng(0)
    for img in _images(np.random.default_rng(1)):
        d = pol(img, rng)
        assert 0 <= d.u_px <= 399 and 0 <= d.v_px <= 299 and 0 <= d.angle_deg < 180
        assert 0 <= d.window_index < 20 and 0 <= d.config_index < 54
        assert d.window_probs.shape == (20,) and d.config_probs.shape == (54,)
        cand = patches.window_candidates(tuple(W.window_origins()[d.window_index]))
        assert tuple(cand[d.config_index]) == d.grasp
        assert d.config_prob == d.config_probs.max()


def test_no_positive_window_falls_back_to_the_most_confident():
    gre = _net("gre")
    pol = policy.TwoPhasePolicy(gre, _net("scg", 1))
    img = np.random.default_rng(2).integers(0, 256, size=(300, 400, 3), dtype=np.uint8)
    p = gre.predict_proba(W.resize_windows(W.crop_windows(img, W.window_origins()), 64))
    if (p > 0.5).any():  # make the untrained GRE negative everywhere, keeping its ranking
        head = [m for m in gre.modules() if isinstance(m, torch.nn.Linear)][-1]
        with torch.no_grad():
            head.bias[1] -= 50.0
    d = pol(img, np.random.default_rng(0))
    assert d.window_index == int(np.argmax(d.window_probs)) and d.window_prob <= 0.5
    assert any("fell back to the most confident window" in n for n in d.notes)


def test_random_selection_among_positive_windows_uses_the_generator():
    pol = policy.TwoPhasePolicy(_force(_net("gre"), 0.9), _net("scg", 1))
    img = np.zeros((300, 400, 3), np.uint8)
    picks = {pol(img, np.random.default_rng(s)).window_index for s in range(12)}
    assert len(picks) > 4  # all 20 windows are positive: the draw varies with the seed
    assert pol(img, np.random.default_rng(7)).window_index == pol(img, np.random.default_rng(7)).window_index
    confident = policy.TwoPhasePolicy(_net("gre"), _net("scg", 1), select="most_confident")
    img = np.random.default_rng(3).integers(0, 256, size=(300, 400, 3), dtype=np.uint8)
    d1, d2 = confident(img, np.random.default_rng(0)), confident(img, np.random.default_rng(99))
    assert d1.window_index == d2.window_index == int(np.argmax(d1.window_probs))


def test_no_positive_configuration_is_reported():
    pol = policy.TwoPhasePolicy(_force(_net("gre"), 0.9), _force(_net("scg"), 0.1))
    d = pol(np.zeros((300, 400, 3), np.uint8), np.random.default_rng(0))
    assert any("no configuration classified positive" in n for n in d.notes)
    assert d.config_prob == pytest.approx(0.1)


def test_bad_inputs():
    gre, scg = _net("gre"), _net("scg")
    with pytest.raises(
        UnknownNameError, match="unknown select mode 'best'; valid: random, most_confident, best_of_top_windows"
    ):
        policy.TwoPhasePolicy(gre, scg, select="best")
    with pytest.raises(InputError, match="region_net must be a 'gre' network"):
        policy.TwoPhasePolicy(scg, scg)
    with pytest.raises(InputError, match="config_net must be an 'scg' or 'vision' network"):
        policy.TwoPhasePolicy(gre, gre)
    with pytest.raises(InputError, match=r"rgb must be \(300, 400, 3\) uint8"):
        policy.TwoPhasePolicy(gre, scg)(np.zeros((300, 400), np.uint8), np.random.default_rng(0))


def test_allowed_windows_restrict_the_choice():
    pol = policy.TwoPhasePolicy(_force(_net("gre"), 0.9), _net("scg", 1))
    img = np.zeros((300, 400, 3), np.uint8)
    allowed = np.zeros(20, bool)
    allowed[[3, 17]] = True
    picks = {pol(img, np.random.default_rng(s), allowed).window_index for s in range(12)}
    assert picks == {3, 17}
    none = pol(img, np.random.default_rng(0), np.zeros(20, bool))  # allows none: every window
    assert 0 <= none.window_index < 20
    with pytest.raises(InputError, match=r"allowed_windows must be \(20,\) bool"):
        pol(img, np.random.default_rng(0), np.ones(5, bool))


def test_best_of_top_windows_takes_the_best_candidate_of_the_most_confident_windows():
    gre, scg = _net("gre"), _net("scg", 1)
    img = np.array(vpt.synthetic_bar_data(np.random.default_rng(4), n_scenes=1, grasps_per_scene=0).rgb[0])
    p_win = gre.predict_proba(W.resize_windows(W.crop_windows(img, W.window_origins()), 64))
    head = [m for m in gre.modules() if isinstance(m, torch.nn.Linear)][-1]
    with torch.no_grad():  # every window positive, the ranking kept
        head.bias[1] += 50.0
    best = policy.TwoPhasePolicy(gre, scg, select="best_of_top_windows")(img, np.random.default_rng(0))
    top = np.argsort(-p_win, kind="stable")[: policy.TOP_WINDOWS]
    assert best.window_index in top
    # the answer beats every candidate of each of the top windows
    for w in top:
        cand = patches.window_candidates(tuple(W.window_origins()[w]))
        p = scg.predict_proba(patches.extract_patches(img, cand, scg.input_px, scg.patch_px))
        assert best.config_prob >= p.max() - 1e-12
    assert best.config_prob == best.config_probs.max()


def test_a_prior_network_ranks_candidates_by_the_product():
    gre, scg, vis = _force(_net("gre"), 0.9), _net("scg", 1), _net("vision", 2)
    img = np.array(vpt.synthetic_bar_data(np.random.default_rng(5), n_scenes=1, grasps_per_scene=0).rgb[0])
    pol = policy.TwoPhasePolicy(gre, scg, prior_net=vis)
    assert pol.name == "bayesian_best"
    d = pol(img, np.random.default_rng(0))
    cand = patches.window_candidates(tuple(W.window_origins()[d.window_index]))
    p_scg = scg.predict_proba(patches.extract_patches(img, cand, scg.input_px, scg.patch_px))
    p_vis = vis.predict_proba(patches.extract_patches(img, cand, vis.input_px, vis.patch_px))
    np.testing.assert_allclose(d.config_probs, p_scg * p_vis)
    assert d.config_index == int(np.argmax(p_scg * p_vis))
    plain = policy.TwoPhasePolicy(gre, scg)(img, np.random.default_rng(0))
    assert plain.window_index == d.window_index  # the same window draw; only the ranking differs
    with pytest.raises(InputError, match="prior_net must be a 'vision' network"):
        policy.TwoPhasePolicy(gre, scg, prior_net=scg)


def test_target_windows_hold_the_object_in_their_central_region():
    mask = np.zeros((300, 400), np.uint8)
    mask[140:160, 190:210] = 2  # object 1, around (200, 150)
    w = W.target_windows(mask, 1)
    origins = W.window_origins()
    assert w.any() and not W.target_windows(mask, 0).any()
    for k, (x0, y0) in enumerate(origins):
        inside = W.in_central_region(np.array([200.0]), np.array([150.0]), (x0, y0))[0]
        if inside:
            assert w[k]
    corner = np.zeros((300, 400), np.uint8)
    corner[0:3, 0:3] = 1  # in no central region: the windows holding any of its pixels
    assert W.target_windows(corner, 0).tolist() == [k == 0 for k in range(20)]


def test_phase_times_are_recorded():
    d = policy.TwoPhasePolicy(_net("gre"), _net("scg", 1))(np.zeros((300, 400, 3), np.uint8), np.random.default_rng(0))
    assert all(t > 0 for t in d.phase_seconds)


def test_latency_benchmark_reports_median_and_p90(tmp_path, capsys):
    from bayesgrasp.benchmarks import policy_latency

    out = tmp_path / "lat.json"
    assert (
        policy_latency.main(
            ["--archs", "compact", "--decisions", "3", "--warmup", "0", "--out", str(out), "--no-progress"]
        )
        == 0
    )
    doc = json.loads(out.read_text())
    (r,) = doc["results"]
    assert r["arch"] == "compact" and r["gre_backbone"] == "mobilenet_v3_small" and doc["config"]["decisions"] == 3
    for key in ("decision_ms", "gre_20_windows_ms", "scg_54_patches_ms"):
        assert 0 < r[key]["min"] <= r[key]["median"] <= r[key]["p90"] <= r[key]["max"]
    # each phase is a part of its decision, so its median cannot exceed the decisions' median
    assert max(r["gre_20_windows_ms"]["median"], r["scg_54_patches_ms"]["median"]) <= r["decision_ms"]["median"]
    printed = capsys.readouterr().out
    assert "policy latency per decision (cpu, 1 thread(s), 3 decisions; ms)" in printed and "compact" in printed
    assert policy_latency.main(["--archs", "huge", "--out", str(out)]) == 2
    assert "unknown arch 'huge'; valid: paper, cnn, compact" in capsys.readouterr().err
    torch.set_num_threads(1)


def test_the_table1_command_offers_every_select_mode():
    import argparse

    from bayesgrasp.cli import table1 as table1_cli

    p = argparse.ArgumentParser()
    table1_cli.configure(p)
    action = next(a for a in p._actions if "--select" in a.option_strings)
    assert tuple(action.choices) == policy.SELECT_MODES


def test_the_authors_rule_draws_among_positive_candidates_and_passes_over_windows_without_any():
    gre = _force(_net("gre"), 0.9)  # every window positive
    torch.manual_seed(1)  # an untrained plain CNN answers by its input (the compact one nearly not)
    scg = networks.build_network("scg", "cnn", 32, pretrained=False, patch_px=160)[0].eval()
    head = [m for m in scg.modules() if isinstance(m, torch.nn.Linear)][-1]
    with torch.no_grad():
        head.weight.mul_(1000.0)  # spread its log-odds over several units
    img = np.array(vpt.synthetic_bar_data(np.random.default_rng(4), n_scenes=1, grasps_per_scene=0).rgb[0])
    origins = W.window_origins()

    def log_odds(w):
        cand = patches.window_candidates(tuple(origins[w]))
        p = scg.predict_proba(patches.extract_patches(img, cand, scg.input_px, scg.patch_px))
        return np.log(p / (1 - p))

    lo = {w: log_odds(w) for w in range(20)}
    # two windows: "empty" whose best candidate ranks below the other's, "full" with 3 or more above it
    a, b = max(
        ((a, b) for a in range(20) for b in range(20) if a != b and (lo[b] > lo[a].max()).sum() >= 3),
        key=lambda ab: np.sort(lo[ab[1]])[-3] - lo[ab[0]].max(),
    )
    cut = (lo[a].max() + np.sort(lo[b])[-3]) / 2  # above every candidate of a, below 3 of b
    with torch.no_grad():
        head.bias[1] -= float(cut)
    positives_b = set(np.flatnonzero(lo[b] > cut).tolist())
    allowed = np.zeros(20, bool)
    allowed[[a, b]] = True
    pol = policy.TwoPhasePolicy(gre, scg, candidate_rule="authors")
    decisions = [pol(img, np.random.default_rng(s), allowed) for s in range(16)]
    assert all(d.window_index == b and d.config_index in positives_b for d in decisions)
    assert len({d.config_index for d in decisions}) > 1  # drawn at random, not the most probable
    passed = [d for d in decisions if d.windows_tried == 2]
    assert passed and all("had no positive configuration" in " ".join(d.notes) for d in passed)
    assert all(d.windows_tried == 1 and not d.notes for d in decisions if d not in passed)
    # the most probable rule keeps the window drawn and its best candidate
    plain = policy.TwoPhasePolicy(gre, scg)(img, np.random.default_rng(0), allowed)
    assert plain.config_prob == plain.config_probs.max() and plain.windows_tried == 1
    # no positive candidate anywhere: the first window's most probable, with a note
    with torch.no_grad():
        head.bias[1] -= 100.0
    d = pol(img, np.random.default_rng(0), allowed)
    assert d.windows_tried == 2 and d.config_prob == d.config_probs.max()
    assert "no configuration classified positive in 2 window(s)" in d.notes[-1]
    with pytest.raises(UnknownNameError, match="unknown candidate rule 'best'; valid: most_probable, authors"):
        policy.TwoPhasePolicy(gre, scg, candidate_rule="best")
    with pytest.raises(InputError, match="searches one window at a time"):
        policy.TwoPhasePolicy(gre, scg, select="best_of_top_windows", candidate_rule="authors")
