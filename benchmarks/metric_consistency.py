"""Validation of the eq. 1 metric (paper Sec. V.A, Fig. 7): against Hogan's metric and the truth.

    python -m bayesgrasp.benchmarks.metric_consistency [--preset quick|paper] [--out DIR] [--seed S]

For N grasps on each known object (paper: 50; ``quick``: 10), each grasp is run through the
shake protocol and then shaken on (``sim/hogan.py``) until the object drops or ``max_time_s``
(paper: 300 s; ``quick``: 60 s). Per grasp: our score (eq. 1 on the protocol's tactile image),
Hogan's metric (time survived / max_time_s) and the class the simulator's truth gives
(``bayesgrasp/core/truth_class.py``). Written to DIR (default ``results/metric_consistency/PRESET``):

  grasps.csv         one row per grasp (inputs, truth, both metrics, classes)
  trials.npz         tactile counts, taxel forces [N] and truth arrays (for the calibration)
  scatter.png        our score against Hogan's metric, per object (cf. Fig. 7), with Spearman rho
  confusion.csv/png  metric class (columns) against truth class (rows), valid grasps
  (summary.json also has the same for the twist variant of the metric, ``score_tactile_twist``)
  precision_recall.csv  per-class precision, recall and support
  config.json        the benchmark config, seed and the full cell config
  summary.json       Spearman rho, confusion matrix, precision/recall, accuracy, timings, cost

Grasp distribution (``GraspSampling``; the same in both presets): each object alone, placed
at random by ``Cell.new_scene(scene_seed)``, ``grasps_per_scene`` grasps per placement. The
grasp pixel is uniform over the object's pixels in the global image (so the offset from the
centre of mass is spread over the object's whole length: off-COM grasps are as likely as their
share of the object). The finger-line angle is, with probability ``uniform_angle_fraction``
(0.5), uniform in [0, 180) deg; otherwise across the object: the minor axis of the object's
pixels (perpendicular to their principal axis) plus a uniform jitter of
+-``cross_jitter_deg`` (20 deg). Uniform angles give failures (fingers on the object's ends,
on top of it, beside it) and awkward grasps; cross grasps lift, and those far from the centre
of mass slip or fall. Trials the simulator marks invalid (penetration, speed, warnings) are
redrawn until N valid ones or ``max_attempts_factor`` x N draws; their count is reported.

Why one module of about 630 lines (issue 26): one benchmark, read top to bottom: its config
and grasp sampling, the run (``collect``, with its typed ``Collected`` result), the analysis
(confusion, agreement) that ``tactile_calibration`` reuses, and the outputs and command.
"""

from __future__ import annotations

import csv
import dataclasses
import math
import platform
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from bayesgrasp.core.constants import FALLING_MAX_SCORE, STABLE_MIN_SCORE
from bayesgrasp.core.errors import InputError, UnknownNameError, check_count, check_positive, check_range
from bayesgrasp.core.metric import (
    CLASS_NAMES,
    MetricConfig,
    TwistMetricConfig,
    score_tactile,
    score_tactile_twist,
)
from bayesgrasp.core.options import ConfigOptions, Parser, option, run_guarded
from bayesgrasp.core.truth_class import TruthClassConfig, truth_class


def _known_objects() -> tuple[str, ...]:
    from bayesgrasp.sim.objects.registry import object_names

    return tuple(object_names("known"))


@dataclass(frozen=True)
class GraspSampling:
    """How grasps are drawn on an object (module docstring).

    uniform_angle_fraction: share of grasps with a uniform angle in [0, 180) deg [1].
    cross_jitter_deg: half-width of the uniform jitter around the cross-object angle [deg].
    grasps_per_scene: grasps per random placement of the object.
    """

    uniform_angle_fraction: float = 0.5
    cross_jitter_deg: float = 20.0
    grasps_per_scene: int = 5

    def __post_init__(self) -> None:
        check_range("uniform_angle_fraction", self.uniform_angle_fraction, 0.0, 1.0)
        check_range("cross_jitter_deg", self.cross_jitter_deg, 0.0, 90.0, "deg")
        if not (isinstance(self.grasps_per_scene, int) and self.grasps_per_scene >= 1):
            raise InputError(f"grasps_per_scene must be an integer >= 1, got {self.grasps_per_scene!r}")


@dataclass(frozen=True)
class ConsistencyConfig:
    """Everything the benchmark does; saved with its outputs.

    grasps_per_object: valid grasps per object (paper: 50).
    max_time_s, check_interval_s: Hogan's benchmark (``bayesgrasp.sim.hogan.HoganConfig``) [s].
    max_attempts_factor: at most this many times grasps_per_object draws per object.
    counts_per_n: tactile calibration [counts/N]; None = the cell's default.
    nthread: threads of the simulation batch (0: this machine's CPUs).
    """

    preset: str = "paper"
    objects: tuple[str, ...] = field(default_factory=_known_objects)
    grasps_per_object: int = option(50, "valid grasps per object (paper: 50)", metavar="N")
    max_time_s: float = option(300.0, "Hogan's benchmark: longest shaking [s] (paper: 300)", metavar="T")
    check_interval_s: float = 0.25
    max_attempts_factor: float = 3.0
    counts_per_n: float | None = option(None, "tactile calibration [counts/N] (default: the cell's)", metavar="C")
    nthread: int = option(0, "simulation threads (0: all CPUs)", metavar="N")
    sampling: GraspSampling = field(default_factory=GraspSampling)
    truth: TruthClassConfig = field(default_factory=TruthClassConfig)
    metric: MetricConfig = field(default_factory=MetricConfig)
    twist: TwistMetricConfig = field(default_factory=TwistMetricConfig)
    world: str = option("text", "the world (sim/worlds.py) the grasps run in: text, paper, harsh", metavar="W")

    def __post_init__(self) -> None:
        from bayesgrasp.sim.objects.registry import object_names
        from bayesgrasp.sim.worlds import check_world_name

        check_world_name(self.world)

        valid = object_names()
        for o in self.objects:
            if o not in valid:
                raise UnknownNameError(f"unknown object {o!r}; valid names: {', '.join(valid)}")
        n = self.grasps_per_object if isinstance(self.grasps_per_object, int) else 0
        check_count(
            "grasps_per_object",
            self.grasps_per_object,
            1,
            1000,
            f"each grasp is shaken for up to max_time_s; {n} x {len(self.objects)} objects x "
            f"{self.max_time_s:g} s is up to {n * len(self.objects) * self.max_time_s / 3600:,.0f} h simulated",
        )
        check_positive("max_time_s", self.max_time_s, "s")
        check_range("max_time_s", self.max_time_s, 0.0, 3600.0, "s")
        check_positive("check_interval_s", self.check_interval_s, "s")
        check_range("max_attempts_factor", self.max_attempts_factor, 1.0, 100.0)
        if self.counts_per_n is not None:
            check_positive("counts_per_n", self.counts_per_n, "counts/N")
        check_count("nthread", self.nthread, 0, 256)

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


PRESETS = {
    # the paper's Sec. V.A: 50 grasps on each of the 5 known objects, 300 s of shaking
    "paper": ConsistencyConfig(preset="paper", grasps_per_object=50, max_time_s=300.0),
    # a few minutes on 2 cores: 10 per object, 60 s of shaking
    "quick": ConsistencyConfig(preset="quick", grasps_per_object=10, max_time_s=60.0),
    # the smoke test of `bayesgrasp reproduce --preset tiny`: 2 per object, 10 s of shaking
    "tiny": ConsistencyConfig(preset="tiny", grasps_per_object=2, max_time_s=10.0),
}


# ----------------------------------------------------------------------------- sampling
def sample_grasps(mask: np.ndarray, n: int, rng: np.random.Generator, sampling: GraspSampling) -> list:
    """``n`` grasps on the pixels of ``mask`` (bool (H, W)), drawn as the module docstring says
    (``bayesgrasp.datagen.sampling.sample_pixel_grasps``)."""
    from bayesgrasp.datagen.sampling import sample_pixel_grasps
    from bayesgrasp.sim import Grasp

    uva = sample_pixel_grasps(mask, n, rng, sampling.uniform_angle_fraction, sampling.cross_jitter_deg)
    return [Grasp(float(u), float(v), float(a)) for u, v, a in uva]


def _com_pixel(cell, scene) -> tuple[float, float]:
    """Pixel of object 0's centre of mass in the scene's global image."""
    import mujoco

    from bayesgrasp.sim.camera import world_to_pixel

    pose = scene.object_poses[0]
    rot = np.zeros(9)
    mujoco.mju_quat2Mat(rot, pose[3:7])
    com = pose[:3] + rot.reshape(3, 3) @ np.asarray(cell.cell_model.objects[0].com_m)
    return world_to_pixel(cell.config.camera, com, 0.0)


# ----------------------------------------------------------------------------- running
@dataclass(frozen=True)
class CollectStats:
    """The simulation's cost: wall and simulated time [s], attempts and invalid trials per object."""

    wall_s: float
    sim_s: float
    attempts: dict[str, int]
    invalid: dict[str, int]


@dataclass(frozen=True)
class Collected:
    """What ``collect`` gives besides the per-grasp rows: the per-trial arrays (``trials.npz``), the
    cost, and the cell's and Hogan's configs (as dicts, as saved)."""

    arrays: dict[str, np.ndarray]
    stats: CollectStats
    cell_config: dict
    hogan: dict


def collect(config: ConsistencyConfig, seed: int, progress: bool = True) -> tuple[list[dict], Collected]:
    """Run the grasps of every object; returns per-grasp rows and the ``Collected`` arrays and stats."""
    from tqdm import tqdm

    from bayesgrasp.sim import Cell
    from bayesgrasp.sim.hogan import HoganConfig, run_hogan
    from bayesgrasp.sim.objects.registry import get_object
    from bayesgrasp.sim.worlds import get_world

    cell_cfg = get_world(config.world).cell
    if config.counts_per_n is not None:
        cell_cfg = dataclasses.replace(
            cell_cfg, tactile=dataclasses.replace(cell_cfg.tactile, counts_per_n=config.counts_per_n)
        )
    hogan = HoganConfig(max_time_s=config.max_time_s, check_interval_s=config.check_interval_s)
    master = np.random.default_rng(seed)
    rows: list[dict] = []
    arrays = {
        k: []
        for k in (
            "tactile_counts",
            "taxel_forces_n",
            "pad_channels",
            "lifted",
            "drop_phase",
            "rotation_deg",
            "slide_mm",
            "valid",
            "object_index",
        )
    }
    stats = {"wall_s": 0.0, "sim_s": 0.0, "attempts": {}, "invalid": {}}
    bar = tqdm(
        total=len(config.objects) * config.grasps_per_object,
        unit="grasp",
        desc="metric consistency",
        disable=not progress,
    )
    for oi, name in enumerate(config.objects):
        rng = np.random.default_rng(master.integers(2**63))
        cell = Cell([get_object(name)], cell_cfg)
        n_valid, attempts, invalid = 0, 0, 0
        max_attempts = int(math.ceil(config.max_attempts_factor * config.grasps_per_object))
        while n_valid < config.grasps_per_object and attempts < max_attempts:
            need = min(config.grasps_per_object - n_valid, max_attempts - attempts)
            per = config.sampling.grasps_per_scene
            scenes, grasps, seeds, coms = [], [], [], []
            while len(grasps) < need:
                scene_seed = int(rng.integers(2**31))
                scene = cell.new_scene(scene_seed)
                k = min(per, need - len(grasps))
                for g in sample_grasps(scene.object_mask == 1, k, rng, config.sampling):
                    scenes.append(scene)
                    grasps.append(g)
                    seeds.append(int(rng.integers(2**31)))
                    coms.append(_com_pixel(cell, scene))
            t0 = time.perf_counter()
            results = run_hogan(cell, scenes, grasps, seeds, hogan, nthread=config.nthread, progress=progress)
            stats["wall_s"] += time.perf_counter() - t0
            for res, com in zip(results, coms):
                attempts += 1
                stats["sim_s"] += res.sim_time_s
                if not res.valid:
                    invalid += 1
                    rows.append(_row(name, res, com, config))
                    _append(arrays, res, oi)
                    continue
                if n_valid >= config.grasps_per_object:
                    continue
                n_valid += 1
                bar.update(1)
                rows.append(_row(name, res, com, config))
                _append(arrays, res, oi)
        stats["attempts"][name] = attempts
        stats["invalid"][name] = invalid
    bar.close()
    arr = {k: np.asarray(v) for k, v in arrays.items()}
    arr["object_names"] = np.asarray(config.objects)
    return rows, Collected(arr, CollectStats(**stats), cell_cfg.to_dict(), hogan.to_dict())


def _append(arrays: dict, res, oi: int) -> None:
    t = res.record.truth
    arrays["tactile_counts"].append(res.record.tactile_counts)
    arrays["taxel_forces_n"].append(res.taxel_forces_n)
    arrays["pad_channels"].append(res.record.pad_channels)
    arrays["lifted"].append(bool(t.lifted))
    arrays["drop_phase"].append(int(t.drop_phase))
    arrays["rotation_deg"].append(np.asarray(t.rotation_deg, float))
    arrays["slide_mm"].append(np.asarray(t.slide_mm, float))
    arrays["valid"].append(bool(res.valid))
    arrays["object_index"].append(oi)


def _nanmax(x) -> float:
    x = np.asarray(x, float)
    return float(np.nanmax(x)) if np.isfinite(x).any() else float("nan")


def _row(name: str, res, com_px, config: ConsistencyConfig) -> dict:
    rec, t = res.record, res.record.truth
    g = rec.grasp
    row = {
        "object": name,
        "scene_seed": rec.scene_seed,
        "trial_seed": rec.seed,
        "u_px": g.u_px,
        "v_px": g.v_px,
        "angle_deg": g.angle_deg,
        "com_offset_mm": round(float(math.hypot(g.u_px - com_px[0], g.v_px - com_px[1])), 2),
        "valid": bool(res.valid),
        "invalid_reason": res.invalid_reason,
        "stability_note": res.stability_note,
        "lifted": bool(t.lifted),
        "drop_phase": int(t.drop_phase),
        "max_rotation_deg": _nanmax(t.rotation_deg),
        "max_slide_mm": _nanmax(t.slide_mm),
        "creep_mm_per_s": float(t.creep_mm_per_s),
        "score": float("nan"),
        "metric_class": "",
        "fall_row": -1,
        "slip_x": float("nan"),
        "truth_class": "",
        "twist_score": float("nan"),
        "twist_metric_class": "",
        "shake_time_s": res.shake_time_s,
        "hogan_metric": res.metric,
        "dropped": bool(res.dropped),
        "cycles": res.cycles,
        "sim_time_s": round(res.sim_time_s, 3),
        # Hogan's drop and the truth disagree about the protocol's own 4 actions (should be rare)
        "hogan_truth_mismatch": bool(
            res.valid and t.lifted and ((t.drop_phase >= 1) != (res.dropped and res.shake_time_s <= res.cycle_s + 1e-9))
        ),
        "tactile_counts": " ".join(str(int(c)) for c in rec.tactile_counts.flat),
    }
    if res.valid:
        m = score_tactile(rec.tactile_counts, config.metric)
        row.update(
            score=float(m.score), metric_class=CLASS_NAMES[int(m.cls)], fall_row=int(m.fall_row), slip_x=float(m.slip_x)
        )
        w = score_tactile_twist(rec.tactile_counts, rec.pad_channels, config.metric, config.twist)
        row.update(twist_score=float(w.score), twist_metric_class=CLASS_NAMES[int(w.cls)])
        tc = truth_class(np.array(t.lifted), np.array(t.drop_phase), t.rotation_deg, t.slide_mm, config.truth)
        row["truth_class"] = CLASS_NAMES[int(tc)]
    return row


# ----------------------------------------------------------------------------- analysis
def confusion(truth_ids: np.ndarray, pred_ids: np.ndarray, n: int = 4) -> np.ndarray:
    """(n, n) counts: row = truth class, column = predicted (metric) class."""
    cm = np.zeros((n, n), dtype=np.int64)
    np.add.at(cm, (np.asarray(truth_ids, int), np.asarray(pred_ids, int)), 1)
    return cm


def precision_recall(cm: np.ndarray) -> list[dict]:
    """Per class: precision, recall (NaN where undefined), support (truth count), predicted count."""
    out = []
    for k, name in enumerate(CLASS_NAMES[: cm.shape[0]]):
        tp = cm[k, k]
        pred = cm[:, k].sum()
        sup = cm[k, :].sum()
        out.append(
            {
                "class": name,
                "precision": float(tp / pred) if pred else float("nan"),
                "recall": float(tp / sup) if sup else float("nan"),
                "support": int(sup),
                "predicted": int(pred),
            }
        )
    return out


def agreement(cm: np.ndarray) -> dict:
    """Accuracy, balanced accuracy (mean recall over classes present) and macro F1."""
    pr = precision_recall(cm)
    total = cm.sum()
    recalls = [p["recall"] for p in pr if p["support"] > 0]
    f1 = []
    for p in pr:
        if p["support"] == 0 and p["predicted"] == 0:
            continue
        pp = 0.0 if math.isnan(p["precision"]) else p["precision"]
        rr = 0.0 if math.isnan(p["recall"]) else p["recall"]
        f1.append(0.0 if pp + rr == 0 else 2 * pp * rr / (pp + rr))
    return {
        "accuracy": float(np.trace(cm) / total) if total else float("nan"),
        "balanced_accuracy": float(np.mean(recalls)) if recalls else float("nan"),
        "macro_f1": float(np.mean(f1)) if f1 else float("nan"),
        "n": int(total),
    }


def analyse(rows: list[dict]) -> dict:
    from scipy.stats import spearmanr

    valid = [r for r in rows if r["valid"]]
    score = np.array([r["score"] for r in valid])
    hogan = np.array([r["hogan_metric"] for r in valid])
    name_to_id = {n: i for i, n in enumerate(CLASS_NAMES)}
    t_ids = np.array([name_to_id[r["truth_class"]] for r in valid], dtype=int)
    m_ids = np.array([name_to_id[r["metric_class"]] for r in valid], dtype=int)
    cm = confusion(t_ids, m_ids)
    w_ids = np.array([name_to_id[r["twist_metric_class"]] for r in valid], dtype=int)
    cm_twist = confusion(t_ids, w_ids)
    if len(valid) >= 3 and np.ptp(score) > 0 and np.ptp(hogan) > 0:
        rho, p = spearmanr(score, hogan)
        rho, p = float(rho), float(p)
    else:
        rho, p = float("nan"), float("nan")
    lifted = t_ids != 0
    if lifted.sum() >= 3 and np.ptp(score[lifted]) > 0 and np.ptp(hogan[lifted]) > 0:
        rho_lifted = float(spearmanr(score[lifted], hogan[lifted])[0])
    else:
        rho_lifted = float("nan")
    per_object = {}
    for name in sorted({r["object"] for r in valid}):
        sel = [i for i, r in enumerate(valid) if r["object"] == name]
        cmo = confusion(t_ids[sel], m_ids[sel])
        s, h = score[sel], hogan[sel]
        rho_o = float(spearmanr(s, h)[0]) if len(sel) >= 3 and np.ptp(s) > 0 and np.ptp(h) > 0 else float("nan")
        per_object[name] = {
            "n": len(sel),
            "spearman_rho": rho_o,
            **agreement(cmo),
            "truth_counts": cmo.sum(axis=1).tolist(),
            "metric_counts": cmo.sum(axis=0).tolist(),
        }
    hogan_by_truth = {
        CLASS_NAMES[k]: (float(np.mean(hogan[t_ids == k])) if np.any(t_ids == k) else None) for k in range(4)
    }
    return {
        "n_valid": len(valid),
        "n_invalid": len(rows) - len(valid),
        "n_stability_notes": sum(1 for r in valid if r["stability_note"]),
        "n_hogan_truth_mismatch": sum(1 for r in valid if r["hogan_truth_mismatch"]),
        "n_hogan_dropped": sum(1 for r in valid if r["dropped"]),
        "spearman_rho": rho,
        "spearman_p": p,
        "spearman_rho_lifted": rho_lifted,  # the lifted grasps only (truth class not failure)
        "confusion_rows_truth_cols_metric": cm.tolist(),
        "class_names": list(CLASS_NAMES),
        "precision_recall": precision_recall(cm),
        **agreement(cm),
        "mean_hogan_metric_by_truth_class": hogan_by_truth,
        "per_object": per_object,
        "twist_variant": {
            "confusion_rows_truth_cols_metric": cm_twist.tolist(),
            "precision_recall": precision_recall(cm_twist),
            **agreement(cm_twist),
        },
    }


# ----------------------------------------------------------------------------- outputs
def write_json(path: Path, obj) -> None:
    """``obj`` as strict JSON (``core.outputs.strict_json``), written through a temporary name."""
    from bayesgrasp.core.outputs import atomic_write_text, strict_json

    atomic_write_text(path, strict_json(obj))


def write_csv(path: Path, rows: list[dict]) -> None:
    if not rows:
        path.write_text("")
        return
    with path.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)


def plot_scatter(path: Path, rows: list[dict], rho: float, title: str) -> None:
    from matplotlib.figure import Figure

    valid = [r for r in rows if r["valid"]]
    fig = Figure(figsize=(6.4, 5.2))
    ax = fig.subplots()
    names = sorted({r["object"] for r in valid})
    rng = np.random.default_rng(0)  # jitter only for display of ties
    for name in names:
        sel = [r for r in valid if r["object"] == name]
        h = np.array([r["hogan_metric"] for r in sel])
        s = np.array([r["score"] for r in sel])
        ax.scatter(h + rng.uniform(-0.008, 0.008, len(h)), s, s=22, alpha=0.75, label=name)
    for y in (FALLING_MAX_SCORE, STABLE_MIN_SCORE):
        ax.axhline(y, color="0.6", lw=0.8, ls="--")
    ax.set_xlabel("Hogan's metric (time survived / max time)")
    ax.set_ylabel("our metric (eq. 1 score)")
    ax.set_xlim(-0.05, 1.05)
    ax.set_ylim(-0.05, 1.05)
    ax.set_title(f"{title}\nSpearman rho = {rho:.3f}, n = {len(valid)}")
    ax.legend(fontsize=8, loc="lower right")
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def plot_confusion(path: Path, cm: np.ndarray, title: str) -> None:
    from matplotlib.figure import Figure

    fig = Figure(figsize=(5.2, 4.6))
    ax = fig.subplots()
    ax.imshow(cm, cmap="Blues")
    for i in range(cm.shape[0]):
        for j in range(cm.shape[1]):
            ax.text(
                j, i, str(cm[i, j]), ha="center", va="center", color="white" if cm[i, j] > cm.max() / 2 else "black"
            )
    ax.set_xticks(range(4), CLASS_NAMES)
    ax.set_yticks(range(4), CLASS_NAMES)
    ax.set_xlabel("metric class (eq. 1)")
    ax.set_ylabel("truth class (simulator)")
    ax.set_title(title)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def run(config: ConsistencyConfig, seed: int, out: Path, progress: bool = True) -> dict:
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    rows, extra = collect(config, seed, progress)
    wall = time.perf_counter() - t0
    summary = analyse(rows)
    stats = extra.stats
    summary.update(
        {
            "preset": config.preset,
            "seed": seed,
            "wall_time_s": wall,
            "simulation_wall_s": stats.wall_s,
            "simulated_s": stats.sim_s,
            "sim_s_per_wall_s": stats.sim_s / stats.wall_s if stats.wall_s else float("nan"),
            "attempts_per_object": stats.attempts,
            "invalid_per_object": stats.invalid,
            "counts_per_n": extra.cell_config["tactile"]["counts_per_n"],
        }
    )
    write_csv(out / "grasps.csv", rows)
    np.savez_compressed(out / "trials.npz", **extra.arrays)
    cm = np.array(summary["confusion_rows_truth_cols_metric"])
    with (out / "confusion.csv").open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["truth \\ metric"] + list(CLASS_NAMES))
        for k, name in enumerate(CLASS_NAMES):
            w.writerow([name] + cm[k].tolist())
    write_csv(out / "precision_recall.csv", summary["precision_recall"])
    title = f"metric consistency ({config.preset}, seed {seed}, max {config.max_time_s:g} s)"
    plot_scatter(out / "scatter.png", rows, summary["spearman_rho"], title)
    plot_confusion(out / "confusion.png", cm, f"{config.preset}, seed {seed}: accuracy {summary['accuracy']:.2f}")
    import mujoco

    write_json(
        out / "config.json",
        {
            "benchmark": "metric_consistency",
            "seed": seed,
            "config": config.to_dict(),
            "hogan": extra.hogan,
            "cell_config": extra.cell_config,
            "mujoco": mujoco.__version__,
            "machine": platform.machine(),
            "command": f"python -m bayesgrasp.benchmarks.metric_consistency --preset {config.preset} --seed {seed}",
        },
    )
    write_json(out / "summary.json", summary)
    return summary


def print_summary(s: dict) -> None:
    print(
        f"valid grasps {s['n_valid']} (invalid {s['n_invalid']}), wall {s['wall_time_s']:.0f} s, "
        f"simulated {s['simulated_s']:.0f} s = {s['sim_s_per_wall_s']:.0f} sim s per wall s"
    )
    print(
        f"Hogan: {s['n_hogan_dropped']} dropped within the max time; {s['n_stability_notes']} with a "
        f"stability note; {s['n_hogan_truth_mismatch']} disagree with the truth about the first 4 actions"
    )
    print(
        f"Spearman rho (our score vs Hogan's metric): {s['spearman_rho']:.3f} (p = {s['spearman_p']:.2g}); "
        f"lifted grasps only: {s['spearman_rho_lifted']:.3f}"
    )
    print(
        f"class agreement: accuracy {s['accuracy']:.3f}, balanced accuracy {s['balanced_accuracy']:.3f}, "
        f"macro F1 {s['macro_f1']:.3f}"
    )
    print("confusion (rows truth, columns metric):", "  ".join(f"{n:>9}" for n in CLASS_NAMES))
    for name, row in zip(CLASS_NAMES, s["confusion_rows_truth_cols_metric"]):
        print(f"  {name:>9}" + "".join(f"{v:>11}" for v in row))
    for p in s["precision_recall"]:
        print(f"  {p['class']:>9}: precision {p['precision']:.2f}  recall {p['recall']:.2f}  support {p['support']}")
    tv = s["twist_variant"]
    print(
        f"twist variant (eq. 1 + twist channel): accuracy {tv['accuracy']:.3f}, balanced accuracy "
        f"{tv['balanced_accuracy']:.3f}; slippery recall {tv['precision_recall'][2]['recall']:.2f}; "
        f"confusion {tv['confusion_rows_truth_cols_metric']}"
    )


PROG = "python -m bayesgrasp.benchmarks.metric_consistency"


def main(argv: list[str] | None = None) -> int:
    """The command line; every option but --preset, --out, --seed and --no-progress is a
    ``ConsistencyConfig`` field (its value in the preset is the default)."""
    opts = ConfigOptions(ConsistencyConfig)
    p = Parser(prog=PROG, description=__doc__.split("\n\n")[0])
    p.add_argument("--preset", choices=sorted(PRESETS), default="quick", help="the sizes (the options below override)")
    p.add_argument("--out", default=None, help="output folder (default: results/metric_consistency/PRESET)")
    p.add_argument("--seed", type=int, default=0, metavar="S", help="master seed, >= 0")
    p.add_argument("--no-progress", action="store_true", help="no progress bars")
    opts.add_to(p, title="benchmark (ConsistencyConfig; defaults: the quick preset's)", defaults=PRESETS["quick"])
    a = p.parse_args(argv)

    def body() -> int:
        from bayesgrasp.core.outputs import check_dir, staged_dir

        cfg = opts.build(a, base=PRESETS[a.preset])
        check_count("--seed", a.seed, 0, 2**63 - 1)
        out = check_dir(Path(a.out) if a.out else Path("results/metric_consistency") / a.preset)
        with staged_dir(out) as tmp:
            s = run(cfg, a.seed, tmp, progress=not a.no_progress)
        print_summary(s)
        print(f"wrote {out}/")
        return 0

    return run_guarded(PROG, body)


if __name__ == "__main__":
    raise SystemExit(main())
