"""Fitting a classifier: on given train / validation / test datasets (``fit``), and on a VPT file
with its outputs written (``train``).

``fit(train_ds, val_ds, test_ds, model_kind, cfg)`` trains one network on datasets of any source
that give ``image(i)`` (H, W, C) uint8, ``labels`` (N,) 0/1 and ``channels`` (a ``Subset`` of
one too): the VPT datasets of ``learning.splits`` or the authors' real patches
(``learning.real_patches``). It writes nothing; ``write_history`` writes its curves.
``train(data, kind, cfg, out_dir)`` splits a VPT dataset (``learning.splits``), fits, and writes
the checkpoint, its summary and the curves.

With a validation set the weights of the epoch with the lowest validation loss are kept, and with
``cfg.patience`` training stops once that many epochs (after ``cfg.min_epochs``) brought no lower
one (``EarlyStopping``). After the last epoch the batch-norm statistics are recomputed over the
training set at the final weights (``recalibrate_batch_norm``); the final figures use them, the
per-epoch test accuracies the running averages of the time.

Randomness: parameter initialisation and dropout use torch's RNG seeded with ``cfg.seed`` inside
``torch.random.fork_rng`` (the caller's RNG state is untouched), batch order a
``torch.Generator`` seeded with ``cfg.seed``.
"""

from __future__ import annotations

import csv
import dataclasses
import logging
import math
import time
from pathlib import Path

import numpy as np
import torch
from torch.utils.data import Dataset, Subset

from bayesgrasp import __version__
from bayesgrasp.core.errors import InputError
from bayesgrasp.core.outputs import atomic_write_text
from bayesgrasp.learning import networks, vpt
from bayesgrasp.learning.checkpoints import (
    CHECKPOINT_FORMAT,
    init_from_state,
    read_checkpoint,
    save_checkpoint,
    summary_json,
)
from bayesgrasp.learning.device import torch_threads
from bayesgrasp.learning.metrics import classification_figures
from bayesgrasp.learning.splits import make_splits, split_name
from bayesgrasp.learning.train_config import TrainConfig

log = logging.getLogger(__name__)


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
class FitResult:
    """What ``fit`` produced: the network (eval mode, the kept epoch's weights, batch norm
    recalibrated), the per-epoch history, where its initial weights came from, the epoch kept
    (the last one without a validation set) and ``classification_figures`` of the three sets
    after the fit, the majority baseline being the training set's majority class."""

    model: networks.GraspNet
    history: tuple[EpochRecord, ...]
    weights_source: str
    best_epoch: int
    train: dict
    validation: dict
    test: dict
    majority_class: int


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


def sample_groups(ds: Dataset) -> np.ndarray:
    """(N,) int64 dense-window group of every sample of ``ds`` (``VPTData.window_groups``; -1 for
    a sample of none, every sample of a dataset that is not a patch dataset of a dense file)."""
    base, idx = (ds.dataset, np.asarray(ds.indices, dtype=np.int64)) if isinstance(ds, Subset) else (ds, None)
    idx = np.arange(len(base)) if idx is None else idx
    if not hasattr(base, "data") or not hasattr(base, "indices"):  # windows (GRE): no groups
        return np.full(len(idx), -1, dtype=np.int64)
    return base.data.window_groups()[np.asarray(base.indices)[idx]]


def informative_windows(groups: np.ndarray, labels: np.ndarray) -> list[torch.Tensor]:
    """The sample indices of each dense window (``groups`` >= 0) that holds a label-1 and a
    label-0 candidate (a window of one label has nothing to rank), in group order."""
    out = []
    for g in np.unique(groups[groups >= 0]):
        members = np.flatnonzero(groups == g)
        y = labels[members]
        if y.any() and not y.all():
            out.append(torch.from_numpy(members))
    return out


def window_loss(logits: torch.Tensor, labels: torch.Tensor, sizes: list[int]) -> torch.Tensor:
    """Mean over windows of -log sum_{label 1} softmax(s)_i, s the log-odds of label 1 of a
    window's candidates (``logits`` (sum(sizes), 2), ``labels`` the same rows, ``sizes`` the
    candidates per window, in order): small when the network ranks a right candidate first."""
    s = logits[:, 1] - logits[:, 0]
    losses = []
    for s_w, y_w in zip(torch.split(s, sizes), torch.split(labels, sizes)):
        losses.append(torch.logsumexp(s_w, 0) - torch.logsumexp(s_w[y_w == 1], 0))
    return torch.stack(losses).mean()


def class_weights(labels: torch.Tensor) -> torch.Tensor:
    """(2,) loss weights by inverse class frequency of the 0/1 ``labels``: n / (2 n_c), a class
    absent from them counted once (the training's ``class_weighting``)."""
    counts = torch.bincount(labels, minlength=2).float().clamp(min=1.0)
    return counts.sum() / (2.0 * counts)


MIRROR_SEED_OFFSET = 7919
"""``mirror_augment`` draws its flips from a generator of its own, seeded ``cfg.seed`` plus this
offset, so the batch order is the same with and without it (a paired comparison)."""


def mirror_batch(x: torch.Tensor, gen: torch.Generator) -> torch.Tensor:
    """``x`` (N, C, n, n) with each sample mirrored left-right and, independently, up-down, each
    with probability 0.5 drawn from ``gen`` (two (N,) draws, left-right first).

    Both are symmetries of the label (``TrainConfig.mirror_augment``): a patch's finger line is
    horizontal, so the left-right mirror swaps the two fingers and the up-down one mirrors the
    scene across the plane of the finger line; the camera looks straight down and gravity is
    along its axis, so a mirrored scene is as stable as the original. (The strip sits on one
    finger, so a simulated label's slip reads would come from the other finger in the mirrored
    world; the class of a real grasp does not depend on which finger carries the sensor.)"""
    n = x.shape[0]
    lr = torch.rand(n, generator=gen) < 0.5
    ud = torch.rand(n, generator=gen) < 0.5
    x = x.clone()
    x[lr] = x[lr].flip(-1)
    x[ud] = x[ud].flip(-2)
    return x


def as_float(x: torch.Tensor, device: str) -> torch.Tensor:
    """uint8 images as float32 in [0, 1] on ``device`` (the networks normalise)."""
    return x.to(device).float().div_(255.0)


@torch.no_grad()
def predict(model: networks.GraspNet, images: torch.Tensor, batch_size: int = 256) -> torch.Tensor:
    """(N, 2) logits of ``model`` in eval mode for uint8 ``images`` (N, C, n, n), C its channels."""
    was_training = model.training
    model.eval()
    device = model.mean.device
    out = [model(as_float(images[i : i + batch_size], device)).cpu() for i in range(0, len(images), batch_size)]
    model.train(was_training)
    return torch.cat(out) if out else torch.zeros((0, 2))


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
        model(as_float(x, device))
    for m, mom in zip(bns, momenta):
        m.momentum = mom
    model.eval()


class EarlyStopping:
    """The epoch with the lowest validation loss and its weights, and when to stop.

    ``update`` after each epoch: keeps a copy of the weights when the validation loss is the
    lowest so far and returns True once ``patience`` epochs (at least ``min_epochs`` run) brought
    no lower one (never with ``patience`` 0). Without a validation set (loss None) nothing is
    kept and ``restore`` leaves the last epoch's weights.
    """

    def __init__(self, patience: int, min_epochs: int) -> None:
        self.patience, self.min_epochs = patience, min_epochs
        self.best_epoch, self.best_loss = 0, float("inf")
        self.best_state: dict | None = None

    def update(self, epoch: int, model: torch.nn.Module, validation_loss: float | None) -> bool:
        if validation_loss is not None and validation_loss < self.best_loss:
            self.best_epoch, self.best_loss = epoch, validation_loss
            self.best_state = {k: v.detach().clone() for k, v in model.state_dict().items()}
        return bool(self.patience and epoch >= self.min_epochs and epoch - self.best_epoch >= self.patience)

    def restore(self, model: torch.nn.Module, epochs_run: int) -> int:
        """Load the kept weights into ``model``; the epoch they are from (``epochs_run``: none kept)."""
        if self.best_state is None:
            return epochs_run
        model.load_state_dict(self.best_state)
        return self.best_epoch


def fit(
    train_ds: Dataset,
    val_ds: Dataset,
    test_ds: Dataset,
    model_kind: str,
    cfg: TrainConfig,
    *,
    init_state: dict | None = None,
    progress: bool = True,
    desc: str | None = None,
) -> FitResult:
    """Train a ``model_kind`` network ("gre", "scg", "vision"; its architecture, input, patch
    field and channels from ``cfg``) on ``train_ds``, pick the epoch on ``val_ds`` (may be empty),
    report on ``test_ds``; see the module docstring. ``init_state``: a checkpoint's
    ``state_dict`` to start from (default: ``cfg.init_from``'s, read here, else ImageNet or
    scratch as ``cfg.pretrained`` and the cache allow). A progress bar (``desc``) unless
    ``progress`` is False."""
    from tqdm.auto import tqdm

    cfg = cfg.resolved(model_kind)
    cfg.check_kind(model_kind)
    if init_state is None and cfg.init_from:
        init_state = read_checkpoint(cfg.init_from)["state_dict"]
    x_tr, y_tr = materialise(train_ds)
    x_va, y_va = materialise(val_ds)
    x_te, y_te = materialise(test_ds)
    majority = int(y_tr.float().mean() > 0.5)
    history: list[EpochRecord] = []
    stopping = EarlyStopping(cfg.patience, cfg.min_epochs)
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
        mirror_gen = torch.Generator().manual_seed(cfg.seed + MIRROR_SEED_OFFSET)
        weight = None
        if cfg.class_weighting:
            weight = class_weights(y_tr).to(cfg.device)
        windows: list[torch.Tensor] = []
        if cfg.window_loss_weight:
            windows = informative_windows(sample_groups(train_ds), y_tr.numpy())
            if not windows:
                raise InputError(
                    "window_loss_weight needs dense windows in the training set (a dataset of datagen --sampler "
                    "dense) with a label-1 and a label-0 candidate; this training set has none"
                )
        n_windows_seen = 0
        opt = torch.optim.SGD(model.parameters(), lr=cfg.lr, momentum=cfg.momentum, weight_decay=cfg.weight_decay)
        n_train, bs = len(y_tr), cfg.batch_size
        bar = tqdm(range(1, cfg.epochs + 1), desc=desc or f"train {model_kind}", unit="epoch", disable=not progress)
        for epoch in bar:
            t0 = time.perf_counter()
            model.train()
            loss_sum, correct, seen = 0.0, 0, 0
            order = torch.randperm(n_train, generator=gen)
            win_order = torch.randperm(len(windows), generator=gen) if windows else None
            for i in range(0, n_train, bs):
                idx = order[i : i + bs]
                if len(idx) < 2 and n_train > 1:  # batch norm needs 2
                    continue
                xb = mirror_batch(x_tr[idx], mirror_gen) if cfg.mirror_augment else x_tr[idx]
                x, y = as_float(xb, cfg.device), y_tr[idx].to(cfg.device)
                if windows:  # one forward pass for the batch and this step's windows (one set of BN statistics)
                    picked = [
                        windows[int(win_order[(n_windows_seen + j) % len(windows)])]
                        for j in range(cfg.windows_per_step)
                    ]
                    n_windows_seen += cfg.windows_per_step
                    w_idx = torch.cat(picked)
                    out = model(torch.cat([x, as_float(x_tr[w_idx], cfg.device)]))
                    logits = out[: len(idx)]
                    loss = torch.nn.functional.cross_entropy(logits, y, weight=weight)
                    loss = loss + cfg.window_loss_weight * window_loss(
                        out[len(idx) :], y_tr[w_idx].to(cfg.device), [len(m) for m in picked]
                    )
                else:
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
            if stopping.update(epoch, model, val_loss if len(y_va) else None):
                break
        best_epoch = stopping.restore(model, len(history))
        recalibrate_batch_norm(model, x_tr, cfg.batch_size)
        train_f = classification_figures(y_tr.numpy(), predict(model, x_tr), majority)
        val_f = classification_figures(y_va.numpy(), predict(model, x_va), majority)
        test_f = classification_figures(y_te.numpy(), predict(model, x_te), majority)
    return FitResult(
        model=model,
        history=tuple(history),
        weights_source=source,
        best_epoch=best_epoch,
        train=train_f,
        validation=val_f,
        test=test_f,
        majority_class=majority,
    )


def write_history(history, out_dir: Path, title: str, best_epoch: int = 0) -> None:
    """``history.csv`` (one row per epoch, the fields of ``EpochRecord``) and ``history.png`` (loss
    and accuracy per epoch, train and test, the validation loss and the kept epoch) in ``out_dir``."""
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


def train(
    data: vpt.VPTData,
    model_kind: str,
    cfg: TrainConfig,
    out_dir: str | Path,
    holdout_object: str | None = None,
    progress: bool = True,
) -> TrainResult:
    """Train the ``model_kind`` classifier ("gre", "scg", "vision") on ``data`` (the split of
    ``learning.splits.make_splits``, then ``fit``) and write, in ``out_dir``:

    - ``model.pt``: the checkpoint (``learning.checkpoints``);
    - ``config.json``: what made it: the checkpoint's metadata (no weights: the config, the
      network, the label rule, the seed, where the weights started from, the data's world), the
      package versions and the dataset's header;
    - ``results.json``: what it gave: the split and its sizes, the epochs run and kept, and the
      final figures on the train, validation and test sets (``classification_figures``);
    - ``history.csv`` and ``history.png``: per-epoch loss and accuracy, train and test.
    """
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
    f = fit(train_ds, val_ds, test_ds, model_kind, cfg, init_state=init_state, progress=progress)
    model, history, source, best_epoch = f.model, list(f.history), f.weights_source, f.best_epoch
    train_f, val_f, test_f = f.train, f.validation, f.test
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
    ckpt = save_checkpoint(out_dir / "model.pt", meta, model)
    made_by = {
        **meta,
        "bayesgrasp_version": __version__,
        "torch_version": torch.__version__,
        "dataset": {"schema_version": data.schema_version, "seed": data.seed, "created_by": data.created_by},
    }
    results = {
        "model_kind": model_kind,
        "holdout_object": holdout_object,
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
    }
    atomic_write_text(out_dir / "config.json", summary_json(made_by))
    atomic_write_text(out_dir / "results.json", summary_json(results))
    write_history(history, out_dir, f"{model_kind} ({cfg.arch}, holdout={holdout_object})", best_epoch)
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
