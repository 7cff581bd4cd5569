"""Self-supervised pretraining of the patch networks' backbone on the simulator's own images.

Pretext task: from the RGB patch of a random grasp configuration (u, v, angle) cut exactly as
the SCG and the vision network cut theirs (``learning.patches``), regress the coarse height map
of the same square, ``height_grid`` x ``height_grid`` cells of height above the table [mm]
from the depth image of the same camera. No grasp trial and no label goes in: only the scenes'
RGB-D images, so the backbone can be trained on any number of rendered scenes, and what it
learns is geometry the stability of a grasp depends on (where the object is, how far it
reaches past the finger line, how tall it is) rather than the labels' noise. A cross-modal
pretext (RGB -> depth) was chosen over rotation prediction (Gidaris et al. 2018) because our
patches are already rotated to the finger line, so their orientation carries no signal, and
over contrastive learning (SimCLR), whose large batches and long schedules do not fit two CPU
cores.

Why hand-written: torchvision and PyTorch have no self-supervised trainer; the loop is the
plain regression loop of ``training.train`` with the MSE loss.

The result is a checkpoint of the usual format (``training.CHECKPOINT_FORMAT``) with
``model_kind = "pretext"`` and a ``height_grid**2``-output head; it cannot make decisions
(``training.load_checkpoint`` refuses it) and is used as ``TrainConfig.init_from`` for the SCG
or the vision network (``bayesgrasp train --init-from DIR/model.pt``), whose head stays fresh.
The patches are sampled from the scenes of the training dataset (unlabelled use); ``bayesgrasp
eval`` refuses ``--init-from`` with leave-one-object-out trainings, which would see the held-out
object's images through it.

Sampling: ``object_fraction`` of the patches are centred on a random object pixel (the policy's
candidates lie on or near objects), the rest anywhere in the image at least half a window from
the border; angles uniform in [0, 180) deg. Seeded by ``PretrainConfig.seed``
(``numpy.random.default_rng`` for the patches and the split, torch's RNG inside
``torch.random.fork_rng`` for the initialisation and batch order).
"""

from __future__ import annotations

import dataclasses
import logging
import math
import time
from pathlib import Path

import cv2
import numpy as np
import torch

from bayesgrasp import __version__
from bayesgrasp.core.errors import InputError
from bayesgrasp.learning import networks, training, vpt
from bayesgrasp.learning import patches as patches_mod
from bayesgrasp.learning.device import torch_threads
from bayesgrasp.learning.pretrain_config import PretrainConfig  # noqa: F401 - re-exported

log = logging.getLogger(__name__)

PRETEXT_KIND = "pretext"
"""``model_kind`` of a pretraining checkpoint."""

HEIGHT_SCALE_MM = 50.0
"""Heights are regressed in units of 50 mm (objects of the library stand 20-110 mm tall), so the
targets are of order 1, like the inputs."""


def sample_configurations(data: vpt.VPTData, n: int, object_fraction: float, rng: np.random.Generator) -> np.ndarray:
    """(n, 4) float64 rows (scene, u_px, v_px, angle_deg): ``object_fraction`` on object pixels."""
    w, h = data.image_size
    margin = 50.0
    scenes = rng.integers(0, data.n_scenes, size=n)
    on_object = rng.random(n) < object_fraction
    u = rng.uniform(margin, w - 1 - margin, size=n)
    v = rng.uniform(margin, h - 1 - margin, size=n)
    for i in np.flatnonzero(on_object):
        ys, xs = np.nonzero(data.object_mask[scenes[i]])
        if len(xs):
            j = rng.integers(len(xs))
            u[i], v[i] = float(xs[j]), float(ys[j])
    angle = rng.uniform(0.0, 180.0, size=n)
    return np.stack([scenes.astype(np.float64), u, v, angle], axis=1)


def pretext_samples(
    data: vpt.VPTData, configs: np.ndarray, input_px: int, patch_px: int, grid: int
) -> tuple[torch.Tensor, torch.Tensor]:
    """(images (n, 3, input_px, input_px) uint8, targets (n, grid * grid) float32 heights / 50 mm)."""
    if data.depth is None:
        raise InputError("pretraining needs the scenes' depth images: load the dataset with with_depth=True")
    heights = {}
    images = np.empty((len(configs), input_px, input_px, 3), dtype=np.uint8)
    targets = np.empty((len(configs), grid * grid), dtype=np.float32)
    for i, (s, u, v, a) in enumerate(configs):
        s = int(s)
        if s not in heights:
            heights[s] = patches_mod.height_above_table_mm(data.depth[s])
        images[i] = patches_mod.extract_patch(data.rgb[s], u, v, a, input_px, patch_px)
        hp = patches_mod.extract_patch(heights[s], u, v, a, input_px, patch_px)
        targets[i] = cv2.resize(hp, (grid, grid), interpolation=cv2.INTER_AREA).reshape(-1) / HEIGHT_SCALE_MM
    return torch.from_numpy(np.ascontiguousarray(images.transpose(0, 3, 1, 2))), torch.from_numpy(targets)


def pretext_network(cfg: PretrainConfig, mean_target: torch.Tensor) -> networks.GraspNet:
    """The SCG's plain CNN with a pretext head: the last feature map (128 x n/16 x n/16 at input
    n), flattened, to ``height_grid**2`` heights. Not the classifier's global average pool: a
    pooled feature has lost where things are, and a height *map* is about where (measured: on
    the synthetic bars of the tests the pooled head got 0.77 of the constant answer's error).
    The head starts at the constant answer (zero weights, the mean map as bias). Its state dict
    is the backbone's tensors in order, then the head's weight and bias, as
    ``training.init_from_state`` expects (it drops the last two)."""
    model, _ = networks.build_network("scg", cfg.arch, cfg.input_px, pretrained=False, patch_px=cfg.patch_px)
    model.eval()  # the shape probe must not enter the batch-norm statistics
    with torch.no_grad():
        n_features = model.net.features(torch.zeros(1, 3, cfg.input_px, cfg.input_px)).numel()
    model.train()
    head = torch.nn.Linear(n_features, cfg.height_grid**2)
    with torch.no_grad():
        head.weight.zero_()
        head.bias.copy_(mean_target)
    model.net.pool = torch.nn.Identity()
    model.net.classifier = torch.nn.Sequential(torch.nn.Flatten(), head)
    return model


@dataclasses.dataclass(frozen=True)
class PretrainResult:
    checkpoint: Path
    train_rmse_mm: float
    validation_rmse_mm: float
    constant_rmse_mm: float
    """RMSE of answering the training set's mean height map everywhere: the bar to beat."""
    epochs: int
    seconds: float


def pretrain(data: vpt.VPTData, cfg: PretrainConfig, out_dir: str | Path, progress: bool = True) -> PretrainResult:
    """Pretrain a patch backbone on ``data``'s scenes (RGB-D) and write ``out_dir/model.pt``,
    ``config.json`` (what made it) and ``results.json`` (sizes and the pretext's errors)."""
    from tqdm.auto import tqdm

    t_start = time.perf_counter()
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    if data.depth is None:
        raise InputError("pretraining needs the scenes' depth images: load the dataset with with_depth=True")
    if cfg.augment_180:
        data = data.with_180_augmentation()
    rng = np.random.default_rng(cfg.seed)
    configs = sample_configurations(data, cfg.n_patches, cfg.object_fraction, rng)
    x, y = pretext_samples(data, configs, cfg.input_px, cfg.patch_px, cfg.height_grid)
    is_val = rng.random(len(x)) < cfg.val_fraction
    x_tr, y_tr = x[~is_val], y[~is_val]
    x_va, y_va = x[is_val], y[is_val]
    with torch_threads(cfg.num_threads), torch.random.fork_rng(devices=[]):
        torch.manual_seed(cfg.seed)
        model = pretext_network(cfg, y_tr.mean(0))
        opt = torch.optim.SGD(model.parameters(), lr=cfg.lr, momentum=0.9)
        sched = torch.optim.lr_scheduler.CosineAnnealingLR(opt, T_max=cfg.epochs)
        gen = torch.Generator().manual_seed(cfg.seed)
        bar = tqdm(range(cfg.epochs), desc="pretrain (RGB -> height map)", unit="epoch", disable=not progress)
        train_mse = float("nan")
        for _ in bar:
            model.train()
            order = torch.randperm(len(x_tr), generator=gen)
            total, seen = 0.0, 0
            for i in range(0, len(order) - 1, cfg.batch_size):
                idx = order[i : i + cfg.batch_size]
                if len(idx) < 2:
                    continue
                loss = torch.nn.functional.mse_loss(model(x_tr[idx].float().div_(255.0)), y_tr[idx])
                opt.zero_grad()
                loss.backward()
                opt.step()
                total += loss.item() * len(idx)
                seen += len(idx)
            sched.step()
            train_mse = total / max(seen, 1)
            bar.set_postfix(rmse_mm=f"{math.sqrt(train_mse) * HEIGHT_SCALE_MM:.1f}")
        val_mse = _mse(model, x_va, y_va)
    constant = float(((y_va - y_tr.mean(0)) ** 2).mean()) if len(y_va) else float("nan")
    result = PretrainResult(
        checkpoint=out_dir / "model.pt",
        train_rmse_mm=math.sqrt(train_mse) * HEIGHT_SCALE_MM,
        validation_rmse_mm=math.sqrt(val_mse) * HEIGHT_SCALE_MM if val_mse == val_mse else float("nan"),
        constant_rmse_mm=math.sqrt(constant) * HEIGHT_SCALE_MM if constant == constant else float("nan"),
        epochs=cfg.epochs,
        seconds=time.perf_counter() - t_start,
    )
    meta = {
        "format": training.CHECKPOINT_FORMAT,
        "model_kind": PRETEXT_KIND,
        "pretext": f"RGB patch -> {cfg.height_grid} x {cfg.height_grid} height map above the table [/ 50 mm]",
        "config": dataclasses.asdict(cfg),
        "arch": cfg.arch,
        "backbone": model.backbone_name,
        "input_px": model.input_px,
        "patch_px": model.patch_px,
        "seed": cfg.seed,
    }
    torch.save({**meta, "state_dict": {k: v.cpu() for k, v in model.state_dict().items()}}, result.checkpoint)
    made_by = {
        **meta,
        "bayesgrasp_version": __version__,
        "torch_version": torch.__version__,
        "dataset": {"schema_version": data.schema_version, "seed": data.seed, "n_scenes": data.n_scenes},
    }
    results = {
        "n_train": int(len(x_tr)),
        "n_validation": int(len(x_va)),
        "train_rmse_mm": result.train_rmse_mm,
        "validation_rmse_mm": result.validation_rmse_mm,
        "constant_rmse_mm": result.constant_rmse_mm,
        "seconds": result.seconds,
    }
    from bayesgrasp.core.outputs import atomic_write_text, strict_json

    # config.json: what made the checkpoint; results.json: what it gave (as bayesgrasp train)
    atomic_write_text(out_dir / "config.json", strict_json(made_by, indent=2))
    atomic_write_text(out_dir / "results.json", strict_json(results, indent=2))
    return result


def _mse(model: networks.GraspNet, x: torch.Tensor, y: torch.Tensor) -> float:
    """Mean squared error of ``model`` (eval mode, ``training.predict``) on uint8 ``x`` against ``y``."""
    return float(((training.predict(model, x) - y) ** 2).mean()) if len(x) else float("nan")
