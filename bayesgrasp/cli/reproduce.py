"""``bayesgrasp reproduce --preset quick|paper``: every experiment of the paper, one results folder."""

from __future__ import annotations

import argparse
from pathlib import Path

from bayesgrasp.cli.world_args import add_world_arg

DESCRIPTION = """\
Run the paper's experiments end to end and write a results folder with report.md, which
embeds the plots and sets every number beside the paper's: generate the VPT dataset (known
objects), train and evaluate the SCG (known split and leave-one-object-out), the vision-only
baseline and the GRE, run the metric-consistency benchmark (our metric vs Hogan's, and vs the
simulator's truth) and Table I in simulation with both policies and three references.

Presets (the README gives the measured time of each):
  quick  the paper's data size (300 grasps per known object), the plain CNN trained to
         convergence (early stopping on a validation split, 20-60 epochs), Table I with 30
         targeted attempts per object and policy and a paired test of Bayesian Grasp
         against the vision baseline: sized for 15 minutes on 2 CPU cores at 2 ms
         steps; the paper world's 1 ms steps take it to 18 minutes (README)
  tiny   a smoke test of every stage and output (6 grasps per object, 1 epoch, 1 attempt)
  paper  the paper's sizes (300 grasps per object, VGG-16/ResNet-50, 165 epochs, 50
         attempts per object); it needs a GPU for the training to finish in a day
Stages already done with the same inputs and the same code are reused; --force reruns them."""

EPILOG = """\
results folder (--out, default results/<preset>):
  report.md                 the report (open it in any Markdown viewer)
  dataset/                  vpt.h5, info.json, plots/
  eval_scg/, eval_vision/, eval_gre/   accuracies (report.json), checkpoints, training curves
  models/                   gre/, scg/, vision/ checkpoints used by Table I
  metric/                   metric-consistency scatter plot, confusion matrix, Spearman rho
  table1/                   table1.md/.csv/.png, the paired tests (table1_paired.json),
                            every attempt, config
  <stage>/stage.json        the key that decides reuse: parameters, upstream keys, package
                            version and a digest of the code the stage runs

exit status: 0 done; 1 a stage failed (the message names it); 2 bad input.

examples:
  bayesgrasp reproduce --preset quick
  bayesgrasp reproduce --preset paper --out results/paper --seed 1"""


def configure(p: argparse.ArgumentParser) -> None:
    """Add the ``reproduce`` options to its parser."""
    from bayesgrasp.benchmarks.reproduce import PRESETS

    p.add_argument("--preset", default="quick", choices=tuple(PRESETS), help="the sizes of every stage (see above)")
    p.add_argument(
        "--out", default=None, metavar="DIR", help="results folder, created with its parents (default: results/PRESET)"
    )
    p.add_argument("--seed", type=int, default=0, metavar="S", help="master seed, >= 0")
    p.add_argument("--force", action="store_true", help="rerun every stage, even when its inputs are unchanged")
    preset_worlds = sorted({x.world for x in PRESETS.values()})
    add_world_arg(p, shown=f"the preset's: {', '.join(preset_worlds)}")
    p.set_defaults(func=run)


def out_dir(args: argparse.Namespace) -> Path:
    return Path(args.out) if args.out else Path("results") / args.preset


def interrupted(args: argparse.Namespace) -> str:
    return (
        f"the finished stages are kept in {out_dir(args)}; run the same command again to go on "
        "(they are reused, the interrupted one reruns)"
    )


def run(args: argparse.Namespace) -> int:
    from bayesgrasp.benchmarks.reproduce import Pipeline, preset
    from bayesgrasp.core.errors import check_count
    from bayesgrasp.core.outputs import OutputFolders, check_dir

    p = preset(args.preset)
    if args.world is not None:  # the dataset's, the networks' and Table I's world
        import dataclasses

        p = dataclasses.replace(p, world=args.world)
    check_count("--seed", args.seed, 0, 2**63 - 1)
    import bayesgrasp.learning  # noqa: F401 - every preset trains: without the learn extra, say so before any work

    with OutputFolders() as folders:
        out = check_dir(out_dir(args), "--out", folders)
        Pipeline(out, p, args.seed, args.force).run()
    return 0
