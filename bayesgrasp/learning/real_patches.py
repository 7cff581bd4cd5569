"""The authors' real image patches (their published ``VPT Dataset`` folder) as network samples.

``VPTFolder(root)`` is a local copy of that folder (the user gives its path; nothing is ever
downloaded). Its list files (``datagen.vpt_lists``: ``path#score``, the paths absolute on the
authors' machine) are mapped onto the folder by object and file name: a listed
``.../<object folder>/<subfolder>/<file>`` is ``root/<object folder>/<subfolder>/<file>``.
A listed patch is *missing* when its path names no known object's folder (the lists name 758
patches of an ``.../data/train_dataset/cropimgN.png`` folder that the repository does not hold;
the screw's leave-one-out test list shows they are screw patches) or when the file is not in the
folder (a blob the copy could not read); ``PatchList`` counts both, by reason, and the benchmark
reports them.

Which images: the lists name the ``<object>/trainset/`` patches, which carry no drawing; the
``proset/`` (and the screw's ``processset/``) copies have the grasp drawn on them (a red line
and a green dot). ``VPTFolder.read_list`` refuses a list that names a drawn-on folder
(``DRAWN_FOLDERS``) rather than train on the drawing.

Geometry: a real patch is 100 x 100 px around the grasp point, the finger line horizontal (the
objects' long axis lies mostly vertical in them: the authors grasp across it), the convention of
our patches (``learning.patches``). At the authors' camera (a D435 colour stream at 640 x 480,
fx 617-652 px, about 0.96 m above the table by their hand-eye calibration: 1.47-1.56 mm/px) and by
the objects' lengths in the patches (the 112 mm screw spans 82 px, the 131 mm flashlight 95 px:
1.37-1.38 mm/px), a real pixel is about ``REAL_MM_PER_PX`` = 1.4 mm, so a real patch shows about
``REAL_PATCH_MM`` = 140 mm of table; ours are cut at 1 mm/px, so a simulated patch of the same
field is ``patch_px`` = 140 (``benchmarks.real_patches`` cuts them so).

Samples: ``RealPatchDataset`` gives what ``learning.fitting.fit`` reads (``image(i)`` (n, n, 3)
uint8 RGB at the network input, ``labels``, ``channels`` 3): the 100 px patch resized to
``input_px`` with ``cv2.INTER_AREA``; the label is ``score > threshold`` (0.85 for the SCG, 0.5 for
the vision baseline, as ``tactile_prior/traindataset.py`` and the paper label them).

Grasps: every grasp is listed twice, as its patch and the patch rotated by 180 deg, numbered
``2k`` and ``2k + 1`` in the file names (``...N.png``; measured on the published folder: the
rotated patch of ``2k`` is the nearest patch to ``2k + 1`` in 94-99.5 % of cases, per object).
``ListedPatch.grasp`` is ``(object, N // 2)``, what a split grouped by grasp keeps together.
"""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import cv2
import numpy as np
import torch
from torch.utils.data import Dataset

from bayesgrasp.core.errors import InputError
from bayesgrasp.datagen.vpt_lists import AUTHOR_FOLDERS, KNOWN_SPLIT_LISTS, LEAVE_ONE_OUT_LISTS, read_list

REAL_PATCH_PX = 100
"""Side of the authors' patches [px]."""

REAL_MM_PER_PX = 1.4
"""Table millimetres per pixel of the authors' patches [mm/px] (see the module docstring)."""

REAL_PATCH_MM = round(REAL_PATCH_PX * REAL_MM_PER_PX)
"""Field of view of a real patch [mm]: 140; our patch at 1 mm/px with the same field is 140 px."""

DRAWN_FOLDERS = ("proset", "processset")
"""Sub-folders whose patches carry the grasp drawn on them: never trained on."""

_NUMBER = re.compile(r"(\d+)\.png$", re.IGNORECASE)


@dataclasses.dataclass(frozen=True)
class ListedPatch:
    """One line of a list: the authors' ``listed`` path, its ``score``, our ``object_name``
    (None: no known object's folder in the path), the ``file`` in the local folder (None when
    missing) and ``grasp``, the key its 180 deg copy shares: ``(object_name, N // 2)`` of the
    file name's number N (the listed path itself when it has none)."""

    listed: str
    score: float
    object_name: str | None
    file: Path | None
    grasp: tuple


@dataclasses.dataclass(frozen=True)
class PatchList:
    """A list file read against the folder: ``entries`` in list order, present or not."""

    name: str
    entries: tuple[ListedPatch, ...]

    @property
    def present(self) -> tuple[ListedPatch, ...]:
        return tuple(e for e in self.entries if e.file is not None)

    @property
    def n_unmapped(self) -> int:
        """Listed patches whose path names no known object's folder."""
        return sum(e.object_name is None for e in self.entries)

    @property
    def n_absent(self) -> int:
        """Listed patches of a known object whose file is not in the folder."""
        return sum(e.object_name is not None and e.file is None for e in self.entries)

    def summary(self) -> dict:
        present = self.present
        by_object: dict[str, int] = {}
        for e in present:
            by_object[e.object_name] = by_object.get(e.object_name, 0) + 1
        return {
            "list": self.name,
            "listed": len(self.entries),
            "present": len(present),
            "missing_no_object_folder": self.n_unmapped,
            "missing_file": self.n_absent,
            "present_by_object": dict(sorted(by_object.items())),
        }


class VPTFolder:
    """A local copy of the authors' ``VPT Dataset`` folder (``root``).

    InputError (one line) when ``root`` is not a folder or lacks the known split's lists."""

    def __init__(self, root: str | Path, flag: str = "--vpt-dir") -> None:
        root = Path(root)
        if not root.is_dir():
            raise InputError(f"{flag} {root}: not a folder (give a copy of the authors' 'VPT Dataset' folder)")
        missing = [n for n in KNOWN_SPLIT_LISTS if not (root / n).is_file()]
        if missing:
            raise InputError(
                f"{flag} {root}: missing {' and '.join(missing)} (the authors' 'VPT Dataset' folder holds "
                f"{' and '.join(KNOWN_SPLIT_LISTS)})"
            )
        self.root = root
        self._images: dict[Path, np.ndarray] = {}

    def locate(self, listed: str) -> tuple[str | None, Path | None]:
        """(our object name, the local file) of the authors' path ``listed``; either None when
        the path names no known object's folder or the file is not there."""
        parts = listed.replace("\\", "/").split("/")
        idx = [i for i, p in enumerate(parts[:-1]) if p in AUTHOR_FOLDERS]
        if not idx:
            return None, None
        i = idx[-1]
        local = self.root.joinpath(*parts[i:])
        return AUTHOR_FOLDERS[parts[i]], (local if local.is_file() else None)

    def leave_one_out_objects(self) -> tuple[str, ...]:
        """Our names of the objects whose folder holds both leave-one-out lists, in folder order."""
        return tuple(
            AUTHOR_FOLDERS[f] for f in AUTHOR_FOLDERS if all((self.root / f / n).is_file() for n in LEAVE_ONE_OUT_LISTS)
        )

    @staticmethod
    def folder_of(object_name: str) -> str:
        """The authors' folder name of our ``object_name``."""
        for folder, name in AUTHOR_FOLDERS.items():
            if name == object_name:
                return folder
        raise InputError(f"no author folder for object {object_name!r}; known: {', '.join(AUTHOR_FOLDERS.values())}")

    def read_list(self, relative: str) -> PatchList:
        """The list ``root/relative`` (e.g. ``train_dataset.txt``, ``screw/unknowntest.txt``)
        resolved against the folder; InputError for a malformed list or one that names the
        drawn-on patches (``DRAWN_FOLDERS``)."""
        path = self.root / relative
        if not path.is_file():
            raise InputError(f"{path}: list file not found")
        entries = []
        for listed, score in read_list(path):
            parts = listed.replace("\\", "/").split("/")
            drawn = [p for p in parts[:-1] if p in DRAWN_FOLDERS]
            if drawn:
                raise InputError(
                    f"{path}: names {listed!r}, a patch of {drawn[0]}/, which has the grasp drawn on it; "
                    "train on the trainset/ patches"
                )
            obj, file = self.locate(listed)
            m = _NUMBER.search(parts[-1])
            grasp = (obj, int(m.group(1)) // 2) if m and obj is not None else (obj, listed)
            entries.append(ListedPatch(listed, float(score), obj, file, grasp))
        return PatchList(relative, tuple(entries))

    def image(self, file: Path) -> np.ndarray:
        """(100, 100, 3) uint8 RGB patch ``file``, read once; InputError when unreadable or of another size."""
        if file not in self._images:
            bgr = cv2.imread(str(file), cv2.IMREAD_COLOR)
            if bgr is None:
                raise InputError(f"{file}: cannot read as an image")
            if bgr.shape[:2] != (REAL_PATCH_PX, REAL_PATCH_PX):
                raise InputError(
                    f"{file}: {bgr.shape[1]} x {bgr.shape[0]} px; the authors' patches are {REAL_PATCH_PX} x {REAL_PATCH_PX}"
                )
            rgb = np.ascontiguousarray(bgr[:, :, ::-1])
            rgb.flags.writeable = False
            self._images[file] = rgb
        return self._images[file]


class RealPatchDataset(Dataset):
    """The present patches of ``entries`` (``ListedPatch``; missing ones are left out) as samples
    for ``fit``: ``image(i)`` (input_px, input_px, 3) uint8 RGB, label ``score > threshold``."""

    channels = 3

    def __init__(self, folder: VPTFolder, entries, threshold: float, input_px: int) -> None:
        self.folder, self.threshold, self.input_px = folder, float(threshold), int(input_px)
        self.entries = tuple(e for e in entries if e.file is not None)

    @property
    def labels(self) -> np.ndarray:
        return np.asarray([e.score > self.threshold for e in self.entries], dtype=np.int64)

    @property
    def objects(self) -> np.ndarray:
        return np.asarray([e.object_name for e in self.entries], dtype=object)

    def __len__(self) -> int:
        return len(self.entries)

    def full_image(self, i: int) -> np.ndarray:
        """The (100, 100, 3) patch as published."""
        return self.folder.image(self.entries[i].file)

    def image(self, i: int) -> np.ndarray:
        im = self.full_image(i)
        if self.input_px == REAL_PATCH_PX:
            return im
        return cv2.resize(im, (self.input_px, self.input_px), interpolation=cv2.INTER_AREA)

    def subset(self, keep) -> RealPatchDataset:
        """The dataset of the entries at positions ``keep`` (indices or a boolean mask)."""
        keep = np.asarray(keep)
        idx = np.flatnonzero(keep) if keep.dtype == bool else keep.astype(np.int64)
        return RealPatchDataset(self.folder, [self.entries[int(i)] for i in idx], self.threshold, self.input_px)

    def __getitem__(self, i: int):
        x = torch.from_numpy(np.ascontiguousarray(self.image(i).transpose(2, 0, 1))).float().div_(255.0)
        return x, torch.tensor(int(self.entries[i].score > self.threshold))


def grouped_split(entries, test_fraction: float, rng: np.random.Generator) -> np.ndarray:
    """(N,) bool over ``entries``: the test part of a random split by grasp (both 180 deg copies of
    a grasp on one side), ``round(test_fraction * grasps)`` grasps drawn with ``rng``."""
    keys = [repr(e.grasp) for e in entries]
    unique = sorted(set(keys))
    n_test = int(round(test_fraction * len(unique)))
    test = set(rng.permutation(np.asarray(unique, dtype=object))[:n_test].tolist())
    return np.asarray([k in test for k in keys], dtype=bool)


def straddling_grasps(train, test) -> int:
    """How many grasps have a patch in both ``train`` and ``test`` (``ListedPatch`` sequences)."""
    return len({e.grasp for e in train} & {e.grasp for e in test})
