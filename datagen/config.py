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

from datagen.sampling import SamplingConfig
from sim import CellConfig
from sim.errors import InputError

MAX_OBJECTS_PER_SCENE = 5
"""``/scenes/object_poses`` holds 5 poses per scene (docs/dataset_schema.md)."""

ENGINES = ("local", "ray")


def _check_int(name: str, value, low: int, high: int | None = None) -> None:
    ok = isinstance(value, int) and not isinstance(value, bool) and value >= low and (high is None or value <= high)
    if not ok:
        allowed = f">= {low}" if high is None else f"in [{low}, {high}]"
        raise InputError(f"{name} must be an integer {allowed}, got {value!r}")


@dataclass(frozen=True)
class DatagenConfig:
    """A VPT dataset: which objects, how many grasps, how they are drawn, the master seed.

    objects: registered object names (order kept; each is the target of
    ``grasps_per_object`` grasps). grasps_per_scene: K grasps run from each settled scene
    (the last scene of an object gets the remainder). objects_per_scene: objects placed in
    each scene (the target plus others drawn from ``objects``), 1 to 5.
    scenes_per_shard: scenes per shard file (the unit of work, crash safety and
    determinism). max_scene_attempts: placements tried for one scene before giving up
    when they do not settle. seed: master seed (>= 0) every other seed derives from.
    cell: the simulated cell (``sim.CellConfig``); sampling: the grasp distribution.
    """

    objects: tuple[str, ...]
    grasps_per_object: int
    grasps_per_scene: int = 10
    objects_per_scene: int = 1
    scenes_per_shard: int = 2
    max_scene_attempts: int = 10
    seed: int = 0
    sampling: SamplingConfig = field(default_factory=SamplingConfig)
    cell: CellConfig = field(default_factory=CellConfig)

    def __post_init__(self) -> None:
        from sim.objects.registry import object_set_of

        if isinstance(self.objects, str) or not self.objects:
            raise InputError(f"objects must be a non-empty list of object names, got {self.objects!r}")
        object.__setattr__(self, "objects", tuple(self.objects))
        if len(set(self.objects)) != len(self.objects):
            raise InputError(f"objects must not repeat a name, got {', '.join(self.objects)}")
        for name in self.objects:
            object_set_of(name)  # UnknownNameError listing the valid names
        _check_int("grasps_per_object", self.grasps_per_object, 1)
        _check_int("grasps_per_scene", self.grasps_per_scene, 1)
        _check_int("objects_per_scene", self.objects_per_scene, 1, min(MAX_OBJECTS_PER_SCENE, len(self.objects)))
        _check_int("scenes_per_shard", self.scenes_per_shard, 1)
        _check_int("max_scene_attempts", self.max_scene_attempts, 1)
        _check_int("seed", self.seed, 0, 2**63 - 1)
        if not isinstance(self.sampling, SamplingConfig):
            raise InputError(f"sampling must be a SamplingConfig, got {type(self.sampling).__name__}")
        if not isinstance(self.cell, CellConfig):
            raise InputError(f"cell must be a sim.CellConfig, got {type(self.cell).__name__}")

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
    def to_dict(self) -> dict:
        """JSON-ready map (lists, not tuples): equal to ``json.loads(to_json())``."""
        return json.loads(json.dumps(self._fields()))

    def _fields(self) -> dict:
        return {
            "objects": list(self.objects),
            "grasps_per_object": self.grasps_per_object,
            "grasps_per_scene": self.grasps_per_scene,
            "objects_per_scene": self.objects_per_scene,
            "scenes_per_shard": self.scenes_per_shard,
            "max_scene_attempts": self.max_scene_attempts,
            "seed": self.seed,
            "sampling": dataclasses.asdict(self.sampling),
            "cell": self.cell.to_dict(),
        }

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
        elif va != vb:
            out.append(name)
    return out


@dataclass(frozen=True)
class RunOptions:
    """How a dataset is computed; never changes its content.

    engine: "local" (worker processes on this machine) or "ray". workers: worker processes
    (local) or Ray actors; 1 runs in this process. address: Ray cluster address (ray only;
    None starts a local Ray instance). progress: show the tqdm bar on stderr.
    """

    engine: str = "local"
    workers: int = 1
    address: str | None = None
    progress: bool = True

    def __post_init__(self) -> None:
        if self.engine not in ENGINES:
            raise InputError(f"engine must be one of {', '.join(ENGINES)}, got {self.engine!r}")
        _check_int("workers", self.workers, 1)
        if self.address is not None and self.engine != "ray":
            raise InputError(f"--address is only used with --engine ray, got engine {self.engine!r}")
