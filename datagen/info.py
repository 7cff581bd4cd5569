"""What a VPT file holds: counts per object and class, and the centre-of-mass signal check.

Each valid grasp is attributed to an object: ``object_name`` (the object between the fingers
at closing) when not empty, else the scene's object when the scene holds one (a miss next to
it), else "(none)". Its distance to the object's centre of mass is measured in the table plane
between the grasp's ``pose_world`` and the COM of the settled pose (``/scenes/object_poses``
and the ``com_m`` of the object's model). Registered objects come from the registry; user
meshes are rebuilt from the spec in the file's ``config_json`` (path, sha256, mass, scale)
when the mesh file is still there unchanged, else they are left out of the signal check with
a note saying why, as are names neither registered nor in the config.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from bayesgrasp.core.constants import CLASS_NAMES, FALLING_MAX_SCORE, STABLE_MIN_SCORE
from bayesgrasp.core.errors import InputError

NONE = "(none)"
_NEEDED = (
    "grasps/scene_index",
    "grasps/class",
    "grasps/score",
    "grasps/valid",
    "grasps/object_name",
    "grasps/pose_world",
    "grasps/tactile_counts",
    "grasps/u_px",
    "grasps/v_px",
    "grasps/angle_deg",
    "scenes/object_names",
    "scenes/object_poses",
)


@dataclass(frozen=True)
class SignalRow:
    """Stable rate near (distance <= near_mm) and far (>= far_mm) from an object's COM."""

    near_n: int
    near_stable: int
    far_n: int
    far_stable: int

    @staticmethod
    def _rate(k: int, n: int) -> float | None:
        return k / n if n else None

    @property
    def near_rate(self) -> float | None:
        return self._rate(self.near_stable, self.near_n)

    @property
    def far_rate(self) -> float | None:
        return self._rate(self.far_stable, self.far_n)


@dataclass(frozen=True)
class DatasetInfo:
    """Summary of a VPT file; ``counts``: object -> (4,) valid grasps per class."""

    path: Path
    schema_version: int
    complete: bool
    created_by: str
    seed: int
    n_scenes: int
    n_grasps: int
    n_valid: int
    counts: dict
    signal: dict
    near_mm: float
    far_mm: float
    no_com: tuple[str, ...] = ()
    notes: tuple[str, ...] = ()
    float_path: dict = field(default_factory=dict)  # the writer's, {} in files before issue 23
    score: np.ndarray = field(default=None, repr=False)
    cls: np.ndarray = field(default=None, repr=False)
    tactile: np.ndarray = field(default=None, repr=False)
    attributed: np.ndarray = field(default=None, repr=False)

    def to_dict(self) -> dict:
        return {
            "path": str(self.path),
            "schema_version": self.schema_version,
            "complete": self.complete,
            "created_by": self.created_by,
            "seed": self.seed,
            "n_scenes": self.n_scenes,
            "n_grasps": self.n_grasps,
            "n_valid": self.n_valid,
            "counts": {o: dict(zip(CLASS_NAMES, map(int, c))) for o, c in self.counts.items()},
            "signal": {
                o: {
                    "near_n": r.near_n,
                    "near_stable_rate": r.near_rate,
                    "far_n": r.far_n,
                    "far_stable_rate": r.far_rate,
                }
                for o, r in self.signal.items()
            },
            "near_mm": self.near_mm,
            "far_mm": self.far_mm,
            "no_com": list(self.no_com),
            "notes": list(self.notes),
            "float_path": self.float_path,
        }


def dataset_info(path: str | Path, near_mm: float = 15.0, far_mm: float = 35.0) -> DatasetInfo:
    """Read the grasp tables of ``path`` (not the images) and summarise them."""
    import mujoco

    from bayesgrasp.core.errors import check_positive
    from bayesgrasp.datagen.reader import open_vpt

    check_positive("--near-mm", near_mm, "mm")
    check_positive("--far-mm", far_mm, "mm")
    if far_mm < near_mm:
        raise InputError(f"--far-mm must be >= --near-mm ({near_mm:g}), got {far_mm:g}")
    path = Path(path)
    with open_vpt(path, require=_NEEDED) as f:
        valid = f.read("grasps/valid").astype(bool)
        si = f.read("grasps/scene_index").astype(np.int64)
        cls = f.read("grasps/class").astype(np.int64)
        score = f.read("grasps/score").astype(np.float64)
        names = f.read("grasps/object_name")
        pose = f.read("grasps/pose_world")
        tactile = f.read("grasps/tactile_counts")
        scene_names = [json.loads(s) for s in f.read("scenes/object_names")]
        poses = f.read("scenes/object_poses")
        header = f
        writer_float_path = json.loads(f.attr("float_path_json", "{}") or "{}")
    n_scenes = len(scene_names)
    ok = valid & (si >= 0) & (si < n_scenes) & np.isfinite(score)
    attributed = np.full(len(si), NONE, dtype=object)
    obj_k = np.full(len(si), -1)
    for i in np.flatnonzero(ok):
        sn = scene_names[si[i]]
        if names[i]:
            attributed[i] = names[i]
            obj_k[i] = sn.index(names[i]) if names[i] in sn else -1
        elif len(sn) == 1:
            attributed[i], obj_k[i] = sn[0], 0
    objects = sorted({str(a) for a in attributed[ok]} - {NONE}) + ([NONE] if (attributed[ok] == NONE).any() else [])
    counts = {o: np.bincount(cls[ok & (attributed == o)], minlength=4)[:4] for o in objects}
    com_of, no_com, notes = _com_table(objects, _stored_meshes(header.config_json))
    dist = np.full(len(si), np.nan)
    for i in np.flatnonzero(ok & (obj_k >= 0)):
        com = com_of.get(attributed[i])
        if com is None or not np.all(np.isfinite(pose[i, :2])):
            continue
        p = poses[si[i], obj_k[i]]
        com_w = np.empty(3)
        mujoco.mju_rotVecQuat(com_w, com, p[3:])
        com_w += p[:3]
        dist[i] = 1e3 * np.linalg.norm(pose[i, :2] - com_w[:2])
    signal = {}
    for o in objects:
        if o not in com_of:
            continue
        sel = ok & (attributed == o) & np.isfinite(dist)
        near, far = sel & (dist <= near_mm), sel & (dist >= far_mm)
        signal[o] = SignalRow(
            int(near.sum()), int((near & (cls == 3)).sum()), int(far.sum()), int((far & (cls == 3)).sum())
        )

    return DatasetInfo(
        path=path,
        schema_version=header.schema_version,
        complete=header.complete,
        created_by=header.created_by,
        seed=header.seed,
        float_path=writer_float_path,
        n_scenes=n_scenes,
        n_grasps=len(si),
        n_valid=int(ok.sum()),
        counts=counts,
        signal=signal,
        near_mm=float(near_mm),
        far_mm=float(far_mm),
        no_com=tuple(no_com),
        notes=tuple(notes),
        score=score[ok],
        cls=cls[ok],
        tactile=tactile[ok],
        attributed=attributed[ok],
    )


def _stored_meshes(text: str) -> dict:
    """name -> mesh spec (dict) of the user meshes in ``config_json`` (none if unreadable)."""
    try:
        meshes = (json.loads(text).get("meshes") or []) if text else []
        return {m["name"]: m for m in meshes}
    except (json.JSONDecodeError, AttributeError, TypeError, KeyError):
        return {}


def _com_table(objects, meshes: dict) -> tuple[dict, list, list]:
    """(name -> com_m, names without a COM, notes on why)."""
    from bayesgrasp.core.errors import UnknownNameError
    from bayesgrasp.datagen.config import MeshSpec
    from bayesgrasp.sim.objects.registry import get_object

    com, missing, notes = {}, [], []
    for o in objects:
        if o == NONE:
            continue
        if o in meshes:
            try:
                com[o] = np.asarray(MeshSpec.from_dict(meshes[o]).build().com_m, dtype=float)
            except (InputError, KeyError, TypeError, ValueError) as exc:
                missing.append(o)
                why = exc if isinstance(exc, InputError) else f"bad mesh spec in config_json ({exc!r})"
                notes.append(f"{o}: no signal check: {why}")
            continue
        try:
            com[o] = np.asarray(get_object(o).com_m, dtype=float)
        except UnknownNameError:
            missing.append(o)
    return com, missing, notes


def format_info(info: DatasetInfo) -> str:
    """The text ``bayesgrasp dataset info`` prints."""
    lines = [
        f"{info.path}: schema_version {info.schema_version}, complete {'yes' if info.complete else 'NO'}, "
        f"{info.created_by or 'unknown writer'}, seed {info.seed}",
        *(
            [
                f"made on float path {info.float_path.get('float_path_id', '?')} ({info.float_path.get('cpu', '?')}, "
                f"{info.float_path.get('simd_level', '?')}, {info.float_path.get('libc', '?')}): the same seed gives "
                "the same bytes on the same path"
            ]
            if info.float_path
            else []
        ),
        f"{info.n_scenes} scenes, {info.n_grasps} grasps ({info.n_valid} valid, {info.n_grasps - info.n_valid} invalid "
        "or unusable); the reader's 180 deg augmentation doubles them",
        "",
        "valid grasps per object and class:",
        f"  {'object':<18}" + "".join(f"{c:>10}" for c in CLASS_NAMES) + f"{'total':>8}",
    ]
    total = np.zeros(4, dtype=np.int64)
    for o, c in info.counts.items():
        total += c
        lines.append(f"  {o:<18}" + "".join(f"{int(x):>10}" for x in c) + f"{int(c.sum()):>8}")
    lines.append(f"  {'all':<18}" + "".join(f"{int(x):>10}" for x in total) + f"{int(total.sum()):>8}")
    lines += [
        "",
        f"signal check: stable rate near the centre of mass (<= {info.near_mm:g} mm) vs far from it "
        f"(>= {info.far_mm:g} mm), table plane:",
        f"  {'object':<18}{'near':>8}{'n':>6}{'far':>8}{'n':>6}",
    ]

    def pct(r):
        return "-" if r is None else f"{100 * r:.0f}%"

    for o, r in info.signal.items():
        lines.append(f"  {o:<18}{pct(r.near_rate):>8}{r.near_n:>6}{pct(r.far_rate):>8}{r.far_n:>6}")
    if info.no_com:
        lines.append(f"  (no centre of mass known for: {', '.join(info.no_com)})")
    lines += [f"  note: {n}" for n in info.notes]
    return "\n".join(lines)


def write_plots(info: DatasetInfo, directory: str | Path) -> list[Path]:
    """Score histogram and one Fig. 3-style tactile image per class (PNG) in ``directory``.

    Drawn on ``matplotlib.figure.Figure`` objects (Agg canvas when saved), so the caller's
    pyplot backend and figures are left alone."""
    from matplotlib.figure import Figure

    directory = Path(directory)
    if directory.exists() and not directory.is_dir():
        raise InputError(f"--plots {str(directory)!r} is a file, not a folder")
    try:
        directory.mkdir(parents=False, exist_ok=True)
    except OSError as exc:
        raise InputError(f"cannot create the --plots folder {str(directory)!r}: {exc.strerror}") from None
    out = []
    colors = ("#7f7f7f", "#d62728", "#ff7f0e", "#2ca02c")
    fig = Figure(figsize=(6, 3.5), dpi=100)
    ax = fig.subplots()
    bins = np.linspace(0, 1, 21)
    ax.hist([info.score[info.cls == k] for k in range(4)], bins=bins, stacked=True, color=colors, label=CLASS_NAMES)
    for x in (FALLING_MAX_SCORE, STABLE_MIN_SCORE):
        ax.axvline(x, color="k", lw=0.8, ls="--")
    ax.set_xlabel("score (eq. 1)")
    ax.set_ylabel("valid grasps")
    ax.set_title(f"{info.path.name}: {info.n_valid} valid grasps")
    ax.legend(fontsize=8)
    fig.tight_layout()
    p = directory / "score_histogram.png"
    fig.savefig(p)
    out.append(p)
    rows = ("lift", "ee move 1", "ee move 2", "shake 1", "shake 2")
    for k, name in enumerate(CLASS_NAMES):
        idx = np.flatnonzero(info.cls == k)
        fig = Figure(figsize=(3.6, 3.4), dpi=100)
        ax = fig.subplots()
        if len(idx):
            # the grasp of median score in the class (ties: the first)
            i = idx[np.argsort(info.score[idx], kind="stable")[len(idx) // 2]]
            img = info.tactile[i]
            ax.imshow(img, cmap="viridis", vmin=0, vmax=max(1, int(img.max())))
            for (r, c), v in np.ndenumerate(img):
                ax.text(
                    c, r, str(int(v)), ha="center", va="center", fontsize=7, color="w" if v < img.max() / 2 else "k"
                )
            ax.set_title(f"{name}: score {info.score[i]:.2f} ({info.attributed[i]})", fontsize=9)
        else:
            ax.text(0.5, 0.5, f"no {name} grasp", ha="center", va="center", transform=ax.transAxes)
            ax.set_title(name, fontsize=9)
        ax.set_xticks(range(5))
        ax.set_yticks(range(5), rows, fontsize=7)
        ax.set_xlabel("taxel (0 nearest the palm)", fontsize=8)
        fig.tight_layout()
        p = directory / f"tactile_{name}.png"
        fig.savefig(p)
        out.append(p)
    return out
