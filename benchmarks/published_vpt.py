"""Our dataset's class shares per object beside the authors' published VPT dataset (Xue et al.).

    python -m bayesgrasp.benchmarks.published_vpt --dataset X.h5 [--vpt-dir DIR] [--labels training|raw]
        [--out results/published_vpt]

The authors published their VPT dataset (public repository Schortenger/Bayesian-Grasp, folder
``VPT Dataset``): image patches of five known objects, each with its eq. 1 score. This benchmark
compares, per object, two shares of the grasp classes (failure: score 0, falling (0, 0.5],
slippery (0.5, 0.85], stable (0.85, 1]; ``bayesgrasp.core.constants``) in one of our datasets
with theirs:

  * P(stable | held) = stable / (slippery + stable): of the grasps that kept the object through
    the shake protocol, the share that did not slip;
  * P(held | closed) = (slippery + stable) / (falling + slippery + stable): of the grasps that
    had the object between the fingers after the lift (not a failure), the share that kept it.

Each share is a binomial proportion k / n [dimensionless, 0..1], given with its Wilson 95 %
interval (``bayesgrasp.core.stats.wilson_interval``) for both our grasps and theirs, so
the difference (ours minus theirs, in percentage points) can be read against the sampling noise
of both. A share with n = 0 is undefined (null in the JSON, "-" in the table). Whether our share
lies inside the 95 % interval of the authors' *training labels* is reported for every object
(also with ``--labels raw``, where the raw scores' interval is reported beside it).

Where the published figures come from:

  * by default the shipped reference ``vpt_published.json`` (beside this file; a copy of the
    project's reference file). ``--labels training`` (default) takes its ``training_labels``:
    the labels of the authors' train and test lists; ``--labels raw`` takes its ``raw_scores``:
    the ``score:`` field of the authors' per-object grasp logs. They differ: many training
    labels are the raw score minus 0.2, which moves grasps from stable to slippery; the
    repository does not say why. The shares and intervals are computed here from the stored
    class counts (``grasps_by_class``); the figures stored beside them are those, rounded to
    three decimals (tested).
  * with ``--vpt-dir DIR``: a local copy of the authors' ``VPT Dataset`` folder (nothing is
    downloaded). ``DIR/train_dataset.txt`` and ``DIR/test_dataset.txt`` are read, one patch a
    line, ``path#score`` (the authors' absolute paths; the score a float in [0, 1], classed with
    ``bayesgrasp.core.metric.classify``). A patch belongs to the object whose folder name is in
    its path (the last such component): flashlight, metalbar (our metal_bar), screw, tennis (our
    tennis_container), yogurt; patches in no such folder (the lists hold 758 of an unnamed
    ``train_dataset`` folder) are counted and left out. These are the training labels, so
    ``--vpt-dir`` goes with ``--labels training`` only.

Grasps = patches / 2: the lists hold every grasp twice, as its patch and the patch rotated by
180 deg (the paper's augmentation, Sec. III.B), with the same score. So the grasps of an object
and class are its patches / 2; an odd number of patches for an object and class means the lists
are not made that way and is refused. (On the authors' lists this gives exactly the shipped
training-label counts: 204 flashlight, 272 metal bar, 143 screw, 249 tennis container and 202
yogurt grasps.)

Our side: ``--dataset`` is a VPT file of ours (docs/dataset_schema.md), read only through
``bayesgrasp.datagen.reader``; the valid grasps per object and class are those of
``bayesgrasp.datagen.info.dataset_info`` (the object between the fingers at closing, else the
scene's single object; our datasets store each grasp once, the 180 deg copy is made by the
reader). Objects of the dataset that are not among the five are reported as sim-only; a
dataset with none of the five is refused.

Written to OUT: ``published_vpt.json`` (``{"args": ..., "results": ...}``: per object our counts,
our shares and intervals, the published ones, the differences, the interval checks; the mean
absolute differences over the known objects; the dataset path, its ``world`` attribute (null
when absent) and the package versions) and ``published_vpt.png`` (two panels, P(stable | held)
and P(held | closed): per object our share beside the published one, with their 95 %
intervals). Both or neither. Reads only the grasp tables: seconds.

Why one module of about 580 lines (issue 26): one comparison, read top to bottom: the class
shares with their intervals, reading the authors' published folder, the per-object comparison,
and its table, figure and command; each part is used by the next only.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from bayesgrasp.core.constants import CLASS_NAMES, N_CLASSES
from bayesgrasp.core.errors import InputError
from bayesgrasp.core.formatting import pct
from bayesgrasp.core.options import Parser, run_guarded
from bayesgrasp.core.outputs import check_dir, staged_dir
from bayesgrasp.datagen.vpt_lists import AUTHOR_FOLDERS, KNOWN_SPLIT_LISTS, object_of, read_list

__all__ = ["AUTHOR_FOLDERS", "object_of"]  # the list format's names, read in datagen.vpt_lists

PROG = "python -m bayesgrasp.benchmarks.published_vpt"
REFERENCE_JSON = Path(__file__).with_name("vpt_published.json")
KNOWN_OBJECTS = ("flashlight", "metal_bar", "screw", "tennis_container", "yogurt")
LIST_FILES = KNOWN_SPLIT_LISTS
LABELS = {"training": "training_labels", "raw": "raw_scores"}
"""``--labels`` -> key of the reference JSON."""
FIGURES = ("p_stable_given_held", "p_held_given_closed")
FIGURE_TITLES = {"p_stable_given_held": "P(stable | held)", "p_held_given_closed": "P(held | closed)"}
DATASET_SUFFIXES = (".h5", ".hdf5")
FAILURE, FALLING, SLIPPERY, STABLE = range(N_CLASSES)


# ---------------------------------------------------------------------------------------------
# shares


@dataclass(frozen=True)
class Share:
    """A binomial share ``k`` of ``n`` grasps [dimensionless]; ``value`` and ``ci95`` (Wilson
    95 % interval, (low, high)) are None when n = 0."""

    k: int
    n: int

    @property
    def value(self) -> float | None:
        return self.k / self.n if self.n else None

    @property
    def ci95(self) -> tuple[float, float] | None:
        from bayesgrasp.core.stats import wilson_interval

        return wilson_interval(self.k, self.n) if self.n else None

    def contains(self, value: float | None) -> bool | None:
        """Whether ``value`` lies in this share's 95 % interval (ends included); None when either is undefined."""
        ci = self.ci95
        return None if ci is None or value is None else bool(ci[0] <= value <= ci[1])

    def to_dict(self) -> dict:
        ci = self.ci95
        return {"value": self.value, "ci95": None if ci is None else list(ci), "k": self.k, "n": self.n}


def class_counts(counts) -> np.ndarray:
    """``counts`` as a (4,) int64 array of grasps per class (failure, falling, slippery, stable);
    InputError for another shape or a negative count."""
    c = np.asarray(counts)
    if c.shape != (N_CLASSES,) or c.dtype.kind not in "iu" or np.any(c < 0):
        raise InputError(
            f"class counts must be {N_CLASSES} integers >= 0 (failure, falling, slippery, stable), got {counts!r}"
        )
    return c.astype(np.int64)


def shares(counts) -> dict[str, Share]:
    """The two shares of ``FIGURES`` from (4,) grasps per class."""
    c = class_counts(counts)
    held = int(c[SLIPPERY] + c[STABLE])
    return {
        "p_stable_given_held": Share(int(c[STABLE]), held),
        "p_held_given_closed": Share(held, held + int(c[FALLING])),
    }


# ---------------------------------------------------------------------------------------------
# the published figures


@dataclass(frozen=True)
class Published:
    """The authors' grasps per object and class: ``counts`` object (our name) -> (4,) int64;
    ``training``: the training-label counts (the same as ``counts`` with ``labels`` "training"),
    whose intervals the interval check uses. ``source``: where they were read; ``notes``: what
    the reader left out."""

    labels: str
    source: str
    counts: dict = field(repr=False)
    training: dict = field(repr=False)
    patches: dict = field(default_factory=dict)
    notes: tuple[str, ...] = ()


def load_reference(labels: str = "training", path: str | Path = REFERENCE_JSON) -> Published:
    """The published counts of the shipped reference JSON, ``labels`` "training" or "raw"."""
    if labels not in LABELS:
        raise InputError(f"--labels must be one of {', '.join(LABELS)}, got {labels!r}")
    path = Path(path)
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
        tables = {
            key: {o: class_counts(doc[key][o]["grasps_by_class"]) for o in KNOWN_OBJECTS} for key in LABELS.values()
        }
    except (OSError, json.JSONDecodeError, KeyError, TypeError, InputError) as exc:
        raise InputError(f"the reference file {path} is unreadable or incomplete: {exc}") from None
    return Published(
        labels=labels,
        source=f"{path} ({LABELS[labels]})",
        counts=tables[LABELS[labels]],
        training=tables["training_labels"],
    )


def read_vpt_dir(folder: str | Path, flag: str = "--vpt-dir") -> Published:
    """The training-label counts of the authors' ``VPT Dataset`` folder (``LIST_FILES``; see the
    module docstring): object -> (4,) grasps per class, grasps = patches / 2.

    InputError (one line, file and line number) for a folder without the list files, a line
    that is not ``path#score``, a score that is not a float in [0, 1], an odd number of patches
    of an object and class, or no patch of any known object."""
    from bayesgrasp.core.metric import classify

    folder = Path(folder)
    if not folder.is_dir():
        raise InputError(f"{flag} {folder}: not a folder (give a copy of the authors' 'VPT Dataset' folder)")
    missing = [name for name in LIST_FILES if not (folder / name).is_file()]
    if missing:
        raise InputError(
            f"{flag} {folder}: missing {' and '.join(missing)} (the authors' 'VPT Dataset' folder holds "
            f"{' and '.join(LIST_FILES)})"
        )
    patches = {o: np.zeros(N_CLASSES, np.int64) for o in KNOWN_OBJECTS}
    lines_read, unattributed = {}, 0
    for name in LIST_FILES:
        path = folder / name
        n = 0
        for patch, score in read_list(path):
            n += 1
            obj = object_of(patch)
            if obj is None:
                unattributed += 1
                continue
            patches[obj][int(classify(score))] += 1
        lines_read[name] = n
    odd = [(o, k) for o in KNOWN_OBJECTS for k in range(N_CLASSES) if patches[o][k] % 2]
    if odd:
        o, k = odd[0]
        raise InputError(
            f"{flag} {folder}: {patches[o][k]} {CLASS_NAMES[k]} patches of {o}, an odd number: each grasp should be "
            "listed twice (its patch and the 180 deg copy)"
        )
    counts = {o: patches[o] // 2 for o in KNOWN_OBJECTS if patches[o].any()}
    if not counts:
        raise InputError(
            f"{flag} {folder}: no patch of a known object (folders {', '.join(AUTHOR_FOLDERS)}) in {' and '.join(LIST_FILES)}"
        )
    notes = (
        f"{sum(lines_read.values())} patches read ({', '.join(f'{k}: {v}' for k, v in lines_read.items())}); "
        f"{unattributed} in no known object's folder left out; grasps = patches / 2",
    )
    missing_objects = [o for o in KNOWN_OBJECTS if o not in counts]
    if missing_objects:
        notes += (f"no patch of {', '.join(missing_objects)}",)
    return Published(
        labels="training",
        source=f"{folder} ({' + '.join(LIST_FILES)})",
        counts=counts,
        training=counts,
        patches={
            "lines": lines_read,
            "unattributed": unattributed,
            "by_object": {o: p.tolist() for o, p in patches.items()},
        },
        notes=notes,
    )


# ---------------------------------------------------------------------------------------------
# the comparison


@dataclass(frozen=True)
class FigureRow:
    """One share of one object: ours, the published one (``--labels``), the training labels'
    (for the interval check), ours minus the published [percentage points]."""

    sim: Share
    published: Share | None
    training: Share | None

    @property
    def diff_points(self) -> float | None:
        if self.published is None or self.sim.value is None or self.published.value is None:
            return None
        return 100.0 * (self.sim.value - self.published.value)

    @property
    def inside_training_ci95(self) -> bool | None:
        return None if self.training is None else self.training.contains(self.sim.value)

    @property
    def inside_published_ci95(self) -> bool | None:
        return None if self.published is None else self.published.contains(self.sim.value)

    def to_dict(self) -> dict:
        out = {"sim": self.sim.to_dict()}
        if self.published is not None:
            out.update(
                published=self.published.to_dict(),
                diff_points=self.diff_points,
                inside_published_ci95=self.inside_published_ci95,
                inside_training_ci95=self.inside_training_ci95,
            )
        return out


@dataclass(frozen=True)
class ObjectRow:
    """One object: our valid grasps per class (4,), the published ones (None: sim-only) and
    the rows of ``FIGURES``."""

    name: str
    sim_counts: tuple[int, ...]
    published_counts: tuple[int, ...] | None
    figures: dict = field(repr=False)

    def to_dict(self) -> dict:
        out = {"sim_counts": dict(zip(CLASS_NAMES, self.sim_counts))}
        if self.published_counts is not None:
            out["published_counts"] = dict(zip(CLASS_NAMES, self.published_counts))
        return {**out, **{f: self.figures[f].to_dict() for f in FIGURES}}


@dataclass(frozen=True)
class Comparison:
    """Our dataset against the published figures. ``known``: the rows of the known objects in
    the dataset (in ``KNOWN_OBJECTS`` order); ``sim_only``: those of its other objects;
    ``absent``: known objects not in the dataset."""

    labels: str
    known: tuple[ObjectRow, ...]
    sim_only: tuple[ObjectRow, ...]
    absent: tuple[str, ...]

    def mean_abs_diff_points(self, figure: str) -> tuple[float | None, int]:
        """(mean |ours - published| [percentage points], objects averaged) over the known
        objects where both shares are defined; (None, 0) when there are none."""
        d = [abs(r.figures[figure].diff_points) for r in self.known if r.figures[figure].diff_points is not None]
        return (float(np.mean(d)), len(d)) if d else (None, 0)

    def inside_count(self, figure: str) -> tuple[int, int]:
        """(known objects whose share lies in the training labels' 95 % interval, objects checked)."""
        v = [r.figures[figure].inside_training_ci95 for r in self.known]
        v = [x for x in v if x is not None]
        return sum(v), len(v)

    def to_dict(self) -> dict:
        mean, inside = {}, {}
        for f in FIGURES:
            m, n = self.mean_abs_diff_points(f)
            mean[f] = {"value": m, "objects": n}
            k, checked = self.inside_count(f)
            inside[f] = {"inside": k, "objects": checked}
        return {
            "labels": self.labels,
            "objects": {r.name: r.to_dict() for r in self.known},
            "sim_only": {r.name: r.to_dict() for r in self.sim_only},
            "known_not_in_dataset": list(self.absent),
            "mean_abs_diff_points": mean,
            "inside_training_ci95": inside,
        }


def compare(sim_counts: dict, published: Published, where: str = "the dataset") -> Comparison:
    """Compare ``sim_counts`` (object -> (4,) valid grasps per class) with ``published``.
    InputError when none of the known objects is among them (``where`` names the dataset)."""
    sim = {str(o): class_counts(c) for o, c in sim_counts.items()}
    known = [o for o in KNOWN_OBJECTS if o in sim]
    if not known:
        held = ", ".join(sim) or "no valid grasp"
        raise InputError(
            f"{where} holds none of the authors' five objects ({', '.join(KNOWN_OBJECTS)}); it holds {held}"
        )
    rows = []
    for o in known:
        pub = published.counts.get(o)
        s = shares(sim[o])
        p = shares(pub) if pub is not None else None
        t = shares(published.training[o]) if o in published.training else None
        figs = {f: FigureRow(s[f], None if p is None else p[f], None if t is None else t[f]) for f in FIGURES}
        rows.append(ObjectRow(o, tuple(map(int, sim[o])), None if pub is None else tuple(map(int, pub)), figs))
    others = [
        ObjectRow(o, tuple(map(int, c)), None, {f: FigureRow(sh, None, None) for f, sh in shares(c).items()})
        for o, c in sim.items()
        if o not in KNOWN_OBJECTS
    ]
    absent = tuple(o for o in KNOWN_OBJECTS if o not in sim)
    return Comparison(published.labels, tuple(rows), tuple(others), absent)


# ---------------------------------------------------------------------------------------------
# text and figure


def _share_text(share: Share | None) -> str:
    """ "51.2 % [47.0-55.3]": the share with its 95 % interval; "-" for none."""
    if share is None or share.value is None:
        return "-"
    lo, hi = share.ci95
    return f"{pct(share.value, 1, suffix=' %')} [{pct(lo, 1)}-{pct(hi, 1)}]"


def format_table(comp: Comparison, dataset: str, world, published: Published) -> list[str]:
    """The lines the command prints."""
    lines = [
        f"{dataset} (world: {'-' if world is None else world}) against the authors' VPT dataset, "
        f"{published.labels} labels: {published.source}",
        *(f"  note: {n}" for n in published.notes),
        "",
        "valid grasps per class, ours | published:",
        f"  {'object':<18}" + "".join(f"{c:>9}" for c in CLASS_NAMES) + "  |" + "".join(f"{c:>9}" for c in CLASS_NAMES),
    ]
    for r in comp.known + comp.sim_only:
        pub = "".join(f"{c:>9}" for c in r.published_counts) if r.published_counts else "   (sim only)"
        lines.append(f"  {r.name:<18}" + "".join(f"{c:>9}" for c in r.sim_counts) + "  |" + pub)
    definitions = {
        "p_stable_given_held": "stable / (slippery + stable)",
        "p_held_given_closed": "(slippery + stable) / (falling + slippery + stable)",
    }
    for f in FIGURES:
        lines += [
            "",
            f"{FIGURE_TITLES[f]} = {definitions[f]}, 95 % Wilson intervals:",
            f"  {'object':<18}{'ours':>24}{'n':>6}{'published':>26}{'n':>6}{'diff pts':>10}  in training 95 %",
        ]
        for r in comp.known + comp.sim_only:
            row = r.figures[f]
            inside = row.inside_training_ci95
            diff = row.diff_points
            lines.append(
                f"  {r.name:<18}{_share_text(row.sim):>24}{row.sim.n:>6}{_share_text(row.published):>26}"
                f"{'-' if row.published is None else row.published.n:>6}"
                f"{'-' if diff is None else f'{diff:+.1f}':>10}  {'-' if inside is None else 'yes' if inside else 'no'}"
            )
        m, n = comp.mean_abs_diff_points(f)
        k, checked = comp.inside_count(f)
        lines.append(
            f"  mean |ours - published| over {n} known object(s): {'-' if m is None else f'{m:.1f}'} points; "
            f"inside the training labels' 95 % interval: {k} of {checked}"
        )
    if comp.absent:
        lines += ["", f"known objects not in the dataset: {', '.join(comp.absent)}"]
    return lines


def plot(path: Path, comp: Comparison, labels: str, title: str = "") -> None:
    """Two panels (``FIGURES``): per known object our share and the published one as bars with
    their 95 % intervals; sim-only objects as our bar alone. ``title``: the figure's title."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    rows = comp.known + comp.sim_only
    fig = Figure(figsize=(max(7.0, 2.2 + 1.5 * len(rows)), 4.0))
    FigureCanvasAgg(fig)
    axes = fig.subplots(1, 2, sharey=True)
    x = np.arange(len(rows))
    width = 0.38

    def bars(share_of) -> tuple[np.ndarray, np.ndarray]:
        vals, err = np.full(len(rows), np.nan), np.full((2, len(rows)), np.nan)
        for i, r in enumerate(rows):
            s = share_of(r)
            if s is not None and s.value is not None:
                lo, hi = s.ci95
                vals[i], err[:, i] = s.value, (s.value - lo, hi - s.value)
        return vals, err

    for ax, f in zip(axes, FIGURES):
        for j, (label, color, share_of) in enumerate(
            (
                ("ours (simulated)", "#1f77b4", lambda r, f=f: r.figures[f].sim),
                (f"published ({labels} labels)", "#ff7f0e", lambda r, f=f: r.figures[f].published),
            )
        ):
            vals, err = bars(share_of)
            ax.bar(x + (j - 0.5) * width, np.nan_to_num(vals), width, color=color, label=label)
            ok = np.isfinite(vals)
            ax.errorbar(x[ok] + (j - 0.5) * width, vals[ok], yerr=err[:, ok], fmt="none", ecolor="k", capsize=3, lw=0.9)
        ax.set_xticks(x, [r.name + ("\n(sim only)" if r.published_counts is None else "") for r in rows], fontsize=8)
        ax.set_ylim(0.0, 1.05)
        ax.set_title(f"{FIGURE_TITLES[f]} (95 % Wilson intervals)", fontsize=9)
        ax.grid(axis="y", color="0.9", lw=0.6)
        ax.set_axisbelow(True)
    axes[0].set_ylabel("share of grasps")
    handles, names = axes[0].get_legend_handles_labels()
    fig.legend(handles, names, loc="lower center", ncol=2, fontsize=8, frameon=False)
    if title:
        fig.suptitle(title, fontsize=9)
    fig.tight_layout(rect=(0.0, 0.06, 1.0, 1.0))  # room for the legend below the panels
    fig.savefig(path, dpi=110)


# ---------------------------------------------------------------------------------------------
# command line


def check_dataset(path: str | Path) -> Path:
    """``path`` if it names an existing .h5/.hdf5 file, else InputError."""
    path = Path(path)
    if path.suffix.lower() not in DATASET_SUFFIXES:
        raise InputError(f"--dataset must name a {' or '.join(DATASET_SUFFIXES)} VPT file, got {str(path)!r}")
    if path.is_dir():
        raise InputError(f"--dataset {path} is a folder, not a VPT file")
    if not path.is_file():
        raise InputError(f"--dataset {path}: file not found")
    return path


def _json_value(v):
    if isinstance(v, np.ndarray):
        return v.tolist()
    if isinstance(v, (str, int, float, bool)) or v is None:
        return v
    return str(v)


def main(argv: list[str] | None = None) -> int:
    p = Parser(prog=PROG, description=__doc__.split("\n\n")[0])
    p.add_argument("--dataset", required=True, metavar="FILE.h5", help="a VPT dataset file of ours")
    p.add_argument(
        "--vpt-dir",
        metavar="DIR",
        help="a local copy of the authors' 'VPT Dataset' folder (train_dataset.txt, test_dataset.txt); "
        "default: the shipped reference figures",
    )
    p.add_argument("--labels", choices=tuple(LABELS), default="training", help="the published labels compared with")
    p.add_argument("--out", default="results/published_vpt", help="output folder")
    a = p.parse_args(argv)
    if a.vpt_dir is not None and a.labels != "training":
        p.error("--vpt-dir gives the training labels only; --labels raw compares with the shipped raw scores")

    def body() -> int:
        from bayesgrasp.core.provenance import package_versions
        from bayesgrasp.datagen.info import dataset_info
        from bayesgrasp.datagen.reader import open_vpt

        dataset = check_dataset(a.dataset)
        published = read_vpt_dir(a.vpt_dir) if a.vpt_dir is not None else load_reference(a.labels)
        out = check_dir(a.out)
        info = dataset_info(dataset)
        with open_vpt(dataset) as f:
            world = _json_value(f.attr("world"))
        comp = compare(info.counts, published, where=str(dataset))
        for line in format_table(comp, str(dataset), world, published):
            print(line)
        res = {
            "benchmark": "published_vpt",
            "dataset": str(dataset),
            "world": world,
            "classes": list(CLASS_NAMES),
            "published_source": published.source,
            "published_notes": list(published.notes),
            **({"published_patches": published.patches} if published.patches else {}),
            **comp.to_dict(),
            "package_versions": package_versions(),
        }
        with staged_dir(out) as tmp:  # both files or neither
            (tmp / "published_vpt.json").write_text(json.dumps({"args": vars(a), "results": res}, indent=2) + "\n")
            plot(tmp / "published_vpt.png", comp, published.labels, f"{dataset.name} against the authors' VPT dataset")
        print(f"wrote {out / 'published_vpt.json'} and {out / 'published_vpt.png'}")
        return 0

    return run_guarded(PROG, body)


if __name__ == "__main__":
    raise SystemExit(main())
