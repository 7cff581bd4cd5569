"""What made an output: package versions, saved beside every result (table, report, model)."""

from __future__ import annotations

import platform
from importlib import metadata
from pathlib import Path

PACKAGES = ("bayesgrasp", "mujoco", "numpy", "torch", "torchvision", "h5py", "trimesh", "coacd", "scipy")


def file_sha256(path: str | Path) -> str:
    """The SHA-256 of a file's bytes (hex), read in 1 MiB blocks: which input file made an output."""
    import hashlib

    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def package_versions(packages: tuple[str, ...] = PACKAGES) -> dict[str, str]:
    """{package: version} for the installed ``packages`` (missing ones are left out), plus Python."""
    out = {"python": platform.python_version()}
    for name in packages:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            continue
    return out


SIMD_FLAGS = ("sse4_2", "avx", "avx2", "fma", "avx512f", "avx512dq", "avx512bw", "avx512vl", "avx512_bf16")
"""The CPU flags (as /proc/cpuinfo names them) that choose a numerical library's kernels."""

FLOAT_PATH_KEYS = ("machine", "simd_level", "fma", "libc", "mujoco", "numpy")
"""The fields of :func:`float_path` that decide a simulation's last bits: two machines whose
values agree give the same bits for the same inputs (what ``float_path_id`` hashes)."""


def _cpu_flags() -> tuple[str, set[str]]:
    """(model name, flags) of the first CPU in /proc/cpuinfo; ("", {}) where it is not readable."""
    try:
        text = Path("/proc/cpuinfo").read_text(encoding="utf-8", errors="replace")
    except OSError:
        return "", set()
    model, flags = "", set()
    for line in text.splitlines():
        key, _, value = line.partition(":")
        key = key.strip()
        if key == "model name" and not model:
            model = value.strip()
        elif key == "flags" and not flags:
            flags = set(value.split())
    return model, flags


def _simd_level(flags: set[str]) -> str:
    """The x86-64 micro-architecture level the flags reach (x86-64-v1 ... v4), '' when unknown."""
    if not flags:
        return ""
    v2 = {"sse4_2", "popcnt", "ssse3"} <= flags
    v3 = v2 and {"avx", "avx2", "fma", "bmi2"} <= flags
    v4 = v3 and {"avx512f", "avx512bw", "avx512cd", "avx512dq", "avx512vl"} <= flags
    return "x86-64-v4" if v4 else "x86-64-v3" if v3 else "x86-64-v2" if v2 else "x86-64-v1"


def float_path() -> dict[str, str | list[str]]:
    """What decides the last bits of a simulation on this machine, recorded beside every dataset,
    report and golden file (issue 23).

    MuJoCo's own code has no run-time CPU dispatch; glibc's libm picks FMA variants of ``exp``,
    ``pow``, ``atan2``... when the CPU has FMA; NumPy picks AVX-512 kernels for its
    transcendental functions (``bayesgrasp.core.fpmath`` keeps the simulator off those) and
    reports what it dispatches in ``numpy_simd``. ``float_path_id`` hashes the fields of
    ``FLOAT_PATH_KEYS``; the CPU's model name is recorded but not hashed."""
    import hashlib
    import json

    model, flags = _cpu_flags()
    try:
        from numpy._core._multiarray_umath import __cpu_features__ as npy_features  # NumPy 2
    except ImportError:  # pragma: no cover - NumPy 1.x
        try:
            from numpy.core._multiarray_umath import __cpu_features__ as npy_features
        except ImportError:
            npy_features = {}
    out: dict[str, str | list[str]] = {
        "machine": platform.machine(),
        "cpu": model or platform.processor(),
        "cpu_simd": [f for f in SIMD_FLAGS if f in flags],
        "simd_level": _simd_level(flags),
        "fma": "yes" if "fma" in flags else "no" if flags else "",
        "libc": " ".join(platform.libc_ver()).strip(),
        "numpy_simd": sorted(k for k, v in npy_features.items() if v and k.startswith(("AVX512", "X86_V"))),
    }
    for name in ("mujoco", "numpy"):
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = ""
    key = json.dumps({k: out[k] for k in FLOAT_PATH_KEYS}, sort_keys=True)
    out["float_path_id"] = hashlib.sha256(key.encode()).hexdigest()[:12]
    return out
