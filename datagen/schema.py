"""Schema version 2 of the VPT file (docs/dataset_schema.md) as data: the writer's one source.

``SCENE_FIELDS`` / ``GRASP_FIELDS``: dataset name -> (dtype, shape of one row). ``STR`` marks a
variable-length UTF-8 string dataset. ``FIELD_ATTRS``: attributes of some datasets (the names
of their columns). Version 2 adds ``/grasps/pad_channels`` and ``/grasps/randomization`` to
version 1; readers read both versions (version 1 files lack the two datasets).
"""

from __future__ import annotations

import numpy as np

from bayesgrasp.core.constants import PAD_CHANNELS, RANDOMIZATION_PARAMETERS

SCHEMA_VERSION = 2
IMAGE_WIDTH_PX, IMAGE_HEIGHT_PX = 400, 300
MAX_OBJECTS = 5
STR = "str"
GZIP_LEVEL = 4

SCENE_FIELDS: dict[str, tuple[object, tuple[int, ...]]] = {
    "rgb": (np.uint8, (IMAGE_HEIGHT_PX, IMAGE_WIDTH_PX, 3)),
    "depth": (np.float32, (IMAGE_HEIGHT_PX, IMAGE_WIDTH_PX)),
    "object_mask": (np.uint8, (IMAGE_HEIGHT_PX, IMAGE_WIDTH_PX)),
    "object_names": (STR, ()),
    "object_poses": (np.float64, (MAX_OBJECTS, 7)),
    "seed": (np.int64, ()),
}

GRASP_FIELDS: dict[str, tuple[object, tuple[int, ...]]] = {
    "scene_index": (np.int32, ()),
    "u_px": (np.float32, ()),
    "v_px": (np.float32, ()),
    "angle_deg": (np.float32, ()),
    "pose_world": (np.float64, (7,)),
    "tactile_counts": (np.int32, (5, 5)),
    "pad_channels": (np.float32, (5, len(PAD_CHANNELS))),
    "score": (np.float32, ()),
    "class": (np.int8, ()),
    "object_name": (STR, ()),
    "lifted": (np.bool_, ()),
    "drop_phase": (np.int8, ()),
    "rotation_deg": (np.float32, (4,)),
    "slide_mm": (np.float32, (4,)),
    "valid": (np.bool_, ()),
    "invalid_reason": (STR, ()),
    "trial_seed": (np.int64, ()),
    "randomization": (np.float32, (len(RANDOMIZATION_PARAMETERS),)),
}

DENSE_GRASP_FIELDS: dict[str, tuple[object, tuple[int, ...]]] = {
    "window": (np.int16, ()),
    "candidate": (np.int8, ()),
}
"""Datasets only the ``dense`` sampler writes (``datagen.sampling.sample_dense_grasps``; files of
the other samplers lack them, byte for byte as before): each grasp's GRE window (index into
``core.window_geometry.window_origins``, 0..19) and its candidate in that window
(``window_candidates`` order, 0..53)."""

OPTIONAL_FIELDS = tuple(f"grasps/{name}" for name in DENSE_GRASP_FIELDS)
"""``"group/name"`` of the datasets a file of any version may lack (written by one sampler)."""


ALL_GRASP_FIELDS = {**GRASP_FIELDS, **DENSE_GRASP_FIELDS}
"""Every ``/grasps`` dataset the schema defines, the optional ones included (what a reader knows)."""


def grasp_fields(scheme: str) -> dict[str, tuple[object, tuple[int, ...]]]:
    """The ``/grasps`` datasets a file of sampler ``scheme`` holds: ``GRASP_FIELDS``, and
    ``DENSE_GRASP_FIELDS`` for the ``dense`` sampler."""
    return dict(ALL_GRASP_FIELDS) if scheme == "dense" else dict(GRASP_FIELDS)


FIELD_SINCE: dict[str, int] = {"grasps/pad_channels": 2, "grasps/randomization": 2}
"""``"grasps/<name>"`` / ``"scenes/<name>"`` -> the schema version that added the dataset; a field
not listed is in every version (1 on). The reader requires only the fields every version has
and exposes the others when present (``bayesgrasp.datagen.reader``)."""

FIELD_ATTRS: dict[str, dict[str, tuple[str, ...]]] = {
    "grasps/pad_channels": {"channels": PAD_CHANNELS},
    "grasps/randomization": {"parameters": RANDOMIZATION_PARAMETERS},
}
"""Attributes written on datasets (``group/name``): the names of their last axis."""

ROOT_ATTRS = (
    "schema_version",
    "created_by",
    "config_json",
    "seed",
    "package_versions_json",
    "float_path_json",
    "world",
    "metric_config_json",
    "tactile_config_json",
    "image_width_px",
    "image_height_px",
    "complete",
)

GRASP_CHUNK_ROWS = 4096
"""Rows per chunk of the ``/grasps`` datasets (scenes: one scene per chunk)."""


def h5_dtype(dtype):
    """The h5py dtype of a field (variable-length UTF-8 for ``STR``)."""
    import h5py

    return h5py.string_dtype("utf-8") if dtype is STR else np.dtype(dtype)


def empty_rows(fields: dict, n: int) -> dict[str, np.ndarray]:
    """Arrays for ``n`` rows of every field (strings as object arrays of '')."""
    out = {}
    for name, (dtype, shape) in fields.items():
        if dtype is STR:
            out[name] = np.full(n, "", dtype=object)
        else:
            out[name] = np.zeros((n, *shape), dtype=dtype)
    return out


def package_versions() -> dict[str, str]:
    """Versions of the packages that shape the content (stored as ``package_versions_json``)."""
    import platform

    import h5py
    import mujoco

    from bayesgrasp.core.version import package_version

    return {
        "bayesgrasp": package_version(),
        "h5py": h5py.__version__,
        "hdf5": h5py.version.hdf5_version,
        "mujoco": mujoco.__version__,
        "numpy": np.__version__,
        "python": platform.python_version(),
    }
