"""``bayesgrasp train``: fit the GRE, SCG or vision-baseline classifier on a VPT file (bayesgrasp.learning.training).

The training options are generated from ``training.TrainConfig``'s fields (name, type, help),
so the config stays the one place that defines them; ``bayesgrasp eval`` shares them.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from bayesgrasp.core.errors import InputError

DESCRIPTION = """\
Train one classifier of the Bayesian Grasp policy (paper Sec. IV) on a VPT dataset file
(docs/dataset_schema.md) and write, in --out: model.pt (weights + config), config.json
(what made it: config, network, label rule, seed, which weights it started from, versions,
dataset), results.json (what it gave: split sizes, epochs, final accuracy, balanced accuracy
and AUC on train, validation and test), history.csv and history.png (per-epoch loss and
accuracy, train and test).

  gre     grasp region estimation: 100 x 100 px windows, 1 if a grasp with score > 0 lies
          in the window's central region (paper: VGG-16, batch 20)
  scg     stable configuration generation: one patch per grasp, 1 if score > 0.85
          (paper: ResNet-50, batch 25)
  vision  the vision-only baseline of Sec. V.D: same patches, 1 if score > 0.5

Without --holdout the known-object split is used (by grasp; by scene for the GRE); with
--holdout OBJECT every sample showing that object is the test set and none is trained on.
Defaults are the paper's (165 epochs, SGD lr 0.01); --quick is the two-CPU-core preset."""

EPILOG = """\
ImageNet weights are used when present (torchvision's cache, torch.hub.get_dir()/checkpoints,
or --weights PATH), otherwise the network is trained from scratch; nothing is downloaded.
The line 'weights:' of the output and config.json's weights_source say which.

exit status: 0 trained; 2 bad input (missing or malformed data file, unknown --model, --arch
or --holdout object, a value out of range such as --epochs 0, a missing --weights file).

examples:
  bayesgrasp train --data vpt.h5 --model scg --out runs/scg --quick
  bayesgrasp train --data vpt.h5 --model gre --out runs/gre --arch paper --device cuda
  bayesgrasp train --data vpt.h5 --model scg --out runs/scg_no_screw --holdout screw"""

QUICK_HELP = (
    "the quick preset (TrainConfig.quick: the plain CNN at 32 px, a 160 px patch, class weighting, early "
    "stopping on a 15 %% validation split after 20-60 epochs); other options override it"
)

CPU_S_PER_SAMPLE_EPOCH = {
    "cnn4": 0.0015,
    "cnn4s": 0.0006,
    "mobilenet_v3_small": 0.0025,
    "resnet50": 0.31,
    "vgg16": 0.77,
}
"""Wall seconds per training sample and epoch on 2 CPU cores at the backbone's arch input size
(``networks.ARCHS``: 64 px for the plain CNNs and MobileNetV3-Small, 224 px for ResNet-50 and
VGG-16), the validation and test passes included; scaled with the square of ``--input-px``.
Measured on the 2-core development machine on 2026-12-17 with torch 2.14: the SCG on the
1500-grasp quick dataset (2024 training patches), 20 epochs, cnn4 3.81 s an epoch at 64 px
(1.07 s at 32 px), MobileNetV3-Small 5.53 s; ResNet-50 (batch 25) and VGG-16 (batch 20) at
224 px 0.31 and 0.77 s a sample for a training step; cnn4s, the strided variant, 2.5 x faster
than cnn4. Only for the estimate printed before training."""


def train_options():
    """The ``TrainConfig`` options (generated from its fields by ``bayesgrasp.core.options``)."""
    from bayesgrasp.core.options import ConfigOptions
    from bayesgrasp.learning.train_config import TrainConfig  # torch-free: --help stays fast

    return ConfigOptions(TrainConfig, dest_prefix="cfg")


def add_train_config_args(p: argparse.ArgumentParser) -> None:
    """Add ``--quick`` and one option per ``TrainConfig`` field."""
    g = p.add_argument_group("training options (training.TrainConfig)")
    g.add_argument("--quick", action="store_true", help=QUICK_HELP)
    train_options().add_to(g)


def train_config_from_args(args: argparse.Namespace):
    """The ``TrainConfig`` the options ask for, checked against this machine: the device must
    be one torch sees, the --weights file a readable state dict of the backbone."""
    from bayesgrasp.learning.device import check_device
    from bayesgrasp.learning.training import TrainConfig

    cfg = train_options().build(args, base=TrainConfig.quick if args.quick else None)
    check_device(cfg.device)
    return cfg


def check_weights(cfg, kind: str) -> None:
    """InputError unless ``cfg.weights_path`` (when given) is a state dict of ``kind``'s backbone."""
    if cfg.weights_path is None or not cfg.pretrained:
        return
    import torch

    from bayesgrasp.learning import networks

    path = Path(cfg.weights_path)
    if not path.is_file():
        raise InputError(f"--weights {path} does not exist; give a torchvision ImageNet state dict of the backbone")
    try:
        state = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as exc:  # torch raises several types for a file that is not a checkpoint
        raise InputError(
            f"--weights {path}: not a readable torch state dict ({str(exc).splitlines()[0][:120]})"
        ) from None
    if not isinstance(state, dict) or not all(isinstance(v, torch.Tensor) for v in state.values()):
        raise InputError(f"--weights {path}: not a state dict (a map of parameter names to tensors)")
    backbone = networks.arch(cfg.arch).backbones[kind]
    try:
        networks.build_network(kind, cfg.arch, cfg.input_px, pretrained=True, weights_path=path)
    except InputError as exc:
        raise InputError(
            f"--weights {path}: not an ImageNet {backbone} state dict ({str(exc).rsplit(': ', 1)[-1]})"
        ) from None


def check_init_from(cfg, kind: str) -> None:
    """InputError unless ``cfg.init_from`` (when given) is a bayesgrasp checkpoint whose tensors fit
    a ``kind`` network of ``cfg`` (``training.init_from_state``) and, for a pretraining checkpoint,
    whose input size and patch field of view are the training's; checked before any output."""
    if cfg.init_from is None:
        return
    from bayesgrasp.learning import networks, training

    try:
        ckpt = training.read_checkpoint(cfg.init_from)
        state = ckpt["state_dict"]
        if ckpt.get("model_kind") == "pretext":  # it learned patches of one size and field of view
            r = cfg.resolved(kind)
            for name, theirs, ours in (
                ("input_px", ckpt.get("input_px"), r.input_px),
                ("patch_px", ckpt.get("patch_px"), r.patch_px),
            ):
                if theirs != ours:
                    flag = "--" + name.replace("_", "-")
                    raise InputError(
                        f"{cfg.init_from} was pretrained on {name} {theirs}, this training uses {ours}: "
                        f"give {flag} {theirs}, or pretrain with {flag} {ours}"
                    )
        model, _ = networks.build_network(
            kind, cfg.arch, cfg.input_px, pretrained=False, patch_px=cfg.patch_px, channels=cfg.channels(kind)
        )
        training.init_from_state(model, state, cfg.init_from)
    except InputError as exc:
        raise InputError(f"--init-from: {exc}") from None


def estimate_text(data, kind: str, cfg, n_trainings: int = 1) -> str:
    """'about X min' for ``n_trainings`` trainings of ``cfg`` on ``data`` (an estimate)."""
    from bayesgrasp.learning import kinds
    from bayesgrasp.learning.train_config import TrainConfig
    from bayesgrasp.learning.windows import window_origins

    r = cfg.resolved(kind)
    per_copy = (
        data.n_scenes * len(window_origins(*data.image_size))
        if kinds.model_kind(kind).sample == "window"
        else data.n_grasps
    )
    n = per_copy * (2 if r.augment_180 else 1)
    n_train = int(n * (1 - r.test_fraction))
    if r.max_train_samples is not None:
        n_train = min(n_train, r.max_train_samples)
    n_test = n - n_train if r.max_test_samples is None else min(n - n_train, r.max_test_samples)
    a = kinds.arch(r.arch)
    per_sample_s = CPU_S_PER_SAMPLE_EPOCH[a.backbones[kind]] * (r.input_px / a.input_px) ** 2
    # the window loss passes windows_per_step x 54 more patches through the network each step
    from bayesgrasp.core.window_geometry import CANDIDATES_PER_WINDOW

    steps = math.ceil(n_train / r.batch_size) if r.window_loss_weight else 0
    extra = steps * r.windows_per_step * CANDIDATES_PER_WINDOW
    s = per_sample_s * r.epochs * (n_train + extra + 0.3 * n_test) * n_trainings
    where = "on CPU (2 cores)" if r.device == "cpu" else f"on CPU; {r.device} is faster"
    runs = f"{n_trainings} trainings x " if n_trainings > 1 else ""
    when = f"about {s / 3600:.1f} h" if s >= 5400 else f"about {max(1, round(s / 60))} min"
    quick = ""
    if s >= 600 and r.arch != "cnn":  # what --quick (the plain CNN at its input size) would take instead
        q = kinds.arch("cnn")
        quick_px = TrainConfig.quick().input_px
        quick_s = CPU_S_PER_SAMPLE_EPOCH[q.backbones[kind]] * (quick_px / q.input_px) ** 2
        quick = f"; --quick trains the plain CNN at {quick_px} px, about {per_sample_s / quick_s:.0f} x faster"
    return f"{runs}{r.epochs} epochs x {n_train} training samples: {when} {where}{quick}"


def add_data_args(p: argparse.ArgumentParser, model_default: str | None) -> None:
    from bayesgrasp.learning import kinds  # not networks: --help without loading torch

    p.add_argument("--data", required=True, metavar="PATH", help="VPT dataset file (.h5, docs/dataset_schema.md)")
    p.add_argument(
        "--model",
        required=model_default is None,
        default=model_default,
        choices=tuple(kinds.MODEL_KINDS),
        help="which classifier",
    )
    p.add_argument("--out", required=True, metavar="DIR", help="output folder (created; files in it are replaced)")
    p.add_argument("--allow-incomplete", action="store_true", help="read a file whose 'complete' flag is false")


def load_data(args: argparse.Namespace, cfg):
    """The VPT file of ``--data``, with the depth images when ``cfg`` trains on the depth channel
    (InputError when the file has none)."""
    from bayesgrasp.learning import vpt

    files = [args.data, *getattr(args, "add_data", [])]
    data = None
    for path in files:
        part = vpt.load_vpt(path, allow_incomplete=args.allow_incomplete, with_depth=cfg.depth_channel)
        if cfg.depth_channel and part.depth is None:
            raise InputError(f"--depth-channel: {path} has no depth images (/scenes/depth)")
        data = part if data is None else data.concatenate(part)
    return data


def add_more_data_arg(p: argparse.ArgumentParser) -> None:
    """``--add-data``: more VPT files trained on with ``--data`` (``VPTData.concatenate``)."""
    p.add_argument(
        "--add-data",
        action="append",
        default=[],
        metavar="PATH",
        help="train on this VPT file's grasps too, after --data's (the same world; e.g. a dense-windows "
        "dataset beside the paper's); repeatable",
    )


def configure(p: argparse.ArgumentParser) -> None:
    """Add the ``train`` options to its parser."""
    add_data_args(p, model_default=None)
    add_more_data_arg(p)
    p.add_argument(
        "--holdout",
        metavar="OBJECT",
        default=None,
        help="leave this object out of training and test on it (default: known-object split)",
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    add_train_config_args(p)
    p.set_defaults(func=run)


def interrupted(args: argparse.Namespace) -> str:
    return f"nothing was written to {args.out} (a training does not resume); run the command again"


def run(args: argparse.Namespace) -> int:
    from bayesgrasp.core.outputs import check_dir, staged_dir
    from bayesgrasp.learning import training

    cfg = train_config_from_args(args)
    cfg.check_kind(args.model)
    check_weights(cfg, args.model)
    check_init_from(cfg, args.model)
    if cfg.init_from is not None and args.holdout is not None:
        raise InputError(
            f"--init-from {cfg.init_from} with --holdout {args.holdout}: the checkpoint saw every object's images, "
            "so it would show the held-out object to the network; train the held-out split from scratch"
        )
    out = check_dir(args.out)
    data = load_data(args, cfg)
    if args.holdout is not None and args.holdout not in data.objects():
        raise InputError(
            f"--holdout {args.holdout!r} is not an object of {args.data}; valid: {', '.join(data.objects()) or '(none)'}"
        )
    print(
        f"data: {' + '.join([args.data, *args.add_data])}: {data.n_scenes} scenes, {data.n_grasps} valid grasps, "
        f"objects: {', '.join(data.objects())}"
    )
    print(f"estimate: {estimate_text(data, args.model, cfg)}", file=sys.stderr, flush=True)
    with staged_dir(out) as tmp:
        r = training.train(data, args.model, cfg, tmp, holdout_object=args.holdout, progress=not args.no_progress)
    print_result(r, cfg, out)
    return 0


def print_result(r, cfg, out: Path) -> None:
    from bayesgrasp.core.formatting import pct

    sec = sum(h.seconds for h in r.history) / max(1, len(r.history))
    print(f"{r.model.kind}: {r.model.backbone_name} ({cfg.arch}, {r.model.input_px} px), weights: {r.weights_source}")
    print(f"split {_split(r)}: {r.n_train} train / {r.n_test} test samples; {len(r.history)} epochs, {sec:.2f} s/epoch")
    print(f"accuracy: train {pct(r.train_accuracy, 1, suffix=' %')}, test {pct(r.test_accuracy, 1, suffix=' %')}")
    print(f"wrote {out / r.checkpoint.name}, config.json, results.json, history.csv, history.png in {out}")


def _split(r) -> str:
    from bayesgrasp.learning.training import split_name

    return split_name(r.model.kind, r.holdout_object)
