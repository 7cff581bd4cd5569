"""What labelling a window's 54 candidates costs when only what the label needs is simulated
(issue 22): the candidates of one GRE window (9 positions x 6 angles, ``learning.patches``) on a
five-object scene, simulated three times in one run: every trial run to the end of the protocol
(``full``); the trials that closed on nothing stopped at their close read (``close``,
``ProtocolConfig.stop_empty_close``); and those too whose hand is empty with the scene at rest at
a later read (``hand``, ``ProtocolConfig.stop_empty_hand``, the default). The records of both
stopping passes must be the full trials' (tactile image, pad channels, truth, validity: the
labels); the time ratios are the savings.

Scenes come from the candidate-ceiling seed domain (``core.seeds``), never a dataset's or Table
I's; the window is the first window of a random target (as Bayesian Grasp's windows are chosen
among the target's, ``learning.windows.target_windows``). Every pass runs every candidate of a
scene in one batch on the same threads; the order of the passes rotates from scene to scene, so
that a machine that speeds up or slows down during the run favours none.

    python -m bayesgrasp.benchmarks.window_labels --world paper --scenes 4 --out results/window_labels

Writes ``window_labels.json`` (per scene: seconds of each pass, candidates stopped, records equal;
the totals and the ratios; the config and seed) in OUT.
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
    """Per scene: each pass's seconds; of each stopping pass, candidates stopped early and records identical."""
    from tqdm.auto import tqdm

    from bayesgrasp.core.seeds import CANDIDATE_CEILING, domain_seed_sequence
    from bayesgrasp.learning.patches import window_candidates
    from bayesgrasp.learning.windows import target_windows, window_origins
    from bayesgrasp.sim import Cell, Grasp
    from bayesgrasp.sim.objects.registry import get_object
    from bayesgrasp.sim.worlds import get_world

    base = get_world(world).cell
    cells = {
        name: Cell(
            [get_object(n) for n in KNOWN],
            dataclasses.replace(
                base,
                protocol=dataclasses.replace(base.protocol, stop_empty_close=close, stop_empty_hand=hand),
            ),
        )
        for name, (close, hand) in PASSES.items()
    }
    rows = []
    seqs = domain_seed_sequence(CANDIDATE_CEILING, seed).spawn(n_scenes)
    for s, ss in enumerate(tqdm(seqs, desc="window_labels", unit="scene", disable=not progress)):
        scene_seed, pick_seed, trial_seed = (int(x.generate_state(1)[0]) for x in ss.spawn(3))
        scenes = {name: cell.new_scene(scene_seed) for name, cell in cells.items()}
        rng = np.random.default_rng(pick_seed)
        target = int(rng.integers(len(KNOWN)))
        mask = scenes["full"].object_mask
        origin = window_origins(mask.shape[1], mask.shape[0])[int(np.flatnonzero(target_windows(mask, target))[0])]
        grasps = [Grasp(*g) for g in window_candidates(tuple(origin))]
        seconds, recs = {}, {}
        order = list(PASSES)
        for name in order[s % 3 :] + order[: s % 3]:
            t0 = time.perf_counter()
            recs[name] = cells[name].run_trials(
                [scenes[name]] * len(grasps), grasps, [trial_seed] * len(grasps), nthread=nthread
            )
            seconds[name] = time.perf_counter() - t0
        row = {
            "scene_seed": scene_seed,
            "target": KNOWN[target],
            "window_origin_px": [int(x) for x in origin],
            "candidates": len(grasps),
        }
        for name in PASSES:
            row[f"seconds_{name}"] = seconds[name]
        for name in STOPPING:
            pairs = list(zip(recs["full"], recs[name]))
            row[f"stopped_{name}"] = int(sum(a.n_steps > b.n_steps for a, b in pairs))
            row[f"identical_{name}"] = int(sum(_same(a, b) for a, b in pairs))
        rows.append(row)
    doc = {"world": world, "seed": seed, "scenes": rows, "candidates": sum(r["candidates"] for r in rows)}
    for name in PASSES:
        doc[f"seconds_{name}"] = sum(r[f"seconds_{name}"] for r in rows)
    for name in STOPPING:
        doc[f"stopped_{name}"] = sum(r[f"stopped_{name}"] for r in rows)
        doc[f"identical_{name}"] = sum(r[f"identical_{name}"] for r in rows)
        full = doc["seconds_full"]
        doc[f"ratio_{name}"] = doc[f"seconds_{name}"] / full if full else float("nan")
    return doc


PASSES = {"full": (False, False), "close": (True, False), "hand": (True, True)}
"""The passes: (``stop_empty_close``, ``stop_empty_hand``) of each."""
STOPPING = ("close", "hand")


def format_line(doc: dict, n_scenes: int) -> str:
    """The run's figures in one line."""
    c = doc["candidates"]
    return (
        f"{c} candidates of {n_scenes} windows ({doc['world']} world), full trials {doc['seconds_full']:.1f} s; "
        f"empty closes stopped: {doc['stopped_close']} stopped, {doc['identical_close']} of {c} records identical, "
        f"{doc['seconds_close']:.1f} s (ratio {doc['ratio_close']:.2f}); and empty hands at rest: "
        f"{doc['stopped_hand']} stopped, {doc['identical_hand']} of {c} identical, {doc['seconds_hand']:.1f} s "
        f"(ratio {doc['ratio_hand']:.2f})"
    )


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
        print(format_line(doc, args.scenes))
        return 0

    return run_guarded("window_labels", body)


if __name__ == "__main__":
    sys.exit(main())
