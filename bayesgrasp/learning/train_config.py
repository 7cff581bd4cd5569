"""``TrainConfig``, the hyper-parameters of one training, in a module without PyTorch: the
command line generates its options from the fields (``bayesgrasp train --help``) without
loading torch. ``bayesgrasp.learning.training`` trains with it and re-exports it."""

from __future__ import annotations

import dataclasses
import math

from bayesgrasp.core.errors import InputError, check_count
from bayesgrasp.core.options import option
from bayesgrasp.learning import kinds
from bayesgrasp.learning import patches as patches_mod

QUICK_PATCH_PX = 160
"""Patch side of the quick preset [px = mm]: shows 80 mm to each side of the grasp point."""

MAX_EPOCHS = 10_000
"""Upper bound of ``TrainConfig.epochs`` (the paper trains 165)."""


def _field(default, help: str, flag: str | None = None, choices: tuple[str, ...] | None = None):
    """A ``TrainConfig`` field that is also a command-line option (``bayesgrasp.core.options``)."""
    return option(default, help, flag=flag, choices=choices)


@dataclasses.dataclass(frozen=True)
class TrainConfig:
    """Hyper-parameters of one training; defaults are the paper's (Sec. IV.A, IV.B, V.D).

    ``batch_size`` None means the paper's per-model value (20 GRE, 25 SCG and vision);
    ``input_px`` None the architecture's (64 compact, 224 paper). ``momentum`` and
    ``weight_decay`` are not given in the paper (0.9 and 0 here). ``max_train_samples`` /
    ``max_test_samples`` cap the sets by a seeded random subset (None: no cap).
    """

    arch: str = _field(
        "compact",
        "architecture family: compact (CPU, 64 px) or paper (VGG-16 / ResNet-50, 224 px)",
        choices=tuple(kinds.ARCHS),
    )
    epochs: int = _field(165, "training epochs (paper: 165)")
    batch_size: int | None = _field(None, "batch size (default: the paper's, 20 GRE / 25 SCG and vision)")
    lr: float = _field(0.01, "SGD learning rate (paper: 0.01)")
    momentum: float = _field(0.9, "SGD momentum (not given in the paper)")
    weight_decay: float = _field(0.0, "SGD weight decay (not given in the paper)")
    test_fraction: float = _field(0.2, "fraction of grasps (scenes, for the GRE) held out for the known-object test")
    input_px: int | None = _field(None, "network input side [px] (default: the arch's, 64 compact / 224 paper)")
    augment_180: bool = _field(True, "add the 180-degree-rotated copy of every scene (paper Sec. III.B)")
    pretrained: bool = _field(True, "start from ImageNet weights when present (torchvision cache or --weights)")
    weights_path: str | None = _field(
        None,
        "ImageNet state dict of the backbone to start from (must exist; default: torchvision's cache when the file is there)",
        flag="--weights",
    )
    init_from: str | None = _field(
        None,
        "start from the weights of this bayesgrasp checkpoint (model.pt), every tensor whose name and shape fit "
        "except the last layer: e.g. the trained GRE's backbone for the SCG (default: ImageNet or scratch)",
    )
    patch_px: int = _field(
        patches_mod.PATCH_PX,
        "field of view of the SCG / vision patch: the side of the square cut around the grasp [px = mm at the table]",
    )
    val_fraction: float = _field(
        0.0, "fraction of the training grasps (scenes, for the GRE) set aside to pick the epoch (0: none)"
    )
    patience: int = _field(0, "early stopping: stop after this many epochs without a lower validation loss (0: off)")
    min_epochs: int = _field(1, "early stopping: train at least this many epochs")
    class_weighting: bool = _field(False, "weight the loss by inverse class frequency of the training set")
    depth_channel: bool = _field(
        False,
        "patch networks (scg, vision): add the height above the table from the depth image as a fourth input "
        "channel (the paper uses RGB only)",
    )
    window_loss_weight: float = _field(
        0.0,
        "patch networks: weight of a loss over the candidates of a dense window (datagen --sampler dense), "
        "added to the per-grasp loss: -log of the softmax mass the network puts on the window's label-1 "
        "candidates, so that a right candidate ranks first (0: off, the paper's training)",
    )
    windows_per_step: int = _field(2, "dense windows in each step's window loss (with --window-loss-weight)")
    mirror_augment: bool = _field(
        False,
        "mirror each training sample at random, left-right and up-down independently (each with probability "
        "0.5): both are symmetries of a parallel gripper under a top-down camera (the authors' training uses "
        "the left-right flip, RandomHorizontalFlip)",
    )
    max_train_samples: int | None = _field(None, "cap on training samples, a seeded random subset (default: all)")
    max_test_samples: int | None = _field(None, "cap on test samples, a seeded random subset (default: all)")
    seed: int = _field(0, "seed of the split, the initialisation and the batch order")
    device: str = _field("cpu", "torch device, e.g. cpu or cuda")
    num_threads: int | None = _field(None, "torch CPU threads while training (default: torch's)")

    def __post_init__(self) -> None:
        kinds.arch(self.arch)
        for name in ("epochs", "batch_size", "input_px", "max_train_samples", "max_test_samples", "num_threads"):
            v = getattr(self, name)
            if v is not None and (not isinstance(v, int) or isinstance(v, bool) or v < 1):
                raise InputError(f"TrainConfig.{name} must be an integer >= 1, got {v!r}")
        check_count("TrainConfig.epochs", self.epochs, 1, MAX_EPOCHS, "the paper trains 165")
        check_count("TrainConfig.patch_px", self.patch_px, 16, 400, "the global image is 400 x 300 px")
        check_count("TrainConfig.patience", self.patience, 0, MAX_EPOCHS)
        check_count("TrainConfig.min_epochs", self.min_epochs, 1, MAX_EPOCHS)
        check_count(
            "TrainConfig.windows_per_step", self.windows_per_step, 1, 64, "each window is 54 more patches a step"
        )
        w = self.window_loss_weight
        if not (isinstance(w, (int, float)) and not isinstance(w, bool) and math.isfinite(w) and 0.0 <= w <= 100.0):
            raise InputError(f"TrainConfig.window_loss_weight must be a number in [0, 100], got {w!r}")
        if not (isinstance(self.val_fraction, (int, float)) and 0.0 <= self.val_fraction < 1.0):
            raise InputError(f"TrainConfig.val_fraction must be in [0, 1), got {self.val_fraction!r}")
        if self.patience and not self.val_fraction:
            raise InputError("TrainConfig.patience needs a validation split: set val_fraction > 0")
        if self.batch_size is not None:
            check_count(
                "TrainConfig.batch_size", self.batch_size, 1, 4096, "a batch of 4096 at 224 px is 2.5 GB of input"
            )
        if self.input_px is not None:
            check_count("TrainConfig.input_px", self.input_px, 1, 1024, "the backbones are made for 224 px")
        if self.num_threads is not None:
            check_count("TrainConfig.num_threads", self.num_threads, 1, 1024)
        if self.input_px is not None and self.input_px < 32:
            raise InputError(f"TrainConfig.input_px must be >= 32 (the backbones downsample 32 x), got {self.input_px}")
        for name in ("lr", "momentum", "weight_decay"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise InputError(f"TrainConfig.{name} must be a finite number >= 0, got {v!r}")
        if self.lr <= 0:
            raise InputError(f"TrainConfig.lr must be > 0, got {self.lr!r}")
        if not (0.0 <= self.test_fraction < 1.0):
            raise InputError(f"TrainConfig.test_fraction must be in [0, 1), got {self.test_fraction!r}")
        if not isinstance(self.seed, int) or self.seed < 0:
            raise InputError(f"TrainConfig.seed must be an integer >= 0, got {self.seed!r}")
        import torch  # here, not at the top: the command line reads this module without torch

        try:
            torch.device(self.device)
        except RuntimeError:
            raise InputError(
                f"TrainConfig.device must be a torch device such as 'cpu' or 'cuda', got {self.device!r}"
            ) from None

    @classmethod
    def quick(cls, **overrides) -> TrainConfig:
        """A preset for two CPU cores: the plain CNN at 32 px (3.6 x faster than 64 px, and as
        accurate on the known split: see docs/design-notes/learning.md), trained to convergence on a
        validation split (15 % of the training grasps; early stopping after 8 epochs without a
        lower validation loss, at least 20 and at most 60 epochs; the best epoch's weights kept),
        a 160 px patch (the whole of a 210 mm object grasped near its middle; see
        docs/design-notes/learning.md) and class weighting."""
        base = dict(
            arch="cnn",
            epochs=60,
            batch_size=64,
            input_px=32,
            lr=0.02,
            val_fraction=0.15,
            patience=8,
            min_epochs=20,
            patch_px=QUICK_PATCH_PX,
            class_weighting=True,
        )
        base.update(overrides)
        return cls(**base)

    def channels(self, kind: str) -> int:
        """Input channels of a ``kind`` network under this config: 4 with the depth channel
        (patch networks only; ``check_kind`` refuses it for the GRE), else 3."""
        return 4 if self.depth_channel and kinds.model_kind(kind).sample == "patch" else 3

    def check_kind(self, kind: str) -> None:
        """InputError when this config cannot train a ``kind`` network."""
        if self.window_loss_weight and kinds.model_kind(kind).sample != "patch":
            raise InputError(
                f"--window-loss-weight applies to the patch networks (scg, vision), not {kind!r}: "
                "the GRE's samples are whole windows"
            )
        if self.depth_channel and kinds.model_kind(kind).sample != "patch":
            raise InputError(
                f"--depth-channel applies to the patch networks (scg, vision), not {kind!r}: "
                "the GRE's windows stay RGB as in the paper"
            )

    def resolved(self, kind: str) -> TrainConfig:
        """This config with ``batch_size`` and ``input_px`` filled in for model kind ``kind``."""
        return dataclasses.replace(
            self,
            batch_size=self.batch_size or kinds.model_kind(kind).paper_batch_size,
            input_px=self.input_px or kinds.arch(self.arch).input_px,
        )
