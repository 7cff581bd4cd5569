"""``bayesgrasp eval``: the classification accuracies of paper Sec. V.B, ours beside the paper's."""

from __future__ import annotations

import argparse
import json
import sys

from bayesgrasp.cli.train import (
    add_data_args,
    add_more_data_arg,
    add_train_config_args,
    check_init_from,
    check_weights,
    estimate_text,
    load_data,
    train_config_from_args,
)
from bayesgrasp.core.errors import InputError

DESCRIPTION = """\
Reproduce the classification accuracies of paper Sec. V.B on a VPT dataset file: one
training on the known-object split (by grasp; by scene for the GRE) gives the train and test
accuracy, then one leave-one-object-out training per held-out object gives its test accuracy
(the network never sees a pixel of that object). Prints a table with the paper's numbers
beside (SCG, score > 0.85: train 92 %, test 86 %; screw 66, yogurt 82, tennis_container 85,
flashlight 77, metal_bar 83 %; the paper gives none for the GRE or the vision baseline).

Every run is saved as by 'bayesgrasp train': --out/known/ and --out/holdout_<object>/ (model.pt,
config.json, results.json, history.csv, history.png); the table's numbers go to --out/report.json."""

EPILOG = """\
--json prints report.json's content instead of the table: model_kind, train_accuracy,
test_accuracy, n_train, n_test, paper_train, paper_test, holdout (list of {object_name,
test_accuracy, n_train, n_test, paper}), holdout_mean, paper_holdout_mean, config,
weights_source. Accuracies are fractions in [0, 1]; null for an empty test set.

exit status: 0 evaluated; 2 bad input (missing or malformed data file, unknown --model, --arch
or --holdout object, a value out of range such as --epochs 0).

examples:
  bayesgrasp eval --data vpt.h5 --out runs/eval --quick
  bayesgrasp eval --data vpt.h5 --out runs/eval --quick --holdout screw metal_bar
  bayesgrasp eval --data vpt.h5 --out runs/eval_paper --arch paper --device cuda"""


def configure(p: argparse.ArgumentParser) -> None:
    """Add the ``eval`` options to its parser."""
    add_data_args(p, model_default="scg")
    add_more_data_arg(p)
    h = p.add_mutually_exclusive_group()
    h.add_argument(
        "--holdout",
        metavar="OBJECT",
        nargs="+",
        default=None,
        help="objects to hold out one at a time (default: every object of the dataset)",
    )
    h.add_argument("--known-only", action="store_true", help="only the known-object split, no leave-one-out")
    p.add_argument("--json", action="store_true", help="print the report as JSON (keys below)")
    p.add_argument("--no-progress", action="store_true", help="no progress bars")
    add_train_config_args(p)
    p.set_defaults(func=run)


def interrupted(args: argparse.Namespace) -> str:
    return f"nothing was written to {args.out} (the trainings do not resume); run the command again"


def run(args: argparse.Namespace) -> int:
    from bayesgrasp.core.outputs import check_dir, staged_dir
    from bayesgrasp.learning import training

    cfg = train_config_from_args(args)
    cfg.check_kind(args.model)
    check_weights(cfg, args.model)
    check_init_from(cfg, args.model)
    if cfg.init_from is not None and not args.known_only:
        raise InputError(
            f"--init-from {cfg.init_from} with leave-one-out trainings: the checkpoint was trained on every object, "
            "so it would show each held-out object to its network; add --known-only"
        )
    out = check_dir(args.out)
    data = load_data(args, cfg)
    if args.holdout:
        dup = next((n for i, n in enumerate(args.holdout) if n in args.holdout[:i]), None)
        if dup is not None:
            raise InputError(f"--holdout names {dup!r} twice; give each object once")
    holdout = () if args.known_only else (tuple(args.holdout) if args.holdout else None)
    for name in holdout or ():
        if name not in data.objects():
            raise InputError(
                f"--holdout {name!r} is not an object of {args.data}; valid: {', '.join(data.objects()) or '(none)'}"
            )
    n_runs = 1 + len(data.objects() if holdout is None else holdout)
    print(f"estimate: {estimate_text(data, args.model, cfg, n_runs)}", file=sys.stderr, flush=True)
    with staged_dir(out) as tmp:
        report = training.evaluate(data, args.model, cfg, tmp, holdout_objects=holdout, progress=not args.no_progress)
        doc = json.loads((tmp / "report.json").read_text())
    if args.json:
        print(json.dumps(doc))
    else:
        print(f"data: {' + '.join([args.data, *args.add_data])}: {data.n_scenes} scenes, {data.n_grasps} valid grasps")
        print(f"config: arch {cfg.arch}, {cfg.epochs} epochs, seed {cfg.seed}; weights: {doc['weights_source']}")
        print(report.format_table())
        print(f"wrote {out / 'report.json'}")
    return 0
