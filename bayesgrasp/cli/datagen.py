"""``bayesgrasp datagen``: make a VPT dataset (HDF5) of simulated, labelled grasp trials."""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

from bayesgrasp.cli.world_args import add_world_arg, world_name
from bayesgrasp.core.errors import InputError

DESCRIPTION = """\
Make a VPT dataset (docs/dataset_schema.md, schema_version 2): for each scene, place the
object(s) at random on the table, let them settle, take the global 400 x 300 px RGB-D image,
then run K grasp candidates from that same settled state with the shake protocol, in one
batch (mujoco.batch). Each grasp is stored with its 5 x 5 tactile image (raw counts), the
eq. 1 score and class, the simulator's ground truth and its validity (unstable simulations
are kept, marked valid=false). Candidates lie on and around the target object, with angles
mostly across it and partly uniform (docs/design-notes/datagen.md).

Work is split into shards (--scenes-per-shard scenes each), computed by --workers processes
(or Ray actors with --engine ray) and written to OUT.shards/ as they finish; the file OUT
appears, marked complete, only when every shard has been merged. A given --seed gives the
same file whatever the engine and the worker count. The paper's dataset is
--objects known --grasps-per-object 300 (x 2 by the reader's 180 deg augmentation)."""

EPILOG = """\
--objects takes a set (known, novel, primitive) or object names, comma-separated
(`bayesgrasp objects list`); each object is the target of N grasps.

user meshes: --mesh PATH --mass-g M [--scale S] adds the mesh file (OBJ, STL, PLY, GLB) as an
object named after its file (`My Box.stl` -> my_box; a registered name is refused), alone or
with --objects (meshes come after the --objects names). Repeat --mesh for several meshes,
with one --mass-g per --mesh in the same order; --scale (file units to metres, 0.001 for
millimetres; default 1) is given once for every mesh or once per mesh. The file stores each
mesh's path, sha256, mass and scale: --resume refuses a run whose mesh file changed, and
workers (processes, Ray actors) rebuild the object from the mesh bytes sent with the config.

crash safety: a killed run leaves OUT.shards/ (complete shards only; *.tmp are partial
and discarded) and never a file OUT that reads as complete. --resume finishes it with the
same arguments: no grasp lost or repeated, the same file as an uninterrupted run.

exit status: 0 written (or already complete with --resume); 1 the simulation failed (a
scene that never settles, a worker that died); 2 bad input (unknown object, N < 1,
unwritable or existing output without --resume/--overwrite, --resume with other
arguments or a changed mesh, corrupt shard, unreachable Ray address, a missing or bad
mesh file, --mesh without --mass-g).

examples:
  bayesgrasp datagen --objects known --grasps-per-object 300 --out vpt.h5
  bayesgrasp datagen --objects screw,yogurt --grasps-per-object 20 --grasps-per-scene 5 --out small.h5 --workers 2
  bayesgrasp datagen --objects known --grasps-per-object 300 --out vpt.h5 --resume
  bayesgrasp datagen --mesh part.stl --mass-g 120 --scale 0.001 --grasps-per-object 50 --out part.h5
  bayesgrasp datagen --objects known --mesh a.obj --mass-g 80 --mesh b.stl --mass-g 200 --scale 1 --scale 0.001 \\
      --grasps-per-object 100 --out mixed.h5
  bayesgrasp datagen --objects novel --grasps-per-object 50 --out novel.h5 --engine ray --address auto"""


def _options():
    from bayesgrasp.core.options import ConfigOptions
    from bayesgrasp.datagen.config import DatagenConfig, RunOptions

    return ConfigOptions(DatagenConfig), ConfigOptions(RunOptions)


def configure(p: argparse.ArgumentParser) -> None:
    """Add the ``datagen`` options: DatagenConfig's and RunOptions' fields, the user meshes, the output."""
    from bayesgrasp.datagen.config import RunOptions

    data_opts, run_opts = _options()
    p.add_argument(
        "--out", required=True, metavar="PATH", help="output file, *.h5 or *.hdf5 (parent folders are created)"
    )
    data_opts.add_to(p, title="dataset (datagen.config.DatagenConfig)")
    add_world_arg(p)
    p.add_argument(
        "--sampler",
        choices=("text", "authors", "windows", "dense"),
        default=None,
        help="the grasp sampler (default: the world's; datagen/sampling.py): text (ours, along and across the "
        "object), authors (their data collection's), windows (where the policy looks: 70 %% candidates of the "
        "object's GRE windows, jittered, 30 %% the authors'), dense (every one of the 54 candidates of a GRE "
        "window of the object, the window recorded per grasp; --grasps-per-scene and --grasps-per-object "
        "multiples of 54)",
    )
    g = p.add_argument_group("user meshes (datagen.config.MeshSpec; see below)")
    g.add_argument(
        "--mesh",
        action="append",
        default=[],
        metavar="PATH",
        help="a user mesh file (OBJ, STL, PLY, GLB) as an object; repeatable",
    )
    g.add_argument(
        "--mass-g",
        action="append",
        type=float,
        default=[],
        metavar="M",
        help="mass of the --mesh object [g]; one per --mesh, in order",
    )
    g.add_argument(
        "--scale",
        action="append",
        type=float,
        default=[],
        metavar="S",
        help="factor from --mesh file units to metres (0.001 for millimetres; default 1); "
        "once for all meshes or once per --mesh",
    )
    p.add_argument(
        "--randomize",
        action="store_true",
        help="domain randomisation per scene: pad friction, object mass and centre of mass, grip force, strip gain "
        "and noise (ranges: bayesgrasp.sim.randomize), seeded and stored per grasp in /grasps/randomization; off by default",
    )
    run_opts.add_to(p, defaults=RunOptions(workers=_cpu_count()), title="how it runs (datagen.config.RunOptions)")
    mode = p.add_mutually_exclusive_group()
    mode.add_argument("--resume", action="store_true", help="finish a killed run of the same arguments")
    mode.add_argument("--overwrite", action="store_true", help="replace OUT (and any unfinished run of it)")
    p.add_argument("--json", action="store_true", help="print the summary as one JSON object")
    p.set_defaults(func=run)


def interrupted(args: argparse.Namespace) -> str:
    from bayesgrasp.datagen import shards

    sdir = shards.shard_dir(Path(args.out))
    done = sorted(sdir.glob("shard_*.h5")) if sdir.is_dir() else []
    if not done:
        return f"no shard was finished ({sdir} keeps the run's config); run the same command with --resume to go on"
    return f"{len(done)} finished shard(s) kept in {sdir}; run the same command with --resume to finish"


def _cpu_count() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        return os.cpu_count() or 1


def parse_meshes(meshes: list[str], masses: list[float], scales: list[float]) -> list:
    """``MeshSpec``s of the ``--mesh``/``--mass-g``/``--scale`` lists (paired in order); InputError when they do not pair."""
    from bayesgrasp.datagen.config import MeshSpec

    if not meshes:
        if masses:
            raise InputError("--mass-g is the mass of a --mesh object; a registered object has its own mass")
        if scales:
            raise InputError("--scale is the unit factor of a --mesh file; it needs --mesh PATH")
        return []
    if not masses:
        raise InputError("--mesh needs --mass-g M (the object's mass in grams)")
    if len(masses) != len(meshes):
        raise InputError(
            f"--mesh given {len(meshes)} time(s) but --mass-g {len(masses)}; give one --mass-g per --mesh, in order"
        )
    if len(scales) not in (0, 1, len(meshes)):
        raise InputError(
            f"--mesh given {len(meshes)} times but --scale {len(scales)}; give --scale once for all or once per --mesh"
        )
    scales = scales or [1.0]
    if len(scales) == 1:
        scales = scales * len(meshes)
    return [MeshSpec.from_file(p, m, scale=s) for p, m, s in zip(meshes, masses, scales)]


def run(args: argparse.Namespace) -> int:
    from bayesgrasp.core.errors import BayesgraspError
    from bayesgrasp.core.outputs import OutputFolders, check_file, os_error_line
    from bayesgrasp.datagen.config import RunOptions
    from bayesgrasp.datagen.factory import CLASS_NAMES, SUFFIXES, generate
    from bayesgrasp.sim.randomize import RandomizationConfig

    data_opts, run_opts = _options()
    if args.cfg_datagenconfig_objects is None and not args.mesh:
        raise InputError("name the objects with --objects SET|NAME[,NAME...] and/or --mesh PATH --mass-g M")
    meshes = tuple(parse_meshes(args.mesh, args.mass_g, args.scale))
    extra = {} if args.cfg_datagenconfig_objects is not None else {"objects": ()}
    randomize = RandomizationConfig() if args.randomize else None
    from bayesgrasp.datagen.config import DatagenConfig

    world = world_name(args)

    def base(**kw):  # the world's config, then --sampler (inside build: a refusal names the flags)
        import dataclasses

        cfg = DatagenConfig.in_world(world, **kw)
        if args.sampler is None:
            return cfg
        return dataclasses.replace(cfg, sampling=dataclasses.replace(cfg.sampling, scheme=args.sampler))

    cfg = data_opts.build(args, base=base, meshes=meshes, randomize=randomize, **extra)
    opts = run_opts.build(args, base=RunOptions(workers=_cpu_count()))
    with OutputFolders() as folders:
        out = check_file(args.out, "--out", SUFFIXES, folders)
        try:
            s = generate(cfg, out, opts, resume=args.resume, overwrite=args.overwrite)
        except OSError as exc:
            kept = (
                "" if "--resume" in str(exc) else "; the finished shards are kept: run the same command with --resume"
            )
            raise BayesgraspError(f"{os_error_line(exc)}{kept}") from None
    counts = dict(zip(CLASS_NAMES, s.class_counts))
    if args.json:
        print(
            json.dumps(
                {
                    "path": str(s.path),
                    "n_scenes": s.n_scenes,
                    "n_grasps": s.n_grasps,
                    "n_invalid": s.n_invalid,
                    "class_counts": counts,
                    "shards_computed": s.shards_computed,
                    "shards_reused": s.shards_reused,
                    "trials_run": s.trials_run,
                    "wall_s": round(s.wall_s, 3),
                    "trials_per_s": round(s.trials_per_s, 3),
                    "already_complete": s.already_complete,
                }
            )
        )
        return 0
    if s.already_complete:
        print(f"{s.path}: already complete ({s.n_scenes} scenes, {s.n_grasps} grasps); nothing to do")
        return 0
    reused = f", {s.shards_reused} shard(s) reused" if s.shards_reused else ""
    print(f"wrote {s.path}: {s.n_scenes} scenes, {s.n_grasps} grasps ({s.n_invalid} invalid){reused}")
    print("valid grasps per class: " + ", ".join(f"{k} {v}" for k, v in counts.items()))
    print(f"{s.trials_run} trials in {s.wall_s:.1f} s ({s.trials_per_s:.2f} trials/s)", file=sys.stderr)
    return 0
