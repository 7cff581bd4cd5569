"""The one reader and validator of VPT dataset files (docs/dataset_schema.md): NumPy and h5py only.

Every consumer of a VPT file opens it here: ``bayesgrasp dataset info`` (``datagen/info.py``),
``bayesgrasp metric`` (``bayesgrasp/cli/metric.py``) and the learning stack
(``bayesgrasp.learning.vpt.load_vpt``). So the schema-version check, the required datasets and
their row shapes, and the wording of every refusal are decided once::

    from bayesgrasp.datagen.reader import open_vpt, rescore
    with open_vpt("vpt.h5", require=("grasps/tactile_counts", "grasps/score")) as f:
        f.schema_version, f.n_grasps, f.extra_fields       # e.g. 1, 1500, ()
        counts = f.read("grasps/tactile_counts")           # (N, 5, 5) int32
    result = rescore("vpt.h5")    # eq. 1 again, with the MetricConfig stored in the file

Versions: the reader accepts ``SCHEMA_VERSIONS_READ`` (1 and 2). It requires only the datasets
every version has (``schema.FIELD_SINCE`` lists those a later version added) and exposes the
others when present (``fields``, ``extra_fields``, ``read``); a version it does not know is
refused with a message naming the version found and those it reads.

Configs stored in a file (root attributes, JSON): ``config_json`` (the datagen config),
``metric_config_json`` (the ``MetricConfig`` the grasps were scored with) and
``tactile_config_json`` (the strip model). Files written before these two attributes existed
were scored with the default ``MetricConfig()``; ``metric_config`` says so (``stored`` False).
"""

from __future__ import annotations

import json
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from bayesgrasp.core.errors import InputError
from bayesgrasp.core.metric import MetricConfig, MetricResult, score_tactile
from bayesgrasp.datagen import schema

SCHEMA_VERSIONS_READ = (1, 2)
"""``schema_version`` values this reader understands."""

GROUPS = ("scenes", "grasps")


def _schema_fields() -> dict[str, tuple[object, tuple[int, ...]]]:
    """``"group/name"`` -> (dtype, row shape) of every dataset the schema defines."""
    out = {}
    for group, fields in (("scenes", schema.SCENE_FIELDS), ("grasps", schema.ALL_GRASP_FIELDS)):
        for name, spec in fields.items():
            out[f"{group}/{name}"] = spec
    return out


def required_fields() -> tuple[str, ...]:
    """The datasets every schema version has (``"group/name"``): what a full check requires."""
    return tuple(k for k in _schema_fields() if schema.FIELD_SINCE.get(k, 1) == 1 and k not in schema.OPTIONAL_FIELDS)


def _decode(v: Any) -> Any:
    if isinstance(v, bytes):
        return v.decode("utf-8")
    if isinstance(v, np.generic):
        return v.item()
    return v


@dataclass(frozen=True)
class StoredMetricConfig:
    """The metric config a file's grasps were scored with; ``stored`` False: none was saved
    (a file older than ``metric_config_json``), so the default ``MetricConfig()`` was used."""

    config: MetricConfig
    stored: bool


class VPTFile:
    """An open VPT file whose version and requested datasets were checked; see ``open_vpt``.

    Attributes: ``path``, ``schema_version``, ``complete``, ``created_by``, ``seed``,
    ``config_json`` (str, ``"{}"`` when absent), ``n_scenes``, ``n_grasps``, ``fields`` (every
    ``"group/name"`` dataset present), ``extra_fields`` (those not in every version, e.g. schema
    2's ``grasps/pad_channels``).
    """

    def __init__(self, path: Path, handle) -> None:
        self.path = path
        self._f = handle
        self.schema_version = int(_decode(handle.attrs["schema_version"]))
        self.complete = bool(_decode(handle.attrs.get("complete", False)))
        self.created_by = str(_decode(handle.attrs.get("created_by", "")) or "")
        self.seed = int(_decode(handle.attrs.get("seed", 0)) or 0)
        self.config_json = str(_decode(handle.attrs.get("config_json", "{}")) or "{}")
        present = []
        for group in GROUPS:
            g = handle.get(group)
            if g is not None and hasattr(g, "keys"):
                present += [f"{group}/{k}" for k in g.keys()]
        self.fields = tuple(present)
        every = set(required_fields())
        self.extra_fields = tuple(k for k in present if k not in every)

    # ------------------------------------------------------------------ context manager
    def __enter__(self) -> VPTFile:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:
        self._f.close()

    # ------------------------------------------------------------------ attributes
    def attr(self, name: str, default: Any = None) -> Any:
        """A root attribute, decoded (bytes -> str, numpy scalars -> Python)."""
        return _decode(self._f.attrs.get(name, default))

    @property
    def n_scenes(self) -> int:
        return self._rows("scenes")

    @property
    def n_grasps(self) -> int:
        return self._rows("grasps")

    def _rows(self, group: str) -> int:
        for k in self.fields:
            if k.startswith(group + "/"):
                return int(self._f[k].shape[0]) if self._f[k].shape else 0
        return 0

    def config(self) -> dict:
        """The datagen config (``config_json``) as a dict; ``{}`` when absent or unreadable."""
        try:
            doc = json.loads(self.config_json)
        except json.JSONDecodeError:
            return {}
        return doc if isinstance(doc, dict) else {}

    @property
    def metric_config(self) -> StoredMetricConfig:
        """The ``MetricConfig`` of the file's scores (``metric_config_json``; default if absent)."""
        text = self.attr("metric_config_json")
        if text is None:
            return StoredMetricConfig(MetricConfig(), stored=False)
        try:
            return StoredMetricConfig(MetricConfig.from_dict(json.loads(text)), stored=True)
        except (json.JSONDecodeError, TypeError, AttributeError) as exc:
            raise InputError(f"{self.path}: metric_config_json is not a MetricConfig in JSON ({exc})") from None
        except InputError as exc:
            raise InputError(f"{self.path}: metric_config_json: {exc}") from None

    @property
    def tactile_config(self) -> dict | None:
        """The strip model (``tactile_config_json``, else ``config_json``'s ``cell.tactile``), or None."""
        text = self.attr("tactile_config_json")
        if text is not None:
            try:
                return json.loads(text)
            except json.JSONDecodeError:
                raise InputError(f"{self.path}: tactile_config_json is not valid JSON") from None
        tactile = (self.config().get("cell") or {}).get("tactile")
        return tactile if isinstance(tactile, dict) else None

    # ------------------------------------------------------------------ datasets
    def require(self, names: Iterable[str]) -> None:
        """Check that the datasets ``names`` (``"group/name"``) exist with the schema's row shapes
        and one row count per group; InputError naming the first problem."""
        names = tuple(names)
        missing = [k for k in names if k not in self.fields]
        if missing:
            raise InputError(f"{self.path}: missing dataset(s) {', '.join('/' + k for k in missing)}")
        specs = _schema_fields()
        rows: dict[str, tuple[str, int]] = {}
        for k in names:
            ds = self._f[k]
            if not hasattr(ds, "shape") or not hasattr(ds, "dtype"):
                raise InputError(f"{self.path}: /{k} is a group, not a dataset")
            if k in specs:
                dtype, row = specs[k]
                if ds.ndim != 1 + len(row) or tuple(ds.shape[1:]) != tuple(row):
                    want = ", ".join(["N" if k.startswith("grasps/") else "S", *map(str, row)])
                    raise InputError(
                        f"{self.path}: /{k} has shape {ds.shape}, expected ({want}{',' if not row else ''})"
                    )
                if dtype is not schema.STR and np.dtype(dtype).kind in "iufb" and ds.dtype.kind not in "iufb":
                    raise InputError(f"{self.path}: /{k} holds {ds.dtype} values, expected numbers ({np.dtype(dtype)})")
            group = k.split("/", 1)[0]
            n = int(ds.shape[0]) if ds.shape else 0
            if group in rows and rows[group][1] != n:
                other, m = rows[group]
                raise InputError(f"{self.path}: /{k} has {n} rows but /{other} has {m}")
            rows.setdefault(group, (k, n))

    def read(self, name: str) -> np.ndarray:
        """Dataset ``name`` (``"group/name"``) as a numpy array; strings decoded to ``str``."""
        import h5py

        if name not in self.fields:
            raise InputError(f"{self.path}: missing dataset(s) /{name}")
        ds = self._f[name]
        try:
            if h5py.check_string_dtype(ds.dtype) is not None:
                return np.asarray(ds.asstr()[()], dtype=object)
            return ds[()]
        except (OSError, KeyError, ValueError, RuntimeError) as exc:
            raise InputError(f"{self.path}: /{name} is unreadable ({str(exc).splitlines()[0]})") from None


def open_vpt(path: str | Path, require: Iterable[str] = (), *, allow_incomplete: bool = True) -> VPTFile:
    """Open the VPT file ``path`` for reading and check it; use as ``with open_vpt(...) as f``.

    Checks, each refused with a one-line ``InputError`` that names the file: it exists and is
    HDF5; ``schema_version`` is one of ``SCHEMA_VERSIONS_READ``; unless ``allow_incomplete``,
    ``complete`` is true; every dataset in ``require`` exists with the schema's row shape and
    its group's row count (``VPTFile.require``).
    """
    import h5py

    path = Path(path)
    readable = ", ".join(map(str, SCHEMA_VERSIONS_READ))
    if not path.is_file():
        raise InputError(f"VPT file not found: {path}")
    try:
        f = h5py.File(path, "r")
    except OSError as exc:
        raise InputError(f"cannot read {path} as an HDF5 file: {str(exc).splitlines()[0]}") from None
    try:
        if "schema_version" not in f.attrs:
            raise InputError(
                f"{path} has no schema_version attribute: not a VPT dataset file (this reader reads "
                f"schema_version {readable})"
            )
        raw = f.attrs["schema_version"]
        version = _decode(raw)
        if not (np.ndim(raw) == 0 and isinstance(version, int) and not isinstance(version, bool)) or (
            version not in SCHEMA_VERSIONS_READ
        ):
            raise InputError(
                f"{path}: schema_version {version!r} is not supported; this reader reads schema_version {readable}"
            )
        vf = VPTFile(path, f)
        if not allow_incomplete and not vf.complete:
            raise InputError(
                f"{path}: the file is marked complete=false (shards not merged); merge it or pass allow_incomplete=True"
            )
        vf.require(require)
        return vf
    except BaseException:
        f.close()
        raise


def validate(path: str | Path, *, allow_incomplete: bool = False) -> VPTFile:
    """Check a whole file: version, ``complete``, every dataset all versions have (shapes, row
    counts), and that ``/grasps/scene_index`` points at a scene. Returns the closed ``VPTFile``
    (its attributes stay readable)."""
    with open_vpt(path, required_fields(), allow_incomplete=allow_incomplete) as f:
        si = f.read("grasps/scene_index")
        if len(si) and (si.min() < 0 or si.max() >= f.n_scenes):
            raise InputError(
                f"{f.path}: /grasps/scene_index must be in [0, {f.n_scenes}), got [{si.min()}, {si.max()}]"
            )
        return f


def rescore(path: str | Path, config: MetricConfig | None = None) -> MetricResult:
    """Eq. 1 on every grasp of the file, with ``config`` or else the file's own stored
    ``MetricConfig`` (``metric_config_json``; the default for files older than it).

    With the stored config the result equals the file's ``/grasps/score`` and ``/grasps/class``
    (tested); with another config it gives the labels that config would have written.
    """
    with open_vpt(path, require=("grasps/tactile_counts",)) as f:
        cfg = config if config is not None else f.metric_config.config
        counts = f.read("grasps/tactile_counts")
    try:
        return score_tactile(counts, cfg)
    except InputError as exc:
        raise InputError(f"{path}: /grasps/tactile_counts: {exc}") from None
