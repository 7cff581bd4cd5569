"""The area under the ROC curve, once for the package (NumPy only).

``roc_auc`` is the Mann-Whitney U statistic over the two classes, with mid-ranks for tied scores
(a tie between a positive and a negative counts one half): the probability that a random
positive scores above a random negative. The learning stack's classification figures
(``bayesgrasp.learning.metrics``) and the slip-separability benchmark use it.

The mid-ranks are those of ``scipy.stats.rankdata(..., method="average")``, computed here with
NumPy so that the base install's benchmarks need no more than ``bayesgrasp.core``; ranks are
integers or halves, exact in float64, so the sum and the AUC are the same bits as before.
"""

from __future__ import annotations

import numpy as np


def mid_ranks(values: np.ndarray) -> np.ndarray:
    """(N,) float64 ranks 1..N of ``values`` (N,), tied values sharing the mean of their ranks."""
    v = np.asarray(values, dtype=np.float64).ravel()
    order = np.argsort(v, kind="stable")
    sorted_v = v[order]
    new_group = np.concatenate(([True], sorted_v[1:] != sorted_v[:-1])) if len(v) else np.zeros(0, bool)
    group = np.cumsum(new_group) - 1
    starts = np.flatnonzero(new_group)
    ends = np.append(starts[1:], len(v))  # one past each group's last position
    mean_rank = (starts + 1 + ends) / 2.0  # mean of the 1-based ranks start+1 .. end
    ranks = np.empty(len(v), dtype=np.float64)
    ranks[order] = mean_rank[group]
    return ranks


def roc_auc(labels: np.ndarray, scores: np.ndarray) -> float:
    """Area under the ROC curve of ``scores`` (N,) for the boolean (or 0/1) ``labels`` (N,), in
    [0, 1] (0.5 for scores that do not separate); NaN when either class is empty."""
    labels = np.asarray(labels).astype(bool)
    n_pos, n_neg = int(labels.sum()), int((~labels).sum())
    if n_pos == 0 or n_neg == 0:
        return float("nan")
    ranks = mid_ranks(scores)
    return float((ranks[labels].sum() - n_pos * (n_pos + 1) / 2) / (n_pos * n_neg))
