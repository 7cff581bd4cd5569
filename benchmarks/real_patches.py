"""Our learning stack on the paper's real data: the authors' published VPT patches as a benchmark,
and sim-to-real both ways.

Why one module of about 600 lines (issue 26): one benchmark read top to bottom, its splits, its
sim-to-real pass and its report; the reader and the fitting it runs live in their own modules
(``learning.real_patches``, ``learning.fitting``).

    python -m bayesgrasp.benchmarks.real_patches --vpt-dir DIR --out OUT [--model scg|vision]
        [--arch quick|compact|paper] [--splits known,grouped,loo] [--sim-data X.h5] [--seed S]

``--vpt-dir``: a local copy of the authors' ``VPT Dataset`` folder (public repository
Schortenger/Bayesian-Grasp; nothing is downloaded), read by ``bayesgrasp.learning.real_patches``:
the lists' absolute paths mapped onto the folder by object and file name, the missing patches
counted and reported, the ``trainset/`` patches (no grasp drawn on them). Every training is
``bayesgrasp.learning.fitting.fit`` with the quick preset's schedule (``TrainConfig.quick``: 15 %
of the training grasps for validation, early stopping after 8 epochs without a lower validation
loss, 20-60 epochs, class weighting) and the network of ``--arch``: ``quick`` the quick preset's
plain CNN at 32 px, ``compact`` MobileNetV3-Small at 64 px, ``paper`` VGG-16 / ResNet-50 at
224 px (ImageNet weights when in torchvision's cache or given with ``--weights``, from scratch
otherwise; the results say which). Labels: SCG score > 0.85, vision baseline score > 0.5.

Splits (``--splits``):

- ``known``: the published ``train_dataset.txt`` / ``test_dataset.txt`` (paper: train 92 %, test
  86 %);
- ``grouped``: the present patches of both lists pooled and split at random by grasp (both
  180 deg copies on one side), the published test share of the patches held out; the published
  split is grouped by grasp too (the number of grasps straddling it is reported: 0 on the
  published folder), so this row shows how much the particular published draw matters;
- ``loo``: the five leave-one-object-out splits ``<object>/unknowntrain.txt`` /
  ``unknowntest.txt`` (paper: 66 % screw, 82 % yogurt, 85 % tennis container, 77 % flashlight,
  83 % metal bar; mean 79 %).

Each row: accuracy, balanced accuracy (mean recall of the two classes: 0.5 for a constant
answer), ROC AUC of P(label 1), and the majority baseline (always the training set's majority
class) beside the paper's accuracy. ``--ensemble K``: the known split is answered by K networks
(training seeds S..S+K-1 on the same split and validation grasps) through their mean class
probabilities, each member's figures beside (``ensemble_members``); the single network's
figures move by a few points with the training seed. The known split is also answered under the
training set's class shares (``prior_decision``, ``training_prior`` in its row,
``known_test_accuracy_training_prior``): the class-weighted loss trains toward a balanced
posterior, and the accuracy the paper reports is maximised by Bayes' rule with the training
shares, a rule fixed in advance rather than a threshold fitted on any split.

Sim-to-real (``--sim-data X.h5``, one of our VPT files, e.g. ``bayesgrasp datagen --objects
known --world paper ...``): a network of the same kind and architecture is trained on our data
(the by-grasp split of ``learning.splits``, the patches cut at the real patch's field of view,
``learning.real_patches.REAL_PATCH_MM`` = 140 mm, 1 mm/px) and evaluated on every present real
patch of the known split; the network trained on the real ``known`` split is evaluated on our
simulated test split. Both AUCs are reported, and ``sim_vs_real_patches.png`` shows real and
simulated patches per object side by side at the same scale (140 mm across each).

Written to OUT (all or nothing): ``results.md`` (the table), ``results.json`` (``config``
with the seed and every ``TrainConfig``; ``lists``: listed, present and missing patches per
list; ``known_test_accuracy``; ``splits``: the figures per split beside the paper's;
``sim_to_real`` with ``--sim-data``), ``curves_<split>.png`` / ``.csv`` (the training curves),
``known_model.pt`` (the known split's network) and, with ``--sim-data``, ``sim_model.pt`` and
``sim_vs_real_patches.png``. Bad input: one line, exit 2, nothing written.
"""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

from bayesgrasp.core.errors import InputError
from bayesgrasp.core.formatting import num, pct
from bayesgrasp.core.options import Parser, run_guarded
from bayesgrasp.core.outputs import check_dir, staged_dir

PROG = "python -m bayesgrasp.benchmarks.real_patches"
ARCHS = ("quick", "compact", "paper")
MODELS = ("scg", "vision")
SPLITS = ("known", "grouped", "loo")
VALIDATION_FRACTION = 0.15
"""Share of the training grasps set aside to pick the epoch (the quick preset's)."""


@dataclasses.dataclass(frozen=True)
class RealPatchesConfig:
    """What the benchmark ran: the folder, the network kind and architecture, the splits, the
    simulated dataset (None: no sim-to-real), the seed of every split and training, the epoch cap
    (None: the quick preset's 60), torch threads, an ImageNet weights file, and ``ensemble``: on
    the known split, how many networks (training seeds ``seed``, ``seed + 1``, ...; the same
    split and validation grasps) answer together by their mean class probabilities (1: one)."""

    vpt_dir: str
    model: str = "scg"
    arch: str = "quick"
    splits: tuple[str, ...] = SPLITS
    sim_data: str | None = None
    seed: int = 0
    epochs: int | None = None
    num_threads: int | None = None
    weights_path: str | None = None
    input_px: int | None = None
    class_weighting: bool = True
    ensemble: int = 1
    mirror_augment: bool = False

    def __post_init__(self) -> None:
        if self.model not in MODELS:
            raise InputError(f"--model must be one of {', '.join(MODELS)}, got {self.model!r}")
        if self.arch not in ARCHS:
            raise InputError(f"--arch must be one of {', '.join(ARCHS)}, got {self.arch!r}")
        bad = [s for s in self.splits if s not in SPLITS]
        if bad or not self.splits:
            raise InputError(f"--splits must be a comma-separated subset of {','.join(SPLITS)}, got {bad or 'none'}")
        if not isinstance(self.seed, int) or self.seed < 0:
            raise InputError(f"--seed must be an integer >= 0, got {self.seed!r}")
        if self.epochs is not None and not (1 <= self.epochs <= 10_000):
            raise InputError(f"--epochs must be in 1..10000, got {self.epochs}")
        if self.input_px is not None and not (32 <= self.input_px <= 224):
            raise InputError(f"--input-px must be in 32..224, got {self.input_px}")
        if not isinstance(self.ensemble, int) or not (1 <= self.ensemble <= 20):
            raise InputError(f"--ensemble must be an integer in 1..20, got {self.ensemble!r}")

    def train_config(self, patch_px: int | None = None):
        """The ``TrainConfig`` of every training: the quick preset's schedule with ``arch``'s network."""
        from bayesgrasp.learning.real_patches import REAL_PATCH_MM
        from bayesgrasp.learning.train_config import TrainConfig

        over = dict(seed=self.seed, num_threads=self.num_threads, patch_px=patch_px or REAL_PATCH_MM)
        if self.arch != "quick":
            over.update(arch=self.arch, input_px=None)
        if self.epochs is not None:
            over.update(epochs=self.epochs, min_epochs=min(20, self.epochs))
        if self.weights_path is not None:
            over["weights_path"] = self.weights_path
        if self.input_px is not None:
            over["input_px"] = self.input_px
        over["class_weighting"] = self.class_weighting
        over["mirror_augment"] = self.mirror_augment
        return TrainConfig.quick(**over)


# ---------------------------------------------------------------------------------------------
# figures


def _split_validation(entries, rng):
    from bayesgrasp.learning.real_patches import grouped_split

    return grouped_split(entries, VALIDATION_FRACTION, rng)


def _fit_real(folder, train_entries, test_entries, cfg, kind: str, desc: str, rng):
    """(FitResult, train, validation, test datasets) of one training on real patches."""
    from bayesgrasp.learning import networks
    from bayesgrasp.learning.fitting import fit
    from bayesgrasp.learning.real_patches import RealPatchDataset

    threshold = networks.model_kind(kind).threshold
    n = cfg.resolved(kind).input_px
    train_entries = [e for e in train_entries if e.file is not None]
    is_val = _split_validation(train_entries, rng)
    tr = RealPatchDataset(folder, [e for e, v in zip(train_entries, is_val) if not v], threshold, n)
    va = RealPatchDataset(folder, [e for e, v in zip(train_entries, is_val) if v], threshold, n)
    te = RealPatchDataset(folder, test_entries, threshold, n)
    if len(tr) == 0 or len(te) == 0:
        raise InputError(f"split {desc}: {len(tr)} training and {len(te)} test patches present; both must be > 0")
    return fit(tr, va, te, kind, cfg, progress=True, desc=desc), tr, va, te


def _ensemble(cfg, kind: str, first, tr, va, te, config) -> tuple[dict, list]:
    """The known split answered by ``config.ensemble`` networks: ``first`` (training seed
    ``cfg.seed``) and one more per seed ``cfg.seed + k``, each fitted on ``first``'s training,
    validation and test patches ``tr``, ``va``, ``te``; their mean class probabilities give the
    answer. Returns the members' figures and, under ``ensemble_figures``, the ensemble's (train
    and test accuracy, balanced accuracy, AUC, majority baseline) in the row's keys; and the fits."""
    from bayesgrasp.learning.fitting import fit, materialise
    from bayesgrasp.learning.metrics import classification_figures

    fits = [first]
    for k in range(1, config.ensemble):
        member = dataclasses.replace(cfg, seed=cfg.seed + k)
        fits.append(fit(tr, va, te, kind, member, progress=True, desc=f"known split, member {k + 1}"))

    def answer(ds) -> dict:
        x, y = materialise(ds)
        return classification_figures(y.numpy(), mean_log_probs(fits, x), first.majority_class)

    train_fig, test_fig = answer(tr), answer(te)
    figures = {
        "ensemble": config.ensemble,
        "ensemble_members": [
            {
                "seed": cfg.seed + k,
                "test_accuracy": f.test["accuracy"],
                "balanced_accuracy": f.test["balanced_accuracy"],
                "auc": f.test["auc"],
                "epochs_run": len(f.history),
                "best_epoch": f.best_epoch,
            }
            for k, f in enumerate(fits)
        ],
        "ensemble_figures": {
            "train_accuracy": train_fig["accuracy"],
            "test_accuracy": test_fig["accuracy"],
            "balanced_accuracy": test_fig["balanced_accuracy"],
            "auc": test_fig["auc"],
            "majority_accuracy": test_fig["majority_accuracy"],
        },
    }
    return figures, fits


def mean_log_probs(fits: list, x):
    """(N, 2) log of the mean class probabilities of ``fits``' networks on the images ``x``
    (one network: its own; softmax of it gives the mean back)."""
    import torch

    from bayesgrasp.learning.fitting import predict

    probs = [torch.softmax(predict(f.model, x), 1) for f in fits]
    return torch.log(torch.stack(probs).mean(0).clamp_min(1e-12))


def prior_decision(fits: list, te, class_weighting: bool) -> dict:
    """The known split answered under the training set's class shares (issue 24): a chosen
    decision rule, fixed before any test figure was seen, not a threshold fitted to one.

    A loss weighted n / (2 n_c) per class (``TrainConfig.class_weighting``) trains the networks
    toward the posterior of a *balanced* training set; the answer that maximises accuracy, the
    figure the paper reports, is the class that maximises that posterior times the training
    set's class shares n_c / n (Bayes' rule; the counts of the first fit's training figures, the
    patches every member was fitted on). The mean class probabilities of ``fits`` (one network
    or an ensemble) are corrected so; unweighted, the network's own answer already is that
    decision (nothing changes). AUC is unchanged by it (a constant shift of the log-odds);
    accuracy and balanced accuracy move the opposite ways. Test figures, as
    ``classification_figures`` gives them."""
    import torch

    from bayesgrasp.learning.fitting import materialise
    from bayesgrasp.learning.metrics import classification_figures

    x, y = materialise(te)
    logp = mean_log_probs(fits, x)
    if class_weighting:
        train = fits[0].train
        counts = torch.tensor([train["n"] - train["n_positive"], train["n_positive"]]).float()
        logp = logp + torch.log(counts.clamp(min=1.0) / train["n"])  # a class absent counted once, as class_weights
    return classification_figures(y.numpy(), logp, fits[0].majority_class)


def _row(name: str, f, n_train: int, paper: float | None, extra: dict | None = None) -> dict:
    t = f.test
    return {
        "split": name,
        "n_train": n_train,
        "n_test": t["n"],
        "test_positive_share": t["n_positive"] / t["n"] if t["n"] else None,
        "train_accuracy": f.train["accuracy"],
        "test_accuracy": t["accuracy"],
        "balanced_accuracy": t["balanced_accuracy"],
        "auc": t["auc"],
        "majority_accuracy": t["majority_accuracy"],
        "paper_accuracy": paper,
        "validation_accuracy": f.validation["accuracy"] if f.validation["n"] else None,
        "epochs_run": len(f.history),
        "best_epoch": f.best_epoch,
        **(extra or {}),
    }


def _pct(x) -> str:
    return pct(x, suffix=" %")


def format_table(rows: list[dict], title: str) -> list[str]:
    """The markdown table of the split rows."""
    lines = [
        f"### {title}",
        "",
        "| split | train / test patches | test positive share | train acc. | test acc. | balanced acc. | AUC "
        "| majority | paper acc. |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['split']} | {r['n_train']} / {r['n_test']} | {_pct(r['test_positive_share'])} | "
            f"{_pct(r['train_accuracy'])} | {_pct(r['test_accuracy'])} | {num(r['balanced_accuracy'])} | "
            f"{num(r['auc'])} | {_pct(r['majority_accuracy'])} | {_pct(r['paper_accuracy'])} |"
        )
    return lines


def _mean(values) -> float | None:
    v = [x for x in values if x is not None and not math.isnan(x)]
    return sum(v) / len(v) if v else None


def side_by_side(path: Path, folder, real_entries, sim_data, sim_grasps, rng, per_object: int = 4) -> None:
    """Per known object a row of ``per_object`` real patches and as many simulated ones, each
    shown 140 mm across (real: as published, 100 px at 1.4 mm/px; ours cut at 140 px = 140 mm)."""
    import numpy as np
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from bayesgrasp.learning import vpt
    from bayesgrasp.learning.real_patches import REAL_PATCH_MM, REAL_PATCH_PX, RealPatchDataset

    objects = sorted({e.object_name for e in real_entries if e.file is not None})
    fig = Figure(figsize=(2 * per_object * 1.1, len(objects) * 1.25 + 0.5))
    FigureCanvasAgg(fig)
    axes = fig.subplots(len(objects), 2 * per_object, squeeze=False)
    for r, name in enumerate(objects):
        real = [e for e in real_entries if e.object_name == name and e.file is not None]
        pick = rng.choice(len(real), size=min(per_object, len(real)), replace=False)
        ds = RealPatchDataset(folder, [real[int(i)] for i in pick], 0.85, REAL_PATCH_PX)
        sim_rows = np.asarray([g for g in sim_grasps if sim_data.object_name[g] == name], dtype=np.int64)
        sim_pick = (
            sim_rows[rng.choice(len(sim_rows), size=min(per_object, len(sim_rows)), replace=False)]
            if len(sim_rows)
            else []
        )
        sds = vpt.PatchDataset(sim_data, REAL_PATCH_PX, 0.85, sim_pick, REAL_PATCH_MM) if len(sim_pick) else None
        for c in range(2 * per_object):
            ax = axes[r][c]
            ax.set_xticks([])
            ax.set_yticks([])
            if c < per_object and c < len(ds):
                ax.imshow(ds.image(c))
                ax.set_xlabel(f"real {ds.entries[c].score:.2f}", fontsize=6)
            elif c >= per_object and sds is not None and c - per_object < len(sds):
                i = c - per_object
                ax.imshow(sds.image(i))
                ax.set_xlabel(f"sim {float(sim_data.score[sds.indices[i]]):.2f}", fontsize=6)
            else:
                ax.axis("off")
        axes[r][0].set_ylabel(name, fontsize=7)
    fig.suptitle(
        f"real (left, the authors' patches) and simulated (right, ours) patches, {REAL_PATCH_MM} mm across, "
        "finger line horizontal; label: eq. 1 score",
        fontsize=8,
    )
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def _meta(kind: str, cfg, f, world: str | None) -> dict:
    """The checkpoint metadata of ``learning.checkpoints`` for the network of ``FitResult`` ``f``."""
    from bayesgrasp.learning import networks
    from bayesgrasp.learning.checkpoints import CHECKPOINT_FORMAT

    mk = networks.model_kind(kind)
    return {
        "format": CHECKPOINT_FORMAT,
        "config": dataclasses.asdict(cfg.resolved(kind)),
        "model_kind": kind,
        "arch": cfg.arch,
        "backbone": f.model.backbone_name,
        "input_px": f.model.input_px,
        "patch_px": f.model.patch_px,
        "channels": f.model.channels,
        "label_rule": mk.label_rule,
        "threshold": mk.threshold,
        "seed": cfg.seed,
        "weights_source": f.weights_source,
        "holdout_object": None,
        "world": world,
    }


def run(config: RealPatchesConfig, out_tmp: Path) -> dict:
    """Every training and figure of ``config``, written into ``out_tmp``; returns the JSON document."""
    import numpy as np

    from bayesgrasp import __version__
    from bayesgrasp.core.paper import paper_holdout_accuracy, paper_known_accuracy
    from bayesgrasp.learning import networks
    from bayesgrasp.learning.checkpoints import save_checkpoint
    from bayesgrasp.learning.fitting import materialise, predict, write_history
    from bayesgrasp.learning.metrics import classification_figures
    from bayesgrasp.learning.real_patches import REAL_MM_PER_PX, REAL_PATCH_MM, VPTFolder, straddling_grasps
    from bayesgrasp.learning.real_patches import grouped_split as grouped

    folder = VPTFolder(config.vpt_dir)
    kind = config.model
    cfg = config.train_config()
    sim = None
    if config.sim_data is not None:
        from bayesgrasp.learning.vpt import load_vpt

        sim = load_vpt(config.sim_data)  # checked before any training
    paper_known, paper_loo = paper_known_accuracy(), paper_holdout_accuracy()
    is_scg = kind == "scg"
    train_list, test_list = folder.read_list("train_dataset.txt"), folder.read_list("test_dataset.txt")
    lists = [train_list.summary(), test_list.summary()]
    rows, results = [], {}
    known_fit = None
    rc = cfg.resolved(kind)
    title = (
        f"{kind} ({networks.model_kind(kind).label_rule}), arch {config.arch} ({rc.arch}, {rc.input_px} px"
        f"{', class-weighted' if rc.class_weighting else ', unweighted'})"
    )

    def seeded(split: str) -> np.random.Generator:
        return np.random.default_rng(np.random.SeedSequence(config.seed, spawn_key=(SPLITS.index(split),)))

    if "known" in config.splits:
        f, tr, va, te = _fit_real(
            folder, train_list.entries, test_list.entries, cfg, kind, "known split", seeded("known")
        )
        known_fit = f
        straddle = straddling_grasps(train_list.present, test_list.present)
        extra = {"straddling_grasps": straddle, "paper_train_accuracy": paper_known["train"] if is_scg else None}
        fits = [f]
        if config.ensemble > 1:
            figures, fits = _ensemble(cfg, kind, f, tr, va, te, config)
            extra.update(figures)
        prior = prior_decision(fits, te, cfg.resolved(kind).class_weighting)
        extra["training_prior"] = {k: prior[k] for k in ("accuracy", "balanced_accuracy", "auc", "n", "n_positive")}
        row = _row("known (published lists)", f, len(tr), paper_known["test"] if is_scg else None, extra)
        if config.ensemble > 1:  # the row's figures are the ensemble's; each member's are kept beside
            row.update(row.pop("ensemble_figures"))
            row["split"] = f"known (published lists), ensemble of {config.ensemble}"
        rows.append(row)
        results["known"] = {**rows[-1], "n_validation": len(va), "weights_source": f.weights_source}
        write_history(list(f.history), out_tmp, f"{title}: known split", f.best_epoch)
        (out_tmp / "history.csv").rename(out_tmp / "curves_known.csv")
        (out_tmp / "history.png").rename(out_tmp / "curves_known.png")
        save_checkpoint(out_tmp / "known_model.pt", _meta(kind, cfg, f, "real (the authors' VPT patches)"), f.model)
    if "grouped" in config.splits:
        pool = list(train_list.present) + list(test_list.present)
        share = len(test_list.present) / len(pool)
        is_test = grouped(pool, share, seeded("grouped"))
        f, tr, va, te = _fit_real(
            folder,
            [e for e, t in zip(pool, is_test) if not t],
            [e for e, t in zip(pool, is_test) if t],
            cfg,
            kind,
            "grouped by grasp",
            seeded("grouped"),
        )
        rows.append(_row(f"grouped by grasp (random, {100 * share:.0f} % test)", f, len(tr), None))
        results["grouped"] = {**rows[-1], "n_validation": len(va)}
        write_history(list(f.history), out_tmp, f"{title}: split grouped by grasp", f.best_epoch)
        (out_tmp / "history.csv").rename(out_tmp / "curves_grouped.csv")
        (out_tmp / "history.png").rename(out_tmp / "curves_grouped.png")
    if "loo" in config.splits:
        loo = {}
        for name in folder.leave_one_out_objects():
            fo = folder.folder_of(name)
            ltr, lte = folder.read_list(f"{fo}/unknowntrain.txt"), folder.read_list(f"{fo}/unknowntest.txt")
            lists += [ltr.summary(), lte.summary()]
            leaked = sum(e.object_name == name for e in ltr.present)
            f, tr, va, te = _fit_real(folder, ltr.entries, lte.entries, cfg, kind, f"leave out {name}", seeded("loo"))
            rows.append(
                _row(
                    f"leave-one-out {name}",
                    f,
                    len(tr),
                    paper_loo.get(name) if is_scg else None,
                    {"held_out_in_training": leaked},
                )
            )
            loo[name] = rows[-1]
            write_history(list(f.history), out_tmp, f"{title}: leave out {name}", f.best_epoch)
            (out_tmp / "history.csv").rename(out_tmp / f"curves_loo_{name}.csv")
            (out_tmp / "history.png").rename(out_tmp / f"curves_loo_{name}.png")
        if loo:
            mean = {
                k: _mean(r[k] for r in loo.values())
                for k in ("test_accuracy", "balanced_accuracy", "auc", "majority_accuracy", "paper_accuracy")
            }
            rows.append(
                {
                    "split": "leave-one-out mean",
                    "n_train": sum(r["n_train"] for r in loo.values()),
                    "n_test": sum(r["n_test"] for r in loo.values()),
                    "test_positive_share": None,
                    "train_accuracy": None,
                    **{k: mean[k] for k in mean},
                }
            )
            results["loo"] = {"objects": loo, "mean": mean}
    doc = {
        "benchmark": "real_patches",
        "config": {**dataclasses.asdict(config), "train_config": dataclasses.asdict(cfg.resolved(kind))},
        "seed": config.seed,
        "real_patch": {"px": 100, "mm_per_px": REAL_MM_PER_PX, "field_mm": REAL_PATCH_MM},
        "lists": lists,
        "known_test_accuracy": results.get("known", {}).get("test_accuracy"),
        "known_test_accuracy_training_prior": results.get("known", {}).get("training_prior", {}).get("accuracy"),
        "splits": results,
        "paper": {"known": paper_known, "leave_one_out": paper_loo, "leave_one_out_mean": _mean(paper_loo.values())},
        "bayesgrasp_version": __version__,
    }
    md = [
        f"# Our learning stack on the authors' real VPT patches ({config.vpt_dir})",
        "",
        *format_table(rows, title),
        "",
        f"weights: {known_fit.weights_source if known_fit else '-'}; seed {config.seed}; missing patches per list: "
        + "; ".join(f"{s['list']} {s['listed'] - s['present']} of {s['listed']}" for s in lists),
    ]
    if "training_prior" in results.get("known", {}):
        tp = results["known"]["training_prior"]
        md.append(
            f"known split answered under the training set's class shares (`prior_decision`; the paper reports "
            f"accuracy): test accuracy {_pct(tp['accuracy'])}, balanced {num(tp['balanced_accuracy'])}, "
            f"AUC {num(tp['auc'])}"
        )
    if "ensemble_members" in results.get("known", {}):
        md.append(
            "known split's members alone (seed: test accuracy, AUC): "
            + ", ".join(
                f"{m['seed']}: {_pct(m['test_accuracy'])}, {num(m['auc'])}"
                for m in results["known"]["ensemble_members"]
            )
        )
    if sim is not None:
        from bayesgrasp.learning.fitting import fit
        from bayesgrasp.learning.real_patches import RealPatchDataset
        from bayesgrasp.learning.splits import make_splits

        scfg = config.train_config(patch_px=REAL_PATCH_MM)
        s_tr, s_va, s_te = make_splits(sim, kind, scfg)
        sf = fit(s_tr, s_va, s_te, kind, scfg, progress=True, desc="simulated data")
        threshold = networks.model_kind(kind).threshold
        n = scfg.resolved(kind).input_px
        real_all = RealPatchDataset(folder, list(train_list.present) + list(test_list.present), threshold, n)
        x_r, y_r = materialise(real_all)
        sim_on_real = classification_figures(y_r.numpy(), predict(sf.model, x_r), sf.majority_class)
        s2r = {"sim_test": sf.test, "real_all": sim_on_real, "n_sim_train": len(s_tr)}
        r2s = None
        if known_fit is not None:
            x_s, y_s = materialise(s_te)
            r2s = classification_figures(y_s.numpy(), predict(known_fit.model, x_s), known_fit.majority_class)
        doc["sim_to_real"] = {
            "sim_data": config.sim_data,
            "sim_world": sim.world,
            "sim_patch_px": REAL_PATCH_MM,
            "trained_on_sim_evaluated_on_real": s2r,
            "trained_on_real_evaluated_on_sim_test": r2s,
        }
        save_checkpoint(out_tmp / "sim_model.pt", _meta(kind, scfg, sf, sim.world), sf.model)
        write_history(list(sf.history), out_tmp, f"{title}: trained on simulated data", sf.best_epoch)
        (out_tmp / "history.csv").rename(out_tmp / "curves_sim.csv")
        (out_tmp / "history.png").rename(out_tmp / "curves_sim.png")
        sim_grasps = s_te.indices if hasattr(s_te, "indices") else []
        side_by_side(
            out_tmp / "sim_vs_real_patches.png",
            folder,
            list(test_list.present),
            s_te.data,
            sim_grasps,
            np.random.default_rng(config.seed),
        )
        md += [
            "",
            f"### Sim-to-real ({config.sim_data}, world {sim.world}; our patches cut at {REAL_PATCH_MM} mm)",
            "",
            "| trained on | evaluated on | patches | accuracy | balanced acc. | AUC | majority |",
            "|---|---|---|---|---|---|---|",
            f"| simulated | simulated test split | {sf.test['n']} | {_pct(sf.test['accuracy'])} | "
            f"{num(sf.test['balanced_accuracy'])} | {num(sf.test['auc'])} | {_pct(sf.test['majority_accuracy'])} |",
            f"| simulated | real (both published lists) | {sim_on_real['n']} | {_pct(sim_on_real['accuracy'])} | "
            f"{num(sim_on_real['balanced_accuracy'])} | {num(sim_on_real['auc'])} | "
            f"{_pct(sim_on_real['majority_accuracy'])} |",
        ]
        if r2s is not None:
            md.append(
                f"| real (known split) | simulated test split | {r2s['n']} | {_pct(r2s['accuracy'])} | "
                f"{num(r2s['balanced_accuracy'])} | {num(r2s['auc'])} | {_pct(r2s['majority_accuracy'])} |"
            )
        md += ["", "side by side: sim_vs_real_patches.png"]
    doc["table_markdown"] = "\n".join(md)
    return doc


def main(argv: list[str] | None = None) -> int:
    p = Parser(prog=PROG, description=__doc__.split("\n\n")[0], epilog=__doc__.split("\n\n", 2)[2])
    p.add_argument("--vpt-dir", required=True, metavar="DIR", help="a local copy of the authors' 'VPT Dataset' folder")
    p.add_argument("--out", default="results/real_patches", metavar="DIR", help="output folder")
    p.add_argument("--model", choices=MODELS, default="scg", help="scg (score > 0.85) or vision (score > 0.5)")
    p.add_argument(
        "--arch",
        choices=ARCHS,
        default="quick",
        help="quick: the quick preset's plain CNN at 32 px; compact: MobileNetV3-Small at 64 px; paper: VGG-16 / ResNet-50 at 224 px",
    )
    p.add_argument("--splits", default=",".join(SPLITS), help="comma-separated subset of known,grouped,loo")
    p.add_argument("--sim-data", metavar="FILE.h5", help="one of our VPT files: sim-to-real both ways (default: none)")
    p.add_argument("--seed", type=int, default=0, help="seed of every split and training")
    p.add_argument("--epochs", type=int, help="epoch cap of every training (default: the quick preset's 60)")
    p.add_argument("--threads", type=int, help="torch CPU threads (default: torch's)")
    p.add_argument(
        "--weights", metavar="PATH", help="ImageNet state dict for --arch compact/paper (default: the cache)"
    )
    p.add_argument(
        "--input-px", type=int, help="network input side [px] (default: the arch's, 32 quick / 64 compact / 224 paper)"
    )
    p.add_argument(
        "--ensemble",
        type=int,
        default=1,
        metavar="K",
        help="on the known split, K networks (training seeds S..S+K-1, the same split) answer by their mean class "
        "probabilities; each member's figures are reported beside",
    )
    p.add_argument(
        "--unweighted",
        action="store_true",
        help="no class weighting of the loss (the quick preset weights by inverse class frequency; the paper does not)",
    )
    p.add_argument(
        "--mirror",
        action="store_true",
        help="mirror each training patch at random, left-right and up-down (TrainConfig.mirror_augment; the "
        "authors' training flips left-right)",
    )
    a = p.parse_args(argv)

    def body() -> int:
        config = RealPatchesConfig(
            vpt_dir=a.vpt_dir,
            model=a.model,
            arch=a.arch,
            splits=tuple(s.strip() for s in a.splits.split(",") if s.strip()),
            sim_data=a.sim_data,
            seed=a.seed,
            epochs=a.epochs,
            num_threads=a.threads,
            weights_path=a.weights,
            input_px=a.input_px,
            class_weighting=not a.unweighted,
            ensemble=a.ensemble,
            mirror_augment=a.mirror,
        )
        if a.sim_data is not None and not Path(a.sim_data).is_file():
            raise InputError(f"--sim-data {a.sim_data}: file not found")
        from bayesgrasp.learning.real_patches import VPTFolder

        VPTFolder(config.vpt_dir)  # a bad folder is refused before anything is made
        out = check_dir(a.out)
        config.train_config()  # a bad --weights / --threads is refused here
        with staged_dir(out) as tmp:  # everything or nothing
            doc = run(config, tmp)
            (tmp / "results.md").write_text(doc["table_markdown"] + "\n")
            (tmp / "results.json").write_text(json.dumps(_strict(doc), indent=2) + "\n")
        print(doc["table_markdown"])
        print(f"wrote {out / 'results.md'} and {out / 'results.json'}")
        return 0

    return run_guarded(PROG, body)


def _strict(o):
    from bayesgrasp.learning.checkpoints import json_default, no_nan

    return json.loads(json.dumps(no_nan(o), default=json_default))


if __name__ == "__main__":
    raise SystemExit(main())
