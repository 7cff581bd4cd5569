"""``bayesgrasp reproduce``: the paper's experiments end to end, in one results folder.

Stages, in order (each in its own subfolder of ``--out``), each a library call with a typed config:

  dataset   ``datagen.factory.generate`` on the known objects -> dataset/vpt.h5, then
            ``datagen.info`` (info.json and the plots of ``bayesgrasp dataset info``)
  eval_scg  ``learning.training.evaluate`` of the SCG: known-object split and leave-one-object-out (Sec. V.B)
  eval_vision, eval_gre  the same, known-object split only, for the baseline and the GRE
  models    the known-split checkpoints of the three networks, as ``table1 --models`` reads them
  metric    ``benchmarks.metric_consistency.run`` (Sec. V.A: our metric against Hogan's, and truth)
  table1    ``benchmarks.table1.run_table1`` (Sec. V.D) with both learned policies and the references
  ceiling   ``benchmarks.candidate_ceiling.run`` on ``Preset.ceiling_scenes`` scenes per set (none:
            skipped): all 54 candidates of the window Bayesian Grasp chose, simulated; the
            in-window ceiling beside the SCG's, the vision network's and a random pick
  report    report.md with every number beside the paper's and the plots embedded

Stage keys. A stage is reused when its key is unchanged and its outputs exist; ``stage.json`` in
its folder holds the key and what went into it. The key hashes the stage's parameters (its full
config), the keys of the stages it reads, the package version, and the digest of the code it
runs (``benchmarks/sources.py``: every bayesgrasp module its entry modules import, transitively,
and the versions of the libraries they import). So changing the seed, the preset, a default, a
physics module or a library version reruns exactly the stages that run that code and those
downstream of them; ``--force`` reruns everything. The policy networks for Table I are the
known-split models of the evaluation (trained on the known objects' training split), so one
training serves both the accuracy table and the benchmark.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import shutil
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from bayesgrasp.benchmarks.reproduce_report import CEILING_SETS, ReportInputs, write_report
from bayesgrasp.benchmarks.sources import SourceIndex, source_set
from bayesgrasp.core.errors import BayesgraspError, InputError, UnknownNameError
from bayesgrasp.core.version import package_version


@dataclass(frozen=True)
class Preset:
    """Sizes of every stage. ``quick`` is sized for 15 minutes on 2 CPU cores (in the ``paper``
    world, 1 ms steps: 14.0 minutes measured alone since the empty-hand and neighbour stops,
    README); ``paper`` is the paper's.

    ``train_base``: the ``learning.training.TrainConfig`` the three networks' trainings start from:
    ``"quick"``, ``TrainConfig.quick`` (the plain CNN at 32 px, early stopping on a validation
    split after 20-60 epochs), or ``"paper"``, ``TrainConfig()``; ``train``: the fields changed
    from that base. The seed is the run's. Table I runs every policy (``benchmarks.table1.ALL_POLICIES``), targeted.
    """

    name: str
    grasps_per_object: int
    grasps_per_scene: int
    train_base: str  # "quick" or "paper" (see above)
    train: dict  # TrainConfig fields changed from the base
    metric_preset: str
    table1_attempts: int
    oracle_samples: int
    workers: int = 2
    ceiling_scenes: int = 0
    """Scenes per object set of the in-window ceiling stage (0: skipped); 54 trials each."""
    world: str = "paper"
    """The world (``sim/worlds.py``) of the dataset, the metric benchmark, Table I and the ceiling:
    ``paper``, the authors' protocol, since the main job reruns the paper's experiment (issue 21);
    ``reproduce --world text`` reruns it in the cell built from the paper's text."""

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)

    def train_config(self, seed: int):
        """The ``TrainConfig`` of this preset's trainings (validated: an unknown field is an InputError)."""
        from bayesgrasp.learning.training import TrainConfig

        if self.train_base not in TRAIN_BASES:
            raise UnknownNameError(
                f"preset {self.name!r}: unknown train_base {self.train_base!r}; valid: {', '.join(TRAIN_BASES)}"
            )
        fields = dict(self.train)
        names = {f.name for f in dataclasses.fields(TrainConfig)}
        unknown = sorted(set(fields) - names)
        if unknown:
            raise InputError(f"preset {self.name!r}: unknown training field(s) {', '.join(unknown)}")
        fields["seed"] = seed
        return TrainConfig.quick(**fields) if self.train_base == "quick" else TrainConfig(**fields)


TRAIN_BASES = ("quick", "paper")
"""The ``TrainConfig`` a preset's trainings start from (``Preset.train_base``)."""


CEILING_SCENES_QUICK = 0
"""The quick preset skips the in-window ceiling: it simulates 54 trials a scene (3.5-6 s on 2
cores), and the 60 scenes per set it takes to tell the picks apart (80 % against 43-53 % known,
intervals +-12 points) would cost 7-12 minutes, which the 15-minute budget does not have (ten
scenes per set, 1-2 minutes, would give intervals of +-25 points). The report then names the
command that measures it; ``tiny`` runs the stage on one scene per set, ``paper`` on 60."""

PRESETS = {
    # the paper's data size (5 x 300 grasps, 3000 with the 180 deg copies), networks trained to
    # convergence, Table I with 30 attempts per object and policy (timing: README)
    "quick": Preset(
        "quick",
        grasps_per_object=300,
        grasps_per_scene=10,
        train_base="quick",
        train={},
        metric_preset="quick",
        table1_attempts=30,
        oracle_samples=2,
        ceiling_scenes=CEILING_SCENES_QUICK,
    ),
    # the end-to-end smoke test (tests/test_reproduce.py): every stage, every output, in minutes
    "tiny": Preset(
        "tiny",
        grasps_per_object=6,
        grasps_per_scene=6,
        train_base="quick",
        train={"epochs": 1, "min_epochs": 1},
        metric_preset="tiny",
        table1_attempts=1,
        oracle_samples=2,
        ceiling_scenes=1,
    ),
    "paper": Preset(
        "paper",
        grasps_per_object=300,
        grasps_per_scene=10,
        train_base="paper",
        train={"arch": "paper", "epochs": 165},
        metric_preset="paper",
        table1_attempts=50,
        oracle_samples=8,
        ceiling_scenes=60,
    ),
}


def preset(name: str) -> Preset:
    try:
        return PRESETS[name]
    except KeyError:
        raise UnknownNameError(f"unknown preset {name!r}; valid: {', '.join(PRESETS)}") from None


STAGE_CODE: dict[str, tuple[str, ...]] = {
    "dataset": ("bayesgrasp.datagen.factory", "bayesgrasp.datagen.info"),
    "eval": ("bayesgrasp.learning.training",),
    "models": (),  # copies checkpoints: no code of its own beyond this module's
    "metric": ("bayesgrasp.benchmarks.metric_consistency",),
    "table1": ("bayesgrasp.benchmarks.table1", "bayesgrasp.benchmarks.policies"),
    "ceiling": ("bayesgrasp.benchmarks.candidate_ceiling",),
}
"""The entry modules each stage runs (``eval`` for the three eval stages); their imports, followed
through the package, are the source hashed into the stage key (``sources.source_set``)."""

EVALS = (("scg", False), ("vision", True), ("gre", True))
"""(model kind, known split only) of the three evaluation stages."""


def _key(payload: dict) -> str:
    return hashlib.sha256(json.dumps(payload, sort_keys=True).encode()).hexdigest()[:16]


class Pipeline:
    """Runs the stages into ``out``; ``log`` receives one line per stage event.

    ``sources`` says where each module's code is read from for the stage keys (default: the
    installed package); see ``benchmarks/sources.py``.
    """

    def __init__(
        self,
        out: Path,
        preset: Preset,
        seed: int,
        force: bool,
        log: Callable[[str], None] = print,
        sources: SourceIndex | None = None,
    ):
        self.out, self.preset, self.seed, self.force, self.log = Path(out), preset, int(seed), bool(force), log
        self.sources = sources or SourceIndex()
        self.keys: dict[str, str] = {}
        self.times: dict[str, float] = {}
        self.reused: dict[str, bool] = {}
        self._code: dict[str, dict] = {}

    def code(self, stage: str) -> dict:
        """What the key of ``stage`` holds about its code: the package version and the source set."""
        kind = "eval" if stage.startswith("eval_") else stage
        if kind not in self._code:
            self._code[kind] = {"version": package_version(), **source_set(STAGE_CODE[kind], self.sources).to_dict()}
        return self._code[kind]

    def stage_key(self, name: str, params: dict, deps: tuple[str, ...]) -> str:
        code = self.code(name)
        payload = {
            "stage": name,
            "params": params,
            "deps": {d: self.keys[d] for d in deps},
            "version": code["version"],
            "source": code["digest"],
        }
        return _key(payload)

    def _stage(
        self, name: str, params: dict, deps: tuple[str, ...], outputs: tuple[str, ...], fn: Callable[[Path], None]
    ) -> Path:
        folder = self.out / name
        key = self.stage_key(name, params, deps)
        self.keys[name] = key
        marker = folder / "stage.json"
        if not self.force and marker.is_file():
            try:
                old = json.loads(marker.read_text())
            except json.JSONDecodeError:
                old = {}
            if old.get("key") == key and all((folder / o).exists() for o in outputs):
                self.log(f"[reproduce] {name}: reused (inputs unchanged; --force reruns it)")
                self.times[name] = float(old.get("seconds", 0.0))
                self.reused[name] = True
                return folder
        if folder.exists():
            shutil.rmtree(folder)
        folder.mkdir(parents=True)
        self.log(f"[reproduce] {name}: running")
        t = time.perf_counter()
        fn(folder)
        dt = time.perf_counter() - t
        missing = [o for o in outputs if not (folder / o).exists()]
        if missing:
            raise BayesgraspError(f"stage {name} finished without writing {', '.join(missing)}")
        record = {"key": key, "params": params, "deps": list(deps), "code": self.code(name), "seconds": dt}
        marker.write_text(json.dumps(record, indent=2, default=str))
        self.times[name] = dt
        self.reused[name] = False
        self.log(f"[reproduce] {name}: done in {dt:.0f} s")
        return folder

    def run(self) -> Path:
        from bayesgrasp.benchmarks import metric_consistency
        from bayesgrasp.benchmarks.table1 import Table1Config

        p, seed = self.preset, self.seed
        self.out.mkdir(parents=True, exist_ok=True)
        data_cfg = self.datagen_config()
        ds = self._stage(
            "dataset",
            {"datagen": data_cfg.to_dict()},
            (),
            ("vpt.h5", "info.json"),
            lambda f: self._dataset(f, data_cfg),
        )
        vpt = ds / "vpt.h5"
        train_cfg = p.train_config(seed)
        evals = {}
        for model, known_only in EVALS:
            cfg_m = train_cfg
            if model == "gre" and train_cfg.depth_channel:  # the GRE's windows stay RGB (paper)
                cfg_m = dataclasses.replace(train_cfg, depth_channel=False)
            params = {"model": model, "train": dataclasses.asdict(cfg_m), "known_only": known_only}
            evals[model] = self._stage(
                f"eval_{model}",
                params,
                ("dataset",),
                ("report.json", "known/model.pt"),
                lambda f, m=model, k=known_only, c=cfg_m: self._eval(f, vpt, m, k, c),
            )
        models = self._stage(
            "models",
            {},
            tuple(f"eval_{m}" for m, _ in EVALS),
            ("gre/model.pt", "scg/model.pt", "vision/model.pt"),
            lambda f: self._models(f, evals),
        )
        metric_cfg = dataclasses.replace(metric_consistency.PRESETS[p.metric_preset], world=p.world)
        metric = self._stage(
            "metric",
            {"config": metric_cfg.to_dict(), "seed": seed},
            (),
            ("stage_outputs.json",),
            lambda f: self._metric(f, metric_cfg),
        )
        t1_cfg = Table1Config(
            attempts_per_object=p.table1_attempts, oracle_samples=p.oracle_samples, seed=seed, world=p.world
        )
        t1 = self._stage(
            "table1",
            {"config": t1_cfg.to_dict(), "select": "random"},
            ("models",),
            ("table1.csv", "table1.md", "table1.png", "table1_result.json"),
            lambda f: self._table1(f, models, t1_cfg, p.workers),
        )
        ceiling = None
        if p.ceiling_scenes:
            ceiling = self._stage(
                "ceiling",
                {"scenes": p.ceiling_scenes, "seed": seed, "sets": list(CEILING_SETS)},
                ("models",),
                tuple(f"{s}/candidate_ceiling.json" for s in CEILING_SETS),
                lambda f: self._ceiling(f, models),
            )
        report = write_report(
            ReportInputs(self.out, p, seed, ds, evals, metric, t1, self.times, self.reused, self.keys, ceiling)
        )
        self.log(f"[reproduce] report: {report}")
        return report

    # ------------------------------------------------------------------ stage bodies
    def datagen_config(self):
        """The dataset's ``DatagenConfig``: the known objects, the preset's sizes, the run's seed."""
        from bayesgrasp.datagen.config import DatagenConfig
        from bayesgrasp.sim.objects.registry import object_names

        return DatagenConfig.in_world(
            self.preset.world,
            objects=tuple(object_names("known")),
            grasps_per_object=self.preset.grasps_per_object,
            grasps_per_scene=self.preset.grasps_per_scene,
            seed=self.seed,
        )

    def _dataset(self, folder: Path, cfg) -> None:
        from bayesgrasp.datagen.config import RunOptions
        from bayesgrasp.datagen.factory import generate
        from bayesgrasp.datagen.info import dataset_info, write_plots

        out = folder / "vpt.h5"
        s = generate(cfg, out, RunOptions(workers=self.preset.workers, progress=False))
        self.log(f"[reproduce] dataset: {s.n_scenes} scenes, {s.n_grasps} grasps ({s.n_invalid} invalid)")
        info = dataset_info(out)
        plots = write_plots(info, folder / "plots")
        (folder / "info.json").write_text(json.dumps({**info.to_dict(), "plots": [str(x) for x in plots]}) + "\n")

    @staticmethod
    def _eval(folder: Path, vpt: Path, model: str, known_only: bool, cfg) -> None:
        from bayesgrasp.learning import training
        from bayesgrasp.learning.vpt import load_vpt

        data = load_vpt(vpt, with_depth=cfg.depth_channel)
        training.evaluate(data, model, cfg, folder, holdout_objects=() if known_only else None, progress=False)

    @staticmethod
    def _models(folder: Path, evals: dict[str, Path]) -> None:
        for m, src in evals.items():
            (folder / m).mkdir(parents=True, exist_ok=True)
            for name in ("model.pt", "config.json", "results.json", "history.csv", "history.png"):
                if (src / "known" / name).exists():
                    shutil.copy2(src / "known" / name, folder / m / name)

    def _metric(self, folder: Path, cfg) -> None:
        from bayesgrasp.benchmarks import metric_consistency

        summary = metric_consistency.run(cfg, self.seed, folder, progress=False)
        metric_consistency.print_summary(summary)
        outs = sorted(str(x.relative_to(folder)) for x in folder.rglob("*") if x.is_file())
        (folder / "stage_outputs.json").write_text(json.dumps(outs, indent=2))

    @staticmethod
    def _table1(folder: Path, models: Path, cfg, processes: int) -> None:
        from bayesgrasp.benchmarks.policies import LearnedSource
        from bayesgrasp.benchmarks.table1 import run_table1, write_outputs

        source = LearnedSource(models, "random")
        # the two sets side by side (the preset's workers), the same attempts as in one process
        result = run_table1(cfg, source, [], progress=False, processes=processes)
        write_outputs(result, folder, extra={"models": str(models), "select": "random", "novel_mesh": None})

    def _ceiling(self, folder: Path, models: Path) -> None:
        from bayesgrasp.benchmarks import candidate_ceiling as cc

        for set_name in CEILING_SETS:
            cfg = cc.CeilingConfig(
                scenes=self.preset.ceiling_scenes, set_name=set_name, seed=self.seed, world=self.preset.world
            )
            (folder / set_name).mkdir()
            doc = cc.run(cfg, models, progress=False, bank_path=folder / set_name / "bank.npz")
            (folder / set_name / "candidate_ceiling.json").write_text(json.dumps(doc, indent=2, default=str))
            self.log("[reproduce] ceiling: " + cc.format_lines(doc)[0])


def check_out(out: Path) -> Path:
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise InputError(f"--out {out} exists and is not a folder")
    if not out.parent.exists():
        raise InputError(f"--out {out}: its parent folder {out.parent} does not exist")
    return out
