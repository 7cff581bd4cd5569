"""Recorded expectations of metric behaviour, and the check a lab's CI runs against them (issue 25).

A lab records once what eq. 1 says of its own grasps (``record_metric``: per tactile image its
class, score, fall row and slip x, with the image, the metric config and the package versions),
commits the JSON file, and checks it on every change (``check_metric``): a class that moved or a
score that moved by more than ``score_tol`` fails the check, and the report names each image that
moved with its old and new class and score and the two tactile images side by side (changed
counts marked ``*``), then a one-line summary. ``bayesgrasp metric INPUT --record F / --expect F``
and ``bayesgrasp.testing.check_metric`` (for pytest) use this module; ``record_trial`` /
``check_trial`` do the same for one simulated trial (``bayesgrasp trial ... --record / --expect``).

The metric config is part of what was recorded. ``check_metric(images, expected)`` scores with
the recorded config; ``config=`` scores with another one on purpose (a threshold under test) and
the report lists the fields that differ. Bad expectations (a missing or malformed file, another
kind of file, a count mismatch) raise ``InputError`` in one line.

NumPy and the standard library only (the core's rule).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from bayesgrasp.core.constants import CLASS_NAMES
from bayesgrasp.core.errors import InputError
from bayesgrasp.core.metric import DEFAULT_CONFIG, MetricConfig, score_tactile
from bayesgrasp.core.provenance import float_path, package_versions

FORMAT = "bayesgrasp-expectations"
VERSION = 1
KINDS = ("metric", "trial")

DEFAULT_SCORE_TOL = 1e-6
"""A metric check's default score tolerance: eq. 1 is deterministic arithmetic on the counts, so
the same images and config give the same scores to the last bits; 1e-6 only forgives rounding."""

TRIAL_SCORE_TOL = 0.01
TRIAL_COUNT_TOL = 4
TRIAL_TRUTH_TOL = 0.5
"""A trial check's default tolerances (score; raw counts per cell; truth floats in deg, mm,
mm/s): the floors of the project's own golden trials. On the floating-point path the record was
made on a trial repeats bit for bit; elsewhere a borderline grasp may move more
(docs/design-notes/metric_validation.md)."""


# --------------------------------------------------------------------------- recording
def _metric_rows(images: np.ndarray, config: MetricConfig) -> list[dict]:
    r = score_tactile(images, config)
    score, cls = np.atleast_1d(r.score), np.atleast_1d(r.cls)
    fall, slip = np.atleast_1d(r.fall_row), np.atleast_1d(r.slip_x)
    return [
        {
            "class": CLASS_NAMES[int(cls[k])],
            "score": float(score[k]),
            "fall_row": int(fall[k]),
            "slip_x": float(slip[k]),
        }
        for k in range(len(score))
    ]


def _as_images(images: Any) -> np.ndarray:
    arr = np.asarray(images, dtype=float)
    if arr.shape == (5, 5):
        arr = arr[None]
    if arr.ndim != 3 or arr.shape[1:] != (5, 5):
        raise InputError(f"tactile images must have shape (5, 5) or (N, 5, 5), got {arr.shape}")
    return arr


def _header(kind: str, source: str) -> dict:
    return {
        "format": FORMAT,
        "version": VERSION,
        "kind": kind,
        "source": source,
        "package_versions": package_versions(),
        "float_path": float_path(),
    }


def record_metric(images: Any, config: MetricConfig = DEFAULT_CONFIG, source: str = "", index: Any = None) -> dict:
    """The expectations of ``images`` (N, 5, 5) [counts] under ``config``, as a JSON-ready dict.

    ``index``: the images' own numbers (a dataset's row numbers; default 0..N-1), shown in reports."""
    arr = _as_images(images)
    rows = _metric_rows(arr, config)
    idx = list(range(len(arr))) if index is None else [int(i) for i in index]
    if len(idx) != len(arr):
        raise InputError(f"index has {len(idx)} entries for {len(arr)} images")
    return {
        **_header("metric", source),
        "metric_config": config.to_dict(),
        "count": len(arr),
        "images": [{"index": i, "tactile_counts": _counts_list(img), **row} for i, img, row in zip(idx, arr, rows)],
    }


def _counts_list(img: np.ndarray) -> list[list[float | int]]:
    return [[int(v) if float(v).is_integer() else float(v) for v in row] for row in img]


# --------------------------------------------------------------------------- reading
def load_expectations(path: str | Path, kind: str) -> dict:
    """Read and check an expectations file of ``kind`` ("metric" or "trial"); InputError in one
    line for a missing, unreadable or malformed file, or one of another kind."""
    path = Path(path)
    if not path.is_file():
        raise InputError(f"expectations file not found: {str(path)!r}")
    try:
        doc = json.loads(path.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise InputError(f"{str(path)!r} is not valid JSON: {exc}") from None
    return check_expectations(doc, kind, str(path))


def check_expectations(doc: Any, kind: str, where: str = "expectations") -> dict:
    """``doc`` if it is a well-formed expectations document of ``kind``, else InputError."""
    if not isinstance(doc, dict) or doc.get("format") != FORMAT:
        raise InputError(f'{where!r} is not a bayesgrasp expectations file (no "format": {FORMAT!r})')
    if doc.get("version") != VERSION:
        raise InputError(f"{where!r}: expectations version {doc.get('version')!r} is not supported (only {VERSION})")
    if doc.get("kind") != kind:
        raise InputError(
            f"{where!r} holds {doc.get('kind')!r} expectations; this check needs {kind!r} ones "
            f"(recorded by `bayesgrasp {kind} ... --record`)"
        )
    try:
        MetricConfig.from_dict(doc["metric_config"])
        if kind == "metric":
            images = doc["images"]
            if not isinstance(images, list) or doc["count"] != len(images):
                raise ValueError(f"count {doc.get('count')!r} does not match {len(images)} recorded images")
            for k, e in enumerate(images):
                _check_entry(e, k)
        else:
            _check_entry(doc["result"], 0)
            if not isinstance(doc["trial"], dict) or not isinstance(doc["result"]["truth"], dict):
                raise ValueError("trial and result.truth must be objects")
    except InputError as exc:
        raise InputError(f"{where!r}: recorded metric config: {exc}") from None
    except (KeyError, TypeError, ValueError) as exc:
        what = f"missing key {exc}" if isinstance(exc, KeyError) else str(exc)
        raise InputError(f"{where!r} is malformed: {what}") from None
    return doc


def _check_entry(e: Any, k: int) -> None:
    if not isinstance(e, dict):
        raise ValueError(f"entry {k} is not an object")
    if e["class"] not in CLASS_NAMES:
        raise ValueError(f"entry {k}: class {e['class']!r} is not one of {', '.join(CLASS_NAMES)}")
    if np.asarray(e["tactile_counts"], dtype=float).shape != (5, 5):
        raise ValueError(f"entry {k}: tactile_counts is not 5 x 5")
    for key in ("score", "slip_x"):
        if not isinstance(e[key], (int, float)) or isinstance(e[key], bool) or not math.isfinite(e[key]):
            raise ValueError(f"entry {k}: {key} {e[key]!r} is not a finite number")
    if not isinstance(e["fall_row"], int):
        raise ValueError(f"entry {k}: fall_row {e['fall_row']!r} is not an integer")


def config_difference(recorded: dict, config: MetricConfig) -> list[str]:
    """'field recorded -> now' for each metric config field that differs."""
    now = config.to_dict()
    return [f"{k} {recorded.get(k)!r} -> {now[k]!r}" for k in now if recorded.get(k) != now[k]]


# --------------------------------------------------------------------------- checking
@dataclass(frozen=True)
class Moved:
    """One image whose class moved, or whose score moved beyond the tolerance."""

    index: int
    old_class: str
    new_class: str
    old_score: float
    new_score: float
    old_counts: tuple[tuple[float, ...], ...]
    new_counts: tuple[tuple[float, ...], ...]

    @property
    def class_moved(self) -> bool:
        return self.old_class != self.new_class

    def describe(self) -> str:
        what = (
            f"class {self.old_class} -> {self.new_class}"
            if self.class_moved
            else f"class {self.new_class} kept, score moved"
        )
        head = f"image {self.index}: {what}, score {self.old_score:.4f} -> {self.new_score:.4f}"
        return head + "\n" + image_diff(self.old_counts, self.new_counts)


def image_diff(want, got) -> str:
    """The expected and the new 5 x 5 tactile image side by side; changed counts marked ``*``."""
    lines = [f"    {'row':<4}{'expected':<32}now"]
    for r, (a, b) in enumerate(zip(want, got)):
        left = " ".join(f"{_num(v):>5}" for v in a)
        right = " ".join(f"{_num(v):>5}{'*' if v != w else ' '}" for v, w in zip(b, a))
        lines.append(f"    {r:<4}{left:<32}{right}")
    return "\n".join(lines)


def _num(v: float) -> str:
    return f"{int(v)}" if float(v).is_integer() else f"{v:g}"


@dataclass(frozen=True)
class MetricCheck:
    """What ``check_metric`` found. ``ok``: no class moved and no score beyond ``score_tol``;
    ``report()``: what a failing CI run prints."""

    count: int
    moved: tuple[Moved, ...]
    score_tol: float
    config_changes: tuple[str, ...] = ()
    images_changed: int = 0

    @property
    def ok(self) -> bool:
        return not self.moved

    def __bool__(self) -> bool:
        return self.ok

    @property
    def class_moves(self) -> tuple[Moved, ...]:
        return tuple(m for m in self.moved if m.class_moved)

    def summary(self) -> str:
        n_cls = len(self.class_moves)
        verdict = "OK" if self.ok else "FAILED"
        cfg = f"; metric config changed: {', '.join(self.config_changes)}" if self.config_changes else ""
        return (
            f"metric expectations {verdict}: {self.count} image(s), {n_cls} class(es) moved, "
            f"{len(self.moved) - n_cls} score(s) beyond {self.score_tol:g}, "
            f"{self.images_changed} tactile image(s) differ from the recorded ones{cfg}"
        )

    def report(self) -> str:
        return "\n\n".join([*(m.describe() for m in self.moved), self.summary()])


def check_metric(
    images: Any, expected: dict | str | Path, score_tol: float = DEFAULT_SCORE_TOL, config: MetricConfig | None = None
) -> MetricCheck:
    """Score ``images`` (N, 5, 5) [counts] and compare them with ``expected`` (a dict of
    ``record_metric``, or the path of its JSON file).

    ``config``: the metric config to score with (default: the recorded one); the report lists
    the fields that differ from the recorded config. Raises InputError for malformed
    expectations or an image count other than the recorded one."""
    if not (isinstance(score_tol, (int, float)) and math.isfinite(score_tol) and score_tol >= 0):
        raise InputError(f"score tolerance must be a number >= 0, got {score_tol!r}")
    doc = (
        load_expectations(expected, "metric")
        if isinstance(expected, (str, Path))
        else check_expectations(expected, "metric")
    )
    recorded = MetricConfig.from_dict(doc["metric_config"])
    config = recorded if config is None else config
    arr = _as_images(images)
    want = doc["images"]
    if len(arr) != len(want):
        raise InputError(f"{len(arr)} tactile image(s) given, {len(want)} recorded: not the recorded input")
    rows = _metric_rows(arr, config)
    moved, changed = [], 0
    for e, img, row in zip(want, arr, rows):
        old = np.asarray(e["tactile_counts"], dtype=float)
        changed += int(not np.array_equal(old, img))
        if row["class"] != e["class"] or abs(row["score"] - float(e["score"])) > score_tol:
            moved.append(
                Moved(
                    int(e["index"]),
                    e["class"],
                    row["class"],
                    float(e["score"]),
                    row["score"],
                    tuple(map(tuple, old.tolist())),
                    tuple(map(tuple, img.tolist())),
                )
            )
    return MetricCheck(
        len(arr), tuple(moved), float(score_tol), tuple(config_difference(doc["metric_config"], config)), changed
    )


# --------------------------------------------------------------------------- trials
def record_trial(
    trial: dict, result: dict, metric_config: MetricConfig = DEFAULT_CONFIG, cell_config: dict | None = None
) -> dict:
    """The expectations of one simulated trial: ``trial`` (what was run: object or mesh, grasp,
    seed, placement, grip force), ``result`` (tactile_counts, class, score, fall_row, slip_x,
    valid, truth) and the configs."""
    return {
        **_header("trial", trial.get("object", "")),
        "metric_config": metric_config.to_dict(),
        "cell_config": cell_config or {},
        "trial": trial,
        "result": result,
    }


@dataclass(frozen=True)
class TrialCheck:
    """What ``check_trial`` found: ``problems`` (one line each), empty when the trial kept its
    recorded outcome within the tolerances."""

    problems: tuple[str, ...]
    image: str
    tolerances: tuple[float, int, float]

    @property
    def ok(self) -> bool:
        return not self.problems

    def __bool__(self) -> bool:
        return self.ok

    def summary(self) -> str:
        s, c, t = self.tolerances
        verdict = "OK" if self.ok else f"FAILED ({len(self.problems)} difference(s))"
        return f"trial expectations {verdict} (tolerances: score {s:g}, counts {c}, truth {t:g} deg/mm)"

    def report(self) -> str:
        parts = [*self.problems]
        if self.image:
            parts.append("tactile image:\n" + self.image)
        return "\n".join([*parts, self.summary()])


def check_trial(
    result: dict,
    expected: dict,
    score_tol: float = TRIAL_SCORE_TOL,
    count_tol: int = TRIAL_COUNT_TOL,
    truth_tol: float = TRIAL_TRUTH_TOL,
) -> TrialCheck:
    """Compare a trial's ``result`` (the keys ``record_trial`` stores) with the recorded one:
    validity, class, fall row and the truth's flags exactly; score, counts and truth floats within
    the tolerances."""
    want = expected["result"]
    problems = []
    for key in ("valid", "class", "fall_row"):
        if result[key] != want[key]:
            problems.append(f"{key}: recorded {want[key]!r}, now {result[key]!r}")
    if abs(result["score"] - want["score"]) > score_tol:
        problems.append(f"score: recorded {want['score']:.4f}, now {result['score']:.4f} (tolerance {score_tol:g})")
    old, new = np.asarray(want["tactile_counts"], float), np.asarray(result["tactile_counts"], float)
    worst = float(np.abs(old - new).max())
    image = ""
    if worst > 0:
        image = image_diff(old.tolist(), new.tolist())
        if worst > count_tol:
            problems.append(f"tactile image: counts moved by up to {worst:g} (tolerance {count_tol})")
    for key, a in want["truth"].items():
        b = result["truth"].get(key)
        if not _truth_close(a, b, truth_tol):
            problems.append(f"truth.{key}: recorded {a!r}, now {b!r}")
    return TrialCheck(tuple(problems), image, (float(score_tol), int(count_tol), float(truth_tol)))


def _truth_close(a, b, tol: float) -> bool:
    if isinstance(a, list):
        return isinstance(b, list) and len(a) == len(b) and all(_truth_close(x, y, tol) for x, y in zip(a, b))
    if isinstance(a, float) and isinstance(b, (int, float)) and not isinstance(b, bool):
        return abs(a - b) <= tol or (math.isnan(a) and math.isnan(b))
    return a == b
