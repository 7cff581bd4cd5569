"""The datagen config: what a dataset holds. Frozen, validated, saved in the file (``config_json``).

Only fields that change the content are here; how the work is run (engine, worker count,
progress bar) is ``RunOptions`` and never changes a byte of the result.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
from dataclasses import dataclass, field
from pathlib import Path

from bayesgrasp.core.errors import InputError, check_count
from bayesgrasp.core.metric import MetricConfig
from bayesgrasp.core.options import option
from bayesgrasp.datagen.sampling import SamplingConfig
from bayesgrasp.sim import CellConfig
from bayesgrasp.sim.randomize import RandomizationConfig

MAX_OBJECTS_PER_SCENE = 5
"""``/scenes/object_poses`` holds 5 poses per scene (docs/dataset_schema.md)."""

ENGINES = ("local", "ray")

MAX_GRASPS = 1_000_000
"""Most grasps one dataset may hold (the paper's has 1500): at about 4 trials/s per worker
(2-core development machine) that is about 70 worker-hours and 6 GB of file (about 60 kB per
scene of 10 grasps); the run's plan holds one entry per scene in memory."""

MAX_GRASPS_PER_SCENE = 1000
"""Most grasps run from one settled scene: they run as one ``mujoco.batch`` in one worker."""

MAX_SCENES_PER_SHARD = 1000
"""Most scenes per shard: a worker holds a shard's images in memory (about 1 MB per scene)."""

MAX_WORKERS = 256
"""Most worker processes or Ray actors: each is a Python process with MuJoCo (about 0.3 GB)."""

TRIALS_PER_S_PER_WORKER = 4.0
"""Measured labelled trials per second of one worker (2-core development machine), for the
time estimates in the messages above."""

FILE_BYTES_PER_SCENE = 60_000
"""Measured size of one scene (its images and 10 grasps) in the compressed file [bytes]."""


def parse_objects(spec: str) -> tuple[str, ...]:
    """Object names of ``known``, ``novel``, ``primitive`` or ``NAME[,NAME...]`` (mixable), in
    order and as given: a name given twice (also through a set) is kept twice, and the config
    refuses it."""
    from bayesgrasp.sim.objects.registry import OBJECT_SETS, object_names

    items = [s.strip() for s in spec.split(",")]
    if not spec.strip() or any(not s for s in items):
        raise InputError(f"objects must be a set ({', '.join(OBJECT_SETS)}) or comma-separated names, got {spec!r}")
    valid = object_names()
    names: list[str] = []
    for item in items:
        if item in OBJECT_SETS:
            names += object_names(item)
        elif item in valid:
            names.append(item)
        else:
            raise InputError(
                f"unknown object {item!r}; valid: a set ({', '.join(OBJECT_SETS)}) or names {', '.join(valid)}"
            )
    return tuple(names)


def _duration(seconds: float) -> str:
    if seconds >= 2 * 86400:
        return f"{seconds / 86400:,.0f} days"
    return f"{seconds / 3600:,.1f} h" if seconds >= 5400 else f"{seconds / 60:,.0f} min"


def _bytes(n: float) -> str:
    for unit, size in (("TB", 1e12), ("GB", 1e9), ("MB", 1e6)):
        if n >= size:
            return f"{n / size:,.0f} {unit}"
    return f"{n / 1e3:,.0f} kB"


def _check_int(name: str, value, low: int, high: int | None = None) -> None:
    ok = isinstance(value, int) and not isinstance(value, bool) and value >= low and (high is None or value <= high)
    if not ok:
        allowed = f">= {low}" if high is None else f"in [{low}, {high}]"
        raise InputError(f"{name} must be an integer {allowed}, got {value!r}")


def _sha256(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


@dataclass(frozen=True)
class MeshSpec:
    """A user mesh as an object of the dataset (issue 3): everything needed to rebuild it.

    name: the object's name (from the file stem, as ``load_user_mesh`` makes it). path: the
    absolute path it was read from. sha256: of the file's bytes. mass_g, scale: as given to
    ``load_user_mesh``. data: the file's bytes (not in ``to_dict``): workers (processes, Ray
    actors on other machines) rebuild the model from them, so they need no shared file system
    and always build what was hashed. Make one with ``MeshSpec.from_file``.
    """

    name: str
    path: str
    sha256: str
    mass_g: float
    scale: float = 1.0
    data: bytes = field(default=b"", repr=False, compare=False)

    def __post_init__(self) -> None:
        if not isinstance(self.data, bytes) or not self.data:
            raise InputError(f"mesh {self.name!r}: data must hold the file's bytes (use MeshSpec.from_file)")
        if _sha256(self.data) != self.sha256:
            raise InputError(f"mesh {self.name!r}: sha256 does not match its data")

    @classmethod
    def from_file(cls, path: str | Path, mass_g: float, scale: float = 1.0) -> MeshSpec:
        """Read, check and hash the mesh file ``path``; InputError (one line) when it is bad.

        The mesh is loaded once here (``load_user_mesh``: missing, unreadable, empty, not
        watertight, wrong size...), so a bad mesh is refused before any simulation."""
        from bayesgrasp.sim.objects.user_mesh import load_user_mesh

        model = load_user_mesh(path, mass_g, scale=scale)
        try:
            data = Path(path).read_bytes()
        except OSError as exc:
            raise InputError(f"cannot read mesh file {path}: {exc.strerror or exc}") from None
        return cls(
            name=model.name,
            path=str(Path(path).expanduser().resolve()),
            sha256=_sha256(data),
            mass_g=float(mass_g),
            scale=float(scale),
            data=data,
        )

    @classmethod
    def from_dict(cls, d: dict) -> MeshSpec:
        """The spec stored in a file's ``config_json``, with the bytes read again from ``path``.

        InputError when the file is gone or its content is not the one hashed then."""
        path = Path(d["path"])
        try:
            data = path.read_bytes()
        except OSError as exc:
            raise InputError(
                f"mesh file {path} of object {d['name']!r} cannot be read: {exc.strerror or exc}"
            ) from None
        if _sha256(data) != d["sha256"]:
            raise InputError(
                f"mesh file {path} of object {d['name']!r} changed since the dataset was made (sha256 differs)"
            )
        return cls(
            name=d["name"],
            path=str(path),
            sha256=d["sha256"],
            mass_g=float(d["mass_g"]),
            scale=float(d["scale"]),
            data=data,
        )

    def to_dict(self) -> dict:
        return {"name": self.name, "path": self.path, "sha256": self.sha256, "mass_g": self.mass_g, "scale": self.scale}

    def build(self):
        """The ObjectModel, built from ``data`` (same bytes, mass, scale, name: same model)."""
        import tempfile
        import warnings

        from bayesgrasp.sim.objects.user_mesh import load_user_mesh

        with tempfile.TemporaryDirectory(prefix="bayesgrasp-mesh-") as tmp:
            file = Path(tmp) / f"{self.name}{Path(self.path).suffix.lower()}"
            file.write_bytes(self.data)
            with warnings.catch_warnings():  # repairs were reported when the spec was made
                warnings.simplefilter("ignore")
                return load_user_mesh(file, self.mass_g, scale=self.scale, name=self.name)


@dataclass(frozen=True)
class DatagenConfig:
    """A VPT dataset: which objects, how many grasps, how they are drawn, the master seed.

    objects: object names (order kept; each is the target of ``grasps_per_object`` grasps):
    registered names and the names of ``meshes``. meshes: user meshes (``MeshSpec``); a
    mesh whose name is not in ``objects`` is appended to it, in order. grasps_per_scene: K grasps run from each settled scene
    (the last scene of an object gets the remainder). objects_per_scene: objects placed in
    each scene (the target plus others drawn from ``objects``), 1 to 5.
    scenes_per_shard: scenes per shard file (the unit of work, crash safety and
    determinism). max_scene_attempts: placements tried for one scene before giving up
    when they do not settle. seed: master seed (>= 0) every other seed derives from.
    cell: the simulated cell (``sim.CellConfig``); sampling: the grasp distribution.
    metric: the eq. 1 thresholds the grasps are scored with (saved in the file as
    ``metric_config_json``, so ``bayesgrasp.datagen.reader.rescore`` rebuilds the labels).
    randomize: domain randomisation (``sim.randomize.RandomizationConfig``), one draw per
    scene from the scene's seed sequence, or None (the default): the nominal cell.
    world: the name of the world (``sim/worlds.py``) the cell and the sampling came from
    (``DatagenConfig.in_world``); recorded, and written as the file's ``world`` attribute.
    """

    objects: tuple[str, ...] = option(
        help="known, novel, primitive, or comma-separated object names (this and/or --mesh)",
        metavar="SET|NAME[,NAME...]",
        parse=parse_objects,
        required=False,
    )
    grasps_per_object: int = option(help="grasps per object, >= 1", metavar="N")
    grasps_per_scene: int = option(10, "grasps run from each settled scene", metavar="K")
    objects_per_scene: int = option(
        1, "objects placed in each scene, 1-5: the target and M-1 others from --objects", metavar="M"
    )
    scenes_per_shard: int = option(2, "scenes per shard, the unit of work and of --resume", metavar="S")
    max_scene_attempts: int = option(10, "placements tried for one scene before giving up, when they do not settle")
    seed: int = option(0, "master seed, >= 0", metavar="S")
    sampling: SamplingConfig = field(default_factory=SamplingConfig)
    cell: CellConfig = field(default_factory=CellConfig)
    meshes: tuple[MeshSpec, ...] = ()
    metric: MetricConfig = field(default_factory=MetricConfig)
    randomize: RandomizationConfig | None = None
    world: str = "text"

    def __post_init__(self) -> None:
        from bayesgrasp.sim.objects.registry import object_names, object_set_of

        if isinstance(self.meshes, MeshSpec) or not all(isinstance(m, MeshSpec) for m in self.meshes):
            raise InputError("meshes must be a list of MeshSpec (MeshSpec.from_file)")
        object.__setattr__(self, "meshes", tuple(self.meshes))
        registered = set(object_names())
        seen: dict[str, str] = {}
        for m in self.meshes:
            if m.name in registered:
                raise InputError(
                    f"mesh {m.path} would be the object {m.name!r} (its file name), which is a registered "
                    "object; rename the file"
                )
            if m.name in seen:
                raise InputError(f"meshes {seen[m.name]} and {m.path} have the same object name {m.name!r}; rename one")
            seen[m.name] = m.path
        if isinstance(self.objects, str) or not (self.objects or self.meshes):
            raise InputError(f"objects must be a non-empty list of object names, got {self.objects!r}")
        objects = tuple(self.objects)
        objects += tuple(m.name for m in self.meshes if m.name not in objects)
        object.__setattr__(self, "objects", objects)
        if len(set(self.objects)) != len(self.objects):
            raise InputError(f"objects must not repeat a name, got {', '.join(self.objects)}")
        for name in self.objects:
            if name not in seen:
                object_set_of(name)  # UnknownNameError listing the valid names
        _check_int("grasps_per_object", self.grasps_per_object, 1)
        n = self.grasps_per_object * len(self.objects)
        if n > MAX_GRASPS:
            raise InputError(
                f"grasps_per_object {self.grasps_per_object} x {len(self.objects)} object(s) = {n:,} grasps; a dataset "
                f"holds at most {MAX_GRASPS:,}: that many take about {_duration(n / TRIALS_PER_S_PER_WORKER)} of one "
                f"worker and {_bytes(n / 10 * FILE_BYTES_PER_SCENE)} of file"
            )
        check_count(
            "grasps_per_scene", self.grasps_per_scene, 1, MAX_GRASPS_PER_SCENE, "they run as one batch in one worker"
        )
        _check_int("objects_per_scene", self.objects_per_scene, 1, MAX_OBJECTS_PER_SCENE)
        if self.objects_per_scene > len(self.objects):
            raise InputError(
                f"objects_per_scene {self.objects_per_scene} needs at least {self.objects_per_scene} objects; "
                f"there are {len(self.objects)} ({', '.join(self.objects)})"
            )
        check_count(
            "scenes_per_shard",
            self.scenes_per_shard,
            1,
            MAX_SCENES_PER_SHARD,
            "a worker holds a shard's images in memory, about 1 MB per scene",
        )
        check_count(
            "max_scene_attempts", self.max_scene_attempts, 1, 1000, "each attempt settles a scene (1 s simulated)"
        )
        _check_int("seed", self.seed, 0, 2**63 - 1)
        if not isinstance(self.sampling, SamplingConfig):
            raise InputError(f"sampling must be a SamplingConfig, got {type(self.sampling).__name__}")
        if self.sampling.scheme == "dense":  # whole windows of 54 candidates (datagen/sampling.py)
            from bayesgrasp.core.window_geometry import CANDIDATES_PER_WINDOW

            for name in ("grasps_per_scene", "grasps_per_object"):
                if getattr(self, name) % CANDIDATES_PER_WINDOW:
                    raise InputError(
                        f"{name} must be a multiple of 54 with the dense sampler (it simulates whole GRE windows "
                        f"of 54 candidates), got {getattr(self, name)}"
                    )
        if not isinstance(self.cell, CellConfig):
            raise InputError(f"cell must be a sim.CellConfig, got {type(self.cell).__name__}")
        if not isinstance(self.metric, MetricConfig):
            raise InputError(f"metric must be a MetricConfig, got {type(self.metric).__name__}")
        if self.randomize is not None and not isinstance(self.randomize, RandomizationConfig):
            raise InputError(f"randomize must be a RandomizationConfig or None, got {type(self.randomize).__name__}")

    def mesh(self, name: str) -> MeshSpec | None:
        """The user mesh of object ``name``, or None for a registered object."""
        return next((m for m in self.meshes if m.name == name), None)

    def build_object(self, name: str):
        """The ObjectModel of object ``name``: the registry's, or rebuilt from its mesh spec."""
        m = self.mesh(name)
        if m is not None:
            return m.build()
        from bayesgrasp.sim.objects.registry import get_object

        return get_object(name)

    # -------------------------------------------------------------- derived sizes
    @property
    def scenes_per_object(self) -> int:
        return math.ceil(self.grasps_per_object / self.grasps_per_scene)

    @property
    def n_scenes(self) -> int:
        return self.scenes_per_object * len(self.objects)

    @property
    def n_grasps(self) -> int:
        return self.grasps_per_object * len(self.objects)

    @property
    def n_shards(self) -> int:
        return math.ceil(self.n_scenes / self.scenes_per_shard)

    # -------------------------------------------------------------- serialisation
    @classmethod
    def in_world(cls, world: str, **fields) -> DatagenConfig:
        """The config of ``fields`` in the named world: its cell and its grasp sampler."""
        from bayesgrasp.sim.worlds import get_world

        w = get_world(world)
        sampling = fields.pop("sampling", SamplingConfig())
        return cls(cell=w.cell, sampling=dataclasses.replace(sampling, scheme=w.sampler), world=w.name, **fields)

    def to_dict(self) -> dict:
        """JSON-ready map (lists, not tuples): equal to ``json.loads(to_json())``."""
        return json.loads(json.dumps(self._fields()))

    def _fields(self) -> dict:
        out = {
            "objects": list(self.objects),
            "grasps_per_object": self.grasps_per_object,
            "grasps_per_scene": self.grasps_per_scene,
            "objects_per_scene": self.objects_per_scene,
            "scenes_per_shard": self.scenes_per_shard,
            "max_scene_attempts": self.max_scene_attempts,
            "seed": self.seed,
            "sampling": dataclasses.asdict(self.sampling),
            "cell": self.cell.to_dict(),
            "metric": self.metric.to_dict(),
        }
        if self.meshes:  # only then: configs without meshes keep their old JSON and digest
            out["meshes"] = [m.to_dict() for m in self.meshes]
        if self.randomize is not None:  # likewise
            out["randomize"] = self.randomize.to_dict()
        if self.world != "text":  # likewise
            out["world"] = self.world
        return out

    def to_json(self) -> str:
        """Canonical JSON (sorted keys): equal configs give equal strings."""
        return json.dumps(self._fields(), sort_keys=True)

    def digest(self) -> str:
        """sha256 of ``to_json()``: stamps every shard with the config that made it."""
        return hashlib.sha256(self.to_json().encode()).hexdigest()


def config_differences(a: dict, b: dict, prefix: str = "") -> list[str]:
    """Dotted names of the fields where two ``to_dict()`` maps differ (sorted)."""
    out = []
    for key in sorted(set(a) | set(b)):
        va, vb = a.get(key), b.get(key)
        name = f"{prefix}{key}"
        if isinstance(va, dict) and isinstance(vb, dict):
            out += config_differences(va, vb, name + ".")
        elif (
            isinstance(va, list)
            and isinstance(vb, list)
            and len(va) == len(vb)
            and va != vb
            and all(isinstance(x, dict) for x in va + vb)
        ):
            for i, (xa, xb) in enumerate(zip(va, vb)):
                out += config_differences(xa, xb, f"{name}.{i}.")
        elif va != vb:
            out.append(name)
    return out


@dataclass(frozen=True)
class RunOptions:
    """How a dataset is computed; never changes its content.

    engine: "local" (worker processes on this machine) or "ray". workers: worker processes
    (local) or Ray actors; 1 runs in this process. address: Ray cluster address (ray only;
    None starts a local Ray instance). progress: show the tqdm bar on stderr. threads:
    simulation threads of each worker's trial batches (``mujoco.batch.Batch``); 0: this
    machine's CPUs shared out among the workers (at least 1 each).
    """

    engine: str = option("local", "local processes, or Ray actors", choices=ENGINES)
    workers: int = option(
        1, "worker processes (this one and W - 1 spawned) / Ray actors; 1 runs in this process", metavar="W"
    )
    address: str | None = option(
        None, "Ray cluster address (with --engine ray; default: start a local Ray instance)", metavar="ADDR"
    )
    progress: bool = option(True, "progress bar on stderr")
    threads: int = option(
        0, "simulation threads of each worker (0: the CPUs shared out among the workers)", metavar="T"
    )

    def __post_init__(self) -> None:
        if self.engine not in ENGINES:
            raise InputError(f"engine must be one of {', '.join(ENGINES)}, got {self.engine!r}")
        check_count("workers", self.workers, 1, MAX_WORKERS, "each is a process with MuJoCo, about 0.3 GB")
        check_count("threads", self.threads, 0, 256)
        if self.address is not None and self.engine != "ray":
            raise InputError(f"--address is only used with --engine ray, got engine {self.engine!r}")
