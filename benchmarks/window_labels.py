"""What labelling a window's 54 candidates costs when only what the label needs is simulated
(issue 22): the candidates of one GRE window (9 positions x 6 angles, ``learning.patches``) on a
five-object scene, simulated twice in one run, with every trial run to the end of the protocol
and with the trials that closed on nothing stopped at their close read
(``ProtocolConfig.stop_empty_close``). Their records must be identical (tactile image, pad
channels, truth, validity: the labels); the time ratio is the saving.

Scenes come from the candidate-ceiling seed domain (``core.seeds``), never a dataset's or Table
I's; the window is the first window of a random target (as Bayesian Grasp's windows are chosen
among the target's, ``learning.windows.target_windows``). Both passes run every candidate of a
scene in one batch on the same threads; the order of the passes alternates between scenes, so
that a machine that speeds up or slows down during the run favours neither.

    python -m bayesgrasp.benchmarks.window_labels --world paper --scenes 4 --out results/window_labels

Writes ``window_labels.json`` (per scene: seconds of each pass, candidates stopped, records equal;
the totals and the ratio; the config and seed) in OUT.
"""

from __future__ import annotations

import dataclasses
import json
import sys
import time

import numpy as np

KNOWN = ("flashlight", "metal_bar", "screw", "tennis_container", "yogurt")


def _same(a, b) -> bool:
    return (
        np.array_equal(a.tactile_counts, b.tactile_counts)
        and np.array_equal(a.pad_channels, b.pad_channels, equal_nan=True)
        and a.truth.to_dict() == b.truth.to_dict()
        and (a.valid, a.invalid_reason) == (b.valid, b.invalid_reason)
    )


def run(world: str, n_scenes: int, seed: int, nthread: int = 0, progress: bool = True) -> dict:
    """Per scene: both passes' seconds, candidates stopped early, records identical."""
    from tqdm.auto import tqdm

    from bayesgrasp.core.seeds import CANDIDATE_CEILING, domain_seed_sequence
    from bayesgrasp.learning.patches import window_candidates
    from bayesgrasp.learning.windows import target_windows, window_origins
    from bayesgrasp.sim import Cell, Grasp
    from bayesgrasp.sim.objects.registry import get_object
    from bayesgrasp.sim.worlds import get_world

    base = get_world(world).cell
    cells = {
        stop: Cell(
            [get_object(n) for n in KNOWN],
            dataclasses.replace(base, protocol=dataclasses.replace(base.protocol, stop_empty_close=stop)),
        )
        for stop in (False, True)
    }
    rows = []
    seqs = domain_seed_sequence(CANDIDATE_CEILING, seed).spawn(n_scenes)
    for s, ss in enumerate(tqdm(seqs, desc="window_labels", unit="scene", disable=not progress)):
        scene_seed, pick_seed, trial_seed = (int(x.generate_state(1)[0]) for x in ss.spawn(3))
        scenes = {stop: cell.new_scene(scene_seed) for stop, cell in cells.items()}
        rng = np.random.default_rng(pick_seed)
        target = int(rng.integers(len(KNOWN)))
        mask = scenes[True].object_mask
        origin = window_origins(mask.shape[1], mask.shape[0])[int(np.flatnonzero(target_windows(mask, target))[0])]
        grasps = [Grasp(*g) for g in window_candidates(tuple(origin))]
        seconds, recs = {}, {}
        for stop in (False, True) if s % 2 == 0 else (True, False):
            t0 = time.perf_counter()
            recs[stop] = cells[stop].run_trials(
                [scenes[stop]] * len(grasps), grasps, [trial_seed] * len(grasps), nthread=nthread
            )
            seconds[stop] = time.perf_counter() - t0
        rows.append(
            {
                "scene_seed": scene_seed,
                "target": KNOWN[target],
                "window_origin_px": [int(x) for x in origin],
                "seconds_full": seconds[False],
                "seconds_stopped": seconds[True],
                "stopped": int(sum(a.n_steps > b.n_steps for a, b in zip(recs[False], recs[True]))),
                "identical": int(sum(_same(a, b) for a, b in zip(recs[False], recs[True]))),
                "candidates": len(grasps),
            }
        )
    full = sum(r["seconds_full"] for r in rows)
    short = sum(r["seconds_stopped"] for r in rows)
    return {
        "world": world,
        "seed": seed,
        "scenes": rows,
        "seconds_full": full,
        "seconds_stopped": short,
        "ratio": short / full if full else float("nan"),
        "candidates": sum(r["candidates"] for r in rows),
        "stopped": sum(r["stopped"] for r in rows),
        "identical": sum(r["identical"] for r in rows),
    }


def main(argv: list[str] | None = None) -> int:
    from bayesgrasp.core.errors import check_count
    from bayesgrasp.core.options import HelpFormatter, Parser, run_guarded
    from bayesgrasp.core.outputs import OutputFolders, atomic_write_text, check_dir
    from bayesgrasp.core.provenance import package_versions
    from bayesgrasp.sim.worlds import check_world_name, get_world

    p = Parser(prog="python -m bayesgrasp.benchmarks.window_labels", description=__doc__, formatter_class=HelpFormatter)
    p.add_argument("--world", default="paper", metavar="W", help="the world (default: paper)")
    p.add_argument(
        "--scenes", type=int, default=4, metavar="N", help="five-object scenes, one window each (default: 4)"
    )
    p.add_argument("--seed", type=int, default=0, metavar="S", help="master seed, >= 0 (default: 0)")
    p.add_argument("--nthread", type=int, default=0, metavar="N", help="simulation threads (0: all CPUs)")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder (window_labels.json)")
    args = p.parse_args(argv)

    def body() -> int:
        check_world_name(args.world)
        check_count("--scenes", args.scenes, 1, 10_000)
        check_count("--seed", args.seed, 0, 2**63 - 1)
        check_count("--nthread", args.nthread, 0, 1024)
        with OutputFolders() as folders:
            out = check_dir(args.out, "--out", folders)
            doc = run(args.world, args.scenes, args.seed, args.nthread)
            doc["config"] = {
                "scenes": args.scenes,
                "nthread": args.nthread,
                "cell": get_world(args.world).cell.to_dict(),
            }
            doc["package_versions"] = package_versions()
            atomic_write_text(out / "window_labels.json", json.dumps(doc, indent=1) + "\n")
        print(
            f"{doc['candidates']} candidates of {args.scenes} windows ({args.world} world): {doc['stopped']} closed on "
            f"nothing and stopped at the close; records identical to the full trials: {doc['identical']} of "
            f"{doc['candidates']}; {doc['seconds_stopped']:.1f} s against {doc['seconds_full']:.1f} s for the full "
            f"trials: ratio {doc['ratio']:.2f}"
        )
        return 0

    return run_guarded("window_labels", body)


if __name__ == "__main__":
    sys.exit(main())
