"""Self-supervised pretraining (RGB patch -> height map) and the depth channel of the patch networks.

Real trainings on synthetic RGB-D bar scenes (``vpt.synthetic_bar_data`` with a depth image in
which the bar stands 30 mm tall): the pretext must beat a constant answer, its checkpoint must
start a classifier and refuse to be one, and a depth-channel SCG must learn from the depth what
an RGB one cannot see when the colours carry no signal.
"""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
import torch

from bayesgrasp.core.errors import InputError
from bayesgrasp.learning import networks, pretraining, training, vpt
from bayesgrasp.learning import patches as P
from bayesgrasp.policy import TwoPhasePolicy

TABLE_M, BAR_MM = 0.95, 30.0


def rgbd_bars(seed: int = 0, n_scenes: int = 6, grasps_per_scene: int = 12, blank_rgb: bool = False) -> vpt.VPTData:
    d = vpt.synthetic_bar_data(np.random.default_rng(seed), n_scenes=n_scenes, grasps_per_scene=grasps_per_scene)
    depth = np.where(d.object_mask > 0, TABLE_M - BAR_MM / 1000.0, TABLE_M).astype(np.float32)
    rgb = np.full_like(d.rgb, 128) if blank_rgb else np.array(d.rgb)
    return dataclasses.replace(d, rgb=rgb, depth=depth)


def test_height_above_table_and_the_fourth_channel():
    depth = np.full((300, 400), TABLE_M, np.float32)
    depth[100:120, 50:90] = TABLE_M - 0.0424
    h = P.height_above_table_mm(depth)
    assert h[110, 60] == pytest.approx(42.4, abs=0.01) and h[0, 0] == 0.0
    rgb = np.zeros((300, 400, 3), np.uint8)
    img = P.network_image(rgb, depth, 4)
    assert img.shape == (300, 400, 4) and img.dtype == np.uint8
    assert img[110, 60, 3] == 42 and img[0, 0, 3] == 0
    assert P.network_image(rgb, None, 3) is rgb
    with pytest.raises(InputError, match="depth channel"):
        P.network_image(rgb, None, 4)
    with pytest.raises(InputError, match="like the rgb image"):
        P.network_image(rgb, depth[:10], 4)


def test_pretext_targets_are_the_height_map_of_the_same_square():
    d = rgbd_bars()
    g = 0  # a grasp on the bar: the centre cells of its patch are on the bar, 30 mm tall
    cfg = np.array([[d.scene_index[g], d.u_px[g], d.v_px[g], d.angle_deg[g]], [d.scene_index[g], 5.0, 5.0, 0.0]])
    x, y = pretraining.pretext_samples(d, cfg, 32, 160, 32)  # 5 mm cells; the bar is 14 mm wide
    assert x.shape == (2, 3, 32, 32) and x.dtype == torch.uint8 and y.shape == (2, 32 * 32)
    grid = y[0].reshape(32, 32) * pretraining.HEIGHT_SCALE_MM
    assert grid[15:17, 15:17].min() > 0.9 * BAR_MM  # the grasp point lies on the bar's centre line
    assert float(grid.min()) == 0.0  # a 160 px square also shows the table
    # a corner of the image: the bars are placed at least 80 px inside, so all table
    assert float(y[1].abs().max()) == 0.0


def test_pretraining_beats_a_constant_answer_and_starts_a_classifier(tmp_path):
    d = rgbd_bars()
    cfg = pretraining.PretrainConfig(n_patches=500, epochs=10, batch_size=32, height_grid=8, seed=3)
    r = pretraining.pretrain(d, cfg, tmp_path / "pre", progress=False)
    assert r.validation_rmse_mm < 0.65 * r.constant_rmse_mm, r  # measured 0.45
    made_by = json.loads((tmp_path / "pre" / "config.json").read_text())
    results = json.loads((tmp_path / "pre" / "results.json").read_text())
    assert made_by["config"]["seed"] == 3 and "validation_rmse_mm" not in made_by
    assert results["validation_rmse_mm"] == r.validation_rmse_mm and "config" not in results
    ckpt = training.read_checkpoint(r.checkpoint)
    assert ckpt["model_kind"] == pretraining.PRETEXT_KIND and ckpt["config"]["seed"] == 3
    with pytest.raises(InputError, match="pretraining checkpoint"):
        training.load_checkpoint(r.checkpoint)
    # an SCG started from it holds its backbone (every tensor but the head) before training
    s1 = ckpt["state_dict"]
    model, _ = networks.build_network("scg", "cnn", 32, pretrained=False, patch_px=160)
    n = training.init_from_state(model, s1, r.checkpoint)
    conv = "net.features.0.weight"
    assert n > 0 and torch.equal(model.state_dict()[conv], s1[conv])
    # and a training runs from it
    tcfg = training.TrainConfig.quick(epochs=1, min_epochs=1, init_from=str(r.checkpoint))
    t = training.train(d, "scg", tcfg, tmp_path / "scg", progress=False)
    assert "tensors from" in t.weights_source


def test_pretraining_is_seeded(tmp_path):
    d = rgbd_bars(n_scenes=2, grasps_per_scene=2)
    runs = []
    for seed, name in ((1, "a"), (1, "b"), (2, "c")):
        cfg = pretraining.PretrainConfig(n_patches=32, epochs=1, batch_size=8, seed=seed)
        r = pretraining.pretrain(d, cfg, tmp_path / name, progress=False)
        runs.append(training.read_checkpoint(r.checkpoint)["state_dict"])
    assert all(torch.equal(runs[0][k], runs[1][k]) for k in runs[0])
    assert not torch.equal(runs[0]["net.features.0.weight"], runs[2]["net.features.0.weight"])


def test_pretraining_needs_depth(tmp_path):
    d = vpt.synthetic_bar_data(np.random.default_rng(0), 2, 4)
    with pytest.raises(InputError, match="depth images"):
        pretraining.pretrain(d, pretraining.PretrainConfig(n_patches=16, epochs=1), tmp_path, progress=False)
    with pytest.raises(InputError, match="height_grid"):
        pretraining.PretrainConfig(height_grid=64, input_px=32)


def test_depth_channel_sees_what_rgb_cannot(tmp_path):
    """Blank colours: the bar is only in the depth image, so only the depth-channel SCG can
    tell a grasp across the bar (stable) from one along it."""
    train_d, test_d = rgbd_bars(0, 10, 12, blank_rgb=True), rgbd_bars(1, 4, 12, blank_rgb=True)
    acc = {}
    for depth in (False, True):
        cfg = training.TrainConfig.quick(epochs=25, min_epochs=25, patience=0, val_fraction=0.0, depth_channel=depth)
        r = training.train(train_d, "scg", cfg, tmp_path / f"d{depth}", progress=False)
        assert r.model.channels == (4 if depth else 3)
        ds = vpt.PatchDataset(test_d, r.model.input_px, 0.85, patch_px=r.model.patch_px, channels=r.model.channels)
        x, y = training.materialise(ds)
        acc[depth] = float((training.predict(r.model, x).argmax(1) == y).float().mean())
    assert acc[True] >= 0.85 and acc[False] <= 0.7, acc
    # the checkpoint keeps the channel count and the predictions
    loaded = training.load_checkpoint(tmp_path / "dTrue" / "model.pt")
    assert loaded.channels == 4
    assert torch.equal(training.predict(loaded, x), training.predict(r.model, x))


def test_depth_channel_is_for_patch_networks_only():
    with pytest.raises(InputError, match="patch networks"):
        training.TrainConfig.quick(depth_channel=True).check_kind("gre")
    training.TrainConfig.quick(depth_channel=True).check_kind("vision")


def test_widened_torchvision_backbone_computes_what_the_rgb_one_did():
    torch.manual_seed(0)
    rgb_net, _ = networks.build_network("scg", "compact", 64, pretrained=False)
    torch.manual_seed(0)
    rgbd_net, _ = networks.build_network("scg", "compact", 64, pretrained=False, channels=4)
    rgb_net.eval(), rgbd_net.eval()
    x = torch.rand(2, 4, 64, 64)
    with torch.no_grad():
        assert torch.allclose(rgb_net(x[:, :3]), rgbd_net(x), atol=1e-5)
    with pytest.raises(InputError, match="channels"):
        networks.build_network("scg", "cnn", 32, pretrained=False, channels=2)


def test_policy_with_a_depth_network_needs_the_depth_image():
    torch.manual_seed(0)
    gre, _ = networks.build_network("gre", "cnn", 32, pretrained=False)
    scg, _ = networks.build_network("scg", "cnn", 32, pretrained=False, channels=4, patch_px=160)
    policy = TwoPhasePolicy(gre.eval(), scg.eval())
    d = rgbd_bars()
    assert policy.needs_depth
    with pytest.raises(InputError, match="depth channel"):
        policy(d.rgb[0], np.random.default_rng(0))
    decision = policy(d.rgb[0], np.random.default_rng(0), depth=d.depth[0])
    assert decision.config_probs.shape == (54,)
    # the depth reaches the decision: a flat depth image gives other probabilities
    # (the same window: the GRE sees the same RGB and draws with the same seed)
    flat = policy(d.rgb[0], np.random.default_rng(0), depth=np.full_like(d.depth[0], TABLE_M))
    assert not np.allclose(decision.config_probs, flat.config_probs)


def test_a_bank_without_depth_images_refuses_depth_networks():
    from bayesgrasp.benchmarks.candidate_ceiling import score_bank

    scg, _ = networks.build_network("scg", "cnn", 32, pretrained=False, channels=4)
    vision, _ = networks.build_network("vision", "cnn", 32, pretrained=False)
    with pytest.raises(InputError, match="no depth images"):
        score_bank({"config": "{}", "target": np.zeros(0)}, scg, vision, "models")
