"""Output files and folders: checked before any work, written whole or not at all.

Every command that writes uses these, so that

- a path it cannot write is refused before any simulation or training, with one line naming
  the path and the cause (``check_dir``, ``check_file``: the missing parent folders are
  created and a probe file is written and removed);
- a refusal, a failure or Ctrl-C leaves no empty folder behind (``OutputFolders`` removes the
  folders it created while they are still empty);
- nothing partial is left under a final name: files are written to a temporary name in the
  same folder and renamed when complete (``atomic_path``), and a folder of results is made in
  a temporary sibling folder and moved into place when complete (``staged_dir``);
- an OS error while writing (permission, read-only file system, no space left) reads as one
  line naming the path and the cause (``os_error_line``);
- JSON is strict (``json_safe``, ``strict_json``): NaN and infinities are written as null, NumPy
  numbers and arrays as plain numbers and lists.
"""

from __future__ import annotations

import contextlib
import errno
import json
import math
import os
import shutil
import tempfile
from collections.abc import Iterator
from pathlib import Path

from bayesgrasp.core.errors import InputError

PARTIAL_PREFIX = ".partial-"
"""Temporary names start with a dot and carry this tag: ``.NAME.partial-XXXX``."""


def os_error_line(exc: OSError, path: str | Path | None = None) -> str:
    """One line for an OS error: the path (the error's own, else ``path``) and the cause."""
    where = exc.filename if exc.filename is not None else path
    cause = exc.strerror or (str(exc).splitlines()[0] if str(exc) else type(exc).__name__)
    if exc.errno == errno.ENOSPC and exc.strerror == os.strerror(errno.ENOSPC):
        cause = "no space left on the device"
    return f"{where}: {cause}" if where is not None else cause


def _missing_parents(folder: Path) -> list[Path]:
    """The folders from ``folder`` up that do not exist yet, outermost first."""
    missing = []
    p = folder
    while not p.exists() and p != p.parent:
        missing.append(p)
        p = p.parent
    if p.exists() and not p.is_dir():
        raise InputError(f"{p} is a file, not a folder")
    return missing[::-1]


def _label(flag: str, path: Path) -> str:
    return f"{flag} {path}" if flag else str(path)


class OutputFolders:
    """Creates folders for outputs and, on ``cleanup()``, removes those it made that are still
    empty (innermost first). Use as a context manager: it cleans up when the block raises
    (a refusal, a failure, Ctrl-C) and keeps everything when it succeeds."""

    def __init__(self) -> None:
        self.created: list[Path] = []

    def make(self, folder: str | Path, label: str = "") -> Path:
        """Create ``folder`` and its missing parents; InputError (one line, starting with
        ``label``, e.g. the flag and the path the user gave) when it cannot."""
        folder = Path(folder)
        label = label or str(folder)
        if folder.exists() and not folder.is_dir():
            raise InputError(f"{label}: {folder} is a file, not a folder")
        try:
            missing = _missing_parents(folder)
        except InputError as exc:
            raise InputError(f"{label}: {exc}") from None
        for p in missing:
            try:
                p.mkdir()
            except FileExistsError:
                continue
            except OSError as exc:
                raise InputError(f"{label}: cannot create the folder {p}: {exc.strerror or exc}") from None
            self.created.append(p)
        return folder

    def cleanup(self) -> None:
        for p in reversed(self.created):
            with contextlib.suppress(OSError):
                p.rmdir()  # only succeeds while empty
        self.created = [p for p in self.created if p.exists()]

    def __enter__(self) -> OutputFolders:
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        if exc_type is not None:
            self.cleanup()


def probe_write(folder: Path, label: str) -> None:
    """Write and remove a small file in ``folder``; InputError naming ``label`` when it fails."""
    try:
        fd, name = tempfile.mkstemp(dir=folder, prefix=".bayesgrasp-probe-")
        try:
            os.write(fd, b"probe")
        finally:
            os.close(fd)
            os.unlink(name)
    except OSError as exc:
        cause = "no space left on the device" if exc.errno == errno.ENOSPC else exc.strerror or str(exc)
        where = "" if label.endswith(f" {folder}") else f" in {folder}"
        raise InputError(f"{label}: cannot write{where}: {cause}") from None


def check_dir(path: str | Path, flag: str = "--out", folders: OutputFolders | None = None) -> Path:
    """Refuse (InputError) unless folder ``path`` can be created and written.

    With ``folders``, the missing folders are created and stay (``folders`` removes them again if
    the command fails); without, they are created for the probe and removed again."""
    return _check_dir(Path(path), _label(flag, Path(path)), folders)


def _check_dir(path: Path, label: str, folders: OutputFolders | None) -> Path:
    own = folders if folders is not None else OutputFolders()
    try:
        own.make(path, label)
        probe_write(path, label)
    finally:
        if folders is None:
            own.cleanup()
    return path


def check_file(
    path: str | Path,
    flag: str = "--out",
    suffixes: tuple[str, ...] | None = None,
    folders: OutputFolders | None = None,
) -> Path:
    """Refuse (InputError) unless file ``path`` (suffix one of ``suffixes``) can be written."""
    path = Path(path)
    label = _label(flag, path)
    if suffixes and path.suffix.lower() not in suffixes:
        raise InputError(f"{flag} must name a {' or '.join(suffixes)} file, got {str(path)!r}")
    if path.is_dir():
        raise InputError(f"{label} is a folder, not a file")
    if path.exists() and not os.access(path, os.W_OK):
        raise InputError(f"{label}: the file exists and cannot be replaced (no write permission)")
    _check_dir(path.parent, label, folders)
    return path


def _partial_name(final: Path) -> str:
    return f".{final.name}{PARTIAL_PREFIX}"


@contextlib.contextmanager
def atomic_path(final: str | Path) -> Iterator[Path]:
    """A temporary path beside ``final`` (same suffix) to write to; renamed to ``final`` when
    the block succeeds, removed when it raises."""
    final = Path(final)
    fd, name = tempfile.mkstemp(dir=final.parent, prefix=_partial_name(final), suffix=final.suffix)
    os.close(fd)
    tmp = Path(name)
    try:
        yield tmp
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600; give the file the usual mode
        os.replace(tmp, final)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def atomic_write_text(final: str | Path, text: str) -> Path:
    """Write ``text`` to ``final`` through a temporary name."""
    with atomic_path(final) as tmp:
        tmp.write_text(text)
    return Path(final)


def json_safe(o: object) -> object:
    """``o`` as plain JSON data, recursively: NaN and infinities become None (strict JSON has
    neither), NumPy scalars and arrays Python numbers and lists, tuples lists, dictionary keys
    strings (as ``json.dumps`` writes them); TypeError for anything else JSON cannot hold."""
    if isinstance(o, dict):
        return {_json_key(k): json_safe(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [json_safe(v) for v in o]
    if hasattr(o, "tolist") and type(o).__module__ == "numpy":  # NumPy arrays and scalars
        return json_safe(o.tolist())
    if isinstance(o, float):
        return float(o) if math.isfinite(o) else None
    if o is None or isinstance(o, (str, int, bool)):
        return o
    raise TypeError(f"not JSON serializable: {type(o)}")


def _json_key(k: object) -> str:
    if hasattr(k, "item") and type(k).__module__ == "numpy":
        k = k.item()
    return k if isinstance(k, str) else json.dumps(k)


def strict_json(o: object, indent: int | None = 1) -> str:
    """``json_safe(o)`` as JSON text with a final newline."""
    return json.dumps(json_safe(o), indent=indent, allow_nan=False) + "\n"


def _merge_into(src: Path, dst: Path) -> None:
    """Move every entry of folder ``src`` into folder ``dst`` (replacing files of the same name,
    merging folders), then remove ``src``."""
    dst.mkdir(exist_ok=True)
    for entry in sorted(src.iterdir()):
        target = dst / entry.name
        if entry.is_dir() and not entry.is_symlink() and target.is_dir():
            _merge_into(entry, target)
        else:
            if target.is_dir() and not target.is_symlink():
                shutil.rmtree(target)
            os.replace(entry, target)
    src.rmdir()


@contextlib.contextmanager
def staged_dir(final: str | Path, folders: OutputFolders | None = None) -> Iterator[Path]:
    """A temporary sibling folder of ``final`` to write a command's results into; when the
    block succeeds its content is moved into ``final`` (created if missing; files of the same
    name replaced, others kept), when it raises it is removed and ``final`` is untouched."""
    final = Path(final)
    own = folders if folders is not None else OutputFolders()
    own.make(final.parent, str(final))
    tmp = Path(tempfile.mkdtemp(dir=final.parent, prefix=_partial_name(final)))
    try:
        yield tmp
        if not final.exists():
            umask = os.umask(0)
            os.umask(umask)
            os.chmod(tmp, 0o777 & ~umask)  # mkdtemp makes 0700; give the folder the usual mode
            os.replace(tmp, final)
            own.created.append(final)
        else:
            _merge_into(tmp, final)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        if folders is None:
            own.cleanup()
        raise
