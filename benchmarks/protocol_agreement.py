"""Do the fast and the full protocol label the same grasps alike? (issue 11)

Both protocols (``bayesgrasp.sim.protocol.PROTOCOLS``: ``fast``, the default, and ``full``,
the original timing) run on the same scenes and the same grasps: every known object, its
scenes placed and imaged once (the scene does not depend on the protocol), K grasps per
scene drawn by the dataset sampler (``bayesgrasp.datagen.sampling``), the same trial seeds.
Per grasp: the eq. 1 class and score of the tactile image, and the truth class
(``bayesgrasp.core.truth_class``) of the simulator's ground truth. Reported: the fraction of
grasps that keep their eq. 1 class and their truth class (target: at least 97 % of at least
500 grasps), the confusion matrices fast x full, per-object agreement, the score
differences, the physics steps and wall time per trial of each protocol. Grasps invalid
under either protocol (unstable simulation, planning failed) are counted and left out.

The noise floor: the full protocol run again with every grasp moved by ``FLOOR_SHIFT_PX``
(1e-6 px, about a nanometre) keeps only this fraction of its own classes. Grasps near the
edge of the stroke, off the centre of mass or on the rim of a pad are chaotic: any change,
however small, flips some of them, so no faster protocol can agree with the full one better
than the full one agrees with itself.

    python -m bayesgrasp.benchmarks.protocol_agreement [--grasps-per-object 100] [--seed 0]
        [--nthread 1] [--out results/benchmarks]

Prints the figures and saves ``OUT/protocol_agreement.json``.
"""

from __future__ import annotations

import argparse
import dataclasses
import time

import numpy as np

from bayesgrasp.benchmarks.result_file import write_results
from bayesgrasp.core.options import Parser, run_guarded
from bayesgrasp.core.outputs import check_dir

TARGET_AGREEMENT = 0.97
FLOOR_SHIFT_PX = 1e-6


def _confusion(a: np.ndarray, b: np.ndarray) -> list[list[int]]:
    cm = np.zeros((4, 4), dtype=int)
    np.add.at(cm, (a, b), 1)
    return cm.tolist()


def run(grasps_per_object: int = 100, seed: int = 0, nthread: int = 1, grasps_per_scene: int = 10) -> dict:
    from bayesgrasp.core.errors import InputError, SimulationError
    from bayesgrasp.core.metric import CLASS_NAMES, score_tactile
    from bayesgrasp.core.truth_class import truth_class_of
    from bayesgrasp.datagen.sampling import SamplingConfig, object_frame, sample_grasps
    from bayesgrasp.sim import Cell, CellConfig, Grasp
    from bayesgrasp.sim.objects.registry import get_object, object_names
    from bayesgrasp.sim.protocol import PROTOCOLS

    objects = object_names("known")
    runs = {**PROTOCOLS, "full_shifted": PROTOCOLS["full"]}
    rows: dict[str, list] = {name: [] for name in runs}
    walls = {name: 0.0 for name in runs}
    meta = []
    ss = np.random.SeedSequence(seed)
    for obj_name in objects:
        obj = get_object(obj_name)
        cells = {name: Cell([obj], dataclasses.replace(CellConfig(), protocol=p)) for name, p in PROTOCOLS.items()}
        cells["full_shifted"] = cells["full"]
        base = cells["fast"]
        n_scenes = -(-grasps_per_object // grasps_per_scene)
        for j in range(n_scenes):
            n = min(grasps_per_scene, grasps_per_object - j * grasps_per_scene)
            scene_ss = ss.spawn(1)[0]
            place_seed, grasp_seed, trial_seed = (int(x) for x in scene_ss.generate_state(3) % (2**31))
            scene = None
            for attempt in range(10):
                try:
                    scene = base.new_scene(place_seed + attempt)
                    frame = object_frame(scene.object_mask, 1)
                    break
                except (SimulationError, InputError):  # did not settle, or hides the object: next
                    scene = None
            if scene is None:
                continue
            uva = sample_grasps(frame, n, np.random.default_rng(grasp_seed), SamplingConfig(), 400, 300)
            grasps = [Grasp(float(u), float(v), float(a)) for u, v, a in uva]
            seeds = [trial_seed + i for i in range(n)]
            shifted = [Grasp(g.u_px + FLOOR_SHIFT_PX, g.v_px, g.angle_deg) for g in grasps]
            for name, cell in cells.items():
                t = time.perf_counter()
                gs = shifted if name == "full_shifted" else grasps
                recs = cell.run_trials([scene] * n, gs, seeds, nthread=nthread)
                walls[name] += time.perf_counter() - t
                rows[name].extend(recs)
            meta.extend([obj_name] * n)
    fast, full = rows["fast"], rows["full"]
    valid = np.array([a.valid and b.valid and c.valid for a, b, c in zip(fast, full, rows["full_shifted"])])
    objs = np.array(meta)
    res = {}
    for name, recs in rows.items():
        counts = np.stack([r.tactile_counts for r in recs]).astype(np.int32)
        m = score_tactile(counts)
        res[name] = {
            "cls": np.asarray(m.cls, dtype=int),
            "score": np.asarray(m.score, dtype=float),
            "truth": np.asarray(truth_class_of([r.truth for r in recs]), dtype=int),
            "steps": np.array([r.n_steps for r in recs]),
        }
    a, b, c = res["fast"], res["full"], res["full_shifted"]
    v = valid
    floor_cls = float(np.mean(c["cls"][v] == b["cls"][v]))
    floor_truth = float(np.mean(c["truth"][v] == b["truth"][v]))
    same_cls = a["cls"][v] == b["cls"][v]
    same_truth = a["truth"][v] == b["truth"][v]
    dscore = np.abs(a["score"][v] - b["score"][v])
    out = {
        "objects": objects,
        "grasps": len(fast),
        "valid_in_both": int(v.sum()),
        "invalid_fast": int(sum(not r.valid for r in fast)),
        "invalid_full": int(sum(not r.valid for r in full)),
        "eq1_class_agreement": float(same_cls.mean()),
        "truth_class_agreement": float(same_truth.mean()),
        "target_agreement": TARGET_AGREEMENT,
        "floor_shift_px": FLOOR_SHIFT_PX,
        "floor_eq1_class_agreement": floor_cls,
        "floor_truth_class_agreement": floor_truth,
        "eq1_confusion_rows_fast_cols_full": _confusion(a["cls"][v], b["cls"][v]),
        "truth_confusion_rows_fast_cols_full": _confusion(a["truth"][v], b["truth"][v]),
        "class_names": list(CLASS_NAMES),
        "class_counts_fast": np.bincount(a["cls"][v], minlength=4).tolist(),
        "class_counts_full": np.bincount(b["cls"][v], minlength=4).tolist(),
        "truth_counts_fast": np.bincount(a["truth"][v], minlength=4).tolist(),
        "truth_counts_full": np.bincount(b["truth"][v], minlength=4).tolist(),
        "score_abs_diff": {
            "mean": float(dscore.mean()),
            "median": float(np.median(dscore)),
            "p95": float(np.quantile(dscore, 0.95)),
            "max": float(dscore.max()),
            "fraction_over_0.05": float(np.mean(dscore > 0.05)),
        },
        "per_object": {
            o: {
                "grasps": int((objs[v] == o).sum()),
                "eq1_class_agreement": float(same_cls[objs[v] == o].mean()),
                "truth_class_agreement": float(same_truth[objs[v] == o].mean()),
                "floor_eq1_class_agreement": float((c["cls"][v] == b["cls"][v])[objs[v] == o].mean()),
            }
            for o in objects
        },
        "steps_per_trial": {name: float(r["steps"][v].mean()) for name, r in res.items() if name in PROTOCOLS},
        "wall_s_per_trial": {name: walls[name] / max(1, len(rows[name])) for name in PROTOCOLS},
        "changed": [
            {
                "object": str(objs[v][i]),
                "eq1": [CLASS_NAMES[a["cls"][v][i]], CLASS_NAMES[b["cls"][v][i]]],
                "truth": [CLASS_NAMES[a["truth"][v][i]], CLASS_NAMES[b["truth"][v][i]]],
                "score": [float(a["score"][v][i]), float(b["score"][v][i])],
            }
            for i in np.nonzero(~same_cls | ~same_truth)[0]
        ],
    }
    return out


def main(argv: list[str] | None = None) -> int:
    p = Parser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--grasps-per-object", type=int, default=100, help="grasps per known object (default 100)")
    p.add_argument("--seed", type=int, default=0, help="master seed of placements, grasps and trials (default 0)")
    p.add_argument("--nthread", type=int, default=1, help="simulation threads (default 1)")
    p.add_argument("--out", default="results/benchmarks", help="folder for protocol_agreement.json")
    a = p.parse_args(argv)
    if a.grasps_per_object < 1 or a.nthread < 1:
        p.error("--grasps-per-object and --nthread must be >= 1")

    def body() -> int:
        out = check_dir(a.out)  # refused now, not after minutes of measuring
        res = run(a.grasps_per_object, a.seed, a.nthread)
        names = res["class_names"]
        print(
            f"{res['grasps']} grasps on {', '.join(res['objects'])}; {res['valid_in_both']} valid under both protocols "
            f"(invalid: fast {res['invalid_fast']}, full {res['invalid_full']})"
        )
        ok = res["eq1_class_agreement"] >= TARGET_AGREEMENT
        print(
            f"eq. 1 class kept: {100 * res['eq1_class_agreement']:.1f} % (target >= {100 * TARGET_AGREEMENT:.0f} %: "
            f"{'met' if ok else 'NOT met'}); truth class kept: {100 * res['truth_class_agreement']:.1f} %"
        )
        print(
            f"noise floor (full protocol against itself, grasps moved {FLOOR_SHIFT_PX:g} px): eq. 1 class kept "
            f"{100 * res['floor_eq1_class_agreement']:.1f} %, truth class {100 * res['floor_truth_class_agreement']:.1f} %"
        )
        d = res["score_abs_diff"]
        print(
            f"|score fast - score full|: mean {d['mean']:.4f}, median {d['median']:.4f}, p95 {d['p95']:.4f}, "
            f"max {d['max']:.4f}; over 0.05 for {100 * d['fraction_over_0.05']:.1f} %"
        )
        for kind in ("eq1", "truth"):
            print(f"{kind} classes, rows fast, columns full ({' / '.join(names)}):")
            for nm, row in zip(names, res[f"{kind}_confusion_rows_fast_cols_full"]):
                print(f"  {nm:<9}" + "".join(f"{x:>6}" for x in row))
        for o, r in res["per_object"].items():
            print(
                f"  {o:<18} {r['grasps']:>4} grasps: eq. 1 {100 * r['eq1_class_agreement']:5.1f} %, "
                f"truth {100 * r['truth_class_agreement']:5.1f} %; floor eq. 1 {100 * r['floor_eq1_class_agreement']:5.1f} %"
            )
        s, w = res["steps_per_trial"], res["wall_s_per_trial"]
        print(
            f"steps per trial: fast {s['fast']:.0f}, full {s['full']:.0f} (x{s['full'] / s['fast']:.2f}); "
            f"wall per trial: fast {1e3 * w['fast']:.0f} ms, full {1e3 * w['full']:.0f} ms"
        )
        write_results(out, "protocol_agreement.json", a, res)
        return 0

    return run_guarded("python -m bayesgrasp.benchmarks.protocol_agreement", body)


if __name__ == "__main__":
    raise SystemExit(main())
