"""Training and inference throughput of the three networks, measured in one run (issue 11).

For each architecture family (``--archs``) and network (``--models``: gre, scg, vision), on
the samples a training of that family reads (the known split, by grasp; the GRE's windows by
scene), with the family's training config (cnn: ``TrainConfig.quick()``, the plain CNN at
32 px, batch 64; compact: the same with MobileNetV3-Small at 64 px, the issue's compact
figure; paper: VGG-16 / ResNet-50 at 224 px with the paper's batch sizes):

* cutting: images/s of cutting the training samples out of the scene images once
  (``training.materialise``: the cached uint8 tensors every epoch then reads; at most
  ``--cut-samples`` of them are cut and timed);
* training: images/s of a training step (forward, class-weighted cross-entropy, backward,
  SGD with momentum) at the config's batch size, with 1 torch thread and with ``--threads``;
  for the torchvision families also in channels-last memory format;
* inference: images/s of the evaluation pass (``training.predict``: eval mode, batch 256);
* the epoch they predict for the split: training samples / the best training rate +
  (validation + test samples) / the inference rate, and 20 such epochs (the issue's target
  is 120 s for the compact SCG on the 1500-grasp dataset; the real command is in the README).

Samples come from ``--data`` (a VPT file) or, without it, from synthetic bar scenes
(``vpt.synthetic_bar_data``, 150 scenes x 10 grasps, the quick preset's size). The weights
are random: speed does not depend on their values. Rates are the mean over ``--steps`` timed
steps after ``--warmup`` untimed ones.

    python -m bayesgrasp.benchmarks.train_speed [--data vpt.h5] [--archs cnn,compact]
        [--models gre,scg,vision] [--steps 10] [--threads N] [--out results/benchmarks]

Prints a table and saves ``OUT/train_speed.json``. Rates are meaningful only within one run
(same machine, same load).
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

from bayesgrasp.benchmarks.result_file import write_results
from bayesgrasp.core.errors import InputError, check_count
from bayesgrasp.core.options import Parser, run_guarded
from bayesgrasp.core.outputs import check_dir

ARCHS = ("cnn", "compact", "paper")
MODELS = ("gre", "scg", "vision")
TARGET_EPOCHS = 20
INFER_BATCH = 256  # training.predict's batch


def train_config(arch: str):
    """The training config a family is measured with (module docstring)."""
    from bayesgrasp.learning.training import TrainConfig

    if arch == "cnn":
        return TrainConfig.quick()
    if arch == "compact":
        return TrainConfig.quick(arch="compact", input_px=64)
    return TrainConfig(arch="paper")


def _parse_names(text: str, valid: tuple[str, ...], option: str) -> tuple[str, ...]:
    names = tuple(x.strip() for x in text.split(",") if x.strip())
    bad = [x for x in names if x not in valid]
    if bad or not names:
        raise InputError(f"{option} {text!r}: valid names are {', '.join(valid)} (comma-separated)")
    return names


def _train_rate(model, x, y, weight, batch_size: int, steps: int, warmup: int, threads: int, channels_last: bool):
    """Training images/s of ``model`` on batches cycled from uint8 ``x`` (N, C, n, n)."""
    import torch

    from bayesgrasp.learning.device import torch_threads

    with torch_threads(threads):
        fmt = torch.channels_last if channels_last else torch.contiguous_format
        model = model.to(memory_format=fmt).train()
        opt = torch.optim.SGD(model.parameters(), lr=1e-3, momentum=0.9)
        n = len(y)
        elapsed = 0.0
        for i in range(warmup + steps):
            idx = torch.arange(i * batch_size, (i + 1) * batch_size) % n
            t0 = time.perf_counter()
            xb = x[idx].float().div_(255.0).contiguous(memory_format=fmt)  # as training reads a batch
            loss = torch.nn.functional.cross_entropy(model(xb), y[idx], weight=weight)
            opt.zero_grad()
            loss.backward()
            opt.step()
            if i >= warmup:
                elapsed += time.perf_counter() - t0
        return steps * batch_size / elapsed


def _infer_rate(model, x, steps: int, threads: int) -> float:
    """Images/s of ``training.predict`` on one batch of ``INFER_BATCH`` (``x`` repeated if shorter)."""
    from bayesgrasp.learning.device import torch_threads
    from bayesgrasp.learning.training import predict

    reps = -(-INFER_BATCH // len(x))
    batch = (x.repeat((reps, 1, 1, 1)) if reps > 1 else x)[:INFER_BATCH]
    passes = max(1, steps // 4)
    with torch_threads(threads):
        predict(model, batch)  # warm-up
        t0 = time.perf_counter()
        for _ in range(passes):
            predict(model, batch)
        return passes * len(batch) / (time.perf_counter() - t0)


def _run_name(threads: int, channels_last: bool) -> str:
    return f"{threads} thread{'s' if threads > 1 else ''}{', channels-last' if channels_last else ''}"


def measure(
    data,
    archs: tuple[str, ...],
    models: tuple[str, ...],
    steps: int,
    warmup: int,
    threads: int,
    cut_samples: int,
    progress: bool = True,
) -> list[dict]:
    """One row per (arch, model): the rates of the module docstring and the split's sizes."""
    import torch
    from tqdm.auto import tqdm

    from bayesgrasp.learning import networks, training

    thread_counts = sorted({1, threads})
    rows = []
    jobs = [(a, m) for a in archs for m in models]
    for arch, kind in tqdm(jobs, desc="train speed", disable=not progress):
        cfg = train_config(arch).resolved(kind)
        train_ds, val_ds, test_ds = training.make_splits(data, kind, cfg)
        if len(train_ds) == 0:
            raise InputError(f"the data have no {kind} training samples (arch {arch})")
        t0 = time.perf_counter()
        x, y = training.materialise(train_ds, first=cut_samples)
        cut_rate = len(y) / (time.perf_counter() - t0)
        weight = training.class_weights(y)
        row = {
            "arch": arch,
            "model": kind,
            "backbone": networks.arch(arch).backbones[kind],
            "input_px": cfg.input_px,
            "batch_size": cfg.batch_size,
            "train_samples": len(train_ds),
            "eval_samples": len(val_ds) + len(test_ds),
            "cut_images_per_s": cut_rate,
            "train_images_per_s": {},
        }
        runs = [(t, False) for t in thread_counts]
        if arch != "cnn":  # channels-last is a torchvision-backbone question (oneDNN's kernels)
            runs.append((threads, True))
        for t, channels_last in runs:
            torch.manual_seed(0)
            model, _ = networks.build_network(kind, arch, cfg.input_px, pretrained=False)
            rate = _train_rate(model, x, y, weight, cfg.batch_size, steps, warmup, t, channels_last)
            row["train_images_per_s"][_run_name(t, channels_last)] = rate
        torch.manual_seed(0)
        model, _ = networks.build_network(kind, arch, cfg.input_px, pretrained=False)
        row["infer_images_per_s"] = _infer_rate(model, x, max(4, steps), threads)
        best = max(row["train_images_per_s"], key=row["train_images_per_s"].get)
        row["best_train"] = best
        row["epoch_s"] = (
            len(train_ds) / row["train_images_per_s"][best] + row["eval_samples"] / row["infer_images_per_s"]
        )
        row[f"epochs_{TARGET_EPOCHS}_s"] = TARGET_EPOCHS * row["epoch_s"]
        rows.append(row)
    return rows


def format_lines(rows: list[dict], threads: int) -> list[str]:
    cols = [_run_name(1, False), _run_name(threads, False), _run_name(threads, True)]
    if threads == 1:
        cols = cols[::2]
    head = "".join(f"{'train ' + c:>32}" for c in cols)
    lines = [
        f"{'arch':<8}{'model':<7}{'backbone':<19}{'px':>4}{'batch':>6}{'train n':>8}{'cut':>7}{head}{'infer':>7}"
        f"{'epoch s':>8}{f'{TARGET_EPOCHS} ep s':>8}"
    ]
    for r in rows:
        rates = "".join(
            f"{r['train_images_per_s'][c]:>32.0f}" if c in r["train_images_per_s"] else f"{'-':>32}" for c in cols
        )
        lines.append(
            f"{r['arch']:<8}{r['model']:<7}{r['backbone']:<19}{r['input_px']:>4}{r['batch_size']:>6}"
            f"{r['train_samples']:>8}{r['cut_images_per_s']:>7.0f}{rates}{r['infer_images_per_s']:>7.0f}"
            f"{r['epoch_s']:>8.1f}{r[f'epochs_{TARGET_EPOCHS}_s']:>8.0f}"
        )
    return lines


def main(argv: list[str] | None = None) -> int:
    p = Parser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--data", metavar="PATH", help="VPT dataset file (default: synthetic bar scenes)")
    p.add_argument("--archs", default="cnn,compact", help=f"families, comma-separated ({', '.join(ARCHS)})")
    p.add_argument("--models", default=",".join(MODELS), help=f"networks, comma-separated ({', '.join(MODELS)})")
    p.add_argument("--steps", type=int, default=10, metavar="N", help="timed training steps per measurement")
    p.add_argument("--warmup", type=int, default=2, metavar="N", help="untimed training steps first")
    p.add_argument(
        "--threads", type=int, default=os.cpu_count() or 1, metavar="N", help="torch threads besides 1 (default: CPUs)"
    )
    p.add_argument("--cut-samples", type=int, default=2048, metavar="N", help="training samples cut and timed")
    p.add_argument("--seed", type=int, default=0, metavar="S", help="seed of the synthetic scenes")
    p.add_argument("--out", default="results/benchmarks", help="folder for train_speed.json")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    a = p.parse_args(argv)

    def body() -> int:
        archs = _parse_names(a.archs, ARCHS, "--archs")
        models = _parse_names(a.models, MODELS, "--models")
        check_count("--steps", a.steps, 1, 10_000, "a paper-family step takes seconds on a CPU")
        check_count("--warmup", a.warmup, 0, 1000)
        check_count("--threads", a.threads, 1, 1024)
        check_count("--cut-samples", a.cut_samples, 1, 1_000_000)
        check_count("--seed", a.seed, 0, 2**63 - 1)
        out = check_dir(a.out)  # refused now, not after minutes of measuring
        from bayesgrasp.learning import vpt

        if a.data is not None:
            data = vpt.load_vpt(a.data)
            source = a.data
        else:
            data = vpt.synthetic_bar_data(np.random.default_rng(a.seed), n_scenes=150, grasps_per_scene=10)
            source = f"synthetic bar scenes (150 x 10 grasps, seed {a.seed})"
        rows = measure(data, archs, models, a.steps, a.warmup, a.threads, a.cut_samples, progress=not a.no_progress)
        print(f"data: {source}; {a.steps} timed steps after {a.warmup}; rates in images/s")
        print("\n".join(format_lines(rows, a.threads)))
        write_results(out, "train_speed.json", a, {"data": source, "rows": rows})
        return 0

    return run_guarded("python -m bayesgrasp.benchmarks.train_speed", body)


if __name__ == "__main__":
    raise SystemExit(main())
