"""Evaluation of a classifier kind as the paper does it (Sec. V.B): the known-object split, then
one training per held-out object, with the paper's numbers beside (SCG only), as a table and JSON.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np

from bayesgrasp.core.errors import UnknownNameError
from bayesgrasp.core.formatting import num, pct
from bayesgrasp.core.paper import paper_holdout_accuracy, paper_known_accuracy
from bayesgrasp.learning import networks, vpt
from bayesgrasp.learning.checkpoints import summary_json
from bayesgrasp.learning.fitting import train
from bayesgrasp.learning.train_config import TrainConfig

PAPER_KNOWN_ACCURACY = paper_known_accuracy()
"""Paper Sec. V.B, SCG (score > 0.85) on the known objects (``bayesgrasp.core.paper``)."""

PAPER_HOLDOUT_ACCURACY = paper_holdout_accuracy()
"""Paper Sec. V.B, SCG leave-one-object-out test accuracy (``bayesgrasp.core.paper``)."""


@dataclasses.dataclass(frozen=True)
class HoldoutAccuracy:
    """Leave-one-object-out result: trained without ``object_name``, tested on every grasp aimed at it.

    ``balanced_accuracy`` is the mean recall of the two classes (0.5 for a constant answer);
    ``auc`` the ROC AUC of P(label 1); ``majority_accuracy`` the accuracy of always answering
    the training set's majority class; ``positive_rate`` the share of label 1 in the test set.
    """

    object_name: str
    test_accuracy: float
    n_train: int
    n_test: int
    paper: float | None
    balanced_accuracy: float = float("nan")
    auc: float = float("nan")
    majority_accuracy: float = float("nan")
    positive_rate: float = float("nan")


def _pct(x) -> str:
    return pct(x, width=3, suffix="%", missing="   -")


def _num(x) -> str:
    return num(x, missing="   -")


def _nanmean(values) -> float | None:
    v = [x for x in values if x is not None and not math.isnan(x)]
    return float(np.mean(v)) if v else None


@dataclasses.dataclass(frozen=True)
class EvaluationReport:
    """Classification figures of one model kind, with the paper's numbers beside (SCG only).

    ``test`` holds ``classification_figures`` of the known-object test set (accuracy,
    balanced accuracy, AUC, majority-class baseline).
    """

    model_kind: str
    train_accuracy: float
    test_accuracy: float
    paper_train: float | None
    paper_test: float | None
    holdout: tuple[HoldoutAccuracy, ...]
    n_train: int = 0
    n_test: int = 0
    test: dict = dataclasses.field(default_factory=dict)

    @property
    def holdout_mean(self) -> float | None:
        """Mean leave-one-out test accuracy over the held-out objects (None without any)."""
        return _nanmean(h.test_accuracy for h in self.holdout)

    @property
    def holdout_balanced_mean(self) -> float | None:
        """Mean leave-one-out balanced accuracy over the held-out objects (None without any)."""
        return _nanmean(h.balanced_accuracy for h in self.holdout)

    @property
    def holdout_auc_mean(self) -> float | None:
        return _nanmean(h.auc for h in self.holdout)

    @property
    def holdout_majority_mean(self) -> float | None:
        return _nanmean(h.majority_accuracy for h in self.holdout)

    @property
    def paper_holdout_mean(self) -> float | None:
        """The paper's mean over the same objects, when it gives all of them (0.786 for its five)."""
        p = [h.paper for h in self.holdout]
        return float(np.mean(p)) if p and all(x is not None for x in p) else None

    def format_table(self) -> str:
        label = networks.model_kind(self.model_kind).label_rule.split(": ", 1)[-1]
        t = self.test or {}
        head = f"  {'':<34s}  acc.  bal.acc  AUC   majority  paper acc.  samples"
        lines = [
            f"{self.model_kind} classification ({label}); majority = always the training set's majority class",
            head,
            f"  {'known objects, train':<34s}  {_pct(self.train_accuracy)}  {'':7s}  {'':4s}  {'':8s}  "
            f"{_pct(self.paper_train)}       {self.n_train:7d}",
            f"  {'known objects, test':<34s}  {_pct(self.test_accuracy)}  {_num(t.get('balanced_accuracy')):>7s}  "
            f"{_num(t.get('auc')):>4s}  {_pct(t.get('majority_accuracy')):>8s}  {_pct(self.paper_test)}       "
            f"{self.n_test:7d}",
        ]
        for h in self.holdout:
            lines.append(
                f"  {'leave-one-out ' + h.object_name:<34s}  {_pct(h.test_accuracy)}  {_num(h.balanced_accuracy):>7s}  "
                f"{_num(h.auc):>4s}  {_pct(h.majority_accuracy):>8s}  {_pct(h.paper)}       {h.n_test:7d}"
            )
        if len(self.holdout) > 1:
            lines.append(
                f"  {'leave-one-out mean':<34s}  {_pct(self.holdout_mean)}  {_num(self.holdout_balanced_mean):>7s}  "
                f"{_num(self.holdout_auc_mean):>4s}  {_pct(self.holdout_majority_mean):>8s}  "
                f"{_pct(self.paper_holdout_mean)}"
            )
        return "\n".join(lines)

    def to_dict(self) -> dict:
        return {
            **dataclasses.asdict(self),
            "holdout_mean": self.holdout_mean,
            "holdout_balanced_mean": self.holdout_balanced_mean,
            "holdout_auc_mean": self.holdout_auc_mean,
            "holdout_majority_mean": self.holdout_majority_mean,
            "paper_holdout_mean": self.paper_holdout_mean,
        }


def evaluate(
    data: vpt.VPTData,
    model_kind: str,
    cfg: TrainConfig,
    out_dir: str | Path,
    holdout_objects: tuple[str, ...] | None = None,
    progress: bool = True,
) -> EvaluationReport:
    """Known-object train/test figures, then one training per held-out object (paper Sec. V.B).

    ``holdout_objects`` None: every object of the dataset; ``()``: none (known objects only). The
    names are checked before any training. Runs go to ``out_dir/known`` and
    ``out_dir/holdout_<object>``; the report to ``out_dir/report.json``. The paper's numbers are
    given for the SCG only.
    """
    networks.model_kind(model_kind)
    names = data.objects() if holdout_objects is None else tuple(holdout_objects)
    unknown = [n for n in names if n not in data.objects()]
    if unknown:
        raise UnknownNameError(
            f"holdout object {unknown[0]!r} is not in the dataset; valid: {', '.join(data.objects()) or '(none)'}"
        )
    out_dir = Path(out_dir)
    known = train(data, model_kind, cfg, out_dir / "known", progress=progress)
    is_scg = model_kind == "scg"
    rows = []
    for name in names:
        r = train(data, model_kind, cfg, out_dir / f"holdout_{name}", holdout_object=name, progress=progress)
        f = r.test_figures
        paper = PAPER_HOLDOUT_ACCURACY.get(name) if is_scg else None
        n_test = f.get("n", r.n_test)
        rows.append(
            HoldoutAccuracy(
                name,
                r.test_accuracy,
                r.n_train,
                r.n_test,
                paper,
                balanced_accuracy=f.get("balanced_accuracy", float("nan")),
                auc=f.get("auc", float("nan")),
                majority_accuracy=f.get("majority_accuracy", float("nan")),
                positive_rate=f.get("n_positive", 0) / n_test if n_test else float("nan"),
            )
        )
    report = EvaluationReport(
        model_kind=model_kind,
        train_accuracy=known.train_accuracy,
        test_accuracy=known.test_accuracy,
        paper_train=PAPER_KNOWN_ACCURACY["train"] if is_scg else None,
        paper_test=PAPER_KNOWN_ACCURACY["test"] if is_scg else None,
        holdout=tuple(rows),
        n_train=known.n_train,
        n_test=known.n_test,
        test=dict(known.test_figures),
    )
    doc = {**report.to_dict(), "config": dataclasses.asdict(cfg), "weights_source": known.weights_source}
    (out_dir / "report.json").write_text(summary_json(doc))
    return report
