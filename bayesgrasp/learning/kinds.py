"""What the three classifiers are and the architecture families they come in: plain data,
no PyTorch, so that the command line can list and check them without loading torch
(``bayesgrasp train --help`` in a fraction of a second instead of 4 s).

``bayesgrasp.learning.networks`` builds the networks and re-exports everything here.
"""

from __future__ import annotations

import dataclasses

from bayesgrasp.core.constants import FALLING_MAX_SCORE, GRASPABLE_MIN_SCORE, STABLE_MIN_SCORE
from bayesgrasp.core.errors import UnknownNameError

GRE_THRESHOLD = GRASPABLE_MIN_SCORE
"""GRE label: a window is positive when it holds a grasp with score > 0 (paper Sec. IV.A)."""

SCG_THRESHOLD = STABLE_MIN_SCORE
"""SCG label: 1 when score > 0.85 (paper Sec. IV.B), the 'stable' class."""

VISION_THRESHOLD = FALLING_MAX_SCORE
"""Vision-baseline label: 1 when score > 0.5 (paper Sec. V.D): vision sees drops, not slip."""

CHANNELS = (3, 4)
"""Input channels a network may take: RGB, or RGB and the height above the table (``--depth-channel``)."""


@dataclasses.dataclass(frozen=True)
class ModelKind:
    """One of the three classifiers: what it sees, its label rule and the paper's batch size."""

    name: str
    sample: str
    """"window" (GRE windows, ``vpt.WindowDataset``) or "patch" (one grasp patch, ``vpt.PatchDataset``)."""
    threshold: float
    """Label 1 when the score is > threshold (for windows: some grasp in the central region)."""
    paper_batch_size: int
    label_rule: str


MODEL_KINDS: dict[str, ModelKind] = {
    "gre": ModelKind(
        "gre",
        "window",
        GRE_THRESHOLD,
        20,
        "window: 1 if a grasp with score > 0 lies in its central region, 0 if no object pixel or "
        "only score-0 grasps there, excluded otherwise",
    ),
    "scg": ModelKind("scg", "patch", SCG_THRESHOLD, 25, "grasp patch: 1 if score > 0.85 else 0"),
    "vision": ModelKind("vision", "patch", VISION_THRESHOLD, 25, "grasp patch: 1 if score > 0.5 else 0"),
}


@dataclasses.dataclass(frozen=True)
class Arch:
    """An architecture family: a torchvision backbone per model kind and the input side [px]."""

    name: str
    input_px: int
    backbones: dict[str, str]
    bn_momentum: float | None = None
    """Batch-norm running-statistics momentum to set (None: the backbone's own)."""


ARCHS: dict[str, Arch] = {
    "paper": Arch("paper", 224, {"gre": "vgg16", "scg": "resnet50", "vision": "resnet50"}),
    # A plain 4-block CNN (``PlainCNN``): about 0.1 M parameters, no ImageNet weights; what the
    # quick preset trains, at 32 px. Measured on this machine's 2 CPU cores (2026-12-17, torch
    # 2.14, the SCG on the 1500-grasp quick dataset): 3.8 s an epoch at 64 px, 1.1 s at 32 px,
    # against 5.5 s for MobileNetV3-Small at 64 px (an earlier round measured 25 x per sample
    # at 64 px; on this build the gap is 1.45 x at 64 px and 5 x for the quick preset's 32 px).
    # The GRE, whose windows are the largest training set and the easiest task (97 % on the
    # known split), uses the strided variant, 2.5 x faster.
    "cnn": Arch("cnn", 64, {"gre": "cnn4s", "scg": "cnn4", "vision": "cnn4"}),
    "compact": Arch(
        "compact",
        64,
        {"gre": "mobilenet_v3_small", "scg": "mobilenet_v3_small", "vision": "mobilenet_v3_small"},
        bn_momentum=0.1,
    ),
}


def model_kind(name: str) -> ModelKind:
    if name not in MODEL_KINDS:
        raise UnknownNameError(f"unknown model kind {name!r}; valid: {', '.join(MODEL_KINDS)}")
    return MODEL_KINDS[name]


def arch(name: str) -> Arch:
    if name not in ARCHS:
        raise UnknownNameError(f"unknown arch {name!r}; valid: {', '.join(ARCHS)}")
    return ARCHS[name]
