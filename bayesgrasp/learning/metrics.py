"""Classification figures of a binary classifier: accuracy, balanced accuracy, ROC AUC, loss,
and the majority-class baseline beside them.

``roc_auc`` is the package's one ROC AUC (``bayesgrasp.core.roc``, NumPy only), re-exported here.
"""

from __future__ import annotations

import numpy as np
import torch

from bayesgrasp.core.roc import roc_auc

__all__ = ["classification_figures", "roc_auc"]


def classification_figures(labels: np.ndarray, logits: torch.Tensor, majority_class: int | None = None) -> dict:
    """Accuracy, balanced accuracy (mean recall of the two classes; 0.5 for a constant guess),
    ROC AUC of P(label 1), mean cross-entropy, the sizes, and the accuracy of always answering
    ``majority_class`` (the training set's majority; default the test set's own)."""
    labels = np.asarray(labels, dtype=np.int64)
    n = len(labels)
    if n == 0:
        nan = float("nan")
        return {
            "n": 0,
            "n_positive": 0,
            "accuracy": nan,
            "balanced_accuracy": nan,
            "auc": nan,
            "loss": nan,
            "majority_class": majority_class,
            "majority_accuracy": nan,
        }
    pred = logits.argmax(1).numpy()
    p1 = torch.softmax(logits, 1)[:, 1].numpy()
    recalls = [float(np.mean(pred[labels == c] == c)) for c in (0, 1) if np.any(labels == c)]
    if majority_class is None:
        majority_class = int(labels.mean() > 0.5)
    loss = float(torch.nn.functional.cross_entropy(logits, torch.from_numpy(labels)))
    return {
        "n": n,
        "n_positive": int(labels.sum()),
        "accuracy": float(np.mean(pred == labels)),
        "balanced_accuracy": float(np.mean(recalls)),
        "auc": roc_auc(labels, p1),
        "loss": loss,
        "majority_class": int(majority_class),
        "majority_accuracy": float(np.mean(labels == majority_class)),
    }
