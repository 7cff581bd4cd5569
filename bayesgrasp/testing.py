"""Helpers for a lab's own tests (pytest): check metric behaviour against recorded expectations.

Record once (``bayesgrasp metric INPUT --record metric_expected.json``, or
``record_metric``), commit the file, and check it in a test::

    from bayesgrasp.testing import assert_metric

    def test_our_grasps_keep_their_labels():
        assert_metric(our_tactile_images(), "metric_expected.json")

``assert_metric`` fails with the report of every image that moved (index, old and new class
and score, both tactile images with the changed counts marked) and a one-line summary;
``check_metric`` returns that result (``.ok``, ``.moved``, ``.report()``) instead. The logic is
``bayesgrasp.core.expectations``, the same that ``bayesgrasp metric --expect`` runs.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from bayesgrasp.core.expectations import (
    DEFAULT_SCORE_TOL,
    MetricCheck,
    Moved,
    check_metric,
    load_expectations,
    record_metric,
)
from bayesgrasp.core.metric import MetricConfig

__all__ = [
    "DEFAULT_SCORE_TOL",
    "MetricCheck",
    "Moved",
    "assert_metric",
    "check_metric",
    "load_expectations",
    "record_metric",
]


def assert_metric(
    images: Any,
    expected: dict | str | Path,
    score_tol: float = DEFAULT_SCORE_TOL,
    config: MetricConfig | None = None,
) -> MetricCheck:
    """``check_metric``, raising ``AssertionError`` with its report when an image moved."""
    result = check_metric(images, expected, score_tol=score_tol, config=config)
    if not result.ok:
        raise AssertionError(result.report())
    return result
