"""The binary classifiers f (GRE), g (SCG) and the vision-only baseline, as torchvision backbones.

Two architecture families (``ARCHS``):

- ``"paper"``: VGG-16 for the GRE and ResNet-50 for the SCG and the vision baseline (paper Sec.
  IV.A, IV.B, V.D), 224 px inputs (the ImageNet size), the final layer replaced by 2 outputs.
- ``"compact"`` (default): MobileNetV3-Small for all three at 64 px inputs: 1.5 M parameters,
  about 5 ms per sample for a training step on one CPU core (ResNet-18 is 2.7 x slower, and
  SqueezeNet, without batch norm, trains unreliably from scratch). It gives up the depth and the
  large input (fine texture of the object at 1.5 mm/px instead of 0.43 mm/px for a 96 px patch)
  so that the quick preset trains on two CPU cores in minutes; the paper family is for a GPU.
  Its batch norms use momentum 0.1 instead of torchvision's 0.01 for MobileNetV3 (tuned for
  long ImageNet runs): with a few hundred steps the running statistics would still lag the
  weights and the eval-mode predictions would be poor.

ImageNet weights: a backbone loads them when the torchvision checkpoint file is in
``torch.hub.get_dir()/checkpoints`` (the name torchvision downloads it under) or is given as
``weights_path``; otherwise it is trained from scratch. Nothing is ever downloaded. The source
used is logged and returned, and stored in every checkpoint.

A ``GraspNet`` takes float images (N, C, n, n) in [0, 1], C = 3 (RGB) or 4 (RGB and the height
above the table, ``--depth-channel``), and normalises them itself (ImageNet mean and std for the
colours, ``HEIGHT_MEAN`` / ``HEIGHT_STD`` for the height), so a checkpoint holds everything
inference needs.
"""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np
import torch
import torchvision
from torch import nn

from bayesgrasp.core.errors import InputError
from bayesgrasp.learning.kinds import (  # noqa: F401 - re-exported: the tables live without torch
    ARCHS,
    CHANNELS,
    MODEL_KINDS,
    Arch,
    ModelKind,
    arch,
    model_kind,
)

log = logging.getLogger(__name__)

IMAGENET_MEAN = (0.485, 0.456, 0.406)
IMAGENET_STD = (0.229, 0.224, 0.225)

HEIGHT_MEAN = 0.05
HEIGHT_STD = 0.1
"""Normalisation of the optional fourth input channel, the height above the table in mm / 255
(``patches.network_image``): the library's objects stand 20-110 mm tall (0.08-0.43), the table,
most of a patch, is 0. Chosen so that the channel is of order 1 like the ImageNet-normalised
colours; the first batch norm adapts it further."""


def imagenet_weights_file(backbone: str) -> Path:
    """Where torchvision keeps the ImageNet checkpoint of ``backbone`` (it may be absent)."""
    weights = torchvision.models.get_model_weights(backbone).IMAGENET1K_V1
    return Path(torch.hub.get_dir()) / "checkpoints" / Path(weights.url).name


def _replace_last_linear(model: nn.Module, n_out: int) -> None:
    name = [n for n, m in model.named_modules() if isinstance(m, nn.Linear)][-1]
    parent_name, _, attr = name.rpartition(".")
    parent = model.get_submodule(parent_name) if parent_name else model
    old = getattr(parent, attr)
    setattr(parent, attr, nn.Linear(old.in_features, n_out))


def _widen_first_conv(model: nn.Module, channels: int) -> None:
    """Give ``model``'s first convolution ``channels`` inputs: the first three keep their (ImageNet
    or fresh) filters, the added ones start at zero, so the widened network computes what the
    RGB one did until training uses the new channel."""
    name = next(n for n, m in model.named_modules() if isinstance(m, nn.Conv2d))
    parent_name, _, attr = name.rpartition(".")
    parent = model.get_submodule(parent_name) if parent_name else model
    old: nn.Conv2d = getattr(parent, attr)
    new = nn.Conv2d(
        channels,
        old.out_channels,
        old.kernel_size,
        old.stride,
        old.padding,
        old.dilation,
        old.groups,
        bias=old.bias is not None,
    )
    with torch.no_grad():
        new.weight.zero_()
        new.weight[:, : old.in_channels] = old.weight
        if old.bias is not None:
            new.bias.copy_(old.bias)
    setattr(parent, attr, new)


LOCAL_BACKBONES = ("cnn4", "cnn4s")
"""Backbones defined here rather than taken from torchvision (no ImageNet weights exist for them)."""


class PlainCNN(nn.Module):
    """Four conv-BN-ReLU-max-pool blocks (16, 32, 64, 128 channels), global average pool, dropout
    0.3 and one linear layer. Written here because torchvision has no network this small; it
    exists so that the quick preset trains to convergence on two CPU cores (see ``ARCHS``).
    ``strided``: each block downsamples with a stride-2 convolution instead of the max-pool
    ("cnn4s"): 2.5 x faster to train, and 2-6 points less accurate on the SCG's known split."""

    def __init__(
        self,
        widths: tuple[int, ...] = (16, 32, 64, 128),
        strided: bool = False,
        n_out: int = 1000,
        in_channels: int = 3,
    ) -> None:
        super().__init__()
        layers: list[nn.Module] = []
        c = in_channels
        for w in widths:
            if strided:
                layers += [
                    nn.Conv2d(c, w, 3, stride=2, padding=1, bias=False),
                    nn.BatchNorm2d(w),
                    nn.ReLU(inplace=True),
                ]
            else:
                layers += [nn.Conv2d(c, w, 3, padding=1, bias=False), nn.BatchNorm2d(w), nn.ReLU(inplace=True)]
                layers.append(nn.MaxPool2d(2))
            c = w
        self.features = nn.Sequential(*layers)
        self.pool = nn.AdaptiveAvgPool2d(1)
        self.classifier = nn.Sequential(nn.Flatten(), nn.Dropout(0.3), nn.Linear(c, n_out))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.classifier(self.pool(self.features(x)))


class GraspNet(nn.Module):
    """A 2-output classifier: ``forward`` gives logits, ``predict_proba`` P(label 1) for uint8 images.

    ``patch_px``: for the patch networks (SCG, vision), the side [px] of the square of the global
    image cut around a grasp and scaled to ``input_px`` (``learning.patches``); the policy cuts
    its candidates the same way. ``channels``: 3 (RGB) or 4 (RGB and the height above the table,
    ``patches.network_image``). Both are saved in the checkpoint's metadata.
    """

    def __init__(
        self, backbone: str, kind: str, arch_name: str, input_px: int, patch_px: int | None = None, channels: int = 3
    ) -> None:
        super().__init__()
        from bayesgrasp.learning.patches import PATCH_PX

        if channels not in CHANNELS:
            raise InputError(f"channels must be one of {CHANNELS} (RGB, RGB + height), got {channels!r}")
        self.backbone_name, self.kind, self.arch_name, self.input_px = backbone, kind, arch_name, int(input_px)
        self.patch_px = int(patch_px or PATCH_PX)
        self.channels = int(channels)
        if backbone in LOCAL_BACKBONES:
            self.net = PlainCNN(strided=backbone == "cnn4s", in_channels=channels)
        else:
            self.net = torchvision.models.get_model(backbone, weights=None)
        extra = channels - 3
        mean, std = IMAGENET_MEAN + (HEIGHT_MEAN,) * extra, IMAGENET_STD + (HEIGHT_STD,) * extra
        self.register_buffer("mean", torch.tensor(mean).view(1, channels, 1, 1))
        self.register_buffer("std", torch.tensor(std).view(1, channels, 1, 1))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.net((x - self.mean) / self.std)

    @torch.no_grad()
    def predict_proba(self, images: np.ndarray, batch_size: int = 64) -> np.ndarray:
        """(N,) float64 P(label 1) for (N, n, n, C) uint8 images at the network's input size and channels."""
        images = np.asarray(images)
        shape = (self.input_px, self.input_px, self.channels)
        if images.ndim != 4 or images.shape[1:] != shape or images.dtype != np.uint8:
            raise InputError(
                f"images must be (N, {', '.join(map(str, shape))}) uint8, got {images.shape} {images.dtype}"
            )
        was_training = self.training
        self.eval()
        out = []
        for i in range(0, len(images), batch_size):
            x = torch.from_numpy(np.ascontiguousarray(images[i : i + batch_size].transpose(0, 3, 1, 2)))
            x = x.to(self.mean.device).float().div_(255.0)
            out.append(torch.softmax(self(x), dim=1)[:, 1].double().cpu().numpy())
        self.train(was_training)
        return np.concatenate(out) if out else np.zeros(0)


def build_network(
    kind: str,
    arch_name: str = "compact",
    input_px: int | None = None,
    pretrained: bool = True,
    weights_path: str | Path | None = None,
    patch_px: int | None = None,
    backbone: str | None = None,
    channels: int = 3,
) -> tuple[GraspNet, str]:
    """A fresh ``GraspNet`` for ``kind`` ("gre", "scg", "vision") and the weights source it started from.

    With ``pretrained``, the ImageNet weights are loaded from ``weights_path`` (must exist) or, when
    that is None, from torchvision's cache if the file is there; the source string says which
    ("imagenet:<file>" or "scratch: ..."). Parameter initialisation uses torch's global RNG: seed
    it (``training.train`` does, inside ``torch.random.fork_rng``). ``channels`` 4 adds the height
    channel: the plain CNN takes it in its first convolution; a torchvision backbone's first
    convolution is widened after the ImageNet weights are loaded, the RGB filters kept and the
    height filter started at zero (``_widen_first_conv``).
    """
    model_kind(kind)
    a = arch(arch_name)
    backbone = backbone or a.backbones[kind]  # a checkpoint names its own
    net = GraspNet(backbone, kind, a.name, input_px or a.input_px, patch_px, channels)
    source = "scratch: pretrained=False"
    if pretrained and backbone in LOCAL_BACKBONES:
        if weights_path is not None:
            raise InputError(
                f"weights_path {weights_path}: there are no ImageNet weights for {backbone} (arch {a.name})"
            )
        source = f"scratch: no ImageNet weights exist for {backbone}"
    elif pretrained:
        file = Path(weights_path) if weights_path is not None else imagenet_weights_file(backbone)
        if weights_path is not None and not file.is_file():
            raise InputError(f"weights_path {file} does not exist; give a torchvision {backbone} ImageNet checkpoint")
        if file.is_file():
            state = torch.load(file, map_location="cpu", weights_only=True)
            try:
                net.net.load_state_dict(state)
            except RuntimeError as exc:
                raise InputError(
                    f"{file} is not an ImageNet {backbone} state dict: {str(exc).splitlines()[0]}"
                ) from None
            source = f"imagenet:{file}"
        else:
            source = f"scratch: no ImageNet weights at {file}"
    _replace_last_linear(net.net, 2)
    if channels != 3 and backbone not in LOCAL_BACKBONES:
        _widen_first_conv(net.net, channels)
    if a.bn_momentum is not None:
        for m in net.modules():
            if isinstance(m, nn.modules.batchnorm._BatchNorm):
                m.momentum = a.bn_momentum
    log.info("%s %s (%s, %d px): %s", kind, backbone, a.name, net.input_px, source)
    return net, source
