"""Elementwise transcendental functions that give the same bits on every x86-64 CPU.

Why this module exists (issue 23): NumPy picks its float64 ``exp``, ``log``, ``power``,
``arctan2``, ``arccos``, ``arcsin``, ``arctan``, ``tan`` (and more) kernels at run time from
the CPU's features. On a CPU with AVX-512 (NumPy's ``X86_V4`` / ``AVX512_SKX`` targets) they
are SIMD approximations whose last bits differ from the C library's in a few percent of the
arguments (measured on 10^5 random arguments with NumPy 2.4: ``exp`` 4.7 %, ``arctan2`` 4.9 %,
``arccos`` 9.3 %, ``power`` 5.3 %; ``sin``, ``cos``, ``sqrt``, ``hypot`` and products identical);
without AVX-512 NumPy calls the C library (glibc's libm) one element at a time. A last-bit
difference in the inverse kinematics or the minimum-jerk profile changes the servo targets, and a
borderline grasp (an edge fall, a pivot) then ends differently: three of the seven golden trials
changed on an AVX-512 machine, and so did the quick dataset's bytes. Setting
``NPY_DISABLE_CPU_FEATURES="X86_V4 AVX512_ICL"`` before NumPy is imported restores the old
bits, which is how the cause was found; a library cannot rely on an environment variable, so the
simulator, the dataset factory and the metric call these functions instead.

Each evaluates Python's ``math`` function (the C library, the same code NumPy's non-SIMD loop
calls) element by element: the bits NumPy gives on a CPU without AVX-512, on every CPU. The
arrays here are small (inverse kinematics of a few hundred samples, a strip's taxel weights), so
the Python loop costs well under a millisecond per trial. What remains CPU-dependent is listed by
:func:`bayesgrasp.core.provenance.float_path` and recorded with every dataset and report.

``tests/test_fpmath.py`` checks, by reading the source, that ``sim/``, ``datagen/`` and the core
call none of NumPy's affected functions directly.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

AFFECTED_NUMPY_FUNCTIONS = (
    "exp",
    "exp2",
    "expm1",
    "log",
    "log2",
    "log10",
    "log1p",
    "power",
    "float_power",
    "tan",
    "arcsin",
    "arccos",
    "arctan",
    "arctan2",
    "sinh",
    "cosh",
    "arcsinh",
    "arccosh",
    "arctanh",
    "cbrt",
)
"""NumPy functions whose float64 results depend on the CPU's SIMD features (checked on NumPy 2.4;
``tanh`` matched in that measurement but is listed by NumPy's dispatch sources too and not used)."""


def _exp(x: float) -> float:
    try:
        return math.exp(x)
    except OverflowError:  # NumPy gives inf; math raises
        return math.inf


def _pow(x: float, y: float) -> float:
    try:
        return math.pow(x, y)
    except OverflowError:
        return math.inf
    except ValueError:  # negative base, fractional exponent: NumPy gives nan
        return math.nan


def _acos(x: float) -> float:
    return math.acos(x) if -1.0 <= x <= 1.0 else math.nan


def _asin(x: float) -> float:
    return math.asin(x) if -1.0 <= x <= 1.0 else math.nan


def _elementwise(name: str, fn: Callable[..., float], nin: int) -> Callable[..., np.ndarray]:
    ufunc = np.frompyfunc(fn, nin, 1)

    def apply(*args):
        arrays = [np.asarray(a, dtype=np.float64) for a in args]
        out = np.asarray(ufunc(*arrays), dtype=np.float64)
        return np.float64(out) if out.ndim == 0 else out

    apply.__name__ = name
    apply.__doc__ = f"``math.{fn.__name__.lstrip('_')}`` element by element (float64; NumPy's broadcasting; a 0-d result is a scalar)."
    return apply


exp = _elementwise("exp", _exp, 1)
power = _elementwise("power", _pow, 2)
arccos = _elementwise("arccos", _acos, 1)
arcsin = _elementwise("arcsin", _asin, 1)
arctan = _elementwise("arctan", math.atan, 1)
arctan2 = _elementwise("arctan2", math.atan2, 2)
