"""How far do the strip's five reads separate slippery from stable grasps? (issue 13)

    python -m bayesgrasp.benchmarks.slip_separability --fit CAL/trials.npz --test A/trials.npz [B/trials.npz ...]
        [--out results/slip_separability] [--recall 0.8]

Eq. 1 and its twist variant (``bayesgrasp/core/metric.py``) read five snapshots: the strip after
the lift and after each of the four actions. This benchmark asks what those snapshots carry at
all: not only eq. 1's rule. It takes the trials a benchmark saved (``trials.npz`` of
``tactile_calibration``, ``metric_consistency`` or ``physics_fidelity``: tactile counts, the
pad channels and the truth) and, over the grasps that eq. 1 reads as held (neither failure nor
fall) and whose truth is slippery or stable:

  * the ROC AUC of each single feature of the reads (``FEATURES``: eq. 1's slip magnitude, the
    twist variant's, and changes of twist, shear, centre of pressure and strip total between
    reads) for "slippery";
  * a combination of all of them: a logistic regression on log(1 + |feature|), standardised,
    fitted on the ``--fit`` file only (use the calibration's trials, seed 1) and scored on each
    ``--test`` file (AUC);
  * its *oracle frontier* on each test file: the highest class accuracy over all grasps
    (failure and falling as eq. 1 says, slippery/stable by the combined score) among the
    thresholds that give slippery recall >= ``--recall``, with the threshold chosen on that
    test file itself. That is optimistic by construction, so when even it stays under a target
    (issue 13: accuracy 0.90 with slippery recall 0.8), no threshold on this combination
    reaches it (a nonlinear rule or another fit might do better; this bounds one family);
  * the ceilings eq. 1's failure and fall calls leave: the slippery recall if every held slip
    were found, and the accuracy if every held grasp were classed right.

The --fit file is scored too and marked in-sample. Written to OUT: slip_separability.json (the
arguments, the fitted combination, per-file figures) and roc.png (the ROC of eq. 1, the twist
variant and the combination, one panel per file). Pure NumPy/SciPy on saved trials: seconds.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from bayesgrasp.core.errors import InputError
from bayesgrasp.core.metric import GraspClass, score_tactile, score_tactile_twist
from bayesgrasp.core.options import Parser, run_guarded
from bayesgrasp.core.outputs import check_dir, staged_dir
from bayesgrasp.core.roc import roc_auc
from bayesgrasp.core.truth_class import truth_class

PROG = "python -m bayesgrasp.benchmarks.slip_separability"
# columns of the pad channels (bayesgrasp.sim.record.PAD_CHANNELS)
SHEAR_ALONG, SHEAR_ACROSS, TWIST, COP_ACROSS = 0, 1, 2, 3
FEATURES = (
    "eq1_slip_x",
    "twist_variant_slip_x",
    "twist_total_change",
    "twist_max_change",
    "cop_total_change",
    "cop_max_change",
    "shear_along_total_change",
    "shear_across_total_change",
    "shear_max_change",
    "twist_after_lift",
    "twist_max",
    "strip_total_change",
)


def features(counts: np.ndarray, pads: np.ndarray) -> dict[str, np.ndarray]:
    """Each of ``FEATURES`` for n grasps. counts: (n, 5, 5) tactile images; pads: (n, 5, 4) pad
    channels (NaN read as 0). Returns name -> (n,) float64."""
    pads = np.nan_to_num(np.asarray(pads, dtype=np.float64))

    def total_change(x: np.ndarray) -> np.ndarray:
        return np.abs(np.diff(x, axis=-1)).sum(axis=-1)

    def max_change(x: np.ndarray) -> np.ndarray:
        return np.abs(x - x[..., :1]).max(axis=-1)

    tw, cop = pads[..., TWIST], pads[..., COP_ACROSS]
    sa, sc = pads[..., SHEAR_ALONG], pads[..., SHEAR_ACROSS]
    return {
        "eq1_slip_x": score_tactile(counts).slip_x,
        "twist_variant_slip_x": score_tactile_twist(counts, pads).slip_x,
        "twist_total_change": total_change(tw),
        "twist_max_change": max_change(tw),
        "cop_total_change": total_change(cop),
        "cop_max_change": max_change(cop),
        "shear_along_total_change": total_change(sa),
        "shear_across_total_change": total_change(sc),
        "shear_max_change": np.hypot(sa - sa[..., :1], sc - sc[..., :1]).max(axis=-1),
        "twist_after_lift": np.abs(tw[..., 0]),
        "twist_max": np.abs(tw).max(axis=-1),
        "strip_total_change": total_change(np.asarray(counts, dtype=np.float64).sum(axis=-1)),
    }


def roc_points(positive: np.ndarray, score: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(false positive rate, true positive rate) of every threshold of ``score``, from (0, 0) to (1, 1)."""
    positive = np.asarray(positive, dtype=bool)
    order = np.argsort(-np.asarray(score, dtype=np.float64), kind="stable")
    tp = np.concatenate([[0], np.cumsum(positive[order])])
    fp = np.concatenate([[0], np.cumsum(~positive[order])])
    return fp / max(1, fp[-1]), tp / max(1, tp[-1])


def plot_roc(path: Path, curves: dict[str, dict[str, tuple[np.ndarray, np.ndarray]]], recall: float, fit: str) -> None:
    """One panel per trials file: the ROC of eq. 1, the twist variant and the combination."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(4.2 * len(curves), 4.2))
    axes = np.atleast_1d(fig.subplots(1, len(curves)))
    for ax, (name, per) in zip(axes, curves.items()):
        for label, (fpr, tpr) in per.items():
            ax.plot(fpr, tpr, label=label)
        ax.plot([0, 1], [0, 1], color="0.7", lw=0.8)
        ax.axhline(recall, color="0.5", ls=":", lw=0.8)
        ax.set_xlabel("stable grasps called slippery")
        ax.set_ylabel("held slips found")
        ax.set_title(f"{name}{' (fit set: in-sample)' if name == fit else ''}", fontsize=7)
        ax.legend(fontsize=7, loc="lower right")
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def load_trials(path: str | Path) -> dict[str, np.ndarray]:
    """The valid trials of a benchmark's trials.npz: counts (n, 5, 5), pads (n, 5, 4), truth (n,)
    class ids. InputError for a file that is not such a file, or whose pad channels are all
    missing (a dataset of schema version 1: every twist, shear and centre-of-pressure feature
    would read 0)."""
    path = Path(path)
    if not path.is_file():
        raise InputError(f"trials file not found: {str(path)!r}")
    truth_keys = {"lifted", "drop_phase", "rotation_deg", "slide_mm"}
    try:
        a = np.load(path, allow_pickle=False)
        if not isinstance(a, np.lib.npyio.NpzFile):
            raise InputError(f"{path} is a .npy array, not the trials.npz of a benchmark")
        with a:
            keys = set(a.files)
            if not {"tactile_counts", "pad_channels", "valid"} <= keys or not (
                "truth_class" in keys or truth_keys <= keys
            ):
                raise InputError(
                    f"{path} lacks the trials of a benchmark (tactile_counts, pad_channels, valid and the "
                    "truth); give the trials.npz of tactile_calibration, metric_consistency or physics_fidelity"
                )
            arr = {k: a[k] for k in keys & ({"tactile_counts", "pad_channels", "valid", "truth_class"} | truth_keys)}
    except InputError:
        raise
    except (OSError, ValueError, EOFError) as exc:
        raise InputError(f"cannot read {path} as a .npz file: {str(exc).splitlines()[0]}") from None
    n = len(arr["valid"])
    for key, shape in (("tactile_counts", (n, 5, 5)), ("pad_channels", (n, 5, 4)), ("valid", (n,))):
        if arr[key].shape != shape:
            raise InputError(f"{path}: {key} has shape {arr[key].shape}, expected {shape}")
    valid = arr["valid"].astype(bool)
    if "truth_class" in arr:
        truth = arr["truth_class"][valid].astype(np.int64)
    else:
        truth = truth_class(
            arr["lifted"][valid], arr["drop_phase"][valid], arr["rotation_deg"][valid], arr["slide_mm"][valid]
        )
    pads = arr["pad_channels"][valid]
    if valid.any() and np.isnan(pads).all():
        raise InputError(
            f"{path} has no pad channels (all NaN: made from a schema version 1 dataset?); the twist, shear "
            "and centre-of-pressure features need them"
        )
    return {"counts": arr["tactile_counts"][valid], "pads": pads, "truth": truth}


def _held_pairs(t: dict[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """(mask over the grasps eq. 1 reads as held, eq. 1's classes)."""
    res = score_tactile(t["counts"])
    return ~res.failed & ~res.fell, res.cls


def _design(feats: dict[str, np.ndarray], rows: np.ndarray) -> np.ndarray:
    return np.column_stack([np.log1p(np.abs(feats[k][rows])) for k in FEATURES])


def fit_combination(t: dict[str, np.ndarray], l2: float = 0.01) -> dict:
    """Logistic regression for slippery among eq. 1-held grasps with a slippery or stable truth."""
    from scipy.optimize import minimize

    held, _ = _held_pairs(t)
    rows = held & (t["truth"] >= GraspClass.SLIPPERY)
    x = _design(features(t["counts"], t["pads"]), rows)
    y = (t["truth"][rows] == GraspClass.SLIPPERY).astype(np.float64)
    if y.sum() == 0 or y.sum() == len(y):
        raise InputError("the --fit trials need held grasps of both truth classes, slippery and stable")
    mu, sd = x.mean(axis=0), x.std(axis=0) + 1e-9
    xn = (x - mu) / sd

    def loss(w: np.ndarray) -> float:
        z = xn @ w[1:] + w[0]
        return float(np.sum(np.logaddexp(0.0, z) - y * z) + l2 * np.sum(w[1:] ** 2))

    w = minimize(loss, np.zeros(x.shape[1] + 1), method="L-BFGS-B").x
    return {"mean": mu, "std": sd, "bias": float(w[0]), "weights": w[1:]}


def combined_score(model: dict, feats: dict[str, np.ndarray], rows: np.ndarray) -> np.ndarray:
    return (_design(feats, rows) - model["mean"]) / model["std"] @ model["weights"] + model["bias"]


def evaluate(t: dict[str, np.ndarray], model: dict, recall: float) -> dict:
    """Per-feature AUCs, the combination's AUC and its oracle frontier on trials ``t``."""
    held, eq1_cls = _held_pairs(t)
    feats = features(t["counts"], t["pads"])
    rows = held & (t["truth"] >= GraspClass.SLIPPERY)
    is_slip = t["truth"] == GraspClass.SLIPPERY  # every truth-slippery grasp, held or not
    slip = is_slip[rows]
    score_held = combined_score(model, feats, held)
    score_rows = score_held[rows[held]]
    out = {
        "grasps": int(len(t["truth"])),
        "held_slippery_or_stable": int(rows.sum()),
        "held_slippery": int(slip.sum()),
        "truth_slippery": int(is_slip.sum()),
        "feature_auc": {k: roc_auc(slip, feats[k][rows]) for k in FEATURES},
    }
    # what a perfect slippery/stable rule on the held grasps would reach, eq. 1's failure and fall
    # calls kept: the slips eq. 1 calls falls cap the recall, its failure/fall errors the accuracy
    perfect = eq1_cls.copy()
    perfect[rows] = t["truth"][rows]
    n_slip = out["truth_slippery"]
    out["recall_ceiling"] = out["held_slippery"] / n_slip if n_slip else float("nan")
    out["accuracy_ceiling"] = float((perfect == t["truth"]).mean())
    out["combined_auc"] = roc_auc(slip, score_rows)
    best = None
    for th in np.unique(score_held):
        cls = eq1_cls.copy()
        cls[held] = np.where(score_held >= th, GraspClass.SLIPPERY, GraspClass.STABLE)
        rec = float((cls[is_slip] == GraspClass.SLIPPERY).mean()) if is_slip.any() else float("nan")
        acc = float((cls == t["truth"]).mean())
        if rec >= recall and (best is None or acc > best["accuracy"]):
            best = {"accuracy": acc, "slippery_recall": rec, "threshold": float(th)}
    out["oracle_frontier"] = best
    out["_roc"] = {
        "eq. 1": roc_points(slip, feats["eq1_slip_x"][rows]),
        "twist variant": roc_points(slip, feats["twist_variant_slip_x"][rows]),
        "combined": roc_points(slip, score_rows),
    }
    return out


def main(argv: list[str] | None = None) -> int:
    p = Parser(prog=PROG, description=__doc__.split("\n\n")[0])
    p.add_argument("--fit", required=True, metavar="NPZ", help="trials.npz the combination is fitted on")
    p.add_argument("--test", nargs="+", required=True, metavar="NPZ", help="trials.npz files it is scored on")
    p.add_argument("--recall", type=float, default=0.8, help="slippery recall the frontier must keep (default 0.8)")
    p.add_argument("--out", default="results/slip_separability", help="output folder")
    a = p.parse_args(argv)
    if not 0.0 < a.recall <= 1.0:
        p.error(f"--recall must be in (0, 1], got {a.recall}")

    def body() -> int:
        out = check_dir(a.out)
        same = [t for t in a.test if Path(t).resolve() == Path(a.fit).resolve()]
        if same:
            raise InputError(f"--test {same[0]} is the --fit file: its figures are in-sample and are reported anyway")
        fit = load_trials(a.fit)
        tests = {str(t): load_trials(t) for t in a.test}
        model = fit_combination(fit)
        res = {"fit": str(a.fit), "recall": a.recall, "files": {}}
        for name, t in {str(a.fit): fit, **tests}.items():
            r = evaluate(t, model, a.recall)
            r["in_sample"] = name == str(a.fit)
            res["files"][name] = r
            fr = r["oracle_frontier"]
            best_single = max(r["feature_auc"].items(), key=lambda kv: -1 if np.isnan(kv[1]) else kv[1])
            print(
                f"{name}{' (the fit set: in-sample)' if r['in_sample'] else ''}: {r['grasps']} grasps, {r['held_slippery']} of {r['held_slippery_or_stable']} held ones "
                f"slippery; best single feature {best_single[0]} AUC {best_single[1]:.3f}; combined AUC "
                f"{r['combined_auc']:.3f}; oracle frontier at slippery recall >= {a.recall:g}: "
                + (f"accuracy {fr['accuracy']:.3f} (recall {fr['slippery_recall']:.2f})" if fr else "none reaches it")
            )
        res["model"] = {
            "features": list(FEATURES),
            "mean": model["mean"].tolist(),
            "std": model["std"].tolist(),
            "bias": model["bias"],
            "weights": model["weights"].tolist(),
        }
        curves = {name: r.pop("_roc") for name, r in res["files"].items()}
        with staged_dir(out) as tmp:  # both files or neither
            (tmp / "slip_separability.json").write_text(json.dumps(res, indent=2) + "\n")
            plot_roc(tmp / "roc.png", curves, a.recall, str(a.fit))
        print(f"wrote {out / 'slip_separability.json'} and {out / 'roc.png'}")
        return 0

    return run_guarded(PROG, body)


if __name__ == "__main__":
    raise SystemExit(main())
