"""Checkpoints of the trained classifiers and the JSON summaries written beside them.

``model.pt`` (``save_checkpoint``): ``{"state_dict", "config", "model_kind", "arch", "backbone",
"input_px", "patch_px", "channels", "label_rule", "threshold", "seed", "weights_source",
"holdout_object", "world", "format"}`` (``channels`` 4: the depth channel,
``TrainConfig.depth_channel``; a checkpoint without the key is RGB). ``read_checkpoint`` reads it
back with ``torch.load(weights_only=True)``, ``load_checkpoint`` rebuilds the network,
``init_from_state`` starts another network from its tensors.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import torch

from bayesgrasp.core.errors import InputError
from bayesgrasp.learning import networks

CHECKPOINT_FORMAT = 1


def save_checkpoint(path: str | Path, meta: dict, model: torch.nn.Module) -> Path:
    """Write ``meta`` (the keys above but ``state_dict``) and ``model``'s weights (on the CPU) to ``path``."""
    path = Path(path)
    torch.save({**meta, "state_dict": {k: v.cpu() for k, v in model.state_dict().items()}}, path)
    return path


def json_default(o):
    """``json.dumps``'s ``default`` for the summaries: NumPy floats as floats, anything else as text."""
    return float(o) if isinstance(o, np.floating) else str(o)


def no_nan(o):
    """``o`` with NaN and infinite floats (accuracy of an empty test set, a diverged loss) replaced by None,
    for strict JSON."""
    if isinstance(o, dict):
        return {k: no_nan(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [no_nan(v) for v in o]
    if isinstance(o, (float, np.floating)) and not math.isfinite(o):
        return None
    return o


def summary_json(doc: dict) -> str:
    """``doc`` as strict JSON text (NaN as null, ``json_default``), indented, with a final newline."""
    return json.dumps(no_nan(doc), indent=2, default=json_default) + "\n"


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


def models_world(models: str | Path) -> str | None:
    """The world the checkpoints of ``models`` (gre/, scg/, vision/) were trained in (``text`` for
    checkpoints older than issue 21; None when there is none); InputError when they disagree."""
    worlds = {}
    for kind in ("gre", "scg", "vision"):
        path = Path(models) / kind / "model.pt"
        if path.is_file():
            worlds[kind] = str(read_checkpoint(path).get("world", "text"))
    if len(set(worlds.values())) > 1:
        raise InputError(
            f"--models {models}: the networks were trained in different worlds "
            f"({', '.join(f'{k} {w}' for k, w in worlds.items())}); train them on one world's dataset"
        )
    return next(iter(worlds.values()), None)


def in_models_world(cfg, models: str | Path | None, given_world: str | None, prog: str, log=None):
    """``cfg`` (a frozen config with a ``world`` field) in the world the networks of ``models``
    were trained in, unless ``given_world`` (the user's ``--world``) says otherwise: a run with
    trained networks is simulated where they learned (issue 21). One line on ``log`` (default:
    stderr) says which world and why."""
    import dataclasses
    import sys

    say = log or (lambda line: print(line, file=sys.stderr))
    trained = models_world(models) if models else None
    if trained is None:
        return cfg
    if given_world is None:
        say(f"{prog}: world {trained} (the networks were trained in it)")
        return dataclasses.replace(cfg, world=trained)
    if given_world != trained:
        say(f"{prog}: world {given_world} as asked; the networks were trained in {trained}")
    return cfg
