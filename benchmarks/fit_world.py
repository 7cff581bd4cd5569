"""Identify what the authors' code leaves open in a world: a coarse-to-fine search of the grip force
and the pads' friction against the published training labels of the five known objects (issue 21).

The authors' code closes the gripper through digital outputs (no force given) and says nothing of
the pads, so a world built from their protocol still has two free quantities: the grip force per
pad (``GripperConfig.grip_force_n``, inside the Robotiq 2F-85's 20-235 N) and the pads' sliding
friction (``GripperConfig.pad_friction_scale`` times each material's rubber-on-surface figure of
``sim/objects/materials.py``; bounds 0.6-1.4, the spread of published rubber-on-metal, -plastic and
-paperboard coefficients around the figures used). One parameter set for every object.

The objective is the mean absolute difference, in points, between a dataset's P(stable | held) and
P(held | closed) and the published training labels' (``benchmarks.published_vpt``), over the five
known objects (10 numbers). Each evaluation is a real dataset (``--grasps-per-object`` per known
object, the world's sampler, a seed of its own domain: the fit never sees Table I scenes); the coarse
grid is the product of ``--grip-force-n`` and ``--pad-friction-scale``, then ``--refine`` rounds
try the midpoints around the best point so far. Every evaluation is kept in the output JSON, with
its wall time, so the search is a measurement that can be read back.

    python -m bayesgrasp.benchmarks.fit_world --world paper --grasps-per-object 40 --out results/fit
"""

from __future__ import annotations

import argparse
import dataclasses
import itertools
import json
import sys
import tempfile
import time
from pathlib import Path

from bayesgrasp.core.errors import InputError

FIT_SEED_DOMAIN = 7_000_000
"""Datasets of the fit use seeds ``FIT_SEED_DOMAIN + seed``: a domain of their own, disjoint from
the datasets of ``reproduce`` (seed 0 ...) and from Table I's scene seeds."""

GRIP_BOUNDS_N = (20.0, 235.0)
FRICTION_BOUNDS = (0.6, 1.4)


def _floats(text: str, flag: str) -> tuple[float, ...]:
    try:
        values = tuple(float(x) for x in text.split(","))
    except ValueError:
        raise InputError(f"{flag} takes comma-separated numbers, got {text!r}") from None
    if not values:
        raise InputError(f"{flag} needs at least one value")
    return values


def evaluate(world: str, grip_n: float, friction: float, grasps_per_object: int, seed: int, workers: int) -> dict:
    """One evaluation: a known-object dataset in ``world`` with the grip force and pad friction
    given; its comparison with the published training labels."""
    from bayesgrasp.benchmarks.published_vpt import compare, load_reference
    from bayesgrasp.datagen.config import DatagenConfig, RunOptions, parse_objects
    from bayesgrasp.datagen.factory import generate
    from bayesgrasp.datagen.info import dataset_info

    cfg = DatagenConfig.in_world(world, objects=parse_objects("known"), grasps_per_object=grasps_per_object, seed=seed)
    gripper = dataclasses.replace(cfg.cell.gripper, grip_force_n=grip_n, pad_friction_scale=friction)
    cfg = dataclasses.replace(cfg, cell=dataclasses.replace(cfg.cell, gripper=gripper))
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "fit.h5"
        generate(cfg, out, RunOptions(workers=workers, progress=False))
        info = dataset_info(out)
    comp = compare(info.counts, load_reference("training"))
    stable, n1 = comp.mean_abs_diff_points("p_stable_given_held")
    held, n2 = comp.mean_abs_diff_points("p_held_given_closed")
    per_object = {
        r.name: {
            f: {"value": r.figures[f].sim.value, "diff_points": r.figures[f].diff_points}
            for f in ("p_stable_given_held", "p_held_given_closed")
        }
        for r in comp.known
    }
    inside = comp.inside_count("p_stable_given_held")[0] + comp.inside_count("p_held_given_closed")[0]
    return {
        "grip_force_n": grip_n,
        "pad_friction_scale": friction,
        "objective_points": (stable * n1 + held * n2) / (n1 + n2),
        "mean_abs_diff_stable_points": stable,
        "mean_abs_diff_held_points": held,
        "inside_training_ci95": inside,
        "n_valid": info.n_valid,
        "n_grasps": info.n_grasps,
        "per_object": per_object,
        "wall_s": time.perf_counter() - t0,
    }


def search(args: argparse.Namespace, log=print) -> dict:
    seed = FIT_SEED_DOMAIN + args.seed
    done: dict[tuple[float, float], dict] = {}

    def run(g: float, f: float) -> None:
        key = (round(g, 3), round(f, 4))
        if key in done:
            return
        r = evaluate(args.world, key[0], key[1], args.grasps_per_object, seed, args.workers)
        done[key] = r
        log(
            f"grip {key[0]:6.1f} N  friction x{key[1]:.3f}: objective {r['objective_points']:5.1f} points "
            f"(stable {r['mean_abs_diff_stable_points']:.1f}, held {r['mean_abs_diff_held_points']:.1f}; "
            f"{r['inside_training_ci95']} of 10 inside) in {r['wall_s']:.0f} s"
        )

    for g, f in itertools.product(args.grip, args.friction):
        run(g, f)
    grips, frictions = sorted(args.grip), sorted(args.friction)
    step_g = (grips[-1] - grips[0]) / max(1, len(grips) - 1) / 2
    step_f = (frictions[-1] - frictions[0]) / max(1, len(frictions) - 1) / 2
    for _ in range(args.refine):
        g0, f0 = min(done, key=lambda k: done[k]["objective_points"])
        for dg, df in ((-step_g, 0), (step_g, 0), (0, -step_f), (0, step_f)):
            g, f = g0 + dg, f0 + df
            if GRIP_BOUNDS_N[0] <= g <= GRIP_BOUNDS_N[1] and FRICTION_BOUNDS[0] <= f <= FRICTION_BOUNDS[1]:
                run(g, f)
        step_g, step_f = step_g / 2, step_f / 2
    best = min(done.values(), key=lambda r: r["objective_points"])
    return {
        "world": args.world,
        "grasps_per_object": args.grasps_per_object,
        "seed": seed,
        "bounds": {"grip_force_n": GRIP_BOUNDS_N, "pad_friction_scale": FRICTION_BOUNDS},
        "evaluations": list(done.values()),
        "n_evaluations": len(done),
        "wall_s": sum(r["wall_s"] for r in done.values()),
        "best": best,
    }


def main(argv: list[str] | None = None) -> int:
    from bayesgrasp.core.errors import check_count
    from bayesgrasp.core.options import HelpFormatter, Parser, run_guarded
    from bayesgrasp.core.outputs import atomic_write_text, check_dir
    from bayesgrasp.core.provenance import float_path, package_versions
    from bayesgrasp.sim.worlds import WORLD_NAMES

    p = Parser(prog="python -m bayesgrasp.benchmarks.fit_world", description=__doc__, formatter_class=HelpFormatter)
    p.add_argument("--world", choices=WORLD_NAMES, default="paper", help="the world to fit (default: paper)")
    p.add_argument("--grasps-per-object", type=int, default=40, metavar="N", help="grasps per known object (40)")
    p.add_argument("--grip-force-n", default="20,60,120", metavar="F[,F...]", help="coarse grid of grip forces [N]")
    p.add_argument(
        "--pad-friction-scale", default="0.7,1.0,1.3", metavar="S[,S...]", help="coarse grid of pad friction"
    )
    p.add_argument("--refine", type=int, default=2, metavar="R", help="refinement rounds around the best point (2)")
    p.add_argument("--seed", type=int, default=0, metavar="S", help="seed (in the fit's own domain)")
    p.add_argument("--workers", type=int, default=2, metavar="W", help="datagen workers (2)")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder (fit_world.json)")
    args = p.parse_args(argv)

    def body() -> int:
        check_count("--grasps-per-object", args.grasps_per_object, 5, 2000)
        check_count("--refine", args.refine, 0, 10)
        check_count("--workers", args.workers, 1, 64)
        check_count("--seed", args.seed, 0, 2**40)
        args.grip = _floats(args.grip_force_n, "--grip-force-n")
        args.friction = _floats(args.pad_friction_scale, "--pad-friction-scale")
        for g in args.grip:
            if not GRIP_BOUNDS_N[0] <= g <= GRIP_BOUNDS_N[1]:
                raise InputError(
                    f"--grip-force-n {g:g} is outside the 2F-85's {GRIP_BOUNDS_N[0]:g}-{GRIP_BOUNDS_N[1]:g} N"
                )
        for f in args.friction:
            if not FRICTION_BOUNDS[0] <= f <= FRICTION_BOUNDS[1]:
                raise InputError(f"--pad-friction-scale {f:g} is outside {FRICTION_BOUNDS[0]:g}-{FRICTION_BOUNDS[1]:g}")
        out = check_dir(args.out)
        result = search(args, log=lambda line: print(line, flush=True))
        result.update(package_versions=package_versions(), float_path=float_path())
        b = result["best"]
        print(
            f"best of {result['n_evaluations']} evaluations ({result['wall_s'] / 60:.1f} min): grip "
            f"{b['grip_force_n']:g} N, pad friction x{b['pad_friction_scale']:g}: {b['objective_points']:.1f} points "
            f"from the published training labels ({b['inside_training_ci95']} of 10 shares inside their 95 % intervals)"
        )
        for name, row in b["per_object"].items():
            s, h = row["p_stable_given_held"], row["p_held_given_closed"]
            print(
                f"  {name:<18} stable|held {s['value'] if s['value'] is None else round(s['value'], 2)}  "
                f"held|closed {h['value'] if h['value'] is None else round(h['value'], 2)}"
            )
        out.mkdir(parents=True, exist_ok=True)
        atomic_write_text(out / "fit_world.json", json.dumps(result, indent=1, default=float) + "\n")
        print(f"wrote {out / 'fit_world.json'}")
        return 0

    return run_guarded("fit_world", body)


if __name__ == "__main__":
    sys.exit(main())
