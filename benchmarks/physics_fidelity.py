"""Physics fidelity of the simulated grasps (issue 13): does where the fingers close decide the outcome?

    python -m bayesgrasp.benchmarks.physics_fidelity [--preset quick|full] [--out DIR] [--seed S]
    python -m bayesgrasp.benchmarks.physics_fidelity --dataset PATH.h5 [--out DIR]

The paper rests on one physical fact: a grasp near the centre of mass holds through the shakes,
one far from it slips or falls, and the strip sees the difference. This benchmark measures
that fact per object, from the simulator's ground truth (``bayesgrasp/core/truth_class.py``) and
from the eq. 1 metric (``bayesgrasp/core/metric.py``, and its twist variant):

- class spread (failure / falling / slippery / stable) of the grasps, by truth and by metric;
- stable rate near the centre of mass (<= ``near_mm``, 15 mm in the table plane) and far from
  it (>= ``far_mm``, 35 mm), by truth and by metric (``bayesgrasp dataset info`` reports the
  metric's), and their gap;
- falls (truth falling) as a share of the valid grasps;
- the stable rate of *centred* grasps: within ``centred_mm`` (10 mm) of the centre of mass
  with the finger line within ``across_tol_deg`` (15 deg) of perpendicular to the object's
  long axis;
- pivot angle (largest rotation in the grip over the 4 actions) against the signed offset of
  the grasp from the centre of mass along the object's axis: ``pivot.png``;
- slide [mm] and creep [mm/s] of the centred grasps (median, 90th percentile, max; creep
  only when simulated here: datasets do not store it);
- the confusion of the metric (eq. 1, and eq. 1 with the twist channel) against the truth,
  over all valid grasps and per object.

Grasps come from one of two sources:

- simulated (default): for each object, ``scenes`` random placements (``Cell.new_scene``);
  from each, ``on_per_scene`` grasps drawn by the datagen sampler on the object (p_around 0:
  positions along the whole object, angles across it +- 12 deg, 25 % uniform) and
  ``centred_per_scene`` centred grasps (the centre of mass moved along the object's axis by
  U(-10, 10) mm, the finger line across the axis + N(0, 5 deg)). Seeded (``--seed``).
- a VPT dataset (``--dataset PATH``): every valid grasp in the file, attributed to the object
  between the fingers (or the scene's only object), as ``dataset info`` does.

Written to DIR (default ``results/physics_fidelity/PRESET`` or ``.../dataset``):
summary.json (everything above, per object), grasps.csv (one row per grasp), trials.npz (each
grasp's tactile image, pad channels and classes), pivot.png.

Why one module of about 520 lines (issue 26): one benchmark, read top to bottom: its config,
the grasp geometry, its two sources of grasps (simulated, or a dataset), the analysis and the
outputs, each used by the next only.
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import json
import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from bayesgrasp.core.errors import InputError, check_positive
from bayesgrasp.core.formatting import pct
from bayesgrasp.core.metric import CLASS_NAMES, score_tactile, score_tactile_twist
from bayesgrasp.core.options import Parser, run_guarded
from bayesgrasp.core.outputs import atomic_write_text, check_dir, staged_dir, strict_json
from bayesgrasp.core.truth_class import truth_class

STABLE = 3


def _known_objects() -> tuple[str, ...]:
    from bayesgrasp.sim.objects.registry import object_names

    return tuple(object_names("known"))


@dataclass(frozen=True)
class FidelityConfig:
    """What the benchmark runs and how it cuts the grasps (module docstring).

    scenes: random placements per object (simulated source).
    on_per_scene, centred_per_scene: grasps per placement of each kind.
    near_mm, far_mm: the near / far bands of the signal check [mm from the centre of mass].
    centred_mm, across_tol_deg: what a centred grasp is [mm, deg].
    centred_jitter_deg: angle spread (sigma) of the simulated centred grasps [deg].
    """

    preset: str = "quick"
    objects: tuple[str, ...] = field(default_factory=_known_objects)
    scenes: int = 6
    on_per_scene: int = 10
    centred_per_scene: int = 2
    near_mm: float = 15.0
    far_mm: float = 35.0
    centred_mm: float = 10.0
    across_tol_deg: float = 15.0
    centred_jitter_deg: float = 5.0

    def __post_init__(self) -> None:
        for name in ("scenes", "on_per_scene"):
            v = getattr(self, name)
            if not (isinstance(v, int) and v >= 1):
                raise InputError(f"{name} must be an integer >= 1, got {v!r}")
        if not (isinstance(self.centred_per_scene, int) and self.centred_per_scene >= 0):
            raise InputError(f"centred_per_scene must be an integer >= 0, got {self.centred_per_scene!r}")
        for name in ("near_mm", "far_mm", "centred_mm", "across_tol_deg"):
            check_positive(name, getattr(self, name), "mm" if name.endswith("mm") else "deg")
        if self.far_mm < self.near_mm:
            raise InputError(f"far_mm ({self.far_mm:g}) must be >= near_mm ({self.near_mm:g})")

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


PRESETS = {
    # about 360 trials: 6 placements x 12 grasps x 5 objects
    "quick": FidelityConfig(preset="quick"),
    # about 1200 trials
    "full": FidelityConfig(preset="full", scenes=20),
}


# ----------------------------------------------------------------------------- geometry
def _quat_mat(q: np.ndarray) -> np.ndarray:
    w, x, y, z = (float(v) for v in q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def grasp_geometry(pose_world: np.ndarray, object_pose: np.ndarray, com_m: np.ndarray) -> tuple[float, float, float]:
    """(distance [mm] of the TCP from the centre of mass in the table plane, signed offset [mm]
    along the object's axis (its x, the axial direction), angle [deg] between the finger line
    and the perpendicular to that axis in the table plane, 0 = across)."""
    r = _quat_mat(object_pose[3:7])
    com = object_pose[:3] + r @ np.asarray(com_m, dtype=float)
    axis = r[:2, 0] / max(np.linalg.norm(r[:2, 0]), 1e-12)
    d = np.asarray(pose_world[:2], dtype=float) - com[:2]
    finger = _quat_mat(pose_world[3:7])[:2, 1]
    finger = finger / max(np.linalg.norm(finger), 1e-12)
    off_across = math.degrees(math.asin(min(1.0, abs(float(finger @ axis)))))
    return float(1e3 * np.linalg.norm(d)), float(1e3 * d @ axis), off_across


# ----------------------------------------------------------------------------- sources
def _row(
    obj, kind, valid, why, dist, along, across, truth_cls, metric_cls, twist_cls, rot, slide, creep, drop, tactile, pad
):
    return {
        "_tactile": np.asarray(tactile, dtype=np.int32),
        "_pad": np.full((5, 4), np.nan, dtype=np.float32) if pad is None else np.asarray(pad, dtype=np.float32),
        "object": obj,
        "kind": kind,
        "valid": bool(valid),
        "invalid_reason": why,
        "dist_mm": dist,
        "along_mm": along,
        "off_across_deg": across,
        "truth_class": CLASS_NAMES[truth_cls] if valid else "",
        "metric_class": CLASS_NAMES[metric_cls] if valid else "",
        "twist_metric_class": CLASS_NAMES[twist_cls] if valid and twist_cls >= 0 else "",
        "max_rotation_deg": rot,
        "max_slide_mm": slide,
        "creep_mm_per_s": creep,
        "drop_phase": int(drop),
    }


def _nanmax(x) -> float:
    x = np.asarray(x, dtype=float)
    return float(np.nanmax(x)) if np.isfinite(x).any() else float("nan")


def collect_simulated(config: FidelityConfig, seed: int, cell_config=None, progress: bool = True) -> list[dict]:
    """Run the grasps of every object (module docstring); one row per grasp."""
    from tqdm import tqdm

    from bayesgrasp.datagen.sampling import SamplingConfig, angle_of, object_frame, sample_grasps
    from bayesgrasp.sim import Cell, CellConfig, Grasp
    from bayesgrasp.sim.camera import world_to_pixel
    from bayesgrasp.sim.objects.registry import get_object

    cell_config = cell_config or CellConfig()
    sampling = SamplingConfig(p_around=0.0)
    cam = cell_config.camera
    rows: list[dict] = []
    per = config.on_per_scene + config.centred_per_scene
    bar = tqdm(total=len(config.objects) * config.scenes * per, unit="trial", desc="fidelity", disable=not progress)
    for oi, name in enumerate(config.objects):
        obj = get_object(name)
        cell = Cell([obj], cell_config)
        rng = np.random.default_rng([seed, oi])
        for _ in range(config.scenes):
            scene = cell.new_scene(int(rng.integers(2**31)))
            frame = object_frame(scene.object_mask, 1)
            uva = sample_grasps(frame, config.on_per_scene, rng, sampling, cam.width_px, cam.height_px)
            grasps = [Grasp(float(u), float(v), float(a)) for u, v, a in uva]
            kinds = ["on"] * len(grasps)
            pose = scene.object_poses[0]
            r = _quat_mat(pose[3:7])
            com = pose[:3] + r @ np.asarray(obj.com_m)
            axis = np.r_[r[:2, 0] / np.linalg.norm(r[:2, 0]), 0.0]
            for _ in range(config.centred_per_scene):
                p = com + rng.uniform(-config.centred_mm, config.centred_mm) * 1e-3 * axis
                u, v = world_to_pixel(cam, p, 0.0)[:2]
                a = angle_of(frame.minor) + rng.normal(0.0, config.centred_jitter_deg)
                grasps.append(
                    Grasp(
                        float(np.clip(u, 0, cam.width_px - 1)),
                        float(np.clip(v, 0, cam.height_px - 1)),
                        float(a % 180.0),
                    )
                )
                kinds.append("centred")
            seeds = [int(s) for s in rng.integers(2**31, size=len(grasps))]
            recs = cell.run_trials([scene] * len(grasps), grasps, seeds)
            for kind, rec in zip(kinds, recs):
                t = rec.truth
                if rec.valid:
                    tc = int(truth_class(np.array(t.lifted), np.array(t.drop_phase), t.rotation_deg, t.slide_mm))
                    mc = int(score_tactile(rec.tactile_counts).cls)
                    pc = getattr(rec, "pad_channels", None)
                    wc = int(score_tactile_twist(rec.tactile_counts, pc).cls) if pc is not None else -1
                else:
                    tc = mc = wc = -1
                dist, along, across = grasp_geometry(rec.pose_world, pose, obj.com_m) if rec.valid else (np.nan,) * 3
                rows.append(
                    _row(
                        name,
                        kind,
                        rec.valid,
                        rec.invalid_reason,
                        dist,
                        along,
                        across,
                        tc,
                        mc,
                        wc,
                        _nanmax(t.rotation_deg),
                        _nanmax(t.slide_mm),
                        float(t.creep_mm_per_s),
                        t.drop_phase,
                        rec.tactile_counts,
                        getattr(rec, "pad_channels", None),
                    )
                )
            bar.update(len(grasps))
    bar.close()
    return rows


def collect_dataset(path: str | Path) -> list[dict]:
    """One row per grasp of a VPT file (schema version 1 or 2), attributed as ``dataset info`` does."""
    from bayesgrasp.core.errors import UnknownNameError
    from bayesgrasp.datagen.reader import open_vpt
    from bayesgrasp.sim.objects.registry import get_object

    # open_vpt refuses a missing, non-HDF5 or non-VPT file in one line; read decodes the strings
    with open_vpt(Path(path)) as f:
        g = {k.split("/", 1)[1]: f.read(k) for k in f.fields if k.startswith("grasps/")}
        names = [json.loads(s) for s in f.read("scenes/object_names")]
        poses = f.read("scenes/object_poses")
    obj_names = [s.decode() if isinstance(s, bytes) else str(s) for s in g["object_name"]]
    pad = g.get("pad_channels")
    com_cache: dict[str, np.ndarray | None] = {}
    rows = []
    for i in range(len(g["valid"])):
        sn = names[int(g["scene_index"][i])]
        name = obj_names[i] or (sn[0] if len(sn) == 1 else "")
        valid = bool(g["valid"][i]) and bool(name)
        if name not in com_cache:
            try:
                com_cache[name] = np.asarray(get_object(name).com_m) if name else None
            except UnknownNameError:
                com_cache[name] = None  # a user mesh: no centre of mass here
        com = com_cache[name]
        if valid and com is not None:
            dist, along, across = grasp_geometry(
                g["pose_world"][i], poses[int(g["scene_index"][i]), sn.index(name)], com
            )
        else:
            dist = along = across = float("nan")
        rot, slide = g["rotation_deg"][i], g["slide_mm"][i]
        if valid:
            tc = int(truth_class(np.array(bool(g["lifted"][i])), np.array(int(g["drop_phase"][i])), rot, slide))
            mc = int(g["class"][i])
            wc = int(score_tactile_twist(g["tactile_counts"][i], pad[i]).cls) if pad is not None else -1
        else:
            tc = mc = wc = -1
        rows.append(
            _row(
                name,
                "dataset",
                valid,
                "" if valid else "invalid",
                dist,
                along,
                across,
                tc,
                mc,
                wc,
                _nanmax(rot),
                _nanmax(slide),
                float("nan"),
                int(g["drop_phase"][i]),
                g["tactile_counts"][i],
                None if pad is None else pad[i],
            )
        )
    return rows


# ----------------------------------------------------------------------------- analysis
def _ids(rows, key):
    return np.array([CLASS_NAMES.index(r[key]) for r in rows], dtype=int)


def _confusion(t: np.ndarray, m: np.ndarray) -> np.ndarray:
    cm = np.zeros((4, 4), dtype=np.int64)
    np.add.at(cm, (t, m), 1)
    return cm


def _agreement(cm: np.ndarray) -> dict:
    n = int(cm.sum())
    recall = {CLASS_NAMES[k]: (float(cm[k, k] / cm[k].sum()) if cm[k].sum() else None) for k in range(4)}
    precision = {CLASS_NAMES[k]: (float(cm[k, k] / cm[:, k].sum()) if cm[:, k].sum() else None) for k in range(4)}
    return {
        "n": n,
        "accuracy": float(np.trace(cm) / n) if n else None,
        "recall": recall,
        "precision": precision,
        "confusion_rows_truth_cols_metric": cm.tolist(),
    }


def _rate(sel: np.ndarray, stable: np.ndarray) -> float | None:
    return float(stable[sel].mean()) if sel.any() else None


def _stats(x: np.ndarray) -> dict:
    x = x[np.isfinite(x)]
    if not len(x):
        return {"n": 0, "median": None, "p90": None, "max": None}
    return {"n": int(len(x)), "median": float(np.median(x)), "p90": float(np.percentile(x, 90)), "max": float(x.max())}


def analyse(rows: list[dict], config: FidelityConfig) -> dict:
    """The summary (module docstring) of the rows of ``collect_simulated`` or ``collect_dataset``."""
    valid = [r for r in rows if r["valid"]]
    out: dict = {"n_rows": len(rows), "n_valid": len(valid), "per_object": {}}
    if not valid:
        return out
    t = _ids(valid, "truth_class")
    m = _ids(valid, "metric_class")
    has_twist = all(r["twist_metric_class"] for r in valid)
    w = _ids(valid, "twist_metric_class") if has_twist else None
    dist = np.array([r["dist_mm"] for r in valid], dtype=float)
    across = np.array([r["off_across_deg"] for r in valid], dtype=float)
    kind = np.array([r["kind"] for r in valid])
    obj = np.array([r["object"] for r in valid])
    slide = np.array([r["max_slide_mm"] for r in valid], dtype=float)
    creep = np.array([r["creep_mm_per_s"] for r in valid], dtype=float)
    signal = kind != "centred"  # the signal check and the class spread use the sampled grasps
    centred = (dist <= config.centred_mm) & (across <= config.across_tol_deg)
    out["falls"] = {"n": int((t == 1).sum()), "share_of_valid": float((t == 1).mean())}
    out["metric_eq1"] = _agreement(_confusion(t, m))
    if w is not None:
        out["metric_twist"] = _agreement(_confusion(t, w))
    for name in sorted(set(obj)):
        o = obj == name
        s = o & signal
        near, far = s & (dist <= config.near_mm), s & (dist >= config.far_mm)
        c = o & centred
        entry = {
            "n_valid": int(o.sum()),
            "truth_counts": np.bincount(t[s], minlength=4).tolist(),
            "metric_counts": np.bincount(m[s], minlength=4).tolist(),
            "near_n": int(near.sum()),
            "far_n": int(far.sum()),
            "near_stable_truth": _rate(near, t == STABLE),
            "far_stable_truth": _rate(far, t == STABLE),
            "near_stable_metric": _rate(near, m == STABLE),
            "far_stable_metric": _rate(far, m == STABLE),
            "centred_n": int(c.sum()),
            "centred_stable_truth": _rate(c, t == STABLE),
            "centred_stable_metric": _rate(c, m == STABLE),
            "centred_slide_mm": _stats(slide[c]),
            "centred_creep_mm_per_s": _stats(creep[c]),
            "falls": int((o & (t == 1)).sum()),
            "metric_eq1": _agreement(_confusion(t[o], m[o])),
        }
        for key in ("truth", "metric"):
            a, b = entry[f"near_stable_{key}"], entry[f"far_stable_{key}"]
            entry[f"gap_points_{key}"] = None if a is None or b is None else 100.0 * (a - b)
        if w is not None:
            entry["metric_twist"] = _agreement(_confusion(t[o], w[o]))
        out["per_object"][name] = entry
    return out


# ----------------------------------------------------------------------------- outputs
def plot_pivot(path: Path, rows: list[dict], title: str) -> None:
    """Pivot angle against the signed offset from the centre of mass, one panel per object."""
    from matplotlib.figure import Figure

    valid = [r for r in rows if r["valid"] and r["truth_class"] != "failure" and math.isfinite(r["along_mm"])]
    names = sorted({r["object"] for r in valid})
    colours = {"falling": "tab:red", "slippery": "tab:orange", "stable": "tab:green"}
    fig = Figure(figsize=(3.2 * max(1, len(names)), 3.4))
    for k, name in enumerate(names):
        ax = fig.add_subplot(1, max(1, len(names)), k + 1)
        sel = [r for r in valid if r["object"] == name]
        for cls, colour in colours.items():
            pts = [r for r in sel if r["truth_class"] == cls]
            y = [r["max_rotation_deg"] if math.isfinite(r["max_rotation_deg"]) else 95.0 for r in pts]
            ax.scatter([r["along_mm"] for r in pts], y, s=10, c=colour, label=cls, alpha=0.75)
        ax.axhline(10.0, color="0.6", lw=0.8, ls="--")
        ax.set_ylim(-3, 100)
        ax.set_title(name, fontsize=9)
        ax.set_xlabel("offset from COM along axis [mm]", fontsize=8)
        if k == 0:
            ax.set_ylabel("max rotation in grip [deg] (falls at 95)", fontsize=8)
            ax.legend(fontsize=7)
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def write_outputs(out: Path, rows: list[dict], summary: dict, title: str) -> None:
    out.mkdir(parents=True, exist_ok=True)
    atomic_write_text(out / "summary.json", strict_json(summary))
    plain = [{k: v for k, v in r.items() if not k.startswith("_")} for r in rows]
    with (out / "grasps.csv").open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(plain[0]) if plain else ["object"])
        w.writeheader()
        w.writerows(plain)
    # always written (empty when no grasp was analysed), so that no older trials.npz stays beside
    # this run's summary
    np.savez_compressed(
        out / "trials.npz",
        tactile_counts=np.stack([r["_tactile"] for r in rows]) if rows else np.zeros((0, 5, 5), np.int32),
        pad_channels=np.stack([r["_pad"] for r in rows]) if rows else np.zeros((0, 5, 4), np.float32),
        valid=np.array([r["valid"] for r in rows], dtype=bool),
        truth_class=np.array([CLASS_NAMES.index(r["truth_class"]) if r["valid"] else -1 for r in rows], dtype=np.int64),
        object_name=np.array([r["object"] for r in rows], dtype=str),
        kind=np.array([r["kind"] for r in rows], dtype=str),
    )
    plot_pivot(out / "pivot.png", rows, title)


def print_summary(s: dict) -> None:
    print(
        f"valid grasps {s['n_valid']} of {s['n_rows']}; falls {s['falls']['n']} ({100 * s['falls']['share_of_valid']:.1f} %)"
    )
    print(
        f"{'object':<18}{'near T':>7}{'far T':>7}{'gap T':>7}{'near M':>7}{'far M':>7}{'gap M':>7}{'cent T':>7}{'n':>4}"
        f"{'slide':>7}{'creep':>7}  truth / metric counts"
    )
    for name, e in s["per_object"].items():
        gt, gm = e["gap_points_truth"], e["gap_points_metric"]
        sl, cr = e["centred_slide_mm"]["median"], e["centred_creep_mm_per_s"]["median"]
        print(
            f"{name:<18}{pct(e['near_stable_truth'], 1, width=5, missing='  n/a'):>7}{pct(e['far_stable_truth'], 1, width=5, missing='  n/a'):>7}"
            f"{'' if gt is None else f'{gt:.0f}':>7}{pct(e['near_stable_metric'], 1, width=5, missing='  n/a'):>7}{pct(e['far_stable_metric'], 1, width=5, missing='  n/a'):>7}"
            f"{'' if gm is None else f'{gm:.0f}':>7}{pct(e['centred_stable_truth'], 1, width=5, missing='  n/a'):>7}{e['centred_n']:>4}"
            f"{'' if sl is None else f'{sl:.2f}':>7}{'' if cr is None else f'{cr:.3f}':>7}  {e['truth_counts']} / {e['metric_counts']}"
        )
    for key in ("metric_eq1", "metric_twist"):
        if key in s:
            a = s[key]
            print(
                f"{key}: accuracy {a['accuracy']:.3f}, slippery recall {a['recall']['slippery'] or 0:.2f}, "
                f"confusion (rows truth) {a['confusion_rows_truth_cols_metric']}"
            )


def main(argv: list[str] | None = None) -> int:
    p = Parser(description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument(
        "--preset", choices=sorted(PRESETS), default="quick", help="simulated grasps: quick (default) or full"
    )
    p.add_argument("--dataset", default=None, metavar="PATH", help="analyse the grasps of a VPT file instead")
    p.add_argument("--out", default=None, help="output folder (default results/physics_fidelity/PRESET or .../dataset)")
    p.add_argument("--seed", type=int, default=0, help="master seed of the simulated grasps (default 0)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    a = p.parse_args(argv)
    cfg = PRESETS[a.preset]
    out = Path(a.out) if a.out else Path("results/physics_fidelity") / ("dataset" if a.dataset else cfg.preset)

    def body() -> int:
        check_dir(out)  # refused now, not after minutes of simulating
        t0 = time.perf_counter()
        if a.dataset:
            rows = collect_dataset(a.dataset)
            source = {"dataset": str(a.dataset)}
        else:
            rows = collect_simulated(cfg, a.seed, progress=not a.no_progress)
            source = {"simulated": cfg.preset, "seed": a.seed}
        summary = analyse(rows, cfg)
        import mujoco

        summary.update(
            {
                "source": source,
                "config": cfg.to_dict(),
                "wall_s": time.perf_counter() - t0,
                "mujoco": mujoco.__version__,
            }
        )
        with staged_dir(out) as tmp:  # every file or none
            write_outputs(tmp, rows, summary, f"physics fidelity: {json.dumps(source)}")
        print_summary(summary)
        print(f"wrote {out}/")
        return 0

    return run_guarded("python -m bayesgrasp.benchmarks.physics_fidelity", body)


if __name__ == "__main__":
    raise SystemExit(main())
