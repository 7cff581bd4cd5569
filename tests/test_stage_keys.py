"""Stage keys of ``bayesgrasp reproduce`` cover the code a stage runs (benchmarks/sources.py).

A changed module changes the digest of exactly the stages whose entry modules import it
(transitively, imports inside functions included), a change of comments or formatting changes
none, and the package version is in every key. Changed code is a copy of the real module with
one more line, handed to the digest through ``SourceIndex.overrides``.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

from bayesgrasp.benchmarks import reproduce
from bayesgrasp.benchmarks.reproduce import STAGE_CODE, Pipeline, preset
from bayesgrasp.benchmarks.sources import SourceIndex, source_set


def _digests(index: SourceIndex) -> dict[str, str]:
    return {stage: source_set(entries, index).digest for stage, entries in STAGE_CODE.items()}


@pytest.fixture(scope="module")
def baseline() -> dict[str, str]:
    return _digests(SourceIndex())


def _changed(module: str, tmp_path: Path, extra: str) -> SourceIndex:
    src = Path(importlib.util.find_spec(module).origin)
    copy = tmp_path / src.name
    copy.write_text(src.read_text() + extra)
    return SourceIndex(overrides={module: copy})


@pytest.mark.parametrize(
    "module, reruns",
    [
        ("bayesgrasp.sim.tactile", {"dataset", "metric", "table1", "ceiling"}),  # physics: not the training code
        ("bayesgrasp.learning.training", {"eval", "table1", "ceiling"}),  # both load the networks through it
        ("bayesgrasp.datagen.sampling", {"dataset", "metric"}),  # imported inside a function by the metric
        ("bayesgrasp.core.metric", {"dataset", "eval", "metric", "table1", "ceiling"}),
        ("bayesgrasp.benchmarks.table1", {"table1", "ceiling"}),  # the ceiling uses Table I's cell and seeds
        ("bayesgrasp.benchmarks.candidate_ceiling", {"ceiling"}),
    ],
)
def test_a_changed_module_changes_the_digest_of_the_stages_that_run_it(baseline, tmp_path, module, reruns):
    after = _digests(_changed(module, tmp_path, "\n_CHANGED = 1\n"))
    assert {s for s in STAGE_CODE if after[s] != baseline[s]} == reruns


def test_comments_and_formatting_change_no_digest(baseline, tmp_path):
    after = _digests(_changed("bayesgrasp.sim.tactile", tmp_path, "\n\n# only a comment\n"))
    assert after == baseline


def test_the_source_set_names_the_modules_and_libraries(baseline):
    s = source_set(STAGE_CODE["eval"])
    assert "bayesgrasp.learning.networks" in s.modules and "bayesgrasp.sim.cell" not in s.modules
    assert "torch" in s.external and "python" in s.external
    assert s.data == ("bayesgrasp.core.paper:paper_table1.json",)  # the paper's accuracies, read by training
    assert "torch" not in source_set(STAGE_CODE["dataset"]).external


def test_every_stage_key_holds_the_package_version(tmp_path, monkeypatch):
    key = Pipeline(tmp_path, preset("tiny"), 0, False).stage_key("models", {}, ())
    monkeypatch.setattr(reproduce, "package_version", lambda: "99.0")
    assert Pipeline(tmp_path, preset("tiny"), 0, False).stage_key("models", {}, ()) != key
