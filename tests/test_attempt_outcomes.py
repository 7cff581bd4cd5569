"""Where Table I's attempts go (benchmarks/attempt_outcomes.py): each outcome from the attempt's
fields, the table's shares, the grouped invalid reasons and the plot."""

from __future__ import annotations

import pytest

from bayesgrasp.benchmarks.attempt_outcomes import (
    OUTCOMES,
    invalid_reason,
    invalid_reasons,
    markdown,
    outcome,
    outcome_rows,
    plot,
)
from bayesgrasp.benchmarks.table1 import Attempt


def _a(policy="bayesian", score=0.9, success=True, grasped="box", valid=True, note="", target="box", set_name="known"):
    return Attempt(set_name, 0, policy, target, 1.0, 2.0, 0.0, score, success, bool(grasped), valid, note, grasped)


@pytest.mark.parametrize(
    ("attempt", "want"),
    [
        (_a(), "success"),
        (_a(score=0.7, success=False), "slipped"),
        (_a(score=0.3, success=False), "fell"),
        (_a(score=0.0, success=False), "not lifted"),
        (_a(score=0.0, success=False, grasped=""), "empty close"),
        (_a(score=0.95, success=False, grasped="cylinder"), "neighbour"),
        (_a(valid=False, note="object speed 15.7 m/s exceeds 10 m/s during shake_2"), "invalid"),
    ],
)
def test_each_outcome(attempt, want):
    assert outcome(attempt) == want


def test_rows_markdown_reasons_and_plot(tmp_path):
    attempts = [
        _a(),
        _a(),
        _a(score=0.7, success=False),
        _a(score=0.0, success=False, grasped=""),
        _a(valid=False, note="object speed 15.7 m/s exceeds 10 m/s during shake_2"),
        _a(valid=False, note="object speed 29.6 m/s exceeds 10 m/s during shake_2"),
        _a(policy="vision_based", score=0.95, success=False, grasped="cylinder"),
    ]
    rows = {r["policy"]: r for r in outcome_rows(attempts)}
    b = rows["bayesian"]
    assert b["attempts"] == 6 and b["success"] == 2 and b["slipped"] == 1 and b["empty close"] == 1
    assert b["invalid"] == 2 and sum(b[k] for k in OUTCOMES) == 6
    assert b["success %"] == pytest.approx(100 * 2 / 6)
    assert rows["vision_based"]["neighbour"] == 1
    assert invalid_reason("object speed 15.7 m/s exceeds 10 m/s during shake_2") == (
        "object speed N m/s exceeds N m/s during shake_N"
    )
    assert invalid_reasons(attempts) == {"object speed N m/s exceeds N m/s during shake_N": 2}
    md = markdown(attempts)
    assert "| known | bayesian | 6 | 33 % (2) | 17 % (1) |" in md
    assert "Invalid attempts: 2 of 7 (28.6 %):" in md and "- 2 x object speed N m/s" in md
    path = tmp_path / "outcomes.png"
    plot(attempts, path)
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and path.stat().st_size > 5000
