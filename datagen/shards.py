"""Shard files and the final file: crash-safe writing, checking and merging.

Layout of a run writing ``OUT`` (e.g. ``vpt.h5``):

- ``OUT.shards/config.json``: the config of the run (canonical JSON), written first;
- ``OUT.shards/shard_00007.h5``: shard 7, complete. It is written as
  ``shard_00007.h5.tmp`` and renamed only once closed, so a shard file either is whole or
  does not exist; a left-over ``.tmp`` is the remains of a killed run and is deleted;
- ``OUT.partial``: the merge in progress (``complete`` false), renamed to ``OUT`` once every
  shard is in it and ``complete`` is set; then ``OUT.shards`` is removed.

A shard file has the final file's layout (docs/dataset_schema.md) with its own scenes,
``scene_index`` local to the shard, ``complete`` false (it never reads as a finished
dataset) and the attributes ``shard_index``, ``config_sha256``, ``first_scene``,
``first_grasp``, ``n_scenes``, ``n_grasps``.
"""

from __future__ import annotations

import dataclasses
import json
import os
import shutil
from pathlib import Path

import numpy as np

from bayesgrasp.core.errors import InputError
from bayesgrasp.core.provenance import float_path
from bayesgrasp.core.version import package_version
from bayesgrasp.datagen import schema
from bayesgrasp.datagen.config import DatagenConfig
from bayesgrasp.datagen.plan import ShardSpec
from bayesgrasp.datagen.worker import ShardResult

SHARD_SUFFIX = ".h5"
TMP_SUFFIX = ".tmp"


def shard_dir(out: Path) -> Path:
    return out.with_name(out.name + ".shards")


def partial_path(out: Path) -> Path:
    return out.with_name(out.name + ".partial")


def shard_path(directory: Path, index: int) -> Path:
    return directory / f"shard_{index:05d}{SHARD_SUFFIX}"


def _root_attrs(f, cfg: DatagenConfig, complete: bool) -> None:
    f.attrs["schema_version"] = np.int64(schema.SCHEMA_VERSION)
    f.attrs["created_by"] = f"bayesgrasp {package_version()}"
    f.attrs["config_json"] = cfg.to_json()
    f.attrs["seed"] = np.int64(cfg.seed)
    f.attrs["package_versions_json"] = json.dumps(schema.package_versions(), sort_keys=True)
    # The machine's floating-point path (CPU SIMD level, libc, ...): the same bits are promised on
    # the same path only (README, "What is deterministic where").
    f.attrs["float_path_json"] = json.dumps(float_path(), sort_keys=True)
    f.attrs["world"] = cfg.world
    f.attrs["metric_config_json"] = json.dumps(cfg.metric.to_dict(), sort_keys=True)
    f.attrs["tactile_config_json"] = json.dumps(dataclasses.asdict(cfg.cell.tactile), sort_keys=True)
    f.attrs["image_width_px"] = np.int64(schema.IMAGE_WIDTH_PX)
    f.attrs["image_height_px"] = np.int64(schema.IMAGE_HEIGHT_PX)
    f.attrs["complete"] = bool(complete)


def _create(group, fields: dict, n: int) -> None:
    for name, (dtype, shape) in fields.items():
        chunk_rows = 1 if len(shape) >= 2 and shape[0] >= 100 else min(n, schema.GRASP_CHUNK_ROWS)
        ds = group.create_dataset(
            name,
            shape=(n, *shape),
            dtype=schema.h5_dtype(dtype),
            chunks=(max(1, chunk_rows), *shape),
            compression="gzip",
            compression_opts=schema.GZIP_LEVEL,
        )
        for key, value in schema.FIELD_ATTRS.get(f"{group.name.strip('/')}/{name}", {}).items():
            ds.attrs[key] = list(value)


def write_shard(directory: Path, cfg: DatagenConfig, spec: ShardSpec, result: ShardResult) -> Path:
    """Write shard ``spec`` to ``directory`` (temporary file, then rename); its final path.

    The HDF5 file is built in memory and written with one plain file write: a full disk (or
    any OS error) then raises a clean ``OSError`` naming the file, where HDF5 writing to disk
    itself reports it from its destructors, or crashes."""
    import io

    import h5py

    final = shard_path(directory, spec.index)
    tmp = final.with_name(final.name + TMP_SUFFIX)
    buf = io.BytesIO()
    with h5py.File(buf, "w") as f:
        _root_attrs(f, cfg, complete=False)
        f.attrs["shard_index"] = np.int64(spec.index)
        f.attrs["config_sha256"] = cfg.digest()
        f.attrs["first_scene"] = np.int64(spec.first_scene)
        f.attrs["first_grasp"] = np.int64(spec.first_grasp)
        f.attrs["n_scenes"] = np.int64(len(spec.scenes))
        f.attrs["n_grasps"] = np.int64(spec.n_grasps)
        for gname, fields, data in (
            ("scenes", schema.SCENE_FIELDS, result.scenes),
            ("grasps", schema.grasp_fields(cfg.sampling.scheme), result.grasps),
        ):
            g = f.create_group(gname)
            n = len(spec.scenes) if gname == "scenes" else spec.n_grasps
            _create(g, fields, n)
            for name in fields:
                g[name][...] = data[name]
    try:
        tmp.write_bytes(buf.getbuffer())
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        raise OSError(exc.errno, exc.strerror, str(tmp)) from None
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    os.replace(tmp, final)
    return final


def check_shard(path: Path, cfg: DatagenConfig, spec: ShardSpec) -> np.ndarray:
    """Check a finished shard against its spec; returns its (4,) valid class counts.

    Raises InputError (one line, naming the file and what is wrong) for a corrupt shard.
    """
    import h5py

    def bad(why: str) -> InputError:
        return InputError(f"corrupt shard {path}: {why}; delete it and run again with --resume to recompute it")

    try:
        f = h5py.File(path, "r")
    except OSError as exc:
        raise bad(f"not a readable HDF5 file ({str(exc).splitlines()[0]})") from None
    try:
        with f:
            want = {
                "shard_index": spec.index,
                "n_scenes": len(spec.scenes),
                "n_grasps": spec.n_grasps,
                "first_scene": spec.first_scene,
                "first_grasp": spec.first_grasp,
            }
            for key, value in want.items():
                got = f.attrs.get(key)
                if got is None or int(got) != value:
                    raise bad(f"attribute {key} is {got!r}, expected {value}")
            digest = f.attrs.get("config_sha256")
            digest = digest.decode() if isinstance(digest, bytes) else digest
            if digest != cfg.digest():
                raise bad("it was made with another config")
            for gname, fields, n in (
                ("scenes", schema.SCENE_FIELDS, len(spec.scenes)),
                ("grasps", schema.grasp_fields(cfg.sampling.scheme), spec.n_grasps),
            ):
                for name, (_, shape) in fields.items():
                    ds = f.get(f"{gname}/{name}")
                    if ds is None or ds.shape != (n, *shape):
                        raise bad(
                            f"/{gname}/{name} is missing or has shape {None if ds is None else ds.shape}, expected {(n, *shape)}"
                        )
            for gname, fields in (
                ("scenes", schema.SCENE_FIELDS),
                ("grasps", schema.grasp_fields(cfg.sampling.scheme)),
            ):
                for name in fields:  # read every chunk: a truncated or damaged file fails here
                    f[f"{gname}/{name}"][()]
            cls = f["grasps/class"][()]
            valid = f["grasps/valid"][()]
            return np.bincount(cls[valid].astype(np.int64), minlength=4)
    except InputError:
        raise
    except (OSError, KeyError, ValueError, RuntimeError) as exc:
        raise bad(f"unreadable ({str(exc).splitlines()[0]})") from None


def _read(ds, dtype) -> np.ndarray:
    return ds.asstr()[()].astype(object) if dtype is schema.STR else ds[()]


def merge(out: Path, cfg: DatagenConfig, specs: list[ShardSpec], directory: Path) -> None:
    """Merge every shard of ``directory`` into ``out`` (via ``OUT.partial``), mark it complete.

    Copies one shard at a time (memory does not grow with the dataset); ``out`` appears, by
    an atomic rename, only when complete; then ``directory`` is removed.
    """

    part = partial_path(out)
    if part.exists():
        part.unlink()
    need = sum(shard_path(directory, s.index).stat().st_size for s in specs)
    free = shutil.disk_usage(out.parent).free
    if free < 1.1 * need + 10_000_000:
        raise OSError(
            28,
            f"no space left to merge the shards (about {need / 1e6:,.0f} MB needed, {free / 1e6:,.0f} MB free); "
            f"the shards are kept in {directory}: free some space and run the same command with --resume",
            str(part),
        )
    try:
        _merge_into(part, cfg, specs, directory)
    except BaseException:
        part.unlink(missing_ok=True)
        raise
    os.replace(part, out)
    shutil.rmtree(directory)


def _merge_into(part: Path, cfg: DatagenConfig, specs: list[ShardSpec], directory: Path) -> None:
    import h5py

    with h5py.File(part, "w") as f:
        _root_attrs(f, cfg, complete=False)
        sc, gr = f.create_group("scenes"), f.create_group("grasps")
        _create(sc, schema.SCENE_FIELDS, cfg.n_scenes)
        _create(gr, schema.grasp_fields(cfg.sampling.scheme), cfg.n_grasps)
        for spec in specs:
            s0, g0 = spec.first_scene, spec.first_grasp
            s1, g1 = s0 + len(spec.scenes), g0 + spec.n_grasps
            path = shard_path(directory, spec.index)
            try:
                with h5py.File(path, "r") as sh:
                    for name in schema.SCENE_FIELDS:
                        sc[name][s0:s1] = _read(sh[f"scenes/{name}"], schema.SCENE_FIELDS[name][0])
                    for name, (dtype, _) in schema.grasp_fields(cfg.sampling.scheme).items():
                        data = _read(sh[f"grasps/{name}"], dtype)
                        if name == "scene_index":
                            data = data + np.int32(s0)
                        gr[name][g0:g1] = data
            except (OSError, KeyError) as exc:
                raise InputError(
                    f"corrupt shard {path}: unreadable while merging ({str(exc).splitlines()[0]}); "
                    "delete it and run again with --resume to recompute it"
                ) from None
        f.attrs["complete"] = True
