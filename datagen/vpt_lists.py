"""The list files of the authors' published ``VPT Dataset`` folder (Xue et al.; public repository
Schortenger/Bayesian-Grasp): one patch a line, ``path#score``, the path absolute on the authors'
machine and the score eq. 1's (what they trained on). NumPy-free: the base install's
``benchmarks.published_vpt`` reads the class shares with it, the learning stack's
``learning.real_patches`` the patches themselves.

- ``VPT Dataset/train_dataset.txt`` and ``test_dataset.txt``: the known-object split
  (``KNOWN_SPLIT_LISTS``);
- ``VPT Dataset/<object folder>/unknowntrain.txt`` and ``unknowntest.txt``: the
  leave-one-object-out split of that object (``LEAVE_ONE_OUT_LISTS``).

A patch belongs to the known object whose folder name (``AUTHOR_FOLDERS``) is a folder of its
path (the last such component; ``/`` or ``\\`` separated).
"""

from __future__ import annotations

import math
from pathlib import Path

from bayesgrasp.core.errors import InputError

AUTHOR_FOLDERS = {
    "flashlight": "flashlight",
    "metalbar": "metal_bar",
    "screw": "screw",
    "tennis": "tennis_container",
    "yogurt": "yogurt",
}
"""The authors' folder name of each known object -> our name."""

KNOWN_SPLIT_LISTS = ("train_dataset.txt", "test_dataset.txt")
"""The known-object split's lists, in the folder's root: (train, test)."""

LEAVE_ONE_OUT_LISTS = ("unknowntrain.txt", "unknowntest.txt")
"""A leave-one-object-out split's lists, in the held-out object's folder: (train, test)."""


def object_of(patch_path: str) -> str | None:
    """Our name of the known object whose folder is in the authors' ``patch_path`` (the last such
    path component; ``/`` or ``\\`` separated), None when there is none."""
    parts = patch_path.replace("\\", "/").split("/")[:-1]  # the folders, not the file name
    found = [AUTHOR_FOLDERS[p] for p in parts if p in AUTHOR_FOLDERS]
    return found[-1] if found else None


def _short(text: str, n: int = 80) -> str:
    return repr(text if len(text) <= n else text[:n] + "...")


def read_list(path: str | Path) -> list[tuple[str, float]]:
    """``(patch path, score)`` of every non-blank line of the list file ``path``, in order.

    InputError (one line: the file, the line number, what is wrong) for a file that cannot be
    read as UTF-8 text, a line that is not ``path#score``, or a score that is not a number in
    [0, 1]."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise InputError(f"{path}: not a UTF-8 text file ({exc.reason} at byte {exc.start})") from None
    except OSError as exc:
        raise InputError(f"{path}: cannot read the list ({exc.strerror or exc})") from None
    rows = []
    for lineno, line in enumerate(text.splitlines(), 1):
        line = line.strip()
        if not line:
            continue
        patch, sep, score_text = line.rpartition("#")
        if not sep or not patch.strip():
            raise InputError(f"{path}:{lineno}: expected 'path#score', got {_short(line)}")
        try:
            score = float(score_text)
        except ValueError:
            raise InputError(
                f"{path}:{lineno}: the score must be a number in [0, 1], got {_short(score_text)}"
            ) from None
        if not (math.isfinite(score) and 0.0 <= score <= 1.0):
            raise InputError(f"{path}:{lineno}: the score must be in [0, 1], got {score_text.strip()}")
        rows.append((patch.strip(), score))
    return rows
