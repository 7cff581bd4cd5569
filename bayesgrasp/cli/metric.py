"""``bayesgrasp metric INPUT [--json] [--record F | --expect F]``: score tactile images with eq. 1
(bayesgrasp.core.metric), and record or check expectations of them (bayesgrasp.core.expectations)."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

import numpy as np

from bayesgrasp.core.errors import InputError

# File suffix -> format name; the loaders below are looked up from the format name.
FORMATS = {".json": "json", ".npy": "npy", ".h5": "hdf5", ".hdf5": "hdf5"}
HDF5_DATASET = "grasps/tactile_counts"

DESCRIPTION = """\
Score tactile images with the grasp quality metric of eq. 1 (paper, Sec. III.A) and print
one line per image: index, score in [0, 1], class (failure, falling, slippery, stable),
fall row (the action 1..4 during which the object fell; '-' when no fall) and slip x
(sum of |space-kernel response| in counts). A tactile image is 5 x 5 raw TakkStrip counts
(0..1023, relative to the unloaded strip): rows are time (0 after the lift, 1-4 after each
shake action), columns are the 5 taxels. A dataset file is rescored with its own metric
config (the MetricConfig saved in it as metric_config_json; the default for files older
than that attribute), JSON and NPY input with the default one
(bayesgrasp.core.metric.MetricConfig; the config used is printed with --json)."""

EPILOG = """\
input formats (by file suffix):
  .json         a 5x5 list of lists, or a list of them
  .npy          an array of shape (5, 5) or (N, 5, 5)
  .h5, .hdf5    a VPT dataset file (docs/dataset_schema.md, schema_version 1 or 2):
                the dataset /grasps/tactile_counts, shape (N, 5, 5), scored with the
                file's own MetricConfig (metric_config_json)

--json prints one JSON object with the keys:
  input         the INPUT path as given
  format        "json", "npy" or "hdf5"
  count         number of images N
  config        the metric config used (MetricConfig fields)
  class_counts  {class name: number of images}
  results       list of N objects, one per image, in input order, with the keys
                index, score, class (name), class_id (0..3), fall_row (1..4, 0 = no
                fall), slip_x (counts), fell (bool), failed (bool)

eq. 1's thresholds (--failure-total-counts, --fall-fraction, --slip-scale-counts,
--stable-min-score, --max-count) override the input's own config for this run.

regression checks (a lab's CI; README, "Regression-testing metric behaviour"):
  --record F.json   write, per image, its tactile image, class, score, fall row and slip x,
                    with the metric config, the package versions and the float path
  --expect F.json   score INPUT and compare: exit 0 when every class matches and every
                    score is within --score-tol (default 1e-6), 1 otherwise, printing each
                    image that moved (index, old and new class and score, both tactile
                    images with the changed counts marked *) and a one-line summary.
                    The input's config must be the recorded one (else exit 2, naming the
                    fields); a threshold option given on the command line is a change under
                    test, scored and reported.

exit status: 0 scored (and, with --expect, nothing moved); 1 --expect found images that
moved; 2 bad input (missing file, unknown suffix, unreadable or malformed file, wrong shape,
NaN/inf, negative or >1023 counts, unknown schema_version, a bad threshold; with --expect a
missing or malformed expectations file, another image count, another metric config).

examples:
  bayesgrasp metric images.npy
  bayesgrasp metric vpt_dataset.h5 --json
  bayesgrasp metric vpt_dataset.h5 --record metric_expected.json
  bayesgrasp metric vpt_dataset.h5 --expect metric_expected.json
  bayesgrasp metric vpt_dataset.h5 --expect metric_expected.json --stable-min-score 0.9"""


def configure(p: argparse.ArgumentParser) -> None:
    """Add the ``metric`` options to its parser."""
    p.add_argument("input", metavar="INPUT", help="tactile images: .json, .npy, .h5 or .hdf5 file")
    p.add_argument("--json", action="store_true", help="print one JSON object (keys below)")
    check = p.add_argument_group("regression checks").add_mutually_exclusive_group()
    check.add_argument("--record", metavar="F.json", help="write the images' expectations to F.json")
    check.add_argument("--expect", metavar="F.json", help="check the images against F.json (exit 1 if any moved)")
    p.add_argument(
        "--score-tol",
        type=float,
        default=None,
        metavar="T",
        help="--expect: largest score change allowed (default: 1e-6)",
    )
    _metric_options().add_to(p, title="eq. 1 thresholds (override the input's config)")
    p.set_defaults(func=run)


def _metric_options():
    from bayesgrasp.core.metric import MetricConfig
    from bayesgrasp.core.options import ConfigOptions

    return ConfigOptions(MetricConfig)


def load_images(path: Path) -> tuple[np.ndarray, str]:
    """Read tactile images from ``path``; returns (array of shape (N, 5, 5) or (5, 5), format).

    Raises InputError for a missing file, a folder, an unknown suffix or an unreadable file.
    For a dataset file the rows ``dataset info`` does not count (invalid simulations, rows
    pointing at no scene) are left out with a warning; see ``load_hdf5_rows``.
    """
    if path.is_dir():
        raise InputError(f"{str(path)!r} is a folder; give a tactile image file ({', '.join(FORMATS)})")
    fmt = FORMATS.get(path.suffix.lower())
    if fmt is None:
        raise InputError(
            f"unknown input file type {path.suffix or '(none)'!r} of {str(path)!r}; allowed: {', '.join(FORMATS)}"
        )
    if not path.is_file():
        raise InputError(f"input file not found: {str(path)!r}")
    if fmt == "hdf5":
        images, _ = load_hdf5_rows(path)
        return images, fmt
    loader = {"json": _load_json, "npy": _load_npy}[fmt]
    return loader(path), fmt


def _load_json(path: Path) -> Any:
    try:
        data = json.loads(path.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise InputError(f"{str(path)!r} is not valid JSON: {exc}") from None
    if not isinstance(data, list):
        raise InputError(
            f"{str(path)!r} must hold a 5x5 list of lists or a list of them, got a JSON {type(data).__name__}"
        )
    try:
        return np.array(data)
    except (ValueError, TypeError):
        raise InputError(
            f"{str(path)!r} must hold a 5x5 list of lists or a list of them; its nested lists have unequal lengths"
        ) from None


def _load_npy(path: Path) -> np.ndarray:
    try:
        return np.load(path, allow_pickle=False)
    except (ValueError, OSError, EOFError) as exc:
        raise InputError(f"cannot read {str(path)!r} as a .npy array: {exc}") from None


def load_hdf5_rows(path: Path, warn=None) -> tuple[np.ndarray, np.ndarray]:
    """(images (N, 5, 5), their row numbers in the file) of the grasps ``dataset info`` counts
    as valid: ``valid`` true and ``scene_index`` pointing at a scene. The others are skipped,
    and a file not marked complete is read all the same; ``warn`` (default: print to stderr)
    gets one line for each. Read through the one VPT reader (``bayesgrasp.datagen.reader``)."""
    from bayesgrasp.datagen.reader import open_vpt

    warn = warn or (lambda text: print(f"bayesgrasp metric: warning: {text}", file=sys.stderr))
    with open_vpt(path, require=(HDF5_DATASET,)) as f:
        counts = f.read(HDF5_DATASET)
        n = len(counts) if np.ndim(counts) == 3 else 0
        keep = np.ones(n, dtype=bool)
        if "grasps/valid" in f.fields:
            valid = f.read("grasps/valid")
            if valid.shape == (n,):
                keep &= valid.astype(bool)
        if "grasps/scene_index" in f.fields and "scenes/object_names" in f.fields:
            si = f.read("grasps/scene_index")
            if si.shape == (n,):
                si = si.astype(np.int64)
                keep &= (si >= 0) & (si < f.n_scenes)
        complete = f.complete
    if not complete:
        warn(f"{str(path)!r} is not marked complete (a run that did not finish); scoring the rows it has")
    rows = np.flatnonzero(keep)
    if len(rows) < len(keep):
        warn(
            f"{str(path)!r}: skipped {len(keep) - len(rows)} of {len(keep)} grasp(s) that are not valid "
            "(unstable simulation, or no scene), as `bayesgrasp dataset info` does"
        )
    return counts[rows], rows


def input_config(path: Path, fmt: str):
    """The metric config to score ``path`` with: a dataset file's own (``metric_config_json``),
    else the default ``MetricConfig()``."""
    from bayesgrasp.core.metric import DEFAULT_CONFIG

    if fmt != "hdf5":
        return DEFAULT_CONFIG
    from bayesgrasp.datagen.reader import open_vpt

    with open_vpt(path) as f:
        return f.metric_config.config


def _result_rows(images: np.ndarray, config, index: np.ndarray | None = None) -> tuple[list[dict], dict]:
    from bayesgrasp.core.metric import CLASS_NAMES, score_tactile

    r = score_tactile(images, config)
    flat = {name: np.atleast_1d(getattr(r, name)) for name in ("score", "cls", "fall_row", "slip_x", "fell", "failed")}
    rows = [
        {
            "index": k if index is None else int(index[k]),
            "score": float(flat["score"][k]),
            "class": CLASS_NAMES[int(flat["cls"][k])],
            "class_id": int(flat["cls"][k]),
            "fall_row": int(flat["fall_row"][k]),
            "slip_x": float(flat["slip_x"][k]),
            "fell": bool(flat["fell"][k]),
            "failed": bool(flat["failed"][k]),
        }
        for k in range(flat["score"].shape[0])
    ]
    counts = {name: sum(row["class"] == name for row in rows) for name in CLASS_NAMES}
    return rows, counts


def format_table(rows: list[dict], counts: dict) -> str:
    """The readable table ``bayesgrasp metric`` prints."""
    lines = [f"{'index':>5}  {'score':>6}  {'class':<8}  {'fall_row':>8}  {'slip_x':>8}"]
    for row in rows:
        fall = str(row["fall_row"]) if row["fall_row"] else "-"
        lines.append(f"{row['index']:>5}  {row['score']:6.4f}  {row['class']:<8}  {fall:>8}  {row['slip_x']:8.1f}")
    summary = ", ".join(f"{n} {name}" for name, n in counts.items())
    lines.append(f"{len(rows)} image(s): {summary}  (slip_x in counts)")
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    """Score the images of ``args.input``; everything is read and checked before printing."""
    from bayesgrasp.core import expectations
    from bayesgrasp.core.outputs import atomic_write_text, check_file

    path = Path(args.input)
    record = check_file(args.record, "--record", (".json",)) if args.record else None
    if args.score_tol is not None and not args.expect:
        raise InputError("--score-tol is a tolerance of --expect; give --expect F.json too")
    expected = expectations.load_expectations(args.expect, "metric") if args.expect else None
    index = None
    if path.is_file() and FORMATS.get(path.suffix.lower()) == "hdf5":
        images, index = load_hdf5_rows(path)
        fmt = "hdf5"
    else:
        images, fmt = load_images(path)
    options = _metric_options()
    own = input_config(path, fmt)
    config = options.build(args, base=own)
    images = np.asarray(images)
    if images.ndim not in (2, 3):
        raise InputError(f"{str(path)!r}: tactile images must have shape (5, 5) or (N, 5, 5), got shape {images.shape}")
    try:
        rows, counts = _result_rows(images, config, index)
    except InputError as exc:
        raise InputError(f"{str(path)!r}: {exc}") from None
    if expected is not None:
        return _expect(args, path, images if images.ndim == 3 else images[None], config, own, options, expected)
    if args.json:
        doc = {
            "input": args.input,
            "format": fmt,
            "count": len(rows),
            "config": config.to_dict(),
            "class_counts": counts,
            "results": rows,
        }
        print(json.dumps(doc))
    else:
        print(format_table(rows, counts))
    if record is not None:
        doc = expectations.record_metric(images, config, source=args.input, index=index)
        atomic_write_text(record, json.dumps(doc, indent=1) + "\n")
        print(f"recorded the expectations of {doc['count']} image(s) in {record}", file=sys.stderr)
    return 0


def _expect(args, path: Path, images: np.ndarray, config, own, options, expected: dict) -> int:
    """--expect: exit 0 when nothing moved, 1 with the report otherwise; 2 (InputError) when the
    input's own config is not the recorded one and no threshold was given on purpose."""
    from bayesgrasp.core import expectations

    if not options.given(args):
        differ = expectations.config_difference(expected["metric_config"], own)
        if differ:
            raise InputError(
                f"{str(path)!r} is scored with another metric config than {args.expect!r} recorded "
                f"({'; '.join(differ)}): record again if the change is intended, or give the thresholds "
                "to check the recorded grasps under them"
            )
    tol = expectations.DEFAULT_SCORE_TOL if args.score_tol is None else args.score_tol
    result = expectations.check_metric(images, expected, score_tol=tol, config=config)
    if args.json:
        print(
            json.dumps(
                {
                    "ok": result.ok,
                    "count": result.count,
                    "score_tol": result.score_tol,
                    "config_changes": list(result.config_changes),
                    "moved": [
                        {
                            "index": m.index,
                            "old_class": m.old_class,
                            "new_class": m.new_class,
                            "old_score": m.old_score,
                            "new_score": m.new_score,
                        }
                        for m in result.moved
                    ],
                    "summary": result.summary(),
                }
            )
        )
    else:
        print(result.report())
    return 0 if result.ok else 1
