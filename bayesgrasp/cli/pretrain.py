"""``bayesgrasp pretrain``: self-supervised pretraining of the patch networks' backbone
(bayesgrasp.learning.pretraining): RGB patch -> height map, from the scenes of a VPT file."""

from __future__ import annotations

import argparse

from bayesgrasp.core.errors import InputError

DESCRIPTION = """\
Pretrain the backbone of the SCG and the vision network without labels, on the simulator's own
RGB-D images: from the RGB patch of a random grasp configuration (cut as the SCG cuts its
patches) a network learns the coarse height map of the same square, read from the depth image.
No grasp trial is used. Writes, in --out, model.pt (a pretext checkpoint: it makes no
decisions), config.json (what made it: config, versions, dataset) and results.json (sizes,
the pretext's error against a constant answer).
Start a training from it with: bayesgrasp train --model scg --init-from OUT/model.pt ..."""

EPILOG = """\
The defaults fit the quick preset's SCG (plain CNN, 32 px input, 160 px patch); give the same
--arch, --input-px and --patch-px as the training that starts from it. bayesgrasp eval refuses
--init-from with leave-one-out trainings: the pretraining has seen every object's images.

exit status: 0 done; 2 bad input (missing or malformed data file, a file without depth images,
a value out of range such as --n-patches 0).

examples:
  bayesgrasp pretrain --data vpt.h5 --out runs/pretrain
  bayesgrasp train --data vpt.h5 --model scg --out runs/scg --quick --init-from runs/pretrain/model.pt"""


def options():
    from bayesgrasp.core.options import ConfigOptions
    from bayesgrasp.learning.pretrain_config import PretrainConfig  # torch-free: --help stays fast

    return ConfigOptions(PretrainConfig, dest_prefix="pre")


def configure(p: argparse.ArgumentParser) -> None:
    p.add_argument("--data", required=True, metavar="PATH", help="VPT dataset file (.h5) with depth images")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder (created; files in it are replaced)")
    p.add_argument("--allow-incomplete", action="store_true", help="read a file whose 'complete' flag is false")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    options().add_to(p.add_argument_group("pretraining options (pretraining.PretrainConfig)"))
    p.set_defaults(func=run)


def interrupted(args: argparse.Namespace) -> str:
    return f"nothing was written to {args.out} (a pretraining does not resume); run the command again"


def run(args: argparse.Namespace) -> int:
    from bayesgrasp.core.outputs import check_dir, staged_dir
    from bayesgrasp.learning import pretraining, vpt

    cfg = options().build(args)
    out = check_dir(args.out)
    data = vpt.load_vpt(args.data, allow_incomplete=args.allow_incomplete, with_depth=True)
    if data.depth is None:
        raise InputError(f"--data {args.data} has no depth images (/scenes/depth): pretraining needs them")
    print(f"data: {args.data}: {data.n_scenes} scenes; {cfg.n_patches} patches x {cfg.epochs} epochs")
    with staged_dir(out) as tmp:
        r = pretraining.pretrain(data, cfg, tmp, progress=not args.no_progress)
    print(
        f"height map RMSE: validation {r.validation_rmse_mm:.1f} mm against {r.constant_rmse_mm:.1f} mm for a "
        f"constant answer (train {r.train_rmse_mm:.1f} mm); {r.seconds:.0f} s"
    )
    print(
        f"wrote {out / 'model.pt'}, config.json and results.json; use it with: bayesgrasp train --init-from {out / 'model.pt'}"
    )
    return 0
