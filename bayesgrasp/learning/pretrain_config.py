"""``PretrainConfig``, the settings of one pretraining, in a module without PyTorch: the
command line generates its options from the fields (``bayesgrasp pretrain --help``) without
loading torch. ``bayesgrasp.learning.pretraining`` pretrains with it and re-exports it."""

from __future__ import annotations

import dataclasses
import math

from bayesgrasp.core.errors import InputError, check_count
from bayesgrasp.core.options import option


@dataclasses.dataclass(frozen=True)
class PretrainConfig:
    """Settings of one pretraining; the defaults fit the quick preset's SCG (plain CNN, 32 px, 160 px patch)."""

    arch: str = option(
        "cnn",
        "architecture family of the backbone (the plain CNN: the quick preset's SCG and vision)",
        choices=("cnn",),
    )
    input_px: int = option(32, "network input side [px] (must match the training that starts from it)")
    patch_px: int = option(160, "field of view of the patch [px = mm at the table] (as the SCG's --patch-px)")
    n_patches: int = option(12000, "patches sampled from the scenes (a random grasp configuration each)")
    height_grid: int = option(8, "the pretext target: height map of the patch on this many x this many cells")
    object_fraction: float = option(0.75, "share of patches centred on an object pixel (the rest anywhere)")
    epochs: int = option(12, "passes over the patches")
    batch_size: int = option(64, "batch size")
    lr: float = option(0.02, "SGD learning rate (momentum 0.9)")
    val_fraction: float = option(
        0.1,
        "share of the patches kept out to report the pretext's validation error (patches of the same scenes: a "
        "check that the regression learned, not a held-out-scene figure)",
    )
    augment_180: bool = option(True, "sample from the 180-degree-rotated copy of every scene too (as the training)")
    seed: int = option(0, "seed of the patch sampling, the split, the initialisation and the batch order")
    num_threads: int | None = option(None, "torch CPU threads (default: torch's)")

    def __post_init__(self) -> None:
        if self.arch != "cnn":
            raise InputError(f"PretrainConfig.arch must be 'cnn' (the plain CNN), got {self.arch!r}")
        check_count("PretrainConfig.input_px", self.input_px, 32, 1024)
        if self.input_px % 16:
            raise InputError(
                f"PretrainConfig.input_px must be a multiple of 16 (4 pooling stages), got {self.input_px}"
            )
        check_count("PretrainConfig.patch_px", self.patch_px, 16, 400, "the global image is 400 x 300 px")
        check_count("PretrainConfig.n_patches", self.n_patches, 16, 1_000_000)
        check_count("PretrainConfig.height_grid", self.height_grid, 1, self.input_px, "the input side")
        check_count("PretrainConfig.epochs", self.epochs, 1, 10_000)
        check_count("PretrainConfig.batch_size", self.batch_size, 2, 4096, "batch norm needs 2")
        check_count("PretrainConfig.seed", self.seed, 0, 2**63 - 1)
        if self.num_threads is not None:
            check_count("PretrainConfig.num_threads", self.num_threads, 1, 1024)
        for name, lo, hi in (("object_fraction", 0.0, 1.0), ("val_fraction", 0.0, 0.5)):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and lo <= v <= hi):
                raise InputError(f"PretrainConfig.{name} must be in [{lo}, {hi}], got {v!r}")
        if not (isinstance(self.lr, (int, float)) and math.isfinite(self.lr) and self.lr > 0):
            raise InputError(f"PretrainConfig.lr must be a finite number > 0, got {self.lr!r}")
