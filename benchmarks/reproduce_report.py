"""report.md of ``bayesgrasp reproduce``: one small function per section, each taking the typed
summary of the stage it reports (issue 26).

Each stage hands the report a frozen summary read back from the one file the stage writes
(``from_json``; ``to_json`` writes the same fields): ``DatasetSummary`` from dataset/info.json,
``EvalSummary`` from eval_*/report.json, ``MetricSummary`` from metric/summary.json, the whole
``Table1Result`` from table1/table1_result.json (its tables, paired tests and outcomes are
rendered again, not cut out of table1.md), and the candidate-ceiling summaries. ``ReportInputs``
holds the run: preset, seed, stage folders, times, reuse and keys.
"""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass, field
from pathlib import Path

from bayesgrasp.benchmarks.table1 import Table1Result
from bayesgrasp.core.constants import CLASS_NAMES
from bayesgrasp.core.formatting import num, pct
from bayesgrasp.core.version import package_version

CEILING_SETS = ("known", "novel")


def _pc(x) -> str:
    return pct(x, suffix=" %")


def _load(path: Path):
    """The JSON of ``path``, or None when the stage did not write it."""
    return json.loads(path.read_text()) if path.is_file() else None


@dataclass(frozen=True)
class _Summary:
    """A frozen stage summary: ``to_json`` and ``from_json`` of its fields."""

    def to_json(self) -> str:
        from bayesgrasp.core.outputs import strict_json

        return strict_json(dataclasses.asdict(self))

    @classmethod
    def from_json(cls, text: str):
        return cls.from_dict(json.loads(text))

    @classmethod
    def from_dict(cls, d: dict):
        names = {f.name for f in dataclasses.fields(cls)}
        return cls(**{k: v for k, v in d.items() if k in names})


@dataclass(frozen=True)
class DatasetSummary(_Summary):
    """The dataset stage (``datagen.info.dataset_info``, info.json): grasps, valid ones, classes per object."""

    n_grasps: int | None = None
    n_valid: int | None = None
    counts: dict = field(default_factory=dict)  # object -> class name -> grasps


@dataclass(frozen=True)
class HoldoutSummary(_Summary):
    """One leave-one-object-out training (``training.HoldoutAccuracy``)."""

    object_name: str
    test_accuracy: float | None = None
    n_test: int = 0
    balanced_accuracy: float | None = None
    auc: float | None = None
    majority_accuracy: float | None = None


@dataclass(frozen=True)
class EvalSummary(_Summary):
    """An evaluation stage (``training.evaluate``'s report.json): known-split figures, holdouts, means."""

    train_accuracy: float | None = None
    test_accuracy: float | None = None
    n_train: int = 0
    n_test: int = 0
    test: dict = field(default_factory=dict)  # classification_figures of the known test split
    holdout: tuple[HoldoutSummary, ...] = ()
    holdout_mean: float | None = None
    holdout_balanced_mean: float | None = None
    holdout_auc_mean: float | None = None
    holdout_majority_mean: float | None = None
    paper_holdout_mean: float | None = None

    @classmethod
    def from_dict(cls, d: dict) -> EvalSummary:
        s = super().from_dict(d)
        return dataclasses.replace(s, holdout=tuple(HoldoutSummary.from_dict(h) for h in d.get("holdout", ())))


@dataclass(frozen=True)
class MetricSummary(_Summary):
    """The metric-consistency stage (summary.json): the Spearman correlation with Hogan's metric."""

    spearman_rho: float | None = None  # None: undefined (NaN)


@dataclass(frozen=True)
class ReportInputs:
    """What the report is made of: the run and the folders of its stages."""

    out: Path
    preset: object  # reproduce.Preset
    seed: int
    dataset: Path
    evals: dict[str, Path]
    metric: Path
    table1: Path
    times: dict[str, float]
    reused: dict[str, bool]
    keys: dict[str, str]
    ceiling: Path | None = None


def header_lines(run: ReportInputs) -> list[str]:
    p = run.preset
    return [
        f"# bayesgrasp reproduce: preset `{p.name}`, seed {run.seed}, world `{p.world}`",
        "",
        "Every number is from this run; the paper's (Xue et al., real UR5 + TakkStrip) stands beside it.",
        f"Preset: `{json.dumps(p.to_dict())}`.",
        "",
    ]


def verdict_lines(t1: Table1Result | None) -> list[str]:
    """The paired tests of Bayesian Grasp against the vision baseline, and the tactile headroom."""
    from bayesgrasp.core.stats import ALPHA

    lines = ["## Verdict: does Bayesian Grasp beat the vision baseline? (Table I, paired)", ""]
    tests = t1.paired_tests() if t1 is not None else []
    if not tests:
        return lines + ["- (no paired comparison: the learned policies did not run)", ""]
    for t in tests:
        lines.append(
            f"- {t.set_name} set, {t.policy} vs {t.against}: {_pc(t.rate_policy)} vs "
            f"{_pc(t.rate_against)} on {t.n_pairs} paired scenes (only {t.policy}: {t.only_policy}, "
            f"only {t.against}: {t.only_against}), McNemar exact p = {t.p_value:.3g}: "
            f"**{t.verdict}** at {ALPHA}"
        )
    lines += [
        "",
        "What a stability label can win at most (the vision baseline's attempts that held the target but "
        "slipped or fell; the sample size that would detect that gain):",
        "",
    ]
    lines += [f"- {t.headroom_line()}" for t in tests if t.policy == "bayesian"]
    return lines + [""]


def ceiling_lines(ceiling: Path | None, models: Path, seed: int = 0) -> list[str]:
    """The report's paragraph on the in-window ceiling (``ceiling`` stage; when it was skipped, the
    command that measures it with the run's ``models``)."""
    from bayesgrasp.benchmarks.candidate_ceiling import MEASURES

    head = (
        "How much the policy structure allows (the in-window ceiling: all 54 candidates of the window Bayesian "
        "Grasp chose, simulated; success = score > 0.85 on the target; scenes of the benchmark's own seeds):"
    )
    if ceiling is None:
        return [
            head,
            "",
            "- not run in this preset (54 trials a scene); per set: `python -m bayesgrasp.benchmarks.candidate_ceiling "
            f"--models {models} --scenes 60 --seed {seed} --set SET --out {models.parent / 'ceiling' / 'SET'}` "
            "(SET: known, novel)",
            "",
        ]
    lines = [head, ""]
    for set_name in CEILING_SETS:
        s = (_load(ceiling / set_name / "candidate_ceiling.json") or {}).get("summary")
        if not s:
            continue
        parts = [
            f"{m.replace('_', ' ')} {_pc(s[m]['rate'])} [{100 * s[m]['wilson'][0]:.0f}-{100 * s[m]['wilson'][1]:.0f}]"
            for m in MEASURES
        ]
        lines.append(
            f"- {set_name} set, {s['best']['n']} scenes: " + ", ".join(parts) + f"; headroom {_pc(s['headroom'])}"
        )
    return lines + [""]


def dataset_lines(ds: DatasetSummary, folder: Path, out: Path) -> list[str]:
    n, nv = ds.n_grasps, ds.n_valid
    lines = [
        "## 1. VPT dataset (Sec. III.B)",
        "",
        f"{n if n is not None else '?'} grasps on the 5 known objects, {nv if nv is not None else '?'} valid "
        "(paper: 5 x 300, 3000 after the 180 deg augmentation, which the reader applies here too).",
    ]
    if ds.counts:
        classes = CLASS_NAMES
        lines += ["", "| object | " + " | ".join(classes) + " |", "|---|" + "---|" * len(classes)]
        for obj, cc in ds.counts.items():
            lines.append(f"| {obj} | " + " | ".join(str(cc.get(c, 0)) for c in classes) + " |")
        tot = {c: sum(cc.get(c, 0) for cc in ds.counts.values()) for c in classes}
        lines += ["| **all** | " + " | ".join(str(tot[c]) for c in classes) + " |", ""]
    lines += [f"![{png.stem}]({png.relative_to(out)})" for png in sorted((folder / "plots").glob("*.png"))]
    return lines + [""]


def accuracy_lines(evals: dict[str, EvalSummary], folders: dict[str, Path], out: Path, paper: dict) -> list[str]:
    """The SCG's known-split and leave-one-out table beside the paper's; the baseline's and GRE's line."""
    rep = evals["scg"]
    ref = paper.get("classification_accuracy", {})
    known, loo = ref.get("known_objects", {}), ref.get("leave_one_object_out_test", {})
    t = rep.test or {}
    lines = [
        "## 2. Classification of the SCG (Sec. V.B)",
        "",
        "Label: score > 0.85. *balanced* is the mean recall of the two classes (0.5 for a constant answer), "
        "AUC the ROC area of P(stable), *majority* the accuracy of always answering the training set's "
        "majority class. Leave-one-out tests on every grasp aimed at the held-out object, misses included, "
        "after training on grasps whose patch never shows it.",
        "",
        "| split | accuracy | balanced | AUC | majority | samples | paper accuracy |",
        "|---|---|---|---|---|---|---|",
        f"| known objects, train | {_pc(rep.train_accuracy)} | | | | {rep.n_train} | {_pc(known.get('train'))} |",
        f"| known objects, test | {_pc(rep.test_accuracy)} | {num(t.get('balanced_accuracy'))} | "
        f"{num(t.get('auc'))} | {_pc(t.get('majority_accuracy'))} | {rep.n_test} | {_pc(known.get('test'))} |",
    ]
    for h in rep.holdout:
        lines.append(
            f"| held out: {h.object_name} | {_pc(h.test_accuracy)} | {num(h.balanced_accuracy)} | "
            f"{num(h.auc)} | {_pc(h.majority_accuracy)} | {h.n_test} | {_pc(loo.get(h.object_name))} |"
        )
    if rep.holdout:
        lines.append(
            f"| **leave-one-out mean** | {_pc(rep.holdout_mean)} | {num(rep.holdout_balanced_mean)} | "
            f"{num(rep.holdout_auc_mean)} | {_pc(rep.holdout_majority_mean)} | | {_pc(rep.paper_holdout_mean)} |"
        )
    lines.append("")
    for m in ("vision", "gre"):
        r = evals[m]
        tt = r.test or {}
        lines.append(
            f"{m}: known-split train {_pc(r.train_accuracy)}, test {_pc(r.test_accuracy)} "
            f"(balanced {num(tt.get('balanced_accuracy'))}, AUC {num(tt.get('auc'))}, majority "
            f"{_pc(tt.get('majority_accuracy'))}; the paper gives none)."
        )
    lines.append("")
    for m in ("scg", "vision", "gre"):
        png = folders[m] / "known" / "history.png"
        if png.exists():
            lines.append(f"![{m} training]({png.relative_to(out)})")
    return lines + [""]


def metric_lines(summary: MetricSummary, folder: Path, out: Path) -> list[str]:
    rho = summary.spearman_rho
    lines = [
        "## 3. Metric consistency (Sec. V.A)",
        "",
        f"Spearman's rank correlation of our metric with Hogan's: {'-' if rho is None else f'{rho:.3f}'} "
        "(the paper shows the agreement as Fig. 7, without a number).",
    ]
    lines += [f"![{png.stem}]({png.relative_to(out)})" for png in sorted(folder.rglob("*.png"))]
    lines += [f"- [{f.name}]({f.relative_to(out)})" for f in sorted(folder.rglob("*.csv"))]
    return lines + [""]


def table1_lines(t1: Table1Result | None, folder: Path, out: Path) -> list[str]:
    """Table I's sections (the same text as table1.md, under the report's own heading) and plots."""
    from bayesgrasp.benchmarks.table1.report import sections

    lines = ["## 4. Table I in simulation (Sec. V.D)", ""]
    lines += [sections(t1) if t1 is not None else "", f"![table1]({(folder / 'table1.png').relative_to(out)})", ""]
    if (folder / "table1_outcomes.png").exists():
        lines += [f"![where the attempts go]({(folder / 'table1_outcomes.png').relative_to(out)})", ""]
    return lines


def stage_lines(times: dict[str, float], reused: dict[str, bool]) -> list[str]:
    lines = ["## Stages", "", "| stage | seconds | reused |", "|---|---|---|"]
    return lines + [f"| {k} | {v:.0f} | {'yes' if reused.get(k) else 'no'} |" for k, v in times.items()]


def provenance_lines() -> list[str]:
    from bayesgrasp.core.provenance import float_path, package_versions

    fp = float_path()
    return [
        "",
        f"Package versions: `{json.dumps(package_versions())}`",
        "",
        f"Floating-point path: `{fp['float_path_id']}` ({fp['cpu']}, {fp['simd_level']}, FMA {fp['fma']}, "
        f"{fp['libc']}). The same seed gives the same dataset bytes and Table I attempts on the same path; "
        "on another CPU type the simulation's classes and figures agree within the tolerances the README "
        "states (What is deterministic where).",
        "",
    ]


def write_report(run: ReportInputs) -> Path:
    """report.md and reproduce_config.json in ``run.out``, from the stages' summaries."""
    from bayesgrasp.core.outputs import atomic_write_text
    from bayesgrasp.core.paper import paper_table1

    t1_json = run.table1 / "table1_result.json"
    t1 = Table1Result.from_json(t1_json.read_text()) if t1_json.is_file() else None
    evals = {m: EvalSummary.from_dict(_load(f / "report.json") or {}) for m, f in run.evals.items()}
    lines = header_lines(run)
    lines += verdict_lines(t1)
    lines += ceiling_lines(run.ceiling, run.out / "models", run.seed)
    lines += dataset_lines(DatasetSummary.from_dict(_load(run.dataset / "info.json") or {}), run.dataset, run.out)
    lines += accuracy_lines(evals, run.evals, run.out, paper_table1())
    lines += metric_lines(MetricSummary.from_dict(_load(run.metric / "summary.json") or {}), run.metric, run.out)
    lines += table1_lines(t1, run.table1, run.out)
    lines += stage_lines(run.times, run.reused)
    lines += provenance_lines()
    path = atomic_write_text(run.out / "report.md", "\n".join(lines))
    doc = {"preset": run.preset.to_dict(), "seed": run.seed, "bayesgrasp_version": package_version()}
    atomic_write_text(run.out / "reproduce_config.json", json.dumps({**doc, "stage_keys": run.keys}, indent=2))
    return path
