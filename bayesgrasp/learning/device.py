"""Checking a torch device name against what torch sees on this machine; torch's CPU threads
for a block of work."""

from __future__ import annotations

import contextlib
from collections.abc import Iterator

import torch

from bayesgrasp.core.errors import InputError


def check_device(device: str, flag: str = "--device") -> torch.device:
    """The torch device ``device`` if torch can use it here (cpu, cuda[:N] with that GPU, mps),
    else InputError naming ``flag`` and what is available."""
    try:
        d = torch.device(device)
    except (RuntimeError, TypeError):
        raise InputError(f"{flag} must be a torch device such as cpu or cuda, got {device!r}") from None
    if d.type == "cpu":
        return d
    if d.type == "cuda":
        n = torch.cuda.device_count() if torch.cuda.is_available() else 0
        if n == 0:
            build = f"built with CUDA {torch.version.cuda}" if torch.version.cuda else "built without CUDA"
            raise InputError(
                f"{flag} {device}: torch sees no CUDA GPU here (torch {torch.__version__}, {build}); use {flag} cpu"
            )
        if d.index is not None and d.index >= n:
            valid = ", ".join(["cpu", "cuda"] + [f"cuda:{i}" for i in range(n)])
            raise InputError(f"{flag} {device}: torch sees {n} CUDA GPU(s); valid: {valid}")
        return d
    if d.type == "mps":
        if not torch.backends.mps.is_available():
            raise InputError(f"{flag} {device}: the MPS backend is not available here; use {flag} cpu")
        return d
    raise InputError(f"{flag} {device}: only cpu, cuda[:N] and mps are supported")


@contextlib.contextmanager
def torch_threads(n: int | None) -> Iterator[None]:
    """Run the block with ``n`` torch CPU threads (None or 0: leave them as they are), and put
    the previous count back after it, also when it raises."""
    old = torch.get_num_threads()
    if n:
        torch.set_num_threads(n)
    try:
        yield
    finally:
        torch.set_num_threads(old)
