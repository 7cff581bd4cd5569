"""Training, evaluation and checkpoints of the GRE, SCG and vision-baseline classifiers.

``train(data, kind, cfg, out_dir)`` fits one classifier and writes, in ``out_dir``:

- ``model.pt``: ``{"state_dict", "config", "model_kind", "arch", "backbone", "input_px",
  "patch_px", "channels", "label_rule", "threshold", "seed", "weights_source", "holdout_object",
  "format"}`` (``channels`` 4: the depth channel, ``TrainConfig.depth_channel``; a checkpoint
  without the key is RGB);
- ``config.json``: the same metadata (no weights) plus the split sizes and final accuracies;
- ``history.csv`` and ``history.png``: per-epoch loss and accuracy, train and test.

Splits. Without ``holdout_object`` (known-object accuracy, paper Sec. V.B) the dataset is split
at random (``cfg.seed``) by grasp for patch models and by scene for the GRE (its samples are the
windows of a scene, which share the scene's objects and lighting); both 180-degree copies of a
grasp or scene fall on the same side. With ``holdout_object`` (leave-one-object-out) the test set
is every grasp on that object (every window showing it, for the GRE) and the training set keeps
only samples whose image does not show a single pixel of it, so the network never sees it.

After the last epoch the batch-norm statistics are recomputed over the training set at the final
weights (``recalibrate_batch_norm``); the final accuracies and the checkpoint use them, the
per-epoch test accuracies the running averages of the time.

Randomness: parameter initialisation and dropout use torch's RNG seeded with ``cfg.seed`` inside
``torch.random.fork_rng`` (the caller's RNG state is untouched), batch order a
``torch.Generator`` and the split a ``numpy.random.default_rng``, all from ``cfg.seed``.
"""

from __future__ import annotations

import csv
import dataclasses
import json
import logging
import math
import time
from pathlib import Path

import numpy as np
import torch
from torch.utils.data import Dataset, Subset

from bayesgrasp import __version__
from bayesgrasp.core.errors import InputError, UnknownNameError
from bayesgrasp.core.paper import paper_holdout_accuracy, paper_known_accuracy
from bayesgrasp.learning import networks, vpt
from bayesgrasp.learning import patches as patches_mod
from bayesgrasp.learning import windows as windows_mod
from bayesgrasp.learning.device import torch_threads
from bayesgrasp.learning.train_config import MAX_EPOCHS, QUICK_PATCH_PX, TrainConfig  # noqa: F401 - re-exported

log = logging.getLogger(__name__)

CHECKPOINT_FORMAT = 1

PAPER_KNOWN_ACCURACY = paper_known_accuracy()
"""Paper Sec. V.B, SCG (score > 0.85) on the known objects (``bayesgrasp.core.paper``)."""

PAPER_HOLDOUT_ACCURACY = paper_holdout_accuracy()
"""Paper Sec. V.B, SCG leave-one-object-out test accuracy (``bayesgrasp.core.paper``)."""


@dataclasses.dataclass(frozen=True)
class EpochRecord:
    epoch: int
    train_loss: float
    train_accuracy: float
    test_loss: float
    test_accuracy: float
    seconds: float
    validation_loss: float = float("nan")


@dataclasses.dataclass(frozen=True, eq=False)
class TrainResult:
    """What ``train`` produced. ``train_accuracy``/``test_accuracy`` are eval-mode, after the last epoch."""

    model: networks.GraspNet
    out_dir: Path
    checkpoint: Path
    history: tuple[EpochRecord, ...]
    train_accuracy: float
    test_accuracy: float
    n_train: int
    n_test: int
    weights_source: str
    holdout_object: str | None
    test_figures: dict = dataclasses.field(default_factory=dict)
    """``classification_figures`` of the test set (accuracy, balanced accuracy, AUC, majority baseline)."""
    best_epoch: int = 0
    n_validation: int = 0


# ----------------------------------------------------------------------------------------------
# Splits


def _split_ids(ids: np.ndarray, test_fraction: float, rng: np.random.Generator) -> np.ndarray:
    """Boolean mask over ``ids`` of the rows whose id fell in the test part."""
    unique = np.unique(ids)
    n_test = int(round(test_fraction * len(unique)))
    test_ids = rng.permutation(unique)[:n_test]
    return np.isin(ids, test_ids)


def _patch_shows(data: vpt.VPTData, g: int, name: str, patch_px: int) -> bool:
    """Whether the patch of grasp ``g`` could contain a pixel of object ``name``."""
    s = int(data.scene_index[g])
    mask = data.object_pixels(s, name)
    r = patches_mod.footprint_half_extent(float(data.angle_deg[g]), patch_px)
    u, v = float(data.u_px[g]), float(data.v_px[g])
    h, w = mask.shape
    x0, x1 = max(0, int(math.floor(u - r))), min(w, int(math.ceil(u + r)) + 1)
    y0, y1 = max(0, int(math.floor(v - r))), min(h, int(math.ceil(v + r)) + 1)
    return bool(mask[y0:y1, x0:x1].any())


def aimed_at(data: vpt.VPTData, name: str) -> np.ndarray:
    """(N,) bool: the grasps aimed at object ``name``: those of scenes whose target it is (the
    first object of the scene, ``datagen.plan``), misses included, and any that grasped it."""
    target = np.asarray([names[0] if names else "" for names in data.object_names], dtype=object)
    return (target[data.scene_index] == name) | (data.object_name == name)


def make_splits(
    data: vpt.VPTData, kind: str, cfg: TrainConfig, holdout_object: str | None = None
) -> tuple[Dataset, Dataset, Dataset]:
    """(train, validation, test) datasets for ``kind`` under ``cfg`` (resolved); see the module docstring.

    The validation set is ``cfg.val_fraction`` of the training grasps (scenes, for the GRE),
    drawn after the test split with the same generator and kept off the training set; it is
    empty when ``val_fraction`` is 0.
    """
    mk = networks.model_kind(kind)
    cfg = cfg.resolved(kind)
    cfg.check_kind(kind)
    rng = np.random.default_rng(cfg.seed)
    if holdout_object is not None and holdout_object not in data.objects():
        raise UnknownNameError(
            f"holdout_object {holdout_object!r} is not in the dataset; valid: {', '.join(data.objects()) or '(none)'}"
        )
    if cfg.augment_180:
        data = data.with_180_augmentation()
    n = cfg.input_px
    if mk.sample == "patch":
        if holdout_object is None:
            is_test = _split_ids(data.grasp_row, cfg.test_fraction, rng)
            train_idx, test_idx = np.flatnonzero(~is_test), np.flatnonzero(is_test)
        else:
            is_test = aimed_at(data, holdout_object)
            test_idx = np.flatnonzero(is_test)
            train_idx = np.asarray(
                [g for g in np.flatnonzero(~is_test) if not _patch_shows(data, int(g), holdout_object, cfg.patch_px)],
                dtype=np.int64,
            )
        is_val = _split_ids(data.grasp_row[train_idx], cfg.val_fraction, rng)
        val_idx, train_idx = train_idx[is_val], train_idx[~is_val]
        ch, cache = cfg.channels(kind), {}  # one cache of 4-channel scene images for the three sets
        sets = [
            vpt.PatchDataset(data, n, mk.threshold, idx, cfg.patch_px, ch, scene_cache=cache)
            for idx in (train_idx, val_idx, test_idx)
        ]
    else:
        wpx = windows_mod.WINDOW_PX
        if holdout_object is None:
            is_test = _split_ids(data.scene_row, cfg.test_fraction, rng)
            train_scenes, test_scenes = np.flatnonzero(~is_test), np.flatnonzero(is_test)
            keep = test_keep = None
        else:

            def shows(s: int, o: np.ndarray) -> bool:
                return bool(data.object_pixels(s, holdout_object)[o[1] : o[1] + wpx, o[0] : o[0] + wpx].any())

            train_scenes = test_scenes = np.arange(data.n_scenes)
            keep, test_keep = (lambda s, o: not shows(s, o)), shows
        is_val = _split_ids(data.scene_row[train_scenes], cfg.val_fraction, rng)
        sets = [
            vpt.WindowDataset(data, n, scenes=train_scenes[~is_val], window_filter=keep),
            vpt.WindowDataset(data, n, scenes=train_scenes[is_val], window_filter=keep),
            vpt.WindowDataset(data, n, scenes=test_scenes, window_filter=test_keep),
        ]
    train_ds, val_ds, test_ds = sets
    train_ds = _cap(train_ds, cfg.max_train_samples, rng)
    test_ds = _cap(test_ds, cfg.max_test_samples, rng)
    if len(train_ds) == 0:
        raise InputError(
            f"no training samples for {kind} (holdout_object={holdout_object!r}); the dataset is too small"
        )
    return train_ds, val_ds, test_ds


def make_datasets(
    data: vpt.VPTData, kind: str, cfg: TrainConfig, holdout_object: str | None = None
) -> tuple[Dataset, Dataset]:
    """(train, test) datasets of ``make_splits`` (the validation part, if any, left out of both)."""
    train_ds, _, test_ds = make_splits(data, kind, cfg, holdout_object)
    return train_ds, test_ds


def split_name(kind: str, holdout_object: str | None = None) -> str:
    """How ``make_datasets`` splits for ``kind``: by grasp, by scene or leave-one-object-out."""
    if holdout_object is not None:
        return f"leave-one-object-out ({holdout_object}: every grasp aimed at it, misses included)"
    return "by scene" if networks.model_kind(kind).sample == "window" else "by grasp"


def _cap(ds: Dataset, cap: int | None, rng: np.random.Generator) -> Dataset:
    if cap is None or len(ds) <= cap:
        return ds
    return Subset(ds, np.sort(rng.choice(len(ds), size=cap, replace=False)).tolist())


# ----------------------------------------------------------------------------------------------
# Cached samples and classification figures


def materialise(ds: Dataset, first: int | None = None) -> tuple[torch.Tensor, torch.Tensor]:
    """(images (N, C, n, n) uint8, labels (N,) int64) of every sample of ``ds`` (of its first
    ``first`` only, when given), computed once (C: the dataset's channels, 3 or 4).

    Training reads batches from these tensors: the patches and windows are cut once per
    training instead of once per epoch (at 64 px, 3000 patches are 37 MB).
    """
    base, idx = (ds.dataset, list(ds.indices)) if isinstance(ds, Subset) else (ds, range(len(ds)))
    idx = idx[:first]
    n = len(idx)
    if n == 0:
        c = getattr(base, "channels", 3)
        return torch.zeros((0, c, 1, 1), dtype=torch.uint8), torch.zeros(0, dtype=torch.int64)
    images = np.stack([base.image(int(i)) for i in idx])
    labels = np.asarray(base.labels)[np.asarray(idx, dtype=np.int64)]
    return torch.from_numpy(np.ascontiguousarray(images.transpose(0, 3, 1, 2))), torch.from_numpy(
        labels.astype(np.int64)
    )


def class_weights(labels: torch.Tensor) -> torch.Tensor:
    """(2,) loss weights by inverse class frequency of the 0/1 ``labels``: n / (2 n_c), a class
    absent from them counted once (the training's ``class_weighting``)."""
    counts = torch.bincount(labels, minlength=2).float().clamp(min=1.0)
    return counts.sum() / (2.0 * counts)


def _as_float(x: torch.Tensor, device: str) -> torch.Tensor:
    return x.to(device).float().div_(255.0)


@torch.no_grad()
def predict(model: networks.GraspNet, images: torch.Tensor, batch_size: int = 256) -> torch.Tensor:
    """(N, 2) logits of ``model`` in eval mode for uint8 ``images`` (N, C, n, n), C its channels."""
    was_training = model.training
    model.eval()
    device = model.mean.device
    out = [model(_as_float(images[i : i + batch_size], device)).cpu() for i in range(0, len(images), batch_size)]
    model.train(was_training)
    return torch.cat(out) if out else torch.zeros((0, 2))


def roc_auc(labels: np.ndarray, p_positive: np.ndarray) -> float:
    """Area under the ROC curve (Mann-Whitney U with mid-ranks for ties); NaN with one class only."""
    from scipy.stats import rankdata

    labels = np.asarray(labels).astype(bool)
    n_pos, n_neg = int(labels.sum()), int((~labels).sum())
    if n_pos == 0 or n_neg == 0:
        return float("nan")
    ranks = rankdata(np.asarray(p_positive, dtype=np.float64))
    return float((ranks[labels].sum() - n_pos * (n_pos + 1) / 2) / (n_pos * n_neg))


def classification_figures(labels: np.ndarray, logits: torch.Tensor, majority_class: int | None = None) -> dict:
    """Accuracy, balanced accuracy (mean recall of the two classes; 0.5 for a constant guess),
    ROC AUC of P(label 1), mean cross-entropy, the sizes, and the accuracy of always answering
    ``majority_class`` (the training set's majority; default the test set's own)."""
    labels = np.asarray(labels, dtype=np.int64)
    n = len(labels)
    if n == 0:
        nan = float("nan")
        return {
            "n": 0,
            "n_positive": 0,
            "accuracy": nan,
            "balanced_accuracy": nan,
            "auc": nan,
            "loss": nan,
            "majority_class": majority_class,
            "majority_accuracy": nan,
        }
    pred = logits.argmax(1).numpy()
    p1 = torch.softmax(logits, 1)[:, 1].numpy()
    recalls = [float(np.mean(pred[labels == c] == c)) for c in (0, 1) if np.any(labels == c)]
    if majority_class is None:
        majority_class = int(labels.mean() > 0.5)
    loss = float(torch.nn.functional.cross_entropy(logits, torch.from_numpy(labels)))
    return {
        "n": n,
        "n_positive": int(labels.sum()),
        "accuracy": float(np.mean(pred == labels)),
        "balanced_accuracy": float(np.mean(recalls)),
        "auc": roc_auc(labels, p1),
        "loss": loss,
        "majority_class": int(majority_class),
        "majority_accuracy": float(np.mean(labels == majority_class)),
    }


# ----------------------------------------------------------------------------------------------
# Training


@torch.no_grad()
def recalibrate_batch_norm(model: networks.GraspNet, images: torch.Tensor, batch_size: int) -> None:
    """Replace the batch-norm running statistics by their average over ``images`` (uint8, the
    training set) at the final weights.

    The running averages trail the weights by roughly 1 / momentum steps; after a short training
    they describe an older network and eval-mode predictions suffer (seen: 66 % instead of 100 %
    train accuracy after 40 steps). One forward pass in train mode, no gradient, fixes that.
    """
    bns = [m for m in model.modules() if isinstance(m, torch.nn.modules.batchnorm._BatchNorm)]
    if not bns or len(images) < 2:
        return
    momenta = [m.momentum for m in bns]
    for m in bns:
        m.reset_running_stats()
        m.momentum = None  # cumulative average
    model.train()
    device = model.mean.device
    n = len(images)
    for i in range(0, n, batch_size):
        x = images[i : i + batch_size]
        if len(x) < 2:  # batch norm needs 2 samples
            break
        model(_as_float(x, device))
    for m, mom in zip(bns, momenta):
        m.momentum = mom
    model.eval()


def train(
    data: vpt.VPTData,
    model_kind: str,
    cfg: TrainConfig,
    out_dir: str | Path,
    holdout_object: str | None = None,
    progress: bool = True,
) -> TrainResult:
    """Train the ``model_kind`` classifier ("gre", "scg", "vision") on ``data``; write the outputs to ``out_dir``.

    With a validation split (``cfg.val_fraction`` > 0) the weights of the epoch with the lowest
    validation loss are kept, and with ``cfg.patience`` training stops once that many epochs
    (after ``cfg.min_epochs``) brought no lower one.
    """
    from tqdm.auto import tqdm

    mk = networks.model_kind(model_kind)
    cfg = cfg.resolved(model_kind)
    cfg.check_kind(model_kind)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    init_state = read_checkpoint(cfg.init_from)["state_dict"] if cfg.init_from else None  # checked before any work
    train_ds, val_ds, test_ds = make_splits(data, model_kind, cfg, holdout_object)
    log.info(
        "%s: %d train / %d validation / %d test samples (holdout_object=%s)",
        model_kind,
        len(train_ds),
        len(val_ds),
        len(test_ds),
        holdout_object,
    )
    x_tr, y_tr = materialise(train_ds)
    x_va, y_va = materialise(val_ds)
    x_te, y_te = materialise(test_ds)
    majority = int(y_tr.float().mean() > 0.5)
    history: list[EpochRecord] = []
    best_epoch, best_state, best_val = 0, None, float("inf")
    with torch_threads(cfg.num_threads), torch.random.fork_rng(devices=[]):
        torch.manual_seed(cfg.seed)
        model, source = networks.build_network(
            model_kind,
            cfg.arch,
            cfg.input_px,
            pretrained=cfg.pretrained,
            weights_path=cfg.weights_path,
            patch_px=cfg.patch_px,
            channels=cfg.channels(model_kind),
        )
        if init_state is not None:
            n_init = init_from_state(model, init_state, cfg.init_from)
            source = f"{source}; then {n_init} tensors from {cfg.init_from}"
        model.to(cfg.device)
        gen = torch.Generator().manual_seed(cfg.seed)
        weight = None
        if cfg.class_weighting:
            weight = class_weights(y_tr).to(cfg.device)
        opt = torch.optim.SGD(model.parameters(), lr=cfg.lr, momentum=cfg.momentum, weight_decay=cfg.weight_decay)
        n_train, bs = len(y_tr), cfg.batch_size
        bar = tqdm(range(1, cfg.epochs + 1), desc=f"train {model_kind}", unit="epoch", disable=not progress)
        for epoch in bar:
            t0 = time.perf_counter()
            model.train()
            loss_sum, correct, seen = 0.0, 0, 0
            order = torch.randperm(n_train, generator=gen)
            for i in range(0, n_train, bs):
                idx = order[i : i + bs]
                if len(idx) < 2 and n_train > 1:  # batch norm needs 2
                    continue
                x, y = _as_float(x_tr[idx], cfg.device), y_tr[idx].to(cfg.device)
                logits = model(x)
                loss = torch.nn.functional.cross_entropy(logits, y, weight=weight)
                opt.zero_grad()
                loss.backward()
                opt.step()
                loss_sum += loss.item() * len(y)
                correct += int((logits.argmax(1) == y).sum())
                seen += len(y)
            test_f = classification_figures(y_te.numpy(), predict(model, x_te), majority)
            val_loss = float("nan")
            if len(y_va):
                val_loss = classification_figures(y_va.numpy(), predict(model, x_va), majority)["loss"]
            rec = EpochRecord(
                epoch,
                loss_sum / max(seen, 1),
                correct / max(seen, 1),
                test_f["loss"],
                test_f["accuracy"],
                time.perf_counter() - t0,
                val_loss,
            )
            history.append(rec)
            bar.set_postfix(loss=f"{rec.train_loss:.3f}", val=f"{val_loss:.3f}", test=f"{test_f['accuracy']:.2f}")
            if len(y_va) and val_loss < best_val:
                best_epoch, best_val = epoch, val_loss
                best_state = {k: v.detach().clone() for k, v in model.state_dict().items()}
            if cfg.patience and epoch >= cfg.min_epochs and epoch - best_epoch >= cfg.patience:
                break
        if best_state is not None:
            model.load_state_dict(best_state)
        else:
            best_epoch = len(history)
        recalibrate_batch_norm(model, x_tr, cfg.batch_size)
        train_f = classification_figures(y_tr.numpy(), predict(model, x_tr), majority)
        val_f = classification_figures(y_va.numpy(), predict(model, x_va), majority)
        test_f = classification_figures(y_te.numpy(), predict(model, x_te), majority)
    train_acc, test_acc = train_f["accuracy"], test_f["accuracy"]

    meta = {
        "format": CHECKPOINT_FORMAT,
        "config": dataclasses.asdict(cfg),
        "model_kind": model_kind,
        "arch": cfg.arch,
        "backbone": model.backbone_name,
        "input_px": model.input_px,
        "patch_px": model.patch_px,
        "channels": model.channels,
        "label_rule": mk.label_rule,
        "threshold": mk.threshold,
        "seed": cfg.seed,
        "weights_source": source,
        "holdout_object": holdout_object,
        "world": data.world,  # the world the training data came from (sim/worlds.py)
    }
    ckpt = out_dir / "model.pt"
    torch.save({**meta, "state_dict": {k: v.cpu() for k, v in model.state_dict().items()}}, ckpt)
    summary = {
        **meta,
        "split": split_name(model_kind, holdout_object),
        "n_train": len(train_ds),
        "n_validation": len(val_ds),
        "n_test": len(test_ds),
        "epochs_run": len(history),
        "best_epoch": best_epoch,
        "epoch_seconds_mean": float(np.mean([r.seconds for r in history])),
        "train_accuracy": train_acc,
        "test_accuracy": test_acc,
        "train": train_f,
        "validation": val_f,
        "test": test_f,
        "bayesgrasp_version": __version__,
        "torch_version": torch.__version__,
        "dataset": {"schema_version": data.schema_version, "seed": data.seed, "created_by": data.created_by},
    }
    (out_dir / "config.json").write_text(json.dumps(_no_nan(summary), indent=2, default=_json_default) + "\n")
    _write_history(history, out_dir, f"{model_kind} ({cfg.arch}, holdout={holdout_object})", best_epoch)
    log.info("%s: train accuracy %.3f, test accuracy %.3f -> %s", model_kind, train_acc, test_acc, ckpt)
    return TrainResult(
        model=model,
        out_dir=out_dir,
        checkpoint=ckpt,
        history=tuple(history),
        train_accuracy=train_acc,
        test_accuracy=test_acc,
        n_train=len(train_ds),
        n_test=len(test_ds),
        weights_source=source,
        holdout_object=holdout_object,
        test_figures=test_f,
        best_epoch=best_epoch,
        n_validation=len(val_ds),
    )


def _json_default(o):
    return float(o) if isinstance(o, np.floating) else str(o)


def _no_nan(o):
    """``o`` with NaN and infinite floats (accuracy of an empty test set, a diverged loss) replaced by None,
    for strict JSON."""
    if isinstance(o, dict):
        return {k: _no_nan(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [_no_nan(v) for v in o]
    if isinstance(o, (float, np.floating)) and not math.isfinite(o):
        return None
    return o


def _write_history(history: list[EpochRecord], out_dir: Path, title: str, best_epoch: int = 0) -> None:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fields = [f.name for f in dataclasses.fields(EpochRecord)]
    with open(out_dir / "history.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(fields)
        for r in history:
            w.writerow([getattr(r, f) for f in fields])
    fig = Figure(figsize=(9, 3.5))
    FigureCanvasAgg(fig)
    ep = [r.epoch for r in history]
    for i, (what, label) in enumerate((("loss", "cross-entropy loss"), ("accuracy", "accuracy"))):
        ax = fig.add_subplot(1, 2, i + 1)
        ax.plot(ep, [getattr(r, f"train_{what}") for r in history], label="train")
        ax.plot(ep, [getattr(r, f"test_{what}") for r in history], label="test")
        if what == "loss" and any(math.isfinite(r.validation_loss) for r in history):
            ax.plot(ep, [r.validation_loss for r in history], label="validation")
        if best_epoch:
            ax.axvline(best_epoch, color="k", lw=0.8, ls=":", label=f"kept: epoch {best_epoch}")
        ax.set_xlabel("epoch")
        ax.set_ylabel(label)
        ax.legend()
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(out_dir / "history.png", dpi=100)


def init_from_state(model: networks.GraspNet, state: dict, name: str | Path = "the checkpoint") -> int:
    """Copy into ``model`` the tensors of ``state`` (a checkpoint's ``state_dict``) except the last
    linear layer's (the 2-output head stays fresh) and the input normalisation; returns how many.
    Used to start the SCG or the vision network from the trained GRE or from a pretraining
    checkpoint (``learning.pretraining``: its head is the last weight and bias too). Tensors are paired in order
    (state-dict order is layer order), and every pair must agree in shape: so a network of the same
    layout pairs name with name, and the plain CNN's max-pool ("cnn4") and strided ("cnn4s")
    variants pair their convolution and batch-norm tensors, which sit at other indices.
    InputError when they do not fit."""
    head = [n for n, m in model.named_modules() if isinstance(m, torch.nn.Linear)][-1]
    own = [k for k in model.state_dict() if k not in ("mean", "std") and not k.startswith(head + ".")]
    src = [k for k in state if k not in ("mean", "std")][:-2]  # its own head: the last weight and bias
    mine = model.state_dict()

    def fits(a: str, b: str) -> bool:
        return tuple(mine[a].shape) == tuple(state[b].shape)

    if len(own) != len(src) or not all(fits(a, b) for a, b in zip(own, src)):
        src_in = next((int(state[k].shape[1]) for k in src if state[k].ndim == 4), None)
        if src_in is not None and src_in != model.channels:
            raise InputError(
                f"init_from {name}: its first convolution takes {src_in} input channels, this network "
                f"{model.channels} (--depth-channel adds one): start from a checkpoint with as many"
            )
        raise InputError(
            f"init_from {name}: its tensors do not fit a {model.backbone_name} network ({model.arch_name}); "
            "give a checkpoint of the same architecture family"
        )
    model.load_state_dict({a: state[b] for a, b in zip(own, src)}, strict=False)
    return len(own)


def read_checkpoint(path: str | Path) -> dict:
    """The dict saved by ``train`` at ``path`` (metadata and ``state_dict``); ``InputError`` if it is not one.

    Loaded with ``torch.load(weights_only=True)``: a checkpoint holds tensors and plain values only.
    """
    path = Path(path)
    if not path.is_file():
        raise InputError(f"checkpoint not found: {path}")
    try:
        ckpt = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as exc:  # torch raises several types for a non-checkpoint file
        raise InputError(f"cannot read {path} as a torch checkpoint: {str(exc).splitlines()[0]}") from None
    if not isinstance(ckpt, dict) or ckpt.get("format") != CHECKPOINT_FORMAT:
        raise InputError(f"{path} is not a bayesgrasp checkpoint of format {CHECKPOINT_FORMAT}")
    return ckpt


def load_checkpoint(path: str | Path, device: str = "cpu", kinds: tuple[str, ...] | None = None) -> networks.GraspNet:
    """The network saved by ``train`` at ``path`` (``model.pt``), in eval mode on ``device``.

    ``kinds``: the model kinds accepted (e.g. ``("scg", "vision")``); another raises ``InputError``.
    """
    ckpt = read_checkpoint(path)
    if ckpt["model_kind"] == "pretext":
        raise InputError(
            f"{path} is a self-supervised pretraining checkpoint ({ckpt.get('pretext', 'pretext task')}), not a "
            "classifier: start a training from it with --init-from"
        )
    if kinds is not None and ckpt["model_kind"] not in kinds:
        raise InputError(f"{path} holds a {ckpt['model_kind']!r} network; expected one of: {', '.join(kinds)}")
    model, _ = networks.build_network(
        ckpt["model_kind"],
        ckpt["arch"],
        ckpt["input_px"],
        pretrained=False,
        patch_px=ckpt.get("patch_px"),
        backbone=ckpt.get("backbone"),
        channels=int(ckpt.get("channels", 3)),
    )
    model.load_state_dict(ckpt["state_dict"])
    return model.to(device).eval()


# ----------------------------------------------------------------------------------------------
# Evaluation


@dataclasses.dataclass(frozen=True)
class HoldoutAccuracy:
    """Leave-one-object-out result: trained without ``object_name``, tested on every grasp aimed at it.

    ``balanced_accuracy`` is the mean recall of the two classes (0.5 for a constant answer);
    ``auc`` the ROC AUC of P(label 1); ``majority_accuracy`` the accuracy of always answering
    the training set's majority class; ``positive_rate`` the share of label 1 in the test set.
    """

    object_name: str
    test_accuracy: float
    n_train: int
    n_test: int
    paper: float | None
    balanced_accuracy: float = float("nan")
    auc: float = float("nan")
    majority_accuracy: float = float("nan")
    positive_rate: float = float("nan")


def _pct(x) -> str:
    return "   -" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{100 * x:3.0f}%"


def _num(x) -> str:
    return "   -" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.2f}"


def _nanmean(values) -> float | None:
    v = [x for x in values if x is not None and not math.isnan(x)]
    return float(np.mean(v)) if v else None


@dataclasses.dataclass(frozen=True)
class EvaluationReport:
    """Classification figures of one model kind, with the paper's numbers beside (SCG only).

    ``test`` holds ``classification_figures`` of the known-object test set (accuracy,
    balanced accuracy, AUC, majority-class baseline).
    """

    model_kind: str
    train_accuracy: float
    test_accuracy: float
    paper_train: float | None
    paper_test: float | None
    holdout: tuple[HoldoutAccuracy, ...]
    n_train: int = 0
    n_test: int = 0
    test: dict = dataclasses.field(default_factory=dict)

    @property
    def holdout_mean(self) -> float | None:
        """Mean leave-one-out test accuracy over the held-out objects (None without any)."""
        return _nanmean(h.test_accuracy for h in self.holdout)

    @property
    def holdout_balanced_mean(self) -> float | None:
        """Mean leave-one-out balanced accuracy over the held-out objects (None without any)."""
        return _nanmean(h.balanced_accuracy for h in self.holdout)

    @property
    def holdout_auc_mean(self) -> float | None:
        return _nanmean(h.auc for h in self.holdout)

    @property
    def holdout_majority_mean(self) -> float | None:
        return _nanmean(h.majority_accuracy for h in self.holdout)

    @property
    def paper_holdout_mean(self) -> float | None:
        """The paper's mean over the same objects, when it gives all of them (0.786 for its five)."""
        p = [h.paper for h in self.holdout]
        return float(np.mean(p)) if p and all(x is not None for x in p) else None

    def format_table(self) -> str:
        label = networks.model_kind(self.model_kind).label_rule.split(": ", 1)[-1]
        t = self.test or {}
        head = f"  {'':<34s}  acc.  bal.acc  AUC   majority  paper acc.  samples"
        lines = [
            f"{self.model_kind} classification ({label}); majority = always the training set's majority class",
            head,
            f"  {'known objects, train':<34s}  {_pct(self.train_accuracy)}  {'':7s}  {'':4s}  {'':8s}  "
            f"{_pct(self.paper_train)}       {self.n_train:7d}",
            f"  {'known objects, test':<34s}  {_pct(self.test_accuracy)}  {_num(t.get('balanced_accuracy')):>7s}  "
            f"{_num(t.get('auc')):>4s}  {_pct(t.get('majority_accuracy')):>8s}  {_pct(self.paper_test)}       "
            f"{self.n_test:7d}",
        ]
        for h in self.holdout:
            lines.append(
                f"  {'leave-one-out ' + h.object_name:<34s}  {_pct(h.test_accuracy)}  {_num(h.balanced_accuracy):>7s}  "
                f"{_num(h.auc):>4s}  {_pct(h.majority_accuracy):>8s}  {_pct(h.paper)}       {h.n_test:7d}"
            )
        if len(self.holdout) > 1:
            lines.append(
                f"  {'leave-one-out mean':<34s}  {_pct(self.holdout_mean)}  {_num(self.holdout_balanced_mean):>7s}  "
                f"{_num(self.holdout_auc_mean):>4s}  {_pct(self.holdout_majority_mean):>8s}  "
                f"{_pct(self.paper_holdout_mean)}"
            )
        return "\n".join(lines)

    def to_dict(self) -> dict:
        return {
            **dataclasses.asdict(self),
            "holdout_mean": self.holdout_mean,
            "holdout_balanced_mean": self.holdout_balanced_mean,
            "holdout_auc_mean": self.holdout_auc_mean,
            "holdout_majority_mean": self.holdout_majority_mean,
            "paper_holdout_mean": self.paper_holdout_mean,
        }


def evaluate(
    data: vpt.VPTData,
    model_kind: str,
    cfg: TrainConfig,
    out_dir: str | Path,
    holdout_objects: tuple[str, ...] | None = None,
    progress: bool = True,
) -> EvaluationReport:
    """Known-object train/test figures, then one training per held-out object (paper Sec. V.B).

    ``holdout_objects`` None: every object of the dataset; ``()``: none (known objects only). The
    names are checked before any training. Runs go to ``out_dir/known`` and
    ``out_dir/holdout_<object>``; the report to ``out_dir/report.json``. The paper's numbers are
    given for the SCG only.
    """
    networks.model_kind(model_kind)
    names = data.objects() if holdout_objects is None else tuple(holdout_objects)
    unknown = [n for n in names if n not in data.objects()]
    if unknown:
        raise UnknownNameError(
            f"holdout object {unknown[0]!r} is not in the dataset; valid: {', '.join(data.objects()) or '(none)'}"
        )
    out_dir = Path(out_dir)
    known = train(data, model_kind, cfg, out_dir / "known", progress=progress)
    is_scg = model_kind == "scg"
    rows = []
    for name in names:
        r = train(data, model_kind, cfg, out_dir / f"holdout_{name}", holdout_object=name, progress=progress)
        f = r.test_figures
        paper = PAPER_HOLDOUT_ACCURACY.get(name) if is_scg else None
        n_test = f.get("n", r.n_test)
        rows.append(
            HoldoutAccuracy(
                name,
                r.test_accuracy,
                r.n_train,
                r.n_test,
                paper,
                balanced_accuracy=f.get("balanced_accuracy", float("nan")),
                auc=f.get("auc", float("nan")),
                majority_accuracy=f.get("majority_accuracy", float("nan")),
                positive_rate=f.get("n_positive", 0) / n_test if n_test else float("nan"),
            )
        )
    report = EvaluationReport(
        model_kind=model_kind,
        train_accuracy=known.train_accuracy,
        test_accuracy=known.test_accuracy,
        paper_train=PAPER_KNOWN_ACCURACY["train"] if is_scg else None,
        paper_test=PAPER_KNOWN_ACCURACY["test"] if is_scg else None,
        holdout=tuple(rows),
        n_train=known.n_train,
        n_test=known.n_test,
        test=dict(known.test_figures),
    )
    doc = {**report.to_dict(), "config": dataclasses.asdict(cfg), "weights_source": known.weights_source}
    (out_dir / "report.json").write_text(json.dumps(_no_nan(doc), indent=2, default=_json_default) + "\n")
    return report
