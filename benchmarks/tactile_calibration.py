"""Choose the TakkStrip calibration (``TactileConfig.counts_per_n``) against the simulated truth.

    python -m bayesgrasp.benchmarks.tactile_calibration [--preset quick|paper] [--world W] [--out DIR] [--seed S]

The eq. 1 metric is fixed (x / 1000, stable when x < 356.7 counts, a fall when a row's total
drops below 30 % of row 0, failure under 10 counts); what sets how a physical slip maps onto
x is the counts-per-newton of the strip, the one free constant of the sensor model. This
benchmark runs grasps drawn as in ``benchmarks/metric_consistency.py`` (the protocol only, no
extra shaking), keeps each read's weighted taxel loads [N] (``HoganResult.taxel_forces_n``),
and for every candidate calibration computes the tactile images exactly as the strip would
(``clip(rint(counts_per_n * load), 0, 1023)`` when noise_n is 0: counts are linear in
counts_per_n before rounding and clipping, and the physics does not depend on it), scores
them, and compares the metric's class with the truth class (``bayesgrasp/core/truth_class.py``).
A few calibrations are re-simulated from scratch to check that the rescaled images are the
simulated ones, bit for bit. With ``noise_n`` > 0 the noise is drawn here (seeded), with the
strip's distribution but not its draw order.

Choice: *best* is the calibration with the highest balanced accuracy (mean per-class recall,
so that rare classes count as much as common ones and the share of each class in our grasp
distribution does not matter), among those that saturate (a taxel at 1023) in at most
``max_saturated_fraction`` of the images; ties go to the value nearest the geometric middle of
the tied range. The *reference* (the cell's current ``counts_per_n``) is replaced by the best
only if a paired bootstrap over the trials (``bootstrap_resamples`` resamples) finds the best's
balanced accuracy higher in at least ``min_confidence`` (95 %) of them: a calibration change
re-labels every dataset and golden file, so it needs evidence, not a difference of a few
grasps on a flat optimum. Written to DIR (default ``results/tactile_calibration/PRESET``):
sweep.csv, sweep.png, trials.npz, grasps.csv, config.json, summary.json.

Use a seed other than the consistency benchmark's so its agreement is measured on grasps the
calibration did not see (defaults: calibration seed 1, consistency seed 0).

The same trials also choose the one constant of the metric's twist variant
(``TwistMetricConfig.twist_counts_per_nmm``, ``bayesgrasp.core.metric.score_tactile_twist``):
at the chosen calibration, each value of ``twist_grid`` is scored by balanced accuracy against
the truth (summary ``twist_variant``; ``twist_sweep.csv``); the best is reported, and the
default in ``bayesgrasp/core/metric.py`` is set from it by hand, as counts_per_n is.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from bayesgrasp.benchmarks.metric_consistency import (
    ConsistencyConfig,
    agreement,
    collect,
    confusion,
    precision_recall,
    write_csv,
    write_json,
)
from bayesgrasp.core.errors import InputError, check_positive, check_range
from bayesgrasp.core.metric import CLASS_NAMES, TwistMetricConfig, score_tactile, score_tactile_twist
from bayesgrasp.core.truth_class import truth_class
from bayesgrasp.sim.tactile import COUNTS_MAX, TactileConfig, load_counts

# whole counts per newton: every one from 4 to 30 (where the optimum lies), then a log grid to 160
DEFAULT_GRID = tuple(
    sorted({float(v) for v in range(4, 31)} | {float(v) for v in np.round(np.geomspace(30.0, 160.0, 13))})
)


@dataclass(frozen=True)
class CalibrationConfig:
    """The sweep.

    trials: how the grasps are drawn and run (a ConsistencyConfig; its shaking is cut short).
    counts_per_n_grid: candidate calibrations [counts/N].
    noise_n: reading noise levels to evaluate [N] (the first, the cell's default of 0.01 N, the
      published noise floor, is used for the choice; noise-free for comparison).
    max_saturated_fraction: largest share of images with a saturated taxel a candidate may have.
    resimulate: calibrations re-simulated from scratch to check the rescaling (plus the chosen).
    resimulate_trials: how many valid trials are re-simulated per calibration.
    bootstrap_resamples: paired bootstrap resamples comparing the best with the reference.
    min_confidence: share of resamples in which the best must beat the reference to replace it.
    """

    preset: str = "paper"
    trials: ConsistencyConfig = field(
        default_factory=lambda: ConsistencyConfig(
            preset="calibration", grasps_per_object=100, max_time_s=0.25, check_interval_s=0.25
        )
    )
    counts_per_n_grid: tuple[float, ...] = DEFAULT_GRID
    noise_n: tuple[float, ...] = (0.01, 0.0)
    max_saturated_fraction: float = 0.01
    resimulate: tuple[float, ...] = (10.0, 80.0)
    resimulate_trials: int = 10
    bootstrap_resamples: int = 2000
    min_confidence: float = 0.95
    twist_grid: tuple[float, ...] = (0.0, 2.0, 5.0, 8.0, 10.0, 12.0, 15.0, 20.0, 25.0, 30.0, 40.0, 60.0)

    def __post_init__(self) -> None:
        if not self.counts_per_n_grid:
            raise InputError("counts_per_n_grid must not be empty")
        for v in self.counts_per_n_grid + self.resimulate:
            check_positive("counts_per_n", v, "counts/N")
        for v in self.noise_n:
            check_range("noise_n", v, 0.0, 10.0, "N")
        check_range("max_saturated_fraction", self.max_saturated_fraction, 0.0, 1.0)
        check_range("min_confidence", self.min_confidence, 0.5, 1.0)
        if not (isinstance(self.bootstrap_resamples, int) and self.bootstrap_resamples >= 100):
            raise InputError(f"bootstrap_resamples must be an integer >= 100, got {self.bootstrap_resamples!r}")

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


PRESETS = {
    # 100 valid grasps per known object (500 in all), the protocol only: about 3 min on one core
    "paper": CalibrationConfig(preset="paper"),
    # 20 per object: under a minute
    "quick": CalibrationConfig(
        preset="quick",
        trials=ConsistencyConfig(
            preset="calibration-quick", grasps_per_object=20, max_time_s=0.25, check_interval_s=0.25
        ),
        resimulate_trials=5,
    ),
}


def counts_at(
    forces_n: np.ndarray, counts_per_n: float, noise_n: float = 0.0, rng: np.random.Generator | None = None
) -> np.ndarray:
    """Tactile counts from weighted taxel loads [N] (..., 5, 5) at another calibration: the strip's
    own conversion (``bayesgrasp.sim.tactile.load_counts``) with ``counts_per_n`` and ``noise_n``."""
    if noise_n > 0 and rng is None:
        raise InputError("counts_at with noise_n > 0 needs a numpy Generator")
    cfg = dataclasses.replace(TactileConfig(), counts_per_n=float(counts_per_n), noise_n=float(noise_n))
    return load_counts(forces_n, cfg, rng)


def classes_at(arr: dict, cpn: float, noise_n: float, truth_cfg, metric_cfg, seed: int):
    """(truth class ids, metric class ids, counts) of the valid trials at one calibration."""
    valid = arr["valid"].astype(bool)
    t_ids = truth_class(
        arr["lifted"][valid].astype(bool),
        arr["drop_phase"][valid].astype(int),
        arr["rotation_deg"][valid],
        arr["slide_mm"][valid],
        truth_cfg,
    )
    counts = counts_at(arr["taxel_forces_n"][valid], cpn, noise_n, np.random.default_rng(seed))
    return t_ids, score_tactile(counts, metric_cfg).cls, counts


def balanced_accuracy_boot(t_ids: np.ndarray, pred: np.ndarray, idx: np.ndarray) -> np.ndarray:
    """Balanced accuracy of each bootstrap resample (rows of ``idx``, indices into the trials)."""
    t, p = t_ids[idx], pred[idx]
    recalls = []
    for k in range(4):
        sup = (t == k).sum(axis=1)
        hit = ((t == k) & (p == k)).sum(axis=1)
        recalls.append(np.where(sup > 0, hit / np.maximum(sup, 1), np.nan))
    return np.nanmean(np.stack(recalls), axis=0)


def p_better(t_ids, pred_ref, pred_new, n_boot: int, seed: int) -> float:
    """Share of paired bootstrap resamples in which ``pred_new`` has the higher balanced accuracy."""
    rng = np.random.default_rng(seed)
    idx = rng.integers(len(t_ids), size=(n_boot, len(t_ids)))
    return float(np.mean(balanced_accuracy_boot(t_ids, pred_new, idx) > balanced_accuracy_boot(t_ids, pred_ref, idx)))


def evaluate(arr: dict, grid, noise_n: float, truth_cfg, metric_cfg, seed: int) -> list[dict]:
    """One row per calibration: agreement, per-class recall/precision, saturation."""
    rows = []
    for cpn in grid:
        t_ids, pred, counts = classes_at(arr, cpn, noise_n, truth_cfg, metric_cfg, seed)
        cm = confusion(t_ids, pred)
        ag = agreement(cm)
        row = {
            "counts_per_n": float(cpn),
            "noise_n": float(noise_n),
            **ag,
            "saturated_fraction": float(np.mean((counts >= COUNTS_MAX).any(axis=(-1, -2)))),
        }
        for p in precision_recall(cm):
            row[f"recall_{p['class']}"] = p["recall"]
            row[f"precision_{p['class']}"] = p["precision"]
        row["confusion"] = " ".join(str(v) for v in cm.flat)
        rows.append(row)
    return rows


def choose(rows: list[dict], max_saturated_fraction: float) -> dict:
    """The row with the best balanced accuracy among those saturating rarely enough."""
    ok = [
        r for r in rows if r["saturated_fraction"] <= max_saturated_fraction and math.isfinite(r["balanced_accuracy"])
    ]
    if not ok:
        raise InputError("no calibration in the grid keeps saturation within max_saturated_fraction")
    best = max(r["balanced_accuracy"] for r in ok)
    tied = [r for r in ok if r["balanced_accuracy"] >= best - 1e-12]
    lo, hi = min(r["counts_per_n"] for r in tied), max(r["counts_per_n"] for r in tied)
    mid = math.sqrt(lo * hi)
    pick = min(tied, key=lambda r: abs(math.log(r["counts_per_n"] / mid)))
    return {**pick, "tied_range": [lo, hi]}


def resimulate(rows: list[dict], arr: dict, cpns, n: int, world: str = "text") -> dict:
    """Re-run the first ``n`` valid trials of each object with each calibration from scratch
    (new cell of ``world``, new scenes from their seeds); count images that differ from the
    rescaled ones."""
    from bayesgrasp.sim import Cell, Grasp
    from bayesgrasp.sim.objects.registry import get_object
    from bayesgrasp.sim.worlds import get_world

    by_obj: dict[str, list[int]] = {}
    for i, r in enumerate(rows):
        if r["valid"]:
            by_obj.setdefault(r["object"], []).append(i)
    out = {}
    for cpn in cpns:
        cfg = get_world(world).cell  # noise-free: the check is of the rescaling, counts = rint(cpn x load)
        cfg = dataclasses.replace(cfg, tactile=dataclasses.replace(cfg.tactile, counts_per_n=float(cpn), noise_n=0.0))
        mismatches, checked = 0, 0
        for name, idx in by_obj.items():
            idx = idx[:n]
            cell = Cell([get_object(name)], cfg)
            scenes = {s: cell.new_scene(s) for s in {rows[i]["scene_seed"] for i in idx}}
            recs = cell.run_trials(
                [scenes[rows[i]["scene_seed"]] for i in idx],
                [Grasp(rows[i]["u_px"], rows[i]["v_px"], rows[i]["angle_deg"]) for i in idx],
                [rows[i]["trial_seed"] for i in idx],
            )
            for i, rec in zip(idx, recs):
                checked += 1
                if not np.array_equal(rec.tactile_counts, counts_at(arr["taxel_forces_n"][i], cpn)):
                    mismatches += 1
        out[str(cpn)] = {"checked": checked, "mismatches": mismatches}
    return out


def plot_sweep(path: Path, rows: list[dict], chosen: float, default: float, title: str) -> None:
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7.0, 4.6))
    ax = fig.subplots()
    noises = sorted({r["noise_n"] for r in rows})
    for nz in noises:
        sel = [r for r in rows if r["noise_n"] == nz]
        x = [r["counts_per_n"] for r in sel]
        ls = "-" if nz == noises[0] else ":"
        ax.plot(x, [r["balanced_accuracy"] for r in sel], "k" + ls, lw=2, label=f"balanced accuracy (noise {nz:g} N)")
        if nz == noises[0]:
            ax.plot(x, [r["accuracy"] for r in sel], "0.5", lw=1.5, label="accuracy")
            for name in CLASS_NAMES:
                ax.plot(x, [r[f"recall_{name}"] for r in sel], lw=1, alpha=0.8, label=f"recall {name}")
            ax.plot(x, [r["saturated_fraction"] for r in sel], "r--", lw=1, label="saturated share")
    ax.axvline(chosen, color="g", lw=1, label=f"chosen {chosen:g}")
    ax.axvline(default, color="b", lw=0.8, ls="--", label=f"reference {default:g}")
    ax.set_xscale("log")
    ax.set_xlabel("counts_per_n [counts / N]")
    ax.set_ylim(-0.02, 1.02)
    ax.set_title(title)
    ax.legend(fontsize=7, loc="lower left")
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def run(
    config: CalibrationConfig, seed: int, out: Path, reference_counts_per_n: float | None = None, progress: bool = True
) -> dict:
    from bayesgrasp.sim.worlds import get_world

    if reference_counts_per_n is None:
        reference_counts_per_n = get_world(config.trials.world).cell.tactile.counts_per_n
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    rows, extra = collect(config.trials, seed, progress)
    arr = extra.arrays
    t_sim = time.perf_counter() - t0
    sweep = []
    grid = sorted(set(config.counts_per_n_grid) | {float(reference_counts_per_n)})
    for nz in config.noise_n:
        sweep += evaluate(arr, grid, nz, config.trials.truth, config.trials.metric, seed)
    first = [r for r in sweep if r["noise_n"] == config.noise_n[0]]
    best = choose(first, config.max_saturated_fraction)
    ref = next(r for r in first if r["counts_per_n"] == float(reference_counts_per_n))
    args = (config.noise_n[0], config.trials.truth, config.trials.metric, seed)
    t_ids, pred_ref, _ = classes_at(arr, ref["counts_per_n"], *args)
    _, pred_best, _ = classes_at(arr, best["counts_per_n"], *args)
    p = p_better(t_ids, pred_ref, pred_best, config.bootstrap_resamples, seed)
    ref_ok = ref["saturated_fraction"] <= config.max_saturated_fraction
    pick = best if (p >= config.min_confidence or not ref_ok) else ref
    twist_rows = []
    t_ids_v, _, counts_pick = classes_at(arr, pick["counts_per_n"], *args)
    pads = arr["pad_channels"][arr["valid"].astype(bool)]
    for c in config.twist_grid:
        w = score_tactile_twist(counts_pick, pads, config.trials.metric, TwistMetricConfig(max(c, 1e-12)))
        ag = agreement(confusion(t_ids_v, w.cls))
        pr = {q["class"]: q["recall"] for q in precision_recall(confusion(t_ids_v, w.cls))}
        twist_rows.append({"twist_counts_per_nmm": float(c), **ag, **{f"recall_{k}": v for k, v in pr.items()}})
    twist_best = max(twist_rows, key=lambda r: r["balanced_accuracy"])
    resim = resimulate(
        rows,
        arr,
        sorted(set(config.resimulate) | {pick["counts_per_n"], best["counts_per_n"]}),
        config.resimulate_trials,
        config.trials.world,
    )
    cell_cpn = extra.cell_config["tactile"]["counts_per_n"]
    summary = {
        "preset": config.preset,
        "seed": seed,
        "n_valid": int(arr["valid"].sum()),
        "n_invalid": int((~arr["valid"].astype(bool)).sum()),
        "simulated_with_counts_per_n": cell_cpn,
        "chosen": pick,
        "best": best,
        "reference": ref,
        "p_best_better_than_reference": p,
        "min_confidence": config.min_confidence,
        "truth_counts": [int(v) for v in np.array(pick["confusion"].split(), int).reshape(4, 4).sum(axis=1)],
        "resimulated": resim,
        "twist_variant": {"best": twist_best, "sweep": twist_rows},
        "wall_time_s": time.perf_counter() - t0,
        "simulation_wall_s": t_sim,
    }
    write_csv(out / "sweep.csv", sweep)
    write_csv(out / "twist_sweep.csv", twist_rows)
    write_csv(out / "grasps.csv", rows)
    np.savez_compressed(out / "trials.npz", **arr)
    plot_sweep(
        out / "sweep.png",
        sweep,
        pick["counts_per_n"],
        reference_counts_per_n,
        f"tactile calibration ({config.preset}, seed {seed}, n = {summary['n_valid']})",
    )
    import mujoco

    write_json(
        out / "config.json",
        {
            "benchmark": "tactile_calibration",
            "seed": seed,
            "config": config.to_dict(),
            "cell_config": extra.cell_config,
            "mujoco": mujoco.__version__,
            "command": f"python -m bayesgrasp.benchmarks.tactile_calibration --preset {config.preset} --seed {seed}",
        },
    )
    write_json(out / "summary.json", summary)
    return summary


def _fmt(r: dict) -> str:
    return (
        f"counts_per_n {r['counts_per_n']:g}: accuracy {r['accuracy']:.3f}, balanced accuracy "
        f"{r['balanced_accuracy']:.3f}, macro F1 {r['macro_f1']:.3f}, saturated {r['saturated_fraction']:.3f}; "
        "recall " + ", ".join(f"{n} {r[f'recall_{n}']:.2f}" for n in CLASS_NAMES)
    )


def _evaluate_dir(path: Path, values: list[float]) -> int:
    """Agreement of each calibration on the trials saved in ``path/trials.npz`` (noise 0)."""
    npz = path / "trials.npz"
    if not npz.exists():
        raise SystemExit(f"error: {npz} does not exist; run a benchmark with --out {path} first")
    arr = dict(np.load(npz))
    cfg = ConsistencyConfig()
    for r in evaluate(arr, values, 0.0, cfg.truth, cfg.metric, 0):
        print(_fmt(r))
        print("  confusion (rows truth, cols metric):", r["confusion"])
    return 0


PROG = "python -m bayesgrasp.benchmarks.tactile_calibration"


def main(argv: list[str] | None = None) -> int:
    """The command line; --nthread is the trials' ``ConsistencyConfig.nthread``."""
    from bayesgrasp.core.options import ConfigOptions, Parser, run_guarded

    trial_opts = ConfigOptions(ConsistencyConfig, only=("nthread", "world"))
    p = Parser(prog=PROG, description=__doc__.split("\n\n")[0])
    p.add_argument("--preset", choices=sorted(PRESETS), default="quick", help="the sweep's sizes")
    p.add_argument("--out", default=None, help="output folder (default results/tactile_calibration/PRESET)")
    p.add_argument("--seed", type=int, default=1, help="master seed (default 1)")
    p.add_argument(
        "--reference",
        type=float,
        default=None,
        help="calibration to compare with (default: the cell's current counts_per_n)",
    )
    trial_opts.add_to(p)
    p.add_argument("--no-progress", action="store_true", help="no progress bars")
    p.add_argument(
        "--evaluate",
        metavar="DIR",
        default=None,
        help="no simulation: score DIR/trials.npz (written by this benchmark or by "
        "metric_consistency) at --values and print the agreement",
    )
    p.add_argument("--values", type=float, nargs="+", default=[20.0], help="calibrations for --evaluate")
    a = p.parse_args(argv)
    return run_guarded(PROG, lambda: _main(a, trial_opts))


def _main(a, trial_opts) -> int:
    from bayesgrasp.core.outputs import check_dir, staged_dir

    if a.evaluate:
        return _evaluate_dir(Path(a.evaluate), a.values)
    base = PRESETS[a.preset]
    cfg = dataclasses.replace(base, trials=trial_opts.build(a, base=base.trials))
    out = check_dir(Path(a.out) if a.out else Path("results/tactile_calibration") / a.preset)
    with staged_dir(out) as tmp:
        s = run(cfg, a.seed, tmp, a.reference, progress=not a.no_progress)
    print(
        f"valid trials {s['n_valid']} (invalid {s['n_invalid']}); truth classes "
        + ", ".join(f"{n} {c}" for n, c in zip(CLASS_NAMES, s["truth_counts"]))
    )
    print("reference  " + _fmt(s["reference"]))
    print("best       " + _fmt(s["best"]) + f"  (tied range {s['best']['tied_range']})")
    print(
        f"best beats the reference in {100 * s['p_best_better_than_reference']:.1f} % of paired bootstrap "
        f"resamples (needed: {100 * s['min_confidence']:.0f} %)"
    )
    print(f"chosen: counts_per_n {s['chosen']['counts_per_n']:g}")
    tb = s["twist_variant"]["best"]
    print(
        f"twist variant at the chosen calibration: best twist_counts_per_nmm {tb['twist_counts_per_nmm']:g} "
        f"(balanced accuracy {tb['balanced_accuracy']:.3f}, accuracy {tb['accuracy']:.3f}, "
        f"slippery recall {tb['recall_slippery']:.2f})"
    )
    for k, v in s["resimulated"].items():
        print(f"re-simulated at counts_per_n {k}: {v['checked']} trials, {v['mismatches']} tactile mismatches")
    print(f"wrote {out}/")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
