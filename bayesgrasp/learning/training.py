"""Training, evaluation and checkpoints of the GRE, SCG and vision-baseline classifiers: one import
for all of it. Each part lives in a module named for what it holds, re-exported here so that
``from bayesgrasp.learning.training import ...`` keeps working:

- ``learning.splits``: train / validation / test splits of a VPT dataset (by grasp, by scene,
  leave-one-object-out): ``make_splits``, ``make_datasets``, ``split_name``, ``aimed_at``;
- ``learning.metrics``: ``classification_figures`` (accuracy, balanced accuracy, ROC AUC, loss,
  majority baseline) and ``roc_auc`` (``bayesgrasp.core.roc``);
- ``learning.fitting``: ``fit`` on given datasets with ``EarlyStopping``, ``train`` on a VPT
  dataset with its outputs (``model.pt``, ``config.json``, ``results.json``,
  ``history.csv`` / ``.png``),
  ``materialise``, ``predict``, ``class_weights``, ``recalibrate_batch_norm``;
- ``learning.checkpoints``: ``read_checkpoint``, ``load_checkpoint``, ``init_from_state``, the
  checkpoint format and the strict-JSON summaries (``no_nan``, ``summary_json``);
- ``learning.evaluation``: ``evaluate`` (known split and leave-one-object-out, paper Sec. V.B),
  ``EvaluationReport``, ``HoldoutAccuracy``.
"""

from __future__ import annotations

from bayesgrasp.learning.checkpoints import (
    CHECKPOINT_FORMAT,
    init_from_state,
    json_default,
    load_checkpoint,
    no_nan,
    read_checkpoint,
    save_checkpoint,
    summary_json,
)
from bayesgrasp.learning.evaluation import (
    PAPER_HOLDOUT_ACCURACY,
    PAPER_KNOWN_ACCURACY,
    EvaluationReport,
    HoldoutAccuracy,
    evaluate,
)
from bayesgrasp.learning.fitting import (
    EarlyStopping,
    EpochRecord,
    FitResult,
    TrainResult,
    as_float,
    class_weights,
    fit,
    materialise,
    predict,
    recalibrate_batch_norm,
    train,
    write_history,
)
from bayesgrasp.learning.metrics import classification_figures, roc_auc
from bayesgrasp.learning.splits import aimed_at, make_datasets, make_splits, split_name
from bayesgrasp.learning.train_config import MAX_EPOCHS, QUICK_PATCH_PX, TrainConfig

__all__ = [
    "CHECKPOINT_FORMAT",
    "MAX_EPOCHS",
    "PAPER_HOLDOUT_ACCURACY",
    "PAPER_KNOWN_ACCURACY",
    "QUICK_PATCH_PX",
    "EarlyStopping",
    "EpochRecord",
    "EvaluationReport",
    "FitResult",
    "HoldoutAccuracy",
    "TrainConfig",
    "TrainResult",
    "aimed_at",
    "as_float",
    "class_weights",
    "classification_figures",
    "evaluate",
    "fit",
    "init_from_state",
    "json_default",
    "load_checkpoint",
    "make_datasets",
    "make_splits",
    "materialise",
    "no_nan",
    "predict",
    "read_checkpoint",
    "recalibrate_batch_norm",
    "roc_auc",
    "save_checkpoint",
    "split_name",
    "summary_json",
    "train",
    "write_history",
]
