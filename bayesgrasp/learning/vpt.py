"""The VPT dataset in memory: reader of the HDF5 file (docs/dataset_schema.md) and PyTorch datasets.

``load_vpt(path)`` reads a file (schema version 1 or 2, through ``bayesgrasp.datagen.reader``) into a frozen ``VPTData`` of read-only numpy
arrays, keeping only the valid grasp rows. ``VPTData.with_180_augmentation()`` appends the
180-degree-rotated copy of every scene (paper Sec. III.B). Three ``torch.utils.data.Dataset``s
turn it into network samples:

- ``WindowDataset``: GRE windows (``windows.py``), label 1 / 0 per window, excluded windows dropped;
- ``PatchDataset``: one patch per grasp at its own (u, v, angle) (``patches.py``), label
  ``score > threshold``: ``SCG_THRESHOLD`` = 0.85 for the SCG (``scg_patches``),
  ``VISION_THRESHOLD`` = 0.5 for the vision-only baseline (``vision_patches``).

Samples are ``(image, label)``: a float32 tensor (3, n, n) with values in [0, 1] (the network
normalises) and an int64 label.
"""

from __future__ import annotations

import dataclasses
import json
import logging
from pathlib import Path

import numpy as np
import torch
from torch.utils.data import Dataset

from bayesgrasp.core.errors import InputError
from bayesgrasp.learning import patches as patches_mod
from bayesgrasp.learning import windows as windows_mod
from bayesgrasp.learning.kinds import GRE_THRESHOLD, SCG_THRESHOLD, VISION_THRESHOLD  # noqa: F401 - the label rules

log = logging.getLogger(__name__)


_SCENE_KEYS = ("rgb", "object_mask", "object_names")
_GRASP_KEYS = ("scene_index", "u_px", "v_px", "angle_deg", "score", "class", "object_name", "valid")
WINDOW_SLOTS = 32
"""More than the GRE grid's 20 windows: ``scene * WINDOW_SLOTS + window`` numbers a scene's windows."""


def _readonly(a: np.ndarray) -> np.ndarray:
    a = np.ascontiguousarray(a)
    a.flags.writeable = False
    return a


@dataclasses.dataclass(frozen=True, eq=False)
class VPTData:
    """A VPT dataset in memory: S scenes, N valid grasps. Arrays are read-only.

    Scenes: ``rgb`` (S, H, W, 3) uint8, ``depth`` (S, H, W) float32 [m] or None, ``object_mask``
    (S, H, W) uint8 (k > 0: object ``object_names[s][k - 1]``), ``scene_row`` (S,) row of the scene
    in the file, ``rotated`` (S,) True for a 180-degree-augmented copy.
    Grasps: ``scene_index`` (N,) into the scenes above, ``u_px``, ``v_px`` [px], ``angle_deg``
    [deg], ``score`` in [0, 1], ``grasp_class`` (0..3), ``object_name`` ('' when none),
    ``grasp_row`` (N,) row in the file's ``/grasps`` (an augmented copy keeps its source's row,
    so splits by ``grasp_row`` keep both copies on one side).
    """

    rgb: np.ndarray
    depth: np.ndarray | None
    object_mask: np.ndarray
    object_names: tuple[tuple[str, ...], ...]
    scene_row: np.ndarray
    rotated: np.ndarray
    scene_index: np.ndarray
    u_px: np.ndarray
    v_px: np.ndarray
    angle_deg: np.ndarray
    score: np.ndarray
    grasp_class: np.ndarray
    object_name: np.ndarray
    grasp_row: np.ndarray
    schema_version: int = 1
    seed: int = 0
    created_by: str = ""
    world: str = "text"  # the file's ``world`` attribute (``text`` for files before issue 21)
    config_json: str = "{}"
    n_skipped: int = 0
    """Rows of the file's ``/grasps`` left out: ``valid`` false or non-finite values."""
    window: np.ndarray | None = None
    """(N,) int16 GRE window (``core.window_geometry.window_origins`` index) of each grasp of a
    ``dense`` file (``datagen.sampling.sample_dense_grasps``: a scene's blocks of 54 are whole
    windows), -1 for a grasp of none; None for a file of another sampler. A 180-degree copy keeps
    its source's value (its candidates are the same grasps, rotated with the image)."""

    def __post_init__(self) -> None:
        s = self.rgb.shape[0]
        if self.rgb.ndim != 4 or self.rgb.shape[3] != 3 or self.rgb.dtype != np.uint8:
            raise InputError(f"rgb must be (S, H, W, 3) uint8, got {self.rgb.shape} {self.rgb.dtype}")
        if self.object_mask.shape != self.rgb.shape[:3]:
            raise InputError(f"object_mask must be {self.rgb.shape[:3]}, got {self.object_mask.shape}")
        if self.depth is not None and self.depth.shape != self.rgb.shape[:3]:
            raise InputError(f"depth must be {self.rgb.shape[:3]}, got {self.depth.shape}")
        if len(self.object_names) != s or self.scene_row.shape != (s,) or self.rotated.shape != (s,):
            raise InputError(f"per-scene arrays must have {s} rows")
        n = self.scene_index.shape[0]
        names = ("u_px", "v_px", "angle_deg", "score", "grasp_class", "object_name", "grasp_row")
        for name in names + (("window",) if self.window is not None else ()):
            if getattr(self, name).shape != (n,):
                raise InputError(f"{name} must have shape ({n},), got {getattr(self, name).shape}")
        if n and (self.scene_index.min() < 0 or self.scene_index.max() >= s):
            raise InputError(
                f"scene_index must be in [0, {s}), got [{self.scene_index.min()}, {self.scene_index.max()}]"
            )
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            if isinstance(v, np.ndarray) and (v.flags.writeable or not v.flags.c_contiguous):
                object.__setattr__(self, f.name, _readonly(v))

    @property
    def n_scenes(self) -> int:
        return int(self.rgb.shape[0])

    @property
    def n_grasps(self) -> int:
        return int(self.scene_index.shape[0])

    @property
    def image_size(self) -> tuple[int, int]:
        """(width, height) [px] of the global images."""
        return int(self.rgb.shape[2]), int(self.rgb.shape[1])

    @property
    def grasps(self) -> np.ndarray:
        """(N, 3) float64 rows (u, v, angle_deg)."""
        return np.stack([self.u_px, self.v_px, self.angle_deg], axis=1).astype(np.float64)

    def window_groups(self) -> np.ndarray:
        """(N,) int64: the same number for the grasps of one dense window in one scene image (a
        180-degree copy is another image, so another group), -1 for a grasp of none (every grasp
        of a file without ``window``): what a loss over a window's candidates groups by."""
        if self.window is None:
            return np.full(self.n_grasps, -1, dtype=np.int64)
        w = self.window.astype(np.int64)
        return np.where(w >= 0, self.scene_index * WINDOW_SLOTS + w, -1)

    def window_split_ids(self) -> np.ndarray:
        """(N,) int64 ids that a split by id keeps together: a dense window's candidates and their
        180-degree copies share one (the file's scene row and the window), every other grasp its
        file row (``grasp_row``, as before: both copies of a grasp together)."""
        if self.window is None:
            return self.grasp_row.astype(np.int64)
        w = self.window.astype(np.int64)
        offset = int(self.grasp_row.max(initial=-1)) + 1
        return np.where(w >= 0, offset + self.scene_row[self.scene_index] * WINDOW_SLOTS + w, self.grasp_row)

    def objects(self) -> tuple[str, ...]:
        """Sorted names of the objects grasped in this dataset."""
        return tuple(sorted({str(n) for n in self.object_name if n}))

    def object_pixels(self, scene: int, name: str) -> np.ndarray:
        """(H, W) bool mask of object ``name`` in scene ``scene`` (all False when absent)."""
        names = self.object_names[scene]
        if name not in names:
            return np.zeros(self.object_mask.shape[1:], dtype=bool)
        return self.object_mask[scene] == names.index(name) + 1

    def first_scenes(self, n_scenes: int) -> VPTData:
        """The dataset cut to the file's first ``n_scenes`` scenes (``scene_row`` < n_scenes; a
        180-degree copy goes with its source) and their grasps. A file's scenes come in the order
        of ``datagen.plan`` (objects interleaved, every seed from the scene's index), so the first
        5k scenes of a five-object dataset are the dataset of k scenes per object made alone
        (``benchmarks.data_scaling`` cuts nested datasets this way)."""
        if not isinstance(n_scenes, int) or isinstance(n_scenes, bool) or n_scenes < 1:
            raise InputError(f"n_scenes must be a positive integer, got {n_scenes!r}")
        keep_s = self.scene_row < n_scenes
        new_index = np.full(self.n_scenes, -1, dtype=np.int64)
        new_index[keep_s] = np.arange(int(keep_s.sum()))
        keep_g = keep_s[self.scene_index]
        return dataclasses.replace(
            self,
            rgb=self.rgb[keep_s],
            depth=None if self.depth is None else self.depth[keep_s],
            object_mask=self.object_mask[keep_s],
            object_names=tuple(n for n, k in zip(self.object_names, keep_s) if k),
            scene_row=self.scene_row[keep_s],
            rotated=self.rotated[keep_s],
            scene_index=new_index[self.scene_index[keep_g]],
            u_px=self.u_px[keep_g],
            v_px=self.v_px[keep_g],
            angle_deg=self.angle_deg[keep_g],
            score=self.score[keep_g],
            grasp_class=self.grasp_class[keep_g],
            object_name=self.object_name[keep_g],
            grasp_row=self.grasp_row[keep_g],
            window=None if self.window is None else self.window[keep_g],
        )

    def concatenate(self, other: VPTData) -> VPTData:
        """This dataset followed by ``other`` (``bayesgrasp train --add-data``): its scenes and
        grasps renumbered after these (``scene_row`` and ``grasp_row`` offset past this dataset's,
        so the splits keep treating every file row as its own), ``window`` -1 for the grasps of a
        file without one. Both must be of one world and image size, without 180-degree copies
        (concatenate first, augment after); the header fields are this dataset's."""
        if other.world != self.world:
            raise InputError(f"cannot train on datasets of two worlds: {self.world!r} and {other.world!r}")
        if other.image_size != self.image_size:
            raise InputError(f"cannot concatenate {self.image_size} px images with {other.image_size} px ones")
        if self.rotated.any() or other.rotated.any():
            raise InputError("concatenate the datasets before adding their 180-degree copies")
        both = (self.depth is not None) and (other.depth is not None)
        windows = None
        if self.window is not None or other.window is not None:
            windows = [
                d.window if d.window is not None else np.full(d.n_grasps, -1, dtype=np.int16) for d in (self, other)
            ]
        row_s = int(self.scene_row.max(initial=-1)) + 1
        row_g = int(self.grasp_row.max(initial=-1)) + 1
        return dataclasses.replace(
            self,
            rgb=np.concatenate([self.rgb, other.rgb]),
            depth=np.concatenate([self.depth, other.depth]) if both else None,
            object_mask=np.concatenate([self.object_mask, other.object_mask]),
            object_names=self.object_names + other.object_names,
            scene_row=np.concatenate([self.scene_row, other.scene_row + row_s]),
            rotated=np.concatenate([self.rotated, other.rotated]),
            scene_index=np.concatenate([self.scene_index, other.scene_index + self.n_scenes]),
            u_px=np.concatenate([self.u_px, other.u_px]),
            v_px=np.concatenate([self.v_px, other.v_px]),
            angle_deg=np.concatenate([self.angle_deg, other.angle_deg]),
            score=np.concatenate([self.score, other.score]),
            grasp_class=np.concatenate([self.grasp_class, other.grasp_class]),
            object_name=np.concatenate([self.object_name, other.object_name]),
            grasp_row=np.concatenate([self.grasp_row, other.grasp_row + row_g]),
            window=None if windows is None else np.concatenate(windows),
            n_skipped=self.n_skipped + other.n_skipped,
        )

    def rotated_180(self) -> VPTData:
        """The 180-degree-rotated dataset: images rotated, ``u' = W-1-u``, ``v' = H-1-v``, angle kept."""
        w, h = self.image_size
        return dataclasses.replace(
            self,
            rgb=self.rgb[:, ::-1, ::-1],
            depth=None if self.depth is None else self.depth[:, ::-1, ::-1],
            object_mask=self.object_mask[:, ::-1, ::-1],
            rotated=~self.rotated,
            u_px=((w - 1) - self.u_px).astype(np.float32),
            v_px=((h - 1) - self.v_px).astype(np.float32),
        )

    def with_180_augmentation(self) -> VPTData:
        """This dataset followed by its 180-degree-rotated copy (2S scenes, 2N grasps)."""
        r = self.rotated_180()
        s = self.n_scenes

        def cat(a, b):
            return None if a is None else np.concatenate([a, b])

        return dataclasses.replace(
            self,
            rgb=cat(self.rgb, r.rgb),
            depth=cat(self.depth, r.depth),
            object_mask=cat(self.object_mask, r.object_mask),
            object_names=self.object_names + r.object_names,
            scene_row=cat(self.scene_row, r.scene_row),
            rotated=cat(self.rotated, r.rotated),
            scene_index=cat(self.scene_index, r.scene_index + s),
            u_px=cat(self.u_px, r.u_px),
            v_px=cat(self.v_px, r.v_px),
            angle_deg=cat(self.angle_deg, r.angle_deg),
            score=cat(self.score, r.score),
            grasp_class=cat(self.grasp_class, r.grasp_class),
            object_name=cat(self.object_name, r.object_name),
            grasp_row=cat(self.grasp_row, r.grasp_row),
            window=cat(self.window, r.window),
        )


# ----------------------------------------------------------------------------------------------
# Reader


def _str_array(values) -> np.ndarray:
    out = [v.decode("utf-8") if isinstance(v, bytes) else str(v) for v in np.asarray(values).reshape(-1)]
    return np.asarray(out, dtype=str) if out else np.zeros(0, dtype="<U1")


def load_vpt(path: str | Path, *, with_depth: bool = False, allow_incomplete: bool = False) -> VPTData:
    """Read a VPT HDF5 file (docs/dataset_schema.md) into memory, keeping only valid grasp rows.

    The file is opened and checked by ``bayesgrasp.datagen.reader.open_vpt`` (schema versions 1
    and 2): ``InputError`` for a missing file, an unknown ``schema_version``, a missing dataset,
    inconsistent shapes, or (unless ``allow_incomplete``) a file whose ``complete`` flag is false.
    ``with_depth`` also loads ``/scenes/depth`` (for pretraining and ``--depth-channel``; the
    paper's networks use RGB only).
    """
    from bayesgrasp.datagen.reader import open_vpt

    need = [f"scenes/{k}" for k in _SCENE_KEYS] + [f"grasps/{k}" for k in _GRASP_KEYS]
    with open_vpt(path, require=need, allow_incomplete=allow_incomplete) as f:
        path = f.path
        rgb = np.asarray(f.read("scenes/rgb"), dtype=np.uint8)
        mask = np.asarray(f.read("scenes/object_mask"), dtype=np.uint8)
        depth = None
        if with_depth and "scenes/depth" in f.fields:
            f.require(["scenes/depth"])
            depth = np.asarray(f.read("scenes/depth"), dtype=np.float32)
        names_json = _str_array(f.read("scenes/object_names"))
        try:
            object_names = tuple(tuple(str(n) for n in json.loads(j)) for j in names_json)
        except (json.JSONDecodeError, TypeError) as exc:
            raise InputError(f"{path}: /scenes/object_names must hold JSON lists of names: {exc}") from None
        g = {k: f.read(f"grasps/{k}") for k in _GRASP_KEYS}
        window = np.asarray(f.read("grasps/window"), dtype=np.int16) if "grasps/window" in f.fields else None
        header = f
        world = str(f.attr("world", "text") or "text")
    n = len(g["scene_index"])
    scene_index = np.asarray(g["scene_index"], dtype=np.int64)
    u, v = np.asarray(g["u_px"], np.float32), np.asarray(g["v_px"], np.float32)
    angle, score = np.asarray(g["angle_deg"], np.float32), np.asarray(g["score"], np.float32)
    keep = np.asarray(g["valid"], dtype=bool)
    finite = np.isfinite(u) & np.isfinite(v) & np.isfinite(angle) & np.isfinite(score)
    in_range = (scene_index >= 0) & (scene_index < rgb.shape[0])
    bad = keep & ~(finite & in_range)
    if bad.any():
        log.warning("%s: %d row(s) marked valid have non-finite values or a bad scene_index; skipped", path, bad.sum())
    keep &= finite & in_range
    n_skipped = int(n - keep.sum())
    if n_skipped:
        log.info("%s: skipped %d of %d grasp rows (invalid)", path, n_skipped, n)
    return VPTData(
        rgb=rgb,
        depth=depth,
        object_mask=mask,
        object_names=object_names,
        scene_row=np.arange(rgb.shape[0], dtype=np.int64),
        rotated=np.zeros(rgb.shape[0], dtype=bool),
        scene_index=scene_index[keep],
        u_px=u[keep],
        v_px=v[keep],
        angle_deg=np.mod(angle[keep], 180.0).astype(np.float32),
        score=score[keep],
        grasp_class=np.asarray(g["class"], dtype=np.int8)[keep],
        object_name=_str_array(g["object_name"])[keep],
        grasp_row=np.flatnonzero(keep).astype(np.int64),
        window=None if window is None else window[keep],
        schema_version=header.schema_version,
        seed=header.seed,
        created_by=header.created_by,
        world=world,
        config_json=header.config_json,
        n_skipped=n_skipped,
    )


# ----------------------------------------------------------------------------------------------
# Synthetic data (tests and smoke runs)


def synthetic_bar_data(
    rng: np.random.Generator, n_scenes: int = 4, grasps_per_scene: int = 10, width_px: int = 400, height_px: int = 300
) -> VPTData:
    """Synthetic scenes: one bright bar per scene on a dark table; grasps on the bar.

    A grasp whose finger line is within 30 deg of perpendicular to the bar scores 0.95 (stable),
    one within 30 deg of parallel to it scores 0.3 (falls); none in between is drawn. Real images
    for the learning stack's tests, not a model of the physics.
    """
    import cv2

    rgb = np.empty((n_scenes, height_px, width_px, 3), dtype=np.uint8)
    mask = np.zeros((n_scenes, height_px, width_px), dtype=np.uint8)
    rows: list[tuple] = []
    for s in range(n_scenes):
        rgb[s] = rng.integers(20, 60, size=(height_px, width_px, 3), dtype=np.uint8)
        cx, cy = rng.uniform(80, width_px - 80), rng.uniform(80, height_px - 80)
        bar_deg = rng.uniform(0, 180)
        d = np.array([np.cos(np.deg2rad(bar_deg)), -np.sin(np.deg2rad(bar_deg))])
        p0, p1 = np.array([cx, cy]) - 60 * d, np.array([cx, cy]) + 60 * d
        cv2.line(mask[s], tuple(int(round(x)) for x in p0), tuple(int(round(x)) for x in p1), 1, thickness=14)
        rgb[s][mask[s] > 0] = (230, 210, 60)
        for _ in range(grasps_per_scene):
            t = rng.uniform(-45, 45)
            u, v = np.array([cx, cy]) + t * d
            stable = bool(rng.integers(0, 2))
            offset = (90.0 if stable else 0.0) + rng.uniform(-30, 30)
            score = 0.95 if stable else 0.3
            rows.append((s, u, v, (bar_deg + offset) % 180.0, score, 3 if stable else 1, "bar"))
    cols = list(zip(*rows)) if rows else [[]] * 7
    n = len(rows)
    return VPTData(
        rgb=rgb,
        depth=None,
        object_mask=mask,
        object_names=tuple(("bar",) for _ in range(n_scenes)),
        scene_row=np.arange(n_scenes, dtype=np.int64),
        rotated=np.zeros(n_scenes, dtype=bool),
        scene_index=np.asarray(cols[0], dtype=np.int64),
        u_px=np.asarray(cols[1], dtype=np.float32),
        v_px=np.asarray(cols[2], dtype=np.float32),
        angle_deg=np.asarray(cols[3], dtype=np.float32),
        score=np.asarray(cols[4], dtype=np.float32),
        grasp_class=np.asarray(cols[5], dtype=np.int8),
        object_name=np.asarray(cols[6], dtype=str) if n else np.zeros(0, dtype="<U1"),
        grasp_row=np.arange(n, dtype=np.int64),
    )


# ----------------------------------------------------------------------------------------------
# PyTorch datasets


def _to_tensor(image: np.ndarray) -> torch.Tensor:
    return torch.from_numpy(np.ascontiguousarray(image.transpose(2, 0, 1))).float().div_(255.0)


def scene_window_labels(data: VPTData) -> np.ndarray:
    """(S, K) int8 GRE labels of every window of every scene (see ``windows.label_windows``)."""
    w, h = data.image_size
    origins = windows_mod.window_origins(w, h)
    out = np.empty((data.n_scenes, len(origins)), dtype=np.int8)
    order = np.argsort(data.scene_index, kind="stable")
    bounds = np.searchsorted(data.scene_index[order], np.arange(data.n_scenes + 1))
    for s in range(data.n_scenes):
        g = order[bounds[s] : bounds[s + 1]]
        out[s] = windows_mod.label_windows(data.object_mask[s], data.u_px[g], data.v_px[g], data.score[g], origins)
    return out


class WindowDataset(Dataset):
    """GRE samples: (window image, label) for every labelled window of the given scenes.

    ``scenes``: indices into ``data``'s scenes (all when None); ``window_filter(scene, origin)``
    may drop windows (used for leave-one-object-out). Excluded windows (label -1) are dropped.
    """

    def __init__(self, data: VPTData, input_px: int, scenes=None, window_filter=None) -> None:
        self.data, self.input_px = data, int(input_px)
        w, h = data.image_size
        self.origins = windows_mod.window_origins(w, h)
        labels = scene_window_labels(data)
        scenes = np.arange(data.n_scenes) if scenes is None else np.asarray(scenes, dtype=np.int64)
        items = [
            (int(s), k, int(labels[s, k]))
            for s in scenes
            for k in range(len(self.origins))
            if labels[s, k] != windows_mod.EXCLUDED
            and (window_filter is None or window_filter(int(s), self.origins[k]))
        ]
        self.items = np.asarray(items, dtype=np.int64).reshape(-1, 3)

    @property
    def labels(self) -> np.ndarray:
        return self.items[:, 2]

    def __len__(self) -> int:
        return len(self.items)

    def image(self, i: int) -> np.ndarray:
        s, k, _ = self.items[i]
        x, y = self.origins[k]
        crop = self.data.rgb[s, y : y + windows_mod.WINDOW_PX, x : x + windows_mod.WINDOW_PX]
        return windows_mod.resize_windows(crop[None], self.input_px)[0]

    def __getitem__(self, i: int):
        return _to_tensor(self.image(i)), torch.tensor(int(self.items[i, 2]))


class PatchDataset(Dataset):
    """SCG / vision samples: one patch per grasp at its own (u, v, angle); label score > threshold.

    ``channels`` 4: the patches also carry the height above the table (``patches.network_image``),
    which needs ``data.depth`` (``load_vpt(..., with_depth=True)``); the 4-channel scene images
    (0.48 MB each) are made once per scene and kept in ``scene_cache``, a dict the datasets of one
    split may share (``training.make_splits`` does).
    """

    def __init__(
        self,
        data: VPTData,
        input_px: int,
        threshold: float,
        grasps=None,
        patch_px: int = patches_mod.PATCH_PX,
        channels: int = 3,
        scene_cache: dict | None = None,
    ) -> None:
        self.data, self.input_px, self.threshold, self.patch_px = data, int(input_px), float(threshold), int(patch_px)
        self.indices = np.arange(data.n_grasps) if grasps is None else np.asarray(grasps, dtype=np.int64)
        if channels not in (3, 4):
            raise InputError(f"channels must be 3 (RGB) or 4 (RGB + height), got {channels!r}")
        if channels == 4 and data.depth is None:
            raise InputError("the depth channel needs the scenes' depth images: load the file with with_depth=True")
        self.channels = int(channels)
        self._scene_images: dict[int, np.ndarray] = {} if scene_cache is None else scene_cache

    def scene_image(self, s: int) -> np.ndarray:
        """(H, W, channels) uint8 image of scene ``s`` the patches are cut from."""
        if self.channels == 3:
            return self.data.rgb[s]
        if s not in self._scene_images:
            self._scene_images[s] = patches_mod.network_image(self.data.rgb[s], self.data.depth[s], self.channels)
        return self._scene_images[s]

    @property
    def labels(self) -> np.ndarray:
        return (self.data.score[self.indices] > self.threshold).astype(np.int64)

    def __len__(self) -> int:
        return len(self.indices)

    def image(self, i: int) -> np.ndarray:
        g = int(self.indices[i])
        d = self.data
        return patches_mod.extract_patch(
            self.scene_image(int(d.scene_index[g])),
            float(d.u_px[g]),
            float(d.v_px[g]),
            float(d.angle_deg[g]),
            self.input_px,
            self.patch_px,
        )

    def __getitem__(self, i: int):
        g = int(self.indices[i])
        return _to_tensor(self.image(i)), torch.tensor(int(self.data.score[g] > self.threshold))


def scg_patches(data: VPTData, input_px: int, grasps=None) -> PatchDataset:
    """SCG training patches: label 1 when score > 0.85."""
    return PatchDataset(data, input_px, SCG_THRESHOLD, grasps)


def vision_patches(data: VPTData, input_px: int, grasps=None) -> PatchDataset:
    """Vision-baseline training patches: label 1 when score > 0.5."""
    return PatchDataset(data, input_px, VISION_THRESHOLD, grasps)
