"""Train / validation / test splits of a VPT dataset for the GRE, SCG and vision networks.

Without ``holdout_object`` (known-object accuracy, paper Sec. V.B) the dataset is split at random
(``cfg.seed``) by grasp for patch models and by scene for the GRE (its samples are the windows of
a scene, which share the scene's objects and lighting); both 180-degree copies of a grasp or scene
fall on the same side, and so do the 54 candidates of a dense window (``VPTData.window_split_ids``:
a loss over a window's candidates needs them all in the training set). With ``holdout_object`` (leave-one-object-out) the test set is every grasp
on that object (every window showing it, for the GRE) and the training set keeps only samples
whose image does not show a single pixel of it, so the network never sees it.

The split's generator is a ``numpy.random.default_rng(cfg.seed)``; the validation part is drawn
after the test part with the same generator.
"""

from __future__ import annotations

import math

import numpy as np
from torch.utils.data import Dataset, Subset

from bayesgrasp.core.errors import InputError, UnknownNameError
from bayesgrasp.learning import networks, vpt
from bayesgrasp.learning import patches as patches_mod
from bayesgrasp.learning import windows as windows_mod
from bayesgrasp.learning.train_config import TrainConfig


def _split_ids(ids: np.ndarray, test_fraction: float, rng: np.random.Generator) -> np.ndarray:
    """Boolean mask over ``ids`` of the rows whose id fell in the test part."""
    unique = np.unique(ids)
    n_test = int(round(test_fraction * len(unique)))
    test_ids = rng.permutation(unique)[:n_test]
    return np.isin(ids, test_ids)


def _patch_shows(data: vpt.VPTData, g: int, name: str, patch_px: int) -> bool:
    """Whether the patch of grasp ``g`` could contain a pixel of object ``name``."""
    s = int(data.scene_index[g])
    mask = data.object_pixels(s, name)
    r = patches_mod.footprint_half_extent(float(data.angle_deg[g]), patch_px)
    u, v = float(data.u_px[g]), float(data.v_px[g])
    h, w = mask.shape
    x0, x1 = max(0, int(math.floor(u - r))), min(w, int(math.ceil(u + r)) + 1)
    y0, y1 = max(0, int(math.floor(v - r))), min(h, int(math.ceil(v + r)) + 1)
    return bool(mask[y0:y1, x0:x1].any())


def aimed_at(data: vpt.VPTData, name: str) -> np.ndarray:
    """(N,) bool: the grasps aimed at object ``name``: those of scenes whose target it is (the
    first object of the scene, ``datagen.plan``), misses included, and any that grasped it."""
    target = np.asarray([names[0] if names else "" for names in data.object_names], dtype=object)
    return (target[data.scene_index] == name) | (data.object_name == name)


def make_splits(
    data: vpt.VPTData, kind: str, cfg: TrainConfig, holdout_object: str | None = None
) -> tuple[Dataset, Dataset, Dataset]:
    """(train, validation, test) datasets for ``kind`` under ``cfg`` (resolved); see the module docstring.

    The validation set is ``cfg.val_fraction`` of the training grasps (scenes, for the GRE),
    drawn after the test split with the same generator and kept off the training set; it is
    empty when ``val_fraction`` is 0.
    """
    mk = networks.model_kind(kind)
    cfg = cfg.resolved(kind)
    cfg.check_kind(kind)
    rng = np.random.default_rng(cfg.seed)
    if holdout_object is not None and holdout_object not in data.objects():
        raise UnknownNameError(
            f"holdout_object {holdout_object!r} is not in the dataset; valid: {', '.join(data.objects()) or '(none)'}"
        )
    if cfg.augment_180:
        data = data.with_180_augmentation()
    n = cfg.input_px
    if mk.sample == "patch":
        ids = data.window_split_ids()  # grasp_row, or a dense window's candidates together
        if holdout_object is None:
            is_test = _split_ids(ids, cfg.test_fraction, rng)
            train_idx, test_idx = np.flatnonzero(~is_test), np.flatnonzero(is_test)
        else:
            is_test = aimed_at(data, holdout_object)
            test_idx = np.flatnonzero(is_test)
            train_idx = np.asarray(
                [g for g in np.flatnonzero(~is_test) if not _patch_shows(data, int(g), holdout_object, cfg.patch_px)],
                dtype=np.int64,
            )
        is_val = _split_ids(ids[train_idx], cfg.val_fraction, rng)
        val_idx, train_idx = train_idx[is_val], train_idx[~is_val]
        ch, cache = cfg.channels(kind), {}  # one cache of 4-channel scene images for the three sets
        sets = [
            vpt.PatchDataset(data, n, mk.threshold, idx, cfg.patch_px, ch, scene_cache=cache)
            for idx in (train_idx, val_idx, test_idx)
        ]
    else:
        wpx = windows_mod.WINDOW_PX
        if holdout_object is None:
            is_test = _split_ids(data.scene_row, cfg.test_fraction, rng)
            train_scenes, test_scenes = np.flatnonzero(~is_test), np.flatnonzero(is_test)
            keep = test_keep = None
        else:

            def shows(s: int, o: np.ndarray) -> bool:
                return bool(data.object_pixels(s, holdout_object)[o[1] : o[1] + wpx, o[0] : o[0] + wpx].any())

            train_scenes = test_scenes = np.arange(data.n_scenes)
            keep, test_keep = (lambda s, o: not shows(s, o)), shows
        is_val = _split_ids(data.scene_row[train_scenes], cfg.val_fraction, rng)
        sets = [
            vpt.WindowDataset(data, n, scenes=train_scenes[~is_val], window_filter=keep),
            vpt.WindowDataset(data, n, scenes=train_scenes[is_val], window_filter=keep),
            vpt.WindowDataset(data, n, scenes=test_scenes, window_filter=test_keep),
        ]
    train_ds, val_ds, test_ds = sets
    train_ds = _cap(train_ds, cfg.max_train_samples, rng)
    test_ds = _cap(test_ds, cfg.max_test_samples, rng)
    if len(train_ds) == 0:
        raise InputError(
            f"no training samples for {kind} (holdout_object={holdout_object!r}); the dataset is too small"
        )
    return train_ds, val_ds, test_ds


def make_datasets(
    data: vpt.VPTData, kind: str, cfg: TrainConfig, holdout_object: str | None = None
) -> tuple[Dataset, Dataset]:
    """(train, test) datasets of ``make_splits`` (the validation part, if any, left out of both)."""
    train_ds, _, test_ds = make_splits(data, kind, cfg, holdout_object)
    return train_ds, test_ds


def split_name(kind: str, holdout_object: str | None = None) -> str:
    """How ``make_datasets`` splits for ``kind``: by grasp, by scene or leave-one-object-out."""
    if holdout_object is not None:
        return f"leave-one-object-out ({holdout_object}: every grasp aimed at it, misses included)"
    return "by scene" if networks.model_kind(kind).sample == "window" else "by grasp"


def _cap(ds: Dataset, cap: int | None, rng: np.random.Generator) -> Dataset:
    if cap is None or len(ds) <= cap:
        return ds
    return Subset(ds, np.sort(rng.choice(len(ds), size=cap, replace=False)).tolist())
